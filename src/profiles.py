"""Sec. V-C: run budgets ("profiles"), from a seconds-long plumbing check up to the paper's protocol.

A profile fixes how much one run trains and how it is tested; a result is always labelled with the
profile that produced it, so a short profile is never mistaken for the paper's 5M-sample protocol.
"""
from __future__ import annotations

from dataclasses import dataclass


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
    seeds: tuple[int, ...]
    """The run seeds of a sweep on this profile."""
    description: str
    """One line for --help."""


PROFILES: dict[str, Profile] = {
    p.name: p
    for p in (
        Profile("smoke", 2_000, 1_000, 1, (0,), "2k samples, seconds per run: a plumbing check only"),
        Profile("quick", 100_000, 10_000, 5, (0,), "100k samples per run, the default of ./run_all.sh"),
        Profile("paper", 5_000_000, 10_000, 5, tuple(range(30)),
                "Sec. V-C: 5M samples, a test every 10k samples, 30 seeds"),
    )
}
