"""Sec. V-C: run budgets ("profiles"), from a seconds-long plumbing check up to the paper's protocol.

A profile fixes how much one run trains and how it is tested; a result is always labelled with the
profile that produced it, so a short profile is never mistaken for the paper's 5M-sample protocol.
"""
from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from enum import StrEnum
from typing import TYPE_CHECKING

from algorithms.names import ALGORITHM_IDS
from algorithms.presets import Preset

if TYPE_CHECKING:                                   # its type only: importing experiment.py loads the agents
    from runs.experiment import RunSpec


class ProfileName(StrEnum):
    """The training budgets (PROFILES), by name."""

    SMOKE = "smoke"
    QUICK = "quick"
    MEDIUM = "medium"
    PAPER = "paper"
    CLAIMS = "claims"
    CONTROL = "control"


@dataclass(frozen=True)
class Profile:
    """The budget of one training run."""

    name: str
    """Label written into every run.json and into the run folder's path."""
    steps: int
    """Training samples (env steps) per run; evaluation steps are not counted."""
    eval_every: int
    """A deterministic test every this many training samples (Sec. V-C: 10,000), and one at 0."""
    eval_episodes: int
    """Full episodes per test in the separate evaluation env."""
    best_retest_episodes: int
    """Fresh episodes of the best-so-far policy at the end of each run (experiment.RunSpec)."""
    seeds: tuple[int, ...]
    """The run seeds of a sweep on this profile."""
    algorithms: tuple[str, ...]
    """The algorithms a sweep on this profile runs by default."""
    presets: tuple[str, ...]
    """The presets a sweep on this profile runs by default."""
    description: str
    """One line for --help."""
    reported: bool = True
    """Whether Table I/II, Fig. 3 and REPORT.md read this profile's runs; False for a control experiment
    whose own script reads them (a control's cells are not Table II's cells)."""

    @property
    def test_episodes(self) -> int:
        """Test episodes of one run: a test at 0 samples, one every ``eval_every`` and one at the end (experiment.run),
        ``eval_episodes`` each."""
        return (-(-self.steps // self.eval_every) + 1) * self.eval_episodes

    @property
    def final_performance_text(self) -> str:
        """What a run's final performance averages on this budget (Sec. V-C: the last 100 test episodes; a budget
        with fewer averages all of them, the untrained policy's test at 0 samples included)."""
        if self.test_episodes >= 100:
            return "final performance = mean of the last 100 test episodes"
        return (f"final performance = mean of all {self.test_episodes} test episodes, the untrained policy's at 0 "
                "samples included (fewer than the paper's last 100)")


PROFILES: dict[str, Profile] = {
    p.name: p
    for p in (
        Profile(ProfileName.SMOKE, 2_000, 1_000, 1, 5, (0,), ALGORITHM_IDS, (Preset.PAPER,),
                "2k samples, a 1-episode test every 1k, seed 0, paper preset: seconds per run, plumbing only"),
        Profile(ProfileName.QUICK, 150_000, 10_000, 5, 100, (0, 1, 2), ALGORITHM_IDS, (Preset.PAPER,),
                "150k samples, a 5-episode test every 10k, seeds 0-2, paper preset: the default of ./run_all.sh"),
        Profile(ProfileName.MEDIUM, 170_000, 10_000, 5, 100, tuple(range(5)), ALGORITHM_IDS,
                (Preset.PAPER, Preset.AUTHORS),
                "170k samples, a 5-episode test every 10k, seeds 0-4, both presets: about 45 min on 2 cores"),
        Profile(ProfileName.PAPER, 5_000_000, 10_000, 5, 100, tuple(range(30)), ALGORITHM_IDS,
                (Preset.PAPER, Preset.AUTHORS),
                "Sec. V-C: 5M samples, a 5-episode test every 10k, seeds 0-29, both presets"),
        Profile(ProfileName.CLAIMS, 5_000_000, 10_000, 5, 100, tuple(range(10)), ALGORITHM_IDS,
                (Preset.PAPER, Preset.AUTHORS),
                "the paper's budget for the cells Sec. VI's claims stand on, accumulated in time boxes by "
                "src/campaign.py (./run_all.sh campaign), which picks its arms"),
        Profile(ProfileName.CONTROL, 170_000, 10_000, 5, 100, tuple(range(10)), ("pdrac", "rac"), (Preset.AUTHORS,),
                "the control experiments' budget (src/matched_control.py, src/rho_k_sweep.py): the medium "
                "budget, seeds 0-9; their own scripts read these runs", reported=False),
    )
}

CAMPAIGN_PROFILE = ProfileName.CLAIMS
"""The profile of the paper-budget campaign (src/campaign.py): its runs are read by campaign.py's own report
section, fig3_curves.py's fig3_claims and matched_control.py --profile claims."""

TRAINING_SAMPLES_PER_SECOND = {
    "bipedal_walker": {"pdrac": 2500, "rac": 1620, "ars": 2670, "ppo_linear": 2420},
    "lunar_lander": {"pdrac": 14460, "rac": 13950, "ars": 23540, "ppo_linear": 9960},
    "mountain_car": {"pdrac": 40300, "rac": 48110, "ars": 113030, "ppo_linear": 19760},
    "inverted_pendulum": {"pdrac": 14300, "rac": 15520, "ars": 26290, "ppo_linear": 11470},
    "inverted_double_pendulum": {"pdrac": 17270, "rac": 16250, "ars": 23310, "ppo_linear": 12000},
    "inverted_pendulum_swingup": {"pdrac": 8060, "rac": 11490, "ars": 15980, "ppo_linear": 9840},
    "mujoco_inverted_pendulum": {"pdrac": 15870, "rac": 15990, "ars": 30580, "ppo_linear": 10800},
    "mujoco_inverted_double_pendulum": {"pdrac": 9490, "rac": 9000, "ars": 15190, "ppo_linear": 10240},
}
"""Samples per second of one sweep worker, tests and the best policy's re-test included, per problem and
algorithm: medians over the committed medium-profile runs (both presets, compiled learner, two workers on a
2-core VM; samples / (train + test + re-test time) from their run.json). Only used to project a sweep's cost
(``--dry-run``; the claims campaign projects from its own runs, campaign_plan.campaign_pace);
paper/tables/benchmark.md measures throughput properly, on an idle machine.

The two MuJoCo pendulums (not in the paper, no medium runs) have their Bullet twin's rate times the ratio MuJoCo /
Bullet of the same measure in 20k-sample runs (2026-12-25: authors preset, compiled learner, a test every 10k, a
5-episode re-test; one worker, the MuJoCo and Bullet runs of one sweep side by side on the same 2-core VM while two
other runs used its cores; each process's first run of an algorithm, which loads the compiled code, left out). The
ratios: InvertedPendulum-v5 1.11 (PD-RAC), 1.03 (RAC), 1.16 (ARS), 0.94 (PPO-Linear), one seed;
InvertedDoublePendulum-v5 0.55, 0.55, 0.65, 0.85, the mean of two seeds."""


def projected_core_hours(specs: Iterable[RunSpec], rates: Mapping[str, Mapping[str, float]] | None = None) -> float:
    """Core-hours a list of RunSpecs should take at ``rates`` (problem -> algorithm -> samples per second;
    default TRAINING_SAMPLES_PER_SECOND), 5,000/s where a rate is unknown."""
    rates = TRAINING_SAMPLES_PER_SECOND if rates is None else rates
    return sum(s.steps / rates.get(s.problem, {}).get(s.algo, 5_000) for s in specs) / 3600.0
