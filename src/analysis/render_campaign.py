"""The claims campaign's section of REPORT.md, from its run folders: the runs per stage and cell, and the shape of
the learning curves (where one algorithm's seed-mean curve is ahead of another's); campaign_plan.py holds the
plan it renders."""
from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from algorithms.names import PROBLEM_NAMES
from analysis.campaign_plan import (
    ARMS,
    PROBLEMS,
    PROFILE,
    Arm,
    arm_name,
    arm_spec,
    cell_id,
)
from analysis.claims import Stage
from analysis.records import Verdicts
from analysis.runs_table import FIGURE_MIN_RUNS, Run, curve_area, read_paper_table2, read_run
from runs.folders import RunFolderError, run_folder
from runs.paths import REPO_ROOT

FIG3_CLAIMS = REPO_ROOT / "paper" / "figures" / "fig3_claims.png"
"""Fig. 3 drawn from the campaign's runs (src/fig3_curves.py writes it beside fig3.png)."""


SeedCurve = tuple[NDArray[Any], NDArray[Any]]
"""One run's learning curve: (samples, mean test return) at each test."""


def _campaign_runs(root: Path) -> Iterator[tuple[str, Arm, int, Run]]:
    """(problem, arm, seed, run) of every run of stage one or two complete under ``root`` (runs_table.read_run)."""
    for problem in PROBLEMS:
        for arm in ARMS:
            for seed in Stage.ONE.seeds + Stage.TWO.seeds:
                folder = run_folder(root, arm_spec(problem, arm, seed))
                if (folder / "run.json").exists():
                    try:
                        yield problem, arm, seed, read_run(folder)
                    except (OSError, ValueError, KeyError, TypeError, RunFolderError):
                        continue                       # a run that fails its checks: the loaders name it


def campaign_finals(root: Path) -> dict[tuple[str, Arm], dict[int, float]]:
    """(problem, arm) -> {seed: final performance} of the campaign's runs complete under ``root``."""
    finals: dict[tuple[str, Arm], dict[int, float]] = {(p, a): {} for p in PROBLEMS for a in ARMS}
    for problem, arm, seed, run in _campaign_runs(root):
        finals[problem, arm][seed] = run.final_performance
    return finals


def campaign_curves(root: Path) -> dict[tuple[str, Arm], dict[int, SeedCurve]]:
    """(problem, arm) -> {seed: (samples, mean test return)}: the learning curves (curve.csv) of the campaign's
    runs complete under ``root``, one entry per test."""
    curves: dict[tuple[str, Arm], dict[int, SeedCurve]] = {(p, a): {} for p in PROBLEMS for a in ARMS}
    for problem, arm, seed, run in _campaign_runs(root):
        curves[problem, arm][seed] = (run.samples, run.eval_return_mean)
    return curves


def _values(values: list[float]) -> str:
    return ", ".join(f"{v:.1f}" for v in values)


CURVE_COMPARISONS = ((("pdrac", "paper"), ("rac", "paper")), (("pdrac", "authors"), ("rac", "authors")),
                     (("pdrac", "paper"), ("ars", "paper")), (("pdrac", "authors"), ("ars", "paper")),
                     (("pdrac", "paper"), ("ppo_linear", "paper")))
"""Sec. VI-A reads Fig. 3: PD-RAC's curve "clearly better than RAC" and above ARS "on all six problems" (each preset
of PD-RAC against RAC of the same preset and the paper preset's ARS); PPO-Linear ("competitive" on some) last."""


def _curve_comparison(ours: dict[int, SeedCurve], theirs: dict[int, SeedCurve]) -> str:
    """One problem's cell of the curve table (two arms' {seed: (samples, returns)}): the difference of the mean
    curve areas and the shares of tests at which the seed-mean curve is ahead and behind."""
    areas_ours = [curve_area(*curve) for curve in ours.values()]
    areas_theirs = [curve_area(*curve) for curve in theirs.values()]
    n_tests = min(len(returns) for _, returns in (*ours.values(), *theirs.values()))
    mean_ours = np.mean([returns[:n_tests] for _, returns in ours.values()], axis=0)
    mean_theirs = np.mean([returns[:n_tests] for _, returns in theirs.values()], axis=0)
    ahead, behind = float(np.mean(mean_ours > mean_theirs)), float(np.mean(mean_ours < mean_theirs))
    diff = float(np.mean(areas_ours) - np.mean(areas_theirs))
    return f"{diff:+.1f} (ahead at {ahead:.0%}, behind at {behind:.0%} of tests; n = {len(ours)}/{len(theirs)})"


def curve_shape_section(curves: dict[tuple[str, Arm], dict[int, SeedCurve]]) -> list[str]:
    """How Fig. 3's 5M curves differ, described (the tests of Sec. VI-A's claims on the curve areas are in the
    claims table, from paper/verdicts.json): per comparison and problem the difference of the curve areas
    (runs_table.curve_area, mean over seeds) and the shares of tests where the seed-mean curve is ahead and behind."""
    head = [PROBLEM_NAMES[p] for p in PROBLEMS]
    lines = ["Per problem: PD-RAC's curve area (its mean test return over the 5M samples) minus the competitor's, "
             "the shares of tests at which PD-RAC's seed-mean curve is ahead and behind (the rest are ties, e.g. both "
             "at InvertedPendulum's 1000), and the seeds on each side. Whether a difference is significant, "
             "equivalent or neither: REPORT.md's claims (measure *curve area*).", "",
             "| comparison | " + " | ".join(head) + " |", "|---|" + "---|" * len(head)]
    for ours, theirs in CURVE_COMPARISONS:
        cells = [_curve_comparison(curves[p, ours], curves[p, theirs]) if curves[p, ours] and curves[p, theirs]
                 else "-" for p in PROBLEMS]
        lines.append(f"| {arm_name(ours)} vs {arm_name(theirs)} | " + " | ".join(cells) + " |")
    ars = curves["mountain_car", ("ars", "paper")]
    if ars:
        returns = np.concatenate([r for _, r in ars.values()])
        low, high = float(returns.min()) + 0.0, float(returns.max()) + 0.0      # + 0.0: no "-0"
        lines += ["", f"ARS on Mountain Car (the paper's footnote 3: its curve \"overlaps with X-axis\", final 0): "
                  f"our paper-preset ARS's test returns span [{low:.3g}, {high:.3g}] over {len(ars)} "
                  f"seed{'s' * (len(ars) != 1)}."]
    return lines + [""]


def results_section(root: Path, verdicts: Verdicts | None = None) -> list[str]:
    """The campaign's runs for REPORT.md: every cell by seed (stages one and two) beside the paper's Table II, and
    how the 5M curves differ (described; the verdicts on the same runs come from paper/verdicts.json, whose
    ``stage_two`` says how many cells stage two runs)."""
    finals, paper = campaign_finals(root), read_paper_table2()
    one, two = Stage.ONE.seeds, Stage.TWO.seeds
    done = {stage: sum(seed in stage for cell in finals.values() for seed in cell) for stage in (one, two)}
    plan = verdicts.get("stage_two") if verdicts else None
    staged = {c["cell"] for c in (plan["cells"] if plan else []) if c["in_stage_two"]}
    planned = ""
    if staged:                       # stage two counted against its plan, any run outside it named apart
        in_plan = sum(seed in two for (problem, arm), cell in finals.items() if cell_id(problem, arm) in staged
                      for seed in cell)
        outside, done[two] = done[two] - in_plan, in_plan
        planned = (f" of {len(staged) * len(two)} runs (the {len(staged)} cells it runs: stage two's plan, "
                   "below)" + (f" and {outside} outside it" if outside else ""))
    lines = ["## At the paper's budget (5M samples): the claims campaign, run by run", "",
             f"Profile `{PROFILE.name}`: {PROFILE.steps:,} samples per run, a {PROFILE.eval_episodes}-episode test "
             f"every {PROFILE.eval_every:,}; stage one (seeds {one[0]}-{one[-1]}): {done[one]} of "
             f"{len(finals) * len(one)} runs complete; stage two (seeds {two[0]}-{two[-1]}): "
             f"{done[two]}{planned} complete ([PROGRESS.md](../data/results/claims/PROGRESS.md); "
             "`./run_all.sh campaign --seeds 5-9 --max-hours H`). Final performance = mean return of the last 100 "
             "test episodes (Sec. V-C). The verdicts on these runs: [REPORT.md](REPORT.md).", ""]
    if not any(done.values()):
        return lines
    lines += ["| problem | arm | seeds complete | final performance by seed | mean ± std | paper (Table II, 30 runs) |",
              "|---|---|---|---|---|---|"]
    for (problem, arm), cell in finals.items():
        if not cell:
            continue
        values = list(cell.values())
        spread = f"{np.mean(values):.1f} ± {np.std(values, ddof=1):.1f}" if len(values) > 1 else f"{values[0]:.1f}"
        reference = paper.get((arm[0], problem)) if len(arm) == 2 else None
        lines.append(f"| {PROBLEM_NAMES[problem]} | {arm_name(arm)} | {', '.join(map(str, cell))} | {_values(values)} "
                     f"| {spread} | {f'{reference[0]:.1f} ± {reference[1]:.1f}' if reference else '-'} |")
    waiting = [f"{PROBLEM_NAMES[p]} / {arm_name(a)}" for (p, a), cell in finals.items() if not cell]
    if waiting:
        lines += ["", f"No run complete yet in {len(waiting)} cells: {'; '.join(waiting)} (how far their paused runs "
                      "are: PROGRESS.md)."]
    lines += ["", "### The learning curves at 5M samples (Fig. 3, Sec. VI-A)", ""]
    if FIG3_CLAIMS.exists():
        lines += [f"![Fig. 3 at 5M samples](figures/{FIG3_CLAIMS.name}) (`python src/fig3_curves.py`: the campaign's "
                  f"Table II arms, mean over the seeds complete, 95% CI where there are {FIGURE_MIN_RUNS} or more)", ""]
    return lines + curve_shape_section(campaign_curves(root))
