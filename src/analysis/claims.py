"""Sec. VI: the paper's claims as data, each judged by one fixed set of rules, written to paper/verdicts.json.

Reads the runs table (data/results/runs.csv, src/analysis/runs_table.py) and the paper's Table II (data/paper/); writes
numbers and statuses only. The pages (REPORT.md's opening, the README's results block) are rendered from the
JSON by src/analysis/render*.py; nothing reads a verdict back out of a sentence.

The rules (stated once here and, from the same numbers, on REPORT.md by render_methods.methods):
  * Measures: Sec. VI-A reads Fig. 3 (the curve area); Sec. VI-B and Table II the final performance as the paper
    defines it (Sec. V-C: tests of the best policy so far), which the best-so-far policy re-tested on 100 fresh
    episodes estimates (``best_policy_retest_mean``); the current policy's last 100 test episodes
    (``final_performance``) are judged beside it, and every verdict the choice moves is listed
    (measure_sensitivity).
  * Holm within each family: a claim's comparisons on one measure are one family (six problems, six comparisons;
    a one-cell claim a family of one); Table II's cells of one preset, budget and measure are one. Welch's p and
    TOST's p are adjusted each in its own family (TOST's holds the rows that have a margin), and both sizes are
    recorded.
  * Two tests read together (four_way): TOST within the margin first, then Welch. A comparison (PD-RAC minus the
    other arm) is *equivalent* when TOST (Holm) puts the difference within the margin (equivalence_margin: at the
    paper's budget EQUIVALENCE_MARGIN of the smaller of the paper's PD-RAC value and our PD-RAC's mean, for a
    directional claim on a final performance at most the paper's lead over the other algorithm (on curve area, which
    the paper does not tabulate, no such cap); at a shorter budget of our PD-RAC's mean; a margin of 0 tests
    nothing), else *ahead* / *behind* at Welch Holm p < ALPHA, else *undecided*, with the minimum detectable
    difference (MDD: noncentral t, at the family's strictest Holm level ALPHA / size, POWER), also as a % of the
    paper's PD-RAC value (the problem's return scale). Two spread-free arms with equal means are *equivalent* (test
    "no spread") outside every family. Fewer than two runs a side: *not testable*. Beside Welch, Mann-Whitney's rank
    test (Holm in the same family) is recorded, and every comparison where the two disagree at ALPHA is flagged
    (all-or-nothing outcomes are bimodal).
  * Directional claim: *not testable* while any of its comparisons is; else *supported* when every comparison
    goes the claimed way, *not supported* when one goes the other way or is equivalent, otherwise *inconclusive*.
    No-difference claim: *not supported* when a difference is significant and not equivalent, *supported* when
    equivalent, otherwise *inconclusive*.
  * A Table II cell (ours against the paper's mean ± std of 30 runs, Welch and TOST from the paper's summary):
    *reproduced* when TOST (Holm) puts our mean within EQUIVALENCE_MARGIN of the paper's (a significant difference
    inside it is shown beside it), else *higher* / *lower* at Welch Holm p < ALPHA, else *undecided* with its MDD as
    a % of the paper's mean. An entry printed "± 0.00" is tested by the zero-spread rank test
    (stats.zero_spread_test): all our runs within the spread the entry allows is *reproduced* (to its printed
    precision, outside the family); otherwise its rank-test p enters the family (*higher* / *lower* or *undecided*,
    without an MDD: the test has no effect size). On an all-or-nothing problem (ALL_OR_NOTHING) each cell counts
    its runs at the cap; against an entry with all 30 of the paper's runs there, Fisher's exact test of the counts
    is given beside the means (informational: it then equals the rank test).

    python src/judge_claims.py                       # paper/verdicts.json from data/results/runs.csv

Length: over 400 lines: the claims and Table II's cells share their budgets, measures and the rule for
competitors short of runs; how two groups are judged is judging.py's, what the runs count and cost costs.py's.
"""
from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from enum import Enum
from pathlib import Path
from typing import TypedDict, TypeVar, cast

import numpy as np
import pandas as pd

from algorithms.names import PAPER_ALGORITHMS, PAPER_PROBLEMS
from analysis import stats
from analysis.costs import counts
from analysis.judging import (
    COMPARISON_STATUSES,
    UNDECIDED,
    adjust_family,
    compare_arms,
    equivalence_margin,
    is_paper_budget,
    judge_cells,
    percent_of,
)
from analysis.records import (
    Budget,
    Cell,
    CellChange,
    CellStatus,
    ClaimChange,
    ClaimResult,
    ClaimStatus,
    Comparison,
    ComparisonStatus,
    Rules,
    SeedsChanged,
    Verdicts,
)
from analysis.runs_table import PAPER_PROTOCOL, PaperTable2
from runs.paths import REPO_ROOT
from runs.profiles import PROFILES

VERDICTS_JSON = REPO_ROOT / "paper" / "verdicts.json"
PROBLEMS = PAPER_PROBLEMS
"""Table II's problems, in its column order: the paper's six (the registry's in-the-paper flag), the claims' "all
six" whatever else is registered; a problem not in the paper has no cell and no verdict against the paper."""
COMPETITORS = ("rac", "ars", "ppo_linear")
COMPETITOR_FALLBACK_PRESET = "paper"
"""Where a competitor has too few runs under a budget's preset (competitor_preset), its runs of this preset (same
profile and samples) stand in, named by the comparison's ``theirs_preset`` (evaluate_claim; table2.comparisons)."""
OWN_COMPETITOR_RUNS = 5
"""A competitor's runs under the budget's own preset are compared once its cell has this many (the claims campaign's
stage one); until then the fallback's stand in, so that a cell the campaign has just begun neither makes a claim
untestable nor decides it on a run or two."""


def competitor_preset(own_runs: int, preset: str, fallback_runs: int) -> str:
    """The preset a competitor's runs are taken from in a comparison under ``preset``: its own once it has
    OWN_COMPETITOR_RUNS runs there or the fallback has no more runs than it, else COMPETITOR_FALLBACK_PRESET."""
    return preset if own_runs >= OWN_COMPETITOR_RUNS or fallback_runs <= own_runs else COMPETITOR_FALLBACK_PRESET


ALL_OR_NOTHING = {"inverted_pendulum": 1000.0}
"""Problems whose runs end at the return cap or clearly below it (InvertedPendulum: 1,000 steps of +1): a cell
there also counts its runs that reach the cap (success_count)."""
MEASURES = {"best_policy_retest_mean": "final performance, the paper's measure (the best policy so far, re-tested "
                                      "on 100 fresh episodes; Sec. V-C)",
            "final_performance": "final performance of the current policy (the mean of its last 100 test episodes)",
            "curve_area": "curve area (mean test return over the 5M samples: Fig. 3's curve as one number)"}

# one fixed vocabulary per level; "undecided" is the open outcome of both a comparison and a cell
CLAIM_STATUSES = tuple(ClaimStatus)
CELL_STATUSES = tuple(CellStatus)
CELL_MEASURES = {"best_policy_retest_mean": "best so far, re-tested (the paper's measure, Sec. V-C: the best policy "
                                           "so far, tested on 100 fresh episodes at the end)",
                 "final_performance": "current policy (the mean of the last 100 test episodes of the policy being "
                                      "trained)"}
"""Table II's measures, the headline (the paper's) first; each is judged as a Holm family of its own."""
HEADLINE_MEASURE = next(iter(CELL_MEASURES))

RULES: Rules = {
    "alpha": stats.ALPHA, "power": stats.POWER, "equivalence_margin": stats.EQUIVALENCE_MARGIN,
    "paper_runs": PAPER_PROTOCOL["runs"], "comparison_statuses": list(COMPARISON_STATUSES),
    "claim_statuses": list(CLAIM_STATUSES), "cell_statuses": list(CELL_STATUSES),
    "cell_measures": list(CELL_MEASURES), "mdd": "noncentral t",
}


@dataclass(frozen=True)
class Claim:
    """One claim of the paper that data can test."""

    id: str
    """Short stable name (verdicts.json's key)."""
    brief: str
    """The claim in a few words, for compact tables."""
    section: str
    """Where the paper makes it."""
    quote: str
    """The paper's words."""
    kind: str
    """"directional" (PD-RAC ahead of, or behind, the others named) or "no-difference"."""
    comparisons: tuple[tuple[str, str], ...]
    """(problem, competitor) pairs, each PD-RAC against the competitor: the claim's Holm family."""
    direction: str = "ahead"
    """For a directional claim: the status every comparison must have ("ahead": PD-RAC ahead)."""
    measures: tuple[str, ...] = tuple(CELL_MEASURES)
    """What is compared (MEASURES), the claim's headline measure first: Sec. VI-A reads Fig. 3's curves
    (curve_area), Sec. VI-B Table II's final performance (the paper's best-so-far measure, then the current policy's
    for the measure-sensitivity line)."""


LEAD_PROBLEMS = ("mountain_car", "inverted_pendulum", "inverted_pendulum_swingup", "inverted_double_pendulum")
CLAIMS = (
    Claim(id="better-than-rac", brief="PD-RAC clearly better than RAC on all six", section="Sec. VI-A",
          quote="the proposed algorithm PD-RAC performed clearly better than RAC across all six problems",
          kind="directional", comparisons=tuple((p, "rac") for p in PROBLEMS), measures=("curve_area",)),
    Claim(id="outperforms-ars", brief="PD-RAC outperforms ARS on all six", section="Sec. VI-A",
          quote="PD-RAC outperform ARS on all six problems", kind="directional",
          comparisons=tuple((p, "ars") for p in PROBLEMS), measures=("curve_area",)),
    Claim(id="leads-on-four", brief="PD-RAC leads on MountainCar, IP, Swingup, IDP", section="Sec. VI-B",
          quote="PD-RAC has leading final performance across four problems including Mountain Car, Inverted "
          "Pendulum, Inverted Pendulum Swingup and Inverted Double Pendulum", kind="directional",
          comparisons=tuple((p, o) for p in LEAD_PROBLEMS for o in COMPETITORS)),
    Claim(id="no-difference-ppo-bipedal", brief="no significant difference from PPO-Linear on BipedalWalker",
          section="Sec. VI-B", quote="it shows no significant difference comparing to PPO-Linear on Bipedal Walker "
          "problem", kind="no-difference", comparisons=(("bipedal_walker", "ppo_linear"),)),
    Claim(id="ppo-ahead-lunar-lander", brief="PPO-Linear ahead of PD-RAC on LunarLander", section="Sec. VI-B",
          quote="a small performance gap can be spotted between PD-RAC and PPO-Linear on the Lunar Lander problem",
          kind="directional", comparisons=(("lunar_lander", "ppo_linear"),), direction="behind"),
)
"""Every claim of Sec. VI that data can test, listed once. Sec. VI-A's "competitive performance [with PPO-Linear]
on Bipedal Walker and Inverted Pendulum Swingup" names no test and no margin and is left out."""


JsonValue = TypeVar("JsonValue")


def json_safe(value: JsonValue) -> JsonValue:
    """JSON-safe: nan and inf become null (verdicts.json is strict JSON), tuples lists; the same shape otherwise
    (a record's float fields that can be non-finite are typed ``float | None``)."""
    if isinstance(value, float) and not math.isfinite(value):
        return cast(JsonValue, None)
    if isinstance(value, dict):
        return cast(JsonValue, {k: json_safe(v) for k, v in value.items()})
    if isinstance(value, (list, tuple)):
        return cast(JsonValue, [json_safe(v) for v in value])
    return value


def claim_status(claim: Claim, comparisons: Sequence[Mapping[str, object]]) -> ClaimStatus:
    """The claim's status from its comparisons' (module docstring's rules)."""
    statuses = [c["status"] for c in comparisons]
    decided = {ComparisonStatus.AHEAD, ComparisonStatus.BEHIND}
    if ComparisonStatus.NOT_TESTABLE in statuses:
        return ClaimStatus.NOT_TESTABLE
    if claim.kind == "no-difference":
        if any(s in decided for s in statuses):
            return ClaimStatus.NOT_SUPPORTED
        return (ClaimStatus.SUPPORTED if all(s == ComparisonStatus.EQUIVALENT for s in statuses)
                else ClaimStatus.INCONCLUSIVE)
    if all(s == claim.direction for s in statuses):
        return ClaimStatus.SUPPORTED
    against = decided - {claim.direction}
    if any(s in against or s == ComparisonStatus.EQUIVALENT for s in statuses):
        return ClaimStatus.NOT_SUPPORTED
    return ClaimStatus.INCONCLUSIVE


def _values(runs: pd.DataFrame, problem: str, algo: str, measure: str) -> np.ndarray:
    """One cell's values of ``measure``, by seed; a run without it (not re-tested) left out."""
    values = runs[(runs["problem"] == problem) & (runs["algo"] == algo)].sort_values("seed")[measure].to_numpy(float)
    finite: np.ndarray = values[np.isfinite(values)]
    return finite


def evaluate_claim(claim: Claim, runs: pd.DataFrame, competitors: pd.DataFrame, paper: PaperTable2, measure: str,
                   budget: str, paper_budget: bool) -> ClaimResult:
    """One claim on one budget's runs (one profile and preset, no overrides) for one measure; a competitor with
    fewer than OWN_COMPETITOR_RUNS runs under this preset is taken from ``competitors`` (the same budget's
    COMPETITOR_FALLBACK_PRESET runs), named by ``theirs_preset``. Each comparison's MDD and difference are also
    stated as a % of the paper's PD-RAC value on the problem (``scale``: its return scale, for curve area too). On
    curve area, which the paper does not tabulate, the margin is not capped by the paper's Table II lead."""
    family = f"{claim.id}/{measure}/{budget}"
    preset = str(runs["preset"].iloc[0]) if len(runs) else COMPETITOR_FALLBACK_PRESET
    capped = claim.kind == "directional" and measure != "curve_area"
    rows: list[Comparison] = []
    for problem, other in claim.comparisons:
        ours = _values(runs, problem, "pdrac", measure)
        own, fallback = len(_values(runs, problem, other, measure)), len(_values(competitors, problem, other, measure))
        source = runs if competitor_preset(own, preset, fallback) == preset else competitors
        theirs = _values(source, problem, other, measure)
        margin = equivalence_margin(paper, problem, other, ours, paper_budget, capped)
        rows.append({"problem": problem, "ours": "pdrac", "theirs": other,
                     "theirs_preset": str(source["preset"].iloc[0]) if len(theirs) else None,
                     "scale": paper[("pdrac", problem)][0] if ("pdrac", problem) in paper else None,
                     **compare_arms(ours, theirs, margin)})
    adjust_family(rows, family)
    return {"claim": claim.id, "measure": measure, "status": claim_status(claim, rows),
            "family": {"name": family, "size": rows[0]["family"]["size"]}, "comparisons": rows}


def cell_row(problem: str, algo: str, paper_entry: tuple[float, float], values: np.ndarray, measure: str) -> Cell:
    """One Table II cell's unadjusted numbers: ours against the paper's mean ± std over its runs (Welch from the
    summary, TOST within EQUIVALENCE_MARGIN of the paper's mean where that is not 0), or the zero-spread rank test
    for an entry printed ± 0.00; the difference and its 95% CI also as a % of the paper's mean."""
    paper_n = PAPER_PROTOCOL["runs"]
    mean, std = paper_entry
    margin = stats.EQUIVALENCE_MARGIN * abs(mean)
    row: Cell = {"problem": problem, "algo": algo, "measure": measure,
                 "paper": {"mean": mean, "std": std, "n": paper_n}, "n": len(values), "margin": margin}
    if len(values) < 2:
        row["status"] = CellStatus.NOT_TESTABLE if len(values) else CellStatus.NOT_RUN
        return row
    ours_mean, ours_std = stats.mean_std(values)
    row["ours"] = {"mean": ours_mean, "std": ours_std, "ci95": list(stats.t_interval(values)),
                   "values": values.tolist()}
    cap = ALL_OR_NOTHING.get(problem)
    if cap is not None:                 # runs at the cap, within the spread "cap ± 0.00" allows
        row["successes"] = len(values) - stats.zero_spread_test(values, cap, paper_n)["n_off"]
    if std == 0.0:                      # "m ± 0.00": the zero-spread rank test
        test = stats.zero_spread_test(values, mean, paper_n)
        row.update({"test": "zero-spread rank test", "p": test["p"], "bound": test["bound"],
                    "diff": ours_mean - mean, "p_tost": None})
        if mean == cap:                 # all 30 of the paper's runs reached the cap: Fisher on the counts
            row["paper_successes"] = paper_n
            row["p_fisher"] = stats.fisher_exact(row["successes"], len(values), paper_n, paper_n)
        if test["n_off"] == 0:
            row["status"] = CellStatus.REPRODUCED
    else:
        welch = stats.welch_summary(ours_mean, ours_std, len(values), mean, std, paper_n)
        row.update({"test": "Welch against the paper's summary", "p": welch["p"], "diff": welch["diff"],
                    "ci95": list(welch["ci95"]),
                    "p_tost": stats.tost_summary(ours_mean, ours_std, len(values), mean, std, paper_n, margin)
                    if margin > 0 else None})
    row["diff_pct"] = percent_of(row["diff"], mean)
    row["ci95_pct"] = [percent_of(x, mean) for x in row["ci95"]] if "ci95" in row else None
    return row


def cell_spreads(row: Cell) -> tuple[float, int, float, int] | None:
    """A cell's spreads for its MDD: ours and the paper's (std, n); none for the zero-spread rank test (no effect
    size)."""
    if row["test"] == "zero-spread rank test":
        return None
    return row["ours"]["std"], row["n"], row["paper"]["std"], row["paper"]["n"]


def evaluate_cells(runs: pd.DataFrame, paper: PaperTable2, budget: str, measure: str = HEADLINE_MEASURE) -> list[Cell]:
    """Table II's cells on one budget's runs for one measure (CELL_MEASURES): ours against the paper's mean ± std
    over its 30 runs, one Holm family of Welch's (and the rank test's) p and one of TOST's, each sized apart;
    status by four_way (reproduced / higher / lower / undecided), an undecided cell with its MDD (noncentral t, at
    the family's strictest Holm level) as a % of the paper's mean; a rank-tested cell has no MDD (the test has no
    effect size)."""
    rows = [cell_row(problem, algo, paper[(algo, problem)], _values(runs, problem, algo, measure), measure)
            for problem in PROBLEMS for algo in PAPER_ALGORITHMS]
    for row in judge_cells(rows, f"table2-cells/{measure}/{budget}", cell_spreads):
        if "mdd" in row:
            row["mdd_pct"] = percent_of(row["mdd"], row["paper"]["mean"])
    return rows


class MeasureMove(TypedDict, total=False):
    """A cell or claim whose verdict moves with the measure (measure_sensitivity): the headline measure's verdict and
    the other measure's; a cell names its problem and algorithm, a claim its id."""

    kind: str
    """table2 or claim."""
    problem: str
    algo: str
    claim: str
    measure: str
    headline: CellStatus | ClaimStatus
    """The verdict on the headline measure: a cell's, or a claim's."""
    other: CellStatus | ClaimStatus
    """The verdict on ``measure``."""


class BestChanged(TypedDict):
    """The runs whose best-so-far policy changed during their final tests (best_changed)."""

    runs: int
    of: int
    cells: dict[str, list[int]]
    """cell -> its seeds."""


def measure_sensitivity(entry: Budget) -> list[MeasureMove]:
    """Every Table II cell and claim of one budget whose verdict differs between the headline measure and another
    (the current policy's): what the choice of measure moves."""
    moved: list[MeasureMove] = []
    for measure, cells in entry.get("cells_by_measure", {}).items():
        for head, other in zip(entry["cells"], cells, strict=True):
            if head["status"] != other["status"]:
                moved.append({"kind": "table2", "problem": head["problem"], "algo": head["algo"], "measure": measure,
                              "headline": head["status"], "other": other["status"]})
    by_claim: dict[str, list[ClaimResult]] = {}
    for result in entry["claims"]:
        by_claim.setdefault(result["claim"], []).append(result)
    for claim in CLAIMS:
        results = by_claim.get(claim.id, [])
        if claim.measures[0] != HEADLINE_MEASURE or len(results) < 2:
            continue
        headline = results[0]
        for result in results[1:]:
            if headline["status"] != result["status"]:
                moved.append({"kind": "claim", "claim": claim.id, "measure": result["measure"],
                              "headline": headline["status"], "other": result["status"]})
    return moved


def best_changed(runs: pd.DataFrame) -> BestChanged:
    """The runs whose best-so-far policy changed during the tests of their final performance (runs.csv's
    best_changes_in_final_tests > 0): for them the paper's measure, those tests of the best policy so far, mixes
    policies, and the best policy re-tested at the end estimates it only approximately; per cell, by seed. Table II's
    problems only (a control's runs on another problem may share the profile and preset)."""
    runs = runs[runs["problem"].isin(PAPER_PROBLEMS)]
    changed = runs[runs["best_changes_in_final_tests"] > 0]
    return {"runs": len(changed), "of": len(runs),
            "cells": {str(cell): sorted(int(s) for s in group["seed"]) for cell, group in changed.groupby("cell")}}


def budgets(table: pd.DataFrame) -> list[tuple[str, str, int]]:
    """(profile, preset, steps) of every reported profile's Table II runs (no overrides), shortest budget last."""
    table = table[table["profile"].map(lambda p: PROFILES[p].reported if p in PROFILES else True)
                  & (table["overrides"] == "{}")]
    keys = table[["profile", "preset", "steps"]].drop_duplicates().itertuples(index=False, name=None)
    return sorted(keys, key=lambda k: (-k[2], k[0], k[1] != "paper"))


def evaluate(table: pd.DataFrame, paper: PaperTable2) -> Verdicts:
    """The verdicts (verdicts.json's core): the rules, the counts, and per budget the claims and (at the paper's 5M
    samples) Table II's cells."""
    judged: list[Budget] = []
    out: Verdicts = {"rules": RULES, "counts": counts(table),
           "claims": [{"id": c.id, "brief": c.brief, "section": c.section, "quote": c.quote, "kind": c.kind,
                       "direction": c.direction if c.kind == "directional" else None,
                       "comparisons": [list(pair) for pair in c.comparisons], "measures": list(c.measures)}
                      for c in CLAIMS],
           "budgets": judged}
    for profile, preset, steps in budgets(table):
        same = table[(table["profile"] == profile) & (table["steps"] == steps) & (table["overrides"] == "{}")]
        runs, competitors = same[same["preset"] == preset], same[same["preset"] == COMPETITOR_FALLBACK_PRESET]
        name = f"{profile}/{preset}"
        seeds = runs[runs["problem"].isin(PAPER_PROBLEMS)].groupby("cell")["seed"].nunique()     # Table II's cells
        entry: Budget = {"budget": name, "profile": profile, "preset": preset, "steps": int(steps),
                 "paper_budget": is_paper_budget(steps),
                 "seeds_per_cell": [int(seeds.min()), int(seeds.max())],
                 "claims": [evaluate_claim(c, runs, competitors, paper, m, name, is_paper_budget(steps))
                            for c in CLAIMS for m in c.measures]}
        if entry["paper_budget"]:
            entry["cells"] = evaluate_cells(runs, paper, name)
            entry["cells_by_measure"] = {m: evaluate_cells(runs, paper, name, m) for m in CELL_MEASURES
                                         if m != HEADLINE_MEASURE}
            entry["measure_sensitivity"] = measure_sensitivity(entry)
            entry["best_changed"] = best_changed(runs)
        judged.append(entry)
    return json_safe(out)


class Stage(Enum):
    """The claims campaign's stages, each by its seeds: stage one ran every cell; stage two added seeds 5-9 where
    campaign_plan.runs_in_stage_two says; stage three adds 10-14 where ten left a test undecided and fifteen could
    decide it (campaign_plan.stage_three_plan)."""

    ONE = (0, 1, 2, 3, 4)
    TWO = (5, 6, 7, 8, 9)
    THREE = (10, 11, 12, 13, 14)

    @property
    def seeds(self) -> tuple[int, ...]:
        """The seeds this stage adds."""
        seeds: tuple[int, ...] = self.value
        return seeds

    @property
    def total(self) -> int:
        """The seeds a cell has once this stage is complete (the stages before it included)."""
        return self.seeds[-1] + 1


def open_mdds(comparisons: Sequence[Comparison]) -> list[float]:
    """The MDDs of the comparisons still open (undecided): the differences they could detect."""
    return [c["mdd"] for c in comparisons if c.get("status") == UNDECIDED and c.get("mdd") is not None]


def open_mdd(claim: ClaimResult) -> float | None:
    """The largest MDD among a claim's open comparisons (None when none is open)."""
    values = open_mdds(claim["comparisons"])
    return max(values) if values else None


def seeds_changed(table: pd.DataFrame, paper: PaperTable2) -> SeedsChanged:
    """What the seeds beyond stage one's changed at the paper's budget: every claim (with the largest MDD of its
    open comparisons, the undecided ones: the difference they could have detected; None when none is open) and
    every Table II cell (with its MDD where *undecided*), judged on seeds 0-4 alone and on all
    seeds, side by side. Only the paper's budget is judged; shorter ones have 5 seeds."""
    at_5m = table[table["steps"] == PAPER_PROTOCOL["steps"]]
    before, after = ({b["budget"]: b for b in evaluate(runs, paper)["budgets"]}
                     for runs in (at_5m[at_5m["seed"] < Stage.ONE.total], at_5m))
    claims: list[ClaimChange] = []
    cells: list[CellChange] = []
    for name, new in after.items():
        old = before.get(name, Budget(claims=[], cells=[]))
        old_claims = {(c["claim"], c["measure"]): c for c in old["claims"]}
        old_cells = {(c["problem"], c["algo"]): c for c in old.get("cells", [])}
        for result in new["claims"]:
            was = old_claims.get((result["claim"], result["measure"]))
            claims.append({"budget": name, "claim": result["claim"], "measure": result["measure"],
                           "before": was["status"] if was else "not run", "after": result["status"],
                           "mdd_before": open_mdd(was) if was else None, "mdd_after": open_mdd(result)})
        for cell in new.get("cells", []):
            had = old_cells.get((cell["problem"], cell["algo"]))
            cells.append({"budget": name, "problem": cell["problem"], "algo": cell["algo"],
                          "n_before": had.get("n") if had else None, "n_after": cell.get("n"),
                          "before": had["status"] if had else CellStatus.NOT_RUN, "after": cell["status"],
                          "mdd_before": had.get("mdd") if had else None, "mdd_after": cell.get("mdd")})
    return {"first_stage_seeds": Stage.ONE.total, "claims": claims, "cells": cells}


def all_verdicts(table: pd.DataFrame, paper: PaperTable2) -> Verdicts:
    """evaluate()'s verdicts and what the seeds beyond stage one changed (campaign_plan.judged adds stage two's
    plan: verdicts.json's content)."""
    verdicts = evaluate(table, paper)
    verdicts["seeds_changed"] = json_safe(seeds_changed(table, paper))
    return verdicts


def format_verdicts(verdicts: Verdicts) -> str:
    """verdicts.json's text: sorted keys, one-space indent, floats in repr, no NaN (stable bytes, strict JSON)."""
    return json.dumps(verdicts, indent=1, sort_keys=True, allow_nan=False) + "\n"


def read_verdicts(path: Path = VERDICTS_JSON) -> Verdicts:
    """verdicts.json (ValueError naming the file if it is not this module's output)."""
    try:
        verdicts = json.loads(path.read_text())
    except json.JSONDecodeError as err:
        raise ValueError(f"{path}: not JSON ({err})") from None
    if not isinstance(verdicts, dict) or verdicts.get("rules") != json_safe(RULES):
        raise ValueError(f"{path}: not verdicts.json of these rules (rerun python src/judge_claims.py)")
    missing = [key for key in ("counts", "claims", "budgets") if key not in verdicts]
    if missing:
        raise ValueError(f"{path}: no {', '.join(missing)} (rerun python src/judge_claims.py)")
    return cast(Verdicts, verdicts)
