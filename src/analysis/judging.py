"""How one group of runs is judged against another (claims.py's rules, used by the claims, Table II's cells and
every control experiment): the equivalence margin, Welch beside the rank test and TOST, Holm within a family, and
the four-way reading of the two tests together (module docstring of claims.py)."""
from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Generic, TypeVar

import numpy as np

from analysis import stats
from analysis.records import Cell, CellStatus, Comparison, ComparisonStatus
from analysis.runs_table import PAPER_PROTOCOL, PaperTable2

UNDECIDED = ComparisonStatus.UNDECIDED
"""A comparison with neither a significant difference nor equivalence: always stated with the difference its test
could detect (a cell's is CellStatus.UNDECIDED)."""
COMPARISON_STATUSES = tuple(ComparisonStatus)

Status = TypeVar("Status", CellStatus, ComparisonStatus)
"""The verdict words of one kind of row: a Table II cell's or a comparison's."""


@dataclass(frozen=True)
class FourWay(Generic[Status]):
    """The four words four_way reads Welch and TOST into, for one kind of row."""

    equivalent: Status
    """Equivalent within the margin (TOST), whether or not also significantly different."""
    above: Status
    """Significantly above (Welch) and not equivalent."""
    below: Status
    """Significantly below and not equivalent."""
    undecided: Status
    """Neither."""


CELL_WORDS = FourWay(CellStatus.REPRODUCED, CellStatus.HIGHER, CellStatus.LOWER, CellStatus.UNDECIDED)
"""A Table II cell against the paper's entry."""
COMPARISON_WORDS = FourWay(ComparisonStatus.EQUIVALENT, ComparisonStatus.AHEAD, ComparisonStatus.BEHIND,
                           ComparisonStatus.UNDECIDED)
"""PD-RAC minus another arm."""


def is_paper_budget(steps: int) -> bool:
    """Whether runs of ``steps`` samples are at the paper's budget (Sec. V-C: 5M), where the paper's values are in
    scale (equivalence_margin, evaluate)."""
    return steps == PAPER_PROTOCOL["steps"]


def margin_rule(margin: str, paper_budget: bool) -> str:
    """equivalence_margin in words, ``margin`` the share as printed ("10%"): the pages' one wording of it."""
    if not paper_budget:
        return f"{margin} of our PD-RAC's mean in magnitude"
    return (f"{margin} of the smaller of the paper's PD-RAC value and our PD-RAC's mean, none where that mean is "
            "at or below 0; for a directional claim on a final performance against an algorithm of the paper's "
            "Table II at most the lead the paper shows over it")


def equivalence_margin(paper: PaperTable2, problem: str, other: str, ours: np.ndarray, paper_budget: bool,
                       directional: bool) -> float:
    """How small a difference counts as none: at the paper's budget EQUIVALENCE_MARGIN of the smaller of the paper's
    PD-RAC value on the problem and our PD-RAC's mean, the scale our runs reached (a mean at or below 0 reached none,
    and nothing is equivalent there; two arms far below the paper's value are not "equivalent" within 10% of it), for
    a directional claim against ``other`` of the paper's Table II capped by the lead the paper shows over it (showing
    the difference smaller than that is showing the claimed lead absent); at a shorter budget, where the paper's 5M
    values are out of scale, EQUIVALENCE_MARGIN of our PD-RAC's mean in magnitude. NaN without PD-RAC runs."""
    mean = float(np.mean(ours)) if len(ours) else float("nan")
    if not math.isfinite(mean):
        return float("nan")
    if not paper_budget:
        return stats.EQUIVALENCE_MARGIN * abs(mean)
    reached = max(mean, 0.0)
    margin = stats.EQUIVALENCE_MARGIN * min(abs(paper[("pdrac", problem)][0]), reached)
    if directional and ("pdrac", problem) in paper and (other, problem) in paper:
        margin = min(margin, abs(paper[("pdrac", problem)][0] - paper[(other, problem)][0]))
    return margin


def percent_of(value: float | None, scale: float | None) -> float | None:
    """``value`` as a % of |scale| (the paper's value a gap is read against); None without a nonzero scale."""
    if value is None or scale is None or scale == 0 or not math.isfinite(value):
        return None
    return 100.0 * value / abs(scale)


def _spread_free_and_equal(a: np.ndarray, b: np.ndarray) -> bool:
    return bool(np.ptp(a) == 0 and np.ptp(b) == 0 and a[0] == b[0])


def compare_arms(a: np.ndarray, b: np.ndarray, margin: float) -> Comparison:
    """The unadjusted numbers of one comparison (a minus b): n, difference, its 95% Welch interval, Welch p,
    Mann-Whitney p (the rank check beside Welch on all-or-nothing outcomes), TOST p within ``margin`` (None where
    the margin is 0 or undefined: nothing is equivalent there); status "equivalent" (test "no spread": two
    spread-free arms with equal means, outside every Holm family) or "not testable" where that decides it."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    row: Comparison = {"n": [len(a), len(b)], "margin": margin}
    if len(a) < 2 or len(b) < 2:
        row["status"] = ComparisonStatus.NOT_TESTABLE
        return row
    welch = stats.welch(a, b)
    has_margin = math.isfinite(margin) and margin > 0
    row.update({"mean": [float(np.mean(a)), float(np.mean(b))],
                "std": [float(np.std(a, ddof=1)), float(np.std(b, ddof=1))], "diff": welch["diff"],
                "ci95": list(welch["ci95"]), "p": welch["p"],
                "p_mann_whitney": stats.mann_whitney(a, b), "p_tost": stats.tost(a, b, margin) if has_margin else None})
    if _spread_free_and_equal(a, b):
        row.update({"status": ComparisonStatus.EQUIVALENT, "test": "no spread"})
    return row


def four_way(significant: bool, equivalent: bool, diff: float, words: FourWay[Status]) -> Status:
    """The verdict of Welch and TOST read together, in ``words``. Equivalence within the margin decides first (a
    significant difference inside it is reported beside it, not as a gap); then a significant difference; else
    undecided."""
    if equivalent:
        return words.equivalent
    if significant:
        return words.above if diff > 0 else words.below
    return words.undecided


Row = TypeVar("Row", Cell, Comparison)
"""A row a Holm family judges: a Table II cell or a comparison of two arms."""


def holm_family(rows: list[Row], family: str,
                spreads: Callable[[Row], tuple[float, int, float, int] | None]) -> list[tuple[Row, bool, bool]]:
    """Holm over the rows of one family that are tested (those without a status yet: not spread-free, not
    untestable): of Welch's p, and of TOST's over the rows that have a margin (its own family, sized apart); where
    ``spreads(row)`` gives (std_a, n_a, std_b, n_b), the row's MDD (noncentral t, at the family's strictest Holm
    level); the family's name and size on every row, in place. Returns each tested row with whether it is
    significantly different and whether it is equivalent, at ALPHA after Holm (four_way reads the two)."""
    tested = [r for r in rows if "status" not in r]
    with_tost = [(r, p) for r in tested if (p := r["p_tost"]) is not None]
    for (row, _), p_tost_holm in zip(with_tost, stats.holm([p for _, p in with_tost]), strict=True):
        row["p_tost_holm"] = p_tost_holm
    judged = []
    for row, p_holm in zip(tested, stats.holm([r["p"] for r in tested]), strict=True):
        row["p_holm"] = p_holm
        judged.append((row, p_holm < stats.ALPHA, row.get("p_tost_holm", 1.0) < stats.ALPHA))
        if (spread := spreads(row)) is not None:
            alpha = stats.ALPHA / len(tested)
            std_a, n_a, std_b, n_b = spread
            row["mdd"], row["mdd_alpha"] = stats.mdd_summary(std_a, n_a, std_b, n_b, alpha), alpha
    for row in rows:
        row["family"] = {"name": family, "size": len(tested)}
        row["tost_family"] = {"name": f"{family}/tost", "size": len(with_tost)}
    return judged


def judge_cells(cells: list[Cell], family: str,
                spreads: Callable[[Cell], tuple[float, int, float, int] | None]) -> list[Cell]:
    """A family of Table II cells (ours against the paper's entry) judged by holm_family, each tested cell's status
    by four_way in CELL_WORDS (reproduced / higher / lower / undecided). Returns the tested cells; in place."""
    tested = holm_family(cells, family, spreads)
    for cell, significant, equivalent in tested:
        cell["status"] = four_way(significant, equivalent, cell["diff"], CELL_WORDS)
    return [cell for cell, _, _ in tested]


def adjust_family(rows: list[Any], family: str) -> None:
    """A family of comparisons (PD-RAC minus the other arm: Comparison records, each with what else its caller
    keeps beside it, so typed loosely) judged by holm_family, each tested row's status by four_way in
    COMPARISON_WORDS (ahead / behind / equivalent / undecided), beside it the Mann-Whitney p Holm-adjusted in the same
    family and whether it disagrees with Welch at ALPHA, and the MDD and difference as a % of the row's ``scale`` where
    it has one; in place."""
    judged = holm_family(rows, family, lambda r: (r["std"][0], r["n"][0], r["std"][1], r["n"][1]))
    for row, significant, equivalent in judged:
        row["status"] = four_way(significant, equivalent, row["diff"], COMPARISON_WORDS)
    tested = [row for row, _, _ in judged]
    for row, p_rank_holm in zip(tested, stats.holm([r["p_mann_whitney"] for r in tested]), strict=True):
        row["p_mann_whitney_holm"] = p_rank_holm
        row["rank_test_disagrees"] = (row["p_holm"] < stats.ALPHA) != (p_rank_holm < stats.ALPHA)
        row["mdd_pct"] = percent_of(row["mdd"], row.get("scale"))
        row["diff_pct"] = percent_of(row["diff"], row.get("scale"))
