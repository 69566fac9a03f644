"""Sec. V-A: problem names and ids, seeding, and the training-only reward layer."""
import gymnasium as gym
import numpy as np
import pytest

from algorithms.names import PAPER_PROBLEMS, ChoiceError
from algorithms.problems import (
    PROBLEMS,
    RunningRewardNormaliser,
    TrainingRewardProcessor,
    action_box,
    derive_seeds,
    get_problem,
    make_env,
    observation_size,
)

PAPER_IDS = {
    "bipedal_walker": ("BipedalWalker-v3", 24, 4),
    "lunar_lander": ("LunarLanderContinuous-v3", 8, 2),
    "mountain_car": ("MountainCarContinuous-v0", 2, 1),
    "inverted_pendulum": ("InvertedPendulumBulletEnv-v0", 5, 1),
    "inverted_double_pendulum": ("InvertedDoublePendulumBulletEnv-v0", 9, 1),
    "inverted_pendulum_swingup": ("InvertedPendulumSwingupBulletEnv-v0", 5, 1),
}
"""The paper's six problems: today's env id, observation and action sizes."""
MUJOCO_IDS = {
    "mujoco_inverted_pendulum": ("InvertedPendulum-v5", 4, 1),
    "mujoco_inverted_double_pendulum": ("InvertedDoublePendulum-v5", 9, 1),
}
"""The two problems not in the paper (errata E22): gymnasium's MuJoCo pendulums."""
EXPECTED_IDS = {**PAPER_IDS, **MUJOCO_IDS}


def test_the_papers_six_problems_and_the_two_mujoco_ones_map_to_todays_ids():
    assert set(PAPER_PROBLEMS) == set(PAPER_IDS)
    assert set(PROBLEMS) == set(EXPECTED_IDS)
    for name, (env_id, _, _) in EXPECTED_IDS.items():
        assert get_problem(name).env_id == env_id
    for name in MUJOCO_IDS:
        assert get_problem(name).paper_env_id == "(not in the paper)" and get_problem(name).family == "bullet"


@pytest.mark.parametrize("name", sorted(EXPECTED_IDS))
def test_env_builds_with_expected_spaces(name):
    _, obs_dim, act_dim = EXPECTED_IDS[name]
    env = make_env(get_problem(name))
    assert env.observation_space.shape == (obs_dim,)
    assert env.action_space.shape == (act_dim,)
    env.close()


@pytest.mark.parametrize("name", sorted(EXPECTED_IDS))
def test_env_passes_gymnasiums_passive_checks(name, recwarn):
    """make_env leaves gymnasium's PassiveEnvChecker out (a per-step cost); its checks are made here."""
    from gymnasium.utils.passive_env_checker import (
        check_action_space,
        check_observation_space,
        env_reset_passive_checker,
        env_step_passive_checker,
    )
    env = make_env(get_problem(name))
    check_observation_space(env.observation_space)
    check_action_space(env.action_space)
    env_reset_passive_checker(env, seed=0)
    for _ in range(3):
        env_step_passive_checker(env, env.action_space.sample())
    env.close()
    assert not [w for w in recwarn.list if "passive_env_checker" in str(w.filename)], \
        [str(w.message) for w in recwarn.list]


def test_unknown_problem_lists_valid_names():
    with pytest.raises(ChoiceError) as err:
        get_problem("cartpole")
    for name in EXPECTED_IDS:
        assert name in str(err.value)


def test_mujoco_inverted_pendulum_pays_one_a_step_alive_and_inverted_double_pendulum_a_shaped_reward():
    """What the authors' raw-reward exception of InvertedPendulum rests on (errata E22): InvertedPendulum-v5 pays +1 on
    every step the pole is up and 0 on the step that ends the episode, so it takes the exception;
    InvertedDoublePendulum-v5's alive bonus minus distance and velocity penalties varies from step to step."""
    env = make_env(get_problem("mujoco_inverted_pendulum"))
    env.reset(seed=0)
    rewards, terminated = [], False
    while not terminated:
        _, reward, terminated, truncated, _ = env.step(np.array([3.0]))       # push one way until the pole falls
        rewards.append(float(reward))
        assert not truncated
    env.close()
    assert len(rewards) > 1 and set(rewards[:-1]) == {1.0} and rewards[-1] == 0.0
    env = make_env(get_problem("mujoco_inverted_double_pendulum"))
    env.reset(seed=0)
    rewards = [float(env.step(np.array([0.0]))[1]) for _ in range(3)]
    env.close()
    assert len(set(rewards)) == 3 and all(9.0 < r < 10.0 for r in rewards)


def test_seeds_are_derived_distinct_and_stable():
    a, b = derive_seeds(0), derive_seeds(0)
    assert a == b
    assert len({a.train_env, a.eval_env, a.agent}) == 3
    assert derive_seeds(1) != a
    with pytest.raises(ValueError):
        derive_seeds(-1)


def test_reset_seed_reproduces_and_continues_stream():
    problem = get_problem("lunar_lander")
    e1, e2 = make_env(problem), make_env(problem)
    o1, _ = e1.reset(seed=5)
    o2, _ = e2.reset(seed=5)
    np.testing.assert_array_equal(o1, o2)
    n1, _ = e1.reset()
    n2, _ = e2.reset()
    np.testing.assert_array_equal(n1, n2)
    assert not np.array_equal(o1, n1)


def test_reward_normaliser_hand_computed():
    norm = RunningRewardNormaliser()
    assert norm(3.0) == 0.0                       # updated before normalising: the first reward maps to 0
    # after 3 and 5: mean 4, M2 = 2, var = max(2/2, 1e-2) = 1 -> (5 - 4) / 1
    assert norm(5.0) == pytest.approx(1.0)
    # after 3, 5, 10: mean 6, var = ((9 + 1 + 16) / 3) -> (10 - 6) / sqrt(26/3)
    assert norm(10.0) == pytest.approx(4.0 / np.sqrt(26.0 / 3.0))
    tiny = RunningRewardNormaliser()
    tiny(1.0)
    assert tiny(1.001) == pytest.approx((1.001 - 1.0005) / 0.1)  # var floored at 1e-2


def test_reward_processor_switches():
    assert TrainingRewardProcessor().is_identity
    assert TrainingRewardProcessor()(2.5, np.array([0.0, 0.0])) == 2.5
    shaped = TrainingRewardProcessor(mountain_car_shaping=True)
    assert shaped(1.0, np.array([-0.55, 0.0])) == pytest.approx(1.0 - 1.0)
    both = TrainingRewardProcessor(mountain_car_shaping=True, normalise=True)
    assert both(1.0, np.array([0.45, 0.0])) == 0.0


def test_one_list_of_algorithm_names_for_both_wings():
    """algorithms/names.py holds the ids; the runs' registry and the presets use exactly those."""
    from algorithms.agents import ALGORITHMS
    from algorithms.names import ALGORITHM_IDS
    from algorithms.presets import PRESETS

    assert tuple(ALGORITHMS) == ALGORITHM_IDS
    assert all(set(family) == set(ALGORITHM_IDS) for preset in PRESETS.values() for family in preset.values())


def test_lunar_lander_v3_keeps_the_papers_time_limit_and_runs_without_wind():
    """What Table II's LunarLander why states of today's env (errata E12): the time limit is gym's 1000 steps of the
    paper's v2; wind and turbulence, v3's one change to the dynamics (their reset), are off by default; v2 itself no
    longer builds, so the version cannot be tested by a run."""
    env = make_env(get_problem("lunar_lander"))
    assert env.spec.max_episode_steps == 1000
    assert env.unwrapped.continuous and not env.unwrapped.enable_wind
    env.close()
    with pytest.raises(gym.error.DeprecatedEnv):
        gym.make(get_problem("lunar_lander").paper_env_id)


def test_a_discrete_or_nested_space_is_refused_by_name_before_any_policy_is_built():
    """action_box and observation_size: a linear Gaussian policy needs a Box of actions and a flat Box of
    observations; anything else is a TypeError naming the space, not an error deep in the policy's shapes."""
    env = gym.make("CartPole-v1")                                        # discrete actions
    assert observation_size(env) == 4
    with pytest.raises(TypeError, match=r"its action space is Discrete\(2\), not a Box"):
        action_box(env)
    env.close()
    image = gym.make("CartPole-v1")
    image.observation_space = gym.spaces.Box(0.0, 1.0, (2, 3))         # not flat
    with pytest.raises(TypeError, match=r"its observation space is Box\(0\.0, 1\.0, \(2, 3\), float32\), not a flat"):
        observation_size(image)
    image.close()
    box = make_env(get_problem("mountain_car"))
    assert action_box(box).shape == (1,) and observation_size(box) == 2
    box.close()
