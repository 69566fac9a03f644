"""The compiled learner: one numba call per training sample of RAC / PD-RAC and per test or ARS step.

The code a reader follows for the maths is the numpy reference in rac.py, pdrac.py, critic.py,
policy.py and optim.py (Eqs. 3-5, 17-19, 22 and Fig. 2). This module computes the same steps in the
same order, fused into compiled functions, because at these sizes numpy's fixed per-call cost, not
arithmetic, was most of a sample (paper/tables/benchmark.md). It is selected by the config field
``learner``: ``compiled`` or ``reference`` (``--set learner=reference``); tests/test_compiled.py
holds the two paths to 1e-10 relative after 10,000 samples on every problem and preset.

What one call of ``stepwise_sample`` does, after env.step returned (s', r) for the action a_t:
    z(s') = clip((s' - m) / sd, -c, c)                                  (state normaliser)
    V(s), V(s'), dV(s)/dv                                               (Fig. 2)
    delta = r + gamma (1 - terminated) V(s') - V(s)                     (Eq. 3; mask optional)
    critic step on critic_loss_scale * delta * dV(s)/dv                 (Eq. 4; plain or Adam)
    g = delta Phi(s, a),  Phi = [(a - mu) z^T / sigma^2, (a - mu) / sigma^2]
    actor rule: Eq. 5 / Eqs. 18-19 / the authors' windowed rule        (with the period's bookkeeping)
    if the episode goes on: a_{t+1} = clip(W z(s') + b + sigma eps_{t+1})  (Eq. 22)
What stays in Python: env.step, the training-reward layer (problems.py), the state normaliser's
episode-end update and the step-size schedule (rac.py), and refilling the noise block.

Noise: the standard-normal draws come from the run's own numpy Generator in blocks of NOISE_BLOCK
rows, so row t of the blocks is exactly what the reference draws at sample t; a block's unused rest
is part of the agent (and so of a checkpoint). Floating point: no fastmath, so every sum runs in loop
order; the reference's BLAS may sum in another order, so the two paths agree to rounding, not to
the bit, and each path on its own is deterministic.

The JIT cache lives under .venv (or, without one, in the system temp folder), never in the home
folder: the first process on a machine compiles (a few seconds, see the benchmark), later ones load.
"""
from __future__ import annotations

import math
import os
import tempfile
from pathlib import Path

import numpy as np

from names import REPO_ROOT

if "NUMBA_CACHE_DIR" not in os.environ:       # must be set before numba is imported
    _venv = REPO_ROOT / ".venv"
    os.environ["NUMBA_CACHE_DIR"] = str(_venv / "numba-cache" if _venv.is_dir()
                                        else Path(tempfile.gettempdir()) / "pdrac-numba-cache")

import numba

LEARNERS = ("compiled", "reference")
"""Values of the config field ``learner``: this module's path, or the numpy reference."""
NOISE_BLOCK = 4096
"""Rows of standard-normal action noise drawn from the run's Generator at a time."""

# Codes of the integer settings and state of ``stepwise_sample`` (one int64 array, ``ints``).
OPT_SGD, OPT_ADAM = 0, 1
RULE_RAC, RULE_PERIODIC, RULE_WINDOWED = 0, 1, 2
(I_CRITIC_OPT, I_ACTOR_OPT, I_RULE, I_K, I_OFF_BY_ONE, I_CRITIC_ADAM_T, I_ACTOR_ADAM_T,
 I_PERIOD_K, I_STORED, I_T, I_T0, N_INTS) = range(12)
# ... and of the float ones (one float64 array, ``floats``).
(F_ALPHA, F_BETA, F_GAMMA, F_LOSS_SCALE, F_SIGMA, F_RHO, F_ADAM_EPS, F_OBS_CLIP, F_WEIGHT_SUM,
 N_FLOATS) = range(10)
ADAM_BETA1, ADAM_BETA2 = 0.9, 0.999

jit = numba.njit(cache=True, nogil=True, error_model="numpy")   # IEEE division: no Python checks


# ----------------------------------------------------------------------------- pieces
@jit
def _normalise(state, mean, std, clip, out):
    """out = clip((state - mean) / std, -clip, clip)   (policy.ObservationNormaliser)."""
    for j in range(out.shape[0]):
        z = (state[j] - mean[j]) / std[j]
        if z < -clip:
            z = -clip
        if z > clip:
            z = clip
        out[j] = z


@jit
def _linear_action(W, b, z, mu):
    """mu = W z + b   (Eq. 22's mean)."""
    act_dim, obs_dim = W.shape
    for i in range(act_dim):
        acc = 0.0
        for j in range(obs_dim):
            acc += W[i, j] * z[j]
        mu[i] = acc + b[i]


@jit
def _clip_to_bounds(x, low, high, out) -> bool:
    """out = min(max(x, low), high); False if any entry is not finite."""
    finite = True
    for i in range(x.shape[0]):
        y = x[i]
        if y < low[i]:
            y = low[i]
        if y > high[i]:
            y = high[i]
        out[i] = y
        finite = finite and math.isfinite(y)
    return finite


@jit
def _sample_action(theta, act_dim, obs_dim, z, sigma, eps, low, high, a, mu, a_env) -> bool:
    """a = W z + b + sigma eps, a_env = a clipped to the bounds (Eq. 22); False if not finite."""
    n = act_dim * obs_dim
    _linear_action(theta[:n].reshape((act_dim, obs_dim)), theta[n:], z, mu)
    for i in range(act_dim):
        a[i] = mu[i] + sigma * eps[i]
    return _clip_to_bounds(a, low, high, a_env)


@jit
def _critic_values_and_grad(params, obs_dim, h1_dim, h2_dim, z_pair, h1, h2, grad):
    """V(s), V(s') for z_pair = [z(s), z(s')]; grad <- dV(s)/d params   (critic.MLPCritic, Fig. 2).

    The flat layout is critic.py's: W1 (obs, h1), b1, W2 (h1, h2), b2, w3 (h2,), b3 (1,). Each matrix
    product accumulates over its inner index in order, written as rows times a scalar so that the
    compiler can vectorise across the outputs.
    """
    o_b1 = obs_dim * h1_dim
    o_W2 = o_b1 + h1_dim
    o_b2 = o_W2 + h1_dim * h2_dim
    o_w3 = o_b2 + h2_dim
    o_b3 = o_w3 + h2_dim
    W1 = params[:o_b1].reshape((obs_dim, h1_dim))
    W2 = params[o_W2:o_b2].reshape((h1_dim, h2_dim))
    _tanh_layer(z_pair, W1, params[o_b1:o_W2], h1)    # h1 = tanh(z W1 + b1)
    _tanh_layer(h1, W2, params[o_b2:o_w3], h2)        # h2 = tanh(h1 W2 + b2)
    v_s = v_next = 0.0                                # V = h2 . w3 + b3
    for k in range(h2_dim):
        v_s += h2[0, k] * params[o_w3 + k]
        v_next += h2[1, k] * params[o_w3 + k]
    v_s += params[o_b3]
    v_next += params[o_b3]
    # Backward pass for V(s) (row 0): d2 = w3 (1 - h2^2) = dV/db2, d1 = (W2 d2) (1 - h1^2) = dV/db1.
    for k in range(h2_dim):
        grad[o_w3 + k] = h2[0, k]
        grad[o_b2 + k] = params[o_w3 + k] * (1.0 - h2[0, k] * h2[0, k])
    grad[o_b3] = 1.0
    d2 = grad[o_b2:o_w3]
    for j in range(h1_dim):
        row = grad[o_W2 + j * h2_dim:o_W2 + (j + 1) * h2_dim]
        hj = h1[0, j]
        for k in range(h2_dim):                       # dV/dW2 = h1 d2^T
            row[k] = hj * d2[k]
        grad[o_b1 + j] = _dot4(W2[j], d2) * (1.0 - hj * hj)
    d1 = grad[o_b1:o_W2]
    for i in range(obs_dim):                          # dV/dW1 = z d1^T
        zi = z_pair[0, i]
        for j in range(h1_dim):
            grad[i * h1_dim + j] = zi * d1[j]
    return v_s, v_next


@jit
def _tanh_layer(x_pair, W, b, out):
    """out = tanh(x W + b) for both rows of x_pair (2, n_in); W (n_in, n_out), b (n_out,), out (2, n_out)."""
    out[:, :] = 0.0
    for j in range(W.shape[0]):
        x0, x1 = x_pair[0, j], x_pair[1, j]
        for k in range(W.shape[1]):
            w = W[j, k]
            out[0, k] += x0 * w
            out[1, k] += x1 * w
    for k in range(W.shape[1]):
        out[0, k] = math.tanh(out[0, k] + b[k])
        out[1, k] = math.tanh(out[1, k] + b[k])


@jit
def _dot4(x, y) -> float:
    """x . y with four interleaved partial sums (a fixed order, so deterministic)."""
    n = x.shape[0]
    s0 = s1 = s2 = s3 = 0.0
    i = 0
    while i + 4 <= n:
        s0 += x[i] * y[i]
        s1 += x[i + 1] * y[i + 1]
        s2 += x[i + 2] * y[i + 2]
        s3 += x[i + 3] * y[i + 3]
        i += 4
    while i < n:
        s0 += x[i] * y[i]
        i += 1
    return (s0 + s1) + (s2 + s3)


@jit
def _optimizer_step(kind, params, direction, scale, lr, m, v, t, eps) -> int:
    """One step on the ascent direction ``direction * scale``: params += lr * (direction * scale)
    (plain) or one Baselines Adam step (optim.Adam). Returns Adam's new step count t."""
    if kind == OPT_SGD:
        for i in range(params.shape[0]):
            params[i] += direction[i] * scale * lr
        return t
    t += 1
    step = lr * math.sqrt(1.0 - ADAM_BETA2 ** float(t)) / (1.0 - ADAM_BETA1 ** float(t))
    for i in range(params.shape[0]):
        g = direction[i] * scale
        m[i] = m[i] * ADAM_BETA1 + (1.0 - ADAM_BETA1) * g
        v[i] = v[i] * ADAM_BETA2 + (1.0 - ADAM_BETA2) * g * g
        params[i] += m[i] / (math.sqrt(v[i]) + eps) * step
    return t


@jit
def _windowed_apply(n, theta, window, rho, beta, m, v, ints, floats, work):
    """The authors' window step: one optimiser step on n sum_j w_j g_j / sum_j w_j, w = rho^n..rho^1."""
    weights = np.empty(n)
    weight_sum = 0.0
    for j in range(n):
        weights[j] = rho ** float(n - j)
        weight_sum += weights[j]
    for d in range(theta.shape[0]):
        acc = 0.0
        for j in range(n):
            acc += weights[j] * window[j, d]
        work[d] = n * acc / weight_sum
    ints[I_ACTOR_ADAM_T] = _optimizer_step(ints[I_ACTOR_OPT], theta, work, 1.0, beta, m, v,
                                           ints[I_ACTOR_ADAM_T], floats[F_ADAM_EPS])
    ints[I_STORED] = 0


@jit
def _actor_rule_step(theta, g, anchor, acc, window, m, v, ints, floats, work):
    """Eq. 5 (RAC), Eqs. 18-19 (periodic, pdrac.PeriodicPrimalDualRule) or the windowed rule."""
    beta, rule = floats[F_BETA], ints[I_RULE]
    if rule == RULE_RAC:                                             # Eq. 5
        ints[I_ACTOR_ADAM_T] = _optimizer_step(ints[I_ACTOR_OPT], theta, g, 1.0, beta, m, v,
                                               ints[I_ACTOR_ADAM_T], floats[F_ADAM_EPS])
    elif rule == RULE_PERIODIC:
        rho, K = floats[F_RHO], ints[I_K]
        for d in range(theta.shape[0]):
            theta[d] += g[d] * beta                                  # Eq. 19
            acc[d] = acc[d] * rho + g[d]                             # Alg. 1 line 9
        floats[F_WEIGHT_SUM] = rho * floats[F_WEIGHT_SUM] + 1.0
        ints[I_PERIOD_K] += 1
        if ints[I_PERIOD_K] == K:                                    # Eq. 18
            factor = beta * (K / floats[F_WEIGHT_SUM])
            for d in range(theta.shape[0]):
                theta[d] = acc[d] * factor + anchor[d]
            _periodic_restart(theta, anchor, acc, ints, floats)
    else:                                                            # the authors' windowed rule
        stored, K = ints[I_STORED], ints[I_K]
        window[stored, :] = g
        ints[I_STORED] = stored + 1
        t = ints[I_T]
        if ints[I_OFF_BY_ONE]:
            if t > 0 and t % K == 0:
                _windowed_apply(t - ints[I_T0], theta, window, floats[F_RHO], beta, m, v, ints, floats, work)
                ints[I_T0] = t
        elif ints[I_STORED] == K:
            _windowed_apply(K, theta, window, floats[F_RHO], beta, m, v, ints, floats, work)
        ints[I_T] = t + 1


@jit
def _periodic_restart(theta, anchor, acc, ints, floats):
    anchor[:] = theta
    acc[:] = 0.0
    floats[F_WEIGHT_SUM] = 0.0
    ints[I_PERIOD_K] = 0


@jit
def _actor_rule_end_episode(theta, anchor, acc, window, m, v, ints, floats, work):
    """Alg. 1 line 19 for the periodic rule; the windowed rule flushes the rest of its window."""
    rule = ints[I_RULE]
    if rule == RULE_PERIODIC:
        _periodic_restart(theta, anchor, acc, ints, floats)
    elif rule == RULE_WINDOWED:
        n = (ints[I_T] - 1 - ints[I_T0]) if ints[I_OFF_BY_ONE] else ints[I_STORED]
        if ints[I_STORED] > 0 and n > 0:
            _windowed_apply(n, theta, window, floats[F_RHO], floats[F_BETA], m, v, ints, floats, work)
        ints[I_STORED] = 0
        ints[I_T] = 0
        ints[I_T0] = 0


# ----------------------------------------------------------------------------- entry points
@jit
def stepwise_first_action(theta, z_pair, eps, low, high, a, mu, a_env, floats) -> bool:
    """The episode's first action from z(s_0) = z_pair[0]; False if it is not finite."""
    act_dim, obs_dim = a.shape[0], z_pair.shape[1]
    return _sample_action(theta, act_dim, obs_dim, z_pair[0], floats[F_SIGMA], eps, low, high, a, mu, a_env)


@jit
def stepwise_sample(next_obs, reward, terminated, done, eps, obs_mean, obs_std, z_pair,
                    params, critic_grad, h1, h2, critic_m, critic_v,
                    theta, a, mu, a_env, phi, anchor, acc, window, actor_m, actor_v, work,
                    low, high, ints, floats) -> int:
    """Learn from the transition (s, a, r, s') and, unless ``done``, draw the next action.

    ``terminated`` is already combined with the terminal-mask switch. Returns 0, or 1 if the next
    action is not finite (the run has diverged). Arrays are updated in place (see the module docstring).
    """
    obs_dim, act_dim = z_pair.shape[1], a.shape[0]
    h1_dim, h2_dim = h1.shape[1], h2.shape[1]
    _normalise(next_obs, obs_mean, obs_std, floats[F_OBS_CLIP], z_pair[1])
    v_s, v_next = _critic_values_and_grad(params, obs_dim, h1_dim, h2_dim, z_pair, h1, h2, critic_grad)
    delta = reward + (0.0 if terminated else floats[F_GAMMA] * v_next) - v_s          # Eq. 3
    ints[I_CRITIC_ADAM_T] = _optimizer_step(ints[I_CRITIC_OPT], params, critic_grad,            # Eq. 4
                                            floats[F_LOSS_SCALE] * delta, floats[F_ALPHA], critic_m, critic_v,
                                            ints[I_CRITIC_ADAM_T], floats[F_ADAM_EPS])
    variance = floats[F_SIGMA] * floats[F_SIGMA]
    for i in range(act_dim):                                                             # g = delta Phi
        u = (a[i] - mu[i]) / variance
        for j in range(obs_dim):
            phi[i * obs_dim + j] = u * z_pair[0, j] * delta
        phi[act_dim * obs_dim + i] = u * delta
    _actor_rule_step(theta, phi, anchor, acc, window, actor_m, actor_v, ints, floats, work)
    if done:
        _actor_rule_end_episode(theta, anchor, acc, window, actor_m, actor_v, ints, floats, work)
        return 0
    z_pair[0, :] = z_pair[1, :]
    finite = _sample_action(theta, act_dim, obs_dim, z_pair[0], floats[F_SIGMA], eps, low, high, a, mu, a_env)
    return 0 if finite else 1


@jit
def linear_policy_action(state, mean, std, clip, W, b, low, high, out) -> bool:
    """out = clip_to_bounds(W z(s) + b), z(s) = clip((s - mean) / std, -clip, clip); False if not finite.

    The deterministic test action of RAC / PD-RAC / PPO-Linear, and ARS's action (clip = inf, b = 0).
    """
    z = np.empty(W.shape[1])
    _normalise(state, mean, std, clip, z)
    mu = np.empty(W.shape[0])
    _linear_action(W, b, z, mu)
    return _clip_to_bounds(mu, low, high, out)


@jit
def welford_add_one(state, mean, m2, count) -> int:
    """ars.RunningStateStats.add for a single state, in place; returns the new count."""
    total = count + 1
    for j in range(mean.shape[0]):
        delta = state[j] - mean[j]
        mean[j] = mean[j] + delta * (1 / total)
        m2[j] = m2[j] + 0.0 + delta * delta * (count * 1 / total)
    return total


@jit
def welford_apply(mean, m2, count, applied_mean, applied_std):
    """ars.RunningStateStats.apply, in place."""
    for j in range(mean.shape[0]):
        applied_mean[j] = mean[j]
        applied_std[j] = math.sqrt(max(m2[j] / count, 1e-2))


# ----------------------------------------------------------------------------- the Python side
class NoiseBlock:
    """Standard-normal action noise, drawn from the run's Generator NOISE_BLOCK rows at a time.

    Row t is exactly the reference's ``rng.standard_normal(act_dim)`` at sample t, because numpy draws
    a block in the same order as one row after another.
    """

    def __init__(self, act_dim: int) -> None:
        self.rows = np.zeros((NOISE_BLOCK, act_dim))
        self.next = NOISE_BLOCK          # nothing drawn yet

    def take(self, rng: np.random.Generator) -> np.ndarray:
        if self.next == NOISE_BLOCK:
            rng.standard_normal(out=self.rows)
            self.next = 0
        row = self.rows[self.next]
        self.next += 1
        return row


class StepwiseState:
    """The compiled path's arrays for one RAC / PD-RAC agent (the agent keeps all learned state).

    ``ints`` and ``floats`` carry the settings and the scalar state of the optimisers and the actor
    rule during a ``train_stepwise`` call; ``load`` reads that scalar state from the agent's Python
    objects before it and ``store`` writes it back after it, so checkpoints and ``parameters()`` see
    one truth. The arrays (parameters, Adam moments, anchor, accumulator, window) are the agent's own.
    """

    def __init__(self, agent) -> None:
        cfg, policy = agent.config, agent.policy
        act_dim, size = policy.act_dim, policy.theta.size
        self.noise = NoiseBlock(act_dim)
        self.a, self.mu, self.a_env = np.zeros(act_dim), np.zeros(act_dim), np.zeros(act_dim)
        self.phi, self.work = np.zeros(size), np.zeros(size)
        self.ints = np.zeros(N_INTS, dtype=np.int64)
        self.floats = np.zeros(N_FLOATS)
        self.ints[I_CRITIC_OPT] = self.ints[I_ACTOR_OPT] = OPT_ADAM if cfg.optimizer == "adam" else OPT_SGD
        rule = type(agent.actor_rule).__name__
        self.ints[I_RULE] = {"RegularGradientStep": RULE_RAC, "PeriodicPrimalDualRule": RULE_PERIODIC,
                             "WindowedMeanRule": RULE_WINDOWED}[rule]
        self.ints[I_K] = getattr(cfg, "K", 1)
        self.ints[I_OFF_BY_ONE] = int(getattr(cfg, "window_off_by_one", False))
        self.floats[F_GAMMA], self.floats[F_LOSS_SCALE] = cfg.gamma, cfg.critic_loss_scale
        self.floats[F_SIGMA], self.floats[F_RHO] = policy.sigma, getattr(cfg, "rho", 1.0)
        self.floats[F_ADAM_EPS], self.floats[F_OBS_CLIP] = cfg.adam_eps, cfg.obs_clip

    @staticmethod
    def _moments(optimizer) -> tuple[np.ndarray, np.ndarray]:
        empty = np.zeros(0)
        return (optimizer.m, optimizer.v) if optimizer is not None and hasattr(optimizer, "m") else (empty, empty)

    def arrays(self, agent) -> tuple[np.ndarray, ...]:
        """(critic_m, critic_v, actor_m, actor_v, anchor, acc, window): the agent's arrays the kernels update
        in place, with empty stand-ins where its optimisers or actor rule have none."""
        rule, empty = agent.actor_rule, np.zeros(0)
        return (*self._moments(agent.critic_optimizer), *self._moments(getattr(rule, "optimizer", None)),
                getattr(rule, "anchor", empty), getattr(rule, "acc", empty),
                getattr(rule, "buffer", np.zeros((0, 0))))

    def load(self, agent) -> None:
        ints, floats, rule = self.ints, self.floats, agent.actor_rule
        ints[I_CRITIC_ADAM_T] = getattr(agent.critic_optimizer, "t", 0)
        ints[I_ACTOR_ADAM_T] = getattr(getattr(rule, "optimizer", None), "t", 0)
        ints[I_PERIOD_K], floats[F_WEIGHT_SUM] = getattr(rule, "k", 0), getattr(rule, "weight_sum", 0.0)
        ints[I_STORED], ints[I_T], ints[I_T0] = (getattr(rule, name, 0) for name in ("stored", "t", "t0"))
        if not agent.at_episode_boundary:
            floats[F_ALPHA], floats[F_BETA] = agent._alpha, agent._beta

    def store(self, agent) -> None:
        ints, floats, rule = self.ints, self.floats, agent.actor_rule
        if hasattr(agent.critic_optimizer, "t"):
            agent.critic_optimizer.t = int(ints[I_CRITIC_ADAM_T])
        optimizer = getattr(rule, "optimizer", None)
        if hasattr(optimizer, "t"):
            optimizer.t = int(ints[I_ACTOR_ADAM_T])
        if hasattr(rule, "weight_sum"):
            rule.k, rule.weight_sum = int(ints[I_PERIOD_K]), float(floats[F_WEIGHT_SUM])
        if hasattr(rule, "t0"):
            rule.stored, rule.t, rule.t0 = int(ints[I_STORED]), int(ints[I_T]), int(ints[I_T0])


def train_stepwise(agent, n_samples: int) -> None:
    """rac.StepwiseActorCritic.train on the compiled path: the same loop, one kernel call per sample."""
    from optim import RunDiverged

    state: StepwiseState = agent.compiled
    cfg, policy, critic, env, rng = agent.config, agent.policy, agent.critic, agent.env, agent.rng
    ints, floats, noise, z_pair = state.ints, state.floats, state.noise, agent._z_pair
    a, mu, a_env, phi, work = state.a, state.mu, state.a_env, state.phi, state.work
    critic_m, critic_v, actor_m, actor_v, anchor, acc, window = state.arrays(agent)
    theta, params, grad, h1, h2 = policy.theta, critic.params, critic.grad, critic._h1, critic._h2
    low, high = agent.action_low, agent.action_high
    mask_terminal, identity_reward = cfg.terminal_mask, agent.reward_processor.is_identity
    no_noise = noise.rows[0]                 # passed, unused, when the episode ends (no next action)
    obs_norm = agent.obs_norm
    obs_mean, obs_std = obs_norm.mean, obs_norm.std          # replaced only by the episode-end update
    state.load(agent)
    try:
        for _ in range(n_samples):
            if agent._obs is None:
                agent._begin_episode()           # env reset, z(s_0) into z_pair[0], the episode's step sizes
                floats[F_ALPHA], floats[F_BETA] = agent._alpha, agent._beta
                if not stepwise_first_action(theta, z_pair, noise.take(rng), low, high, a, mu, a_env, floats):
                    raise RunDiverged.at(agent.samples, "action", cfg)
            next_obs, reward, terminated, truncated, _ = env.step(a_env)
            agent._episode_return += reward
            r = float(reward if identity_reward else agent.reward_processor(reward, next_obs))
            done = bool(terminated or truncated)
            status = stepwise_sample(next_obs, r, bool(terminated and mask_terminal), done,
                                     no_noise if done else noise.take(rng), obs_mean, obs_std, z_pair, params,
                                     grad, h1, h2, critic_m, critic_v,
                                     theta, a, mu, a_env, phi, anchor, acc, window, actor_m, actor_v, work,
                                     low, high, ints, floats)
            agent.samples += 1
            if done:
                obs_norm.update(np.asarray(agent._episode_states))
                obs_mean, obs_std = obs_norm.mean, obs_norm.std
                agent._episode_states.clear()
                agent._end_episode()
                agent.check_finite()
            else:
                agent._obs = next_obs
                agent._episode_states.append(next_obs)
                if status:
                    raise RunDiverged.at(agent.samples, "action", cfg)
    finally:
        state.store(agent)


def warm_up() -> None:
    """Run every kernel once on small inputs (float32 and float64 states): compiles them, or loads them
    from the JIT cache, so that a process pays this once before its first sample (see the benchmark)."""
    obs_dim, act_dim, hidden = 3, 2, 4
    size, n_params = act_dim * obs_dim + act_dim, obs_dim * hidden + hidden * hidden + 3 * hidden + 1
    ints, floats = np.zeros(N_INTS, dtype=np.int64), np.zeros(N_FLOATS)
    ints[I_K], floats[F_SIGMA], floats[F_OBS_CLIP], floats[F_RHO] = 2, 1.0, 5.0, 0.5
    ones, vec = np.ones(obs_dim), np.zeros(act_dim)
    z_pair, theta = np.zeros((2, obs_dim)), np.zeros(size)
    for dtype in (np.float32, np.float64):
        state = np.ones(obs_dim, dtype=dtype)
        stepwise_first_action(theta, z_pair, vec, -ones[:act_dim], ones[:act_dim], vec.copy(), vec.copy(),
                              vec.copy(), floats)
        for rule in (RULE_RAC, RULE_PERIODIC, RULE_WINDOWED):
            ints[I_RULE] = rule
            stepwise_sample(state, 0.0, False, False, vec, np.zeros(obs_dim), ones, z_pair, np.zeros(n_params),
                            np.zeros(n_params), np.zeros((2, hidden)), np.zeros((2, hidden)), np.zeros(n_params),
                            np.zeros(n_params), theta, vec.copy(), vec.copy(), vec.copy(), np.zeros(size),
                            np.zeros(size), np.zeros(size), np.zeros((3, size)), np.zeros(size), np.zeros(size),
                            np.zeros(size), -ones[:act_dim], ones[:act_dim], ints, floats)
        linear_policy_action(state, np.zeros(obs_dim), ones, 5.0, np.zeros((act_dim, obs_dim)), vec,
                             -ones[:act_dim], ones[:act_dim], vec.copy())
        count = welford_add_one(state, np.zeros(obs_dim), np.zeros(obs_dim), 0)
        welford_apply(np.zeros(obs_dim), np.zeros(obs_dim), count, np.zeros(obs_dim), np.ones(obs_dim))
