"""A run folder's lock (.lock): one process computes a run at a time, and a lock whose holder is gone (another
boot, a dead or reused pid) is taken over, not waited for."""
from __future__ import annotations

import datetime as dt
import json
import os
import secrets
import socket
from collections.abc import Mapping
from pathlib import Path
from typing import Any, TypedDict

from runs.folders import RunFolderError

LOCK_FILE = ".lock"
"""A run folder's lock: held by the sweep computing the run there (lock_run_folder)."""


def _boot_id() -> str:
    """This machine's boot (Linux), so that a lock from before a reboot reads as stale; "" where unknown."""
    try:
        return Path("/proc/sys/kernel/random/boot_id").read_text().strip()
    except OSError:
        return ""


def _process_start(pid: int) -> str | None:
    """The start time (clock ticks since boot, /proc/<pid>/stat) of a live process, "" where unknown, None if
    there is no such process: a pid reused by another process has another start time."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[19]
    except FileNotFoundError:
        return None
    except (OSError, IndexError):
        pass
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return None
    except PermissionError:
        pass
    return ""


class LockHolder(TypedDict):
    """Who holds a run folder's lock (its .lock file's JSON): the process, its machine and its boot."""

    pid: int
    host: str
    boot: str
    process_start: str
    started: str


def _holder() -> LockHolder:
    pid = os.getpid()
    return {"pid": pid, "host": socket.gethostname(), "boot": _boot_id(), "process_start": _process_start(pid) or "",
            "started": dt.datetime.now(dt.UTC).isoformat(timespec="seconds")}


def _stale(holder: Mapping[str, Any]) -> bool:
    """Whether a lock's holder is gone: same host, and a reboot since, or no such process, or a pid now of another
    process; this process's own lock (left by an earlier sweep of it) too. A holder on another host is taken to
    be alive (its liveness cannot be seen from here)."""
    if holder.get("host") != socket.gethostname():
        return False
    if holder.get("boot") and holder.get("boot") != _boot_id():
        return True
    pid = int(holder.get("pid", -1))
    if pid == os.getpid():
        return True
    start = _process_start(pid) if pid > 0 else None
    return start is None or bool(holder.get("process_start") and start and start != holder["process_start"])


def lock_run_folder(folder: Path) -> tuple[bool, str | None]:
    """Take the run folder's lock for this process: (True, None); (True, a line) when a stale lock (_stale) was
    taken over; (False, a line naming the holder and the lock file) when another live process holds it. The lock
    appears with its content in one step (a temporary file hard-linked to .lock, which fails if .lock exists), and
    a stale one is moved away by an atomic rename before the next try, so two sweeps never both hold it.
    RunFolderError (one line) when the lock cannot be written (a full disk), its temporary file removed."""
    path, note = folder / LOCK_FILE, None
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise RunFolderError(f"cannot take the lock of {folder}: {err.strerror or err}") from None
    for _ in range(5):
        tmp = folder / f".lock.tmp-{os.getpid()}-{secrets.token_hex(4)}"
        try:
            tmp.write_text(json.dumps(_holder()))
            os.link(tmp, path)
            return True, note
        except FileExistsError:
            pass
        except OSError as err:
            raise RunFolderError(f"cannot take the lock of {folder}: {err.strerror or err}") from None
        finally:
            tmp.unlink(missing_ok=True)
        try:
            holder = json.loads(path.read_text())
            pid, started = int(holder["pid"]), str(holder.get("started", "?"))
        except FileNotFoundError:
            continue                                   # released meanwhile: try again
        except (OSError, ValueError, KeyError, TypeError):
            holder, pid, started = {"host": socket.gethostname(), "pid": -1}, -1, "?"   # garbage: stale
        if not _stale(holder):
            return False, (f"{folder} is being computed by pid {pid} on {holder.get('host')} (since {started}); "
                           f"left to it (if that process is gone, remove {path})")
        try:
            os.rename(path, folder / f".lock.stale-{secrets.token_hex(4)}")
        except FileNotFoundError:
            continue                                   # another sweep moved it first
        for moved in folder.glob(".lock.stale-*"):
            moved.unlink(missing_ok=True)
        note = f"{folder}: took over a stale lock of pid {pid} (since {started}; its process is gone)"
    return False, f"{folder}: could not take its lock ({path}: another process keeps taking it)"


def unlock_run_folder(folder: Path) -> None:
    """Release this process's lock of the run folder (a lock of another process or host is left alone)."""
    path = folder / LOCK_FILE
    try:
        holder = json.loads(path.read_text())
        if int(holder["pid"]) == os.getpid() and holder.get("host") == socket.gethostname():
            path.unlink()
    except (OSError, ValueError, KeyError, TypeError):
        pass
