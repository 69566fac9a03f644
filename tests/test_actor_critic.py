"""algorithms/actor_critic.py (what RAC, PD-RAC and PPO-Linear share): the config's checks, the authors' linear
step-size decay, the clipped test action on both learner paths, the divergence check, the saved parameters and the
episode bookkeeping. Agents are built through the public factories on InvertedPendulum, at tiny budgets."""
import dataclasses
import math

import gymnasium as gym
import numpy as np
import pytest

from algorithms.actor_critic import LinearActorCriticAgent, LinearActorCriticConfig
from algorithms.agents import ALGORITHMS
from algorithms.names import ChoiceError
from algorithms.optim import RunDiverged
from algorithms.problems import derive_seeds, get_problem, make_env
from runs.experiment import RunSpec, resolve_config

PROBLEM = "inverted_pendulum"            # 5-d states, 1-d actions in [-1, 1], reward 1 per step alive
POSITIVE_FIELDS = ("alpha", "beta", "sigma", "obs_clip", "policy_init_std", "critic_output_init_std", "adam_eps")
PARAMETER_KEYS = {"theta", "W", "b", "sigma", "obs_mean", "obs_std", "obs_clip", "obs_count", "critic_params"}


class RecordedResets(gym.Wrapper):
    """The env, with the seed and first state of every reset recorded."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.reset_seeds: list = []
        self.reset_states: list[np.ndarray] = []

    def reset(self, *, seed=None, options=None):
        obs, info = self.env.reset(seed=seed, options=options)
        self.reset_seeds.append(seed)
        self.reset_states.append(np.array(obs))
        return obs, info


def build_agent(algo: str = "rac", learner: str = "reference", steps: int = 1000, seed: int = 0, env=None,
               **overrides) -> LinearActorCriticAgent:
    """An agent of ``algo`` (paper preset, ``learner``) for a ``steps``-sample run, as experiment.py builds one."""
    spec = RunSpec(problem=PROBLEM, algo=algo, steps=steps, seed=seed, overrides={"learner": learner, **overrides})
    seeds = derive_seeds(seed)
    env = make_env(get_problem(PROBLEM)) if env is None else env
    agent = ALGORITHMS[algo][1](env, resolve_config(spec), np.random.default_rng(seeds.agent), seeds.train_env, steps)
    assert isinstance(agent, LinearActorCriticAgent)
    return agent


# ----------------------------------------------------------------------------- the config
def test_the_defaults_are_table_1s_shared_values():
    config = LinearActorCriticConfig()
    assert (config.alpha, config.beta, config.gamma, config.sigma, config.hidden) == (3e-4, 3e-5, 0.99, 1.0, (64, 64))
    assert (config.obs_clip, config.lr_schedule, config.schedule_horizon, config.learner) == \
        (5.0, "constant", None, "compiled")
    assert not config.mountain_car_shaping and not config.reward_normalisation


@pytest.mark.parametrize("name", POSITIVE_FIELDS)
@pytest.mark.parametrize("value", [0.0, -1e-3, math.nan, True])
def test_a_step_size_or_scale_that_is_not_positive_is_refused_by_name(name, value):
    with pytest.raises(ValueError, match=f"^{name} must be > 0, got {value}$"):
        LinearActorCriticConfig(**{name: value})


@pytest.mark.parametrize("gamma", [-0.01, 1.01, math.nan])
def test_a_discount_outside_0_1_is_refused(gamma):
    with pytest.raises(ValueError, match=r"gamma must lie in \[0, 1\]"):
        LinearActorCriticConfig(gamma=gamma)


def test_the_discounts_at_the_ends_of_0_1_are_accepted():
    assert LinearActorCriticConfig(gamma=0.0).gamma == 0.0 and LinearActorCriticConfig(gamma=1.0).gamma == 1.0


@pytest.mark.parametrize("field, value, message", [
    ("lr_schedule", "cosine", "unknown lr_schedule 'cosine'; valid lr_schedules: constant, linear"),
    ("learner", "numba", "unknown learner 'numba'; valid learners: compiled, reference"),
])
def test_an_unknown_choice_is_refused_naming_every_valid_one(field, value, message):
    with pytest.raises(ChoiceError) as refused:
        LinearActorCriticConfig(**{field: value})
    assert str(refused.value) == message and isinstance(refused.value, ValueError)


@pytest.mark.parametrize("horizon", [0, -5, True, False, 2.5, "100"])
def test_a_schedule_horizon_below_1_or_a_bool_is_refused(horizon):
    with pytest.raises(ValueError, match=f"schedule_horizon must be None or an integer >= 1, got {horizon!r}"):
        LinearActorCriticConfig(lr_schedule="linear", schedule_horizon=horizon)


@pytest.mark.parametrize("horizon", [None, 1, 5_000_000])
def test_a_schedule_horizon_of_none_or_a_positive_integer_is_accepted(horizon):
    assert LinearActorCriticConfig(lr_schedule="linear", schedule_horizon=horizon).schedule_horizon == horizon


@pytest.mark.parametrize("algo", ["rac", "pdrac", "ppo_linear"])
def test_every_algorithms_config_keeps_the_shared_checks(algo):
    """RACConfig, PDRACConfig and PPOConfig extend __post_init__; each must still run the shared checks."""
    config_cls = ALGORITHMS[algo][0]
    assert issubclass(config_cls, LinearActorCriticConfig)
    for bad, message in (({"alpha": 0.0}, "alpha must be > 0"), ({"gamma": 2.0}, "gamma must lie in"),
                         ({"learner": "numba"}, "valid learners: compiled, reference")):
        with pytest.raises(ValueError, match=message):
            config_cls(**bad)


def test_the_config_is_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        LinearActorCriticConfig().alpha = 1.0


# ----------------------------------------------------------------------------- the step-size schedule
def test_a_constant_schedule_multiplies_by_1_whatever_the_samples():
    agent = build_agent(steps=800)
    for samples in (0, 400, 800, 10_000):
        agent.samples = samples
        assert agent.lr_multiplier() == 1.0


def test_the_linear_schedule_decays_to_0_over_the_runs_own_budget():
    """schedule_horizon None: max(1 - t / 800, 0) = 1, 0.75, 0.25, 0 at t = 0, 200, 600, 800, and stays 0 after."""
    agent = build_agent(steps=800, lr_schedule="linear")
    for samples, multiplier in ((0, 1.0), (200, 0.75), (600, 0.25), (800, 0.0), (1200, 0.0)):
        agent.samples = samples
        assert agent.lr_multiplier() == multiplier, samples


def test_the_linear_schedule_decays_over_its_horizon_not_the_runs_budget():
    """The authors' T = 5M: after a whole 800-sample run the multiplier is 1 - 800 / 5e6 = 0.99984."""
    agent = build_agent(steps=800, lr_schedule="linear", schedule_horizon=5_000_000)
    agent.samples = 800
    assert agent.lr_multiplier() == pytest.approx(0.99984, rel=1e-15)
    agent.samples = 2_500_000
    assert agent.lr_multiplier() == 0.5


def test_the_authors_preset_decays_over_5m_samples():
    spec = RunSpec(problem=PROBLEM, algo="rac", preset="authors", steps=1000)
    seeds = derive_seeds(0)
    agent = ALGORITHMS["rac"][1](make_env(get_problem(PROBLEM)), resolve_config(spec),
                                 np.random.default_rng(seeds.agent), seeds.train_env, 1000)
    agent.samples = 1_000_000
    assert agent.lr_multiplier() == pytest.approx(0.8, rel=1e-15)


# ----------------------------------------------------------------------------- actions
def test_clip_action_clips_to_the_action_bounds_and_leaves_its_input_alone():
    agent = build_agent()
    np.testing.assert_array_equal(agent.action_low, [-1.0])
    np.testing.assert_array_equal(agent.action_high, [1.0])
    for raw, clipped in ((-7.5, -1.0), (-1.0, -1.0), (0.25, 0.25), (1.0, 1.0), (3.0, 1.0)):
        a = np.array([raw])
        assert agent.clip_action(a).tolist() == [clipped], raw
        assert a.tolist() == [raw]


def _set_policy_and_normaliser(agent, rng: np.random.Generator, states: np.ndarray) -> None:
    agent.policy.theta[...] = rng.normal(0.0, 0.6, agent.policy.theta.size)
    agent.obs_norm.update(states)


def _by_hand(agent, obs: np.ndarray) -> np.ndarray:
    """clip(W clip((s - m) / sd, -5, 5) + b, -1, 1) from the normaliser's running sums."""
    norm = agent.obs_norm
    mean = norm.sum / norm.count
    std = np.sqrt(np.maximum(norm.sumsq / norm.count - mean**2, 1e-2))
    z = np.clip((obs - mean) / std, -5.0, 5.0)
    return np.clip(agent.policy.W @ z + agent.policy.b, -1.0, 1.0)


def test_the_test_action_is_the_clipped_policy_mean_on_both_learner_paths():
    """Both paths, given the same W, b and normaliser, give clip(W z(s) + b) for states inside and beyond the
    normaliser's clip, with actions both inside and at the bounds."""
    compiled, reference = build_agent(learner="compiled"), build_agent(learner="reference")
    for key, value in compiled.parameters().items():                   # the same seed, the same initial draws
        np.testing.assert_array_equal(value, reference.parameters()[key], err_msg=key)
    draws = np.random.default_rng(11)
    states = draws.normal(0.0, 0.5, (40, 5))
    for agent in (compiled, reference):
        _set_policy_and_normaliser(agent, np.random.default_rng(5), states)
    observations = [np.zeros(5), states[0], states[7], np.full(5, 50.0), np.full(5, -50.0),
                    *draws.normal(0.0, 2.0, (20, 5))]
    expected = np.array([_by_hand(reference, obs) for obs in observations])
    assert (np.abs(expected) == 1.0).any() and (np.abs(expected) < 1.0).any()       # both cases are exercised
    for agent in (compiled, reference):
        actions = np.array([agent.deterministic_action(obs).copy() for obs in observations])
        np.testing.assert_allclose(actions, expected, rtol=1e-12, atol=1e-15, err_msg=agent.config.learner)


def test_both_learner_paths_give_the_same_test_actions_after_training():
    compiled, reference = build_agent(learner="compiled", steps=600), build_agent(learner="reference", steps=600)
    compiled.train(600)
    reference.train(600)
    for obs in np.random.default_rng(2).normal(0.0, 1.0, (10, 5)):
        np.testing.assert_allclose(compiled.deterministic_action(obs), reference.deterministic_action(obs),
                                   rtol=1e-9, atol=1e-12)


def test_a_non_finite_test_action_on_the_compiled_path_stops_the_run():
    agent = build_agent(learner="compiled")
    agent.policy.theta[0] = np.nan
    agent.samples = 321
    with pytest.raises(RunDiverged, match="diverged at sample 321: non-finite test action"):
        agent.deterministic_action(np.ones(5))


# ----------------------------------------------------------------------------- divergence
def test_finite_parameters_pass_the_check():
    agent = build_agent()
    assert agent.check_finite() is None


@pytest.mark.parametrize("part, what", [("theta", "policy parameters"), ("critic_params", "critic parameters")])
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_a_non_finite_parameter_raises_run_diverged_naming_the_part_and_the_step_sizes(part, what, bad):
    agent = build_agent()
    (agent.policy.theta if part == "theta" else agent.critic.params)[3] = bad
    agent.samples = 1234
    with pytest.raises(RunDiverged) as diverged:
        agent.check_finite()
    assert str(diverged.value) == f"diverged at sample 1234: non-finite {what} (alpha=0.0003, beta=3e-05)"
    assert isinstance(diverged.value, ArithmeticError)


def test_the_check_reads_the_arrays_it_is_given_instead_of_the_agents():
    """The compiled path passes its working copies: those are checked, the agent's own are not."""
    agent = build_agent()
    finite_theta, finite_critic = agent.policy.theta.copy(), agent.critic.params.copy()
    with pytest.raises(RunDiverged, match="non-finite policy parameters"):
        agent.check_finite(theta=np.array([0.0, np.nan]))
    with pytest.raises(RunDiverged, match="non-finite critic parameters"):
        agent.check_finite(critic_params=np.array([np.inf]))
    agent.policy.theta[0] = agent.critic.params[0] = np.nan
    agent.check_finite(finite_theta, finite_critic)
    with pytest.raises(RunDiverged, match="non-finite critic parameters"):
        agent.check_finite(theta=finite_theta)


# ----------------------------------------------------------------------------- parameters
def test_parameters_hold_the_policy_normaliser_and_critic():
    agent = build_agent()
    states = np.arange(15.0).reshape(3, 5)
    agent.obs_norm.update(states)
    params = agent.parameters()
    assert set(params) == PARAMETER_KEYS
    assert params["W"].shape == (1, 5) and params["b"].shape == (1,)
    np.testing.assert_array_equal(params["theta"], np.concatenate([params["W"].ravel(), params["b"]]))
    assert np.linalg.norm(params["W"]) == pytest.approx(0.01, rel=1e-12)   # normc rows of norm policy_init_std
    np.testing.assert_array_equal(params["b"], [0.0])
    assert float(params["sigma"]) == 1.0 and float(params["obs_clip"]) == 5.0
    assert float(params["obs_count"]) == pytest.approx(3.01, rel=1e-15)       # the prior's 0.01 plus 3 states
    np.testing.assert_allclose(params["obs_mean"], states.sum(axis=0) / 3.01, rtol=1e-15)
    np.testing.assert_array_equal(params["critic_params"], agent.critic.params)
    assert params["critic_params"].size == (5 * 64 + 64) + (64 * 64 + 64) + (64 + 1)


def test_parameters_are_copies_that_training_and_editing_leave_apart():
    agent = build_agent(steps=200)
    snapshot = agent.parameters()
    kept = {key: np.array(value) for key, value in snapshot.items()}
    agent.train(200)
    for key in ("theta", "W", "b", "obs_mean", "obs_std", "critic_params"):
        np.testing.assert_array_equal(snapshot[key], kept[key], err_msg=key)
        assert not np.array_equal(agent.parameters()[key], kept[key]), key      # training did change them
    trained = agent.parameters()
    for key in ("theta", "W", "b", "obs_mean", "obs_std", "critic_params"):
        trained[key][...] = 7.0
    assert not (agent.policy.theta == 7.0).any() and not (agent.critic.params == 7.0).any()
    assert not (agent.obs_norm.mean == 7.0).any() and not (agent.obs_norm.std == 7.0).any()


# ----------------------------------------------------------------------------- episodes
@pytest.mark.parametrize("algo", ["rac", "ppo_linear"])
def test_a_new_agent_is_between_episodes_with_nothing_recorded(algo):
    agent = build_agent(algo)
    assert agent.at_episode_boundary and agent.episode_return == 0.0
    assert agent.finished_episode_returns == [] and agent.samples == 0


def test_only_the_first_reset_is_seeded():
    env = RecordedResets(make_env(get_problem(PROBLEM)))
    agent = build_agent(env=env)
    agent.begin_episode()
    assert not agent.at_episode_boundary
    agent.end_episode()
    agent.begin_episode()
    assert env.reset_seeds == [derive_seeds(0).train_env, None]
    fresh = make_env(get_problem(PROBLEM))
    first, _ = fresh.reset(seed=derive_seeds(0).train_env)
    second, _ = fresh.reset()
    np.testing.assert_array_equal(env.reset_states[0], first)
    np.testing.assert_array_equal(env.reset_states[1], second)


def test_begin_episode_zeroes_the_return_and_end_episode_records_it_as_a_float():
    agent = build_agent()
    agent.episode_return = 5.0
    agent.begin_episode()
    assert agent.episode_return == 0.0
    agent.episode_return = np.float32(12.5)
    agent.end_episode()
    assert agent.at_episode_boundary and agent.finished_episode_returns == [12.5]
    assert type(agent.finished_episode_returns[0]) is float


def test_a_held_episode_goes_on_without_a_reset():
    """PPO-Linear steps from the held state itself: its next sample adds its reward (1) to the held return."""
    env = RecordedResets(make_env(get_problem(PROBLEM)))
    agent = build_agent("ppo_linear", env=env)
    agent.begin_episode()
    agent.hold_episode(env.reset_states[0], 7.0)
    assert not agent.at_episode_boundary and agent.episode_return == 7.0
    agent.train(1)
    assert len(env.reset_seeds) == 1 and agent.episode_return == 8.0 and agent.samples == 1
    agent.end_episode()
    assert agent.finished_episode_returns == [8.0]


@pytest.mark.parametrize("learner", ["compiled", "reference"])
def test_training_starts_an_episode_only_when_it_takes_a_step(learner):
    env = RecordedResets(make_env(get_problem(PROBLEM)))
    agent = build_agent(learner=learner, env=env)
    agent.train(0)
    assert agent.at_episode_boundary and env.reset_seeds == [] and agent.samples == 0
    agent.train(1)
    assert env.reset_seeds == [derive_seeds(0).train_env] and agent.samples == 1


@pytest.mark.parametrize("learner", ["compiled", "reference"])
@pytest.mark.parametrize("algo", ["rac", "pdrac", "ppo_linear"])
def test_every_sample_is_in_a_finished_return_or_the_current_one(algo, learner):
    """InvertedPendulum pays 1 per step, so over train calls that stop mid-episode the finished returns plus the
    return of the episode in progress (if one is) count every sample once."""
    env = RecordedResets(make_env(get_problem(PROBLEM)))
    agent = build_agent(algo, learner, steps=300, env=env)
    for _ in range(3):
        agent.train(100)
    finished = agent.finished_episode_returns
    assert len(finished) >= 2 and agent.samples == 300
    assert agent.at_episode_boundary == (len(env.reset_seeds) == len(finished))
    in_progress = 0.0 if agent.at_episode_boundary else agent.episode_return
    assert sum(finished) + in_progress == 300.0
