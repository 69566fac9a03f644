"""The names every wing shares: the algorithms' and problems' ids with their display names, and the check that a
name is one of the valid choices. It imports nothing of the algorithms or the envs, so the analysis uses it as the
runs do; adding an algorithm means its own file, presets.py and a line here.
"""
from __future__ import annotations

ALGORITHM_NAMES = {"pdrac": "PD-RAC", "rac": "RAC", "ars": "ARS", "ppo_linear": "PPO-Linear"}
"""Algorithm id (``--algo``) -> the name the paper prints, in Table II's row order."""
ALGORITHM_IDS = tuple(ALGORITHM_NAMES)

PROBLEM_NAMES = {"bipedal_walker": "Bipedal Walker", "inverted_double_pendulum": "Inverted Double Pendulum",
                 "inverted_pendulum": "Inverted Pendulum", "inverted_pendulum_swingup": "Inverted Pendulum Swingup",
                 "lunar_lander": "Lunar Lander Continuous", "mountain_car": "Mountain Car Continuous"}
"""Problem id -> the name Table II prints, in Table II's column order."""
SHORT_PROBLEM_NAMES = {"bipedal_walker": "BipedalWalker", "inverted_double_pendulum": "IDP",
                       "inverted_pendulum": "InvertedPendulum", "inverted_pendulum_swingup": "Swingup",
                       "lunar_lander": "LunarLander", "mountain_car": "MountainCar"}
"""Problem id -> the short name of the compact tables (the README's results block)."""


LEARNERS = ("compiled", "reference")
"""Values of every config's ``learner``: compiled.py's path, or the plain numpy reference (algorithms/agents.py
chooses)."""


class ChoiceError(ValueError):
    """A name that is not one of the valid choices; the message lists them."""


def check_choice(kind: str, value: str, valid) -> str:
    """Return ``value`` if it is in ``valid``, else raise ChoiceError naming every valid choice."""
    if value not in valid:
        raise ChoiceError(f"unknown {kind} {value!r}; valid {kind}s: {', '.join(valid)}")
    return value


def parse_names(kind: str, text: str, valid) -> list[str]:
    """A command line's list of names: ``all``, one name, or a comma-separated list, each checked against
    ``valid`` (ChoiceError naming every valid choice)."""
    valid = list(valid)
    if text == "all":
        return valid
    names = [t.strip() for t in text.split(",") if t.strip()]
    if not names:
        raise ChoiceError(f"no {kind} given; valid {kind}s: {', '.join(valid)} (or all)")
    for name in names:
        if name not in valid:
            raise ChoiceError(f"unknown {kind} {name!r}; valid {kind}s: {', '.join(valid)} (or all)")
    return names
