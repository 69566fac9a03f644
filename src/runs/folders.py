"""Sec. V-C's run folders: where a run's records live, how they are written, and what they record.

A run folder (data/README.md) holds curve.csv (one row per test, CURVE_COLUMNS), policy.npz (the final
and the best-so-far policy) and run.json (spec, resolved config, summary, versions, commit, host), written
in that order, each atomically, so a folder with a run.json is complete. Checkpoints (checkpoints.py)
use the same atomic write; what run.json records of the machine and code is provenance.py's, a folder's lock
locks.py's. This module imports no algorithm: both wings may use it.
"""
from __future__ import annotations

import csv
import dataclasses
import datetime as dt
import functools
import hashlib
import io
import json
import math
import os
import platform
import socket
import zipfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypedDict

import numpy as np

from algorithms.problems import get_problem
from runs.provenance import CODE_PATHS, cpu_description, git_state, package_versions

if TYPE_CHECKING:                                   # experiment.py imports this module: its types only
    from runs.experiment import RunResult, RunSpec

SCHEMA_VERSION = 1
"""Version of run.json's layout."""
CURVE_COLUMNS = ("samples", "train_episodes", "train_return_mean", "eval_return_mean", "eval_return_std",
                 "eval_return_min", "eval_return_max", "eval_length_mean", "best_return_mean", "best_samples",
                 "eval_returns", "eval_lengths")


class RunFolderError(RuntimeError):
    """The output folder cannot be used without losing or mislabelling data."""


def run_folder(out: Path, spec: RunSpec) -> Path:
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


def format_curve(curve: Sequence[Mapping[str, Any]]) -> str:
    """curve.csv: one row per test, floats in shortest round-trip form (byte-stable across reruns)."""
    lines = [",".join(CURVE_COLUMNS)]
    for row in curve:
        cells = [";".join(repr(x) for x in row[c]) if c in ("eval_returns", "eval_lengths") else repr(row[c])
                 for c in CURVE_COLUMNS]
        lines.append(",".join(cells))
    return "\n".join(lines) + "\n"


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


def check_output(path: Path, folder: bool) -> None:
    """RunFolderError (one line) when ``path`` cannot become an output folder (``folder``) or file: it is of the other
    kind, or the nearest existing path above it is a file or not writable. Nothing is created: a check before any
    work."""
    path = Path(path)
    if path.exists() and path.is_dir() != folder:
        raise RunFolderError(f"{path} is a {'file' if folder else 'folder'}, not a {'folder' if folder else 'file'}")
    above = path if path.is_dir() else path.parent
    while not above.exists() and above != above.parent:
        above = above.parent
    if not above.is_dir():
        raise RunFolderError(f"{above} is a file, not a folder: {path} cannot be made below it")
    if not os.access(above, os.W_OK):
        raise RunFolderError(f"cannot write to {above}: {path} cannot be made there")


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


class RunSummary(TypedDict):
    """run.json's record of a run's results (experiment.run's summary; its re-test keys are experiment.Retest's): the
    final performances, the best policy's re-test, the times (COMPUTE_FIELDS), the samples it resumed at, each
    segment's BLAS kernel and the seeds."""

    final_performance: float
    final_performance_best: float
    final_performance_episodes: int
    best_policy_retest_mean: float | None
    best_policy_retest_std: float | None
    best_policy_retest_episodes: int
    train_time_s: float
    eval_time_s: float
    retest_time_s: float
    samples_per_second: float
    resumed_at_samples: list[int]
    blas_cores: list[str]
    seeds: dict[str, int]


def compute_seconds(meta: Mapping[str, Any]) -> float:
    """Seconds one complete run computed (run.json's COMPUTE_FIELDS summed), over all its segments; its
    ``wall_time_s`` and ``started_at`` are those of the last segment only."""
    return sum(float(meta.get(name, 0.0)) for name in COMPUTE_FIELDS)


def policy_order(parameters: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """policy.npz's one key order, whatever resumes a run had: the final policy's keys in the order the agent gives
    them, then ``best_<key>`` in that same order (a resumed run's best-so-far parameters come back from its
    checkpoint's sorted JSON header in sorted order), then anything else as given."""
    final = [k for k in parameters if not k.startswith("best_")]
    best = [f"best_{k}" for k in final if f"best_{k}" in parameters]
    return {k: parameters[k] for k in final + best + [k for k in parameters if k not in final and k not in best]}


def policy_bytes(parameters: dict[str, np.ndarray]) -> bytes:
    """policy.npz's content: the parameters in policy_order, as numpy's uncompressed npz (fixed zip dates)."""
    buffer = io.BytesIO()
    arrays: dict[str, Any] = policy_order(parameters)          # Any: numpy's stub types savez's keywords as flags
    np.savez(buffer, **arrays)
    return buffer.getvalue()


def read_policy(path: Path) -> dict[str, np.ndarray]:
    """A policy.npz's arrays, in file order, read as data (never unpickled); RunFolderError naming the file when it
    is missing, truncated, not an npz or holds an object array."""
    try:
        data = np.load(path, allow_pickle=False)
        if not isinstance(data, np.lib.npyio.NpzFile):
            raise TypeError("an array file, not an npz")
        with data:
            return {name: data[name] for name in data.files}
    except (OSError, ValueError, EOFError, KeyError, TypeError, zipfile.BadZipFile) as err:
        reason = "it holds an object array, which is never unpickled" if "allow_pickle" in str(err) else \
            f"{type(err).__name__}: {err}"
        raise RunFolderError(f"{path} is not a readable policy file ({reason})") from None


def read_policies(path: Path) -> dict[str, dict[str, np.ndarray]]:
    """A policy.npz's two policies: {"final": the run's last parameters, "best": the best-so-far policy's, their
    ``best_`` prefix stripped} (read_policy: as data, one-line RunFolderError)."""
    saved = read_policy(path)
    return {"final": {k: v for k, v in saved.items() if not k.startswith("best_")},
            "best": {k.removeprefix("best_"): v for k, v in saved.items() if k.startswith("best_")}}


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


def check_digests(folder: Path, meta: Mapping[str, Any]) -> None:
    """RunFolderError naming the file when a complete run's curve.csv or policy.npz is missing or is not the file
    its run.json records (edited, truncated or replaced), or when run.json records no digests."""
    digests = meta.get("digests")
    if not isinstance(digests, dict):
        raise RunFolderError(f"{folder / 'run.json'} records no digests of its files (a run written before they "
                             "were kept: python src/tabulate_runs.py --upgrade-legacy)")
    for name in DIGESTED_FILES:
        path = folder / name
        try:
            data = path.read_bytes()
        except OSError as err:
            raise RunFolderError(f"{path}: missing or unreadable ({err.strerror or err})") from None
        if sha256_hex(data) != digests.get(name):
            raise RunFolderError(f"{path} is not the file its run.json records (its SHA-256 differs: edited, "
                                 "truncated or replaced)")


def read_curve_rows(folder: Path) -> list[dict[str, str]]:
    """A run folder's curve.csv as its rows (column -> text), the one place it is parsed."""
    with open(folder / "curve.csv") as f:
        return list(csv.DictReader(f))


def check_consistency(folder: Path, meta: Mapping[str, Any], rows: list[dict[str, str]] | None = None) -> None:
    """RunFolderError naming the file when a complete run's curve.csv (``rows``: read_curve_rows, read here if not
    given) disagrees with its run.json: another number of tests than ``n_tests``, a last test not at the run's
    samples, a row cut short, or a final performance that is not the mean of the last 100 test episodes
    (Sec. V-C)."""
    curve = folder / "curve.csv"
    try:
        rows = read_curve_rows(folder) if rows is None else rows
        if not rows or any(r.get(c) is None for r in rows for c in ("samples", "eval_returns")):
            raise ValueError("a row is cut short or a column is missing")
        last = int(float(rows[-1]["samples"]))
        episodes = [float(x) for r in rows for x in r["eval_returns"].split(";")]
        meta_final, steps = float(meta["final_performance"]), int(meta["spec"]["steps"])
    except (OSError, ValueError, KeyError, TypeError) as err:
        raise RunFolderError(f"{curve} does not parse ({err})") from None
    if "n_tests" in meta and len(rows) != int(meta["n_tests"]):
        raise RunFolderError(f"{curve} has {len(rows)} tests, its run.json {meta['n_tests']}")
    if last != steps:
        raise RunFolderError(f"{curve} ends at {last:,} samples, the run at {steps:,}")
    recomputed = float(np.mean(episodes[-100:]))
    if not _agrees(recomputed, meta_final):
        raise RunFolderError(f"{folder / 'run.json'} gives final performance {meta_final}, its curve.csv's last "
                             f"{min(100, len(episodes))} test episodes {recomputed}")
    if "final_performance_best" in meta:
        best = best_test_episodes(curve, rows)
        recomputed, given = float(np.mean(best[-100:])), float(meta["final_performance_best"])
        if not _agrees(recomputed, given):
            raise RunFolderError(f"{folder / 'run.json'} gives the best policy's final performance {given}, the last "
                                 f"{min(100, len(best))} episodes of curve.csv's best tests {recomputed}")


def _agrees(recomputed: float, recorded: float) -> bool:
    return math.isclose(recomputed, recorded, rel_tol=1e-9, abs_tol=1e-9) or (math.isnan(recomputed)
                                                                              and math.isnan(recorded))


def best_test_episodes(curve: Path, rows: list[dict[str, Any]]) -> list[float]:
    """Per test, the episodes of the best-so-far policy's test (the row its ``best_samples`` names), in order: what
    run.json's final_performance_best averages the last 100 of; RunFolderError naming ``curve`` if a row names no
    test."""
    by_samples = {row["samples"]: row for row in rows}
    try:
        return [float(x) for row in rows for x in by_samples[row["best_samples"]]["eval_returns"].split(";")]
    except (KeyError, TypeError, ValueError, AttributeError) as err:
        raise RunFolderError(f"{curve}: a test's best_samples names no test ({type(err).__name__}: {err})") from None


DIGEST_MANIFEST = "run_digests.csv"
"""Beside the profile folders (data/results/run_digests.csv): the SHA-256 of every complete run's run.json (and of
runs.csv) as the tables stage (src/tabulate_runs.py) last sealed them. It covers what curve.csv cannot give back:
the re-test, the times, the provenance."""
MANIFEST_COLUMNS = ("file", "sha256")


def manifest_entry(folder: Path) -> tuple[Path, str] | None:
    """(the digest manifest a run folder's run.json is sealed in, its run.json's name there: root / profile / problem
    / cell / seed<N>), or None for a folder too near the file system's root to have one."""
    folder = Path(folder).absolute()
    if len(folder.parents) < 4:
        return None
    return folder.parents[3] / DIGEST_MANIFEST, "/".join((*folder.parts[-4:], "run.json"))


@functools.cache
def _read_manifest(path: Path, _stamp: tuple[int, int]) -> dict[str, str]:
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
    except (OSError, UnicodeDecodeError, csv.Error) as err:
        raise RunFolderError(f"{path}: not a readable digest manifest ({err})") from None
    if not rows or tuple(rows[0]) != MANIFEST_COLUMNS or any(
            len(row) != 2 or len(row[1]) != 64 or any(c not in "0123456789abcdef" for c in row[1]) for row in rows[1:]):
        raise RunFolderError(f"{path}: not a digest manifest (a header {','.join(MANIFEST_COLUMNS)}, then a file and "
                             "its SHA-256 per line); regenerate it: remove it and run python src/tabulate_runs.py")
    return dict(rows[1:])


def read_manifest(path: Path) -> dict[str, str]:
    """A digest manifest as {file below its folder: SHA-256} ({} if there is none), read once per version of the file;
    RunFolderError naming it if it is malformed."""
    try:
        stat = path.stat()
    except FileNotFoundError:
        return {}
    return _read_manifest(path, (stat.st_mtime_ns, stat.st_size))


def format_manifest(entries: dict[str, str]) -> str:
    """A digest manifest's text: its header, then a line per file, sorted."""
    return "".join(f"{name},{digest}\n" for name, digest in [MANIFEST_COLUMNS, *sorted(entries.items())])


def check_sealed(folder: Path) -> None:
    """RunFolderError naming run.json and the manifest when a complete run's run.json is not the one its digest
    manifest (DIGEST_MANIFEST, if it has one and names the run) records: a result, time or provenance edited."""
    entry = manifest_entry(folder)
    if entry is None:
        return
    manifest, name = entry
    sealed = read_manifest(manifest).get(name)
    path = folder / "run.json"
    if sealed is not None and sha256_hex(path.read_bytes()) != sealed:
        raise RunFolderError(f"{path} is not the run.json {manifest} records (its SHA-256 differs: a result, time or "
                             "provenance edited after the tables stage sealed it)")


def check_run(folder: Path, meta: Mapping[str, Any], rows: list[dict[str, Any]] | None = None) -> None:
    """check_digests, check_consistency, then check_sealed: what every loader, and the sweep before it skips a
    complete run, asks of a run folder."""
    check_digests(folder, meta)
    check_consistency(folder, meta, rows)
    check_sealed(folder)


def run_json_bytes(meta: Mapping[str, Any]) -> bytes:
    """run.json's text: sorted keys, two-space indent, a final newline."""
    return (json.dumps(meta, indent=2, sort_keys=True) + "\n").encode()


def add_digests(folder: Path) -> bool:
    """Record the digests of a complete run's files in its run.json if it has none (a run written before they
    were kept; nothing is recomputed, the files are taken as they are); True if run.json was rewritten."""
    path = folder / "run.json"
    meta = json.loads(path.read_text())
    if "digests" in meta:
        return False
    meta["digests"] = {name: sha256_hex((folder / name).read_bytes()) for name in DIGESTED_FILES}
    atomic_write_bytes(path, run_json_bytes(meta))
    return True


def upgrade_legacy_run(folder: Path) -> bool:
    """Bring a complete run written by code before policy_order and digests to what a rerun writes now: its
    policy.npz keys in policy_order, then its digests in run.json (nothing recomputed); True if anything changed."""
    if "digests" in json.loads((folder / "run.json").read_text()):
        return False
    reorder_policy_file(folder / "policy.npz")
    return add_digests(folder)


def write_run(folder: Path, record: Mapping[str, Any], result: RunResult, started: dt.datetime, wall_time: float,
              command: list[str], code_state: tuple[str, bool | None] | None = None) -> None:
    """Write curve.csv, policy.npz and finally run.json, each atomically (a folder with a run.json is complete).

    ``record`` is experiment.config_record(spec) (spec, resolved config, env id, config hash); ``result`` an
    experiment.RunResult (curve, parameters, summary).
    """
    files = {"curve.csv": format_curve(result.curve).encode(), "policy.npz": policy_bytes(result.parameters)}
    for name, data in files.items():
        atomic_write_bytes(folder / name, data)
    commit, dirty = code_state or git_state(CODE_PATHS)      # a sweep passes the state it started from
    problem = get_problem(record["spec"]["problem"])
    meta = {"schema_version": SCHEMA_VERSION, **record,
            "problem": dataclasses.asdict(problem), **result.summary,
            "n_tests": len(result.curve), "versions": package_versions(),
            "git_commit": commit, "git_dirty": dirty, "host": socket.gethostname(),
            "cores": os.cpu_count(), "cpu": cpu_description(), "platform": platform.platform(),
            "started_at": started.isoformat(timespec="seconds"), "wall_time_s": wall_time,
            "command": command, "digests": {name: sha256_hex(data) for name, data in files.items()}}
    atomic_write_bytes(folder / "run.json", run_json_bytes(meta))
