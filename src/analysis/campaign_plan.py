"""The claims campaign's plan (Sec. V-C at 5M samples): its arms and cells, its stages, stage two's order by what a
run can decide (open_questions, value_order; stage_two_plan writes it into verdicts.json, through judged, which
judge_claims.py calls), its pace and its state (progress): data only, which render_campaign.py turns into
PROGRESS.md, the dry run's order and the campaign's section of REPORT.md. src/campaign.py runs it; report.py and
matched_control.py read it.

Length: over 400 lines: the arms, the stages' plans (typed here), the open questions they are drawn from and the
order and pace that rank them share one projection of what more seeds could decide.
"""
from __future__ import annotations

import json
import sys
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TypedDict

import numpy as np
import pandas as pd

from algorithms.names import ALGORITHM_NAMES
from algorithms.presets import preset_values
from analysis import stats, verifications
from analysis.claims import Stage, all_verdicts, evaluate, json_safe
from analysis.judging import UNDECIDED, adjust_family, compare_arms, equivalence_margin
from analysis.records import Cell, CellStatus, ClaimStatus, Comparison, Verdicts
from analysis.runs_table import PaperTable2, load_runs, read_paper_table2, runs_table
from runs.batch import CHECKPOINT, remaining_core_hours
from runs.experiment import RunSpec, checkpoint_progress, resolve_config
from runs.folders import compute_seconds, run_folder
from runs.profiles import CAMPAIGN_PROFILE, PROFILES, TRAINING_SAMPLES_PER_SECOND

PROFILE = PROFILES[CAMPAIGN_PROFILE]
FIRST_PROBLEMS = ("inverted_pendulum", "inverted_double_pendulum", "inverted_pendulum_swingup", "lunar_lander",
                  "mountain_car")
LAST_PROBLEMS = ("bipedal_walker",)
PROBLEMS = FIRST_PROBLEMS + LAST_PROBLEMS
"""Every problem of the campaign; the issue runs LAST_PROBLEMS last, when the rest is done."""
Arm = tuple[str, ...]
"""A campaign arm: (algorithm, preset) or (algorithm, preset, "matched")."""
ARMS: tuple[Arm, ...] = (("pdrac", "paper"), ("rac", "paper"), ("pdrac", "authors"), ("rac", "authors"),
                         ("ppo_linear", "paper"), ("ars", "paper"), ("rac", "authors", "matched"),
                         ("ppo_linear", "authors"), ("ars", "authors"))
"""(algorithm, preset[, "matched"]): "matched" = RAC with PD-RAC's alpha and beta of the same preset and problem."""


def matched_overrides(problem: str, preset: str) -> dict[str, float]:
    """PD-RAC's step sizes of this preset on this problem, for the matched-settings RAC control."""
    pdrac = preset_values(preset, problem, "pdrac")
    return {"alpha": pdrac["alpha"], "beta": pdrac["beta"]}


def arm_spec(problem: str, arm: Arm, seed: int) -> RunSpec:
    """The campaign's run of one arm (an entry of ARMS) on one problem and seed."""
    algo, preset, *matched = arm
    spec = RunSpec(problem=problem, algo=algo, preset=preset, seed=seed, steps=PROFILE.steps,
                   eval_every=PROFILE.eval_every, eval_episodes=PROFILE.eval_episodes,
                   best_retest_episodes=PROFILE.best_retest_episodes, profile=PROFILE.name,
                   overrides=matched_overrides(problem, preset) if matched else {})
    resolve_config(spec)
    return spec


def claim_specs(problems: Sequence[str], seeds: Sequence[int]) -> list[RunSpec]:
    """Every run of the campaign for these problems and seeds. The first problems seed-major (every cell gains a
    seed before any gains the next); the runs of LAST_PROBLEMS after all the others', arm-major (a cell's seeds
    before the next cell's, in ARMS' order): at about an hour a run, BipedalWalker's verdicts then come a pair
    of cells at a time (PD-RAC and RAC of one preset) instead of all at the end."""
    first = [arm_spec(problem, arm, seed) for seed in seeds for problem in problems if problem not in LAST_PROBLEMS
             for arm in ARMS]
    last = [arm_spec(problem, arm, seed) for problem in problems if problem in LAST_PROBLEMS for arm in ARMS
            for seed in seeds]
    return first + last


def cell_id(problem: str, arm: Arm) -> str:
    """A cell's name on the command line (``--cells``): problem/algorithm-preset, ``-matched`` for the control."""
    algo, preset, *matched = arm
    return f"{problem}/{algo}-{preset}" + ("-matched" if matched else "")


CELL_IDS = {cell_id(problem, arm): (problem, arm) for problem in PROBLEMS for arm in ARMS}
"""Every cell of the campaign by its ``--cells`` name."""


def spec_cell(spec: RunSpec) -> str:
    """The CELL_IDS name of a campaign run's cell (arm_spec's inverse: overrides only in the matched control)."""
    return cell_id(spec.problem, (spec.algo, spec.preset, *(("matched",) if spec.overrides else ())))


def cell_specs(cells: list[str], seeds: Sequence[int]) -> list[RunSpec]:
    """The runs of these cells (CELL_IDS names) and seeds, cell-major in the order given: a cell's seeds run
    together, so that its verdict arrives before the next cell's runs start."""
    return [arm_spec(*CELL_IDS[cell], seed) for cell in cells for seed in seeds]


def arm_name(arm: Arm) -> str:
    algo, preset, *matched = arm
    return (f"RAC with PD-RAC's alpha, beta ({preset})" if matched
            else f"{ALGORITHM_NAMES[algo]} ({preset})")


def table_cell(problem: str, arm: Arm) -> str:
    """A campaign cell's name in the runs table (results.RUNS_COLUMNS' ``cell``: its folder below data/results)."""
    return run_folder(Path(), arm_spec(problem, arm, 0)).parent.as_posix()


def matched_control_comparisons(table: pd.DataFrame, paper: PaperTable2) -> list[Comparison]:
    """The 5M matched-settings control from the runs table, by claims.py's rules (as matched_control.py judges it):
    per problem the authors' PD-RAC against RAC with PD-RAC's step sizes, one Holm family over the problems."""
    rows: list[Comparison] = []
    for problem in PROBLEMS:
        a, b = (table[table["cell"] == table_cell(problem, arm)]["final_performance"].to_numpy(float)
                for arm in (("pdrac", "authors"), ("rac", "authors", "matched")))
        margin = equivalence_margin(paper, problem, "rac_matched", a, True, True)
        rows.append({"problem": problem, **compare_arms(a, b, margin)})
    adjust_family(rows, "matched-control/rac_matched")
    return rows


class OpenTest(TypedDict):
    """One test still open at 5M, projected to more seeds (open_questions' docstring: every field)."""

    test: str
    kind: str
    """table2, claim or matched_control."""
    problem: str
    preset: str
    arms: list[list[str]]
    cells: list[str]
    claim: str | None
    measure: str | None
    mdd: float
    difference: float
    observed: float
    margin: float
    tost_reach: float
    decides: str | None
    """"difference", "equivalence" or None."""
    could_change: bool


class PlannedTest(OpenTest):
    """An open test in a stage's plan, with the seeds each of its cells has now."""

    seeds_now: list[int]


class StageTwoCell(TypedDict):
    """A campaign cell in stage two's plan (stage_two_plan)."""

    cell: str
    problem: str
    seeds_now: int
    open: int
    could_change: int
    in_stage_two: bool


class StageTwoPlan(TypedDict):
    """verdicts.json's ``stage_two`` (stage_two_plan)."""

    seeds: int
    tests: list[PlannedTest]
    cells: list[StageTwoCell]


class StageThreeCell(TypedDict):
    """A cell stage three would run (stage_three_plan): the tests it could help decide and the core-hours it lacks."""

    cell: str
    seeds_now: int
    decides: int
    core_hours: float


class StageThreePlan(TypedDict):
    """verdicts.json's ``stage_three`` (stage_three_plan)."""

    seeds: int
    tests: list[PlannedTest]
    cells: list[StageThreeCell]
    core_hours: float
    command: str | None


def open_questions(verdicts: Verdicts, table: pd.DataFrame, paper: PaperTable2,
                   seeds: int = Stage.TWO.total) -> dict[str, list[OpenTest]]:
    """campaign cell id -> the open tests its runs take part in at 5M (the claims profile): Table II's
    *undecided* cells, the undecided comparisons of the claims still *inconclusive*, and the 5M matched-settings
    control's undecided comparisons. Each test is one dict, listed under each of its ``cells``: its
    ``kind`` (table2, claim, matched_control), ``problem``, ``preset``, ``arms`` (the campaign's ARMS entries it
    compares; Table II's one is set against the paper's 30 runs), ``claim`` and ``measure`` (a claim's), the MDD
    projected to ``seeds`` runs a side from the spreads seen so far (at the test's Holm level; TOST's reach at its
    own family's) and the difference it would have to detect (the observed one; for a claim on final performance the
    paper's Table II gap if larger); and the equivalence side: the test's ``margin``, the ``observed`` difference and
    TOST's reach projected the same way (stats.tost_reach). ``decides``: "difference" when the projected MDD falls
    below the difference, else "equivalence" when observed + reach falls below the margin (TOST would then conclude),
    else None; ``could_change`` when either (80% power: a projection from the spreads seen so far, not a promise)."""
    questions: dict[str, list[OpenTest]] = {cell: [] for cell in CELL_IDS}

    def tost_alpha(row: Cell | Comparison) -> float:
        """TOST's Holm level: its own family's strictest (the rows that have a margin), else the Welch family's."""
        family = row.get("tost_family")
        return stats.ALPHA / family["size"] if family and family.get("size") else row["mdd_alpha"]

    def add(kind: str, problem: str, preset: str, arms: list[Arm], what: str, spreads: tuple[float, int, float, int],
            row: Cell | Comparison, observed: float, margin: float, target: float,
            claim: str | None = None, measure: str | None = None) -> None:
        cells = [cell_id(problem, arm) for arm in arms]
        mdd, reach = stats.mdd_summary(*spreads, row["mdd_alpha"]), stats.tost_reach(*spreads, tost_alpha(row))
        decides = "difference" if mdd < target else "equivalence" if observed + reach < margin else None
        test: OpenTest = {"test": what, "kind": kind, "problem": problem, "preset": preset,
                          "arms": [list(a) for a in arms], "cells": cells, "claim": claim, "measure": measure,
                          "mdd": mdd, "difference": target, "observed": observed, "margin": margin,
                          "tost_reach": reach, "decides": decides, "could_change": decides is not None}
        for cell in cells:
            questions[cell].append(test)

    for entry in verdicts["budgets"]:
        if entry["profile"] != PROFILE.name or not entry["paper_budget"]:
            continue
        preset = entry["preset"]
        for cell in entry.get("cells", []):
            if cell["status"] == CellStatus.UNDECIDED and "mdd" in cell:
                add("table2", cell["problem"], preset, [(cell["algo"], preset)], f"Table II {cell['algo']}-{preset}",
                    (cell["ours"]["std"], seeds, cell["paper"]["std"], cell["paper"]["n"]), cell,
                    abs(cell["diff"]), cell["margin"], abs(cell["diff"]))
        for result in (r for r in entry["claims"] if r["status"] == ClaimStatus.INCONCLUSIVE):
            for c in (c for c in result["comparisons"] if c["status"] == UNDECIDED):
                theirs_preset = c["theirs_preset"]
                assert theirs_preset is not None                  # an undecided comparison has runs on both sides
                target = abs(c["diff"])
                if result["measure"] != "curve_area":      # a final performance: the paper's values are in scale
                    target = max(target, abs(paper[("pdrac", c["problem"])][0] - paper[(c["theirs"], c["problem"])][0]))
                add("claim", c["problem"], preset, [("pdrac", preset), (c["theirs"], theirs_preset)],
                    f"{result['claim']} ({result['measure']}, {preset})", (c["std"][0], seeds, c["std"][1], seeds),
                    c, abs(c["diff"]), c["margin"], target, result["claim"], result["measure"])
    for row in matched_control_comparisons(table, paper):
        if row["status"] == UNDECIDED:
            add("matched_control", row["problem"], "authors", [("pdrac", "authors"), ("rac", "authors", "matched")],
                "matched control (authors)", (row["std"][0], seeds, row["std"][1], seeds), row,
                abs(row["diff"]), row["margin"], abs(row["diff"]))
    return questions


def cell_seeds(table: pd.DataFrame) -> dict[str, int]:
    """Campaign cell id -> the seeds it has in the runs table (the claims profile's runs)."""
    seeds = table[table["profile"] == PROFILE.name].groupby("cell")["seed"].nunique()
    return {cell: int(seeds.get(table_cell(*CELL_IDS[cell]), 0)) for cell in CELL_IDS}


def stage_two_plan(verdicts: Verdicts, table: pd.DataFrame, paper: PaperTable2) -> StageTwoPlan:
    """verdicts.json's ``stage_two``: what Stage.TWO.total seeds a side could decide, from the 5M verdicts as they
    stand (open_questions). ``tests``: every open test once (open_questions' fields), with the seeds each of its
    cells has now; ``cells``: per campaign cell its seeds now, how many open tests it is in and how many of them 10
    seeds could decide, and whether stage two runs it (runs_in_stage_two, as value_order: BipedalWalker's cells
    only where one could be decided; the others stay at their seeds, their projections shown)."""
    questions = open_questions(verdicts, table, paper)
    now = cell_seeds(table)
    tests = list({id(q): q for items in questions.values() for q in items}.values())
    planned: list[PlannedTest] = [{**q, "seeds_now": [now[cell] for cell in q["cells"]]} for q in tests]
    cells: list[StageTwoCell] = [{"cell": cell, "problem": CELL_IDS[cell][0], "seeds_now": now[cell],
                                  "open": len(items), "could_change": sum(q["could_change"] for q in items),
                                  "in_stage_two": runs_in_stage_two(CELL_IDS[cell][0], items)}
                                 for cell, items in questions.items()]
    plan: StageTwoPlan = {"seeds": Stage.TWO.total, "tests": planned, "cells": cells}
    return json_safe(plan)


def stage_three_plan(verdicts: Verdicts, table: pd.DataFrame, paper: PaperTable2) -> StageThreePlan:
    """verdicts.json's ``stage_three``: the tests still open at 5M whose cells all have Stage.TWO.total seeds (ten
    left them undecided) and that Stage.THREE.total a side could decide (open_questions projected to 15), the cells
    they need with the core-hours of the seeds they lack (each at its cell's median compute so far), and the
    command that runs them (campaign.py --seeds 10-14 --cells ...)."""
    questions = open_questions(verdicts, table, paper, seeds=Stage.THREE.total)
    now = cell_seeds(table)
    tests = list({id(q): q for items in questions.values() for q in items}.values())
    decidable = [q for q in tests if q["could_change"] and all(now[c] >= Stage.TWO.total for c in q["cells"])]
    campaign = table[table["profile"] == PROFILE.name]
    median = campaign.groupby("cell")["compute_seconds"].median()
    cells = sorted({c for q in decidable for c in q["cells"]})
    rows: list[StageThreeCell] = [
        {"cell": cell, "seeds_now": now[cell], "decides": sum(cell in q["cells"] for q in decidable),
         "core_hours": max(0, Stage.THREE.total - now[cell]) * float(median.get(table_cell(*CELL_IDS[cell]), 0.0))
         / 3600.0} for cell in cells]
    seeds = f"{Stage.THREE.seeds[0]}-{Stage.THREE.seeds[-1]}"
    planned: list[PlannedTest] = [{**q, "seeds_now": [now[c] for c in q["cells"]]} for q in decidable]
    plan: StageThreePlan = {"seeds": Stage.THREE.total, "tests": planned, "cells": rows,
                            "core_hours": sum(r["core_hours"] for r in rows),
                            "command": (f"python src/campaign.py --seeds {seeds} --cells {','.join(cells)}" if cells
                                        else None)}
    return json_safe(plan)


def runs_in_stage_two(problem: str, tests: list[OpenTest]) -> bool:
    """Whether stage two runs a cell of ``problem`` with these open tests (open_questions): every cell of the first
    problems; one of LAST_PROBLEMS (BipedalWalker, about an hour a run) only where 10 seeds could decide a test."""
    return problem not in LAST_PROBLEMS or any(q["could_change"] for q in tests)


def questions_now(out: Path) -> tuple[dict[str, list[OpenTest]], dict[str, int]]:
    """open_questions of the run folders under ``out`` as they are now (their 5M verdicts, claims.evaluate); a
    folder that cannot be read is named on stderr and left out. Also each cell's seeds now (cell_seeds)."""
    runs, unreadable = load_runs(out)
    for folder, reason in unreadable:
        print(f"skipped {folder}: {reason}", file=sys.stderr)
    paper, table = read_paper_table2(), runs_table(runs)
    return open_questions(evaluate(table, paper), table, paper), cell_seeds(table)


def stage_two_cells(questions: dict[str, list[OpenTest]]) -> list[str]:
    """The cells stage two runs (runs_in_stage_two on each cell's open tests, ``questions`` = open_questions)."""
    return [cell for cell, items in questions.items() if runs_in_stage_two(CELL_IDS[cell][0], items)]


def ledger_specs(seeds: Iterable[int], out: Path, staged: Iterable[str]) -> list[RunSpec]:
    """The runs the ledger covers, whatever ``seeds`` says beyond them (so two campaigns on disjoint seeds leave one
    whole ledger): stage one's in every cell, stage two's in the cells ``staged`` (stage_two_cells), and any other
    seed of ``seeds`` there too; beyond stage one, any run whose folder exists (a cell asked for by --cells)."""
    staged_cells = set(staged)
    return [spec for spec in claim_specs(PROBLEMS, sorted(set(Stage.ONE.seeds) | set(Stage.TWO.seeds) | set(seeds)))
            if spec.seed in Stage.ONE.seeds or spec_cell(spec) in staged_cells or run_folder(out, spec).exists()]


def seed_ranges(seeds: Iterable[int]) -> str:
    """Sorted seeds as ranges: [0, 1, 2, 3, 4, 7] -> "0-4, 7"."""
    spans: list[list[int]] = []
    for seed in sorted(seeds):
        if spans and seed == spans[-1][-1] + 1:
            spans[-1].append(seed)
        else:
            spans.append([seed])
    return ", ".join(f"{s[0]}-{s[-1]}" if len(s) > 1 else str(s[0]) for s in spans)


def judged(table: pd.DataFrame, paper: PaperTable2, ledger: Sequence[verifications.LedgerRow] = (),
           ledger_root: Path = verifications.VERIFICATIONS_CSV.parent) -> Verdicts:
    """paper/verdicts.json's content (src/judge_claims.py): claims.all_verdicts, stage two's plan, and the ledger of
    reruns (verifications.summary of its rows ``ledger``, whose runs are named below ``ledger_root``)."""
    verdicts = all_verdicts(table, paper)
    return {**verdicts, "stage_two": stage_two_plan(verdicts, table, paper),
            "stage_three": stage_three_plan(verdicts, table, paper),
            "verifications": verifications.summary(list(ledger), ledger_root)}


class OrderedCell(TypedDict):
    """A cell in stage two's order (value_order): what 10 seeds could decide there and what they cost."""

    cell: str
    could_change: int
    open: int
    core_hours: float
    tests: list[OpenTest]


def value_order(questions: dict[str, list[OpenTest]], pace: dict[str, dict[str, float]],
                seeds_now: dict[str, int] | None = None) -> list[OrderedCell]:
    """The cells in the order stage two runs them: most tests that 10 seeds could decide first, then most open
    tests, then the cheapest (core-hours of the runs a cell lacks of Stage.TWO.total, at ``pace``; ``seeds_now``:
    cell_seeds, stage one's where not given), the cells already complete last; BipedalWalker's cells only where
    they could decide one (the rest stay at five seeds)."""
    plan: list[OrderedCell] = []
    for cell, items in questions.items():
        problem, arm = CELL_IDS[cell]
        if not runs_in_stage_two(problem, items):
            continue
        could = sum(q["could_change"] for q in items)
        lacking = max(0, Stage.TWO.total - (seeds_now or {}).get(cell, len(Stage.ONE.seeds)))
        hours = lacking * PROFILE.steps / pace[problem][arm[0]] / 3600.0
        plan.append({"cell": cell, "could_change": could, "open": len(items), "core_hours": hours, "tests": items})
    return sorted(plan, key=lambda c: (c["core_hours"] == 0, -c["could_change"], -c["open"], c["core_hours"],
                                       c["cell"]))                       # complete cells last


def slack(test: OpenTest) -> float:
    """How far an open test (open_questions) is from being decided at the projection: the smaller of MDD minus
    the difference and observed + reach minus the margin (negative: it could be decided)."""
    return min(test["mdd"] - test["difference"], test["observed"] + test["tost_reach"] - test["margin"])


def campaign_pace(specs: list[RunSpec], out: Path) -> dict[str, dict[str, float]]:
    """Samples per core-second per problem and algorithm as this campaign's own runs among ``specs`` took them
    (tests and re-test included; the median over complete runs and paused runs' checkpoints): at 5M samples
    test episodes run longer than at the medium budget profiles.py's rates come from. Where an algorithm has
    no run yet, profiles.py's rate times the median ratio of measured to profiles.py rates of the problem's
    other algorithms (the machine's pace on that problem); profiles.py's rates where a problem has none."""
    taken: dict[str, dict[str, list[float]]] = {}
    for spec in specs:
        folder = run_folder(out, spec)
        if (folder / "run.json").exists():
            samples, seconds = spec.steps, compute_seconds(json.loads((folder / "run.json").read_text()))
        else:
            samples, seconds = checkpoint_progress(folder / CHECKPOINT) or (0, 0.0)
        if samples > 0 and seconds > 0:
            taken.setdefault(spec.problem, {}).setdefault(spec.algo, []).append(samples / seconds)
    pace = {}
    for problem, table in TRAINING_SAMPLES_PER_SECOND.items():
        measured = {algo: float(np.median(rates)) for algo, rates in taken.get(problem, {}).items()}
        machine = float(np.median([measured[algo] / table[algo] for algo in measured])) if measured else 1.0
        pace[problem] = {algo: measured.get(algo, machine * rate) for algo, rate in table.items()}
    return pace


PACE_SOURCE = "the campaign's own pace (campaign_plan.campaign_pace: its runs' samples per core-second)"


class CellProgress(TypedDict):
    """A campaign cell's runs in the ledger: complete, paused with a checkpoint, not started; its seeds."""

    complete: int
    running: int
    left: int
    seeds: set[int]


@dataclass(frozen=True)
class Progress:
    """The campaign's state as its run folders hold it (progress): what data/results/claims/PROGRESS.md shows
    (render_campaign.ledger renders it)."""

    cells: dict[str, CellProgress]
    """Cell (its ``--cells`` name) -> its runs, in the order of the specs."""
    commits: list[str]
    """The short commits the complete runs were made at, sorted."""
    paused: list[str]
    """Each paused run: its cell, seed and samples so far."""
    spent: float
    """Core-hours of the complete runs (every segment of a resumed run)."""
    paused_hours: float
    """Core-hours the paused runs have taken so far."""
    left: float
    """Core-hours left, at the pace given."""

    @property
    def kept_at_stage_one(self) -> list[str]:
        """The cells with only stage one's seeds, where other cells have more: those stage two leaves there."""
        kept = [name for name, cell in self.cells.items() if cell["seeds"] <= set(Stage.ONE.seeds)]
        return kept if kept and len(kept) < len(self.cells) else []


def progress(specs: list[RunSpec], out: Path, pace: dict[str, dict[str, float]]) -> Progress:
    """The campaign's state, read from its run folders (``specs``: ledger_specs), cells by their ``--cells`` names;
    core-hours left at ``pace`` (campaign_pace)."""
    cells: dict[str, CellProgress] = {}
    commits: set[str] = set()
    paused: list[str] = []
    spent = paused_hours = left = 0.0
    for spec in specs:
        folder = run_folder(out, spec)
        name = spec_cell(spec)
        cell = cells.setdefault(name, {"complete": 0, "running": 0, "left": 0, "seeds": set()})
        cell["seeds"].add(spec.seed)
        meta_path = folder / "run.json"
        if meta_path.exists():
            meta = json.loads(meta_path.read_text())
            cell["complete"] += 1
            spent += compute_seconds(meta) / 3600.0
            commits.add(str(meta.get("git_commit", "unknown"))[:7])
            continue
        if (folder / CHECKPOINT).exists():
            cell["running"] += 1
            reached = checkpoint_progress(folder / CHECKPOINT)
            paused_hours += reached[1] / 3600.0 if reached else 0.0
            paused.append(f"{name} seed {spec.seed} at "
                          + (f"{reached[0]:,} samples" if reached else "an unreadable checkpoint"))
        else:
            cell["left"] += 1
        left += remaining_core_hours([spec], out, pace)
    return Progress(cells, sorted(commits), paused, spent, paused_hours, left)
