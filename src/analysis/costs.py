"""What the runs counted and cost, for every page: runs, cells and core-hours per profile, the 5M campaign's
cost by item, one run's median cost and what the paper's 30 seeds on every cell would take."""
from __future__ import annotations

import json
from typing import TypedDict

import pandas as pd

from algorithms.names import PAPER_PROBLEMS
from algorithms.presets import code_state_overrides, preset_values
from analysis.records import CampaignItem
from analysis.runs_table import PAPER_PROTOCOL
from runs.profiles import CAMPAIGN_PROFILE

CAMPAIGN_ITEMS = ("Table II, Table I settings", "Table II, authors' code: PD-RAC and RAC",
                  "Table II, authors' code: ARS and PPO-Linear", "matched control: RAC with PD-RAC's step sizes",
                  "PD-RAC with one of the authors' switches changed",
                  "MuJoCo's pendulums (not in the paper): PD-RAC, RAC and RAC with PD-RAC's step sizes",
                  "the authors' code of 21 November 2018")
"""The parts of the 5M runs their cost is stated for (campaign_item): the claims campaign's, in the order they were
run, then the switch experiment's (src/authors_switches.py), the MuJoCo control's (src/mujoco_control.py) and the
code-history experiment's (src/code_history.py)."""


CLAIMS_CAMPAIGN_ITEMS = CAMPAIGN_ITEMS[:4]
"""The claims campaign's own items (src/campaign.py's cells); the rest are the experiments run beside it."""


def campaign_item(problem: str, preset: str, algo: str, overrides: str) -> str:
    """Which CAMPAIGN_ITEMS a CAMPAIGN_PROFILE run belongs to, from its runs.csv problem, preset, algo and overrides
    (JSON): a problem not in the paper is the MuJoCo control's; the matched control's overrides are RAC's alpha and
    beta, set to PD-RAC's of the preset; the code history's, the authors' code of 21 November 2018
    (presets.code_state_overrides); any other a switch."""
    if problem not in PAPER_PROBLEMS:
        return CAMPAIGN_ITEMS[5]
    if overrides != "{}":
        fields = json.loads(overrides)
        pdrac = preset_values(preset, problem, "pdrac")
        if algo == "rac" and fields == {"alpha": pdrac["alpha"], "beta": pdrac["beta"]}:
            return CAMPAIGN_ITEMS[3]
        if preset == "authors" and fields == code_state_overrides(problem, algo):
            return CAMPAIGN_ITEMS[6]
        return CAMPAIGN_ITEMS[4]
    if preset == "paper":
        return CAMPAIGN_ITEMS[0]
    return CAMPAIGN_ITEMS[1] if algo in ("pdrac", "rac") else CAMPAIGN_ITEMS[2]


def campaign_cost(table: pd.DataFrame) -> list[CampaignItem]:
    """Per CAMPAIGN_ITEMS entry with runs: its runs, cells and core-hours (training, tests and re-tests, every
    segment of a resumed run) and the machines (run.json's cpu, up to the ';') that made them."""
    runs = table[table["profile"] == CAMPAIGN_PROFILE]
    items = (runs.apply(lambda r: campaign_item(r["problem"], r["preset"], r["algo"], r["overrides"]), axis=1)
             if len(runs) else [])
    out: list[CampaignItem] = []
    for item in CAMPAIGN_ITEMS:
        group = runs[items == item] if len(runs) else runs
        if len(group):
            out.append({"item": item, "runs": len(group), "cells": int(group["cell"].nunique()),
                        "core_hours": float(group["compute_seconds"].sum() / 3600.0),
                        "machines": sorted({cpu.split(";")[0].strip() for cpu in group["cpu"]})})
    return out


class ProfileCount(TypedDict):
    """One profile's runs, cells and core-hours (counts)."""

    runs: int
    cells: int
    core_hours: float


class OneRunCost(TypedDict):
    """What one run at the paper's budget costs, on one named kind of machine (one_run_cost)."""

    profile: str
    machine: str
    """The kind of machine the medians are taken on: the one that made the most of the runs."""
    median_core_minutes: dict[str, dict[str, float]]
    """problem -> algorithm -> median core-minutes."""
    elsewhere: list[list[str]]
    """[problem, algorithm, the machines its runs were made on ("unrecorded" among them where run.json names none)]
    of each cell with no run made on ``machine``: its median is over all its runs."""
    machines: list[str]


class PaperRunsCost(TypedDict):
    """What the paper's 30 runs on every campaign cell would still cost (cost_to_paper_runs)."""

    cells: int
    runs: int
    core_hours: float
    wall_hours: dict[str, float]
    """Cluster cores (CLUSTER_CORES, as text: a JSON key) -> wall hours."""


class Counts(TypedDict):
    """verdicts.json's ``counts``: what every page states of the runs (counts)."""

    runs: int
    cells: int
    core_hours: float
    per_profile: dict[str, ProfileCount]
    one_run: OneRunCost
    to_paper_runs: PaperRunsCost
    campaign: list[CampaignItem]


def counts(table: pd.DataFrame) -> Counts:
    """The counts every page states, computed here once: runs, cells and core-hours per profile and in all, and the
    claims campaign's by item."""
    per_profile = {str(profile): ProfileCount(runs=len(group), cells=int(group["cell"].nunique()),
                                              core_hours=float(group["compute_seconds"].sum() / 3600.0))
                   for profile, group in table.groupby("profile", sort=True)}
    return {"runs": len(table), "cells": int(table["cell"].nunique()),
            "core_hours": float(table["compute_seconds"].sum() / 3600.0), "per_profile": per_profile,
            "one_run": one_run_cost(table), "to_paper_runs": cost_to_paper_runs(table),
            "campaign": campaign_cost(table)}


CLUSTER_CORES = (32, 128)
"""The Ray clusters the projected cost of the paper's 30 runs per cell is stated for (data/README.md's recipe)."""


def cost_to_paper_runs(table: pd.DataFrame) -> PaperRunsCost:
    """The projected cost of bringing every cell of the claims campaign (CLAIMS_CAMPAIGN_ITEMS: Table II's cells
    under both presets and the matched-control arms; not the experiments beside it) from the seeds it has to the
    paper's 30 runs: per cell the median compute of its committed runs times the runs it lacks, summed, in
    core-hours; and the wall hours on each of CLUSTER_CORES cores, at least core-hours / cores and never less than
    the longest committed run (one run is one core's work; the bound assumes the runs pack perfectly)."""
    runs = table[table["profile"] == CAMPAIGN_PROFILE]
    if len(runs):
        items = runs.apply(lambda r: campaign_item(r["problem"], r["preset"], r["algo"], r["overrides"]), axis=1)
        runs = runs[items.isin(CLAIMS_CAMPAIGN_ITEMS)]
    if runs.empty:
        return {"cells": 0, "runs": 0, "core_hours": 0.0, "wall_hours": {}}
    per_cell = runs.groupby("cell").agg(seconds=("compute_seconds", "median"), seeds=("seed", "nunique"))
    lacking = (PAPER_PROTOCOL["runs"] - per_cell["seeds"]).clip(lower=0)
    core_hours = float((per_cell["seconds"] * lacking).sum() / 3600.0)
    longest = float(runs["compute_seconds"].max() / 3600.0)
    return {"cells": len(per_cell), "runs": int(lacking.sum()), "core_hours": core_hours,
            "wall_hours": {str(cores): max(core_hours / cores, longest) for cores in CLUSTER_CORES}}


def one_run_cost(table: pd.DataFrame) -> OneRunCost:
    """What rerunning one run at the paper's budget costs on one named kind of machine: per problem and algorithm, the
    median core-minutes (training, tests and re-tests, every segment) of the committed CAMPAIGN_PROFILE runs of the
    `paper` preset made on the kind that made the most of them (run.json's cpu up to the ';': the machine of a run's
    last segment; a tie goes to the name first in alphabetical order); a cell with no run there takes the median
    of all its runs and is listed in ``elsewhere`` with the machines they were made on; ``machines``: every kind
    those runs were made on."""
    runs = table[(table["profile"] == CAMPAIGN_PROFILE) & (table["preset"] == "paper") & (table["overrides"] == "{}")]
    kinds = runs["cpu"].map(lambda cpu: cpu.split(";")[0].strip())
    recorded = kinds[kinds != "unrecorded"].value_counts()
    machine = min(recorded.index, key=lambda kind: (-recorded[kind], kind)) if len(recorded) else ""
    minutes: dict[str, dict[str, float]] = {}
    elsewhere: list[list[str]] = []
    for (problem, algo), group in runs.groupby(["problem", "algo"], sort=True):
        on_machine = group[kinds.loc[group.index] == machine]
        if on_machine.empty:
            elsewhere.append([str(problem), str(algo), *sorted(set(kinds.loc[group.index]))])
            on_machine = group
        minutes.setdefault(str(problem), {})[str(algo)] = float(on_machine["compute_seconds"].median() / 60.0)
    return {"profile": CAMPAIGN_PROFILE, "machine": machine, "median_core_minutes": minutes, "elsewhere": elsewhere,
            "machines": sorted(set(recorded.index))}
