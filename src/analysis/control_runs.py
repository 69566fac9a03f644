"""What the control experiments share (matched_control.py, rho_k_sweep.py): their cells' runs read from
the run folders their specs name, the paired-by-seed difference, and a figure written as PNG and PDF.

A control experiment is a set of cells, each a list of RunSpecs (one per seed) of the ``control`` profile
(profiles.py); its runs stay out of Table II's cells (runs_table.is_table_run) and are read here.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Hashable
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

import numpy as np

from analysis import stats
from analysis.runs_table import Run, read_run
from runs.batch import SweepOptions, print_plan, resumable_line, run_sweep
from runs.cli import parse_seeds
from runs.experiment import DEFAULT_OUT, RunSpec
from runs.folders import RunFolderError, run_folder
from runs.paths import REPO_ROOT
from runs.profiles import Profile

if TYPE_CHECKING:
    from matplotlib.figure import Figure

SPEC_FIELDS = ("problem", "algo", "preset", "seed", "steps", "overrides")
"""The fields of a run.json spec that must equal the control's spec for the run to count."""
CellId = TypeVar("CellId", bound=Hashable)
"""A control's name for one of its cells (a tuple, a Setting and arm, ...): what its runs are loaded under."""


def load_cells(cells: dict[CellId, list[RunSpec]], data: Path) -> dict[CellId, list[Run]]:
    """Cell -> its complete runs (seed order of the specs); a folder holding another spec is refused."""
    loaded: dict[CellId, list[Run]] = {}
    for key, specs in cells.items():
        runs = []
        for spec in specs:
            folder = run_folder(data, spec)
            if not (folder / "run.json").exists():
                continue
            run = read_run(folder)
            recorded = {k: run.meta["spec"].get(k) for k in SPEC_FIELDS}
            expected = json.loads(json.dumps({k: getattr(spec, k) for k in SPEC_FIELDS}))   # as run.json holds it
            if recorded != expected:
                raise ValueError(f"{folder}/run.json records {recorded}, not the control's {expected}")
            runs.append(run)
        loaded[key] = runs
    return loaded


def finals(runs: list[Run]) -> np.ndarray:
    return np.array([r.final_performance for r in runs])


def retested(runs: list[Run]) -> np.ndarray:
    """Table II's measure of each run: the best policy so far, re-tested on fresh episodes (runs without it left
    out)."""
    values = np.array([r.best_policy_retest for r in runs], float)
    finite: np.ndarray = values[np.isfinite(values)]
    return finite


def p_cell(p: float | None) -> str:
    """A p value in a control page's table cell: 2 significant digits, "< 1e-4" below that, "-" for none."""
    return "-" if p is None or not math.isfinite(p) else "< 1e-4" if p < 1e-4 else f"{p:.2g}"


def mean_ci(values: np.ndarray) -> tuple[float, float, float]:
    """(mean, low, high): the 95% t-interval of the mean (nan bounds below two values)."""
    values = np.asarray(values, float)
    if len(values) == 0:
        return float("nan"), float("nan"), float("nan")
    return (float(np.mean(values)), *stats.t_interval(values))


def paired_finals(a: list[Run], b: list[Run]) -> tuple[np.ndarray, np.ndarray]:
    """The final performances of the seeds both cells have, in a's order: (a's, b's)."""
    by_seed = {r.meta["spec"]["seed"]: r.final_performance for r in b}
    pairs = [(r.final_performance, by_seed[r.meta["spec"]["seed"]]) for r in a if r.meta["spec"]["seed"] in by_seed]
    return np.array([p[0] for p in pairs]), np.array([p[1] for p in pairs])


def paired_difference(a: list[Run], b: list[Run]) -> tuple[int, float, float, float]:
    """(pairs, mean of a - b over the seeds both cells have, its 95% paired t-interval)."""
    ours, theirs = paired_finals(a, b)
    return (len(ours), *mean_ci(ours - theirs))


def save_figure(fig: Figure, folder: Path, name: str) -> None:
    """``name``.png and ``name``.pdf in ``folder`` (the PDF without a creation date: stable bytes)."""
    folder.mkdir(parents=True, exist_ok=True)
    for ext in ("png", "pdf"):
        fig.savefig(folder / f"{name}.{ext}", dpi=110, metadata={"CreationDate": None} if ext == "pdf" else None)


def budget_spec(problem: str, algo: str, preset: str, seed: int, overrides: dict[str, float],
                profile: Profile) -> RunSpec:
    """A RunSpec of ``profile``'s budget (a profiles.Profile)."""
    return RunSpec(problem=problem, algo=algo, preset=preset, seed=seed, steps=profile.steps,
                   eval_every=profile.eval_every, eval_episodes=profile.eval_episodes,
                   best_retest_episodes=profile.best_retest_episodes, profile=profile.name, overrides=overrides)


def add_arguments(parser: argparse.ArgumentParser, default_seeds: str, outputs: str) -> None:
    """The command-line flags every control experiment has."""
    parser.add_argument("--seeds", default=default_seeds, help="seeds of every cell, e.g. 0-4 or 0,3,7")
    parser.add_argument("--no-train", action="store_true", help="only read the runs already in --data")
    parser.add_argument("--workers", type=int, default=2, help="parallel runs when training")
    parser.add_argument("--max-hours", type=float, help="time box for training (see sweep.py --max-hours)")
    parser.add_argument("--data", type=Path, default=DEFAULT_OUT, help="root of the run folders")
    parser.add_argument("--out-dir", type=Path, default=REPO_ROOT / "paper", help=f"{outputs} go here")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def checked_seeds(args: argparse.Namespace) -> list[int]:
    """The seeds of ``--seeds``; ValueError naming the flag on bad --seeds, --workers or --max-hours."""
    if args.workers < 1:
        raise ValueError(f"--workers must be >= 1, got {args.workers}")
    if args.max_hours is not None and not args.max_hours > 0:
        raise ValueError(f"--max-hours must be > 0, got {args.max_hours}")
    return parse_seeds(args.seeds)


def train_missing(cells: dict[Any, list[RunSpec]], args: argparse.Namespace, label: str, script: str) -> bool:
    """Run every cell's runs not yet complete in --data, seed-major (a time box leaves whole seeds);
    False (failures named on stderr) if any run failed."""
    specs = sorted((spec for group in cells.values() for spec in group), key=lambda s: s.seed)
    print_plan(f"{label}, seeds {args.seeds}", specs, args.data, args.workers, False)
    outcomes = run_sweep(specs, args.data, SweepOptions(args.workers, command=(script, *sys.argv[1:]),
                                                        show_progress=not args.quiet, max_hours=args.max_hours))
    resumable = resumable_line(outcomes, args.data)
    if resumable:
        print(resumable)
    failed = [o for o in outcomes if o.status == "failed"]
    for o in failed:
        print(f"  failed {run_folder(args.data, o.spec)}: {o.message}", file=sys.stderr)
    return not failed


def control_parser(doc: str, default_seeds: str, outputs: str) -> argparse.ArgumentParser:
    """A 5M control experiment's command line: its docstring's first paragraph as the description and its last (the
    usage lines) as the epilog, the flags every control has (add_arguments) and --dry-run."""
    parser = argparse.ArgumentParser(description=doc.split("\n\n")[0], epilog=doc.split("\n\n")[-1],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    add_arguments(parser, default_seeds, outputs)
    parser.add_argument("--dry-run", action="store_true", help="print the runs to train and stop")
    return parser


def dry_run_or_train(cells: dict[Any, list[RunSpec]], args: argparse.Namespace, label: str,
                     script: str) -> int | None:
    """--dry-run: the runs the cells need, seed-major, printed (exit status 0); otherwise, unless --no-train, train
    the missing ones (train_missing; exit status 1 if one failed). None: go on to the tables."""
    if args.dry_run:
        print_plan(f"{label}, seeds {args.seeds}", sorted((s for group in cells.values() for s in group),
                                                          key=lambda s: s.seed), args.data, args.workers, True)
        return 0
    if not args.no_train and not train_missing(cells, args, label, script):
        return 1
    return None


def load_or_explain(cells: dict[CellId, list[RunSpec]], data: Path, what: str,
                    how: str) -> dict[CellId, list[Run]] | None:
    """load_cells, or None with the reason on stderr (a foreign folder, or no runs at all yet)."""
    try:
        loaded = load_cells(cells, data)
    except (OSError, ValueError, KeyError, RunFolderError) as err:
        print(f"error: {err}", file=sys.stderr)
        return None
    if not any(loaded.values()):
        print(f"error: no runs of {what} under {data}; train them with {how}", file=sys.stderr)
        return None
    return loaded
