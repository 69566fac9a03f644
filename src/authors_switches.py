"""Sec. V-B / errata: what each switch of the ``authors`` preset does on InvertedPendulum.

For every algorithm: the full ``authors`` preset, then the same with one switch set back to the
``paper`` preset's value (one run family per switch), then the full ``paper`` preset. Each
configuration trains ``--seeds`` runs of ``--steps`` samples (a 5-episode test every 10,000 samples)
and reports the best and the last test return, mean over seeds. Written to
paper/tables/authors_switches_ip.md with the budget, seeds and versions that produced it.

    python src/authors_switches.py                   # 150k samples, seeds 0 1, 2 worker processes
    python src/authors_switches.py --steps 50000 --seeds 0 --workers 1
"""
from __future__ import annotations

import argparse
import dataclasses
import datetime as dt
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from analysis.runs_table import publish
from runs.experiment import RunSpec, resolve_config, run
from runs.folders import package_versions
from runs.paths import REPO_ROOT

PROBLEM = "inverted_pendulum"
TABLE = REPO_ROOT / "paper" / "tables" / "authors_switches_ip.md"
TERMINAL_MASK = "no terminal mask -> mask"
"""The switch that restores the terminal mask (errata E9); campaign.py quotes its PD-RAC row."""

SWITCHES: dict[str, list[tuple[str, tuple[str, ...]]]] = {
    "pdrac": [("step rule: Adam + windowed -> plain steps + Eqs. 18-19", ("optimizer", "actor_rule")),
              ("learning-rate decay -> constant", ("lr_schedule",)),
              (TERMINAL_MASK, ("terminal_mask",)),
              ("sigma e^0.05 -> 1", ("sigma",)),
              ("critic loss (V-y)^2 -> 0.5 (V-y)^2", ("critic_loss_scale",)),
              ("window off-by-one -> none", ("window_off_by_one",))],
    "rac": [("Adam -> plain steps", ("optimizer",)),
            ("step sizes 5e-5/5e-6 -> Table I 3e-4/3e-5", ("alpha", "beta")),
            ("learning-rate decay -> constant", ("lr_schedule",)),
            (TERMINAL_MASK, ("terminal_mask",)),
            ("sigma e^0.05 -> 1", ("sigma",))],
    "ppo_linear": [("step sizes 1e-5 -> Table I 3e-4", ("alpha", "beta")),
                   ("learning-rate decay -> constant", ("lr_schedule",)),
                   ("clip decay -> constant", ("clip_schedule",)),
                   ("sigma e^0.05 -> 1", ("sigma",)),
                   ("value coefficient 1 -> 0.5", ("vf_coef",))],
    "ars": [("step 0.005, noise 0.03 -> Table I 0.025, 0.1", ("step_size", "noise")),
            ("undiscounted score -> gamma 0.99", ("gamma",)),
            ("rollouts capped at 1000 -> env limit", ("rollout_horizon",)),
            ("sigma_R over all 2N -> selected 2b", ("reward_std_over",)),
            ("state stats at every state -> per iteration", ("state_stats_update",))],
}
"""Per algorithm: (label, config fields set back to the paper preset's values)."""


def configurations(algo: str) -> list[tuple[str, str, dict]]:
    """(label, preset, overrides) for the full authors preset, each single revert, and the paper preset."""
    paper = dataclasses.asdict(resolve_config(RunSpec(problem=PROBLEM, algo=algo, preset="paper")))
    rows = [("authors preset", "authors", {})]
    rows += [(f"authors, {label}", "authors", {f: paper[f] for f in fields}) for label, fields in SWITCHES[algo]]
    rows.append(("paper preset", "paper", {}))
    return rows


def _one(args: tuple) -> tuple[str, str, int, float, float]:
    algo, label, preset, overrides, seed, steps = args
    result = run(RunSpec(problem=PROBLEM, algo=algo, preset=preset, seed=seed, steps=steps,
                         eval_every=10_000, eval_episodes=5, profile="authors-switches", overrides=overrides))
    tests = [row["eval_return_mean"] for row in result.curve]
    return algo, label, seed, max(tests), tests[-1]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--steps", type=int, default=150_000, help="training samples per run")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1], help="run seeds")
    parser.add_argument("--algos", nargs="+", default=list(SWITCHES), choices=list(SWITCHES))
    parser.add_argument("--workers", type=int, default=2, help="worker processes")
    parser.add_argument("--out", type=Path, default=TABLE)
    args = parser.parse_args(argv)
    if args.steps < 10_000 or args.workers < 1:
        parser.error("--steps must be >= 10000 and --workers >= 1")
    jobs = [(algo, label, preset, overrides, seed, args.steps)
            for algo in args.algos for label, preset, overrides in configurations(algo) for seed in args.seeds]
    from tqdm import tqdm
    results: dict[tuple[str, str], list[tuple[float, float]]] = {}
    with ProcessPoolExecutor(args.workers) as pool:
        for algo, label, _seed, best, last in tqdm(pool.map(_one, jobs), total=len(jobs), desc="runs",
                                                  file=sys.stderr):
            results.setdefault((algo, label), []).append((best, last))
    versions = package_versions()
    lines = ["# What each `authors` switch does on InvertedPendulum",
             "",
             f"Generated by `python src/authors_switches.py --steps {args.steps} --seeds "
             f"{' '.join(map(str, args.seeds))}` on {dt.date.today().isoformat()}: {args.steps:,} training samples "
             f"per run, seeds {', '.join(map(str, args.seeds))}, a 5-episode deterministic test every 10,000 "
             f"samples (max 1000). gymnasium {versions['gymnasium']}, pybullet {versions['pybullet']}, "
             f"numpy {versions['numpy']}. A short experiment, not the paper's 5M-sample protocol.",
             "",
             "| algorithm | configuration | best test return (mean over seeds) | last test return (mean) "
             "| per seed (best / last) |",
             "|---|---|---|---|---|"]
    for algo in args.algos:
        for label, _, _ in configurations(algo):
            values = results[(algo, label)]
            per_seed = ", ".join(f"{best:.0f} / {last:.0f}" for best, last in values)
            lines.append(f"| {algo} | {label} | {np.mean([b for b, _ in values]):.1f} | "
                         f"{np.mean([last for _, last in values]):.1f} | {per_seed} |")
    publish("\n".join(lines) + "\n", args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
