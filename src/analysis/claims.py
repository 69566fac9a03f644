"""Sec. VI: the paper's claims as data, each judged by one fixed set of rules, written to paper/verdicts.json.

Reads the runs table (data/results/runs.csv, src/analysis/runs_table.py) and the paper's Table II (data/paper/); writes
numbers and statuses only. The pages (REPORT.md's opening, the README's results block) are rendered from the
JSON by src/analysis/render.py; nothing reads a verdict back out of a sentence.

The rules (stated once here and, from the same numbers, on REPORT.md's opening by render.rules):
  * Holm within each claim's own family: a claim over six problems is a family of six comparisons, a one-cell
    claim a family of one; Table II's cells of one preset at one budget are one family. Each claim is judged on
    one measure: Sec. VI-A reads Fig. 3 (the curve area), Sec. VI-B Table II (the final performance).
  * A comparison (PD-RAC minus the other arm, Welch's t-test) is *ahead* / *behind* at Holm p < ALPHA (a
    significant difference counts whatever its size: the paper's own MountainCar leads are 2-3%); otherwise
    *equivalent* if Welch's TOST, Holm-adjusted in the same family, shows |difference| < the margin
    (equivalence_margin: at the paper's budget EQUIVALENCE_MARGIN of the smaller of the paper's PD-RAC value and
    our PD-RAC's mean, for a directional claim at most the paper's lead over the other algorithm; at a shorter
    one of our PD-RAC's mean); otherwise *no significant difference*, with the
    minimum detectable difference at the strictest Holm level of its family (ALPHA / family size). Two
    spread-free arms with equal means are *identical* and stay outside every Holm family. Fewer than two runs a
    side: *not testable*.
  * Directional claim: *not testable* while any of its comparisons is; else *supported* when every comparison
    goes the claimed way, *not supported* when one goes the other way, is equivalent or identical, otherwise
    *inconclusive*. No-difference claim: *not supported* when the difference is significant, *supported* when
    equivalent or identical, otherwise *inconclusive*.
  * A Table II cell (ours against the paper's mean ± std of 30 runs): *higher* / *lower* at Holm p < ALPHA
    (Welch from the paper's summary); otherwise *reproduced* if TOST (Holm-adjusted) shows our mean within
    EQUIVALENCE_MARGIN of the paper's; otherwise *consistent*, with its MDD. An entry printed "± 0.00" is tested
    by the zero-spread rank test (stats.zero_spread_test): all our runs within the spread the entry allows is
    *reproduced* (to its printed precision, outside the family); otherwise its rank-test p enters the family
    (*higher* / *lower* or *consistent*, without an MDD: the test has no effect size). On an all-or-nothing
    problem (ALL_OR_NOTHING) each cell counts its runs at the cap; against an entry with all 30 of the paper's
    runs there, Fisher's exact test of the counts is given beside the means (informational: it then equals the
    rank test).

    python src/judge_claims.py                       # paper/verdicts.json from data/results/runs.csv
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from algorithms.names import ALGORITHM_IDS, PROBLEM_NAMES
from analysis import stats
from analysis.runs_table import PAPER_PROTOCOL
from runs.paths import REPO_ROOT
from runs.profiles import CAMPAIGN_PROFILE, PROFILES

VERDICTS_JSON = REPO_ROOT / "paper" / "verdicts.json"
PROBLEMS = tuple(PROBLEM_NAMES)
"""Table II's problems, in its column order."""
COMPETITORS = ("rac", "ars", "ppo_linear")
COMPETITOR_FALLBACK_PRESET = "paper"
"""Where a competitor has no runs under a budget's preset, its runs of this preset (same profile and samples) stand
in: ARS and PPO-Linear run only as Table I states them at 5M (evaluate_claim; table2.comparisons)."""
ALL_OR_NOTHING = {"inverted_pendulum": 1000.0}
"""Problems whose runs end at the return cap or clearly below it (InvertedPendulum: 1,000 steps of +1): a cell
there also counts its runs that reach the cap (success_count)."""
MEASURES = {"final_performance": "final performance (mean of the last 100 test episodes, Sec. V-C)",
            "curve_area": "curve area (mean test return over the 5M samples: Fig. 3's curve as one number)"}

# one fixed vocabulary per level
COMPARISON_STATUSES = ("ahead", "behind", "equivalent", "identical", "no significant difference", "not testable")
CLAIM_STATUSES = ("supported", "not supported", "inconclusive", "not testable")
CELL_STATUSES = ("reproduced", "consistent", "higher", "lower", "not testable", "not run")

RULES = {
    "alpha": stats.ALPHA, "power": stats.POWER, "equivalence_margin": stats.EQUIVALENCE_MARGIN,
    "paper_runs": PAPER_PROTOCOL["runs"], "comparison_statuses": list(COMPARISON_STATUSES),
    "claim_statuses": list(CLAIM_STATUSES), "cell_statuses": list(CELL_STATUSES),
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
    measures: tuple[str, ...] = ("final_performance",)
    """What is compared (MEASURES), one measure a claim: Sec. VI-A reads Fig. 3's curves (curve_area), Sec. VI-B
    Table II's final performance."""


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


def json_safe(value):
    """JSON-safe: nan and inf become null (verdicts.json is strict JSON)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    return value


def _identical(a: np.ndarray, b: np.ndarray) -> bool:
    return bool(np.ptp(a) == 0 and np.ptp(b) == 0 and a[0] == b[0])


def is_paper_budget(steps: int) -> bool:
    """Whether runs of ``steps`` samples are at the paper's budget (Sec. V-C: 5M), where the paper's values are in
    scale (equivalence_margin, evaluate)."""
    return steps == PAPER_PROTOCOL["steps"]


def margin_rule(margin: str, paper_budget: bool) -> str:
    """equivalence_margin in words, ``margin`` the share as printed ("10%"): the pages' one wording of it."""
    if not paper_budget:
        return f"{margin} of our PD-RAC's mean"
    return (f"{margin} of the smaller of the paper's PD-RAC value and our PD-RAC's mean, none where that mean is "
            "at or below 0; for a directional claim against an algorithm of the paper's Table II at most the lead "
            "the paper shows over it")


def equivalence_margin(paper: dict, problem: str, other: str, ours: np.ndarray, paper_budget: bool,
                       directional: bool) -> float:
    """How small a difference counts as none: at the paper's budget EQUIVALENCE_MARGIN of the smaller of the
    paper's PD-RAC value on the problem and our PD-RAC's mean, the scale our runs reached (a mean at or below 0
    reached none, and nothing is equivalent there; IDP's 311 and 398 are not "equivalent" within 10% of the paper's
    9271), for a directional claim against ``other`` of the paper's Table II capped by the lead the paper shows
    over it (showing the difference smaller than that is showing the claimed lead absent); at a shorter budget,
    where the paper's 5M values are out of scale, EQUIVALENCE_MARGIN of our PD-RAC's mean in magnitude. NaN
    without PD-RAC runs."""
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


def compare_arms(a: np.ndarray, b: np.ndarray, margin: float) -> dict:
    """The unadjusted numbers of one comparison (a minus b): n, difference, its 95% Welch interval, Welch p,
    Mann-Whitney p, TOST p within ``margin``; status "identical" or "not testable" where that decides it."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    row = {"n": [len(a), len(b)], "margin": margin}
    if len(a) < 2 or len(b) < 2:
        return {**row, "status": "not testable"}
    welch = stats.welch(a, b)
    row.update({"mean": [float(np.mean(a)), float(np.mean(b))],
                "std": [float(np.std(a, ddof=1)), float(np.std(b, ddof=1))], "diff": welch["diff"],
                "ci95": list(welch["ci95"]), "p": welch["p"],
                "p_mann_whitney": stats.mann_whitney(a, b), "p_tost": stats.tost(a, b, margin)})
    if _identical(a, b):
        row["status"] = "identical"
    return row


def adjust_family(rows: list[dict], family: str) -> None:
    """Holm over the rows of one family that are tested (not identical, not untestable), of Welch's p and of TOST's,
    then each row's status and its MDD at the family's strictest Holm level; in place."""
    tested = [r for r in rows if "status" not in r]
    size = len(tested)
    for row, p_holm, p_tost_holm in zip(tested, stats.holm([r["p"] for r in tested]),
                                        stats.holm([r["p_tost"] for r in tested])):
        row["p_holm"], row["p_tost_holm"] = p_holm, p_tost_holm
        if p_holm < stats.ALPHA:
            row["status"] = "ahead" if row["diff"] > 0 else "behind"
        elif p_tost_holm < stats.ALPHA:
            row["status"] = "equivalent"
        else:
            row["status"] = "no significant difference"
        alpha = stats.ALPHA / size
        row["mdd"] = stats.mdd_summary(row["std"][0], row["n"][0], row["std"][1], row["n"][1], alpha)
        row["mdd_alpha"] = alpha
    for row in rows:
        row["family"] = {"name": family, "size": size}


def claim_status(claim: Claim, comparisons: list[dict]) -> str:
    """The claim's status from its comparisons' (module docstring's rules)."""
    statuses = [c["status"] for c in comparisons]
    if "not testable" in statuses:
        return "not testable"
    if claim.kind == "no-difference":
        if any(s in ("ahead", "behind") for s in statuses):
            return "not supported"
        return "supported" if all(s in ("equivalent", "identical") for s in statuses) else "inconclusive"
    if all(s == claim.direction for s in statuses):
        return "supported"
    against = {"ahead", "behind"} - {claim.direction}
    if any(s in against or s in ("equivalent", "identical") for s in statuses):
        return "not supported"
    return "inconclusive"


def _values(runs: pd.DataFrame, problem: str, algo: str, measure: str) -> np.ndarray:
    return runs[(runs["problem"] == problem) & (runs["algo"] == algo)].sort_values("seed")[measure].to_numpy(float)


def evaluate_claim(claim: Claim, runs: pd.DataFrame, competitors: pd.DataFrame, paper: dict, measure: str,
                   budget: str, paper_budget: bool) -> dict:
    """One claim on one budget's runs (one profile and preset, no overrides) for one measure; a competitor with
    no runs under this preset is taken from ``competitors`` (the same budget's `paper` preset: ARS and PPO-Linear
    run only as Table I states them at 5M)."""
    family = f"{claim.id}/{measure}/{budget}"
    rows = []
    for problem, other in claim.comparisons:
        ours = _values(runs, problem, "pdrac", measure)
        source = runs if ((runs["problem"] == problem) & (runs["algo"] == other)).any() else competitors
        theirs = _values(source, problem, other, measure)
        margin = equivalence_margin(paper, problem, other, ours, paper_budget, claim.kind == "directional")
        rows.append({"problem": problem, "ours": "pdrac", "theirs": other,
                     "theirs_preset": str(source["preset"].iloc[0]) if len(theirs) else None,
                     **compare_arms(ours, theirs, margin)})
    adjust_family(rows, family)
    return {"claim": claim.id, "measure": measure, "status": claim_status(claim, rows),
            "family": {"name": family, "size": rows[0]["family"]["size"]}, "comparisons": rows}


def evaluate_cells(runs: pd.DataFrame, paper: dict, budget: str) -> list[dict]:
    """Table II's cells on one budget's runs: ours against the paper's mean ± std over its 30 runs."""
    paper_n = PAPER_PROTOCOL["runs"]
    rows = []
    for problem in PROBLEMS:
        for algo in ALGORITHM_IDS:
            mean, std = paper[(algo, problem)]
            values = _values(runs, problem, algo, "final_performance")
            margin = stats.EQUIVALENCE_MARGIN * abs(mean)
            row = {"problem": problem, "algo": algo, "paper": {"mean": mean, "std": std, "n": paper_n},
                   "n": len(values), "margin": margin}
            if len(values) < 2:
                rows.append({**row, "status": "not testable" if len(values) else "not run"})
                continue
            ours_mean, ours_std = stats.mean_std(values)
            row["ours"] = {"mean": ours_mean, "std": ours_std, "ci95": list(stats.t_interval(values)),
                           "values": values.tolist()}
            row["diff"] = ours_mean - mean
            cap = ALL_OR_NOTHING.get(problem)
            if cap is not None:                 # runs at the cap, within the spread "cap ± 0.00" allows
                row["successes"] = len(values) - stats.zero_spread_test(values, cap, paper_n)["n_off"]
            if std == 0.0:                  # "m ± 0.00": the zero-spread rank test
                test = stats.zero_spread_test(values, mean, paper_n)
                row.update({"test": "zero-spread rank test", "p": test["p"], "bound": test["bound"]})
                if mean == cap:             # all 30 of the paper's runs reached the cap: Fisher on the counts
                    row["paper_successes"] = paper_n
                    row["p_fisher"] = stats.fisher_exact(row["successes"], len(values), paper_n, paper_n)
                if test["n_off"] == 0:
                    row["status"] = "reproduced"
            else:
                welch = stats.welch_summary(ours_mean, ours_std, len(values), mean, std, paper_n)
                row.update({"test": "Welch against the paper's summary", "p": welch["p"],
                            "p_tost": stats.tost_summary(ours_mean, ours_std, len(values), mean, std, paper_n,
                                                         margin)})
            rows.append(row)
    tested = [r for r in rows if "status" not in r]
    family = f"table2-cells/{budget}"
    with_tost = [r for r in tested if "p_tost" in r]
    for row, p_tost_holm in zip(with_tost, stats.holm([r["p_tost"] for r in with_tost])):
        row["p_tost_holm"] = p_tost_holm
    for row, p_holm in zip(tested, stats.holm([r["p"] for r in tested])):
        row["p_holm"] = p_holm
        if p_holm < stats.ALPHA:
            row["status"] = "higher" if row["diff"] > 0 else "lower"
        elif row.get("p_tost_holm", 1.0) < stats.ALPHA:
            row["status"] = "reproduced"
        else:
            row["status"] = "consistent"
            if "p_tost" in row:
                alpha = stats.ALPHA / len(tested)
                row["mdd"] = stats.mdd_summary(row["ours"]["std"], row["n"], row["paper"]["std"], paper_n, alpha)
                row["mdd_alpha"] = alpha
    for row in rows:
        row["family"] = {"name": family, "size": len(tested)}
    return rows


def budgets(table: pd.DataFrame) -> list[tuple[str, str, int]]:
    """(profile, preset, steps) of every reported profile's Table II runs (no overrides), shortest budget last."""
    table = table[table["profile"].map(lambda p: PROFILES[p].reported if p in PROFILES else True)
                  & (table["overrides"] == "{}")]
    keys = table[["profile", "preset", "steps"]].drop_duplicates().itertuples(index=False, name=None)
    return sorted(keys, key=lambda k: (-k[2], k[0], k[1] != "paper"))


def counts(table: pd.DataFrame) -> dict:
    """The counts every page states, computed here once: runs, cells and core-hours per profile and in all."""
    per_profile = {profile: {"runs": len(group), "cells": int(group["cell"].nunique()),
                             "core_hours": float(group["compute_seconds"].sum() / 3600.0)}
                   for profile, group in table.groupby("profile", sort=True)}
    return {"runs": len(table), "cells": int(table["cell"].nunique()),
            "core_hours": float(table["compute_seconds"].sum() / 3600.0), "per_profile": per_profile,
            "one_run": one_run_cost(table), "to_paper_runs": cost_to_paper_runs(table)}


CLUSTER_CORES = (32, 128)
"""The Ray clusters the projected cost of the paper's 30 runs per cell is stated for (data/README.md's recipe)."""


def cost_to_paper_runs(table: pd.DataFrame) -> dict:
    """The projected cost of bringing every CAMPAIGN_PROFILE cell (the matched-control arms included) from the
    seeds it has to the paper's 30 runs: per cell the median compute of its committed runs times the runs it
    lacks, summed, in core-hours; and the wall hours on each of CLUSTER_CORES cores, at least core-hours / cores
    and never less than the longest committed run (one run is one core's work; the bound assumes the runs pack
    perfectly)."""
    runs = table[table["profile"] == CAMPAIGN_PROFILE]
    if runs.empty:
        return {"runs": 0, "core_hours": 0.0, "wall_hours": {}}
    per_cell = runs.groupby("cell").agg(seconds=("compute_seconds", "median"), seeds=("seed", "nunique"))
    lacking = (PAPER_PROTOCOL["runs"] - per_cell["seeds"]).clip(lower=0)
    core_hours = float((per_cell["seconds"] * lacking).sum() / 3600.0)
    longest = float(runs["compute_seconds"].max() / 3600.0)
    return {"cells": len(per_cell), "runs": int(lacking.sum()), "core_hours": core_hours,
            "wall_hours": {str(cores): max(core_hours / cores, longest) for cores in CLUSTER_CORES}}


def one_run_cost(table: pd.DataFrame) -> dict:
    """What rerunning one run at the paper's budget costs: per problem and algorithm, the median core-minutes
    of the committed CAMPAIGN_PROFILE runs of the `paper` preset (training, tests and re-tests, every segment),
    and the machines (run.json's cpu, up to the ';') those runs were made on."""
    runs = table[(table["profile"] == CAMPAIGN_PROFILE) & (table["preset"] == "paper") & (table["overrides"] == "{}")]
    minutes = {problem: {algo: float(group["compute_seconds"].median() / 60.0)
                         for algo, group in by_problem.groupby("algo", sort=True)}
               for problem, by_problem in runs.groupby("problem", sort=True)}
    machines = sorted({cpu.split(";")[0].strip() for cpu in runs["cpu"] if cpu != "unrecorded"})
    return {"profile": CAMPAIGN_PROFILE, "median_core_minutes": minutes, "machines": machines}


def evaluate(table: pd.DataFrame, paper: dict) -> dict:
    """The verdicts (verdicts.json's core): the rules, the counts, and per budget the claims and (at the paper's 5M
    samples) Table II's cells."""
    out = {"rules": RULES, "counts": counts(table),
           "claims": [{"id": c.id, "brief": c.brief, "section": c.section, "quote": c.quote, "kind": c.kind,
                       "direction": c.direction if c.kind == "directional" else None,
                       "comparisons": [list(pair) for pair in c.comparisons], "measures": list(c.measures)}
                      for c in CLAIMS],
           "budgets": []}
    for profile, preset, steps in budgets(table):
        same = table[(table["profile"] == profile) & (table["steps"] == steps) & (table["overrides"] == "{}")]
        runs, competitors = same[same["preset"] == preset], same[same["preset"] == COMPETITOR_FALLBACK_PRESET]
        name = f"{profile}/{preset}"
        seeds = runs.groupby("cell")["seed"].nunique()
        entry = {"budget": name, "profile": profile, "preset": preset, "steps": int(steps),
                 "paper_budget": is_paper_budget(steps),
                 "seeds_per_cell": [int(seeds.min()), int(seeds.max())],
                 "claims": [evaluate_claim(c, runs, competitors, paper, m, name, is_paper_budget(steps))
                            for c in CLAIMS for m in c.measures]}
        if entry["paper_budget"]:
            entry["cells"] = evaluate_cells(runs, paper, name)
        out["budgets"].append(entry)
    return json_safe(out)


FIRST_STAGE_SEEDS = 5
"""The claims campaign's stage one ran seeds 0 to FIRST_STAGE_SEEDS - 1 in every cell; stage two adds 5-9."""


def open_mdds(comparisons: list[dict]) -> list[float]:
    """The MDDs of the comparisons still open (no significant difference): the differences they could detect."""
    return [c["mdd"] for c in comparisons
            if c.get("status") == "no significant difference" and c.get("mdd") is not None]


def open_mdd(claim: dict) -> float | None:
    """The largest MDD among a claim's open comparisons (None when none is open)."""
    values = open_mdds(claim["comparisons"])
    return max(values) if values else None


def seeds_changed(table: pd.DataFrame, paper: dict) -> dict:
    """What the seeds beyond stage one's changed at the paper's budget: every claim (with the largest MDD of its
    open comparisons, those with no significant difference: the difference they could have detected; None when
    none is open) and every Table II cell (with its MDD where *consistent*), judged on seeds 0-4 alone and on all
    seeds, side by side. Only the paper's budget is judged; shorter ones have 5 seeds."""
    at_5m = table[table["steps"] == PAPER_PROTOCOL["steps"]]
    before, after = ({b["budget"]: b for b in evaluate(runs, paper)["budgets"]}
                     for runs in (at_5m[at_5m["seed"] < FIRST_STAGE_SEEDS], at_5m))
    claims, cells = [], []
    for name, new in after.items():
        old = before.get(name, {"claims": [], "cells": []})
        old_claims = {(c["claim"], c["measure"]): c for c in old["claims"]}
        old_cells = {(c["problem"], c["algo"]): c for c in old.get("cells", [])}
        for b in new["claims"]:
            a = old_claims.get((b["claim"], b["measure"]), {"status": "not run", "comparisons": []})
            claims.append({"budget": name, "claim": b["claim"], "measure": b["measure"], "before": a["status"],
                           "after": b["status"], "mdd_before": open_mdd(a), "mdd_after": open_mdd(b)})
        for b in new.get("cells", []):
            a = old_cells.get((b["problem"], b["algo"]), {"status": "not run", "n": None})
            cells.append({"budget": name, "problem": b["problem"], "algo": b["algo"],
                          "n_before": a.get("n"), "n_after": b.get("n"), "before": a["status"], "after": b["status"],
                          "mdd_before": a.get("mdd"), "mdd_after": b.get("mdd")})
    return {"first_stage_seeds": FIRST_STAGE_SEEDS, "claims": claims, "cells": cells}


def all_verdicts(table: pd.DataFrame, paper: dict) -> dict:
    """evaluate()'s verdicts and what the seeds beyond stage one changed (campaign_plan.judged adds stage two's
    plan: verdicts.json's content)."""
    return {**evaluate(table, paper), "seeds_changed": json_safe(seeds_changed(table, paper))}


def format_verdicts(verdicts: dict) -> str:
    """verdicts.json's text: sorted keys, one-space indent, floats in repr, no NaN (stable bytes, strict JSON)."""
    return json.dumps(verdicts, indent=1, sort_keys=True, allow_nan=False) + "\n"


def read_verdicts(path: Path = VERDICTS_JSON) -> dict:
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
    return verdicts
