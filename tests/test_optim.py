"""optim.py: the paper's plain steps and the authors' Baselines-style Adam, against torch."""
import numpy as np
import pytest
import torch

from algorithms.optim import Adam, PlainStep, linear_decay, make_optimizer


def test_adam_matches_torch_when_eps_is_zero():
    rng = np.random.default_rng(0)
    grads = rng.standard_normal((25, 7))
    ours = rng.standard_normal(7)
    theirs = torch.tensor(ours.copy(), requires_grad=True)
    torch_adam = torch.optim.Adam([theirs], lr=1e-2, betas=(0.9, 0.999), eps=0.0)
    adam = Adam(7, eps=0.0)
    for g in grads:
        adam.step(ours, g, 1e-2)                       # ascent on g ...
        torch_adam.zero_grad()
        theirs.grad = torch.tensor(-g)                 # ... is descent on -g
        torch_adam.step()
    np.testing.assert_allclose(ours, theirs.detach().numpy(), rtol=0, atol=1e-12)


def test_adam_eps_is_added_to_sqrt_v_as_in_baselines():
    g = np.array([0.5, -2.0])
    params = np.zeros(2)
    Adam(2, eps=1e-5).step(params, g, 0.1)
    m, v = 0.1 * g, 0.001 * g * g
    expected = 0.1 * np.sqrt(1 - 0.999) / (1 - 0.9) * m / (np.sqrt(v) + 1e-5)
    np.testing.assert_allclose(params, expected, rtol=1e-14)


def test_make_optimizer_passes_eps_on():
    g, ours, default = np.array([1e-4, -3e-5]), np.zeros(2), np.zeros(2)
    make_optimizer("adam", 2, eps=1e-3).step(ours, g, 0.1)
    Adam(2, eps=1e-3).step(default, g, 0.1)
    np.testing.assert_array_equal(ours, default)
    assert make_optimizer("adam", 2, eps=1e-3).eps == 1e-3


def test_plain_step_and_schedule():
    params = np.ones(3)
    PlainStep(3).step(params, np.array([1.0, 2.0, 3.0]), 0.5)
    np.testing.assert_allclose(params, [1.5, 2.0, 2.5])
    assert linear_decay(0, 100) == 1.0 and linear_decay(25, 100) == 0.75 and linear_decay(150, 100) == 0.0
    with pytest.raises(ValueError, match="valid optimizers: sgd, adam"):
        make_optimizer("rmsprop", 3)
