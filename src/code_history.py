"""Sec. VI / issue 45: does an earlier state of the authors' code account for a Table II gap?

No log says which commit made Table II (paper/authors_code.md §7). The scripts that launched the authors' 31-seed
cluster runs were last edited on 21 November 2018, and several settings changed after that
(presets.AUTHORS_CODE_2018_11_21). This experiment runs the cells whose gap that state could explain with the code of
that day: on LunarLander, where RAC here is far above the paper's -16.73 under both presets and ARS above its -77.04
with Table I's settings, RAC, ARS and PPO-Linear; on the two pendulums of PD-RAC's largest gaps (InvertedDoublePendulum,
InvertedPendulum), PD-RAC with K = 3. Each is the ``authors`` preset with the overrides of that day
(presets.code_state_overrides), at the paper's budget (the claims profile: 5M samples, a 5-episode test every 10,000,
the best policy re-tested on 100 fresh episodes), seeds 0-4 and, where five left a cell undecided, 5-9 (MORE_SEEDS).
The other cells that state changes (the other Gym problems' competitors, the other Bullet cells' ARS and PPO-Linear)
are not run: a state that does not move these gaps is not Table II's.

Per cell, on Table II's measure (the best policy so far, re-tested): the mean ± std over seeds; against the paper's
Table II value by Table II's cell rule (TOST within 10% of the paper's mean first, then Welch against its 30 runs, or
the zero-spread rank test for an entry printed ± 0.00; Holm over this experiment's cells): reproduced / higher / lower /
undecided, i.e. whether that state closes the gap; and against the campaign's cell of the last commit (the ``authors``
preset, the same seeds; "-" until the campaign has run it): the difference with its 95% Welch interval, Holm over the
cells, equivalent within judging.equivalence_margin (10% of the smaller of the paper's PD-RAC value on the problem and
the last commit's mean: two arms far below the paper's scale are not equivalent within 10% of it). And the matched
control's question asked of that day's code (step_size_comparisons): PD-RAC with K = 3 against the campaign's RAC as
the authors ran it and RAC given PD-RAC's step sizes, which that day's code shares with the last commit. Written to
paper/tables/code_history.md, its data code_history.json and its figure paper/figures/code_history.png/.pdf (each
cell's learning curves, the code of that day beside the last commit); the tables stage regenerates them from the run
folders (``--no-train``).

    python src/code_history.py --max-hours 2 --workers 1     # ./run_all.sh history --max-hours 2
    python src/code_history.py --no-train                    # the table from the run folders as they are
    python src/code_history.py --dry-run
"""
from __future__ import annotations

import json
import math
import sys
from typing import TYPE_CHECKING

import numpy as np

from algorithms.names import ALGORITHM_NAMES, PROBLEM_NAMES
from algorithms.presets import code_state_overrides
from analysis import stats
from analysis.campaign_plan import Arm, arm_name, arm_spec
from analysis.causes import step_size_reading
from analysis.claims import HEADLINE_MEASURE, cell_row, cell_spreads, json_safe
from analysis.control_runs import (
    budget_spec,
    checked_seeds,
    control_parser,
    dry_run_or_train,
    finals,
    load_cells,
    p_cell,
    retested,
    save_figure,
)
from analysis.judging import adjust_family, compare_arms, equivalence_margin, judge_cells
from analysis.plots import Style, algorithm_style, caption, draw_runs, legend_below, panel_title, training_axes
from analysis.records import ArmComparison, Cell, Comparison, HistoryRow
from analysis.runs_table import FIGURE_MIN_RUNS, PaperTable2, Run, publish, read_paper_table2
from runs.experiment import RunSpec, resolve_config
from runs.folders import RunFolderError
from runs.profiles import CAMPAIGN_PROFILE, PROFILES

if TYPE_CHECKING:
    from matplotlib.figure import Figure

CELLS = (("lunar_lander", "rac"), ("lunar_lander", "ars"), ("lunar_lander", "ppo_linear"),
         ("inverted_double_pendulum", "pdrac"), ("inverted_pendulum", "pdrac"))
"""(problem, algorithm) of every cell run with the code of 21 November 2018 (module docstring: why these)."""
PROFILE = PROFILES[CAMPAIGN_PROFILE]
DEFAULT_SEEDS = "0-4"
MORE_SEEDS: dict[str, tuple[int, ...]] = {"inverted_pendulum": (5, 6, 7, 8, 9)}
"""Problem -> seeds its cells add to ``--seeds``: where five seeds left the cell against the paper undecided and the
campaign's arms it is compared with have ten (seeds 5-9, as the campaign's second stage adds them); the cells of
the problem all take them (problem_seeds), so the comparisons stay at the same seeds."""
OUTPUT = "code_history"
"""paper/tables/<OUTPUT>.md and .json."""
FAMILY = "code-history"
"""The Holm families' name stem: one over the cells against the paper, one against the last commit."""


STEP_SIZE_ARMS: dict[str, Arm] = {"rac": ("rac", "authors"), "rac_matched": ("rac", "authors", "matched")}
"""The matched control's RAC arms (matched_control.py's ids -> campaign_plan.ARMS), each compared with PD-RAC under
the code of 21 November 2018 on PDRAC_CELLS' problems, where that code changes neither RAC nor PD-RAC's step sizes
(step_size_cells checks)."""
PDRAC_CELLS = tuple((problem, algo) for problem, algo in CELLS if algo == "pdrac")


def problem_seeds(problem: str, seeds: list[int]) -> list[int]:
    """The seeds of ``problem``'s cells: ``seeds`` and the problem's MORE_SEEDS, in order."""
    return sorted({*seeds, *MORE_SEEDS.get(problem, ())})


def history_cells(seeds: list[int]) -> dict[tuple[str, ...], list[RunSpec]]:
    """(problem, algorithm) -> the runs with the code of 21 November 2018 (the claims profile's budget), at
    problem_seeds."""
    cells: dict[tuple[str, ...], list[RunSpec]] = {}
    for problem, algo in CELLS:
        overrides = code_state_overrides(problem, algo)
        if not overrides:
            raise ValueError(f"{problem} {algo}: the code of 21 November 2018 equals the authors preset there")
        specs = [budget_spec(problem, algo, "authors", seed, overrides, PROFILE)
                 for seed in problem_seeds(problem, seeds)]
        for spec in specs:
            resolve_config(spec)                      # an override the config refuses fails here, before any run
        cells[problem, algo] = specs
    return cells


def chosen_cells(names: str | None) -> list[tuple[str, ...]]:
    """The CELLS named by ``--cells`` (problem/algorithm, comma-separated; every cell without it); ValueError naming
    an unknown one."""
    if not names:
        return list(CELLS)
    known = {f"{problem}/{algo}": (problem, algo) for problem, algo in CELLS}
    unknown = [name for name in names.split(",") if name not in known]
    if unknown:
        raise ValueError(f"--cells: unknown {', '.join(unknown)} (known: {', '.join(known)})")
    return [known[name] for name in names.split(",")]


def ran_seeds(history: dict[tuple[str, ...], list[Run]]) -> dict[tuple[str, ...], list[int]]:
    """(problem, algorithm) -> the seeds of its complete runs with the code of 21 November 2018: the seeds its
    comparisons take from the campaign (the same seeds, so the arms grow together)."""
    return {cell: [run.seed for run in runs] for cell, runs in history.items()}


def last_commit_cells(seeds: dict[tuple[str, ...], list[int]]) -> dict[tuple[str, ...], list[RunSpec]]:
    """(problem, algorithm, "last commit") -> the campaign's runs of the same cell under the ``authors`` preset, at
    the cell's ``seeds`` (ran_seeds)."""
    return {(problem, algo, "last commit"): [arm_spec(problem, (algo, "authors"), seed)
                                             for seed in seeds[problem, algo]]
            for problem, algo in CELLS}


def step_size_cells(seeds: dict[tuple[str, ...], list[int]]) -> dict[tuple[str, ...], list[RunSpec]]:
    """(problem, "rac", arm id) -> the campaign's runs of each STEP_SIZE_ARMS arm on PDRAC_CELLS' problems, at the
    PD-RAC cell's ``seeds`` (ran_seeds). They are
    the code of 21 November 2018's own RAC arms only where that code has the last commit's RAC and PD-RAC's step
    sizes there; ValueError where it does not."""
    cells: dict[tuple[str, ...], list[RunSpec]] = {}
    for problem, algo in PDRAC_CELLS:
        if code_state_overrides(problem, "rac") or {"alpha", "beta"} & set(code_state_overrides(problem, algo)):
            raise ValueError(f"{problem}: the code of 21 November 2018 changes a step size there, so the "
                             "campaign's RAC arms are not that code's")
        for arm_id, arm in STEP_SIZE_ARMS.items():
            cells[problem, "rac", arm_id] = [arm_spec(problem, arm, seed) for seed in seeds[problem, algo]]
    return cells


def step_size_comparisons(loaded: dict[tuple[str, ...], list[Run]], paper: PaperTable2) -> list[ArmComparison]:
    """The matched control's question (E19: is PD-RAC's lead over RAC its step sizes?) asked of the code of 21
    November 2018: per PDRAC_CELLS problem that code's PD-RAC (K = 3) against each STEP_SIZE_ARMS arm, on the current
    policy's final performance (the matched control's measure) and by its rules (matched_control.comparisons): Welch,
    Holm within each arm's family over the problems, TOST within judging.equivalence_margin (directional)."""
    rows: list[ArmComparison] = []
    for arm_id in STEP_SIZE_ARMS:
        family: list[ArmComparison] = []
        for problem, algo in PDRAC_CELLS:
            ours, theirs = finals(loaded.get((problem, algo), [])), finals(loaded.get((problem, "rac", arm_id), []))
            margin = equivalence_margin(paper, problem, arm_id, ours, True, True)
            family.append({"problem": problem, "arm": arm_id, "scale": paper[("pdrac", problem)][0],
                           **compare_arms(ours, theirs, margin)})
        adjust_family(family, f"{FAMILY}/step-sizes/{arm_id}")
        rows += family
    return rows


def comparisons(loaded: dict[tuple[str, ...], list[Run]], paper: PaperTable2) -> list[HistoryRow]:
    """Per cell: its runs against the paper's Table II value (claims.cell_row, judging.judge_cells)
    in ``against_paper`` and ``paper_status``, and against the last commit's runs of the cell (judging.compare_arms
    within judging.equivalence_margin of the last commit's runs; Holm over the cells)."""
    against_last: list[Comparison] = []
    against_paper: list[Cell] = []
    rows: list[HistoryRow] = []
    for problem, algo in CELLS:
        values = retested(loaded.get((problem, algo), []))
        last = retested(loaded.get((problem, algo, "last commit"), []))
        margin = equivalence_margin(paper, problem, algo, last, True, False)
        against_last.append({"problem": problem, **compare_arms(values, last, margin)})
        against_paper.append(cell_row(problem, algo, paper[(algo, problem)], values, HEADLINE_MEASURE))
        rows.append({"problem": problem, "algo": algo, "overrides": code_state_overrides(problem, algo),
                     "values": values.tolist(), "last_commit_values": last.tolist()})
    adjust_family(against_last, f"{FAMILY}/against-last-commit")
    judge_cells(against_paper, f"{FAMILY}/against-paper", cell_spreads)
    for row, last_row, cell in zip(rows, against_last, against_paper, strict=True):
        row.update({"against_last_commit": last_row, "status": last_row["status"], "against_paper": cell,
                    "paper_status": cell["status"]})
    return rows


CLOSES = {"reproduced": "**closes it**", "higher": "no (above)", "lower": "no (below)", "undecided": "undecided",
          "not testable": "-", "not run": "-"}
"""Whether the state of 21 November closes the cell's gap to the paper, by its verdict against the paper."""
AGAINST_LAST = {"ahead": "higher", "behind": "lower", "equivalent": "equivalent", "undecided": "undecided",
                "not testable": "-"}
"""A comparison's status, read as the state of 21 November against the last commit."""


def _spread(values: list[float]) -> str:
    if len(values) < 2:
        return f"{values[0]:.1f}" if values else "-"
    return f"{np.mean(values):.1f} ± {np.std(values, ddof=1):.1f}"


def _more_seeds(seeds: list[int]) -> str:
    """The header's note on MORE_SEEDS (their rule: its docstring), "" where they add none to ``seeds``."""
    extra = {problem: sorted(set(more) - set(seeds)) for problem, more in MORE_SEEDS.items()}
    added = [f"{PROBLEM_NAMES[problem]} also {', '.join(map(str, new))}" for problem, new in extra.items() if new]
    return (f" ({'; '.join(added)}: where five left the cell against the paper undecided and the arms it is compared "
            "with have ten)") if added else ""


def build(rows: list[HistoryRow], step_sizes: list[ArmComparison], paper: PaperTable2, seeds: list[int],
          command: str) -> str:
    """The page: a row per cell (module docstring), then PD-RAC with that day's K against the matched control's RAC
    arms (step_size_comparisons)."""
    margin = f"{stats.EQUIVALENCE_MARGIN:.0%}"
    lines = ["# The authors' code of 21 November 2018: does it account for a Table II gap?", "",
             f"Generated by `{command}` from the run folders: {PROFILE.steps:,} samples per run, seeds "
             f"{', '.join(map(str, seeds))} asked{_more_seeds(seeds)}; Table II's measure (the best policy so far, "
             "re-tested on 100 fresh episodes). Each cell is the `authors` preset with the settings of 21 November "
             "2018, the last edit of the scripts that launched the authors' 31-seed runs (`algorithms/presets.py`: "
             "AUTHORS_CODE_2018_11_21; paper/authors_code.md §7). *last commit*: the campaign's cell under the "
             "`authors` preset, the same seeds (\"-\" until the campaign has run it). *vs last commit*: the "
             f"difference, Welch 95% CI, Holm p over the cells, equivalent within {margin} of the smaller of the "
             "paper's PD-RAC value and the last commit's mean. *closes the gap*: the cell against the "
             f"paper's Table II value by Table II's cell rule (TOST within {margin} of the paper's mean first, then "
             "Welch against its 30 runs; Holm over the cells).", "",
             "| problem | algorithm | settings of 21 November | paper (30 runs) | n | mean ± std | last commit | "
             "vs last commit [95% CI] | Holm p | reading | closes the gap |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    figure = f"![each cell under the code of 21 November 2018 beside the last commit](../figures/{OUTPUT}.png)"
    for row in rows:
        mean, std = paper[(row["algo"], row["problem"])]
        settings = ", ".join(f"{k} {v:g}" for k, v in row["overrides"].items())
        last = row["against_last_commit"]
        ci = last.get("ci95")
        diff = (f"{last['diff']:+.1f} [{ci[0]:+.1f}, {ci[1]:+.1f}]" if ci and None not in ci
                else "-")
        lines.append(f"| {PROBLEM_NAMES[row['problem']]} | {ALGORITHM_NAMES[row['algo']]} | {settings} | "
                     f"{mean:.2f} ± {std:.2f} | {len(row['values'])} | {_spread(row['values'])} | "
                     f"{_spread(row['last_commit_values'])} | {diff} | "
                     f"{p_cell(last.get('p_holm'))} | "
                     f"{AGAINST_LAST[row['status']]} | {CLOSES[row['paper_status']]} |")
    return "\n".join([*lines, "", figure, "", *step_size_section(step_sizes)]) + "\n"


def step_size_section(rows: list[ArmComparison]) -> list[str]:
    """The page's second table: step_size_comparisons, a row per problem and RAC arm."""
    margin = f"{stats.EQUIVALENCE_MARGIN:.0%}"
    lines = ["## PD-RAC with K = 3 against RAC at the same step sizes", "",
             "The matched control's question (E19: does PD-RAC's lead over RAC come from its larger step sizes?), "
             "asked of the code of 21 November 2018. On these problems that day's settings of RAC, and PD-RAC's alpha "
             "and beta, are the last commit's (AUTHORS_CODE_2018_11_21 changes PD-RAC's K there and neither step "
             "size), so the campaign's RAC arms, the same seeds, stand for that day's. Measure: the current policy's "
             "final performance (the mean of the last 100 test episodes), the matched control's; Welch, Holm over the "
             "problems per RAC arm; *equivalent* where TOST (Holm-adjusted, as shown) puts the difference within the "
             f"margin ({margin} of the smaller of the paper's PD-RAC value and this PD-RAC's mean, for RAC with its "
             "own step sizes at most the paper's PD-RAC-RAC lead); *undecided* with its MDD. An arm at the "
             "environment's ceiling (IDP's RAC at PD-RAC's step sizes) cannot be beaten: there the test can show "
             "PD-RAC level with it or behind, not ahead.", "",
             "| problem | PD-RAC, K = 3 | RAC arm | RAC arm's runs | PD-RAC minus RAC [95% CI] | Holm p | "
             "TOST Holm p (margin) | reading |", "|---|---|---|---|---|---|---|---|"]
    order = [problem for problem, _ in PDRAC_CELLS]
    for row in sorted(rows, key=lambda r: order.index(r["problem"])):      # a problem's arms together
        arm = arm_name(STEP_SIZE_ARMS[row["arm"]])
        if "mean" not in row:
            lines.append(f"| {PROBLEM_NAMES[row['problem']]} | n = {row['n'][0]} | {arm} | n = {row['n'][1]} | - | - "
                         "| - | not testable (fewer than two runs a side) |")
            continue
        ci = row["ci95"]
        tost = (f"{p_cell(row['p_tost_holm'])} (±{row['margin']:.1f})" if row.get("p_tost_holm") is not None
                else "-")
        reading = step_size_reading(row)
        lines.append(f"| {PROBLEM_NAMES[row['problem']]} | {row['mean'][0]:.1f} ± {row['std'][0]:.1f} "
                     f"({row['n'][0]}) | {arm} | {row['mean'][1]:.1f} ± "
                     f"{row['std'][1]:.1f} ({row['n'][1]}) | {row['diff']:+.1f} [{ci[0]:+.1f}, {ci[1]:+.1f}] | "
                     f"{p_cell(row.get('p_holm'))} | {tost} | {reading} |")
    return lines


LAST_COMMIT_STYLE: Style = {"color": "0.45", "marker": "x"}
"""The last commit's runs in the figure: grey, dashed, beside the algorithm's own colour for the code of 21 November."""


def make_figure(loaded: dict[tuple[str, ...], list[Run]], paper: PaperTable2) -> Figure:
    """A panel per cell (CELLS, three to a row): the test return over training of its runs with the code of 21
    November 2018 (the algorithm's colour, solid) and of the last commit (grey, dashed), the mean over seeds with its
    95% percentile-bootstrap band (plots.draw_runs), and the paper's Table II value as a dotted line. A panel without
    runs says so."""
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    ncols = 3
    nrows = math.ceil(len(CELLS) / ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(13, 3.4 * nrows + 1.6), squeeze=False)
    for ax, (problem, algo) in zip(axes.flat, CELLS, strict=False):
        arms: tuple[tuple[tuple[str, ...], Style, str, str], ...] = (
            ((problem, algo), algorithm_style(algo), "-", "history"),
            ((problem, algo, "last commit"), LAST_COMMIT_STYLE, "--", "last commit"))
        counts = []
        for k, (key, style, linestyle, gid) in enumerate(arms):
            group = loaded.get(key, [])
            counts.append(len(group))
            if group:
                n_tests = min(len(r.samples) for r in group)
                draw_runs(ax, group[0].samples[:n_tests], np.array([r.eval_return_mean[:n_tests] for r in group]),
                          style, linestyle=linestyle, gid=gid, stagger=k)
        ax.axhline(paper[(algo, problem)][0], color="k", ls=":", lw=1.0, gid="paper")
        if not any(counts):
            ax.text(0.5, 0.5, "no runs yet", transform=ax.transAxes, ha="center", va="center", color="0.4")
        panel_title(ax, f"{PROBLEM_NAMES[problem]}, {ALGORITHM_NAMES[algo]} (runs: {counts[0]} / {counts[1]})",
                    width=50)
        training_axes(ax, PROFILE.steps)
    for ax in list(axes.flat)[len(CELLS):]:
        ax.set_visible(False)
    legend_below(fig, {"the authors' code of 21 November 2018 (solid, in the algorithm's colour; runs: the first "
                       "number)":
                       Line2D([], [], color="0.1", ls="-", lw=1.3),
                       "its last commit (the `authors` preset)":
                       Line2D([], [], color=LAST_COMMIT_STYLE["color"], marker=LAST_COMMIT_STYLE["marker"], ls="--",
                              mfc="none", lw=1.3),
                       "the paper's Table II value": Line2D([], [], color="k", ls=":", lw=1.0)}, ncol=3)
    top = caption(fig, "The authors' code of 21 November 2018 (the last edit of their 31-seed scripts; E23) beside "
                  f"its last commit, {PROFILE.steps:,} samples per run: the current policy's test return (one "
                  f"{PROFILE.eval_episodes}-episode test every {PROFILE.eval_every:,} samples), mean over seeds, "
                  "shaded its 95% percentile bootstrap interval, the seeds as thin lines where a cell has fewer than "
                  f"{FIGURE_MIN_RUNS}; dotted: the paper's Table II value.", fontsize=9)
    fig.tight_layout(rect=(0, 0.7 / fig.get_figheight(), 1, 1 - top))
    return fig


def results_json(rows: list[HistoryRow], step_sizes: list[ArmComparison]) -> str:
    """The page's data (report.py reads it): the cells' rows and the step-size comparisons."""
    return json.dumps(json_safe({"profile": PROFILE.name, "date": "2018-11-21", "rows": rows,
                                 "step_sizes": step_sizes}), indent=1, sort_keys=True) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = control_parser(__doc__ or "", DEFAULT_SEEDS, f"tables/{OUTPUT}.md and .json")
    parser.add_argument("--cells", help="train only these cells, comma-separated problem/algorithm (e.g. "
                                        "inverted_pendulum/pdrac; default: every cell); the page has them all")
    args = parser.parse_args(argv)
    try:
        seeds = checked_seeds(args)
        cells = history_cells(seeds)
        chosen = chosen_cells(args.cells)
    except ValueError as err:
        parser.error(str(err))
    status = dry_run_or_train({cell: specs for cell, specs in cells.items() if cell in chosen}, args,
                              "the authors' code of 21 November 2018", "code_history.py")
    if status is not None:
        return status
    try:
        history = load_cells(cells, args.data)
        ran = ran_seeds(history)
        loaded = {**load_cells({**last_commit_cells(ran), **step_size_cells(ran)}, args.data), **history}
    except (OSError, ValueError, KeyError, RunFolderError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 1
    paper = read_paper_table2()
    rows, step_sizes = comparisons(loaded, paper), step_size_comparisons(loaded, paper)
    tables = args.out_dir / "tables"
    publish(build(rows, step_sizes, paper, seeds, "python src/code_history.py --no-train"), tables / f"{OUTPUT}.md")
    (tables / f"{OUTPUT}.json").write_text(results_json(rows, step_sizes))
    save_figure(make_figure(loaded, paper), args.out_dir / "figures", OUTPUT)
    return 0


if __name__ == "__main__":
    sys.exit(main())
