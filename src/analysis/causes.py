"""Table II's "why" column: for each cell that does not reproduce, the erratum, control or test that explains its gap,
or what is still unexplained and what was ruled out.

Each entry of CAUSES is one explanation with the cells it covers (problems, algorithms, presets and the verdicts it
explains) and its evidence (an erratum of paper/errata.md, a control's table, a check); ``why`` picks the first entry
that covers a cell and fills in the numbers from verdicts.json and the controls' data, so that a number in the column
is never typed by hand. A cell no entry covers reads "unexplained". The entries are the artifact's reading of its
evidence, listed once here; each names the test that would confirm or overturn it.
"""
from __future__ import annotations

import dataclasses
import statistics
from collections.abc import Callable, Iterable
from dataclasses import dataclass

from algorithms.agents import ALGORITHMS
from algorithms.names import ALGORITHM_NAMES, PROBLEM_NAMES
from algorithms.presets import code_state_overrides, preset_values
from analysis.records import UNJUDGED, ArmComparison, Cell, CellStatus, ComparisonStatus, JsonObject, Summary
from analysis.render import cell_verdict, percent, shown_number

ANY = None
"""A Cause field left open: it matches every value."""


@dataclass(frozen=True)
class Cause:
    """One explanation of the gaps of some Table II cells."""

    text: str
    """The explanation, a format string: {n}, {mdd_size} (the MDD as a % of the paper's value, or in the return's
    units where that value is at or below 0), {std}, {successes}, {paper_mean}, {other_mean} (the same
    cell under the other preset), {current_verdict}, {current_mean}, {current_std} (the same cell on the current
    policy), {problem_range} (the lowest and highest mean of every algorithm on the problem, both presets),
    {paper_range} (the same of the paper's Table II), {rescored_shift} (the lowest and highest shift the authors'
    test schemes give our 5M final policies on the problem: rescored_shifts), {switches} (what the authors' switches
    one at a time did to the gap: switch_findings), {matched_mean} (RAC given PD-RAC's step sizes, 5M matched
    control), {history} (the cell under the authors' code of 21 November 2018: history_text), {closed_by} (the
    settings of that day where they reproduce the paper's value: history_closes; "" elsewhere) and {departures}
    (where the authors preset's settings of the cell differ from Table I's: departures) are filled in from the data
    ("-" where there is none)."""
    statuses: tuple[CellStatus, ...]
    """The verdicts it explains (claims.CELL_STATUSES)."""
    problems: tuple[str, ...] | None = ANY
    algos: tuple[str, ...] | None = ANY
    presets: tuple[str, ...] | None = ANY
    when: Callable[[Cell, dict[str, object]], bool] | None = ANY
    """A further condition on the cell and the fields of ``text`` (with {current_status}: the same cell's verdict on
    the current policy)."""
    unexplained: bool = False
    """The text names no cause: why() lists after it what the data rule out (ruled_out)."""
    brief: str = ""
    """The same in a few words, for the README's compact Table II (a format string like ``text``)."""


CAUSES = (
    Cause("the paper's {paper_mean} reads as a measurement artifact: a perfect policy scores below 1000 under the "
          "authors' PPO-Linear test generator (tables/eval_protocol.md), and their schemes move our 5M final "
          "policies here by {rescored_shift} (tables/eval_protocol_rescored.md); ours plays whole episodes",
          statuses=(CellStatus.REPRODUCED,),
          problems=("inverted_pendulum",), algos=("ppo_linear",), brief="the paper's value: a measurement artifact"),
    Cause("the measure decides it: on the current policy, {current_mean}, it is {current_verdict}; the best-so-far "
          "policies, chosen on noisy tests (E17), re-test with std {std} against the current policy's {current_std}",
          statuses=(CellStatus.UNDECIDED,),
          when=lambda cell, fields: fields["current_status"] in (CellStatus.REPRODUCED, CellStatus.HIGHER,
                                                                 CellStatus.LOWER),
          brief="the measure: {current_verdict} on the current policy"),
    Cause("too few runs to tell at n = {n} (the zero-spread rank test has no effect size)",
          statuses=(CellStatus.UNDECIDED,), when=lambda cell, fields: cell.get("mdd_pct") is None,
          brief="too few runs"),
    Cause("too few runs to tell: MDD {mdd_size} at n = {n}", statuses=(CellStatus.UNDECIDED,), brief="too few runs"),
    Cause("every algorithm is above the paper here (the LunarLander note below Table II: what was ruled out); "
          "{history}", statuses=(CellStatus.HIGHER,), problems=("lunar_lander",),
          brief="every algorithm above the paper here (the note below)"),
    Cause("unexplained: the paper's baseline does not reproduce, ours (run with Table I's settings as printed, E15) "
          "is stronger", statuses=(CellStatus.HIGHER,), algos=("rac", "ars", "ppo_linear"), presets=("paper",),
          unexplained=True, brief="unexplained: the paper's baseline is weaker than ours"),
    Cause("unexplained: the paper's baseline does not reproduce, stronger here under the authors' code too "
          "({other_mean} with Table I's settings)", statuses=(CellStatus.HIGHER,), algos=("rac", "ars", "ppo_linear"),
          presets=("authors",), unexplained=True, brief="unexplained: the paper's baseline is weaker than ours"),
    Cause("{history} ({closed_by}); bearing on why: RAC given PD-RAC's alpha and beta reaches {matched_mean} here "
          "(5M matched control, E19); the authors' switches one at a time at 5M (tables/authors_switches.md): "
          "{switches}", statuses=(CellStatus.LOWER,),
          algos=("pdrac",), presets=("authors",), when=lambda cell, fields: bool(fields["closed_by"]),
          brief="the authors' code of 21 November 2018 reproduces it ({closed_by})"),
    Cause("a candidate: Table I's plain steps (E15) learn little here; the same cell under the authors' code (Adam, "
          "schedules) reaches {other_mean}", statuses=(CellStatus.LOWER,), algos=("pdrac", "rac"), presets=("paper",),
          brief="candidate: Table I's plain steps (E15)"),
    Cause("why the authors' PD-RAC stops here is open; bearing on it: RAC given PD-RAC's alpha and beta reaches "
          "{matched_mean} here (5M matched control, E19), so "
          "with those step sizes RAC's update solves the problem and PD-RAC's does not; a candidate: the windowed "
          "Adam rule moves like a smaller step (derivations: windowed-adam-moves-like-smaller-rac-steps); the "
          "authors' switches one at a time at 5M (tables/authors_switches.md): {switches}; {history}",
          statuses=(CellStatus.LOWER,), problems=("inverted_double_pendulum",), algos=("pdrac",), presets=("authors",),
          brief="open; RAC at PD-RAC's step sizes reaches {matched_mean} (E19)"),
    Cause("{successes} of {n} runs reach 1000; a candidate: the authors' code bootstraps at termination (E20); "
          "the authors' switches one at a time at 5M (tables/authors_switches.md): {switches}; {history}",
          statuses=(CellStatus.LOWER,), problems=("inverted_pendulum",), algos=("pdrac",), presets=("authors",),
          brief="candidate: no terminal mask (E20)"),
    Cause("a candidate: the authors' ARS settings (errata A10, A12-A16: {departures}); the same cell with Table I's "
          "settings reaches {other_mean}; not yet tested one switch at a time", statuses=(CellStatus.LOWER,),
          algos=("ars",), presets=("authors",), brief="candidate: the authors' ARS settings (A10, A12-A16)"),
    Cause("unexplained: no erratum, control or test accounts for it", statuses=(CellStatus.HIGHER, CellStatus.LOWER),
          unexplained=True, brief="unexplained"),
)
"""Every explanation, most specific first within each verdict; why() takes the first that covers a cell."""


def departures(problem: str, algo: str) -> str:
    """The authors preset's settings of ``algo`` on ``problem`` where the ``paper`` preset's config differs
    (presets.preset_values over the algorithm config's defaults), each with the paper preset's value: Table I's where
    Table I sets it, else the config's default: "noise 0.03 (Table I 0.1), ..., reward_std_over all (default
    selected)"."""
    table_i, authors = preset_values("paper", problem, algo), preset_values("authors", problem, algo)
    paper = dataclasses.asdict(ALGORITHMS[algo][0](**table_i))
    return ", ".join(f"{field} {value} ({'Table I' if field in table_i else 'default'} "
                     f"{'none' if paper[field] is None else paper[field]})"
                     for field, value in authors.items() if paper[field] != value) or "-"


def lunar_lander_note(problem_means: Iterable[float], paper_means: Iterable[float],
                      shifts: dict[str, tuple[float, float]], history: dict[tuple[str, str], str]) -> str:
    """What LunarLander's cells share (their why points here): the range of every algorithm's mean here (both
    presets) beside the paper's, the candidate causes ruled out (the authors' test schemes by ``shifts``, the time
    limit, v3's reward and dynamics) and what the authors' code of 21 November 2018 gave its cells (``history``:
    history_findings)."""
    span = shifts.get("lunar_lander")
    protocol = (f"the test protocol (the authors' test schemes move our 5M final policies' scores by "
                f"{signed_span(span)}, tables/eval_protocol_rescored.md), " if span else "")
    pending = ("" if span else
               "; the 5M policies not yet re-scored under the authors' test schemes (`./run_all.sh rescore`)")
    cells = [f"{ALGORITHM_NAMES[algo]} {finding}" for (problem, algo), finding in history.items()
             if problem == "lunar_lander"]
    return (f"every algorithm reaches {_span(problem_means)} here under both presets (the paper: "
            f"{_span(paper_means)}). Ruled out: {protocol}the time limit (1000 steps, as in the paper's gym) and, by "
            "gymnasium's version notes, v3's reward and dynamics (the paper's v2 no longer installs, E12)" + pending
            + ". Which state of the authors' code made Table II is not on record (several Gym settings changed late, "
            "two commits naming LunarLander: authors_code.md §7); its code of 21 November 2018 (E23, "
            "tables/code_history.md): " + ("; ".join(cells) if cells else NOT_RUN_YET) + ".")


def _covers(cause: Cause, cell: Cell, preset: str, fields: dict[str, object]) -> bool:
    return (cell["status"] in cause.statuses and (cause.problems is ANY or cell["problem"] in cause.problems)
            and (cause.algos is ANY or cell["algo"] in cause.algos)
            and (cause.presets is ANY or preset in cause.presets)
            and (cause.when is ANY or cause.when(cell, fields)))


def rescored_shifts(rescored: JsonObject | None, profile: str = "claims") -> dict[str, tuple[float, float]]:
    """problem id -> the lowest and highest shift (the authors' test schemes' mean score minus ours) over the final
    policies of ``profile``'s cells re-scored in ``rescored`` (eval_protocol_rescored.json), every authors' scheme."""
    shifts: dict[str, list[float]] = {}
    for cell in (rescored or {}).get("cells", []):
        if cell["profile"] == profile:
            final = cell["means"]["final"]
            shifts.setdefault(cell["problem"], []).extend(v - final["ours"] for k, v in final.items() if k != "ours")
    return {problem: (min(values), max(values)) for problem, values in shifts.items() if values}


def matched_means(matched_5m: JsonObject | None) -> dict[str, float]:
    """problem id -> the 5M matched control's mean for RAC given PD-RAC's step sizes (its table's data)."""
    if not matched_5m:
        return {}
    by_name = {name: problem for problem, name in PROBLEM_NAMES.items()}
    return {by_name[c["setting"]]: c["mean"][1] for c in matched_5m["comparisons"]
            if c["arm"] == "rac_matched" and c.get("mean") and c["setting"] in by_name}


def switch_findings(record: JsonObject | None) -> dict[str, str]:
    """problem id -> what the authors' switches one at a time (authors_switches.json) did to the gap to the paper:
    the switches that close it alone, or how many were run and none did, or that none has runs yet."""
    by_problem: dict[str, list[JsonObject]] = {}
    for row in (record or {}).get("rows", []):
        by_problem.setdefault(row["problem"], []).append(row)
    findings = {}
    for problem, rows in by_problem.items():
        run = [r for r in rows if r["paper_status"] not in UNJUDGED]
        closing = [f"{r['switch']} (n = {len(r['values'])})" for r in run if r["paper_status"] == CellStatus.REPRODUCED]
        begun = sum(bool(r.get("n") and r["n"][0]) for r in rows)
        if not run:
            findings[problem] = (f"none of its {len(rows)} switches has the two runs a test needs yet"
                                 + (f" ({begun} have one)" if begun else ""))
        elif closing:
            findings[problem] = f"closed alone by {'; '.join(closing)} ({len(run)} of {len(rows)} switches run)"
        else:
            raising = [r["switch"] for r in run if r["status"] == ComparisonStatus.AHEAD]
            findings[problem] = (f"none of the {len(run)} switches run (of {len(rows)}) closes it alone"
                                 + (f"; {', '.join(raising)} raise it" if raising else ""))
    return findings


NOT_RUN_YET = "not run yet (`./run_all.sh history`)"


def history_findings(record: JsonObject | None) -> dict[tuple[str, str], str]:
    """(problem, algorithm) -> what the authors' code of 21 November 2018 (code_history.json) gives the cell: its
    runs' mean ± std (n) and their verdict against the paper's value as a Table II cell's (render.cell_verdict: its
    size, or the MDD of an undecided one), or how many runs it has yet."""
    findings = {}
    for row in (record or {}).get("rows", []):
        values = row["values"]
        if len(values) < 2:
            findings[row["problem"], row["algo"]] = (f"one run so far, {values[0]:.1f} (a test needs two)" if values
                                                     else NOT_RUN_YET)
            continue
        findings[row["problem"], row["algo"]] = (f"{statistics.fmean(values):.1f} ± {statistics.stdev(values):.1f} "
                                                 f"(n = {len(values)}), "
                                                 f"{cell_verdict(row['against_paper'], bold=False)} against the paper")
    return findings


def history_closes(record: JsonObject | None) -> dict[tuple[str, str], str]:
    """(problem, algorithm) -> the settings of 21 November 2018 that differ from the last commit's, in words (e.g.
    "K = 3, the last commit's 5"), for each cell whose runs with that code reproduce the paper's value
    (code_history.json's paper_status)."""
    return {(row["problem"], row["algo"]): ", ".join(
        f"{field} = {value:g}, the last commit's {preset_values('authors', row['problem'], row['algo'])[field]:g}"
        for field, value in row["overrides"].items())
        for row in (record or {}).get("rows", []) if row["paper_status"] == CellStatus.REPRODUCED}


STEP_SIZE_READINGS = {"ahead": "PD-RAC ahead", "behind": "PD-RAC behind", "equivalent": "equivalent",
                      "undecided": "undecided"}
"""A code-history step-size comparison's status (PD-RAC minus a RAC arm, code_history.step_size_comparisons), in
words."""


def step_size_reading(row: ArmComparison) -> str:
    """A step-size comparison's reading: STEP_SIZE_READINGS, the margin of an equivalent one (TOST), the MDD of an
    undecided one (and as a % of the paper's PD-RAC value where the row has that scale)."""
    reading = STEP_SIZE_READINGS[row["status"]]
    if row["status"] == ComparisonStatus.EQUIVALENT:
        reading += f" (TOST, margin ±{row['margin']:.1f})"
    if row["status"] == ComparisonStatus.UNDECIDED and row.get("mdd") is not None:
        pct = row.get("mdd_pct")
        reading += f", MDD {row['mdd']:.1f}" + (f" ({percent(pct)} of the paper's PD-RAC value)" if pct else "")
    return reading


def matched_step_size_rows(record: JsonObject | None) -> dict[str, ArmComparison]:
    """problem -> code_history.json's comparison of PD-RAC under the code of 21 November 2018 (K = 3) with RAC given
    PD-RAC's step sizes, where both sides have two runs or more (a status STEP_SIZE_READINGS words)."""
    return {row["problem"]: row for row in (record or {}).get("step_sizes", [])
            if row["arm"] == "rac_matched" and "mean" in row and row["status"] in STEP_SIZE_READINGS}


def step_size_findings(record: JsonObject | None) -> dict[str, str]:
    """problem -> matched_step_size_rows' comparison in words (current policy): both means (n) and the reading."""
    return {problem: (f"PD-RAC reaches {shown_number(row['mean'][0])} ± {shown_number(row['std'][0])} "
                      f"(n = {row['n'][0]}) and RAC at PD-RAC's step sizes {shown_number(row['mean'][1])} ± "
                      f"{shown_number(row['std'][1])} (n = {row['n'][1]}): {step_size_reading(row)}")
            for problem, row in matched_step_size_rows(record).items()}


def history_text(problem: str, algo: str, findings: dict[tuple[str, str], str]) -> str:
    """The why's sentence on the authors' code of 21 November 2018 for one cell: its finding (history_findings), or
    that the code of that day had the last commit's settings for it, or that it is not run."""
    if findings.get((problem, algo)) == NOT_RUN_YET:
        return f"the authors' code of 21 November 2018 (E23): {NOT_RUN_YET}"
    if (problem, algo) in findings:
        return f"with the authors' code of 21 November 2018 (E23, tables/code_history.md): {findings[problem, algo]}"
    if not code_state_overrides(problem, algo):
        return ("the authors' code of 21 November 2018 had the last commit's settings for this cell, so it cannot "
                "explain the gap")
    return "the authors' code of 21 November 2018 not run on this cell (tables/code_history.md)"


def signed_span(span: tuple[float, float]) -> str:
    """"-9.7 to +9.0": a range of signed differences at one decimal."""
    return f"{span[0]:+.1f} to {span[1]:+.1f}"


def _span(values: Iterable[float | None], signed: bool = False) -> str:
    """"201 to 257" of some values at no decimals ("-" for none); ``signed``: signed_span."""
    known = [v for v in values if v is not None]
    if not known:
        return "-"
    return signed_span((min(known), max(known))) if signed else f"{min(known):.0f} to {max(known):.0f}"


def why(cell: Cell, preset: str, other_cell: Cell | None, matched: dict[str, float],
        percent: Callable[[float | None], str], number: Callable[[float | None], str],
        current: Cell | None = None, problem_means: tuple[float, ...] = (), paper_means: tuple[float, ...] = (),
        shifts: dict[str, tuple[float, float]] | None = None, switches: dict[str, str] | None = None,
        history: dict[tuple[str, str], str] | None = None, closed: dict[tuple[str, str], str] | None = None,
        verdict: Callable[[Cell], str] = lambda cell: cell["status"], brief: bool = False) -> str:
    """The cell's "why": the first CAUSES entry that covers it, its numbers filled in (``percent``, ``number`` and
    ``verdict`` format them as the page does); "" for a cell not run or not testable, or a reproduced one that no
    entry covers. ``current`` is the same cell on the current policy, ``problem_means`` and ``paper_means`` every
    algorithm's mean on the problem (ours under both presets; the paper's), ``shifts`` rescored_shifts, ``switches``
    switch_findings, ``history`` history_findings, ``closed`` history_closes; ``brief``: the entry's few words
    instead (Cause.brief)."""
    if cell["status"] in UNJUDGED:
        return ""
    other = other_cell.get("ours") if other_cell else None
    no_runs: Summary = {}
    ours, now = cell.get("ours") or no_runs, (current.get("ours") if current else None) or no_runs
    fields: dict[str, object] = {
        "n": cell["n"], "mdd_size": (f"{percent(cell.get('mdd_pct'))} of the paper's value" if cell["paper"]["mean"] > 0
                                     else f"{number(cell.get('mdd'))} in the return's units (the paper's value is "
                                     "at or below 0)"),
        "std": number(ours.get("std")),
        "successes": cell.get("successes", "-"), "paper_mean": f"{cell['paper']['mean']:.2f}",
        "other_mean": number(other["mean"]) if other else "-",
        "current_status": current.get("status", "-") if current else "-",
        "current_verdict": verdict(current) if current else "-", "current_mean": number(now.get("mean")),
        "current_std": number(now.get("std")), "problem_range": _span(problem_means),
        "paper_range": _span(paper_means),
        "rescored_shift": _span((shifts or {}).get(cell["problem"], ()), signed=True),
        "switches": (switches or {}).get(cell["problem"], "not yet run (`./run_all.sh switches`)"),
        "matched_mean": number(matched.get(cell["problem"])),
        "history": history_text(cell["problem"], cell["algo"], history or {}),
        "closed_by": (closed or {}).get((cell["problem"], cell["algo"]), ""),
        "departures": departures(cell["problem"], cell["algo"])}
    cause = next((c for c in CAUSES if _covers(c, cell, preset, fields)), None)
    if cause is None:
        return ""
    if brief:
        return cause.brief.format(**fields)
    ruled = ruled_out(cell, (shifts or {}).get(cell["problem"])) if cause.unexplained else []
    return cause.text.format(**fields) + (f"; ruled out: {'; '.join(ruled)}" if ruled else "")


def ruled_out(cell: Cell, shift: tuple[float, float] | None) -> list[str]:
    """What the data rule out as the cause of a cell's gap: the test protocol, where the authors' test schemes move
    the problem's re-scored 5M final policies (rescored_shifts) by less than the gap."""
    if shift is None or max(abs(shift[0]), abs(shift[1])) >= abs(cell["diff"]):
        return []
    return [f"the test protocol (the authors' test schemes move our 5M policies here by {signed_span(shift)}, "
            "tables/eval_protocol_rescored.md)"]
