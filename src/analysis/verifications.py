"""The ledger of reruns (data/results/verifications.csv): every committed run that `src/verify.py --record` reran
and compared with its shipped files byte for byte, with the machine that made it and the one that reran it: the
evidence behind "a run is a pure function of its spec" (Sec. V-C) across machines.

One row per rerun, appended (never rewritten) under a lock, so two verify processes cannot lose each other's rows. A
row names the shipped run's curve.csv by its SHA-256 (run.json's ``digests``): a record whose run has since changed
is *stale* and counts for nothing. summary() turns the ledger into paper/verdicts.json's ``verifications``, which
the pages render (analysis/render.py); nothing reads a count back out of a page.
"""
from __future__ import annotations

import csv
import datetime as dt
import fcntl
import io
import json
import os
import re
from pathlib import Path

from analysis.runs_table import DATA

VERIFICATIONS_CSV = DATA / "results" / "verifications.csv"
VERIFICATION_COLUMNS = ("run", "curve_sha256", "made_on", "verified_on", "blas_kernel", "code_commit", "verified_at",
                        "result")
"""The ledger's columns: the run folder below the ledger's own folder (profile/problem/cell/seed<N>); the SHA-256 of
the shipped curve.csv that was compared; run.json's ``cpu`` where the run was made (``unrecorded`` for runs from
before it was kept); the CPU that reran it (runs.folders.cpu_description) and the OpenBLAS kernel the rerun used;
the commit of the code that reran it (``-dirty`` when tracked files differed from it); when, in UTC; ``identical``
or ``differs: `` and what differed first (verify.first_difference)."""
UNRECORDED = "unrecorded"
SHA256 = re.compile(r"[0-9a-f]{64}")


def record(run: str, curve_sha256: str, made_on: str, verified_on: str, blas_kernel: str, code_commit: str,
           difference: str | None, when: dt.datetime | None = None) -> dict:
    """One ledger row (VERIFICATION_COLUMNS) for a rerun whose first difference is ``difference`` (None: identical)."""
    when = (when or dt.datetime.now(dt.UTC)).astimezone(dt.UTC)
    return {"run": run, "curve_sha256": curve_sha256, "made_on": made_on or UNRECORDED, "verified_on": verified_on,
            "blas_kernel": blas_kernel, "code_commit": code_commit, "verified_at": when.strftime("%Y-%m-%dT%H:%M:%SZ"),
            "result": "identical" if difference is None else f"differs: {difference}"}


def _checked(row: dict, where: str) -> dict:
    """``row`` if every field is well-formed, else ValueError naming ``where`` and the field."""
    if not row["run"] or Path(row["run"]).is_absolute() or ".." in Path(row["run"]).parts:
        raise ValueError(f"{where}: run {row['run']!r} is not a run folder below data/results")
    if not SHA256.fullmatch(row["curve_sha256"]):
        raise ValueError(f"{where}: curve_sha256 {row['curve_sha256']!r} is not a SHA-256 in hex")
    try:
        dt.datetime.strptime(row["verified_at"], "%Y-%m-%dT%H:%M:%SZ")
    except ValueError:
        raise ValueError(f"{where}: verified_at {row['verified_at']!r} is not a UTC time (YYYY-MM-DDTHH:MM:SSZ)") \
            from None
    if row["result"] != "identical" and not row["result"].startswith("differs: "):
        raise ValueError(f"{where}: result {row['result']!r} is neither 'identical' nor 'differs: ...'")
    if not all(row[name] for name in ("made_on", "verified_on", "blas_kernel", "code_commit")):
        raise ValueError(f"{where}: an empty field ({', '.join(n for n in VERIFICATION_COLUMNS if not row[n])})")
    return row


def parse_ledger(text: str, path: Path) -> list[dict]:
    """The ledger's rows, each checked; ValueError naming the file and line when its header is not
    VERIFICATION_COLUMNS (a foreign file) or a line is truncated, edited or malformed."""
    if not text:
        return []
    if not text.endswith("\n"):
        raise ValueError(f"{path}: its last line is cut off (a write that did not finish); remove that line")
    reader = csv.reader(io.StringIO(text))
    header = next(reader)
    if tuple(header) != VERIFICATION_COLUMNS:
        raise ValueError(f"{path}: not a ledger of reruns (its header is {','.join(header)!r}; expected "
                         f"{','.join(VERIFICATION_COLUMNS)!r})")
    rows = []
    for line, fields in enumerate(reader, start=2):
        if len(fields) != len(VERIFICATION_COLUMNS):
            raise ValueError(f"{path}: line {line} has {len(fields)} fields, not {len(VERIFICATION_COLUMNS)} "
                             "(truncated or edited)")
        rows.append(_checked(dict(zip(VERIFICATION_COLUMNS, fields)), f"{path}: line {line}"))
    return rows


def read_ledger(path: Path = VERIFICATIONS_CSV) -> list[dict]:
    """parse_ledger of the file at ``path``; no file is an empty ledger."""
    try:
        return parse_ledger(path.read_text(), path)
    except FileNotFoundError:
        return []
    except (OSError, UnicodeDecodeError) as err:
        raise ValueError(f"{path}: unreadable ({err})") from None


def format_rows(rows: list[dict], header: bool) -> str:
    """Rows as the ledger's CSV lines (with the header line first if ``header``)."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    if header:
        writer.writerow(VERIFICATION_COLUMNS)
    writer.writerows([[row[name] for name in VERIFICATION_COLUMNS] for row in rows])
    return out.getvalue()


def append(rows: list[dict], path: Path = VERIFICATIONS_CSV) -> None:
    """Append ``rows`` to the ledger under an exclusive lock (flock: a second writer waits), after checking what is
    there (ValueError, nothing written, if it is not a well-formed ledger); flushed to disk before the lock is let
    go. A write cut short (a full disk) leaves the earlier rows intact and a cut-off last line read_ledger names."""
    rows = [_checked(dict(row), f"the row for {row.get('run')!r}") for row in rows]
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "a+", encoding="utf-8") as ledger:
        fcntl.flock(ledger, fcntl.LOCK_EX)
        try:
            ledger.seek(0)
            existing = ledger.read()
            parse_ledger(existing, path)
            ledger.write(format_rows(rows, header=not existing))
            ledger.flush()
            os.fsync(ledger.fileno())
        finally:
            fcntl.flock(ledger, fcntl.LOCK_UN)


def shipped_curve_sha256(folder: Path) -> str | None:
    """The SHA-256 of curve.csv a complete run's run.json records now (None when the folder holds no such run)."""
    try:
        digest = json.loads((folder / "run.json").read_text()).get("digests", {}).get("curve.csv")
    except (OSError, ValueError, AttributeError):
        return None
    return digest if isinstance(digest, str) else None


def summary(rows: list[dict], results_root: Path = VERIFICATIONS_CSV.parent) -> dict:
    """paper/verdicts.json's ``verifications``: each record, marked ``current`` (its curve.csv digest is the one its
    run records now) and ``other_machine`` (made on a recorded CPU other than the one that reran it; None when
    the maker's CPU is unrecorded); and per profile, over the distinct runs with a current record: how many
    were rerun, how many of them always identically, how many differed at least once, how many were rerun
    identically on another machine, and how many were made where run.json does not record the machine."""
    records, per_profile = [], {}
    for row in sorted(rows, key=lambda r: (r["run"], r["verified_at"])):
        current = shipped_curve_sha256(results_root / row["run"]) == row["curve_sha256"]
        other = None if row["made_on"] == UNRECORDED else row["made_on"] != row["verified_on"]
        records.append({**row, "current": current, "other_machine": other})
    for profile in sorted({r["run"].split("/")[0] for r in records}):
        mine = [r for r in records if r["current"] and r["run"].split("/")[0] == profile]
        runs = {r["run"] for r in mine}
        differs = {r["run"] for r in mine if r["result"] != "identical"}
        elsewhere = {r["run"] for r in mine if r["result"] == "identical" and r["other_machine"]} - differs
        per_profile[profile] = {"runs": len(runs), "identical": len(runs - differs), "differs": len(differs),
                                "identical_on_another_machine": len(elsewhere),
                                "maker_unrecorded": len({r["run"] for r in mine if r["made_on"] == UNRECORDED}),
                                "machines": sorted({r["verified_on"] for r in mine})}
    return {"records": records, "stale": sum(not r["current"] for r in records), "per_profile": per_profile}
