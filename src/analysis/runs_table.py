"""Sec. VI: load and validate the run folders in data/, and the one table of runs the analysis reads.

The runs table is read from data/ only: this module never trains and imports no algorithm. A run folder is
one that holds a run.json; anything unreadable (a corrupt run.json, a curve.csv with missing columns
or rows that do not parse) is reported by path and skipped, and the rest is still used.

``python src/tabulate_runs.py`` writes data/results/runs.csv: one row per complete run (RUNS_COLUMNS, documented
column by column in data/README.md), in a stable order and with stable bytes; a reviewer loads it with
``pandas.read_csv``, and the verdicts (src/analysis/claims.py) are computed from it (read_runs_table).
"""
from __future__ import annotations

import argparse
import csv
import io
import json
import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import pandas as pd

from runs.folders import (
    DIGEST_MANIFEST,
    RunFolderError,
    check_run,
    compute_seconds,
    format_manifest,
    manifest_entry,
    read_curve_rows,
    read_manifest,
    sha256_hex,
)
from runs.paths import REPO_ROOT
from runs.profiles import PROFILES

DATA = REPO_ROOT / "data"
PAPER_PROTOCOL = {"steps": 5_000_000, "eval_every": 10_000, "runs": 30}
"""Sec. V-C: what a group of runs must have to be labelled the paper's protocol."""
REQUIRED_COLUMNS = ("samples", "eval_return_mean", "best_return_mean", "eval_returns")
FINAL_EPISODES = 100
"""Sec. V-C: the final performance is the mean of the last FINAL_EPISODES test episodes."""


class CellKey(NamedTuple):
    """The runs that form one Table II cell at one budget."""

    problem: str
    algo: str
    preset: str
    profile: str
    steps: int
    """Training samples per run."""


@dataclass(frozen=True)
class Run:
    """One complete run, as read from its folder."""

    folder: Path
    meta: dict[str, Any]
    """run.json's content."""
    samples: np.ndarray
    eval_return_mean: np.ndarray
    best_return_mean: np.ndarray
    best_samples: np.ndarray | None = None
    """Per test, the samples at which the best-so-far policy it tested was found (None where not read)."""

    @property
    def key(self) -> CellKey:
        """The cell the run belongs to (its problem, algo, preset, profile and samples per run)."""
        spec = self.meta["spec"]
        return CellKey(spec["problem"], spec["algo"], spec["preset"], spec["profile"], int(spec["steps"]))

    @property
    def steps(self) -> int:
        return int(self.meta["spec"]["steps"])

    @property
    def seed(self) -> int:
        return int(self.meta["spec"]["seed"])

    @property
    def final_performance(self) -> float:
        return float(self.meta["final_performance"])

    @property
    def best_changes_in_final_tests(self) -> int:
        """How often the best-so-far policy changed during the tests of the final performance (the last
        FINAL_EPISODES test episodes): 0 where one policy held throughout, so that the paper's measure (those tests
        of the best policy so far) is what best_policy_retest estimates on fresh episodes."""
        if self.best_samples is None:
            return 0
        per_test = int(self.meta["spec"]["eval_episodes"])
        last = self.best_samples[-math.ceil(FINAL_EPISODES / per_test):]
        return len(np.unique(last)) - 1

    @property
    def best_policy_retest(self) -> float:
        """Mean return of the best-so-far policy on fresh episodes at the end of the run (nan if not re-tested)."""
        value = self.meta.get("best_policy_retest_mean")
        return float("nan") if value is None else float(value)

    @property
    def cell(self) -> str:
        """The cell's name: its folder below the results root, profile/problem/algo-preset[-overrides]."""
        spec = self.meta["spec"]
        tag = "".join(f"-{k}{v}" for k, v in sorted(spec.get("overrides", {}).items()))
        return f"{spec['profile']}/{spec['problem']}/{spec['algo']}-{spec['preset']}{tag}"


def curve_area(samples: np.ndarray, returns: np.ndarray) -> float:
    """Mean test return over training: the area under the learning curve (trapezoid rule) divided by the samples
    it spans (Fig. 3's curve summarised by one number)."""
    return float(np.trapezoid(returns, samples) / (samples[-1] - samples[0]))


class Curve(NamedTuple):
    """A run's curve.csv as arrays, one entry per test."""

    samples: np.ndarray
    eval_return_mean: np.ndarray
    best_return_mean: np.ndarray
    best_samples: np.ndarray | None
    """None where a curve.csv lacks the column (the synthetic runs of the tests)."""


def read_curve(folder: Path, rows: list[dict[str, str]] | None = None) -> Curve:
    """A run folder's curve.csv (``rows``: folders.read_curve_rows, read here if not given); ValueError naming the
    file if a row is cut short."""
    rows = read_curve_rows(folder) if rows is None else rows
    if not rows or any(c not in rows[0] for c in REQUIRED_COLUMNS):
        raise ValueError(f"curve.csv lacks one of the columns {', '.join(REQUIRED_COLUMNS)}")
    if any(r[c] is None for r in rows for c in REQUIRED_COLUMNS):
        raise ValueError(f"{folder / 'curve.csv'} has a row cut short")
    samples, eval_return_mean, best_return_mean = (np.array([float(r[c]) for r in rows])
                                                   for c in ("samples", "eval_return_mean", "best_return_mean"))
    best_samples = (np.array([float(r["best_samples"]) for r in rows])
                    if all(r.get("best_samples") is not None for r in rows) else None)
    return Curve(samples, eval_return_mean, best_return_mean, best_samples)


def read_run(folder: Path) -> Run:
    """A complete run, checked: its files are those its run.json records (folders.check_digests), and curve.csv
    agrees with run.json (test rows, the last test at the run's samples, the final performance = the mean of the
    last 100 test episodes, Sec. V-C). ValueError (or RunFolderError) naming the file and what differs."""
    meta = json.loads((folder / "run.json").read_text())
    for key in ("spec", "config", "final_performance", "final_performance_best", "versions"):
        if key not in meta:
            raise ValueError(f"run.json has no {key!r}")
    rows = read_curve_rows(folder)
    check_run(folder, meta, rows)
    return Run(folder, meta, *read_curve(folder, rows))


def load_runs(root: Path = DATA) -> tuple[list[Run], list[tuple[Path, str]]]:
    """Every complete run below ``root``, and (folder, reason) for every folder that could not be read.

    A run found twice (the same config hash, e.g. committed data and a local rerun of the same profile:
    same config and seed give the same results) counts once.
    """
    runs, problems, seen = [], [], set()
    for meta in sorted(Path(root).rglob("run.json")):
        try:
            run = read_run(meta.parent)
        except (OSError, ValueError, KeyError, TypeError, RunFolderError) as err:
            problems.append((meta.parent, f"{type(err).__name__}: {err}"))
            continue
        identity = run.meta.get("config_hash", str(meta.parent))
        if identity not in seen:
            seen.add(identity)
            runs.append(run)
    return runs, problems


def add_data_arguments(parser: argparse.ArgumentParser, profile: bool = True) -> None:
    """The generators' shared flags: where the run folders are, and optionally one profile only."""
    parser.add_argument("--data", type=Path, default=DATA, help="folder searched for run folders")
    parser.add_argument("--skip-bad-runs", action="store_true",
                        help="go on without run folders that fail their checks (digests, curve.csv against "
                             "run.json), listing them, instead of stopping")
    if profile:
        parser.add_argument("--profile", help="use only runs of this profile")


def is_table_run(run: Run) -> bool:
    """A run of a Table II cell: its preset's settings (no overrides) and a reported profile.

    Runs with overridden settings (the matched-settings control, the authors'-switch ablation) and runs of
    a control profile are read by their own scripts, never mixed into a preset's cell.
    """
    profile = PROFILES.get(run.key.profile)
    return not run.meta["spec"].get("overrides") and (profile is None or profile.reported)


def report_problems(problems: list[tuple[Path, str]], skip_bad: bool) -> None:
    """Name every run folder that failed its checks on stderr; unless ``skip_bad``, stop the stage with a non-zero
    exit (SystemExit) so that no table is made without them unnoticed."""
    for folder, reason in problems:
        print(f"{'skipped' if skip_bad else 'bad run'} {folder}: {reason}", file=sys.stderr)
    if problems and not skip_bad:
        raise SystemExit(f"error: {len(problems)} run folder{'s' * (len(problems) != 1)} failed their checks "
                         "(above); fix or move them, or pass --skip-bad-runs to go on without them")


def load_runs_reporting(root: Path, profile: str | None = None, skip_bad: bool = False) -> list[Run]:
    """The Table II runs (is_table_run) of load_runs, optionally only one profile's; a folder that fails its
    checks stops the stage (report_problems) unless ``skip_bad``."""
    runs, problems = load_runs(root)
    report_problems(problems, skip_bad)
    return [r for r in runs if is_table_run(r) and (profile is None or r.key.profile == profile)]


def no_runs_message(root: Path, profile: str | None = None) -> str:
    return (f"error: no complete runs under {root}" + (f" for profile {profile}" if profile else "")
            + "; train some first (./run_all.sh train)")


def publish(text: str, path: Path) -> None:
    """Print a generated table and write it to ``path``."""
    print(text)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)


def group_runs(runs: list[Run]) -> dict[CellKey, list[Run]]:
    """Runs grouped by cell (CellKey), seeds sorted."""
    groups: dict[CellKey, list[Run]] = {}
    for run in runs:
        groups.setdefault(run.key, []).append(run)
    return {k: sorted(v, key=lambda r: r.meta["spec"]["seed"]) for k, v in sorted(groups.items())}


def is_paper_budget(group: list[Run]) -> bool:
    """True when every run has Sec. V-C's 5M samples, tested every 10,000 samples (however many runs)."""
    return all(r.steps == PAPER_PROTOCOL["steps"] and r.meta["spec"]["eval_every"] == PAPER_PROTOCOL["eval_every"]
               for r in group)


def is_paper_protocol(group: list[Run]) -> bool:
    """True only for >= 30 runs of 5M samples tested every 10,000 samples (Sec. V-C)."""
    return len(group) >= PAPER_PROTOCOL["runs"] and is_paper_budget(group)


PaperTable2 = dict[tuple[str, str], tuple[float, float]]
"""The paper's Table II: (algo, problem) -> (mean, std) over its 30 runs (read_paper_table2)."""


def read_paper_table2(path: Path = DATA / "paper" / "table2_final_performance.csv") -> PaperTable2:
    """The paper's Table II: (algo, problem) -> (mean, std)."""
    with open(path) as f:
        rows = csv.DictReader(line for line in f if not line.startswith("#"))
        return {(r["algorithm"], r["problem"]): (float(r["mean"]), float(r["std"])) for r in rows}


FIGURE_MIN_RUNS = 3
"""A group with fewer runs yields to a shorter-budget group that has this many (a band needs a few seeds)."""


def largest_groups(groups: dict[CellKey, list[Run]]) -> dict[CellKey, list[Run]]:
    """Per (problem, algorithm, preset) only the group with the most samples per run (then the most runs),
    among groups of at least FIGURE_MIN_RUNS runs where the cell has one (a 5M campaign cell with one seed
    so far does not replace a 5-seed short-budget cell)."""
    best: dict[tuple[str, str, str], tuple[CellKey, tuple[bool, int, int]]] = {}
    for key, group in groups.items():
        cell, size = (key.problem, key.algo, key.preset), (len(group) >= FIGURE_MIN_RUNS, key.steps, len(group))
        if cell not in best or size > best[cell][1]:
            best[cell] = (key, size)
    return {key: groups[key] for key, _ in sorted(best.values())}


def describe_groups(groups: dict[CellKey, list[Run]]) -> str:
    """A one-line label of what the data is: per profile and budget, the seeds per cell and samples per run,
    e.g. "profile claims (2-5 seeds per cell, 5,000,000 samples per run)"."""
    seeds_per_cell: dict[tuple[str, int], set[int]] = {}
    for key, group in groups.items():
        seeds_per_cell.setdefault((key.profile, key.steps), set()).add(len(group))
    parts = []
    for (profile, steps), counts in sorted(seeds_per_cell.items()):
        low, high = min(counts), max(counts)
        count = f"{low} seed{'s' * (low != 1)}" if low == high else f"{low}-{high} seeds per cell"
        parts.append(f"profile {profile} ({count}, {steps:,} samples per run)")
    return "; ".join(parts) if parts else "no runs"


RUNS_CSV = DATA / "results" / "runs.csv"
RUNS_COLUMNS = ("cell", "profile", "problem", "algo", "preset", "overrides", "seed", "steps", "eval_every",
                "eval_episodes", "n_tests", "final_performance", "final_performance_best", "best_policy_retest_mean",
                "curve_area", "compute_seconds", "learner", "commit", "config_hash", "cpu", "blas_cores",
                "best_changes_in_final_tests")
"""The runs table's columns (data/README.md says what each means)."""


def runs_table(runs: list[Run]) -> pd.DataFrame:
    """One row per run (RUNS_COLUMNS), sorted by cell then seed. ``overrides`` is the spec's overrides as
    sorted-key JSON ("{}" for none); ``best_policy_retest_mean`` is nan where a run was not re-tested."""
    rows = []
    for run in runs:
        spec = run.meta["spec"]
        rows.append({
            "cell": run.cell, "profile": spec["profile"], "problem": spec["problem"], "algo": spec["algo"],
            "preset": spec["preset"], "overrides": json.dumps(spec.get("overrides", {}), sort_keys=True),
            "seed": int(spec["seed"]), "steps": int(spec["steps"]), "eval_every": int(spec["eval_every"]),
            "eval_episodes": int(spec["eval_episodes"]), "n_tests": len(run.samples),
            "final_performance": run.final_performance,
            "final_performance_best": float(run.meta["final_performance_best"]),
            "best_policy_retest_mean": run.best_policy_retest,
            "curve_area": curve_area(run.samples, run.eval_return_mean),
            "compute_seconds": compute_seconds(run.meta),
            "learner": str(run.meta["config"].get("learner", "reference")),
            "commit": str(run.meta.get("git_commit", "unknown")), "config_hash": str(run.meta.get("config_hash", "")),
            "cpu": str(run.meta.get("cpu", "unrecorded")),
            "blas_cores": ";".join(run.meta.get("blas_cores", ["unrecorded"])),
            "best_changes_in_final_tests": run.best_changes_in_final_tests,
        })
    table = pd.DataFrame(rows, columns=list(RUNS_COLUMNS))
    return table.sort_values(["cell", "seed"], kind="stable").reset_index(drop=True)


def format_runs_table(table: pd.DataFrame) -> str:
    """runs.csv's text: floats in shortest round-trip form (repr), so the same runs give the same bytes."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(RUNS_COLUMNS)
    for row in table.itertuples(index=False):
        writer.writerow([repr(float(v)) if isinstance(v, float) else v for v in row])
    return out.getvalue()


NUMERIC_RUNS_COLUMNS = ("seed", "steps", "eval_every", "eval_episodes", "n_tests", "final_performance",
                        "final_performance_best", "best_policy_retest_mean", "curve_area", "compute_seconds",
                        "best_changes_in_final_tests")


def sealed_manifest(root: Path, problems: list[tuple[Path, str]], table_path: Path) -> str:
    """The digest manifest (folders.DIGEST_MANIFEST) the tables stage writes below ``root``: the SHA-256 of every
    run.json it read (a run new to it is sealed as it is), the seal already there of every run it refused (kept, so
    an edited run stays refused when the stage runs again), and the runs table's (written below ``root``)."""
    manifest, refused = (Path(root) / DIGEST_MANIFEST).absolute(), {Path(folder).absolute() for folder, _ in problems}
    old, entries = read_manifest(manifest), {}
    for meta in sorted(Path(root).rglob("run.json")):
        entry = manifest_entry(meta.parent)
        if entry is None or entry[0] != manifest:
            continue                                  # a folder not at a run's depth below root
        if meta.parent.absolute() not in refused:
            entries[entry[1]] = sha256_hex(meta.read_bytes())
        elif entry[1] in old:
            entries[entry[1]] = old[entry[1]]
    if Path(table_path).absolute().parent == manifest.parent:
        entries[Path(table_path).name] = sha256_hex(Path(table_path).read_bytes())
    return format_manifest(entries)


def check_runs_table(path: Path = RUNS_CSV) -> None:
    """ValueError naming runs.csv when the digest manifest beside it (folders.DIGEST_MANIFEST) records another SHA-256
    for it: edited after the tables stage wrote it from the run folders."""
    try:
        sealed = read_manifest(Path(path).parent / DIGEST_MANIFEST).get(Path(path).name)
    except RunFolderError as err:
        raise ValueError(str(err)) from None
    if sealed is not None and sha256_hex(Path(path).read_bytes()) != sealed:
        raise ValueError(f"{path} is not the runs table {Path(path).parent / DIGEST_MANIFEST} records (its SHA-256 "
                         "differs: edited after python src/tabulate_runs.py wrote it; rerun that)")


def check_runs_table_current(table: pd.DataFrame, runs: list[Run], path: Path = RUNS_CSV) -> None:
    """ValueError naming runs.csv when its runs (cell, seed) are not the complete run folders' ``runs``: a run
    completed, or removed, since the tables stage wrote it, so a page rendered now would not show the data it
    names."""
    listed = set(zip(table["cell"], table["seed"].astype(int), strict=True))
    present = {(run.cell, run.seed) for run in runs}
    if listed != present:
        missing, gone = sorted(present - listed), sorted(listed - present)
        named = [f"{len(missing)} complete run(s) not in it (first: {missing[0][0]} seed {missing[0][1]})"] \
            if missing else []
        named += [f"{len(gone)} listed run(s) without a complete folder (first: {gone[0][0]} seed {gone[0][1]})"] \
            if gone else []
        raise ValueError(f"{path} is not the run folders as they are now: {'; '.join(named)}; rerun python "
                         "src/tabulate_runs.py (./run_all.sh tables)")


def read_runs_table(path: Path = RUNS_CSV) -> pd.DataFrame:
    """runs.csv as written by format_runs_table, checked against its seal (check_runs_table); ValueError naming the
    file if it is empty, its columns are not RUNS_COLUMNS, a numeric column holds text, or a run (cell, seed) appears
    twice."""
    check_runs_table(path)
    try:
        table = pd.read_csv(path, dtype={"overrides": str, "commit": str, "config_hash": str, "cpu": str,
                                         "blas_cores": str},
                            keep_default_na=False, na_values={"best_policy_retest_mean": ["nan"]})
    except pd.errors.EmptyDataError:
        raise ValueError(f"{path}: empty (rerun python src/tabulate_runs.py)") from None
    except pd.errors.ParserError as err:
        raise ValueError(f"{path}: not a runs table ({str(err).splitlines()[0]})") from None
    if tuple(table.columns) != RUNS_COLUMNS:
        raise ValueError(f"{path}: columns {', '.join(table.columns)} are not runs.csv's {', '.join(RUNS_COLUMNS)}")
    for column in NUMERIC_RUNS_COLUMNS:
        if len(table) and not pd.api.types.is_numeric_dtype(table[column]):
            raise ValueError(f"{path}: column {column} holds non-numbers")
    twice = table[table.duplicated(["cell", "seed"], keep=False)]
    if len(twice):
        raise ValueError(f"{path}: {twice['cell'].iloc[0]} seed {twice['seed'].iloc[0]} appears more than once")
    return table
