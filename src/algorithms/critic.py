"""Fig. 2 and Eqs. 3-4: the neural state-value critic and its TD(0) error.

V(z) = w3 . h2 + b3,  h2 = tanh(W2^T h1 + b2),  h1 = tanh(W1^T z + b1)   (64-64 tanh, Fig. 2)

All parameters live in one flat float64 vector ``params`` (W1 (obs, 64), b1, W2 (64, 64), b2,
w3 (64,), b3 (1,)); the layer matrices are views into it, so an optimiser updates one array.
Forward and backward passes are hand-written numpy (a test checks them against torch autograd):
at one sample per call and this size, a torch critic's per-call overhead costs more than the arithmetic.

TD(0) error (Eq. 3), with the time limit handled explicitly:
    delta = r + gamma * (1 - terminated) * V(s') - V(s)
A true termination has no future; a truncation at the time limit does, so it bootstraps.
Eq. 4's update v <- v + alpha * delta * dV(s)/dv is the semi-gradient of 0.5 * (y - V(s))^2 with
the target y = r + gamma * (1 - terminated) * V(s') held fixed.
"""
from __future__ import annotations

import numpy as np

from algorithms.policy import normc


def param_shapes(obs_dim: int, hidden: tuple[int, int]) -> list[tuple[int, ...]]:
    """The layout of the flat ``params``, in order: W1 (obs, h1), b1 (h1,), W2 (h1, h2), b2 (h2,), w3 (h2,), b3 (1,).

    Its one definition: MLPCritic's views and the compiled arena's sizes follow it; the compiled kernels take the
    same offsets from the dimensions (kernels._critic_offsets, held to this by tests/test_compiled.py)."""
    h1, h2 = hidden
    return [(obs_dim, h1), (h1,), (h1, h2), (h2,), (h2,), (1,)]


def param_count(obs_dim: int, hidden: tuple[int, int]) -> int:
    """len(params) of a critic of these dimensions."""
    return sum(int(np.prod(shape)) for shape in param_shapes(obs_dim, hidden))


class MLPCritic:
    """64-64 tanh value network with a hand-written backward pass (Fig. 2)."""

    def __init__(self, obs_dim: int, rng: np.random.Generator, hidden: tuple[int, int] = (64, 64),
                 output_init_std: float = 0.1) -> None:
        h1, h2 = hidden
        self._shapes = param_shapes(obs_dim, hidden)
        self.params = np.zeros(param_count(obs_dim, hidden))
        self.grad = np.zeros_like(self.params)
        self._bind_views()
        # Baselines' normc initialisation (paper/authors_code.md §1.2), biases at 0.
        self.W1[...] = normc(rng, h1, obs_dim, 1.0).T
        self.W2[...] = normc(rng, h2, h1, 1.0).T
        self.w3[...] = normc(rng, 1, h2, output_init_std)[0]

    _VIEWS = ("W1", "b1", "W2", "b2", "w3", "b3", "_gW1", "_gb1", "_gW2", "_gb2", "_gw3", "_gb3")

    def _bind_views(self) -> None:
        """The layer matrices (and their gradients) are views into the flat params (and grad); checkpoints.py
        skips every name in ``_VIEWS``."""
        sizes = [int(np.prod(s)) for s in self._shapes]
        offsets = np.cumsum([0] + sizes)            # one more than the layers: the end offset, never zipped
        self.W1, self.b1, self.W2, self.b2, self.w3, self.b3 = (
            self.params[o:o + n].reshape(s) for o, n, s in zip(offsets, sizes, self._shapes, strict=False))
        (self._gW1, self._gb1, self._gW2, self._gb2, self._gw3, self._gb3) = (
            self.grad[o:o + n].reshape(s) for o, n, s in zip(offsets, sizes, self._shapes, strict=False))

    def state(self) -> dict[str, np.ndarray]:
        """{"params": the flat parameters, "grad": dV/d params of the last step}: the arrays themselves, (P,)."""
        return {"params": self.params, "grad": self.grad}

    def load_state(self, state: dict[str, np.ndarray]) -> None:
        """Copy ``state`` (the keys of ``state()``) in; the layer views stay bound."""
        self.params[...], self.grad[...] = state["params"], state["grad"]

    def values(self, z: np.ndarray) -> np.ndarray:
        """V for a batch of normalised states: (n, obs_dim) -> (n,)."""
        return self.forward(z)[0]

    def values_and_grad(self, z_pair: np.ndarray) -> tuple[float, float]:
        """V(s), V(s') for z_pair = [z(s), z(s')], shape (2, obs_dim) -> two floats; ``self.grad`` <- dV(s)/d params.

        The per-step call of RAC and PD-RAC on the reference path: Fig. 2's forward pass for both rows, the
        backward pass for row 0 (the compiled learner fuses the same steps, compiled.py).
        """
        h1 = np.tanh(z_pair @ self.W1 + self.b1)                 # (2, 64)
        h2 = np.tanh(h1 @ self.W2 + self.b2)                     # (2, 64)
        v = h2 @ self.w3 + self.b3[0]                            # V = h2 . w3 + b3
        d2 = self.w3 * (1.0 - h2[0] * h2[0])                     # dV/db2 = w3 (1 - h2^2)
        d1 = (self.W2 @ d2) * (1.0 - h1[0] * h1[0])              # dV/db1 = (W2 d2) (1 - h1^2)
        self._gW1[...] = z_pair[0][:, None] * d1[None, :]        # dV/dW1 = z d1^T
        self._gb1[...] = d1
        self._gW2[...] = h1[0][:, None] * d2[None, :]            # dV/dW2 = h1 d2^T
        self._gb2[...] = d2
        self._gw3[...] = h2[0]                                   # dV/dw3 = h2
        self._gb3[0] = 1.0
        return float(v[0]), float(v[1])

    def forward(self, z: np.ndarray) -> tuple[np.ndarray, tuple]:
        """V for a batch (n, obs_dim) -> (n,), and the activations ``backward`` needs."""
        h1 = np.tanh(z @ self.W1 + self.b1)
        h2 = np.tanh(h1 @ self.W2 + self.b2)
        return h2 @ self.w3 + self.b3[0], (z, h1, h2)

    def backward(self, cache: tuple, dv: np.ndarray) -> np.ndarray:
        """``self.grad`` <- sum_n dv_n dV(z_n)/d params, for the batch of ``forward``; shapes (n,) -> (P,)."""
        z, h1, h2 = cache
        self._gw3[...] = dv @ h2
        self._gb3[0] = dv.sum()
        d2 = (dv[:, None] * self.w3[None, :]) * (1.0 - h2 * h2)
        self._gW2[...] = h1.T @ d2
        self._gb2[...] = d2.sum(axis=0)
        d1 = (d2 @ self.W2.T) * (1.0 - h1 * h1)
        self._gW1[...] = z.T @ d1
        self._gb1[...] = d1.sum(axis=0)
        return self.grad


def td_error(reward: float, v_s: float, v_next: float, gamma: float, terminated: bool) -> float:
    """Eq. 3 with the termination mask: r + gamma * (1 - terminated) * V(s') - V(s)."""
    return reward + (0.0 if terminated else gamma * v_next) - v_s
