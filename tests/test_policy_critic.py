"""Eq. 22 (policy), Fig. 2 and Eqs. 3-4 (critic): analytic gradients against torch autograd."""
import numpy as np
import pytest
import torch

from algorithms.critic import MLPCritic, td_error
from algorithms.policy import LinearGaussianPolicy, ObservationNormaliser, normc
from derivations import check_compatible_features_vs_autograd, check_critic_vs_autograd


def test_compatible_features_match_autograd():
    check = check_compatible_features_vs_autograd()
    assert check.passed, check.line()


def test_critic_forward_backward_match_autograd():
    check = check_critic_vs_autograd()
    assert check.passed, check.line()


def test_phi_detects_a_wrong_gradient(monkeypatch):
    """The oracle check itself can fail: with Phi off by the sigma^2 scaling, the derivation check reports it."""
    original = LinearGaussianPolicy.compatible_features
    monkeypatch.setattr(LinearGaussianPolicy, "compatible_features",
                        lambda self, z, a, mu=None: original(self, z, a, mu) * self.sigma**2)
    check = check_compatible_features_vs_autograd()
    assert not check.passed, check.line()


@pytest.mark.parametrize("sigma", [0.5, 1.7])
def test_phi_with_sigma_other_than_one_matches_autograd(sigma):
    rng = np.random.default_rng(5)
    policy = LinearGaussianPolicy(3, 2, sigma, rng, init_std=1.0)
    z, a = rng.standard_normal(3), rng.standard_normal(2)
    theta = torch.tensor(policy.theta, requires_grad=True)
    mean = theta[:6].reshape(2, 3) @ torch.tensor(z) + theta[6:]
    torch.distributions.Normal(mean, sigma).log_prob(torch.tensor(a)).sum().backward()
    np.testing.assert_allclose(policy.compatible_features(z, a), theta.grad.numpy(), rtol=1e-12, atol=1e-14)


def test_policy_layout_and_sampling_use_the_generator():
    rng = np.random.default_rng(1)
    policy = LinearGaussianPolicy(4, 2, 1.0, rng, init_std=0.01)
    np.testing.assert_allclose(np.linalg.norm(policy.W, axis=1), 0.01)
    assert np.all(policy.b == 0)
    policy.theta[:] = np.arange(10.0)                 # W and b are views into theta
    np.testing.assert_array_equal(policy.W, np.arange(8.0).reshape(2, 4))
    np.testing.assert_array_equal(policy.b, [8.0, 9.0])
    z = np.ones(4)
    draws1 = policy.sample(z, np.random.default_rng(7))
    draws2 = policy.sample(z, np.random.default_rng(7))
    np.testing.assert_array_equal(draws1, draws2)
    eps = np.random.default_rng(7).standard_normal(2)
    np.testing.assert_allclose(draws1, policy.mean(z) + eps)
    policy.sigma = 0.3                                # a = mu + sigma eps, sigma not 1
    np.testing.assert_allclose(policy.sample(z, np.random.default_rng(7)), policy.mean(z) + 0.3 * eps, rtol=1e-15)


def test_observation_normaliser_statistics():
    norm = ObservationNormaliser(2, clip=5.0)
    np.testing.assert_array_equal(norm(np.array([3.0, -2.0])), [3.0, -2.0])   # m = 0, sd = 1 initially
    data = np.random.default_rng(2).normal([1.0, -3.0], [2.0, 0.5], size=(5000, 2))
    norm.update(data[:2000])
    norm.update(data[2000:])
    count = 5000.01
    mean = data.sum(0) / count
    std = np.sqrt(((data**2).sum(0) + 0.01) / count - mean**2)
    np.testing.assert_allclose(norm.mean, mean)
    np.testing.assert_allclose(norm.std, std)
    assert np.all(norm(np.array([1e6, -1e6])) == [5.0, -5.0])              # clipped


def test_normc_rows():
    w = normc(np.random.default_rng(3), 5, 7, 0.3)
    np.testing.assert_allclose(np.linalg.norm(w, axis=1), 0.3)


def test_td_error_truncation_bootstraps_termination_does_not():
    assert td_error(1.0, 2.0, 3.0, 0.99, terminated=False) == pytest.approx(1.0 + 2.97 - 2.0)
    assert td_error(1.0, 2.0, 3.0, 0.99, terminated=True) == pytest.approx(-1.0)


def test_critic_sgd_step_reduces_td_error():
    """Eq. 4 is a semi-gradient step on 0.5 (y - V(s))^2: a small step moves V(s) towards y."""
    rng = np.random.default_rng(4)
    critic = MLPCritic(3, rng)
    z_pair = rng.standard_normal((2, 3))
    v_s, v_next = critic.values_and_grad(z_pair)
    target = 1.0 + 0.99 * v_next
    critic.params += 1e-3 * (target - v_s) * critic.grad
    assert abs(target - critic.values(z_pair[:1])[0]) < abs(target - v_s)
