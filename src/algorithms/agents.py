"""Every algorithm's agent, built on the path its config names: the one place where the choice is made between the
plain numpy of the algorithm modules (rac.py, pdrac.py, ars.py, ppo_linear.py: the reference a reader checks the
maths against) and compiled.py's kernels (``config.learner``: ``compiled``, the default, or ``reference``).

    agent = ALGORITHMS["pdrac"][1](env, PDRACConfig(), rng, env_seed, total_steps)     # compiled, as the runs
    agent = make_agent("pdrac", env, PDRACConfig(learner="reference"), rng, env_seed, total_steps)
"""
from __future__ import annotations

from functools import partial

import numpy as np

from algorithms import compiled
from algorithms.ars import ARSConfig, make_ars
from algorithms.pdrac import PDRACConfig, make_pdrac
from algorithms.policy import FrozenLinearPolicy
from algorithms.ppo_linear import PPOConfig, make_ppo_linear
from algorithms.rac import RACConfig, make_rac

REFERENCE_BUILDERS = {"pdrac": (PDRACConfig, make_pdrac), "rac": (RACConfig, make_rac), "ars": (ARSConfig, make_ars),
                      "ppo_linear": (PPOConfig, make_ppo_linear)}
"""Algorithm id -> (config dataclass, the reference builder(env, config, rng, env_seed, total_steps))."""


def make_agent(algo: str, env, config, rng: np.random.Generator, env_seed: int, total_steps: int):
    """The agent of ``algo`` for this env and config, on the compiled path unless ``config.learner`` is
    ``reference``; ``total_steps`` is the run's budget (the horizon of a linear step-size schedule)."""
    agent = REFERENCE_BUILDERS[algo][1](env, config, rng, env_seed, total_steps)
    if config.learner == "compiled":
        compiled.attach(agent)
    return agent


ALGORITHMS = {algo: (config_class, partial(make_agent, algo)) for algo, (config_class, _) in REFERENCE_BUILDERS.items()}
"""Algorithm id -> (config dataclass, factory(env, config, rng, env_seed, total_steps) -> agent on its path)."""


def frozen_policy(parameters: dict[str, np.ndarray], low: np.ndarray, high: np.ndarray, learner: str = "compiled"):
    """A saved policy (policy.npz's keys) for fresh deterministic tests, its action summed as ``learner`` sums:
    compiled.FrozenCompiledPolicy (the sums a compiled run's own tests took) or policy.FrozenLinearPolicy."""
    return (compiled.FrozenCompiledPolicy if learner == "compiled" else FrozenLinearPolicy)(parameters, low, high)
