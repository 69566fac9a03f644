"""Sec. III, Eqs. 8-19 and Algorithm 1: PD-RAC, the Primal-Dual Regular-gradient Actor-Critic.

The maths (checked numerically by derivations.py, walked through in notebooks/):

Eq. 11, the exponentially weighted dual problem after t+1 gradients g_i = grad J(theta_i):
    l_t(theta) = sum_{i=0..t} rho^(t-i) [J(theta_i) + g_i^T (theta - theta_i)] - mu_t ||theta - theta_0||^2
Setting its gradient to zero gives theta* = theta_0 + (1 / (2 mu_t)) sum_i rho^(t-i) g_i. With
    mu_t = S_t / (2 beta_t (t+1)),   S_t = sum_{i=0..t} rho^(t-i)
(the text after Eq. 16 with beta_t restored; Eq. 15 as printed is inconsistent, see paper/errata.md)
this is the closed form of Eq. 17:
    theta_{t+1} = theta_0 + beta_t ((t+1) / S_t) sum_{i=0..t} rho^(t-i) g_i.
With rho = 1, S_t = t+1 and Eq. 17 is theta_0 + beta sum_i g_i: t+1 steps of RAC's Eq. 5.

Eq. 18, the periodic rule, in the consistent reading we implement: Eq. 17 re-anchored every K
steps on the period's first parameters theta_nK, over that period's K gradients only,
    theta_(n+1)K = theta_nK + beta (K / S) sum_{j=0..K-1} rho^(K-1-j) g_(nK+j),   S = sum_j rho^(K-1-j),
while inside the period the step-wise rule of Eq. 19 (= Eq. 5) moves theta, so that each g_t is
taken at the current policy. With rho = 1 or K = 1 the periodic rule lands exactly where K
step-wise updates did, i.e. PD-RAC is RAC.

At an episode end (Algorithm 1 line 19) the period is abandoned: the anchor becomes the current
theta, the accumulator and the step counter are cleared. The critic is not reset (see errata).
"""
from __future__ import annotations

from dataclasses import dataclass

import gymnasium as gym
import numpy as np

from rac import RACConfig, StepwiseActorCritic


@dataclass(frozen=True)
class PDRACConfig(RACConfig):
    """Hyper-parameters of PD-RAC: RAC's (Table I) plus rho and K."""

    rho: float = 0.95
    """Exponential weight of historical gradients in Eqs. 11 and 17-18, in (0, 1] (Table I: 0.95)."""
    K: int = 5
    """Period of the periodic update, Eq. 18: a positive integer (Table I: 5)."""

    def __post_init__(self) -> None:
        super().__post_init__()
        if not 0.0 < self.rho <= 1.0:
            raise ValueError(f"rho must lie in (0, 1], got {self.rho}")
        if isinstance(self.K, bool) or not isinstance(self.K, (int, np.integer)) or self.K < 1:
            raise ValueError(f"K must be an integer >= 1, got {self.K!r}")


# ----------------------------------------------------------------------------- the dual problem
def exponential_weights(n: int, rho: float) -> np.ndarray:
    """rho^(t-i) for i = 0..t, t = n-1 (oldest first, the newest weighs 1); shape (n,)."""
    return rho ** np.arange(n - 1, -1, -1, dtype=np.float64)


def dual_mu(t: int, rho: float, beta: float) -> float:
    """mu_t = S_t / (2 beta (t+1)): the regulariser scale that makes Eq. 17 Eq. 11's maximiser."""
    return float(exponential_weights(t + 1, rho).sum() / (2.0 * beta * (t + 1)))


def dual_objective(theta: np.ndarray, theta0: np.ndarray, thetas: np.ndarray, grads: np.ndarray,
                   J_values: np.ndarray, rho: float, mu: float) -> float:
    """Eq. 11: l_t(theta) for a history thetas (t+1, d), grads (t+1, d), J_values (t+1,)."""
    w = exponential_weights(len(grads), rho)
    linear = w @ (J_values + np.einsum("id,id->i", grads, theta[None, :] - thetas))
    return float(linear - mu * np.sum((theta - theta0) ** 2))


def closed_form_update(theta0: np.ndarray, grads: np.ndarray, rho: float, beta: float) -> np.ndarray:
    """Eq. 17: theta0 + beta ((t+1) / S_t) sum_i rho^(t-i) g_i for grads of shape (t+1, d).

    Applied to one period (theta0 = theta_nK, the period's K gradients) this is Eq. 18.
    """
    w = exponential_weights(len(grads), rho)
    return theta0 + beta * (len(grads) / w.sum()) * (w @ grads)


# ----------------------------------------------------------------------------- the actor rule
class PeriodicPrimalDualRule:
    """Eqs. 18-19 as an actor rule for the step-wise loop of rac.py.

    The weighted sum of Eq. 18 is accumulated recursively (a consistent form of Algorithm 1
    lines 9-11): acc <- rho acc + g_t and S <- rho S + 1, so after k steps
    acc = sum_j rho^(k-1-j) g_j and S = sum_j rho^(k-1-j). Memory and time per step are O(d).
    """

    def __init__(self, beta: float, rho: float, K: int, theta: np.ndarray) -> None:
        self.beta, self.rho, self.K = beta, rho, K
        self.anchor = theta.copy()            # theta_nK, the period's start
        self.acc = np.zeros_like(theta)       # sum_j rho^(k-1-j) g_(nK+j)
        self.weight_sum = 0.0                 # S
        self.k = 0                            # steps taken in this period

    def step(self, theta: np.ndarray, g: np.ndarray) -> None:
        theta += self.beta * g                                        # Eq. 19 (Alg. 1 line 12)
        self.acc *= self.rho
        self.acc += g                                                 # Alg. 1 line 9
        self.weight_sum = self.rho * self.weight_sum + 1.0
        self.k += 1
        if self.k == self.K:                                          # Eq. 18 (Alg. 1 lines 13-16)
            np.multiply(self.acc, self.beta * (self.K / self.weight_sum), out=theta)
            theta += self.anchor
            self._restart(theta)

    def end_episode(self, theta: np.ndarray) -> None:
        self._restart(theta)                                          # Alg. 1 line 19

    def _restart(self, theta: np.ndarray) -> None:
        self.anchor[...] = theta
        self.acc[...] = 0.0
        self.weight_sum = 0.0
        self.k = 0


def make_pdrac(env: gym.Env, config: PDRACConfig, rng: np.random.Generator,
               env_seed: int) -> StepwiseActorCritic:
    """PD-RAC: RAC's step-wise loop with the periodic primal-dual actor rule."""
    return StepwiseActorCritic(
        env, config, lambda theta: PeriodicPrimalDualRule(config.beta, config.rho, config.K, theta),
        rng, env_seed)
