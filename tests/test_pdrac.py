"""src/algorithms/pdrac.py (Sec. III): the PD-RAC actor rule (Eqs. 15-19, Algorithm 1), the authors' windowed rule and
PD-RAC's config (Table I). The derivation checks (Eqs. 8-19, rho = 1 => RAC) are in test_derivations.py."""
import numpy as np
import pytest

from algorithms.optim import PlainStep
from algorithms.pdrac import (
    PDRACConfig,
    PeriodicPrimalDualRule,
    WindowedMeanRule,
    closed_form_update,
    dual_mu,
    exponential_weights,
)
from algorithms.rac import RACConfig


def test_exponential_weights_and_mu_hand_computed():
    np.testing.assert_allclose(exponential_weights(3, 0.5), [0.25, 0.5, 1.0])
    assert dual_mu(2, 0.5, 0.1) == pytest.approx(1.75 / (2 * 0.1 * 3))


def test_closed_form_hand_computed():
    # theta0 = 0, g = [1, 2], rho = 0.5, beta = 0.1: 0.1 * (2 / 1.5) * (0.5 * 1 + 2) = 1/3
    assert closed_form_update(np.zeros(1), np.array([[1.0], [2.0]]), 0.5, 0.1)[0] == pytest.approx(1.0 / 3.0)


def test_periodic_rule_hand_computed():
    theta = np.zeros(1)
    rule = PeriodicPrimalDualRule(rho=0.5, K=2, theta=theta)
    rule.step(theta, np.array([1.0]), beta=0.1)
    assert theta[0] == pytest.approx(0.1)                 # Eq. 19 inside the period
    rule.step(theta, np.array([2.0]), beta=0.1)
    assert theta[0] == pytest.approx(1.0 / 3.0)           # Eq. 18 at k = K (step-wise would give 0.3)
    assert rule.k == 0 and np.all(rule.anchor == theta)   # re-anchored


def test_episode_end_re_anchors_mid_period():
    """Algorithm 1 line 19: a partial period keeps its step-wise result and a new period starts."""
    theta = np.zeros(1)
    rule = PeriodicPrimalDualRule(rho=0.5, K=2, theta=theta)
    rule.step(theta, np.array([1.0]), beta=0.1)
    rule.end_episode(theta, beta=0.1)
    assert theta[0] == pytest.approx(0.1) and rule.k == 0 and rule.anchor[0] == pytest.approx(0.1)
    rule.step(theta, np.array([0.0]), beta=0.1)
    rule.step(theta, np.array([3.0]), beta=0.1)
    assert theta[0] == pytest.approx(0.1 + 0.1 * (2 / 1.5) * 3.0)   # 0.5, not the step-wise 0.4


@pytest.mark.parametrize("kwargs, message", [
    ({"rho": 0.0}, "rho must lie in (0, 1]"), ({"rho": 1.5}, "rho must lie in (0, 1]"),
    ({"rho": -0.1}, "rho must lie in (0, 1]"), ({"K": 0}, "K must be an integer >= 1"),
    ({"K": 2.5}, "K must be an integer >= 1"), ({"alpha": 0.0}, "alpha must be > 0"),
    ({"beta": -1e-5}, "beta must be > 0"), ({"gamma": 1.5}, "gamma must lie in [0, 1]"),
    ({"sigma": 0.0}, "sigma must be > 0"),
])
def test_bad_hyper_parameters_are_rejected_with_the_valid_range(kwargs, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")
                       .replace("[", r"\[").replace("]", r"\]")):
        PDRACConfig(**kwargs)


def test_table1_defaults():
    assert (RACConfig().alpha, RACConfig().beta, RACConfig().gamma, RACConfig().sigma) == (3e-4, 3e-5, 0.99, 1.0)
    assert (PDRACConfig().rho, PDRACConfig().K) == (0.95, 5)


@pytest.mark.parametrize("off_by_one, expected", [
    # steps at t = 2 and t = 4 (t % K == 0): windows (0, 1) [step 2's gradient dropped], (3, 4);
    # the episode-end flush takes step 5: 10/3, then + 80/3 = 30, then + 32
    (True, [0.0, 0.0, 0.0, 10 / 3, 10 / 3, 30.0, 62.0]),
    # windows (0, 1), (2, 3), (4, 5): nothing dropped, nothing left to flush
    (False, [0.0, 0.0, 10 / 3, 10 / 3, 10 / 3 + 40 / 3, 10 / 3 + 40 / 3, 70.0]),
])
def test_authors_windowed_rule_hand_computed(off_by_one, expected):
    """rho = 0.5, K = 2, plain steps with beta = 1; gradients 1, 2, 4, 8, 16, 32, then the episode ends."""
    theta = np.zeros(1)
    rule = WindowedMeanRule(rho=0.5, K=2, theta=theta, optimizer=PlainStep(1), off_by_one=off_by_one)
    seen = [theta[0]]
    for g in (1.0, 2.0, 4.0, 8.0, 16.0, 32.0):
        rule.step(theta, np.array([g]), beta=1.0)
        seen.append(theta[0])
    rule.end_episode(theta, beta=1.0)
    seen[-1] = theta[0]
    np.testing.assert_allclose(seen, expected)


def test_windowed_rule_skips_the_empty_flush_of_a_one_step_episode():
    theta = np.zeros(1)
    rule = WindowedMeanRule(rho=0.95, K=3, theta=theta, optimizer=PlainStep(1), off_by_one=True)
    rule.step(theta, np.array([1.0]), beta=1.0)
    rule.end_episode(theta, beta=1.0)               # the authors' code divides 0/0 here
    assert theta[0] == 0.0 and np.isfinite(theta[0])


def test_periodic_rule_needs_plain_steps():
    with pytest.raises(ValueError, match="needs optimizer='sgd'"):
        PDRACConfig(optimizer="adam")
    PDRACConfig(optimizer="adam", actor_rule="windowed")
