"""Table II in Markdown from paper/verdicts.json: a row per problem, algorithm and preset with both measures, n,
the difference as a % of the paper's value, the MDD, the verdict and why (REPORT.md's table and the README's
compact one)."""
from __future__ import annotations

from functools import partial
from typing import TypedDict

from algorithms.names import ALGORITHM_NAMES, PAPER_ALGORITHMS, PAPER_PROBLEMS, SHORT_PROBLEM_NAMES
from analysis.causes import (
    history_closes,
    history_findings,
    lunar_lander_note,
    matched_means,
    rescored_shifts,
    switch_findings,
    why,
)
from analysis.records import NO_CONTROLS, Budget, Cell, CellStatus, Controls, Verdicts
from analysis.render import (
    cell_mdd,
    cell_size,
    cell_verdict,
    digits_to_show,
    headline_cells,
    in_percent,
    mean_std,
    number,
    other_cells,
    paper_budgets,
    percent,
    preset_label,
    shown_number,
    table,
)


def _ours(cell: Cell) -> str:
    ours = cell.get("ours")
    if not ours:
        return "-"
    return mean_std(ours, digits_to_show([ours["mean"], ours["std"]]))


def _diff_ci(cell: Cell) -> str:
    """The difference and its unadjusted 95% CI, as a % of the paper's value or in return units (in_percent)."""
    if cell_size(cell) == "-":
        return "-"
    if not in_percent(cell):
        ci = cell.get("ci95")
        return cell_size(cell) + (f" [{ci[0]:+.1f}, {ci[1]:+.1f}]" if ci and None not in ci else "")
    ci_pct = cell.get("ci95_pct")
    return cell_size(cell) + (
        f" [{percent(ci_pct[0], signed=True)}, {percent(ci_pct[1], signed=True)}]" if ci_pct and None not in ci_pct
        else "")


class Table2Row(TypedDict):
    """One problem, algorithm and preset of Table II (table2_rows)."""

    problem: str
    algo: str
    preset: str
    cell: Cell
    """The headline measure's cell."""
    current: Cell | None
    """The same cell on the current policy's measure."""
    why: str
    why_brief: str
    """The why in a few words (causes.why's brief form)."""


def table2_rows(verdicts: Verdicts, controls: Controls | None = None) -> list[Table2Row]:
    """Table II once, as rows: per problem and algorithm of the paper (the verdicts' cells; a problem not in the paper
    has none) and 5M preset the headline cell, the same cell under the other measure and its why (causes.why), with the
    cell under the other preset for the why's numbers."""
    budgets = paper_budgets(verdicts)
    records = controls or NO_CONTROLS
    matched = matched_means(records["matched_control_claims"])
    by_budget = _headline_by_preset(budgets)
    current = {b["preset"]: {(c["problem"], c["algo"]): c for cells in other_cells(b).values() for c in cells}
               for b in budgets}
    shifts = rescored_shifts(records["eval_protocol_rescored"])
    switches = switch_findings(records["authors_switches"])
    history, closed = history_findings(records["code_history"]), history_closes(records["code_history"])
    rows: list[Table2Row] = []
    for problem in PAPER_PROBLEMS:
        problem_means, paper_means = _problem_means(by_budget, problem)
        for algo in PAPER_ALGORITHMS:
            for b in budgets:
                preset = b["preset"]
                cell = by_budget[preset][problem, algo]
                other = next((cells[problem, algo] for p, cells in by_budget.items() if p != preset), None)
                now = current[preset].get((problem, algo))
                why_of = partial(why, cell, preset, other, matched, percent, shown_number, now, problem_means,
                                 paper_means, shifts, switches, history, closed, lambda c: cell_verdict(c, bold=False))
                rows.append({"problem": problem, "algo": algo, "preset": preset, "cell": cell, "current": now,
                             "why": why_of(), "why_brief": why_of(brief=True)})
    return rows


def _headline_by_preset(budgets: list[Budget]) -> dict[str, dict[tuple[str, str], Cell]]:
    """preset -> (problem, algorithm) -> its headline cell (the paper's measure) at the paper's budget."""
    return {b["preset"]: {(c["problem"], c["algo"]): c for c in headline_cells(b)} for b in budgets}


def _problem_means(by_budget: dict[str, dict[tuple[str, str], Cell]],
                   problem: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """(every algorithm's mean on the problem, ours under both presets; the paper's): what a problem-wide why
    quotes."""
    cells = [c for by_cell in by_budget.values() for (p, _), c in by_cell.items() if p == problem]
    return (tuple(c["ours"]["mean"] for c in cells if c.get("ours")),
            tuple(dict.fromkeys(c["paper"]["mean"] for c in cells)))


def lunar_lander_line(verdicts: Verdicts, controls: Controls | None = None) -> list[str]:
    """The note the LunarLander cells' why points to (causes.lunar_lander_note), as a bullet; none without 5M
    LunarLander cells above the paper."""
    budgets = paper_budgets(verdicts)
    by_budget = _headline_by_preset(budgets)
    if not any(c["status"] == CellStatus.HIGHER for cells in by_budget.values() for (p, _), c in cells.items()
               if p == "lunar_lander"):
        return []
    records = controls or NO_CONTROLS
    shifts, history = rescored_shifts(records["eval_protocol_rescored"]), history_findings(records["code_history"])
    note = lunar_lander_note(*_problem_means(by_budget, "lunar_lander"), shifts, history)
    return [f"- **LunarLander**: {note}"]


def cell_table(verdicts: Verdicts, controls: Controls | None = None) -> list[str]:
    """Table II at the paper's 5M samples, every cell under both presets: the paper's value, n, ours under the
    paper's measure (best so far, re-tested) with the difference and its 95% CI as a % of the paper's, the MDD %, the
    verdict, the current policy's mean and verdict beside it, and why."""
    if not paper_budgets(verdicts):
        return ["_No runs at the paper's 5M samples yet (`./run_all.sh campaign --max-hours H`)._"]
    header = ["problem", "algorithm", f"paper ({verdicts['rules']['paper_runs']} runs)", "preset", "n",
              "ours: best so far, re-tested", "difference [95% CI, unadjusted]*", "MDD*", "verdict (Holm)",
              "current policy: ours, verdict", "why"]
    body = []
    for row in table2_rows(verdicts, controls):
        cell, current = row["cell"], row["current"]
        body.append([SHORT_PROBLEM_NAMES[row["problem"]], ALGORITHM_NAMES[row["algo"]], mean_std(cell["paper"], 2),
                     preset_label(row["preset"]), str(cell["n"]), _ours(cell), _diff_ci(cell),
                     cell_mdd(cell), cell_verdict(cell, with_mdd=False),
                     f"{_ours(current)}, {cell_verdict(current, bold=False)}" if current and current.get("ours")
                     else "-", row["why"] or "-"])
    return table(header, body)


def compact_cell_table(verdicts: Verdicts, controls: Controls | None = None) -> list[str]:
    """The README's Table II: per problem and algorithm the paper's value, then per preset n, the difference as a %
    of the paper's and the verdict (paper's measure), and why in a few words (each preset's, once where they agree;
    REPORT.md's Table II has it in full)."""
    budgets = paper_budgets(verdicts)
    if not budgets:
        return ["_No runs at the paper's 5M samples yet._"]
    rows = table2_rows(verdicts, controls)
    body = []
    for i in range(0, len(rows), len(budgets)):
        group = rows[i:i + len(budgets)]
        first = group[0]["cell"]
        cells = [f"{r['cell']['n']}: {cell_verdict(r['cell'])}" if r["cell"].get("ours") else r["cell"]["status"]
                 for r in group]
        whys = [(r["preset"], r["why_brief"]) for r in group if r["why_brief"]]
        same = len(whys) == len(group) and len({w for _, w in whys}) == 1
        why_text = whys[0][1] if same else "; ".join(f"({preset_label(p)}) {w}" for p, w in whys)
        body.append([SHORT_PROBLEM_NAMES[group[0]["problem"]], ALGORITHM_NAMES[group[0]["algo"]],
                     number(first["paper"]["mean"], digits_to_show([first["paper"]["mean"]], least=0)), *cells,
                     why_text or "-"])
    header = ["problem", "algorithm", "paper"] + [f"{preset_label(b['preset'])}: n, verdict" for b in budgets] + ["why"]
    return table(header, body)
