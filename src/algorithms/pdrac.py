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

The authors' code runs another rule (``actor_rule="windowed"``, paper/authors_code.md §3):
no step inside a window; every K steps one optimiser (Adam) step on K times the rho-weighted mean of
the window's gradients; the remainder flushed at an episode end; with ``window_off_by_one`` the
gradient of step K of each episode's first window is dropped, as in their code.
"""
from __future__ import annotations

from dataclasses import dataclass

import gymnasium as gym
import numpy as np

from algorithms.names import check_choice
from algorithms.rac import RACConfig, StepwiseActorCritic

ACTOR_RULES = ("periodic", "windowed")


@dataclass(frozen=True)
class PDRACConfig(RACConfig):
    """Hyper-parameters of PD-RAC: RAC's (Table I) plus rho and K."""

    rho: float = 0.95
    """Exponential weight of historical gradients in Eqs. 11 and 17-18, in (0, 1] (Table I: 0.95)."""
    K: int = 5
    """Period of the periodic update, Eq. 18: a positive integer (Table I: 5)."""
    actor_rule: str = "periodic"
    """``periodic`` = Eqs. 18-19 (paper); ``windowed`` = the authors' one step per K samples."""
    window_off_by_one: bool = False
    """Windowed rule only: drop the gradient of step K of each episode's first window (authors' code)."""

    def __post_init__(self) -> None:
        super().__post_init__()
        if not 0.0 < self.rho <= 1.0:
            raise ValueError(f"rho must lie in (0, 1], got {self.rho}")
        if isinstance(self.K, bool) or not isinstance(self.K, (int, np.integer)) or self.K < 1:
            raise ValueError(f"K must be an integer >= 1, got {self.K!r}")
        check_choice("actor_rule", self.actor_rule, ACTOR_RULES)
        if self.actor_rule == "periodic" and self.optimizer != "sgd":
            raise ValueError("the periodic rule (Eqs. 18-19) re-anchors theta with plain steps and needs "
                             "optimizer='sgd'; the authors' Adam goes with actor_rule='windowed'")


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


def period_weights(K: int, rho: float) -> np.ndarray:
    """c_j = K rho^(K-1-j) / sum_m rho^m, j = 0..K-1: Eq. 18's weight of the period's j-th gradient.

    A period of the periodic rule moves theta by beta sum_j c_j g_j (sum_j c_j = K), where K steps of RAC
    move it by beta sum_j g_j: PD-RAC is RAC with a K-periodic reweighting of its steps (for rho = 0.95,
    K = 5: 0.900, 0.947, 0.997, 1.050, 1.105), which is 1 for every step when rho = 1 or K = 1.
    """
    w = exponential_weights(K, rho)
    return K * w / w.sum()


# ----------------------------------------------------------------------------- the actor rule
class PeriodicPrimalDualRule:
    """Eqs. 18-19 as an actor rule for the step-wise loop of rac.py.

    The weighted sum of Eq. 18 is accumulated recursively (a consistent form of Algorithm 1
    lines 9-11): acc <- rho acc + g_t and S <- rho S + 1, so after k steps
    acc = sum_j rho^(k-1-j) g_j and S = sum_j rho^(k-1-j). Memory and time per step are O(d).
    """

    KIND = "periodic"
    """The rule's kind, by which the compiled path picks its kernel branch (kernels.RULE_CODES)."""
    RETIRED_FIELDS = ("_buf",)
    """Scratch that older checkpoints still hold; see checkpoints.py's RETIRED_FIELDS."""

    def __init__(self, rho: float, K: int, theta: np.ndarray) -> None:
        self.rho, self.K = rho, K
        self.anchor = theta.copy()            # theta_nK, the period's start
        self.acc = np.zeros_like(theta)       # sum_j rho^(k-1-j) g_(nK+j)
        self.weight_sum = 0.0                 # S
        self.k = 0                            # steps taken in this period

    def step(self, theta: np.ndarray, g: np.ndarray, beta: float) -> None:
        theta += g * beta                                             # Eq. 19 (Alg. 1 line 12)
        self.acc *= self.rho
        self.acc += g                                                 # Alg. 1 line 9
        self.weight_sum = self.rho * self.weight_sum + 1.0
        self.k += 1
        if self.k == self.K:                                          # Eq. 18 (Alg. 1 lines 13-16)
            theta[...] = self.acc * (beta * (self.K / self.weight_sum)) + self.anchor
            self._restart(theta)

    def end_episode(self, theta: np.ndarray, beta: float) -> None:
        self._restart(theta)                                          # Alg. 1 line 19

    def state(self) -> dict:
        """{"anchor": theta_nK, "acc": the weighted sum (the arrays themselves), "k": steps in the period,
        "weight_sum": S}."""
        return {"anchor": self.anchor, "acc": self.acc, "k": self.k, "weight_sum": self.weight_sum}

    def load_state(self, state: dict) -> None:
        """Copy ``state`` (the keys of ``state()``) in; the arrays keep their identity."""
        self.anchor[...], self.acc[...] = state["anchor"], state["acc"]
        self.k, self.weight_sum = int(state["k"]), float(state["weight_sum"])

    def _restart(self, theta: np.ndarray) -> None:
        self.anchor[...] = theta
        self.acc[...] = 0.0
        self.weight_sum = 0.0
        self.k = 0


class WindowedMeanRule:
    """The authors' PD-RAC actor rule (paper/authors_code.md §3); not Eqs. 18-19.

    Gradients of a window are stored, theta does not move inside it. When the episode's step index t
    is a positive multiple of K, one optimiser step is taken on
        G = n * sum_j w_j g_j / sum_j w_j,   w = (rho^n, ..., rho^1) oldest to newest,  n = t - t0,
    over the first n stored gradients, and the window restarts at t0 = t. At an episode end the rest is
    flushed the same way with n = t_last - t0 (skipped when n = 0, where the authors' code divides 0/0).
    In an episode's first window the buffer holds n + 1 gradients (steps 0..K), so with
    ``off_by_one`` step K's gradient is dropped exactly as in their code; without it every window holds
    exactly K gradients and none is lost.
    """

    KIND = "windowed"
    """The rule's kind, by which the compiled path picks its kernel branch (kernels.RULE_CODES)."""

    def __init__(self, rho: float, K: int, theta: np.ndarray, optimizer, off_by_one: bool) -> None:
        self.rho, self.K, self.optimizer, self.off_by_one = rho, K, optimizer, off_by_one
        self.buffer = np.zeros((K + 1, theta.size))
        self.stored = 0       # gradients in the buffer
        self.t = 0            # step index within the episode
        self.t0 = 0           # step index at which the window opened

    def step(self, theta: np.ndarray, g: np.ndarray, beta: float) -> None:
        self.buffer[self.stored] = g
        self.stored += 1
        if self.off_by_one:
            if self.t > 0 and self.t % self.K == 0:
                self._apply(theta, self.t - self.t0, beta)
                self.t0 = self.t
        elif self.stored == self.K:
            self._apply(theta, self.K, beta)
        self.t += 1

    def end_episode(self, theta: np.ndarray, beta: float) -> None:
        n = (self.t - 1 - self.t0) if self.off_by_one else self.stored
        if self.stored and n > 0:
            self._apply(theta, n, beta)
        self.stored = self.t = self.t0 = 0

    def state(self) -> dict:
        """{"optimizer": the optimiser's state(), "buffer": the stored gradients (K + 1, d), the array itself,
        "stored", "t", "t0": the counters of the class docstring}."""
        return {"optimizer": self.optimizer.state(), "buffer": self.buffer, "stored": self.stored, "t": self.t,
                "t0": self.t0}

    def load_state(self, state: dict) -> None:
        """Copy ``state`` (the keys of ``state()``) in; the buffer keeps its identity."""
        self.optimizer.load_state(state["optimizer"])
        self.buffer[...] = state["buffer"]
        self.stored, self.t, self.t0 = int(state["stored"]), int(state["t"]), int(state["t0"])

    def _apply(self, theta: np.ndarray, n: int, beta: float) -> None:
        w = self.rho ** np.arange(n, 0, -1, dtype=np.float64)
        self.optimizer.step(theta, n * (w @ self.buffer[:n]) / w.sum(), beta)
        self.stored = 0


def make_pdrac(env: gym.Env, config: PDRACConfig, rng: np.random.Generator, env_seed: int,
               total_steps: int) -> StepwiseActorCritic:
    """PD-RAC: RAC's step-wise loop with the periodic primal-dual actor rule (or the authors' windowed one)."""
    def make_rule(theta: np.ndarray, optimizer):
        if config.actor_rule == "windowed":
            return WindowedMeanRule(config.rho, config.K, theta, optimizer, config.window_off_by_one)
        return PeriodicPrimalDualRule(config.rho, config.K, theta)
    return StepwiseActorCritic(env, config, make_rule, rng, env_seed, total_steps)
