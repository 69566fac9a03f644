"""runs/profiles.py (Sec. V-C's run budgets): every profile's fields are consistent and usable as a RunSpec, the
claims profile runs the paper's per-run protocol (5M samples, a test every 10,000; the campaign's seeds, not the
paper's 30), the campaign's profile exists, and the projected core-hours by hand."""
import dataclasses
import re
from types import SimpleNamespace

import pytest

from algorithms.names import ALGORITHM_IDS, PROBLEM_NAMES
from algorithms.presets import PRESETS
from runs.experiment import RunSpec
from runs.profiles import CAMPAIGN_PROFILE, PROFILES, TRAINING_SAMPLES_PER_SECOND, Profile, projected_core_hours

EXPECTED = {
    "smoke": (2_000, 1_000, 1, 5, (0,)),
    "quick": (150_000, 10_000, 5, 100, (0, 1, 2)),
    "medium": (170_000, 10_000, 5, 100, (0, 1, 2, 3, 4)),
    "paper": (5_000_000, 10_000, 5, 100, tuple(range(30))),
    "claims": (5_000_000, 10_000, 5, 100, tuple(range(10))),
    "control": (170_000, 10_000, 5, 100, tuple(range(10))),
}
"""Profile -> (steps, eval_every, eval_episodes, best_retest_episodes, seeds), as their descriptions, the README and
the scripts that use them state them."""
TESTS_PER_RUN = {"smoke": 3, "quick": 16, "medium": 18, "paper": 501, "claims": 501, "control": 18}
"""Deterministic tests per run: one at 0 and one every eval_every samples up to the budget."""


def test_the_profiles_are_the_documented_ones():
    assert list(PROFILES) == list(EXPECTED)
    for name, (steps, eval_every, eval_episodes, retest, seeds) in EXPECTED.items():
        profile = PROFILES[name]
        assert profile.name == name
        assert (profile.steps, profile.eval_every, profile.eval_episodes, profile.best_retest_episodes,
                profile.seeds) == (steps, eval_every, eval_episodes, retest, seeds), name


@pytest.mark.parametrize("name", list(PROFILES))
def test_every_profiles_budget_is_positive_and_its_tests_fit_in_it(name):
    profile = PROFILES[name]
    assert profile.steps >= 1 and profile.eval_episodes >= 1 and profile.best_retest_episodes >= 0
    assert 1 <= profile.eval_every <= profile.steps and profile.steps % profile.eval_every == 0
    assert profile.steps // profile.eval_every + 1 == TESTS_PER_RUN[name]
    assert all(isinstance(x, int) and not isinstance(x, bool) for x in
               (profile.steps, profile.eval_every, profile.eval_episodes, profile.best_retest_episodes))


@pytest.mark.parametrize("name", list(PROFILES))
def test_every_profiles_seeds_algorithms_and_presets_are_valid(name):
    profile = PROFILES[name]
    assert profile.seeds and list(profile.seeds) == sorted(set(profile.seeds)) and min(profile.seeds) >= 0
    assert all(isinstance(seed, int) for seed in profile.seeds)
    assert profile.algorithms and set(profile.algorithms) <= set(ALGORITHM_IDS)
    assert len(set(profile.algorithms)) == len(profile.algorithms)
    assert profile.presets and set(profile.presets) <= set(PRESETS)
    assert profile.description.strip() and "\n" not in profile.description


@pytest.mark.parametrize("name", list(PROFILES))
def test_every_profile_makes_valid_run_specs(name):
    """A run of the profile's budget passes RunSpec's checks for each of its algorithms, presets and seeds."""
    profile = PROFILES[name]
    for algo in profile.algorithms:
        for preset in profile.presets:
            for seed in (profile.seeds[0], profile.seeds[-1]):
                spec = RunSpec(problem="inverted_pendulum", algo=algo, preset=preset, seed=seed, steps=profile.steps,
                               eval_every=profile.eval_every, eval_episodes=profile.eval_episodes,
                               best_retest_episodes=profile.best_retest_episodes, profile=profile.name)
                assert spec.profile == name


def test_the_descriptions_state_the_budgets():
    """Where a description states samples ("2k samples", "5M samples"), a test ("a 5-episode test every 10k") or
    seeds ("seed 0", "seeds 0-29"), the numbers are the profile's."""
    scale = {"k": 1_000, "M": 1_000_000}
    stated = 0
    for profile in PROFILES.values():
        for number, unit in re.findall(r"(\d+)([kM]) samples", profile.description):
            assert int(number) * scale[unit] == profile.steps, profile.name
            stated += 1
        for episodes, number, unit in re.findall(r"a (\d+)-episode test every (\d+)([kM])", profile.description):
            assert (int(episodes), int(number) * scale[unit]) == (profile.eval_episodes, profile.eval_every)
            stated += 1
        for first, last in re.findall(r"seeds? (\d+)(?:-(\d+))?", profile.description):
            assert tuple(range(int(first), int(last or first) + 1)) == profile.seeds, profile.name
            stated += 1
    assert stated >= 13                    # 4 budgets and 4 tests stated, seeds in all but the claims profile's


def test_the_claims_profile_is_the_papers_protocol():
    """Sec. V-C: 5,000,000 samples, a 5-episode test every 10,000 (501 tests), both presets, every algorithm."""
    claims = PROFILES["claims"]
    assert (claims.steps, claims.eval_every, claims.eval_episodes) == (5_000_000, 10_000, 5)
    assert claims.algorithms == ALGORITHM_IDS and claims.presets == ("paper", "authors") and claims.reported
    paper = PROFILES["paper"]
    assert dataclasses.replace(paper, name="claims", seeds=claims.seeds, description=claims.description) == claims


def test_the_campaigns_profile_is_a_reported_profile_of_the_papers_budget():
    assert CAMPAIGN_PROFILE == "claims" and CAMPAIGN_PROFILE in PROFILES
    campaign = PROFILES[CAMPAIGN_PROFILE]
    assert campaign.reported and campaign.steps == 5_000_000


def test_only_the_control_profile_stays_out_of_the_reported_tables():
    assert [name for name, p in PROFILES.items() if not p.reported] == ["control"]
    control, medium = PROFILES["control"], PROFILES["medium"]
    assert (control.steps, control.eval_every, control.eval_episodes) == \
        (medium.steps, medium.eval_every, medium.eval_episodes)            # "the medium budget"
    assert (control.algorithms, control.presets) == (("pdrac", "rac"), ("authors",))


def test_a_profile_is_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        PROFILES["smoke"].steps = 1
    assert Profile("x", 1, 1, 1, 0, (0,), ("rac",), ("paper",), "one sample").reported


def test_an_unknown_profile_name_is_a_key_error_naming_it():
    """The module's only lookup is the PROFILES dict (the command lines offer its names as argparse choices)."""
    with pytest.raises(KeyError, match="'huge'"):
        PROFILES["huge"]


# ----------------------------------------------------------------------------- projected cost
def test_there_is_a_training_rate_for_every_problem_and_algorithm():
    assert set(TRAINING_SAMPLES_PER_SECOND) == set(PROBLEM_NAMES)
    for problem, rates in TRAINING_SAMPLES_PER_SECOND.items():
        assert set(rates) == set(ALGORITHM_IDS), problem
        assert all(isinstance(rate, int) and rate > 0 for rate in rates.values()), problem


def test_projected_core_hours_by_hand():
    """143,000 samples at 14,300/s (InvertedPendulum, PD-RAC) = 10 s; 162,000 at 1,620/s (BipedalWalker, RAC) = 100 s;
    5M at 113,030/s (MountainCar, ARS) = 44.236 s: (10 + 100 + 44.236) / 3600 = 0.042843 core-hours."""
    specs = [RunSpec(problem="inverted_pendulum", algo="pdrac", steps=143_000),
             RunSpec(problem="bipedal_walker", algo="rac", steps=162_000),
             RunSpec(problem="mountain_car", algo="ars", steps=5_000_000)]
    assert projected_core_hours(specs) == pytest.approx((10 + 100 + 5_000_000 / 113_030) / 3600, rel=1e-12)
    assert projected_core_hours(specs) == pytest.approx(0.042843, rel=1e-4)
    assert projected_core_hours(specs[:1]) == pytest.approx(10 / 3600, rel=1e-12)


def test_a_claims_cell_of_10_seeds_by_hand():
    """10 runs of 5M samples of PD-RAC on LunarLander at 14,460/s: 5e7 / 14,460 / 3600 = 0.96051 core-hours."""
    claims = PROFILES["claims"]
    specs = [RunSpec(problem="lunar_lander", algo="pdrac", seed=s, steps=claims.steps) for s in claims.seeds]
    assert projected_core_hours(specs) == pytest.approx(50_000_000 / 14_460 / 3600, rel=1e-12)
    assert projected_core_hours(specs) == pytest.approx(0.96051, rel=1e-4)


def test_projected_core_hours_at_given_rates_falls_back_to_5000_per_second():
    """Given rates replace the table; a problem or algorithm they lack is costed at 5,000 samples/s."""
    rates = {"inverted_pendulum": {"rac": 1_000}}
    assert projected_core_hours([RunSpec(problem="inverted_pendulum", algo="rac", steps=36_000)], rates) == \
        pytest.approx(0.01, rel=1e-12)                                   # 36 s
    assert projected_core_hours([RunSpec(problem="inverted_pendulum", algo="pdrac", steps=36_000)], rates) == \
        pytest.approx(0.002, rel=1e-12)                                  # 7.2 s
    assert projected_core_hours([RunSpec(problem="lunar_lander", algo="rac", steps=36_000)], rates) == \
        pytest.approx(0.002, rel=1e-12)
    unknown = SimpleNamespace(problem="some_env", algo="rac", steps=18_000_000)
    assert projected_core_hours([unknown]) == pytest.approx(1.0, rel=1e-12)
    assert projected_core_hours([RunSpec(problem="inverted_pendulum", algo="rac", steps=36_000)], {}) == \
        pytest.approx(0.002, rel=1e-12)


def test_projected_core_hours_of_no_runs_is_zero_and_a_generator_is_read_once():
    assert projected_core_hours([]) == 0.0
    specs = (RunSpec(problem="inverted_pendulum", algo="rac", seed=s, steps=155_200) for s in range(3))
    assert projected_core_hours(specs) == pytest.approx(3 * 10 / 3600, rel=1e-12)       # 155,200 at 15,520/s


def test_a_budget_of_fewer_than_100_test_episodes_says_what_its_final_performance_averages():
    """control: a test at 0 and every 10k up to 170k, 5 episodes each = 90 (not the paper's last 100)."""
    assert PROFILES["control"].test_episodes == 90 and PROFILES["claims"].test_episodes == 2505
    assert PROFILES["claims"].final_performance_text == "final performance = mean of the last 100 test episodes"
    assert PROFILES["control"].final_performance_text.startswith("final performance = mean of all 90 test episodes, "
                                                                  "the untrained policy's at 0 samples included")
    odd = dataclasses.replace(PROFILES["smoke"], steps=2_500, eval_every=1_000, eval_episodes=1)
    assert odd.test_episodes == 4                                   # 0, 1k, 2k and the end at 2.5k (experiment.run)
