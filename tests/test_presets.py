"""Table I (paper preset) and the authors' code (authors preset) as data, resolved for every run."""
import math

import pytest

from algorithms.agents import ALGORITHMS
from algorithms.presets import PRESETS, preset_values
from algorithms.problems import PROBLEMS
from runs.experiment import RunSpec, resolve_config


@pytest.mark.parametrize("family", ["gym", "bullet"])
def test_paper_preset_is_table_i(family):
    paper = PRESETS["paper"][family]
    assert (paper["rac"]["alpha"], paper["rac"]["beta"], paper["rac"]["gamma"]) == (3e-4, 3e-5, 0.99)
    assert (paper["pdrac"]["alpha"], paper["pdrac"]["beta"], paper["pdrac"]["rho"], paper["pdrac"]["K"]) == \
        (3e-4, 3e-5, 0.95, 5)
    assert (paper["ars"]["step_size"], paper["ars"]["noise"], paper["ars"]["gamma"]) == (0.025, 0.1, 0.99)
    assert (paper["ppo_linear"]["alpha"], paper["ppo_linear"]["beta"]) == (3e-4, 3e-4)
    for algo in ("rac", "pdrac", "ppo_linear"):
        assert paper[algo]["sigma"] == 1.0


def test_paper_preset_runs_the_equations():
    pdrac = resolve_config(RunSpec(problem="lunar_lander", algo="pdrac"))
    assert (pdrac.optimizer, pdrac.actor_rule, pdrac.lr_schedule, pdrac.terminal_mask) == \
        ("sgd", "periodic", "constant", True)
    assert not pdrac.reward_normalisation and not pdrac.mountain_car_shaping
    assert not resolve_config(RunSpec(problem="mountain_car", algo="rac")).mountain_car_shaping


@pytest.mark.parametrize("problem, algo, expected", [
    ("lunar_lander", "rac", {"alpha": 2e-4, "beta": 2e-5}),
    ("inverted_double_pendulum", "rac", {"alpha": 5e-5, "beta": 5e-6}),
    ("bipedal_walker", "pdrac", {"alpha": 4e-4, "beta": 4e-5, "K": 3, "rho": 0.95, "critic_loss_scale": 2.0}),
    ("inverted_pendulum_swingup", "pdrac", {"alpha": 3e-4, "beta": 3e-5, "K": 5, "reward_normalisation": True}),
    ("mountain_car", "ars", {"step_size": 0.03, "noise": 0.03, "n_directions": 60, "top_directions": 20,
                             "reward_std_over": "all", "mountain_car_shaping": None}),
    ("inverted_pendulum", "ars", {"step_size": 0.005, "reward_normalisation": False}),
    ("lunar_lander", "ppo_linear", {"alpha": 1e-4, "beta": 1e-4, "clip": 0.2, "clip_schedule": "linear",
                                    "horizon": 2048, "epochs": 10, "minibatch_size": 64, "gae_lambda": 0.95,
                                    "vf_coef": 1.0}),
    ("inverted_pendulum", "ppo_linear", {"alpha": 1e-5, "reward_normalisation": False}),
    ("mountain_car", "pdrac", {"mountain_car_shaping": True, "reward_normalisation": True}),
])
def test_authors_preset_matches_the_reference_implementation(problem, algo, expected):
    config = resolve_config(RunSpec(problem=problem, algo=algo, preset="authors"))
    for name, value in expected.items():
        if value is None:
            assert not hasattr(config, name)           # e.g. ARS has no MountainCar shaping at all
        else:
            assert getattr(config, name) == value, name


def test_authors_stepwise_switches():
    for algo in ("rac", "pdrac"):
        config = resolve_config(RunSpec(problem="lunar_lander", algo=algo, preset="authors"))
        assert (config.optimizer, config.lr_schedule, config.terminal_mask) == ("adam", "linear", False)
        assert config.sigma == pytest.approx(math.exp(0.05))
    pdrac = resolve_config(RunSpec(problem="lunar_lander", algo="pdrac", preset="authors"))
    assert (pdrac.actor_rule, pdrac.window_off_by_one) == ("windowed", True)


@pytest.mark.parametrize("preset", list(PRESETS))
def test_every_preset_resolves_for_every_problem_and_algorithm(preset):
    for problem in PROBLEMS:
        for algo, (config_cls, _) in ALGORITHMS.items():
            values = preset_values(preset, problem, algo)
            assert isinstance(resolve_config(RunSpec(problem=problem, algo=algo, preset=preset)), config_cls)
            assert values                                   # every algorithm is in every preset


def test_overrides_win_over_the_preset():
    spec = RunSpec(problem="inverted_pendulum", algo="pdrac", preset="authors",
                   overrides={"terminal_mask": True, "K": 2})
    config = resolve_config(spec)
    assert config.terminal_mask and config.K == 2 and config.optimizer == "adam"


def _agent(problem: str, algo: str, preset: str, budget: int):
    import numpy as np

    from algorithms.problems import derive_seeds, get_problem, make_env

    seeds = derive_seeds(1)
    config = resolve_config(RunSpec(problem=problem, algo=algo, preset=preset, steps=budget))
    return ALGORITHMS[algo][1](make_env(get_problem(problem)), config, np.random.default_rng(seeds.agent),
                               seeds.train_env, budget)


@pytest.mark.parametrize("algo", ["rac", "pdrac", "ppo_linear"])
def test_a_short_authors_run_is_the_first_part_of_a_long_one(algo):
    """The authors' schedules decay over 5M samples whatever the run's budget, so an N-sample
    run equals the first N samples of a 2N-sample run (with the run's own budget as horizon it would not)."""
    import numpy as np

    short, long = _agent("inverted_pendulum", algo, "authors", 4096), _agent("inverted_pendulum", algo, "authors", 8192)
    assert short.config.schedule_horizon == 5_000_000
    short.train(4096)
    long.train(4096)
    for key, value in short.parameters().items():
        np.testing.assert_array_equal(value, long.parameters()[key], err_msg=key)
    assert short.lr_multiplier() == 1.0 - 4096 / 5_000_000


def test_schedule_horizon_none_decays_over_the_runs_own_budget():
    agent = _agent("inverted_pendulum", "rac", "authors", 1000)
    agent.config = agent.config.__class__(**{**agent.config.__dict__, "schedule_horizon": None})
    agent.samples = 250
    assert agent.lr_multiplier() == 0.75
    agent.samples = 2000
    assert agent.lr_multiplier() == 0.0                  # past the horizon it stays at 0, as max(1 - t/T, 0)
