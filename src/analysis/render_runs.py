"""The pages' account of the runs: their counts and cost, the ledger of reruns, and the claims campaign's detail
(what more seeds changed, what stage two and seeds 10-14 could decide), rendered from paper/verdicts.json.
Formatting from analysis.render.
"""
from __future__ import annotations

from algorithms.names import (
    ALGORITHM_IDS,
    ALGORITHM_NAMES,
    PROBLEM_NAMES,
)
from algorithms.registry import in_order
from analysis.campaign_plan import FIRST_PROBLEMS, LAST_PROBLEMS, OpenTest, PlannedTest, arm_name
from analysis.claims import Stage
from analysis.records import Verdicts
from analysis.render import CLAIM_BRIEFS, RERUN_BEGIN, RERUN_END, number, table
from analysis.verifications import VERIFICATIONS_CSV, ProfileReruns, Reruns
from runs.paths import REPO_ROOT
from runs.profiles import PROFILES


def counts_line(verdicts: Verdicts) -> str:
    """Runs, cells and core-hours per profile: the one place every page takes them from."""
    c = verdicts["counts"]
    per = "; ".join(f"{name} {p['runs']} runs in {p['cells']} cells, {p['core_hours']:.1f} core-hours"
                    for name, p in c["per_profile"].items())
    return (f"{c['runs']} runs in {c['cells']} cells, {c['core_hours']:.1f} core-hours of training, tests and "
            f"re-tests ({per}; data/results/runs.csv).")


def rerun_block(verdicts: Verdicts) -> list[str]:
    """The README's rerun block: the ledger of reruns, and where one run's cost per problem and algorithm at the
    paper's budget is (REPORT.md's rerun_table)."""
    if not verdicts["counts"].get("one_run", {}).get("median_core_minutes"):
        return [RERUN_BEGIN, "_No committed runs at the paper's budget yet._", RERUN_END]
    return [RERUN_BEGIN, verifications_line(verdicts), "",
            "What one 5M run costs, per problem and algorithm, and on which machines: "
            "[REPORT.md](paper/REPORT.md#reruns-and-what-they-cost).", RERUN_END]


def rerun_table(verdicts: Verdicts, root: str = "") -> list[str]:
    """One run's median core-minutes per problem and algorithm at the paper's budget on one named kind of machine
    (costs.one_run_cost; a cell with no run there marked *, its median over every machine) and the kinds that made
    the runs (``root``: the page's way to the repository's root, for the link)."""
    cost = verdicts["counts"].get("one_run")
    minutes = cost["median_core_minutes"] if cost else {}
    if not cost or not minutes:
        return ["_No committed runs at the paper's budget yet._"]
    elsewhere = {(problem, algo): machines for problem, algo, *machines in cost["elsewhere"]}
    algos = [a for a in ALGORITHM_IDS if any(a in m for m in minutes.values())]
    rows = [[PROBLEM_NAMES.get(problem, problem)]
            + [f"{minutes[problem][a]:.{0 if minutes[problem][a] >= 10 else 1}f}"
               + ("*" if (problem, a) in elsewhere else "") if a in minutes[problem]
               else "-" for a in algos] for problem in in_order(minutes, PROBLEM_NAMES)]
    starred = "; ".join(f"{PROBLEM_NAMES.get(p, p)} {ALGORITHM_NAMES[a]} on {', '.join(machines)}"
                        for (p, a), machines in elsewhere.items())
    return [f"Core-minutes of one {cost['profile']} run (5M samples, Table I's settings, one core) on "
            f"{cost['machine']}, the machine that made the most of them: the median of the committed runs it made"
            + (f"; *: no run of that cell was made there, the median of its runs ({starred})" if elsewhere else "")
            + ". Machines differ several-fold in pace, so the table prices a rerun and does not rank the algorithms' "
            f"speed: [paper/tables/benchmark.md]({root}paper/tables/benchmark.md) does, on one machine.", "",
            *table(["problem", *(ALGORITHM_NAMES[a] for a in algos)], rows)]


def campaign_cost_table(verdicts: Verdicts) -> list[str]:
    """What the claims campaign cost, by item (costs.campaign_cost), and what the paper's 30 runs per cell would
    add (costs.cost_to_paper_runs: each missing run at its cell's median)."""
    counts = verdicts["counts"]
    items = counts.get("campaign", [])
    if not items:
        return []
    rows = [[i["item"], str(i["runs"]), str(i["cells"]), f"{i['core_hours']:.1f}", "; ".join(i["machines"])]
            for i in items]
    more = counts["to_paper_runs"]
    wall = ", ".join(f"{hours:.1f} h on {cores} cores" for cores, hours in sorted(
        more.get("wall_hours", {}).items(), key=lambda kv: int(kv[0])))
    return [*table(["the claims campaign (5M samples per run)", "runs", "cells", "core-hours", "machines (CPU model)"],
                   rows), "",
            f"The paper's {verdicts['rules']['paper_runs']} runs in each of these {more.get('cells', 0)} cells would "
            f"add {more['runs']} runs, {more['core_hours']:.0f} core-hours (each missing run at its cell's median "
            f"compute; at least {wall})."]


LEDGER = VERIFICATIONS_CSV.relative_to(REPO_ROOT).as_posix()
"""The ledger of reruns (analysis/verifications.py), as a path from the repository's root."""


def verifications_line(verdicts: Verdicts, root: str = "") -> str:
    """What the ledger of reruns shows (verdicts.json's ``verifications``), per profile: runs rerun, identical to
    the byte, identical on a kind of machine other than the one that made them; the one wording the README and
    REPORT.md take (``root``: the page's way to the repository's root, for the link)."""
    no_reruns: Reruns = {"records": [], "per_profile": {}, "stale": 0}
    checks = verdicts.get("verifications") or no_reruns
    if not checks["per_profile"]:
        return (f"No rerun on record yet: `python src/verify.py --record RUN_FOLDER` reruns a committed run and adds "
                f"the outcome to `{LEDGER}`.")
    link = f"[{LEDGER}]({root}{LEDGER})"

    def budget(profile: str) -> str:
        steps = PROFILES[profile].steps if profile in PROFILES else None
        return f"{profile} ({steps:,} samples)" if steps else profile

    def outcome(p: ProfileReruns) -> str:
        differing = f", {p['differs']} differing" if p["differs"] else ""
        unknown = (f"; for {p['machine_unknown']} the machines cannot be compared (resumed, so run.json names only "
                   "its last segment's machine, or a CPU unrecorded)" if p["machine_unknown"] else "")
        return (f"{p['runs']} run{'s' * (p['runs'] != 1)} rerun, {p['identical']} identical to the byte "
                f"({p['identical_on_another_machine']} of them on a kind of machine other than the one that made "
                f"them){differing}{unknown}")

    parts = [f"{budget(profile)}: {outcome(p)}" for profile, p in checks["per_profile"].items()]
    n = checks["stale"]
    stale = (f" {n} record{'s name' if n != 1 else ' names'} a curve.csv its run no longer has and "
             f"count{'' if n != 1 else 's'} for nothing." if n else "")
    return (f"Reruns on record (`python src/verify.py --record`, {link}; a kind of machine is its CPU model and SIMD "
            f"levels as run.json records them): {'; '.join(parts)}.{stale}")


def verifications_section(verdicts: Verdicts) -> list[str]:
    """REPORT.md's list of the reruns on record: each with the machine that made the run and the one that reran it."""
    checks = verdicts.get("verifications")
    rows = [[r["run"], r["made_on"], f"{r['verified_on']} (OpenBLAS {r['blas_kernel']})", r["code_commit"][:7]
             + ("-dirty" if r["code_commit"].endswith("-dirty") else ""), r["verified_at"],
             r["result"] if r["current"] else f"{r['result']} (stale: the run's curve.csv has changed since)"]
            for r in (checks["records"] if checks else [])]
    return ["## Committed runs rerun and compared byte for byte (src/verify.py --record)", "",
            verifications_line(verdicts, "../"), "",
            *([*table(["run", "made on", "rerun on", "code", "when (UTC)", "result"], rows), ""] if rows else [])]


def seeds_changed_section(verdicts: Verdicts) -> list[str]:
    """What the seeds beyond stage one's changed (claims.seeds_changed): the claims and the Table II cells judged
    on seeds 0-4 and on all seeds, with each claim's power (its open comparisons' largest MDD), and the projected cost
    of the paper's 30 runs per cell (costs.cost_to_paper_runs)."""
    changed = verdicts.get("seeds_changed")
    if not changed or not changed["claims"]:
        return []
    first = changed["first_stage_seeds"]
    claim_rows = [[CLAIM_BRIEFS.get(c["claim"], c["claim"]), c["budget"].split("/")[1], c["measure"].replace("_", " "),
                   c["before"] + ("" if c["mdd_before"] is None else f" (MDD {number(c['mdd_before'])})"),
                   c["after"] + ("" if c["mdd_after"] is None else f" (MDD {number(c['mdd_after'])})"),
                   "**changed**" if c["before"] != c["after"] else "same"] for c in changed["claims"]]
    grown = [c for c in changed["cells"] if c["n_after"] != c["n_before"]]

    def judged(status: str, n: int | None, mdd: float | None) -> str:
        return f"{status} (n = {n}" + ("" if mdd is None else f"; MDD {number(mdd)}") + ")"

    cell_rows = [[PROBLEM_NAMES[c["problem"]], ALGORITHM_NAMES[c["algo"]], c["budget"].split("/")[1],
                  judged(c["before"], c["n_before"], c.get("mdd_before")),
                  judged(c["after"], c["n_after"], c.get("mdd_after")),
                  "**changed**" if c["before"] != c["after"] else "same"] for c in grown]
    cost = verdicts["counts"].get("to_paper_runs", {})
    lines = [f"### What the seeds beyond stage one changed (seeds 0-{first - 1} against all seeds so far)", "",
             "Each claim judged on stage one's seeds alone and on every seed so far, by the same rules; *MDD* is the "
             "largest minimum detectable difference among the claim's undecided comparisons ("
             f"at alpha / family size, {verdicts['rules']['power']:.0%} power): the smallest difference all of them "
             "could have detected.", "",
             *table(["claim", "preset", "measure", f"seeds 0-{first - 1}", "all seeds", "verdict"], claim_rows), ""]
    if cell_rows:
        header = ["problem", "algorithm", "preset", f"seeds 0-{first - 1}", "all seeds", "verdict"]
        lines += ["Table II cells with more seeds than stage one's:", "", *table(header, cell_rows), ""]
    if cost.get("runs"):
        wall = ", ".join(f"{hours:.1f} h on {cores} cores" for cores, hours in cost["wall_hours"].items())
        lines += [f"**The paper's {verdicts['rules']['paper_runs']} runs per cell** (the {cost['runs']:,} runs the "
                  f"campaign's {cost['cells']} cells lack, each at the median compute of its cell's committed runs): "
                  f"{cost['core_hours']:.0f} core-hours; wall time at least {wall} (perfect packing, never less "
                  "than the longest committed run; Ray recipe: data/README.md). This prices the campaign's own cells "
                  "from the machines that ran them; the benchmark's projection for the `paper` profile (every cell "
                  "of both presets, from one machine's measured throughput: tables/benchmark.md) prices a different "
                  "set of runs on a different machine.", ""]
    return lines


def open_test_label(test: OpenTest) -> str:
    """An open test of stage two's plan (campaign_plan.open_questions) in words."""
    arms = " vs ".join(arm_name(tuple(a)) for a in test["arms"])
    if test["kind"] == "table2":
        return f"Table II: {arms} vs the paper's runs"
    if test["kind"] == "claim":
        claim, measure = test["claim"] or "", test["measure"] or ""          # a claim's test names both
        return f"{CLAIM_BRIEFS.get(claim, claim)} ({measure.replace('_', ' ')}): {arms}"
    return f"matched control: {arms}"


def stage_three_section(verdicts: Verdicts) -> list[str]:
    """What seeds 10-14 could decide (campaign_plan.stage_three_plan): the tests ten seeds a side left open that 15
    could decide, the cells they need, what those cost and the command that runs them."""
    plan = verdicts.get("stage_three")
    if not plan:
        return []
    seeds = plan["seeds"]
    head = [f"### What {seeds} seeds a side could decide (seeds 10-14, where ten left a test open)", ""]
    if not plan["tests"]:
        return [*head, f"None of the tests open at 5M with ten seeds a side could be decided at {seeds} (projected as "
                "stage two's plan above), so no cell gains seeds 10-14.", ""]
    rows = [[PROBLEM_NAMES[t["problem"]], open_test_label(t), " / ".join(map(str, t["seeds_now"])),
             f"{number(t['mdd'])} vs {number(t['difference'])}",
             f"{number(t['observed'])} + {number(t['tost_reach'])} vs {number(t['margin'])}", str(t["decides"])]
            for t in plan["tests"]]
    cells = "; ".join(f"{c['cell']} ({c['seeds_now']} seeds now, {c['core_hours']:.1f} core-hours)"
                      for c in plan["cells"])
    return [*head, f"Projected as stage two's plan above, to {seeds} runs a side:", "",
            *table(["problem", "open test", "seeds now", f"MDD at {seeds} seeds vs the difference",
                    f"TOST at {seeds} seeds: observed + reach vs the margin", "it could be decided by"], rows), "",
            f"The cells they need: {cells}; {plan['core_hours']:.1f} core-hours in all, each run at its cell's "
            f"median so far. `{plan['command']}` runs them (time-boxed with `--max-hours`).", ""]


def stage_two_section(verdicts: Verdicts) -> list[str]:
    """What 10 seeds a side could decide (campaign_plan.stage_two_plan): every test still open at 5M with its MDD
    and TOST's reach projected to 10 seeds a side beside what each would have to meet, and which cells stage two
    runs (BipedalWalker's only where a test could be decided; the rest keep their seeds, their projections shown)."""
    plan = verdicts.get("stage_two")
    if not plan:
        return []
    seeds, order, rules = plan["seeds"], list(PROBLEM_NAMES), verdicts["rules"]
    tests = sorted(plan["tests"], key=lambda t: (order.index(t["problem"]), t["kind"], t["test"], t["cells"]))
    runs = {c["cell"]: c["in_stage_two"] for c in plan["cells"]}

    def done(test: PlannedTest) -> bool:
        """Whether stage two runs every cell of the test and they have its seeds: the test ran at them, and is
        listed because it is still open."""
        return all(runs[c] for c in test["cells"]) and min(test["seeds_now"]) >= seeds

    def stage_two(test: PlannedTest) -> str:
        running = [runs[c] for c in test["cells"]]
        if not any(running):
            return f"stays at {min(test['seeds_now'])} seeds"
        if not all(running):
            return f"one side stays at {min(n for n, r in zip(test['seeds_now'], running, strict=True) if not r)} seeds"
        return "done" if done(test) else "runs"

    def decides(test: PlannedTest) -> str:
        if not done(test):
            return {"difference": "**yes** (a difference)", "equivalence": "**yes** (equivalence)", None: "no"}[
                test["decides"]]
        why = {"difference": " (though its MDD is below the difference to detect)",
               "equivalence": " (though observed + reach is below the margin)", None: ""}[test["decides"]]
        return f"no: still open at {seeds} seeds{why}"

    rows = [[PROBLEM_NAMES[t["problem"]], open_test_label(t), " / ".join(map(str, t["seeds_now"])),
             f"{number(t['mdd'])} vs {number(t['difference'])}",
             f"{number(t['observed'])} + {number(t['tost_reach'])} vs {number(t['margin'])}", decides(t),
             stage_two(t)] for t in tests]
    first = [c for c in plan["cells"] if c["problem"] in FIRST_PROBLEMS]
    last = [c for c in plan["cells"] if c["problem"] in LAST_PROBLEMS]
    stay = sum(not c["in_stage_two"] for c in last)
    stay_line = (f" Which cells stage two runs (campaign_plan.runs_in_stage_two): every cell of "
                 f"{', '.join(PROBLEM_NAMES[p] for p in FIRST_PROBLEMS)}, whatever its projection ({len(first)} cells, "
                 f"{len(first) * len(Stage.TWO.seeds)} runs: cheap enough to add seeds to every verdict); a cell of "
                 f"{', '.join(PROBLEM_NAMES[p] for p in LAST_PROBLEMS)} (about an hour a run) only where a test of its "
                 f"could be decided at {seeds} seeds a side: "
                 + ("all its cells." if not stay else
                    f"{len(last) - stay} of its {len(last)} cells, so {stay} stay at the seeds they have."
                    if stay < len(last) else f"none could, so its {stay} cells stay at the seeds they have."))
    pending = [t for t in tests if not done(t)]
    could = sum(t["could_change"] for t in pending)
    ran = len(tests) - len(pending)
    count = (f"{could} of the {len(pending)} tests whose cells lack {seeds} seeds could be decided at {seeds} seeds"
             + (f"; {ran} ha{'ve' if ran != 1 else 's'} {seeds} seeds a side already (*done*) and stayed open, each "
                "with the MDD its cells reached" if ran else "") + ". ")
    power = f"{rules['power']:.0%}"
    return [f"### What {seeds} seeds a side could decide (stage two's plan, recomputed from the verdicts above)", "",
            "Every test still open at 5M (an *undecided* Table II cell; an undecided comparison "
            "in a claim still *inconclusive*; an undecided setting of the 5M matched control, "
            "whatever its statement's verdict, since each setting is read as a cause of that problem's gap), "
            "projected to "
            f"{seeds} runs a side from the spreads seen so far (Welch, at its family's strictest Holm level, {power} "
            f"power; Table II's other side is the paper's {rules['paper_runs']} runs). It is decided by a difference "
            f"where the projected MDD falls below the difference to detect (the observed one; for a claim on final "
            f"performance the paper's Table II gap if larger), or by equivalence where the observed difference plus "
            f"TOST's reach (stats.tost_reach: how far inside the margin a difference must lie for TOST to conclude "
            f"with {power} power) falls below the equivalence margin. {count}"
            "A projection, not a promise: the spreads and differences of a few seeds are noisy "
            f"themselves, and a verdict can still move either way.{stay_line} `python src/campaign.py --seeds "
            f"{Stage.TWO.seeds[0]}-{Stage.TWO.seeds[-1]} --dry-run` prints the order stage two runs the cells in, "
            "from the same projection.", "",
            *table(["problem", "open test", "seeds now", f"MDD at {seeds} seeds vs the difference",
                    f"TOST at {seeds} seeds: observed + reach vs the margin", f"{seeds} seeds could decide it",
                    "stage two"], rows), ""]
