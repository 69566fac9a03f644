"""Sec. V-B, Table I: the hyper-parameters that actually ran (from run.json), beside the paper's Table I.

For every algorithm, preset and problem family found in data/, the resolved config recorded in the
runs' run.json (not retyped values); a cell that differs from the paper's Table I is in bold. Reads
data/ only; writes paper/tables/table1.md.

    python src/table1.py
"""
from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

from algorithms.names import ALGORITHM_NAMES
from analysis.runs_table import DATA, add_data_arguments, load_runs_reporting, no_runs_message, publish
from runs.paths import REPO_ROOT

COLUMNS = {  # Table I column -> the config field of each algorithm that holds it
    "alpha": {"rac": "alpha", "pdrac": "alpha", "ppo_linear": "alpha"},
    "beta": {"rac": "beta", "pdrac": "beta", "ppo_linear": "beta", "ars": "step_size"},
    "gamma": {"rac": "gamma", "pdrac": "gamma", "ppo_linear": "gamma", "ars": "gamma"},
    "rho": {"pdrac": "rho"},
    "K": {"pdrac": "K"},
    "sigma": {"ars": "noise"},
}
EXTRA = {"rac": ("sigma", "optimizer", "lr_schedule", "terminal_mask", "reward_normalisation"),
         "pdrac": ("sigma", "optimizer", "lr_schedule", "actor_rule", "terminal_mask", "reward_normalisation"),
         "ppo_linear": ("sigma", "lr_schedule", "clip", "clip_schedule", "horizon", "reward_normalisation"),
         "ars": ("n_directions", "top_directions", "reward_std_over", "reward_normalisation")}
"""Fields Table I does not list but that differ between the presets."""


def read_paper_table1(path: Path = DATA / "paper" / "table1_hyperparameters.csv") -> dict[str, dict]:
    with open(path) as f:
        return {r["algorithm"]: r for r in csv.DictReader(line for line in f if not line.startswith("#"))}


def _same(ours, paper: str) -> bool:
    if paper == "":
        return ours is None
    try:
        return ours is not None and abs(float(ours) - float(paper)) <= 1e-12 * max(1.0, abs(float(paper)))
    except (TypeError, ValueError):
        return False


def build(runs, paper: dict) -> str:
    configs: dict[tuple[str, str, str], dict] = {}
    for run in runs:
        spec = run.meta["spec"]
        family = run.meta["problem"]["family"]                  # recorded by the run (problems.Problem)
        configs.setdefault((spec["algo"], spec["preset"], family), run.meta["config"])
    lines = ["# Table I: hyper-parameters as run, beside the paper's", "",
             "From the resolved configs in the runs' run.json files; **bold** = differs from the paper's Table I "
             "(N/A there: the field does not exist for that algorithm). Gym = Box2D and classic control, "
             "Bullet = the pendulums.", "",
             "| algorithm | preset | family | " + " | ".join(COLUMNS) + " | other settings |",
             "|---|---|---|" + "---|" * len(COLUMNS) + "---|"]
    for algo in ALGORITHM_NAMES:
        ref = paper.get(algo, {})
        lines.append(f"| {ALGORITHM_NAMES[algo]} | paper's Table I | all | "
                     + " | ".join(ref.get(c, "") or "N/A" for c in COLUMNS) + " | |")
        for (a, preset, family), config in sorted(configs.items()):
            if a != algo:
                continue
            cells = []
            for column, fields in COLUMNS.items():
                value = config.get(fields[algo]) if algo in fields else None
                text = "N/A" if value is None else f"{value:g}" if isinstance(value, float) else str(value)
                cells.append(text if _same(value, ref.get(column, "")) else f"**{text}**")
            other = ", ".join(f"{k}={config[k]:.4g}" if isinstance(config.get(k), float) else f"{k}={config.get(k)}"
                              for k in EXTRA[algo] if k in config)
            lines.append(f"| {ALGORITHM_NAMES[algo]} | {preset} | {family} | " + " | ".join(cells) + f" | {other} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    add_data_arguments(parser, profile=False)
    parser.add_argument("--out", type=Path, default=REPO_ROOT / "paper" / "tables" / "table1.md")
    args = parser.parse_args(argv)
    runs = load_runs_reporting(args.data, skip_bad=args.skip_bad_runs)
    if not runs:
        print(no_runs_message(args.data), file=sys.stderr)
        return 1
    publish(build(runs, read_paper_table1()), args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
