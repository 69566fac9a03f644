"""Issue 48 §2: the step-size finding checked on a second simulator, gymnasium's MuJoCo pendulums, at 5M.

At 5M samples on Bullet's InvertedDoublePendulum, RAC given PD-RAC's step sizes beats the authors' PD-RAC (the
5M matched control, tables/matched_control_claims.md). Is that the algorithms or the simulator? The same three
arms under the ``authors`` preset on MuJoCo's InvertedPendulum-v5 and InvertedDoublePendulum-v5 (problems not in
the paper, the Bullet pendulums' hyper-parameters: errata E22), at the claims profile's budget (5M samples, a
5-episode test every 10,000, the best policy so far re-tested on 100 fresh episodes), seeds 0-4:

  * ``pdrac``        PD-RAC as the authors ran it;
  * ``rac``          RAC as the authors ran it (its own, 6x smaller alpha and beta);
  * ``rac_matched``  RAC with PD-RAC's alpha and beta (campaign_plan.matched_overrides).

The runs are the campaign's arms (campaign_plan.arm_spec) on the two problems, under data/results/claims. Per
problem and arm the mean ± std of Table II's measure (the best policy so far, re-tested) and of the current
policy's final performance; per measure, PD-RAC against each RAC arm by claims.py's rules (Welch, Holm over the
two problems of each comparison, TOST within 10% of our PD-RAC's mean: the paper has no MuJoCo values; ahead /
behind / equivalent / undecided with the minimum detectable difference), beside the 5M Bullet matched control's
reading of the same comparison on the same pendulum (tables/matched_control_claims.json, on the final
performance). Written to paper/tables/mujoco_control.md, its data mujoco_control.json and its figure
paper/figures/mujoco_control.png/.pdf (the three arms' learning curves, Bullet and MuJoCo side by side per task);
the tables stage regenerates all three from the run folders (``--no-train``), a page that says "not run yet"
before any run.

    python src/mujoco_control.py --dry-run                       # the 30 runs and their projected core-hours
    python src/mujoco_control.py --max-hours 2 --workers 1       # ./run_all.sh mujoco --max-hours 2 --workers 1
    python src/mujoco_control.py --no-train                      # the table from the run folders as they are
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from algorithms.names import PROBLEM_NAMES
from algorithms.registry import PROBLEM_REGISTRY
from analysis.campaign_plan import PROFILE, arm_name, arm_spec
from analysis.claims import Stage, json_safe
from analysis.control_runs import checked_seeds, control_parser, dry_run_or_train, load_cells, p_cell, save_figure
from analysis.judging import UNDECIDED, adjust_family, compare_arms, equivalence_margin
from analysis.plots import (
    CONTROL_ARM_STYLES,
    caption,
    draw_runs,
    legend_below,
    panel_title,
    seeds_range,
    training_axes,
)
from analysis.records import Comparison, MeasuredComparison, PairedComparison
from analysis.runs_table import FIGURE_MIN_RUNS, PaperTable2, Run, publish, read_paper_table2
from analysis.stats import EQUIVALENCE_MARGIN
from runs.experiment import RunSpec
from runs.folders import RunFolderError
from runs.profiles import projected_core_hours

BULLET_TWINS = {"mujoco_inverted_pendulum": "inverted_pendulum",
                "mujoco_inverted_double_pendulum": "inverted_double_pendulum"}
"""The two MuJoCo problems, each with the Bullet problem of the same task (whose matched control it is read beside)."""
PROBLEMS = tuple(BULLET_TWINS)
ARMS = {"pdrac": ("pdrac", "authors"), "rac": ("rac", "authors"), "rac_matched": ("rac", "authors", "matched")}
"""Arm id (the 5M matched control's, tables/matched_control_claims.json) -> its campaign arm (campaign_plan.ARMS)."""
REFERENCE = "pdrac"
"""The arm each RAC arm is compared with."""
COMPARED = ("rac", "rac_matched")
"""The RAC arms, in the page's order."""
COMPARISON_LABELS = {"rac": "RAC as run", "rac_matched": "RAC with PD-RAC's step sizes"}
MEASURES = {"best_policy_retest": "the best policy so far, re-tested (Table II's measure)",
            "final_performance": "the current policy's final performance (the Bullet matched control's measure)"}
"""Run attribute -> what it is; the first is the headline."""
BULLET_MEASURE = "final_performance"
"""The measure of the 5M Bullet matched control (matched_control.py compares final performances)."""
BULLET_CONTROL = "matched_control_claims.json"
"""The 5M Bullet matched control's data, in the tables folder."""
BULLET_SEEDS = tuple(range(Stage.TWO.total))
"""The seeds of the Bullet twins' runs the figure draws: the claims campaign's 0-9."""
DEFAULT_SEEDS = "0-4"
OUTPUT = "mujoco_control"
"""paper/tables/<OUTPUT>.md and .json, paper/figures/<OUTPUT>.png and .pdf."""
SIMULATORS = ("Bullet", "MuJoCo")
"""The figure's columns."""


def control_cells(seeds) -> dict[tuple[str, str], list[RunSpec]]:
    """(problem, arm id) -> its runs' specs, one per seed: the campaign's arms at the claims profile's budget."""
    return {(problem, arm): [arm_spec(problem, ARMS[arm], seed) for seed in seeds]
            for problem in PROBLEMS for arm in ARMS}


def bullet_cells() -> dict[tuple[str, str], list[RunSpec]]:
    """(MuJoCo problem, arm id) -> the campaign's runs of that arm on its Bullet twin (BULLET_SEEDS): the 5M matched
    control's cells the figure draws beside the MuJoCo ones."""
    return {(problem, arm): [arm_spec(twin, ARMS[arm], seed) for seed in BULLET_SEEDS]
            for problem, twin in BULLET_TWINS.items() for arm in ARMS}


def solved_threshold(problem: str) -> float:
    """gymnasium's reward threshold of the problem's env (its registry's ``reward_threshold``: 950 for
    InvertedPendulum-v5, 9100 for InvertedDoublePendulum-v5), at or above which a run counts as solving it."""
    import gymnasium as gym

    threshold = gym.spec(PROBLEM_REGISTRY[problem].env_id).reward_threshold
    if threshold is None:
        raise ValueError(f"{problem}: gymnasium registers no reward threshold for it")
    return float(threshold)


def solved_runs(runs: list[Run], problem: str) -> int:
    """How many runs' final performance (the current policy's) is at or above solved_threshold."""
    return int(np.sum(measured(runs, "final_performance") >= solved_threshold(problem)))


def measured(runs: list[Run], measure: str) -> np.ndarray:
    """Each run's value of ``measure`` (a Run attribute), in seed order; a run without it (not re-tested) left out."""
    values = np.array([getattr(r, measure) for r in runs], float)
    return values[np.isfinite(values)]


def comparisons(loaded: dict[tuple[str, str], list[Run]], paper: PaperTable2) -> list[MeasuredComparison]:
    """Per measure and RAC arm, PD-RAC against it on each problem (judging.compare_arms; a Holm family per measure and
    arm over the two problems; TOST within judging.equivalence_margin off the paper's budget: 10% of our PD-RAC's
    mean, the paper having no MuJoCo values): ahead / behind / equivalent / undecided, or not testable below two
    runs a side."""
    rows: list[MeasuredComparison] = []
    for measure in MEASURES:
        for arm in COMPARED:
            family: list[MeasuredComparison] = []
            for problem in PROBLEMS:
                ours = measured(loaded.get((problem, REFERENCE), []), measure)
                theirs = measured(loaded.get((problem, arm), []), measure)
                margin = equivalence_margin(paper, problem, ARMS[arm][0], ours, paper_budget=False, directional=True)
                family.append({"problem": problem, "measure": measure, "arm": arm,
                               **compare_arms(ours, theirs, margin)})
            adjust_family(family, f"mujoco-control/{measure}/{arm}")
            rows += family
    return rows


def bullet_readings(path: Path) -> dict[tuple[str, str], PairedComparison]:
    """(MuJoCo problem, RAC arm) -> the 5M Bullet matched control's comparison on its Bullet twin ({} without the
    file)."""
    if not path.exists():
        return {}
    by_setting = {(row["setting"], row["arm"]): row for row in json.loads(path.read_text())["comparisons"]}
    return {(problem, arm): by_setting[PROBLEM_NAMES[twin], arm] for problem, twin in BULLET_TWINS.items()
            for arm in COMPARED if (PROBLEM_NAMES[twin], arm) in by_setting}


def reading(row: Comparison) -> str:
    """A comparison's status in words, an undecided one with its minimum detectable difference."""
    if row["status"] == UNDECIDED:
        return f"undecided (MDD {row['mdd']:.1f})"
    return row["status"]


def _mean_std(values: np.ndarray) -> str:
    if len(values) == 0:
        return "-"
    if len(values) == 1:
        return f"{values[0]:.1f}"
    return f"{np.mean(values):.1f} ± {np.std(values, ddof=1):.1f}"


def _bullet(row: Comparison | None) -> str:
    if row is None:
        return "-"
    return f"{reading(row)}: {row['diff']:+.1f} (n {row['n'][0]} / {row['n'][1]})"


def build(loaded: dict[tuple[str, str], list[Run]], rows: list[MeasuredComparison],
          bullet: dict[tuple[str, str], PairedComparison], seeds: list[int], core_hours: float, command: str) -> str:
    """The page: the runs per problem and arm, then PD-RAC against each RAC arm per measure (module docstring);
    before any run, "not run yet" with the ``core_hours`` all the runs are projected to take."""
    runs = sum(len(v) for v in loaded.values())
    asked = len(PROBLEMS) * len(ARMS) * len(seeds)
    lines = ["# The step-size finding on MuJoCo: PD-RAC, RAC and RAC with PD-RAC's step sizes at 5M", "",
             f"Generated by `{command}` from the run folders: gymnasium's MuJoCo pendulums "
             f"({' and '.join(PROBLEM_REGISTRY[p].env_id for p in PROBLEMS)}; not in the paper: errata E22, the "
             "Bullet pendulums' hyper-parameters), the `authors` preset, "
             f"{PROFILE.steps:,} samples per run (the {PROFILE.name} profile's budget), seeds "
             f"{', '.join(map(str, seeds))} asked; {runs} of the {asked} runs complete. Arms: "
             + "; ".join(f"`{arm}` {arm_name(spec)}" for arm, spec in ARMS.items()) + ".", ""]
    if not runs:
        lines += [f"**Not run yet.** `./run_all.sh mujoco --max-hours H` trains the {asked} runs (time-boxed, "
                  f"resumable): about {core_hours:,.1f} core-hours projected from "
                  "profiles.TRAINING_SAMPLES_PER_SECOND.", ""]
    lines += ["## Runs", "", f"Mean ± std over seeds; the best policy so far re-tested on "
              f"{PROFILE.best_retest_episodes} fresh episodes, and the current policy's final performance (the mean "
              "of the last 100 test episodes).", "",
              "| problem | arm | n | best so far, re-tested | final performance | solved: runs whose final performance "
              "reaches gymnasium's reward threshold |", "|---|---|---|---|---|---|"]
    for problem in PROBLEMS:
        for arm, spec in ARMS.items():
            cell = loaded.get((problem, arm), [])
            lines.append(f"| {PROBLEM_NAMES[problem]} | {arm_name(spec)} | {len(cell)} | "
                         f"{_mean_std(measured(cell, 'best_policy_retest'))} | "
                         f"{_mean_std(measured(cell, 'final_performance'))} | "
                         + (f"{solved_runs(cell, problem)} of {len(cell)} (≥ {solved_threshold(problem):g})"
                            if cell else "-") + " |")
    lines.append("")
    lines += ["## PD-RAC against each RAC arm", "",
              "*PD-RAC − RAC*: the difference of the means with its 95% Welch interval; *Holm p*: Welch's p "
              "adjusted over the two problems of the comparison (per measure); *TOST*: equivalence within "
              f"{EQUIVALENCE_MARGIN:.0%} of our PD-RAC's mean (the margin; the paper has no MuJoCo values), "
              "Holm-adjusted likewise; *reading*: PD-RAC ahead, behind, equivalent or undecided (with the minimum "
              "detectable difference, MDD). *Bullet*: the 5M matched control's reading of the same comparison on "
              "the Bullet pendulum of the same task (tables/matched_control_claims.md, on the final performance, "
              "with its own margin: PD-RAC − RAC, n a side).", ""]
    for measure, label in MEASURES.items():
        bullet_column = measure == BULLET_MEASURE
        lines += [f"### On {label}", "",
                  "| problem | PD-RAC against | n | PD-RAC − RAC [95% CI] | Holm p | TOST Holm p (margin) | reading |"
                  + (" Bullet |" if bullet_column else ""),
                  "|---|---|---|---|---|---|---|" + ("---|" if bullet_column else "")]
        for row in (r for r in rows if r["measure"] == measure):
            problem, arm = row["problem"], row["arm"]
            n = " / ".join(map(str, row["n"]))
            if row["status"] == "not testable":
                cells = [n, "-", "-", "-", "not run yet" if not any(row["n"]) else "not testable"]
            else:
                ci = row["ci95"]
                margin = f"{p_cell(row.get('p_tost_holm'))} ({row['margin']:.1f})" if row["p_tost"] is not None else "-"
                cells = [n, f"{row['diff']:+.1f} [{ci[0]:+.1f}, {ci[1]:+.1f}]", p_cell(row.get("p_holm")), margin,
                         f"**{reading(row)}**"]
            if bullet_column:
                cells.append(_bullet(bullet.get((problem, arm))))
            lines.append(f"| {PROBLEM_NAMES[problem]} | {COMPARISON_LABELS[arm]} | " + " | ".join(cells) + " |")
        lines.append("")
    lines += [f"![the three arms on Bullet and on MuJoCo](../figures/{OUTPUT}.png)", ""]
    return "\n".join(lines)


def make_figure(loaded: dict, bullet: dict):
    """Per task (a row: InvertedPendulum, InvertedDoublePendulum) the three arms' test return over training on Bullet
    (left: the campaign's runs, the 5M matched control's) and on MuJoCo (right): the mean over seeds with its 95%
    percentile-bootstrap band (plots.draw_runs: within the seeds' returns), the arms in the matched control's
    styles; each panel has its own y-axis (MuJoCo's InvertedDoublePendulum scores far below Bullet's, a flat line
    on a shared axis), which the caption says. A panel without runs says so. ``loaded`` and ``bullet`` map
    (MuJoCo problem, arm id) -> runs."""
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    fig, axes = plt.subplots(len(PROBLEMS), len(SIMULATORS), figsize=(11, 3.6 * len(PROBLEMS) + 1.8),
                             squeeze=False)
    entries: dict[str, Line2D] = {}
    for row, problem in zip(axes, PROBLEMS, strict=True):
        for ax, simulator, runs in zip(row, SIMULATORS, (bullet, loaded), strict=True):
            counts = []
            for k, (arm, spec) in enumerate(ARMS.items()):
                group = runs.get((problem, arm), [])
                if not group:
                    continue
                style = CONTROL_ARM_STYLES[arm]
                n_tests = min(len(r.samples) for r in group)
                draw_runs(ax, group[0].samples[:n_tests], np.array([r.eval_return_mean[:n_tests] for r in group]),
                          style, linestyle=style["linestyle"], gid=arm, stagger=k)
                entries.setdefault(arm_name(spec), Line2D([], [], color=style["color"], marker=style["marker"],
                                                          ls=style["linestyle"], mfc="none", lw=1.3))
                counts.append(len(group))
            if not counts:
                ax.text(0.5, 0.5, "no runs yet", transform=ax.transAxes, ha="center", va="center", color="0.4")
            task = PROBLEM_NAMES[BULLET_TWINS[problem]]
            panel_title(ax, f"{task}, {simulator}" + (f" ({seeds_range(counts)} per arm)" if counts else ""),
                        width=60)
            training_axes(ax, PROFILE.steps)
    if entries:
        legend_below(fig, entries, ncol=3)
    top = caption(fig, f"The step-size finding on two simulators: the authors' PD-RAC, RAC as they ran it and RAC "
                  f"with PD-RAC's step sizes, authors preset, {PROFILE.steps:,} samples per run. Left: Bullet "
                  "(pybullet-envs-gymnasium; the 5M matched control's runs); right: MuJoCo (gymnasium v5; not in the "
                  "paper, errata E22); each panel on its own y scale. Curves: the current policy's test return (one "
                  f"{PROFILE.eval_episodes}-episode test every {PROFILE.eval_every:,} samples), mean over seeds, "
                  "shaded its 95% percentile bootstrap interval; the seeds as thin lines where a cell has fewer than "
                  f"{FIGURE_MIN_RUNS}.", fontsize=9)
    fig.tight_layout(rect=(0, 0.7 / fig.get_figheight(), 1, 1 - top))
    return fig


def results_json(loaded: dict[tuple[str, str], list[Run]], rows: list[MeasuredComparison], seeds: list[int]) -> str:
    """The page's data: the setting, every cell's values by measure and every comparison."""
    cells = []
    for problem in PROBLEMS:
        for arm in ARMS:
            runs = loaded.get((problem, arm), [])
            cells.append({"problem": problem, "arm": arm, "seeds": [r.meta["spec"]["seed"] for r in runs],
                          **{measure: measured(runs, measure).tolist() for measure in MEASURES},
                          "solved_threshold": solved_threshold(problem), "solved_runs": solved_runs(runs, problem)})
    record = {"profile": PROFILE.name, "preset": "authors", "steps": PROFILE.steps, "seeds": seeds, "cells": cells,
              "comparisons": rows,
              "bullet_twins": [{"problem": p, "bullet": twin} for p, twin in BULLET_TWINS.items()],
              "arm_labels": {arm: arm_name(spec) for arm, spec in ARMS.items()}}
    return json.dumps(json_safe(record), indent=1, sort_keys=True, allow_nan=False) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = control_parser(__doc__ or "", DEFAULT_SEEDS, f"tables/{OUTPUT}.md and .json")
    args = parser.parse_args(argv)
    try:
        seeds = checked_seeds(args)
    except ValueError as err:
        parser.error(str(err))
    cells = control_cells(seeds)
    status = dry_run_or_train(cells, args, "MuJoCo control", "mujoco_control.py")
    if status is not None:
        return status
    try:
        loaded, bullet = load_cells(cells, args.data), load_cells(bullet_cells(), args.data)
    except (OSError, ValueError, KeyError, RunFolderError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 1
    rows = comparisons(loaded, read_paper_table2())
    tables = args.out_dir / "tables"
    all_specs = [spec for specs in cells.values() for spec in specs]
    page = build(loaded, rows, bullet_readings(tables / BULLET_CONTROL), seeds, projected_core_hours(all_specs),
                 "python src/mujoco_control.py --no-train")
    publish(page, tables / f"{OUTPUT}.md")
    (tables / f"{OUTPUT}.json").write_text(results_json(loaded, rows, seeds))
    import matplotlib
    matplotlib.use("Agg")
    save_figure(make_figure(loaded, bullet), args.out_dir / "figures", OUTPUT)
    return 0


if __name__ == "__main__":
    sys.exit(main())
