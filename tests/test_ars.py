"""ARS V2-t: the update rule by hand, the zero-std guard, sample counting, state statistics."""
import numpy as np
import pytest

from algorithms.ars import ARS, ARSConfig, RunningStateStats
from algorithms.problems import get_problem, make_env


def _agent(**kwargs):
    env = make_env(get_problem("inverted_pendulum"))
    return ARS(env, ARSConfig(**kwargs), np.random.default_rng(0), env_seed=0)


def test_update_hand_computed_with_selected_and_all_std():
    deltas = np.array([[[1.0, 0.0, 0.0, 0.0, 0.0]], [[0.0, 1.0, 0.0, 0.0, 0.0]], [[0.0, 0.0, 1.0, 0.0, 0.0]]])
    scores = np.array([[3.0, 1.0], [0.0, 2.0], [5.0, 4.0]])       # max: 3, 2, 5 -> top-2 = directions 2, 0
    for over, sigma in [("selected", np.std([5.0, 4.0, 3.0, 1.0])), ("all", np.std(scores))]:
        agent = _agent(n_directions=3, top_directions=2, step_size=0.1, reward_std_over=over)
        agent._update(deltas, scores)
        expected = np.zeros((1, 5))
        expected[0, 2] = 0.1 / (2 * sigma) * (5.0 - 4.0)
        expected[0, 0] = 0.1 / (2 * sigma) * (3.0 - 1.0)
        np.testing.assert_allclose(agent.M, expected)
        assert agent.iterations == 1 and agent.skipped_updates == 0


def test_equal_scores_skip_the_update_instead_of_dividing_by_zero():
    agent = _agent(n_directions=2, top_directions=1)
    agent._update(np.ones((2, 1, 5)), np.full((2, 2), 1000.0))
    assert agent.skipped_updates == 1 and np.all(agent.M == 0) and np.all(np.isfinite(agent.M))


def test_every_rollout_step_counts_and_train_stops_mid_rollout():
    agent = _agent(n_directions=3, top_directions=2, rollout_horizon=7)
    agent.train(10)
    assert agent.samples == 10
    agent.train(31)                               # 6 rollouts of at most 7 steps = 42 steps: not all done
    assert agent.samples == 41 and agent.iterations == 0
    agent.train(1)                                # the 2N-th rollout ends: M is updated at once
    assert agent.samples == 42 and agent.iterations == 1


def test_running_state_stats_match_numpy():
    data = np.random.default_rng(1).normal([2.0, -1.0], [3.0, 0.05], size=(1000, 2))
    stats = RunningStateStats(2)
    np.testing.assert_array_equal(stats(np.array([1.0, 2.0])), [1.0, 2.0])   # identity before data
    stats.add(data[:300])
    stats.add(data[300:])
    stats.apply()
    np.testing.assert_allclose(stats.applied_mean, data.mean(0))
    np.testing.assert_allclose(stats.applied_std, [data[:, 0].std(), 0.1])   # variance floored at 1e-2


@pytest.mark.parametrize("kwargs, message", [
    ({"top_directions": 61}, "must not exceed"), ({"noise": 0.0}, "noise must be > 0"),
    ({"reward_std_over": "some"}, "valid reward_std_overs: selected, all"),
    ({"rollout_horizon": 0}, "rollout_horizon must be None or an integer >= 1"),
])
def test_bad_ars_config(kwargs, message):
    with pytest.raises(ValueError, match=message):
        ARSConfig(**kwargs)


@pytest.mark.parametrize("learner", ["compiled", "reference"])
@pytest.mark.parametrize("gamma", [0.9, 1.0])
def test_a_rollout_is_scored_by_its_discounted_sum_of_rewards(gamma, learner):
    """Score of a rollout = sum_t gamma^t r_t of its raw rewards, computed here by hand from the env's rewards."""
    rewards = []
    env = make_env(get_problem("lunar_lander"))
    step = env.step

    def recording_step(action):
        out = step(action)
        rewards.append(float(out[1]))
        return out

    env.step = recording_step
    agent = ARS(env, ARSConfig(gamma=gamma, n_directions=2, top_directions=1, learner=learner),
                np.random.default_rng(1), env_seed=3)
    while agent._rollout == 0:                        # the first ("+") rollout of direction 0
        agent.train(1)
    expected = sum(gamma**t * r for t, r in enumerate(rewards))
    assert len(rewards) > 20 and agent._scores[0, 0] == pytest.approx(expected, rel=1e-12)
