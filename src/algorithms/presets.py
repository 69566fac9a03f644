"""Table I and the authors' code: hyper-parameter presets, kept apart from the algorithm code as data.

``preset_values(preset, problem, algo)`` merges, in this order: the preset's values for the problem's
family (``gym`` = Box2D / classic control, ``bullet`` = the pendulums, MuJoCo's too), then the preset's exceptions
for that one problem. experiment.py turns the result into the algorithm's typed config (whose
defaults fill every field not named here) and applies command-line overrides on top.

``paper``: Table I as printed, identical for both families: plain step sizes, gamma 0.99, sigma 1.0
(Sec. V-B), raw rewards, the algorithms as the paper's equations state them. Where Table I is silent
(ARS's N and b, PPO's batch, epochs, minibatch, clip, lambda) the paper refers to its code, so
those come from the authors' code in both presets (they are the config classes' defaults).

``authors``: what the released code runs (paper/authors_code.md §1-§5), each departure from
the paper a named config field so that it can be switched back one at a time (see paper/errata.md).
"""
from __future__ import annotations

import math
from enum import StrEnum

from algorithms.problems import get_problem

AUTHORS_SIGMA = math.exp(0.05)
"""The authors' fixed log-std 0.05: sigma = e^0.05 ~ 1.051 (paper/authors_code.md §1.2)."""

_TABLE_I = {
    "rac": {"alpha": 3e-4, "beta": 3e-5, "gamma": 0.99, "sigma": 1.0},
    "pdrac": {"alpha": 3e-4, "beta": 3e-5, "gamma": 0.99, "sigma": 1.0, "rho": 0.95, "K": 5},
    "ars": {"step_size": 0.025, "noise": 0.1, "gamma": 0.99},
    "ppo_linear": {"alpha": 3e-4, "beta": 3e-4, "gamma": 0.99, "sigma": 1.0},
}

# The authors' switches shared by their RAC and PD-RAC (paper/authors_code.md §1-§3).
AUTHORS_SCHEDULE_HORIZON = 5_000_000
"""Every schedule of the authors' code decays over their runs' 5M samples (paper/authors_code.md §1.5)."""
_AUTHORS_STEPWISE = {"sigma": AUTHORS_SIGMA, "optimizer": "adam", "lr_schedule": "linear",
                     "schedule_horizon": AUTHORS_SCHEDULE_HORIZON, "terminal_mask": False,
                     "reward_normalisation": True}
_AUTHORS_PDRAC = {**_AUTHORS_STEPWISE, "rho": 0.95, "actor_rule": "windowed", "window_off_by_one": True,
                  "critic_loss_scale": 2.0}
_AUTHORS_PPO = {"sigma": AUTHORS_SIGMA, "lr_schedule": "linear", "schedule_horizon": AUTHORS_SCHEDULE_HORIZON,
                "clip_schedule": "linear", "vf_coef": 1.0, "reward_normalisation": True,
                "truncation_as_termination": True}
_AUTHORS_ARS = {"noise": 0.03, "gamma": 1.0, "rollout_horizon": 1000, "reward_std_over": "all",
                "state_stats_update": "every_state", "reward_normalisation": True}


class Preset(StrEnum):
    """The two readings of the hyper-parameters: Table I as the paper prints it, and the authors' released code."""

    PAPER = "paper"
    AUTHORS = "authors"


PRESETS: dict[str, dict[str, dict[str, dict]]] = {
    Preset.PAPER: {"gym": _TABLE_I, "bullet": _TABLE_I},
    Preset.AUTHORS: {
        "gym": {
            "rac": {**_AUTHORS_STEPWISE, "alpha": 2e-4, "beta": 2e-5},
            "pdrac": {**_AUTHORS_PDRAC, "alpha": 4e-4, "beta": 4e-5, "K": 3},
            "ars": {**_AUTHORS_ARS, "step_size": 0.03},
            "ppo_linear": {**_AUTHORS_PPO, "alpha": 1e-4, "beta": 1e-4},
        },
        "bullet": {
            "rac": {**_AUTHORS_STEPWISE, "alpha": 5e-5, "beta": 5e-6},
            "pdrac": {**_AUTHORS_PDRAC, "alpha": 3e-4, "beta": 3e-5, "K": 5},
            "ars": {**_AUTHORS_ARS, "step_size": 0.005},
            "ppo_linear": {**_AUTHORS_PPO, "alpha": 1e-5, "beta": 1e-5},
        },
    },
}
"""PRESETS[preset][family][algorithm] -> hyper-parameter values."""

_RAW_CONSTANT_REWARD = {algo: {"reward_normalisation": False} for algo in ("rac", "pdrac", "ars", "ppo_linear")}
"""The normaliser would map InvertedPendulum's constant +1 reward to 0, so the authors skip it there; MuJoCo's
InvertedPendulum-v5 (not in the paper) pays the same +1 a step alive (0 on the step that ends it) and takes the same
exception (paper/errata.md, E22)."""

PROBLEM_EXCEPTIONS: dict[str, dict[str, dict[str, dict]]] = {
    "paper": {},
    "authors": {
        "inverted_pendulum": _RAW_CONSTANT_REWARD,
        "mujoco_inverted_pendulum": _RAW_CONSTANT_REWARD,
        # Training-only distance-to-goal shaping, in RAC, PD-RAC and PPO-Linear but not in ARS.
        "mountain_car": {algo: {"mountain_car_shaping": True} for algo in ("rac", "pdrac", "ppo_linear")},
    },
}
"""PROBLEM_EXCEPTIONS[preset][problem][algorithm] -> values that replace the family's."""


AUTHORS_CODE_2018_11_21: dict[str, dict[str, dict[str, float]]] = {
    "gym": {"rac": {"alpha": 5e-5, "beta": 5e-6}, "ars": {"step_size": 0.005, "noise": 0.025},
            "ppo_linear": {"alpha": 3e-5, "beta": 3e-5}},
    "bullet": {"pdrac": {"K": 3}, "ars": {"noise": 0.025}, "ppo_linear": {"alpha": 3e-5, "beta": 3e-5}},
}
"""Where the authors' code of 21 November 2018, the last edit of the scripts that launched their 31-seed cluster
runs, differs from its last commit (the ``authors`` preset), per family and algorithm: the values of that day, by
the repository's history (paper/authors_code.md §7). RAC's Gym learning rate was 5e-5 (raised to 3e-4 on 28
November, then 2e-4): its critic's, alpha; the actor's, beta, is a tenth of it, as the code derives it in every
state. ARS's step was 0.005 and its noise 0.025 on both families (the Gym step became 0.05, then 0.03; the
noise 0.03). PPO-Linear's learning rate was 3e-5 (then 1e-5, and 1e-4 on the Gym problems). PD-RAC's K on the
Bullet problems was 3 (5 from 28 November). Not config fields, so not here: the clip of ARS's actions in its tests
(added on 1 December; the environments clip their actions themselves today) and the seeds (randomised on 28
November)."""


def code_state_overrides(problem: str, algo: str) -> dict[str, float]:
    """The overrides that take ``algo`` on ``problem`` from the ``authors`` preset to the authors' code of 21
    November 2018 (AUTHORS_CODE_2018_11_21; {} where the two agree)."""
    return dict(AUTHORS_CODE_2018_11_21[get_problem(problem).family].get(algo, {}))


def preset_values(preset: str, problem: str, algo: str) -> dict:
    """The preset's hyper-parameters of ``algo`` on ``problem``: its family's, then the problem's exceptions."""
    family = get_problem(problem).family
    return {**PRESETS[preset][family][algo], **PROBLEM_EXCEPTIONS[preset].get(problem, {}).get(algo, {})}
