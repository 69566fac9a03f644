"""Rerun committed runs and check them against the shipped files byte for byte (Sec. V-C: a run is a pure
function of its spec).

Each run is rerun from its run.json's spec into a temporary folder (src/sweep.py, so exactly as the shipped run was
made) and compared with the shipped run: curve.csv and policy.npz to the byte, and run.json's results (final
performance, best policy's, re-test, tests). One line per run: ``identical``, or ``differs`` naming the file and
the first differing row (curve.csv) or array (policy.npz). Exit 1 on any difference.

    python src/verify.py                                            # a default sample: a few minutes on 2 cores
    python src/verify.py data/results/medium/lunar_lander/pdrac-paper/seed0
    python src/verify.py --cell claims/inverted_pendulum/pdrac-authors   # every seed of a cell (5M runs: slow)
"""
from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

import numpy as np

from experiment import RunSpec
from names import ALGORITHM_IDS
from records import RunFolderError, compute_seconds, read_policy, run_folder
from results import DATA
from sweep import run_sweep

RESULT_KEYS = ("final_performance", "final_performance_best", "final_performance_episodes", "n_tests",
               "best_policy_retest_mean", "best_policy_retest_std", "best_policy_retest_episodes")
"""run.json's results a rerun must reproduce exactly (the rest is provenance: times, host, commit)."""
DEFAULT_SAMPLE = tuple(f"medium/inverted_pendulum/{algo}-paper/seed0" for algo in ALGORITHM_IDS) + (
    "quick/mountain_car/pdrac-paper/seed0",)
"""The default sample below data/results: one medium run per algorithm and a quick one."""


def spec_of(folder: Path) -> RunSpec:
    """The spec a shipped run records in its run.json (RunFolderError naming the file if it has none)."""
    try:
        return RunSpec(**json.loads((folder / "run.json").read_text())["spec"])
    except (OSError, ValueError, KeyError, TypeError) as err:
        raise RunFolderError(f"{folder / 'run.json'}: no readable spec ({type(err).__name__}: {err})") from None


def first_difference(shipped: Path, rerun: Path) -> str | None:
    """None if the two run folders agree, else what differs first: a file and its row or array, or a result."""
    for name in ("curve.csv", "policy.npz"):
        a, b = (shipped / name).read_bytes(), (rerun / name).read_bytes()
        if a == b:
            continue
        if name == "curve.csv":
            rows_a, rows_b = a.decode().splitlines(), b.decode().splitlines()
            row = next((i for i, (x, y) in enumerate(zip(rows_a, rows_b)) if x != y), min(len(rows_a), len(rows_b)))
            return f"curve.csv differs first at row {row} (of {len(rows_a)} shipped, {len(rows_b)} rerun)"
        try:
            pa, pb = read_policy(shipped / name), read_policy(rerun / name)
        except RunFolderError as err:
            return f"policy.npz differs: {err}"
        if list(pa) != list(pb):
            return f"policy.npz differs in its keys or their order ({', '.join(pa)} vs {', '.join(pb)})"
        key = next((k for k in pa if pa[k].dtype != pb[k].dtype or not np.array_equal(pa[k], pb[k])), None)
        return f"policy.npz differs first in {key}" if key else "policy.npz differs in its bytes (arrays equal)"
    meta_a, meta_b = (json.loads((folder / "run.json").read_text()) for folder in (shipped, rerun))
    key = next((k for k in RESULT_KEYS if meta_a.get(k) != meta_b.get(k)), None)
    return None if key is None else f"run.json's {key} differs ({meta_a.get(key)} shipped, {meta_b.get(key)} rerun)"


def verify(folders: list[Path], workers: int, show_progress: bool = True) -> list[tuple[Path, str | None]]:
    """(shipped folder, first difference or None) for every folder, rerun into a temporary folder."""
    specs = [spec_of(folder) for folder in folders]
    with tempfile.TemporaryDirectory(prefix="pdrac-verify-") as tmp:
        unique = list({run_folder(Path(tmp), spec): spec for spec in specs}.values())   # one rerun per spec
        done = dict(zip((run_folder(Path(tmp), spec) for spec in unique),
                        run_sweep(unique, Path(tmp), workers, command=["verify.py"], show_progress=show_progress)))
        results = []
        for folder, spec in zip(folders, specs):
            outcome = done[run_folder(Path(tmp), spec)]
            if outcome.status != "complete":
                results.append((folder, f"the rerun {outcome.status}: {outcome.message}"))
            else:
                results.append((folder, first_difference(folder, run_folder(Path(tmp), spec))))
    return results


def chosen_folders(args: argparse.Namespace) -> list[Path]:
    """The run folders asked for (RUN_FOLDER..., --cell's seeds, or DEFAULT_SAMPLE), each a complete run."""
    if args.cell:
        folders = sorted((args.data / args.cell).glob("seed*"), key=lambda f: int(f.name[len("seed"):]))
        folders = [f for f in folders if (f / "run.json").exists()]
        if not folders:
            raise RunFolderError(f"no complete run of cell {args.cell!r} under {args.data}")
    else:
        folders = [Path(f) for f in args.folders] or [args.data / name for name in DEFAULT_SAMPLE]
    for folder in folders:
        if not (folder / "run.json").exists():
            raise RunFolderError(f"{folder} is not a complete run folder (no run.json)")
    return folders


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], epilog=__doc__.split("\n\n")[-1],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("folders", nargs="*", help="run folders to verify (default: a sample, see below)")
    parser.add_argument("--cell", help="every complete seed of this cell, e.g. medium/lunar_lander/pdrac-paper")
    parser.add_argument("--data", type=Path, default=DATA / "results", help="root of the shipped run folders")
    parser.add_argument("--workers", type=int, default=2, help="parallel reruns (default 2)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    if args.workers < 1:
        parser.error(f"--workers must be >= 1, got {args.workers}")
    try:
        folders = chosen_folders(args)
        recorded = sum(compute_seconds(json.loads((f / "run.json").read_text())) for f in folders)
        workers = min(args.workers, len(folders))
        plural = "s" * (len(folders) != 1)
        print(f"verifying {len(folders)} run{plural}: {recorded:,.0f} core-seconds as recorded where they were made, "
              f"about {recorded / workers / 60:.1f} min on {workers} worker{'s' * (workers != 1)} at that pace (this "
              "machine may be 3-4x faster or slower)", flush=True)
        results = verify(folders, args.workers, show_progress=not args.quiet)
    except RunFolderError as err:
        print(f"error: {err}", file=sys.stderr)
        return 1
    for folder, difference in results:
        print(f"{folder}: " + ("identical" if difference is None else f"DIFFERS: {difference}"))
    differing = sum(difference is not None for _, difference in results)
    print(f"{len(results) - differing} of {len(results)} runs identical to the shipped files")
    return 1 if differing else 0


if __name__ == "__main__":
    sys.exit(main())
