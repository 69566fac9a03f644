"""The reproduction's summary (REPORT.md's opening and the README's results block), every number from
paper/verdicts.json and the controls' data: scope, PD-RAC against the paper, Table II by verdict, the claims, the
baselines, the strongest evidence on the cause, what more seeds could decide, and the conclusion.
"""
from __future__ import annotations

from algorithms.names import (
    ALGORITHM_IDS,
    ALGORITHM_NAMES,
    PAPER_PROBLEMS,
    PROBLEM_NAMES,
    SHORT_PROBLEM_NAMES,
)
from analysis.causes import NOT_RUN_YET, history_findings, step_size_findings, switch_findings
from analysis.claims import CLAIMS, OWN_COMPETITOR_RUNS, Claim
from analysis.judging import COMPARISON_STATUSES
from analysis.records import (
    UNJUDGED,
    ArmComparison,
    Budget,
    Cell,
    CellStatus,
    ClaimStatus,
    ComparisonStatus,
    Controls,
    Verdicts,
)
from analysis.render import (
    PRESET_PHRASES,
    README_BEGIN,
    README_END,
    cell_mdd,
    cell_size,
    claim_result,
    headline_cells,
    in_percent,
    measure_label,
    p_value,
    paper_budgets,
    percent,
    percent_range,
    preset_label,
    seeds_label,
    shown_number,
)
from analysis.render_causes import STEP_SIZE_PATTERN, cause_lines, second_simulator_readings
from analysis.render_claims import DERIVATION_CLAIMS, claims_brief_table, derivation_status
from analysis.render_runs import counts_line
from analysis.render_table2 import compact_cell_table, lunar_lander_line

LEAD_CLAIMS = tuple(c for c in CLAIMS if c.kind == "directional" and c.direction == "ahead")
"""The paper's claims that PD-RAC leads another algorithm."""


def _supported_leads(budgets: list[Budget]) -> list[tuple[Claim, Budget]]:
    """Each lead claim and preset where the claim is supported on its headline measure."""
    return [(c, b) for c in LEAD_CLAIMS for b in budgets
            if (r := claim_result(b, c.id, c.measures[0])) and r["status"] == ClaimStatus.SUPPORTED]


def _cells_by_status(cells: list[Cell], status: CellStatus) -> list[Cell]:
    return [c for c in cells if c["status"] == status]


def _cell_names(cells: list[Cell]) -> str:
    return ", ".join(f"{SHORT_PROBLEM_NAMES[c['problem']]} {ALGORITHM_NAMES[c['algo']]}"
                     + (f" {cell_size(c)}" if cell_size(c) != "-" else "") for c in cells)


def _matched_idp(controls: Controls) -> ArmComparison | None:
    """The 5M matched control's comparison of the authors' PD-RAC with RAC given its step sizes on IDP."""
    record = controls["matched_control_claims"]
    return next((c for c in (record or {}).get("comparisons", []) if c["arm"] == "rac_matched"
                 and c["setting"] == PROBLEM_NAMES["inverted_double_pendulum"] and c.get("mean")), None)


def summary(verdicts: Verdicts, controls: Controls, root: str = "") -> list[str]:
    """The reproduction in a few short lines, every number from verdicts.json and the controls' data: the conclusion
    those numbers support, the scope, PD-RAC against the paper problem by problem, Table II's cells by verdict, the
    claims, the baselines, the strongest evidence on the cause of the PD-RAC-RAC gap, the earlier state of the
    authors' code, the second simulator and what more seeds could decide; the detail is in the sections below it.
    ``root``: the page's way to paper/ (its links)."""
    budgets = paper_budgets(verdicts)
    if not budgets:
        return ["_No runs at the paper's 5M samples yet._"]
    labels = " / ".join(preset_label(b["preset"]) for b in budgets)
    checks = [derivation_status(controls["derivations"], names) for _, names, _ in DERIVATION_CLAIMS]
    verified = f"{checks.count('verified')} of {len(checks)} derivation checks verified"
    lines = ["- **In short**: " + (f"the derivations of Sec. III hold ({verified}). " if set(checks) == {"verified"}
                                    else f"the derivations of Sec. III: {verified}. ")
             + _conclusion(budgets, controls),
             f"- **Scope**: 5M samples per run (the paper's budget), {seeds_label(verdicts)} (the paper: "
             f"{verdicts['rules']['paper_runs']}), with "
             + " and with ".join(PRESET_PHRASES[b["preset"]] for b in budgets)
             + ("" if all(b["preset"] != "authors" for b in budgets) else
                " (our re-implementation of the code they released)")
             + "; judged on the policy the paper tests (the best so far), re-tested on fresh episodes.",
             f"- **PD-RAC against the paper** ({labels}): " + "; ".join(
                 f"{SHORT_PROBLEM_NAMES[problem]} " + " / ".join(
                     _brief_verdict(next(c for c in headline_cells(b) if c["problem"] == problem
                                         and c["algo"] == "pdrac")) for b in budgets) for problem in PAPER_PROBLEMS)
             + ".",
             f"- **Table II** ({labels}): " + " / ".join(_cell_counts(b) for b in budgets) + "."
             + "".join(dict.fromkeys(_order_caveat(_cells_by_status(headline_cells(b), CellStatus.REPRODUCED))
                                     for b in budgets)),
             f"- **The claims**: {_claims_line(budgets)}",
             f"- **The baselines**: {_baselines_line(budgets)}"]
    idp = _matched_idp(controls)
    if idp:
        lines.append("- **The strongest evidence on the cause of the paper's PD-RAC-RAC gap** (E19): on IDP at 5M "
                     f"(current policy) RAC given PD-RAC's alpha and beta reaches {shown_number(idp['mean'][1])} ± "
                     f"{shown_number(idp['std'][1])} (n = {idp['n'][1]}), the authors' "
                     f"PD-RAC {shown_number(idp['mean'][0])} ± {shown_number(idp['std'][0])} (n = {idp['n'][0]}): "
                     f"PD-RAC {idp['status']} (Holm p {p_value(idp['p_holm'])}); on the other problems that control is "
                     + _matched_elsewhere(controls) + _k3_idp(controls) + ".")
    switches = switch_findings(controls["authors_switches"])
    if switches:
        lines.append("- **The authors' departures one at a time** (their PD-RAC, each switch set back to Table I's "
                     "value, 5M, best so far re-tested; tables/authors_switches.md): "
                     + " ".join(f"{SHORT_PROBLEM_NAMES[p]}: {finding}." for p, finding in switches.items()))
    lines.append(_code_history(controls))
    lines.append(_second_simulator(controls))
    more, plan = verdicts.get("stage_three"), verdicts.get("stage_two")
    if more is not None and plan is not None:
        lines.append(f"- **More seeds**: of the tests still open, {len(more['tests'])} could be decided at "
                     f"{more['seeds']} seeds a side (seeds {plan['seeds']}-{more['seeds'] - 1}: "
                     f"{more['core_hours']:.1f} core-hours; [claims_detail.md]({root}claims_detail.md))"
                     + (f"; {_stage_two_open(verdicts)} stay open at {plan['seeds']} seeds a side"
                        if _stage_two_open(verdicts) else "") + ".")
    return lines


def _cell_counts(budget: Budget) -> str:
    """One preset's Table II cells by verdict: how many of the judged cells reproduce, are higher, lower (each named
    with its gap) and undecided (with the range of their MDDs), and how many have one run or none."""
    judged = [c for c in headline_cells(budget) if c["status"] not in UNJUDGED]
    repro, higher, lower, open_ = (_cells_by_status(judged, s) for s in (CellStatus.REPRODUCED, CellStatus.HIGHER,
                                                                          CellStatus.LOWER, CellStatus.UNDECIDED))
    untestable = len(_cells_by_status(headline_cells(budget), CellStatus.NOT_TESTABLE))
    not_run = len(_cells_by_status(headline_cells(budget), CellStatus.NOT_RUN))
    mdds = [m for c in open_ if (m := c.get("mdd_pct")) is not None and in_percent(c)]
    return (f"{len(repro)} of {len(judged)} reproduce, {len(higher)} higher, {len(lower)} lower"
            + (f" ({_cell_names(lower)})" if lower else "") + f", {len(open_)} undecided"
            + (f" (MDD {percent_range(mdds)})" if mdds else "")
            + (f", {untestable} with one run" if untestable else "") + (f", {not_run} not run" if not_run else ""))


def _claims_line(budgets: list[Budget]) -> str:
    """The claims in one line: of the paper's claims that PD-RAC leads, which are supported under which preset (and,
    where they are inconclusive, on how many problems PD-RAC is ahead); every other claim with its verdict per preset
    (in the presets' order, named), and the other measure's verdict where it differs (measure_sensitivity)."""
    supported = [f"{c.brief} ({preset_label(b['preset'])})" for c, b in _supported_leads(budgets)]
    text = (f"of the paper's {len(LEAD_CLAIMS)} claims that PD-RAC leads, "
            + (f"supported: {', '.join(supported)}" if supported
               else f"none is supported {_under(budgets, either=True)}")
            + "".join(_mostly_ahead(b) for b in budgets))
    labels = " / ".join(preset_label(b["preset"]) for b in budgets)
    for claim in (c for c in CLAIMS if c not in LEAD_CLAIMS):
        words = [_claim_word(b, claim) for b in budgets]
        text += f"; {claim.brief}: " + (f"{words[0]} {_under(budgets)}" if len(set(words)) == 1
                                        else f"{' / '.join(words)} ({labels})")
    return text + "".join(_fallback_note(b) for b in budgets) + "."


def _under(budgets: list[Budget], either: bool = False) -> str:
    """"under each preset" ("under either preset" where a negation precedes it), or with one preset "with Table I's
    settings" (its phrase)."""
    if len(budgets) == 1:
        return f"with {PRESET_PHRASES[budgets[0]['preset']]}"
    return "under either preset" if either else "under each preset"


def _claim_word(budget: Budget, claim: Claim) -> str:
    """A claim's verdict under one preset on its headline measure, with the other measure's where that differs."""
    result = claim_result(budget, claim.id, claim.measures[0])
    if result is None:
        return "not run"
    moved = next((m for m in budget.get("measure_sensitivity", [])
                  if m["kind"] == "claim" and m.get("claim") == claim.id), None)
    return result["status"] + (f" (on the {measure_label(moved['measure'])}: {moved['other']})" if moved else "")


def _k3_idp(controls: Controls) -> str:
    """The strongest-evidence line's clause on IDP under the authors' code of 21 November 2018, whose PD-RAC (K = 3)
    reproduces the paper's value: PD-RAC against RAC at its step sizes (causes.step_size_findings)."""
    finding = step_size_findings(controls["code_history"]).get("inverted_double_pendulum")
    return (f"; with their code of 21 November 2018 (K = 3; current policy), {finding}" if finding else "")


def _second_simulator(controls: Controls) -> str:
    """Whether the step-size pattern found on Bullet holds on MuJoCo's pendulums, per task, or that they are not run
    yet (render_causes.second_simulator_readings)."""
    run, bullet = second_simulator_readings(controls["mujoco_control"],
                                            controls["matched_control_claims"])
    if not run:
        return ("- **A second simulator**: the step-size finding on MuJoCo's pendulums is not run yet "
                "(`./run_all.sh mujoco`).")
    return (f"- **A second simulator** (gymnasium's MuJoCo pendulums, not in the paper; 5M, current policy): "
            f"\"{STEP_SIZE_PATTERN}\" " + "; ".join(
                f"{r['pattern']} on {r['task']} (Bullet: {bullet.get(r['task'], 'not run')})" for r in run) + ".")


def _code_history(controls: Controls) -> str:
    """What the authors' code of 21 November 2018 gives the cells it was run on (causes.history_findings), each with
    its verdict against the paper's value, or that it is not run yet."""
    findings = history_findings(controls["code_history"])
    run = [(cell, finding) for cell, finding in findings.items() if finding != NOT_RUN_YET]
    head = ("- **An earlier state of the authors' code** (their code of 21 November 2018, E23; 5M, best so far "
            "re-tested)")
    if not run:
        return f"{head}: not run yet (`./run_all.sh history`)."
    return (f"{head}: " + "; ".join(f"{SHORT_PROBLEM_NAMES[p]} {ALGORITHM_NAMES[a]}: {finding}"
                                   for (p, a), finding in run) + ".")


def _brief_verdict(cell: Cell) -> str:
    """A cell's verdict and size in a few words: "-95%", "+38%", "reproduced", "undecided (MDD 144%)", "not run"."""
    if cell["status"] in (CellStatus.HIGHER, CellStatus.LOWER):
        rank = cell.get("test") == "zero-spread rank test"
        return f"{cell['status']} ({cell_size(cell)})" if rank else cell_size(cell)
    if cell["status"] == CellStatus.UNDECIDED:
        return f"undecided (MDD {cell_mdd(cell)})" if cell.get("mdd") is not None else "undecided (rank test)"
    return cell["status"]


def _order_caveat(reproduced: list[Cell]) -> str:
    """Where a reproduced cell's margin is wider than the paper's gap between PD-RAC and another algorithm on the
    problem: reproducing each cell there does not reproduce their order (the claims test that)."""
    named = []
    for problem in dict.fromkeys(c["problem"] for c in reproduced):
        cells = [c for c in reproduced if c["problem"] == problem and c.get("test") != "zero-spread rank test"]
        paper = {c["algo"]: c["paper"]["mean"] for c in reproduced if c["problem"] == problem}
        if "pdrac" not in paper or not cells:
            continue
        gaps = [abs(paper["pdrac"] - v) for a, v in paper.items() if a != "pdrac" and v > 0]
        if gaps and max(c["margin"] for c in cells) > min(gaps):
            named.append(f"On {SHORT_PROBLEM_NAMES[problem]} the 10% margin ({max(c['margin'] for c in cells):.1f}) "
                         "is wider than the paper's smallest gap between PD-RAC and another algorithm "
                         f"({min(gaps):.2f}): its reproduced cells do not show the paper's order (the claims test it).")
    return "".join(f" {n}" for n in named)


def _fallback_note(budget: Budget) -> str:
    """The competitors a budget's claims took from the Table I settings' runs (claims.competitor_preset), named."""
    taken = {(c["theirs"], c["problem"]) for r in budget["claims"] for c in r["comparisons"]
             if c.get("theirs_preset") and c["theirs_preset"] != budget["preset"]}
    if not taken:
        return ""
    algos = [a for a in ALGORITHM_IDS if any(t[0] == a for t in taken)]
    counted = {a: sum(t[0] == a for t in taken) for a in algos}
    return (f"; where {PRESET_PHRASES[budget['preset']]} has fewer than {OWN_COMPETITOR_RUNS} runs of a competitor, "
            "the Table I settings' runs stand in: " + ", ".join(f"{ALGORITHM_NAMES[a]} on {n} problem{'s' * (n != 1)}"
                                          for a, n in counted.items()))


def _matched_elsewhere(controls: Controls) -> str:
    """The 5M matched control's other settings (not IDP) by status: "undecided on 4, equivalent on 1"."""
    record = controls["matched_control_claims"] or {}
    statuses = [c["status"] for c in record.get("comparisons", []) if c["arm"] == "rac_matched"
                and c["setting"] != PROBLEM_NAMES["inverted_double_pendulum"]]
    return ", ".join(f"{status} on {statuses.count(status)}" for status in COMPARISON_STATUSES
                     if status in statuses) or "not run"


def _stage_two_open(verdicts: Verdicts) -> int:
    """How many tests stage two's plan lists as still open with its seeds (stage_two's ``seeds``) in every cell."""
    plan = verdicts.get("stage_two")
    return sum(min(t["seeds_now"]) >= plan["seeds"] for t in plan["tests"]) if plan else 0


def _baselines_line(budgets: list[Budget]) -> str:
    """How the competitors' cells (RAC, ARS, PPO-Linear) compare with the paper's, per preset, from the counts: how
    many are higher (and the smallest such gap) and how many reproduce; whether, with Table I's settings, most of them
    do not reproduce (Table II names each)."""
    parts, mostly = [], False
    for b in budgets:
        theirs = [c for c in headline_cells(b) if c["algo"] != "pdrac" and c["status"] not in UNJUDGED]
        if not theirs:
            continue
        higher = _cells_by_status(theirs, CellStatus.HIGHER)
        smallest = min((d for c in higher if (d := c.get("diff_pct")) is not None and in_percent(c)),
                       default=None)
        parts.append(f"{preset_label(b['preset'])}: {len(higher)} of {len(theirs)} competitor cells higher"
                     + (f" (the smallest gap {percent(smallest, signed=True)})" if smallest is not None else "")
                     + f", {len(_cells_by_status(theirs, CellStatus.REPRODUCED))} reproduce")
        mostly = mostly or (b["preset"] == "paper" and len(higher) * 2 > len(theirs))
    if not parts:
        return "no competitor cell has runs yet."
    verdict = " With Table I's settings the paper's baselines mostly do not reproduce: they are stronger here." \
        if mostly else ""
    return "; ".join(parts) + "." + verdict


def _mostly_ahead(budget: Budget) -> str:
    """Where a budget's claims that PD-RAC leads one algorithm are inconclusive: on how many problems it is ahead,
    e.g. "; with the authors' code PD-RAC is ahead of RAC on 4 of 6 problems and of ARS on 5 of 6 (inconclusive:
    the claims need all)"."""
    parts = []
    for claim in LEAD_CLAIMS:
        result = claim_result(budget, claim.id, claim.measures[0])
        theirs = {c["theirs"] for c in result["comparisons"]} if result else set()
        if result and result["status"] == ClaimStatus.INCONCLUSIVE and len(theirs) == 1:
            ahead = sum(c["status"] == ComparisonStatus.AHEAD for c in result["comparisons"])
            parts.append(f"of {ALGORITHM_NAMES[theirs.pop()]} on {ahead} of {len(result['comparisons'])}")
    if not parts:
        return ""
    return (f"; with {PRESET_PHRASES[budget['preset']]} PD-RAC is ahead {' and '.join(parts)} problems "
            "(inconclusive: the claims need all)")


def _conclusion(budgets: list[Budget], controls: Controls) -> str:
    """From the counts: on how many problems PD-RAC's own Table II value reproduces under each preset and whether any
    of the paper's claims that PD-RAC leads is supported; from the 5M matched control, where PD-RAC beats RAC as the
    authors ran them, and the one-sentence conclusion those support (_so)."""
    values = []
    for b in budgets:
        pdrac = [c for c in headline_cells(b) if c["algo"] == "pdrac" and c["status"] not in UNJUDGED]
        values.append(f"{len(_cells_by_status(pdrac, CellStatus.REPRODUCED))} of {len(pdrac)} problems with "
                      f"{PRESET_PHRASES[b['preset']]}")
    supported_leads = [f"{c.brief}, {preset_label(b['preset'])}" for c, b in _supported_leads(budgets)]
    text = (f"PD-RAC's own Table II value reproduces on {' and on '.join(values)}; of the paper's "
            f"{len(LEAD_CLAIMS)} claims that PD-RAC leads, "
            + (f"{len(supported_leads)} {'is' if len(supported_leads) == 1 else 'are'} supported "
               f"({', '.join(supported_leads)})" if supported_leads
               else f"none is supported {_under(budgets, either=True)}")
            + ".")
    record = controls["matched_control_claims"] or {}
    by_setting: dict[str, dict[str, ArmComparison]] = {}
    for c in record.get("comparisons", []):
        by_setting.setdefault(c["setting"], {})[c["arm"]] = c
    leads_rac = [(setting, arms) for setting, arms in by_setting.items()
                 if arms.get("rac", {}).get("status") == ComparisonStatus.AHEAD]
    if leads_rac:
        text += (f" With the authors' code PD-RAC beats RAC on {' and '.join(s for s, _ in leads_rac)} (5M, current "
                 "policy).")
    return text + _so(bool(supported_leads), leads_rac)


def _so(any_lead_supported: bool, leads_rac: list[tuple[str, dict[str, ArmComparison]]]) -> str:
    """The conclusion in one sentence, where the data bear it: no claim that PD-RAC leads is supported, and on a
    problem where PD-RAC beats RAC as the authors ran them, RAC given PD-RAC's step sizes is ahead of PD-RAC
    ("behind": it does better) or equivalent to it within the margin ("matches it"), and on no such problem is PD-RAC
    ahead of that RAC. The problems where that RAC arm is undecided or not run are named as left open."""
    words = {ComparisonStatus.BEHIND: "does better than PD-RAC",
             ComparisonStatus.EQUIVALENT: "matches PD-RAC within the margin"}
    matched = [(setting, arms.get("rac_matched")) for setting, arms in leads_rac]
    level = [(setting, words[row["status"]]) for setting, row in matched if row and row["status"] in words]
    if any_lead_supported or not level or any(row and row["status"] == ComparisonStatus.AHEAD for _, row in matched):
        return ""
    open_ = [f"{setting} ({_open_reading(row)})" for setting, row in matched if not row or row["status"] not in words]
    return (" So where PD-RAC beats RAC as the authors ran them, RAC given PD-RAC's step sizes "
            + "; ".join(f"{word} on {setting}" for setting, word in level)
            + ": there the step sizes alone reach PD-RAC's level, and PD-RAC's update as the authors coded it adds "
            "nothing detectable at 5M" + (f"; left open: {', '.join(open_)}" if open_ else "") + ".")


def _open_reading(row: ArmComparison | None) -> str:
    """A matched comparison that decides nothing, in words: "undecided, MDD 13%", or "not run"."""
    if not row:
        return "not run"
    pct = row.get("mdd_pct")
    return f"{row['status']}, MDD {percent(pct)}" if row.get("mdd") is not None and pct is not None else row["status"]


def readme_block(verdicts: Verdicts, controls: Controls) -> list[str]:
    """The README's results block: the summary, Table II compact (n, verdict with its size, why), the claims at 5M,
    the candidate causes."""
    return [README_BEGIN, *summary(verdicts, controls, root="paper/"), "",
            f"**Table II at the paper's budget**: 5M samples, {seeds_label(verdicts)} (the paper: "
            f"{verdicts['rules']['paper_runs']}). Per preset: n, then the verdict on the best-so-far policy re-tested, "
            "with the difference as a % of the paper's value (its units where that is at or below 0) or the MDD of "
            "an undecided cell. Details: [REPORT.md](paper/REPORT.md).", "",
            *compact_cell_table(verdicts, controls), "",
            *(lines + [""] if (lines := lunar_lander_line(verdicts, controls)) else []),
            "**The claims of Sec. VI at 5M** (Holm within each claim; each comparison in REPORT.md):",
            "", *claims_brief_table(verdicts), "",
            "**What might explain the paper's PD-RAC-RAC gap**: each candidate cause, its test's verdict and the "
            "command that reruns it:", "",
            *cause_lines(controls), "", f"Data: {counts_line(verdicts)}", README_END]
