"""Sec. VI / errata: why the authors' PD-RAC falls short of the paper at 5M on the two pendulums.

Starting from the ``authors`` preset, each of the authors' departures from Table I on the problem (the config
fields where the two presets differ: errata A1-A24) is set back to the ``paper`` preset's value, one switch at a
time, on InvertedDoublePendulum and InvertedPendulum, at the paper's budget (the claims profile: 5M samples, a
5-episode test every 10,000, the best policy re-tested on 100 fresh episodes). With ``--reverse`` the other way: the
``paper`` preset with one switch of the authors' code. The reference arms are the campaign's own runs
(campaign.py): the authors' PD-RAC (and, for ``--reverse``, the paper preset's), so only the switched runs are
trained here.

Per problem and switch, on Table II's measure (the best policy so far, re-tested): the mean ± std over seeds; the
difference from the reference PD-RAC with its 95% Welch interval and Holm-adjusted p over the problem's switches
(and the four-way reading of claims.py: higher / lower / equivalent within 10% / undecided); and whether the switch
closes the gap to the paper's Table II value (the Table II cell rule: TOST within 10% of the paper's mean first,
then Welch against the paper's 30 runs, Holm over the problem's switches). Written to paper/tables/authors_switches.md
and its data authors_switches.json; the tables stage regenerates both from the run folders (``--no-train``).

The 150k-sample snapshot of every algorithm's switches on InvertedPendulum (paper/tables/authors_switches_ip.md) was
made by an earlier version of this script; its command and date are at its top.

    python src/authors_switches.py --max-hours 2 --workers 1     # ./run_all.sh switches --max-hours 2
    python src/authors_switches.py --no-train                    # the table from the run folders as they are
    python src/authors_switches.py --reverse --seeds 0-4 --dry-run
"""
from __future__ import annotations

import dataclasses
import json
import sys
from dataclasses import dataclass

import numpy as np

from algorithms.names import PROBLEM_NAMES
from analysis import stats
from analysis.campaign_plan import arm_spec
from analysis.claims import HEADLINE_MEASURE, cell_row, cell_spreads, json_safe
from analysis.control_runs import (
    budget_spec,
    checked_seeds,
    control_parser,
    dry_run_or_train,
    load_cells,
    p_cell,
    retested,
)
from analysis.judging import adjust_family, compare_arms, equivalence_margin, judge_cells
from analysis.records import Cell, CellStatus, ComparisonStatus, SwitchRow
from analysis.runs_table import PaperTable2, Run, publish, read_paper_table2
from runs.experiment import RunSpec, resolve_config
from runs.folders import RunFolderError
from runs.profiles import CAMPAIGN_PROFILE, PROFILES

PROBLEMS = ("inverted_double_pendulum", "inverted_pendulum")
"""The two pendulums where the authors' PD-RAC falls furthest short of the paper at 5M."""
PROFILE = PROFILES[CAMPAIGN_PROFILE]
ALGO = "pdrac"
DEFAULT_SEEDS = "0-4"
OUTPUT = "authors_switches"
"""paper/tables/<OUTPUT>.md and .json."""
TERMINAL_MASK = "no terminal mask -> mask"
"""The switch that restores the terminal mask (errata E9, E20)."""


@dataclass(frozen=True)
class Switch:
    """One of the authors' departures from Table I, as config fields set together."""

    label: str
    """authors' value -> paper's value, in words."""
    fields: tuple[str, ...]
    """The config fields it sets (errata's A-numbers name them)."""
    reversible: bool = True
    """Whether the paper preset takes it alone (the windowed rule's off-by-one needs the windowed rule)."""


SWITCHES = (
    Switch("sigma e^0.05 -> 1", ("sigma",)),
    Switch("reward normalisation -> raw rewards", ("reward_normalisation",)),
    Switch("learning rates decayed to 0 over 5M -> constant", ("lr_schedule", "schedule_horizon")),
    Switch(TERMINAL_MASK, ("terminal_mask",)),
    Switch("Adam -> plain steps (windowed rule kept)", ("optimizer",), reversible=False),
    Switch("windowed Adam rule -> Eqs. 18-19 on plain steps", ("optimizer", "actor_rule")),
    Switch("window off-by-one -> none", ("window_off_by_one",), reversible=False),
    Switch("critic loss (V-y)^2 -> 0.5 (V-y)^2", ("critic_loss_scale",)),
)
"""PD-RAC's switches on the pendulums, in errata order; one where the presets agree on a problem is skipped there
(InvertedPendulum: the authors' reward normaliser is off for its constant reward)."""


def preset_fields(problem: str, preset: str) -> dict:
    """PD-RAC's resolved config of ``preset`` on ``problem`` as a dict."""
    return dataclasses.asdict(resolve_config(RunSpec(problem=problem, algo=ALGO, preset=preset)))


def switch_overrides(problem: str, switch: Switch, reverse: bool = False) -> dict | None:
    """The overrides of one switch on one problem: the base preset (``authors``, or ``paper`` with ``reverse``)
    with the switch's fields set to the other preset's values; None where the presets agree on them, or where the
    switch does not stand alone on the paper preset."""
    base, other = ("paper", "authors") if reverse else ("authors", "paper")
    if reverse and not switch.reversible:
        return None
    mine, theirs = preset_fields(problem, base), preset_fields(problem, other)
    if all(mine[f] == theirs[f] for f in switch.fields):
        return None
    return {f: theirs[f] for f in switch.fields}


def base_preset(reverse: bool) -> str:
    return "paper" if reverse else "authors"


def switch_cells(seeds, reverse: bool = False) -> dict[tuple[str, str], list[RunSpec]]:
    """(problem, switch label) -> its runs' specs (the claims profile's budget), every switch that applies."""
    cells = {}
    for problem in PROBLEMS:
        for switch in SWITCHES:
            overrides = switch_overrides(problem, switch, reverse)
            if overrides is not None:
                specs = [budget_spec(problem, ALGO, base_preset(reverse), seed, overrides, PROFILE) for seed in seeds]
                for spec in specs:
                    resolve_config(spec)             # a switch the config refuses fails here, before any run
                cells[problem, switch.label] = specs
    return cells


def reference_cells(seeds, reverse: bool = False) -> dict[tuple[str, str], list[RunSpec]]:
    """(problem, "reference") -> the campaign's PD-RAC runs of the base preset (campaign_plan.arm_spec)."""
    return {(problem, "reference"): [arm_spec(problem, (ALGO, base_preset(reverse)), seed) for seed in seeds]
            for problem in PROBLEMS}


def comparisons(loaded: dict[tuple[str, str], list[Run]], paper: PaperTable2, reverse: bool = False) -> list[SwitchRow]:
    """Per problem and switch: its runs against the reference PD-RAC (judging.compare_arms within 10% of the
    reference's mean, Holm over the problem's switches: ahead / behind / equivalent / undecided) and against the
    paper's Table II value, judged as a Table II cell is (claims.cell_row and judging.judge_cells: TOST within 10% of
    its mean first, then Welch against its 30 runs, or the zero-spread rank test for an entry printed ± 0.00; Holm
    over the problem's switches): reproduced / higher / lower / undecided, in ``paper_status``."""
    rows: list[SwitchRow] = []
    for problem in PROBLEMS:
        reference = retested(loaded.get((problem, "reference"), []))
        family: list[SwitchRow] = []
        cells: list[Cell] = []
        for switch in SWITCHES:
            if (problem, switch.label) not in loaded:
                continue
            values = retested(loaded[problem, switch.label])
            margin = equivalence_margin(paper, problem, ALGO, reference, True, False)
            row: SwitchRow = {"problem": problem, "switch": switch.label, "fields": list(switch.fields),
                   "overrides": switch_overrides(problem, switch, reverse), "values": values.tolist(),
                   **compare_arms(values, reference, margin)}
            cells.append(cell_row(problem, ALGO, paper[(ALGO, problem)], values, HEADLINE_MEASURE))
            family.append(row)
        adjust_family(family, f"authors-switches/{problem}/{base_preset(reverse)}")
        judge_cells(cells, f"authors-switches/{problem}/{base_preset(reverse)}/against-paper", cell_spreads)
        for row, cell in zip(family, cells, strict=True):
            row.update({"against_paper": cell, "paper_status": cell["status"], "paper_test": cell.get("test")})
        rows += family
    return rows


CLOSES = {CellStatus.REPRODUCED: "**closes it**", CellStatus.HIGHER: "**overshoots it**", CellStatus.LOWER: "no",
          CellStatus.UNDECIDED: "undecided", CellStatus.NOT_TESTABLE: "-", CellStatus.NOT_RUN: "-"}
"""Whether a switch closes the gap to the paper's value, by its cell verdict against the paper."""
AGAINST_REFERENCE = {ComparisonStatus.AHEAD: "higher", ComparisonStatus.BEHIND: "lower",
                     ComparisonStatus.EQUIVALENT: "equivalent", ComparisonStatus.UNDECIDED: "undecided",
                     ComparisonStatus.NOT_TESTABLE: "-"}
"""A comparison's status, read as the switch against the reference PD-RAC."""


def build(loaded: dict[tuple[str, str], list[Run]], rows: list[SwitchRow], paper: PaperTable2, seeds: list[int],
          reverse: bool, command: str) -> str:
    """The page: per problem the reference PD-RAC, then each switch's row (module docstring)."""
    base = base_preset(reverse)
    kind = "the paper preset plus one of the authors' switches" if reverse else "the authors preset, one switch back"
    lines = [f"# The authors' switches one at a time: PD-RAC at 5M, {kind}", "",
             f"Generated by `{command}` from the run folders: {PROFILE.steps:,} samples per run, seeds "
             f"{', '.join(map(str, seeds))} asked; Table II's measure (the best policy so far, re-tested on 100 "
             f"fresh episodes). The reference: the campaign's PD-RAC under the `{base}` preset, the same seeds. "
             "*vs reference*: the switch's runs minus the reference's, Welch 95% CI, Holm p over the problem's "
             f"switches, equivalent within {stats.EQUIVALENCE_MARGIN:.0%} of the reference's mean. *closes the gap*: "
             "the switch's runs against the paper's Table II value by Table II's cell rule (TOST within "
             f"{stats.EQUIVALENCE_MARGIN:.0%} of the paper's mean first, then Welch against its 30 runs; Holm over "
             "the problem's switches).", ""]
    for problem in PROBLEMS:
        reference = retested(loaded.get((problem, "reference"), []))
        paper_mean, paper_std = paper[(ALGO, problem)]
        ref = f"{np.mean(reference):.1f} ± {np.std(reference, ddof=1):.1f}" if len(reference) > 1 else "-"
        lines += [f"## {PROBLEM_NAMES[problem]}", "",
                  f"Paper (Table II, 30 runs): {paper_mean:.2f} ± {paper_std:.2f}; the reference PD-RAC (`{base}`): "
                  f"{ref} (n = {len(reference)}).", "",
                  "| switch | n | mean ± std | vs reference [95% CI] | Holm p | reading | closes the gap |",
                  "|---|---|---|---|---|---|---|"]
        for row in (r for r in rows if r["problem"] == problem):
            values = np.array(row["values"])
            if len(values) < 2:
                shown = f"{values[0]:.1f}" if len(values) else "-"
                reading = "one run so far (a test needs two)" if len(values) else "not run yet"
                lines.append(f"| {row['switch']} | {len(values)} | {shown} | - | - | {reading} | - |")
                continue
            ci = row.get("ci95") or [float("nan")] * 2
            lines.append(f"| {row['switch']} | {len(values)} | {np.mean(values):.1f} ± {np.std(values, ddof=1):.1f} "
                         f"| {row['diff']:+.1f} [{ci[0]:+.1f}, {ci[1]:+.1f}] | {p_cell(row.get('p_holm'))} | "
                         f"{AGAINST_REFERENCE[row['status']]} | {CLOSES[row['paper_status']]} |")
        lines.append("")
    return "\n".join(lines)


def results_json(rows: list[SwitchRow], reverse: bool) -> str:
    """The page's data (report.py reads it): the base preset and every row."""
    return json.dumps(json_safe({"profile": PROFILE.name, "base_preset": base_preset(reverse), "rows": rows}),
                      indent=1, sort_keys=True) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = control_parser(__doc__ or "", DEFAULT_SEEDS, f"tables/{OUTPUT}.md and .json")
    parser.add_argument("--reverse", action="store_true",
                        help="the paper preset with one of the authors' switches (default: the authors preset "
                             "with one switch set back); writes tables/authors_switches_reverse.*")
    args = parser.parse_args(argv)
    try:
        seeds = checked_seeds(args)
        cells = switch_cells(seeds, args.reverse)
    except ValueError as err:
        parser.error(str(err))
    status = dry_run_or_train(cells, args, f"authors' switches ({base_preset(args.reverse)} preset)",
                              "authors_switches.py")
    if status is not None:
        return status
    try:
        loaded = load_cells({**reference_cells(seeds, args.reverse), **cells}, args.data)
    except (OSError, ValueError, KeyError, RunFolderError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 1
    paper = read_paper_table2()
    rows = comparisons(loaded, paper, args.reverse)
    name = OUTPUT + ("_reverse" if args.reverse else "")
    command = "python src/authors_switches.py --no-train" + (" --reverse" if args.reverse else "")
    tables = args.out_dir / "tables"
    publish(build(loaded, rows, paper, seeds, args.reverse, command), tables / f"{name}.md")
    (tables / f"{name}.json").write_text(results_json(rows, args.reverse))
    return 0


if __name__ == "__main__":
    sys.exit(main())
