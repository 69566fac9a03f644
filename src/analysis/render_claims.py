"""The claims in Markdown: those of Sec. III (the derivations) from derivations.json, those of Sec. VI from
paper/verdicts.json, each claim per preset with its verdict and the reason, the comparisons where the rank test and
Welch disagree, and what the choice of measure moves."""
from __future__ import annotations

from collections.abc import Callable

from algorithms.names import ALGORITHM_NAMES, SHORT_PROBLEM_NAMES
from analysis.claims import CLAIMS, COMPETITOR_FALLBACK_PRESET, OWN_COMPETITOR_RUNS, BestChanged, Claim
from analysis.records import Budget, ClaimResult, ComparisonStatus, JsonObject, Verdicts
from analysis.render import (
    CLAIM_BRIEFS,
    claim_result,
    comparison_summary,
    measure_label,
    p_value,
    paper_budgets,
    percent,
    preset_label,
    table,
    tally,
)

DERIVATION_CLAIMS = (
    ("Eq. 17 is the closed-form maximiser of the dual problem Eq. 11", ("eq17-maximises-eq11",),
     "with mu_t from the text after Eq. 16; Eq. 15 as printed is wrong, E3"),
    ("With rho = 1 the dual is the arithmetic average of Eq. 8 and the update is RAC's", ("rho1-is-eq8-average",),
     "Eq. 9 as printed is wrong, E1"),
    ("With rho = 1, Eqs. 18-19 are equivalent to Eq. 5 (PD-RAC generalises RAC)",
     ("eq18-rho1-is-eq5", "pdrac-rho1-is-rac"), "real trajectories, 1e-8"),
)
"""The claims of Sec. III that derivation checks (src/derivations.py, derivations.json) test: (claim, the checks,
a note)."""
TESTED_CLAIMS = (
    ("Fig. 1: Eq. 17 applied once for large t is biased; the periodic rule is not",
     "tests/test_fig1.py::test_eq17_bias_grows_with_t_and_the_periodic_rule_removes_it; paper/figures/fig1_bias.png "
     "(src/fig1_bias.py)"),
)
"""The claims of Sec. III that a test of the suite holds: (claim, the test)."""


def derivation_status(derivations: JsonObject | None, checks: tuple[str, ...]) -> str:
    """"verified" where every check passed (derivations.json), "fails" where one did not, "not yet checked" where
    one has no result."""
    records = [(derivations or {}).get(name) for name in checks]
    if any(record is None for record in records):
        return "not yet checked"
    return "verified" if all(record["passed"] for record in records if record is not None) else "fails"


def derivation_rows(derivations: JsonObject | None) -> list[tuple[str, str, str]]:
    """(claim, status, evidence) for the claims of Sec. III: each derivation check's status (derivation_status),
    then the claims a test holds ("tested"); Table II's cells and the claims of Sec. VI have their own sections."""
    return ([(claim, derivation_status(derivations, checks), f"derivations: {' and '.join(checks)} ({note})")
             for claim, checks, note in DERIVATION_CLAIMS]
            + [(claim, "tested", test) for claim, test in TESTED_CLAIMS])


def _claim_rows(budgets: list[Budget], label: Callable[[Claim], str],
                verdict_text: Callable[[ClaimResult], str]) -> list[list[str]]:
    """One row per claim on its headline measure (the first of Claim.measures; the others are the
    measure-sensitivity line's): ``label(claim)``, the measure, then ``verdict_text(result)`` per budget ("-" where
    the budget has no verdict on it)."""
    rows = []
    for claim in CLAIMS:
        measure = claim.measures[0]
        results = [claim_result(b, claim.id, measure) for b in budgets]
        if any(results):
            rows.append([label(claim), measure_label(measure)]
                        + ["-" if r is None else verdict_text(r) for r in results])
    return rows


def claim_reason(result: ClaimResult, preset: str) -> str:
    """A claim's one-line reason: its comparisons by outcome, the largest undecided MDD as a % of the paper's
    PD-RAC value, and the competitors taken from another preset's runs."""
    comparisons = result["comparisons"]
    pct = [p for c in comparisons
           if c.get("status") == ComparisonStatus.UNDECIDED and (p := c.get("mdd_pct")) is not None]
    borrowed = sorted({ALGORITHM_NAMES[c["theirs"]] for c in comparisons
                       if c.get("theirs_preset") and c["theirs_preset"] != preset})
    return (comparison_summary(result, with_mdd=False)
            + (f"; undecided ones could detect {percent(min(pct))}-{percent(max(pct))} of the paper's PD-RAC value"
               if len(pct) > 1 else f"; the undecided one could detect {percent(pct[0])} of the paper's PD-RAC "
               "value" if pct else "")
            + (f"; {', '.join(borrowed)} from the {preset_label(COMPETITOR_FALLBACK_PRESET)} runs (fewer than "
               f"{OWN_COMPETITOR_RUNS} under this preset yet)" if borrowed else ""))


def claims_table(verdicts: Verdicts, only_paper_budget: bool = True) -> list[str]:
    """The claims of Sec. VI: per claim and measure, the status under each preset (at the paper's budget, or at
    every budget), with its comparisons grouped by status."""
    budgets = paper_budgets(verdicts) if only_paper_budget else verdicts["budgets"]
    if not budgets:
        return ["_No runs yet._"]
    header = ["claim (the paper's words)", "measure"] + [
        preset_label(b["preset"]) + ("" if only_paper_budget else f", {b['profile']} ({b['steps']:,} samples)")
        for b in budgets]
    return table(header, _claim_rows(budgets, lambda c: f"{c.section}: \"{c.quote}\"", lambda r: (
        f"**{r['status']}** ({r['family']['size']} tested; {comparison_summary(r)})")))


def claims_brief_table(verdicts: Verdicts) -> list[str]:
    """The README's claims table: per claim and measure at 5M, the status under each preset and how many
    comparisons went which way."""
    budgets = paper_budgets(verdicts)

    def brief(result: ClaimResult) -> str:
        pct = [p for c in result["comparisons"]
               if c.get("status") == ComparisonStatus.UNDECIDED and (p := c.get("mdd_pct")) is not None]
        spread = percent(min(pct)) + ("" if len(pct) == 1 else f"-{percent(max(pct))}") if pct else ""
        return (f"**{result['status']}** ({tally([c['status'] for c in result['comparisons']])}"
                + (f"; MDD {spread} of the paper's PD-RAC value" if pct else "") + ")")

    rows = _claim_rows(budgets, lambda c: f"{c.brief} ({c.section})", brief)
    return table(["claim", "measure"] + [preset_label(b["preset"]) for b in budgets], rows)


def claims_section(verdicts: Verdicts) -> list[str]:
    """The claims of Sec. VI, each quoted, with its verdict under each preset and a one-line reason."""
    budgets = paper_budgets(verdicts)
    lines = []
    for claim in CLAIMS:
        measure = claim.measures[0]
        lines.append(f"- **{claim.brief}** ({claim.section}: \"{claim.quote}\"; {measure_label(measure)}):")
        for b in budgets:
            r = claim_result(b, claim.id, measure)
            if r:
                lines.append(f"  - {preset_label(b['preset'])}: **{r['status']}**, {r['family']['size']} tested; "
                             f"{claim_reason(r, b['preset'])}.")
    return [*lines, "", *rank_disagreements(verdicts)]


def rank_disagreements(verdicts: Verdicts) -> list[str]:
    """The 5M comparisons where Mann-Whitney's rank test (Holm) and Welch's disagree at alpha, as a table: on
    bimodal, all-or-nothing outcomes the mean and the ranks can tell different stories."""
    rows = [[CLAIM_BRIEFS.get(r["claim"], r["claim"]), measure_label(r["measure"]), preset_label(b["preset"]),
             f"PD-RAC vs {ALGORITHM_NAMES[c['theirs']]} on {SHORT_PROBLEM_NAMES[c['problem']]}",
             p_value(c["p_holm"]).lstrip("= "), p_value(c["p_mann_whitney_holm"]).lstrip("= ")]
            for b in paper_budgets(verdicts) for r in b["claims"] for c in r["comparisons"]
            if c.get("rank_test_disagrees")]
    if not rows:
        return ["The rank test (Mann-Whitney, Holm in the same family) and Welch agree at alpha everywhere."]
    return ["Where the rank test (Mann-Whitney, Holm in the same family) and Welch disagree at alpha:", "",
            *table(["claim", "measure", "preset", "comparison", "Welch Holm p", "rank Holm p"], rows)]


def sensitivity_lines(verdicts: Verdicts) -> list[str]:
    """The measure-sensitivity line (every cell and claim whose verdict the choice of measure moves) and the runs
    whose best-so-far policy changed during its final tests, per 5M budget."""
    lines = []
    for b in paper_budgets(verdicts):
        moved = [(f"{SHORT_PROBLEM_NAMES[m['problem']]} {ALGORITHM_NAMES[m['algo']]}" if m["kind"] == "table2"
                  else CLAIM_BRIEFS.get(m["claim"], m["claim"])) + f" ({m['headline']} -> {m['other']})"
                 for m in b.get("measure_sensitivity", [])]
        none_changed: BestChanged = {"runs": 0, "of": 0, "cells": {}}
        changed = b.get("best_changed", none_changed)
        cells = "; ".join(f"{cell.split('/', 1)[1]} seed{'s' * (len(seeds) > 1)} {', '.join(map(str, seeds))}"
                          for cell, seeds in changed["cells"].items())
        lines.append(f"- {preset_label(b['preset'])}: verdicts that move from the best-so-far policy, re-tested, to "
                     f"the current policy: {', '.join(moved) or 'none'}. The best-so-far policy changed during the "
                     f"final tests in {changed['runs']} of {changed['of']} runs ({cells or 'none'}): there the paper's "
                     "tests of the best policy so far mix policies, and the re-test of the last one estimates them "
                     "only approximately.")
    return lines
