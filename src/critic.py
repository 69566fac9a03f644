"""Fig. 2 and Eqs. 3-4: the neural state-value critic and its TD(0) error.

V(z) = w3 . h2 + b3,  h2 = tanh(W2^T h1 + b2),  h1 = tanh(W1^T z + b1)   (64-64 tanh, Fig. 2)

All parameters live in one flat float64 vector ``params`` (W1 (obs, 64), b1, W2 (64, 64), b2,
w3 (64,), b3 (1,)); the layer matrices are views into it, so an optimiser updates one array.
Forward and backward passes are hand-written numpy (a test checks them against torch autograd):
a per-step torch critic costs ~13x more than this on a 2-core machine.

TD(0) error (Eq. 3), with the time limit handled explicitly:
    delta = r + gamma * (1 - terminated) * V(s') - V(s)
A true termination has no future; a truncation at the time limit does, so it bootstraps.
Eq. 4's update v <- v + alpha * delta * dV(s)/dv is the semi-gradient of 0.5 * (y - V(s))^2 with
the target y = r + gamma * (1 - terminated) * V(s') held fixed.
"""
from __future__ import annotations

import numpy as np

from policy import normc


class MLPCritic:
    """64-64 tanh value network with a hand-written backward pass (Fig. 2)."""

    def __init__(self, obs_dim: int, rng: np.random.Generator, hidden: tuple[int, int] = (64, 64),
                 output_init_std: float = 0.1) -> None:
        h1, h2 = hidden
        self._shapes = [(obs_dim, h1), (h1,), (h1, h2), (h2,), (h2,), (1,)]
        self.params = np.zeros(sum(int(np.prod(s)) for s in self._shapes))
        self.grad = np.zeros_like(self.params)
        self._bind_views()
        # Baselines' normc initialisation (paper/authors_code.md §1.2), biases at 0.
        self.W1[...] = normc(rng, h1, obs_dim, 1.0).T
        self.W2[...] = normc(rng, h2, h1, 1.0).T
        self.w3[...] = normc(rng, 1, h2, output_init_std)[0]

    _VIEWS = ("W1", "b1", "W2", "b2", "w3", "b3", "_gW1", "_gb1", "_gW2", "_gb2", "_gw3", "_gb3",
              "_h1", "_h2", "_v", "_t1", "_u1", "_t2", "_h1_0", "_h1_0_col", "_h2_0", "_gb1_row", "_gb2_row")

    def _bind_views(self) -> None:
        """The layer matrices (and their gradients) are views into the flat params (and grad).

        Also allocates the work buffers of ``values_and_grad``, so that the per-step call allocates
        nothing; they are scratch, not state (checkpoints.py skips every name in ``_VIEWS``).
        """
        sizes = [int(np.prod(s)) for s in self._shapes]
        offsets = np.cumsum([0] + sizes)
        self.W1, self.b1, self.W2, self.b2, self.w3, self.b3 = (
            self.params[o:o + n].reshape(s) for o, n, s in zip(offsets, sizes, self._shapes))
        (self._gW1, self._gb1, self._gW2, self._gb2, self._gw3, self._gb3) = (
            self.grad[o:o + n].reshape(s) for o, n, s in zip(offsets, sizes, self._shapes))
        h1, h2 = self._shapes[1][0], self._shapes[3][0]
        self._h1, self._h2, self._v = np.empty((2, h1)), np.empty((2, h2)), np.empty(2)
        self._t1, self._u1, self._t2 = np.empty(h1), np.empty(h1), np.empty(h2)
        self._h1_0, self._h1_0_col, self._h2_0 = self._h1[0], self._h1[0][:, None], self._h2[0]
        self._gb1_row, self._gb2_row = self._gb1[None, :], self._gb2[None, :]

    def values(self, z: np.ndarray) -> np.ndarray:
        """V for a batch of normalised states: (n, obs_dim) -> (n,)."""
        return self.forward(z)[0]

    def values_and_grad(self, z_pair: np.ndarray) -> tuple[float, float]:
        """V(s), V(s') for z_pair = [z(s), z(s')], shape (2, obs_dim) -> two floats.

        One batched forward pass; as a side effect ``self.grad`` holds dV(s)/d params (row 0 only).
        The per-step hot path of RAC and PD-RAC: every operation writes into a preallocated
        buffer (the same floating-point operations, in the same order, as ``forward``/``backward``).
        """
        h1, h2, v, t1, u1, t2 = self._h1, self._h2, self._v, self._t1, self._u1, self._t2
        np.matmul(z_pair, self.W1, out=h1)          # h1 = tanh(z W1 + b1)
        h1 += self.b1
        np.tanh(h1, out=h1)
        np.matmul(h1, self.W2, out=h2)              # h2 = tanh(h1 W2 + b2)
        h2 += self.b2
        np.tanh(h2, out=h2)
        np.matmul(h2, self.w3, out=v)               # V = h2 . w3 + b3
        v += self.b3[0]
        # Backward pass for V(s) = row 0.
        self._gw3[...] = self._h2_0                 # dV/dw3 = h2
        self._gb3[0] = 1.0
        np.multiply(self._h2_0, self._h2_0, out=t2)  # d2 = w3 (1 - h2^2) = dV/db2
        np.subtract(1.0, t2, out=t2)
        np.multiply(self.w3, t2, out=self._gb2)
        np.multiply(self._h1_0_col, self._gb2_row, out=self._gW2)   # dV/dW2 = h1 d2^T
        np.matmul(self.W2, self._gb2, out=t1)       # d1 = (W2 d2) (1 - h1^2) = dV/db1
        np.multiply(self._h1_0, self._h1_0, out=u1)
        np.subtract(1.0, u1, out=u1)
        np.multiply(t1, u1, out=self._gb1)
        np.multiply(z_pair[0][:, None], self._gb1_row, out=self._gW1)  # dV/dW1 = z d1^T
        v_s, v_next = v.tolist()
        return v_s, v_next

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
        np.matmul(h1.T, d2, out=self._gW2)
        self._gb2[...] = d2.sum(axis=0)
        d1 = (d2 @ self.W2.T) * (1.0 - h1 * h1)
        np.matmul(z.T, d1, out=self._gW1)
        self._gb1[...] = d1.sum(axis=0)
        return self.grad


def td_error(reward: float, v_s: float, v_next: float, gamma: float, terminated: bool) -> float:
    """Eq. 3 with the termination mask: r + gamma * (1 - terminated) * V(s') - V(s)."""
    return reward + (0.0 if terminated else gamma * v_next) - v_s
