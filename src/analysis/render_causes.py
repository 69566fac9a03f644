"""REPORT.md's and the README's causes: each candidate cause of the paper's PD-RAC-RAC gap with its test's verdict,
from the controls' data (paper/tables/*.json), and the 5M matched control inlined. Formatting from analysis.render.
"""
from __future__ import annotations

import statistics
from collections.abc import Mapping
from typing import Any, TypedDict

from algorithms.names import ALGORITHM_NAMES, PROBLEM_NAMES, SHORT_PROBLEM_NAMES
from analysis.causes import NOT_RUN_YET, history_findings, step_size_findings, switch_findings
from analysis.records import ComparisonStatus, Controls, JsonObject
from analysis.render import mdd_range, number, percent, percent_range, preset_label, table, tally


def control_line(verdict: Mapping[str, Any]) -> str:
    """One statement of a control experiment (matched_control.verdicts) with its status and settings by status."""
    if verdict["status"] == "not testable":
        return f"{verdict['statement']}: **not testable** (no setting has 2 or more runs of both arms)"
    parts = [f"{status} in {len(names)} ({'; '.join(names)})" for status, names in verdict["settings"]]
    if verdict.get("mdd_pct") and len(verdict["mdd_pct"]) == len(verdict["mdd"]):    # at 5M: % of the paper's PD-RAC
        parts.append("MDD " + "; ".join(f"{setting} {percent(m)}" for setting, m in verdict["mdd_pct"]))
    elif verdict["mdd"]:
        parts.append("MDD " + "; ".join(f"{setting} {number(m)}" for setting, m in verdict["mdd"]))
    return (f"{verdict['statement']}: **{verdict['status']}** (Holm over {verdict['family_size']} settings; "
            + "; ".join(parts) + ")")


def control_seeds(record: JsonObject) -> str:
    """The runs each setting of a control compares (its first statement's comparisons), e.g. "Inverted Pendulum
    5/5, Lunar Lander Continuous 7/5"."""
    first = record["verdicts"][0]["arm"]
    return ", ".join(f"{c['setting']} {c['n'][0]}/{c['n'][1]}" for c in record["comparisons"] if c["arm"] == first)


def rho_k_line(verdict: JsonObject) -> str:
    """One problem of the rho x K sweep (rho_k_sweep.verdicts): the cells that differ from RAC, or none."""
    name = PROBLEM_NAMES[verdict["problem"]]
    if not verdict["tested"]:
        return f"{name}: not run"
    if verdict["differ"]:
        cells = ", ".join(f"rho {d['rho']}, K {d['K']} ({d['diff']:+.0f})" for d in verdict["differ"])
        return f"{name}: {len(verdict['differ'])} of {verdict['tested']} cells differ from RAC: {cells}"
    best = verdict["largest_gain"]
    mdd = f"; paired {mdd_range(verdict['mdd'])}" if verdict.get("mdd") else ""
    return (f"{name}: no cell differs significantly from RAC (0 of {verdict['tested']}, Holm over the sweep's "
            f"{verdict['family_size']}, n = {verdict['n']}{mdd}); the largest mean gain is rho {best['rho']}, K "
            f"{best['K']}: {best['diff']:+.0f}")


def _with_k3(findings: dict[str, str], root: str) -> str:
    """The step-size bullet's clause on the authors' code of 21 November 2018 (causes.step_size_findings)."""
    if not findings:
        return ""
    return ("; with the authors' code of 21 November 2018 (K = 3; 5M, current policy): "
            + "; ".join(f"{SHORT_PROBLEM_NAMES[p]} {finding}" for p, finding in findings.items())
            + f" ([table]({root}tables/code_history.md))")


def cause_lines(controls: Controls, root: str = "paper/") -> list[str]:
    """The bullets on what might explain the paper's PD-RAC-RAC gap, each with its status from the data the command
    writes (``controls``: report.control_records) and its tables (``root``: the page's way to paper/)."""
    def matched(record: JsonObject | None) -> str:
        verdict = next((v for v in record["verdicts"] if v["arm"] == "rac_matched"), None) if record else None
        if record is None or verdict is None:
            return "not run"
        rows = [c for c in record["comparisons"] if c["arm"] == "rac_matched"]
        pcts = [p for c in rows if c["status"] == ComparisonStatus.UNDECIDED and (p := c.get("mdd_pct")) is not None]
        mdds = [m for _, m in verdict["mdd"]]
        size = (f"; MDD {percent_range(pcts)} of the paper's PD-RAC value" if pcts and len(pcts) == len(mdds)
                else f"; {mdd_range(mdds)}" if mdds else "")
        return f"**{verdict['status']}** ({tally([c['status'] for c in rows])}{size})"

    history = history_findings(controls.get("code_history"))
    derivations = controls.get("derivations") or {}
    checks = ("periodic-rule-is-reweighted-rac", "windowed-adam-moves-like-smaller-rac-steps")
    rho_k = controls.get("rho_k")
    differ = sum(len(v["differ"]) for v in rho_k["verdicts"]) if rho_k else None
    tested = sum(v["tested"] for v in rho_k["verdicts"]) if rho_k else None
    rho_k_mdds = ", ".join(f"{SHORT_PROBLEM_NAMES[v['problem']]} up to {number(v['mdd'][1])}"
                           for v in (rho_k["verdicts"] if rho_k else []) if v.get("mdd"))
    pairs = max((v["n"] or 0 for v in rho_k["verdicts"]), default=0) if rho_k else 0
    setting = rho_k.get("setting") if rho_k else None
    where = (f"PD-RAC, {preset_label(setting['preset'])}, {len(setting['problems'])} Bullet problems, "
             f"{setting['steps']:,} samples, {pairs} seeds paired; " if setting else "")
    return [
        "- **Step sizes**: in the authors' code PD-RAC steps larger than RAC (errata E19). \"PD-RAC beats RAC when "
        f"both get PD-RAC's step sizes\": 170k samples {matched(controls.get('matched_control'))}, 5M "
        f"{matched(controls.get('matched_control_claims'))} (`./run_all.sh control`: "
        f"[170k]({root}tables/matched_control.md), [5M]({root}tables/matched_control_claims.md))"
        + _with_k3(step_size_findings(controls.get("code_history")), root) + ".",
        "- **What the rule is**: on plain steps Eqs. 18-19 are RAC with a K-periodic reweighting of its steps, and the "
        "authors' windowed Adam moves nearer RAC-Adam with a smaller step than with its own (closed loop on "
        "InvertedPendulum): "
        + ", ".join(
            f"`{name}` {'PASS' if derivations[name]['passed'] else 'FAIL'}" if name in derivations else
            f"`{name}` not yet checked" for name in checks)
        + f" (`./run_all.sh derivations`: [checks]({root}tables/derivations.md)).",
        f"- **rho and K** ({where}plain steps, so not the authors' rule): (rho, K) cells that differ from RAC "
        "(rho = 1, same K), paired t-test, Holm over the sweep: "
        + (f"{differ} of {tested}" + (f" (paired MDD {rho_k_mdds}: a screen for large effects, not a showing of "
                                      "none)" if rho_k_mdds else "") if rho_k else "not run")
        + f" (`./run_all.sh rho_k`: [table]({root}tables/rho_k.md), [heat map]({root}figures/rho_k.png)).",
        second_simulator_line(controls.get("mujoco_control"), controls.get("matched_control_claims"), root),
        "- **The authors' departures one at a time** (why the authors' PD-RAC falls short of the paper at 5M; each "
        "switch set back to Table I's value, 5 seeds): "
        + "; ".join(f"{SHORT_PROBLEM_NAMES[p]}: {finding}"
                    for p, finding in switch_findings(controls.get("authors_switches")).items())
        + f" (`./run_all.sh switches`: [table]({root}tables/authors_switches.md)).",
        "- **An earlier state of the authors' code** (Table II's source is not on record; their code of 21 November "
        "2018, the last edit of the scripts of their 31-seed runs; 5M samples): "
        + ("; ".join(f"{SHORT_PROBLEM_NAMES[p]} {ALGORITHM_NAMES[a]}: {finding}" for (p, a), finding in history.items())
           if any(finding != NOT_RUN_YET for finding in history.values()) else "not run yet")
        + f" (`./run_all.sh history`: [table]({root}tables/code_history.md)).",
    ]


def _runs_a_side(row: SimulatorRow) -> str:
    """"n = PD-RAC's/the matched RAC's runs" of a second_simulator_rows row (RAC's where the matched one is missing)."""
    comparison = row.get("rac_matched") or row.get("rac") or {"n": [0, 0]}
    return f"n = {comparison['n'][0]}/{comparison['n'][1]}"


def second_simulator_readings(mujoco: JsonObject | None,
                              bullet: JsonObject | None) -> tuple[list[SimulatorRow], dict[str, str]]:
    """The MuJoCo rows of second_simulator_rows that have runs, and the Bullet pattern of each task: what the causes'
    line and the summary's say."""
    rows = second_simulator_rows(mujoco, bullet)
    return ([r for r in rows if r["simulator"] == "MuJoCo" and r["pattern"] != "not run"],
            {r["task"]: r["pattern"] for r in rows if r["simulator"] == "Bullet"})


def second_simulator_line(mujoco: JsonObject | None, bullet: JsonObject | None, root: str = "paper/") -> str:
    """The step-size finding on MuJoCo's pendulums: whether STEP_SIZE_PATTERN holds per task on MuJoCo, beside
    Bullet (second_simulator_rows: the current policy's final performance, the Bullet control's measure), or that
    no run is in yet."""
    mujoco_rows, bullet_by = second_simulator_readings(mujoco, bullet)
    result = ("not run yet (`./run_all.sh mujoco`)" if not mujoco_rows else "; ".join(
        f"{r['task']}: {r['pattern']} on MuJoCo ({_runs_a_side(r)}; {bullet_by.get(r['task'], 'not run')} on "
        "Bullet)" for r in mujoco_rows))
    return (f"- **A second simulator**: \"{STEP_SIZE_PATTERN}\" on gymnasium's MuJoCo pendulums at 5M (not in the "
            f"paper, E22; current policy): {result} ([tables/mujoco_control.md]({root}tables/mujoco_control.md)).")


def _arm_values(c: JsonObject | None, side: int) -> str:
    """One side of a comparison as "mean ± std (n)"; "-" without runs."""
    return "-" if not c or not c.get("mean") else (f"{number(c['mean'][side])} ± {number(c['std'][side])} "
                                                   f"({c['n'][side]})")


def comparison_verdict(c: JsonObject | None) -> str:
    """A comparison's status with its size: the difference where decided, the MDD where undecided (as a % of the
    paper's PD-RAC value where the row has that scale: the 5M controls)."""
    if not c or c["status"] == ComparisonStatus.NOT_TESTABLE:
        return "not testable"
    if c["status"] != ComparisonStatus.UNDECIDED:
        return f"{c['status']} ({c['diff']:+.1f})"
    pct = c.get("mdd_pct")
    return f"{c['status']}, MDD " + (percent(pct) if pct is not None else number(c["mdd"]))


def matched_control_table(record: JsonObject | None) -> list[str]:
    """The 5M matched-settings control inlined: per setting the authors' PD-RAC, RAC as they ran it and RAC given
    PD-RAC's step sizes (mean ± std, n), and PD-RAC's verdict against each (matched_control.py's comparisons)."""
    if not record:
        return ["_The 5M matched control has not been tabulated (`./run_all.sh tables`)._"]
    by_setting: dict[str, dict[str, JsonObject]] = {}
    for c in record["comparisons"]:
        by_setting.setdefault(c["setting"], {})[c["arm"]] = c
    rows = [[setting, _arm_values(arms.get("rac_matched") or arms.get("rac"), 0), _arm_values(arms.get("rac"), 1),
             _arm_values(arms.get("rac_matched"), 1), comparison_verdict(arms.get("rac")),
             comparison_verdict(arms.get("rac_matched"))]
            for setting, arms in by_setting.items()]
    return table(["problem", "PD-RAC (authors' code)", "RAC as they ran it", "RAC with PD-RAC's step sizes",
                  "PD-RAC vs RAC", "PD-RAC vs RAC with its step sizes"], rows)


STEP_SIZE_PATTERN = "RAC with PD-RAC's step sizes ≥ PD-RAC > RAC"
"""The pattern the 5M matched control found on Bullet's IDP, checked on MuJoCo."""


def step_size_pattern(rac: JsonObject | None, matched: JsonObject | None) -> str:
    """Whether STEP_SIZE_PATTERN holds in one setting, from PD-RAC's comparisons with RAC as run (``rac``) and with
    RAC given its step sizes (``matched``): *uninformative* where all three arms have the same runs without spread
    (both comparisons "no spread": every arm solves the task, so the pattern cannot show); *holds* where PD-RAC is
    ahead of RAC and behind or equivalent to the matched RAC; *contradicted* where either half is decided against it
    (PD-RAC behind or equivalent to RAC, as a directional claim reads equivalence, or ahead of the matched RAC);
    otherwise, where a comparison is not testable, *too few runs* if either has a run, else *not run*; else
    *undecided*."""
    if all(c and c.get("test") == "no spread" for c in (rac, matched)):
        return "uninformative"
    statuses = [c["status"] if c else ComparisonStatus.NOT_TESTABLE for c in (rac, matched)]
    if statuses[0] in (ComparisonStatus.BEHIND, ComparisonStatus.EQUIVALENT) or statuses[1] == ComparisonStatus.AHEAD:
        return "contradicted"
    if statuses[0] == ComparisonStatus.AHEAD and statuses[1] in (ComparisonStatus.BEHIND, ComparisonStatus.EQUIVALENT):
        return "holds"
    if ComparisonStatus.NOT_TESTABLE in statuses:
        return "too few runs" if any(sum((c or {}).get("n", [0])) for c in (rac, matched)) else "not run"
    return "undecided"


class SimulatorRow(TypedDict):
    """One task on one simulator (second_simulator_rows)."""

    task: str
    simulator: str
    """Bullet or MuJoCo."""
    arms: list[str]
    """PD-RAC, RAC as run, RAC with PD-RAC's step sizes: "mean ± std (n)"."""
    rac: JsonObject | None
    """PD-RAC's comparison with RAC as run (None without runs)."""
    rac_matched: JsonObject | None
    """PD-RAC's comparison with RAC given its step sizes."""
    pattern: str
    """step_size_pattern's reading."""


def second_simulator_rows(mujoco: JsonObject | None, bullet: JsonObject | None,
                          measure: str = "final_performance") -> list[SimulatorRow]:
    """Per task and simulator (each MuJoCo problem beside its Bullet twin, in mujoco_control.json's ``bullet_twins``
    order): the three arms' "mean ± std (n)" on ``measure`` (the Bullet control's: the current policy's final
    performance), PD-RAC's comparison with each RAC arm and whether STEP_SIZE_PATTERN holds. MuJoCo from
    mujoco_control.json, Bullet from matched_control_claims.json; [] without the MuJoCo data."""
    if not mujoco:
        return []
    bullet_by = {(c["setting"], c["arm"]): c for c in (bullet or {}).get("comparisons", [])}
    mujoco_by = {(c["problem"], c["arm"]): c for c in mujoco["comparisons"] if c["measure"] == measure}
    values = {(c["problem"], c["arm"]): c[measure] for c in mujoco["cells"]}

    def spread(xs: list[float]) -> str:
        if not xs:
            return "-"
        std = f" ± {number(statistics.stdev(xs))}" if len(xs) > 1 else ""
        return f"{number(statistics.fmean(xs))}{std} ({len(xs)})"

    rows: list[SimulatorRow] = []
    for pair in mujoco["bullet_twins"]:
        problem, task = pair["problem"], PROBLEM_NAMES[pair["bullet"]]
        rac, matched = bullet_by.get((task, "rac")), bullet_by.get((task, "rac_matched"))
        rows.append({"task": task, "simulator": "Bullet",
                     "arms": [_arm_values(rac or matched, 0), _arm_values(rac, 1), _arm_values(matched, 1)],
                     "rac": rac, "rac_matched": matched, "pattern": step_size_pattern(rac, matched)})
        rac, matched = mujoco_by.get((problem, "rac")), mujoco_by.get((problem, "rac_matched"))
        rows.append({"task": task, "simulator": "MuJoCo",
                     "arms": [spread(values.get((problem, arm), [])) for arm in ("pdrac", "rac", "rac_matched")],
                     "rac": rac, "rac_matched": matched, "pattern": step_size_pattern(rac, matched)})
    return rows


def solved_line(mujoco: JsonObject | None) -> str:
    """Which MuJoCo cells solve their problem at 5M (mujoco_control.json's solved_runs of its runs: the current
    policy's final performance at or above gymnasium's reward threshold), per problem and arm."""
    cells = (mujoco or {}).get("cells", [])
    if not any(c["final_performance"] for c in cells):
        return ""
    by_problem: dict[str, list[JsonObject]] = {}
    for c in cells:
        by_problem.setdefault(c["problem"], []).append(c)
    names = mujoco["arm_labels"] if mujoco else {}
    return ("Solved on MuJoCo at 5M (runs whose final performance reaches gymnasium's reward threshold): " + "; ".join(
        f"{SHORT_PROBLEM_NAMES.get(p, p)}, at {group[0]['solved_threshold']:g}: " + ", ".join(
            f"{names.get(c['arm'], c['arm'])} {c['solved_runs']} of {len(c['final_performance'])}" for c in group)
        for p, group in by_problem.items()) + ".")


def second_simulator_table(mujoco: JsonObject | None, bullet: JsonObject | None) -> list[str]:
    """The MuJoCo control inlined beside the Bullet one (second_simulator_rows), a row per task and simulator."""
    rows = second_simulator_rows(mujoco, bullet)
    if not rows:
        return ["_The MuJoCo control has not been tabulated (`./run_all.sh tables`)._"]
    return table(["task", "simulator", "PD-RAC (authors' code)", "RAC as they ran it", "RAC with PD-RAC's step sizes",
                  "PD-RAC vs RAC", "PD-RAC vs RAC with its step sizes", STEP_SIZE_PATTERN],
                 [[r["task"], r["simulator"], *r["arms"], comparison_verdict(r["rac"]),
                   comparison_verdict(r["rac_matched"]), r["pattern"]] for r in rows])
