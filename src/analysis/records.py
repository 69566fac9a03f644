"""The records of paper/verdicts.json, typed: what claims.py writes and the pages read (paper/verdicts.schema.json
states the same shapes for the JSON on disk). TypedDicts, since the records are JSON objects; ``total=False`` where
a record gains its fields in stages (unadjusted numbers first, then the family's Holm-adjusted ones) or has fields
that only some tests give.
"""
from __future__ import annotations

from enum import StrEnum
from typing import TYPE_CHECKING, Any, TypedDict

if TYPE_CHECKING:                                   # the modules that build these parts import this one
    from analysis.campaign_plan import StageThreePlan, StageTwoPlan
    from analysis.claims import BestChanged, MeasureMove
    from analysis.costs import Counts
    from analysis.verifications import Reruns


class ComparisonStatus(StrEnum):
    """PD-RAC against another arm (judging.four_way with the words ahead / behind / equivalent), or why not."""

    AHEAD = "ahead"
    BEHIND = "behind"
    EQUIVALENT = "equivalent"
    UNDECIDED = "undecided"
    """Neither a significant difference nor equivalence: always stated with the difference its test could detect."""
    NOT_TESTABLE = "not testable"
    """Fewer than two runs a side."""


class CellStatus(StrEnum):
    """A Table II cell against the paper's entry (judging.four_way with the words reproduced / higher / lower)."""

    REPRODUCED = "reproduced"
    HIGHER = "higher"
    LOWER = "lower"
    UNDECIDED = "undecided"
    NOT_TESTABLE = "not testable"
    NOT_RUN = "not run"


UNJUDGED = (CellStatus.NOT_RUN, CellStatus.NOT_TESTABLE)
"""A Table II cell without a verdict: no runs, or one."""


class ClaimStatus(StrEnum):
    """A claim of Sec. VI from its comparisons (claims.claim_status)."""

    SUPPORTED = "supported"
    NOT_SUPPORTED = "not supported"
    INCONCLUSIVE = "inconclusive"
    NOT_TESTABLE = "not testable"


class Family(TypedDict):
    """A Holm family: its name and how many tests it adjusts over."""

    name: str
    size: int


class Summary(TypedDict, total=False):
    """A set of runs' mean ± std (ddof 1), with its 95% t-interval and the values, by seed."""

    mean: float
    std: float
    ci95: list[float]
    values: list[float]


class PaperEntry(TypedDict):
    """A Table II entry of the paper: mean ± std over its n runs."""

    mean: float
    std: float
    n: int


class Comparison(TypedDict, total=False):
    """PD-RAC against another arm on one problem (judging.compare_arms, then judging.adjust_family)."""

    problem: str
    ours: str
    theirs: str
    theirs_preset: str | None
    scale: float | None
    """The paper's PD-RAC value on the problem: the base of diff_pct and mdd_pct."""
    n: list[int]
    margin: float
    mean: list[float]
    std: list[float]
    diff: float
    ci95: list[float]
    p: float
    p_mann_whitney: float
    p_tost: float | None
    test: str
    status: ComparisonStatus
    p_holm: float
    p_tost_holm: float
    p_mann_whitney_holm: float
    rank_test_disagrees: bool
    mdd: float
    mdd_alpha: float
    mdd_pct: float | None
    diff_pct: float | None
    family: Family
    tost_family: Family


class ArmComparison(Comparison, total=False):
    """A control experiment's comparison as its JSON holds it (matched_control, code_history's step sizes): a
    Comparison with the arm PD-RAC was set against and the setting (problem) it ran in."""

    arm: str
    setting: str


class PairedComparison(ArmComparison, total=False):
    """matched_control's comparison: an ArmComparison with the difference paired by seed (the seeds both arms ran)
    and, at the paper's budget, the paper's PD-RAC value as its scale."""

    pairs: int
    paired_mean: float
    paired_ci: list[float]


class MeasuredComparison(Comparison, total=False):
    """mujoco_control's comparison: a Comparison of PD-RAC with one RAC arm on one measure."""

    measure: str
    arm: str


class ControlStatement(TypedDict):
    """One statement of a control experiment (matched_control.verdicts): PD-RAC against one RAC arm over the
    control's settings, judged as a directional claim."""

    arm: str
    statement: str
    status: ClaimStatus
    settings: list[tuple[ComparisonStatus, list[str]]]
    """Each status with the settings that have it."""
    family_size: int
    mdd: list[tuple[str, float]]
    """(setting, MDD) of each undecided comparison, in return units."""
    mdd_pct: list[tuple[str, float]]
    """The same as a % of the paper's PD-RAC value, where the comparisons have that scale (at 5M)."""


class SwitchRow(Comparison, total=False):
    """One of the authors' switches on one problem (authors_switches.comparisons): a Comparison of its runs with the
    reference PD-RAC's, and its runs judged as a Table II cell against the paper's value."""

    switch: str
    fields: list[str]
    overrides: dict[str, Any] | None
    values: list[float]
    against_paper: Cell
    paper_status: CellStatus
    paper_test: str | None


class HistoryRow(TypedDict, total=False):
    """One cell under the authors' code of 21 November 2018 (code_history.comparisons): its runs against the last
    commit's runs of the cell and, as a Table II cell, against the paper's value."""

    problem: str
    algo: str
    overrides: dict[str, float]
    values: list[float]
    last_commit_values: list[float]
    against_last_commit: Comparison
    status: ComparisonStatus
    against_paper: Cell
    paper_status: CellStatus


class Cell(TypedDict, total=False):
    """One Table II cell: ours against the paper's entry (claims.cell_row, then judging.judge_cells)."""

    problem: str
    algo: str
    measure: str
    paper: PaperEntry
    n: int
    margin: float
    status: CellStatus
    ours: Summary
    successes: int
    test: str
    p: float
    bound: float
    diff: float
    ci95: list[float]
    ci95_pct: list[float | None] | None
    diff_pct: float | None
    p_tost: float | None
    paper_successes: int
    p_fisher: float
    p_holm: float
    p_tost_holm: float
    mdd: float
    mdd_alpha: float
    mdd_pct: float | None
    family: Family
    tost_family: Family


class ClaimResult(TypedDict):
    """One claim on one budget's runs for one measure (claims.evaluate_claim)."""

    claim: str
    measure: str
    status: ClaimStatus
    family: Family
    comparisons: list[Comparison]


class CampaignItem(TypedDict):
    """What one part of the 5M runs cost (costs.campaign_cost)."""

    item: str
    runs: int
    cells: int
    core_hours: float
    machines: list[str]


class Rules(TypedDict):
    """verdicts.json's ``rules``: the constants every verdict was judged by (claims.RULES)."""

    alpha: float
    power: float
    equivalence_margin: float
    paper_runs: int
    comparison_statuses: list[ComparisonStatus]
    claim_statuses: list[ClaimStatus]
    cell_statuses: list[CellStatus]
    cell_measures: list[str]
    mdd: str
    """How the MDD is computed: "noncentral t"."""


class ClaimText(TypedDict):
    """One claim of Sec. VI as verdicts.json states it (claims.CLAIMS)."""

    id: str
    brief: str
    section: str
    quote: str
    kind: str
    """directional or no-difference."""
    direction: str | None
    comparisons: list[list[str]]
    """[problem, algorithm] pairs PD-RAC is compared with."""
    measures: list[str]


class Budget(TypedDict, total=False):
    """One budget's verdicts (claims.evaluate): a profile and preset's claims, and at the paper's budget Table II's
    cells, by measure, with what the measure moves and the runs whose best policy changed late."""

    budget: str
    """profile/preset."""
    profile: str
    preset: str
    steps: int
    paper_budget: bool
    seeds_per_cell: list[int]
    """[fewest, most]."""
    claims: list[ClaimResult]
    cells: list[Cell]
    cells_by_measure: dict[str, list[Cell]]
    measure_sensitivity: list[MeasureMove]
    best_changed: BestChanged


class ClaimChange(TypedDict):
    """A claim judged on stage one's seeds and on all (claims.seeds_changed): its status and its open MDD before
    and after."""

    budget: str
    claim: str
    measure: str
    before: str
    after: str
    mdd_before: float | None
    mdd_after: float | None


class CellChange(TypedDict):
    """A Table II cell judged on stage one's seeds and on all (claims.seeds_changed)."""

    budget: str
    problem: str
    algo: str
    n_before: int | None
    n_after: int | None
    before: str
    after: str
    mdd_before: float | None
    mdd_after: float | None


class SeedsChanged(TypedDict):
    """verdicts.json's ``seeds_changed`` (claims.seeds_changed)."""

    first_stage_seeds: int
    claims: list[ClaimChange]
    cells: list[CellChange]


class Verdicts(TypedDict, total=False):
    """paper/verdicts.json (campaign_plan.judged): claims.evaluate's core (rules, counts, claims, budgets), then
    what the seeds beyond stage one changed, the plans of stages two and three and the ledger of reruns."""

    rules: Rules
    counts: Counts
    claims: list[ClaimText]
    budgets: list[Budget]
    seeds_changed: SeedsChanged
    stage_two: StageTwoPlan
    stage_three: StageThreePlan
    verifications: Reruns


JsonObject = dict[str, Any]
"""A control page's data as read from paper/tables/<name>.json (matched_control, rho_k, mujoco_control, ...):
free-form to the renderers; the shape is the writer's (its module docstring)."""


class Controls(TypedDict):
    """The control pages' data the causes are rendered from (report.control_records; None where a stage has not
    run), by name: paper/tables/<name>.json (report.CONTROL_FILES lists these fields)."""

    matched_control: JsonObject | None
    matched_control_claims: JsonObject | None
    rho_k: JsonObject | None
    derivations: JsonObject | None
    eval_protocol_rescored: JsonObject | None
    authors_switches: JsonObject | None
    code_history: JsonObject | None
    mujoco_control: JsonObject | None


NO_CONTROLS: Controls = {"matched_control": None, "matched_control_claims": None, "rho_k": None, "derivations": None,
                         "eval_protocol_rescored": None, "authors_switches": None, "code_history": None,
                         "mujoco_control": None}
"""The controls before any control stage has run."""
