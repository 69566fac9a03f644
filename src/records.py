"""Sec. V-C's run folders: where a run's records live, how they are written, and what they record.

A run folder (data/README.md) holds curve.csv (one row per test, CURVE_COLUMNS), policy.npz (the final
and the best-so-far policy) and run.json (spec, resolved config, summary, versions, commit, host), written
in that order, each atomically, so a folder with a run.json is complete. Checkpoints (checkpoints.py)
use the same atomic write. This module imports no algorithm: both wings may use it.
"""
from __future__ import annotations

import dataclasses
import datetime as dt
import hashlib
import io
import json
import os
import platform
import socket
import subprocess
import zipfile
from pathlib import Path

import numpy as np

from names import REPO_ROOT
from problems import get_problem

SCHEMA_VERSION = 1
"""Version of run.json's layout."""
CURVE_COLUMNS = ("samples", "train_episodes", "train_return_mean", "eval_return_mean", "eval_return_std",
                 "eval_return_min", "eval_return_max", "eval_length_mean", "best_return_mean", "best_samples",
                 "eval_returns", "eval_lengths")
VERSIONED_PACKAGES = ("numpy", "scipy", "gymnasium", "Box2D", "pybullet", "pybullet_envs_gymnasium", "torch")


class RunFolderError(RuntimeError):
    """The output folder cannot be used without losing or mislabelling data."""


def run_folder(out: Path, spec) -> Path:
    """out / profile / problem / algo-preset[-overrides] / seed<N>."""
    tag = "".join(f"-{k}{v}" for k, v in sorted(spec.overrides.items()))
    return Path(out) / spec.profile / spec.problem / f"{spec.algo}-{spec.preset}{tag}" / f"seed{spec.seed}"


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` so that a reader sees the old file or the whole new one, never a part:
    a temporary file beside it, flushed to disk, then renamed over it. Creates the folder if it is missing (a
    run's folder appears with its first file)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        with open(tmp, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:                # a full disk, a kill: the old file stays, no temporary one is left
        tmp.unlink(missing_ok=True)
        raise


def format_curve(curve: list[dict]) -> str:
    """curve.csv: one row per test, floats in shortest round-trip form (byte-stable across reruns)."""
    lines = [",".join(CURVE_COLUMNS)]
    for row in curve:
        cells = [";".join(repr(x) for x in row[c]) if c in ("eval_returns", "eval_lengths") else repr(row[c])
                 for c in CURVE_COLUMNS]
        lines.append(",".join(cells))
    return "\n".join(lines) + "\n"


def git_state() -> tuple[str, bool | None]:
    """(commit, whether tracked files differ from it) of this checkout; ("unknown", None) outside git."""
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=REPO_ROOT, capture_output=True,
                                text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=REPO_ROOT,
                               capture_output=True, text=True, check=True).stdout.strip() != ""
        return commit, dirty
    except (OSError, subprocess.CalledProcessError):
        return "unknown", None


def cpu_simd_features() -> list[str]:
    """The SIMD levels numpy dispatches to on this CPU beyond its baseline (X86_V3 = AVX2, X86_V4 = AVX-512, ...)."""
    from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__
    return [feature for feature in __cpu_dispatch__ if __cpu_features__.get(feature)]


def cpu_description() -> str:
    """The CPU's model name and numpy's SIMD levels on it, e.g. ``AMD EPYC; X86_V3``: which kind of machine ran."""
    model = platform.processor() or "unknown"
    try:
        names = [line.split(":", 1)[1].strip() for line in Path("/proc/cpuinfo").read_text().splitlines()
                 if line.startswith("model name")]
        model = names[0] if names else model
    except OSError:
        pass
    return f"{model}; {' '.join(cpu_simd_features()) or 'baseline SIMD only'}"


def package_versions() -> dict[str, str]:
    from importlib.metadata import PackageNotFoundError, version
    versions = {"python": platform.python_version()}
    for name in VERSIONED_PACKAGES:
        try:
            versions[name] = version(name)
        except PackageNotFoundError:
            versions[name] = "not installed"
    return versions


def existing_run_status(folder: Path, config_hash: str) -> str:
    """``absent``, ``incomplete`` or ``complete``; raises RunFolderError on a foreign or corrupt run."""
    meta = folder / "run.json"
    if not meta.exists():
        return "incomplete" if folder.exists() else "absent"
    try:
        recorded = json.loads(meta.read_text())["config_hash"]
    except (OSError, ValueError, KeyError, TypeError) as err:
        raise RunFolderError(f"{meta} is corrupt or not a run record ({err}); not overwriting it. "
                             "Move it away or choose another --out.") from None
    if recorded != config_hash:
        raise RunFolderError(f"{folder} holds a run with a different config (hash {recorded}, this run "
                             f"{config_hash}); not overwriting it. Choose another --out or remove it.")
    return "complete"


LOCK_FILE = ".lock"
"""A run folder's lock: held by the sweep computing the run there (lock_run_folder)."""


def _process_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:          # alive, another user's
        return True
    return True


def lock_run_folder(folder: Path) -> tuple[bool, str | None]:
    """Take the run folder's lock for this process: (True, None); (True, a line) when a stale lock (its process gone
    from this host) was taken over; (False, a line naming the holder: pid, host, start time) when another live
    process holds it. The lock is a file created exclusively (O_EXCL), so two sweeps cannot both take it."""
    folder.mkdir(parents=True, exist_ok=True)
    path, note = folder / LOCK_FILE, None
    mine = json.dumps({"pid": os.getpid(), "host": socket.gethostname(),
                       "started": dt.datetime.now(dt.UTC).isoformat(timespec="seconds")})
    for _ in range(3):
        try:
            fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            try:
                holder = json.loads(path.read_text())
                pid, host, started = int(holder["pid"]), str(holder["host"]), str(holder["started"])
            except (OSError, ValueError, KeyError, TypeError):
                pid, host, started = -1, socket.gethostname(), "?"        # unreadable: stale by construction
            if host != socket.gethostname() or (pid > 0 and _process_alive(pid)):
                return False, f"{folder} is being computed by pid {pid} on {host} (since {started}); left to it"
            path.unlink(missing_ok=True)
            note = f"{folder}: took over a stale lock of pid {pid} (since {started}; its process is gone)"
            continue
        with os.fdopen(fd, "w") as f:
            f.write(mine)
        return True, note
    return False, f"{folder}: could not take its lock (another process keeps taking it)"


def unlock_run_folder(folder: Path) -> None:
    """Release this process's lock of the run folder (a lock of another process is left alone)."""
    path = folder / LOCK_FILE
    try:
        if int(json.loads(path.read_text())["pid"]) == os.getpid():
            path.unlink()
    except (OSError, ValueError, KeyError, TypeError):
        pass


def check_writable(out: Path) -> None:
    """Fail early, before any training, if ``out`` cannot be created or written."""
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / f".write-probe-{os.getpid()}"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as err:
        raise RunFolderError(f"cannot write to output folder {out}: {err.strerror or err}") from None


COMPUTE_FIELDS = ("train_time_s", "eval_time_s", "retest_time_s")
"""run.json's seconds of training, testing and re-testing: they add up over every segment of a resumed run."""


def compute_seconds(meta: dict) -> float:
    """Seconds one complete run computed (run.json's COMPUTE_FIELDS summed), over all its segments; its
    ``wall_time_s`` and ``started_at`` are those of the last segment only."""
    return sum(float(meta.get(name, 0.0)) for name in COMPUTE_FIELDS)


def policy_order(parameters: dict) -> dict:
    """policy.npz's one key order, whatever resumes a run had: the final policy's keys in the order the agent gives
    them, then ``best_<key>`` in that same order (a resumed run's best-so-far parameters come back from its
    checkpoint's sorted JSON header in sorted order), then anything else as given."""
    final = [k for k in parameters if not k.startswith("best_")]
    best = [f"best_{k}" for k in final if f"best_{k}" in parameters]
    return {k: parameters[k] for k in final + best + [k for k in parameters if k not in final and k not in best]}


def policy_bytes(parameters: dict) -> bytes:
    """policy.npz's content: the parameters in policy_order, as numpy's uncompressed npz (fixed zip dates)."""
    buffer = io.BytesIO()
    np.savez(buffer, **policy_order(parameters))
    return buffer.getvalue()


def read_policy(path: Path) -> dict[str, np.ndarray]:
    """A policy.npz's arrays, in file order, read as data (never unpickled); RunFolderError naming the file when it
    is missing, truncated, not an npz or holds an object array."""
    try:
        with np.load(path, allow_pickle=False) as data:
            return {name: data[name] for name in data.files}
    except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile) as err:
        reason = "it holds an object array, which is never unpickled" if "allow_pickle" in str(err) else \
            f"{type(err).__name__}: {err}"
        raise RunFolderError(f"{path} is not a readable policy file ({reason})") from None


def reorder_policy_file(path: Path) -> bool:
    """Rewrite a policy.npz whose keys are not in policy_order (a run resumed before that order was kept), its
    arrays unchanged; True if it was rewritten. What a rerun from the run's spec now writes, byte for byte."""
    arrays = read_policy(path)
    if list(arrays) == list(policy_order(arrays)):
        return False
    atomic_write_bytes(path, policy_bytes(arrays))
    return True


DIGESTED_FILES = ("curve.csv", "policy.npz")
"""The files of a run whose SHA-256 its run.json records (``digests``): a loader refuses a run whose files differ."""


def sha256_hex(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def check_digests(folder: Path, meta: dict) -> None:
    """RunFolderError naming the file when a complete run's curve.csv or policy.npz is missing or is not the file
    its run.json records (edited, truncated or replaced), or when run.json records no digests."""
    digests = meta.get("digests")
    if not isinstance(digests, dict):
        raise RunFolderError(f"{folder / 'run.json'} records no digests of its files (records.add_digests adds "
                             "them to a run written before they were kept)")
    for name in DIGESTED_FILES:
        path = folder / name
        try:
            data = path.read_bytes()
        except OSError as err:
            raise RunFolderError(f"{path}: missing or unreadable ({err.strerror or err})") from None
        if sha256_hex(data) != digests.get(name):
            raise RunFolderError(f"{path} is not the file its run.json records (its SHA-256 differs: edited, "
                                 "truncated or replaced)")


def add_digests(folder: Path) -> bool:
    """Record the digests of a complete run's files in its run.json if it has none (a run written before they
    were kept; nothing is recomputed, the files are taken as they are); True if run.json was rewritten."""
    path = folder / "run.json"
    meta = json.loads(path.read_text())
    if "digests" in meta:
        return False
    meta["digests"] = {name: sha256_hex((folder / name).read_bytes()) for name in DIGESTED_FILES}
    atomic_write_bytes(path, (json.dumps(meta, indent=2, sort_keys=True) + "\n").encode())
    return True


def upgrade_legacy_run(folder: Path) -> bool:
    """Bring a complete run written by code before policy_order and digests to what a rerun writes now: its
    policy.npz keys in policy_order, then its digests in run.json (nothing recomputed); True if anything changed."""
    if "digests" in json.loads((folder / "run.json").read_text()):
        return False
    reorder_policy_file(folder / "policy.npz")
    return add_digests(folder)


def write_run(folder: Path, record: dict, result, started: dt.datetime, wall_time: float, command: list[str],
              code_state: tuple[str, bool | None] | None = None) -> None:
    """Write curve.csv, policy.npz and finally run.json, each atomically (a folder with a run.json is complete).

    ``record`` is experiment.config_record(spec) (spec, resolved config, env id, config hash); ``result`` an
    experiment.RunResult (curve, parameters, summary).
    """
    files = {"curve.csv": format_curve(result.curve).encode(), "policy.npz": policy_bytes(result.parameters)}
    for name, data in files.items():
        atomic_write_bytes(folder / name, data)
    commit, dirty = code_state or git_state()      # a sweep passes the state it started from
    problem = get_problem(record["spec"]["problem"])
    meta = {"schema_version": SCHEMA_VERSION, **record,
            "problem": dataclasses.asdict(problem), **result.summary,
            "n_tests": len(result.curve), "versions": package_versions(),
            "git_commit": commit, "git_dirty": dirty, "host": socket.gethostname(),
            "cores": os.cpu_count(), "cpu": cpu_description(), "platform": platform.platform(),
            "started_at": started.isoformat(timespec="seconds"), "wall_time_s": wall_time,
            "command": command, "digests": {name: sha256_hex(data) for name, data in files.items()}}
    atomic_write_bytes(folder / "run.json", (json.dumps(meta, indent=2, sort_keys=True) + "\n").encode())
