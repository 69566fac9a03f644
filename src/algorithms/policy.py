"""Eq. 22: the linear Gaussian policy and its compatible features, on running-normalised states.

    pi_theta(a | s) = N(a; mu(s), sigma^2 I),   mu(s) = W z(s) + b,   z(s) = clip((s - m) / sd, -5, 5)

theta = [vec(W), b] is one flat float64 vector (W row-major, shape (act_dim, obs_dim)); sigma is
fixed (Sec. V-B). The compatible features of Sec. III-C are the score function

    Phi(s, a) = d ln pi_theta(a | s) / d theta:   dW = u z^T,  db = u,   u = (a - mu(s)) / sigma^2.

Actions are drawn from the run's own numpy Generator, never from a global RNG. The env receives the
action clipped to its bounds; the unclipped draw is what enters ln pi (as in the authors' code).
"""
from __future__ import annotations

import numpy as np


def clip_to_bounds(x: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """x clipped to [low, high]: np.clip's definition min(max(x, low), high), without np.clip's
    Python-level wrapper, which costs more than the clip itself in a per-sample call."""
    return np.minimum(np.maximum(x, low), high)


def normc(rng: np.random.Generator, n_out: int, n_in: int, std: float) -> np.ndarray:
    """A Gaussian (n_out, n_in) matrix whose rows (one per output unit) have L2 norm ``std``."""
    w = rng.standard_normal((n_out, n_in))
    return w * (std / np.sqrt(np.square(w).sum(axis=1, keepdims=True)))


class ObservationNormaliser:
    """Running mean / std of states, z = clip((s - m) / sd, -clip, clip).

    Same statistics as the authors' code (paper/authors_code.md §1.2): running sums start
    at sum = 0, sum of squares = 0.01, count = 0.01, so m = 0 and sd = 1 before any data, and
    sd = sqrt(max(E[s^2] - m^2, 1e-2)) >= 0.1. It is updated with a whole episode's states at the
    episode's end, so z(.) is fixed within an episode.
    """

    def __init__(self, obs_dim: int, clip: float = 5.0) -> None:
        self.clip = clip
        self.sum = np.zeros(obs_dim)
        self.sumsq = np.full(obs_dim, 0.01)
        self.count = 0.01
        self.mean = np.zeros(obs_dim)
        self.std = np.ones(obs_dim)

    def update(self, states: np.ndarray) -> None:
        """Add a batch of states, shape (n, obs_dim), to the running statistics."""
        states = np.asarray(states, dtype=np.float64)
        self.sum += states.sum(axis=0)
        self.sumsq += np.square(states).sum(axis=0)
        self.count += states.shape[0]
        self.mean = self.sum / self.count
        self.std = np.sqrt(np.maximum(self.sumsq / self.count - np.square(self.mean), 1e-2))

    def __call__(self, state: np.ndarray) -> np.ndarray:
        """z(s) = min(max((s - m) / sd, -clip), clip), shape (obs_dim,) -> (obs_dim,) (or batched (n, obs_dim) ->
        (n, obs_dim)); min(max(.)) is np.clip's definition, without np.clip's per-call Python overhead."""
        return np.minimum(np.maximum((state - self.mean) / self.std, -self.clip), self.clip)


def log_prob_batch(W: np.ndarray, b: np.ndarray, sigma: float, z: np.ndarray, a: np.ndarray) -> np.ndarray:
    """ln pi(a_n | z_n) of Eq. 22 for a batch: z (n, obs_dim), a (n, act_dim) -> (n,)."""
    mu = z @ W.T + b
    return -0.5 * np.sum(((a - mu) / sigma) ** 2, axis=1) - a.shape[1] * np.log(sigma * np.sqrt(2.0 * np.pi))


class LinearGaussianPolicy:
    """Eq. 22 with a bias: mu(z) = W z + b, fixed sigma; theta is one flat parameter vector."""

    def __init__(self, obs_dim: int, act_dim: int, sigma: float, rng: np.random.Generator,
                 init_std: float = 0.01) -> None:
        if sigma <= 0:
            raise ValueError(f"sigma must be > 0, got {sigma}")
        self.obs_dim, self.act_dim, self.sigma = obs_dim, act_dim, sigma
        self.theta = np.zeros(act_dim * obs_dim + act_dim)
        self._bind_views()
        self.W[...] = normc(rng, act_dim, obs_dim, init_std)

    _VIEWS = ("W", "b")
    RETIRED_FIELDS = ("_phi",)
    """Scratch that older checkpoints still hold; see checkpoints.py's RETIRED_FIELDS."""

    def _bind_views(self) -> None:
        """W and b are views into the flat vector theta (checkpoints.py skips every name in ``_VIEWS``)."""
        n = self.act_dim * self.obs_dim
        self.W, self.b = self.theta[:n].reshape(self.act_dim, self.obs_dim), self.theta[n:]

    def mean(self, z: np.ndarray) -> np.ndarray:
        """mu(z) = W z + b, shape (act_dim,)."""
        return self.W @ z + self.b

    def sample(self, z: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """a = mu(z) + sigma * eps, eps ~ N(0, I) from the run's Generator; shape (act_dim,)."""
        return self.sample_with_mean(z, rng)[0]

    def sample_with_mean(self, z: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """(a, mu(z)): ``sample`` that also returns the mean, for ``compatible_features(z, a, mu)``."""
        mu = self.mean(z)
        return mu + self.sigma * rng.standard_normal(self.act_dim), mu

    def log_prob(self, z: np.ndarray, a: np.ndarray) -> float:
        """ln pi_theta(a | z) of Eq. 22 for a diagonal Gaussian."""
        return float(log_prob_batch(self.W, self.b, self.sigma, z[None, :], a[None, :])[0])

    def compatible_features(self, z: np.ndarray, a: np.ndarray, mu: np.ndarray | None = None) -> np.ndarray:
        """Phi(s, a) = d ln pi / d theta = [vec(u z^T), u], shape (len(theta),), u = (a - mu(z)) / sigma^2.

        ``mu`` = mu(z) under the current theta, if the caller has it (saves recomputing it).
        """
        u = (a - (self.mean(z) if mu is None else mu)) / self.sigma**2
        return np.concatenate(((u[:, None] * z[None, :]).ravel(), u))


class FrozenLinearPolicy:
    """A saved deterministic policy a = clip_to_bounds(W z(s) + b), z(s) = clip((s - m) / sd, -c, c).

    Built from a run's parameters (the keys of policy.npz: W, b, obs_mean, obs_std, obs_clip for RAC,
    PD-RAC and PPO-Linear; M, obs_mean, obs_std for ARS, which has no bias and no state clip), so that a
    policy can be tested again later, e.g. the best-so-far one on fresh episodes.
    """

    def __init__(self, parameters: dict[str, np.ndarray], low: np.ndarray, high: np.ndarray) -> None:
        self.W = np.array(parameters["W"] if "W" in parameters else parameters["M"], dtype=np.float64)
        self.b = np.array(parameters["b"], dtype=np.float64) if "b" in parameters else np.zeros(self.W.shape[0])
        self.mean = np.array(parameters["obs_mean"], dtype=np.float64)
        self.std = np.array(parameters["obs_std"], dtype=np.float64)
        self.clip = float(parameters["obs_clip"]) if "obs_clip" in parameters else np.inf
        self.low, self.high = np.asarray(low, dtype=np.float64), np.asarray(high, dtype=np.float64)

    def deterministic_action(self, obs: np.ndarray) -> np.ndarray:
        """clip_to_bounds(W z(s) + b); compiled.FrozenCompiledPolicy computes it with the compiled path's sums."""
        z = np.minimum(np.maximum((obs - self.mean) / self.std, -self.clip), self.clip)
        return clip_to_bounds(self.W @ z + self.b, self.low, self.high)
