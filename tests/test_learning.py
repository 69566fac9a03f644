"""Learning checks (deterministic seeds, so not flaky): InvertedPendulum under the paper preset.

RAC, PD-RAC and PPO-Linear must reach a test return of 900+ within 100k samples; ARS must clearly
beat a random policy (~25). Both learner paths (compiled.py and the numpy reference) must pass. If one
fails because an algorithm is broken, fix the algorithm, not the threshold.
"""
import numpy as np
import pytest

from algorithms.agents import ALGORITHMS
from algorithms.problems import derive_seeds, get_problem, make_env
from runs.experiment import RunSpec, evaluate, resolve_config


def best_test_return(algo: str, threshold: float, learner: str, seed: int = 0, budget: int = 100_000,
                     eval_every: int = 10_000) -> tuple[float, int]:
    """Train on InvertedPendulum, test every eval_every samples; stop early once a test reaches threshold."""
    problem = get_problem("inverted_pendulum")
    config = resolve_config(RunSpec(problem=problem.name, algo=algo, overrides={"learner": learner}))
    seeds = derive_seeds(seed)
    train_env, eval_env = make_env(problem), make_env(problem)
    agent = ALGORITHMS[algo][1](train_env, config, np.random.default_rng(seeds.agent), seeds.train_env, budget)
    best = -np.inf
    first_seed: int | None = seeds.eval_env            # the first test's env seed, then the env's own stream
    while agent.samples < budget and best < threshold:
        agent.train(eval_every)
        returns, _ = evaluate(agent, eval_env, 5, first_seed)
        first_seed = None
        best = max(best, float(np.mean(returns)))
    return best, agent.samples


@pytest.mark.slow
@pytest.mark.parametrize("learner", ["compiled", "reference"])
@pytest.mark.parametrize("algo", ["rac", "pdrac", "ppo_linear"])
def test_stepwise_and_ppo_solve_inverted_pendulum_within_100k(algo, learner):
    best, samples = best_test_return(algo, threshold=900.0, learner=learner)
    assert best >= 900.0, f"{algo}: best test return {best:.1f} after {samples} samples"


@pytest.mark.parametrize("learner", ["compiled", "reference"])
def test_ars_clearly_beats_a_random_policy_within_100k(learner):
    best, samples = best_test_return("ars", threshold=200.0, learner=learner)
    assert best >= 200.0, f"ars: best test return {best:.1f} after {samples} samples (random ~25)"
