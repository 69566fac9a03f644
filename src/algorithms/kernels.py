"""The compiled learner's numba kernels: one call per training sample of RAC / PD-RAC and per test or ARS step,
and PPO-Linear's batch passes (values, log-probabilities, the epochs of minibatch steps). compiled.py drives them
(the arena, the training loop, attach); the maths a reader follows is the numpy reference in rac.py, pdrac.py,
critic.py, policy.py and optim.py (Eqs. 3-5, 17-19, 22 and Fig. 2), which these compute in the same order.

What one call of ``stepwise_sample`` does, after env.step returned (s', r) for the action a_t:
    z(s') = clip((s' - m) / sd, -c, c)                                  (state normaliser)
    V(s), V(s'), dV(s)/dv                                               (Fig. 2)
    delta = r + gamma (1 - terminated) V(s') - V(s)                     (Eq. 3; mask optional)
    critic step on critic_loss_scale * delta * dV(s)/dv                 (Eq. 4; plain or Adam)
    g = delta Phi(s, a),  Phi = [(a - mu) z^T / sigma^2, (a - mu) / sigma^2]
    actor rule: Eq. 5 / Eqs. 18-19 / the authors' windowed rule        (with the period's bookkeeping)
    if the episode goes on: a_{t+1} = clip(W z(s') + b + sigma eps_{t+1})  (Eq. 22)

Arguments: every array of the step lives in one float64 arena (SEGMENTS, laid out by ArenaLayout at the end of this
file, in plain Python beside the codes it lays out; NoiseBlock fills its noise rows), so a call passes two arrays
and five scalars; ``ints`` and ``floats`` (codes below) carry the settings and scalar state.

Frozen numerics: the committed runs, and the campaign's 5M runs that accumulate over many sessions, must rerun
byte-identically, so a change here may change speed but not one bit of the results; tests/compiled_fingerprints.py
holds hashes of short runs made by the code that made those runs. What bounds the speed at these sizes
(paper/tables/benchmark.md): the 256 libm tanh calls of the critic's two forward passes, and under Adam one square
root and one division per parameter.

Floating point: no fastmath, so every sum runs in loop order; the reference's BLAS may sum in another order, so the
two paths agree to rounding, not to the bit, and each path on its own is deterministic; only this one is so across
machines (numpy's BLAS and SIMD kernels follow the CPU,
tests/test_compiled.py::test_the_compiled_numerics_do_not_depend_on_the_cpu). One step stays outside: ARS's update
(ars.py, one np.tensordot per iteration) runs on numpy's OpenBLAS, whose kernel follows the CPU, so an ARS run
reruns to the bit on the OpenBLAS kernel that made it (run.json's blas_cores; paper/errata.md E21).

The JIT cache lives under .venv (or, without one, in the system temp folder), never in the home folder: the first
process on a machine compiles (a few seconds, see the benchmark), later ones load.

Length: over 400 lines, one file on purpose: numba's cache does not see a change in a jitted function defined in
another file (a caller's cached machine code keeps the old callee: numba's documented caching limitation, numba
issue #1833), and these kernels call each other, so all of them live here and a change to any one recompiles all;
the mutation check (src/mutants.py) relies on that too.
"""
from __future__ import annotations

import math
import os
import tempfile
from pathlib import Path

import numpy as np

from algorithms.critic import param_count

if "NUMBA_CACHE_DIR" not in os.environ:       # must be set before numba is imported
    _venv = Path(__file__).resolve().parents[2] / ".venv"     # the repository's .venv
    os.environ["NUMBA_CACHE_DIR"] = str(_venv / "numba-cache" if _venv.is_dir()
                                        else Path(tempfile.gettempdir()) / "pdrac-numba-cache")

import numba

NOISE_BLOCK = 4096
"""Rows of standard-normal action noise drawn from the run's Generator at a time."""

# Codes of the integer settings and state of ``stepwise_sample`` (one int64 array, ``ints``).
OPT_SGD, OPT_ADAM = 0, 1
RULE_RAC, RULE_PERIODIC, RULE_WINDOWED = 0, 1, 2
RULE_CODES = {"rac": RULE_RAC, "periodic": RULE_PERIODIC, "windowed": RULE_WINDOWED}
"""An actor rule's KIND -> its code in ``ints``."""
(I_CRITIC_OPT, I_ACTOR_OPT, I_RULE, I_K, I_OFF_BY_ONE, I_CRITIC_ADAM_T, I_ACTOR_ADAM_T,
 I_PERIOD_K, I_STORED, I_T, I_T0, N_INTS) = range(12)
# ... and of the float ones (one float64 array, ``floats``).
(F_ALPHA, F_BETA, F_GAMMA, F_LOSS_SCALE, F_SIGMA, F_RHO, F_ADAM_EPS, F_OBS_CLIP, F_WEIGHT_SUM,
 N_FLOATS) = range(10)
# The arrays of the compiled step, in their order in the arena (StepwiseState, ArenaLayout).
SEGMENTS = ("floats", "a", "mu", "a_env", "phi", "work", "noise", "theta", "params", "grad", "h1", "h2",
            "critic_m", "critic_v", "actor_m", "actor_v", "anchor", "acc", "window", "z_pair", "obs_mean",
            "obs_std", "low", "high")
(SEG_FLOATS, SEG_A, SEG_MU, SEG_A_ENV, SEG_PHI, SEG_WORK, SEG_NOISE, SEG_THETA, SEG_PARAMS, SEG_GRAD, SEG_H1,
 SEG_H2, SEG_CRITIC_M, SEG_CRITIC_V, SEG_ACTOR_M, SEG_ACTOR_V, SEG_ANCHOR, SEG_ACC, SEG_WINDOW, SEG_Z_PAIR,
 SEG_OBS_MEAN, SEG_OBS_STD, SEG_LOW, SEG_HIGH) = range(len(SEGMENTS))
N_SEGMENTS = len(SEGMENTS)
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
def _critic_offsets(obs_dim, h1_dim, h2_dim):
    """Where b1, W2, b2, w3 and b3 start in the flat params: critic.param_shapes' layout (W1 starts at 0), the
    kernels' one copy of it (tests/test_compiled.py holds the two to each other)."""
    o_b1 = obs_dim * h1_dim
    o_W2 = o_b1 + h1_dim
    o_b2 = o_W2 + h1_dim * h2_dim
    o_w3 = o_b2 + h2_dim
    return o_b1, o_W2, o_b2, o_w3, o_w3 + h2_dim


@jit
def _critic_values_and_grad(params, obs_dim, h1_dim, h2_dim, z_pair, h1, h2, grad):
    """V(s), V(s') for z_pair = [z(s), z(s')]; grad <- dV(s)/d params   (critic.MLPCritic, Fig. 2).

    The flat layout is critic.py's: W1 (obs, h1), b1, W2 (h1, h2), b2, w3 (h2,), b3 (1,). Each matrix
    product accumulates over its inner index in order, written as rows times a scalar so that the
    compiler can vectorise across the outputs.
    """
    o_b1, o_W2, o_b2, o_w3, o_b3 = _critic_offsets(obs_dim, h1_dim, h2_dim)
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
def _segment(arena, meta, k):
    """Segment k of the arena (see ``ArenaLayout``): arena[start_k : start_{k+1}]."""
    return arena[meta[N_INTS + k]:meta[N_INTS + k + 1]]


@jit
def _rows(arena, meta, k, n_rows):
    """Segment k as a C-ordered (n_rows, len / n_rows) matrix."""
    flat = _segment(arena, meta, k)
    return flat.reshape((n_rows, flat.shape[0] // n_rows if n_rows else 0))


@jit
def stepwise_first_action(noise_row, arena, meta) -> bool:
    """The episode's first action from z(s_0) = z_pair[0] and noise row ``noise_row``; False if not finite."""
    z_pair = _rows(arena, meta, SEG_Z_PAIR, 2)
    a = _segment(arena, meta, SEG_A)
    floats = _segment(arena, meta, SEG_FLOATS)
    eps = _rows(arena, meta, SEG_NOISE, NOISE_BLOCK)[noise_row]
    return _sample_action(_segment(arena, meta, SEG_THETA), a.shape[0], z_pair.shape[1], z_pair[0],
                          floats[F_SIGMA], eps, _segment(arena, meta, SEG_LOW), _segment(arena, meta, SEG_HIGH),
                          a, _segment(arena, meta, SEG_MU), _segment(arena, meta, SEG_A_ENV))


@jit
def stepwise_sample(next_obs, reward, terminated, done, noise_row, arena, meta) -> int:
    """Learn from the transition (s, a, r, s') and, unless ``done``, draw the next action with noise row
    ``noise_row``.

    ``terminated`` is already combined with the terminal-mask switch. Returns 0, or 1 if the next
    action is not finite (the run has diverged). Every array lives in ``arena``, laid out by ``meta``
    (``ArenaLayout``), and is updated in place (see the module docstring).
    """
    ints, floats = meta[:N_INTS], _segment(arena, meta, SEG_FLOATS)
    z_pair = _rows(arena, meta, SEG_Z_PAIR, 2)
    h1, h2 = _rows(arena, meta, SEG_H1, 2), _rows(arena, meta, SEG_H2, 2)
    params, critic_grad = _segment(arena, meta, SEG_PARAMS), _segment(arena, meta, SEG_GRAD)
    theta, a, mu = _segment(arena, meta, SEG_THETA), _segment(arena, meta, SEG_A), _segment(arena, meta, SEG_MU)
    phi, work = _segment(arena, meta, SEG_PHI), _segment(arena, meta, SEG_WORK)
    anchor, acc = _segment(arena, meta, SEG_ANCHOR), _segment(arena, meta, SEG_ACC)
    window = _rows(arena, meta, SEG_WINDOW, meta[N_INTS + N_SEGMENTS + 1])
    actor_m, actor_v = _segment(arena, meta, SEG_ACTOR_M), _segment(arena, meta, SEG_ACTOR_V)
    obs_dim, act_dim = z_pair.shape[1], a.shape[0]
    h1_dim, h2_dim = h1.shape[1], h2.shape[1]
    _normalise(next_obs, _segment(arena, meta, SEG_OBS_MEAN), _segment(arena, meta, SEG_OBS_STD),
               floats[F_OBS_CLIP], z_pair[1])
    v_s, v_next = _critic_values_and_grad(params, obs_dim, h1_dim, h2_dim, z_pair, h1, h2, critic_grad)
    delta = reward + (0.0 if terminated else floats[F_GAMMA] * v_next) - v_s          # Eq. 3
    ints[I_CRITIC_ADAM_T] = _optimizer_step(ints[I_CRITIC_OPT], params, critic_grad,            # Eq. 4
                                            floats[F_LOSS_SCALE] * delta, floats[F_ALPHA],
                                            _segment(arena, meta, SEG_CRITIC_M), _segment(arena, meta, SEG_CRITIC_V),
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
    eps = _rows(arena, meta, SEG_NOISE, NOISE_BLOCK)[noise_row]
    finite = _sample_action(theta, act_dim, obs_dim, z_pair[0], floats[F_SIGMA], eps,
                            _segment(arena, meta, SEG_LOW), _segment(arena, meta, SEG_HIGH), a, mu,
                            _segment(arena, meta, SEG_A_ENV))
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


# ----------------------------------------------------------------------------- PPO-Linear's batch passes
# ppo_linear.py's numpy passes call BLAS and numpy's SIMD tanh / exp, whose kernels are chosen at run time
# by the CPU (numpy's X86_V3 / X86_V4 dispatch, OpenBLAS's core type), so that path's bits depend on the
# machine. These loops fix every sum's order and take tanh / exp / log from libm, so the compiled path
# gives the same bits on every x86-64 machine (tests/test_compiled.py checks it under other dispatch).
@jit
def _dense(x, W, out):
    """out = x W for a batch x (n, d_in), W (d_in, d_out); each entry summed over the inner index in order,
    written as rows times a scalar so that the compiler can vectorise across the outputs."""
    for r in range(x.shape[0]):
        for j in range(W.shape[1]):
            out[r, j] = 0.0
        for k in range(x.shape[1]):
            xk = x[r, k]
            for j in range(W.shape[1]):
                out[r, j] += xk * W[k, j]


@jit
def _critic_views(params, obs_dim, h1_dim, h2_dim):
    """W1 (obs, h1), b1, W2 (h1, h2), b2, w3 (h2,), b3 (1,): critic.py's flat layout, as views."""
    o_b1, o_W2, o_b2, o_w3, o_b3 = _critic_offsets(obs_dim, h1_dim, h2_dim)
    return (params[:o_b1].reshape((obs_dim, h1_dim)), params[o_b1:o_W2],
            params[o_W2:o_b2].reshape((h1_dim, h2_dim)), params[o_b2:o_w3], params[o_w3:o_b3], params[o_b3:])


@jit
def critic_forward(params, obs_dim, h1_dim, h2_dim, z, h1, h2, v):
    """critic.MLPCritic.forward for a batch z (n, obs_dim): h1, h2 (n, h) and v (n,) written in place."""
    W1, b1, W2, b2, w3, b3 = _critic_views(params, obs_dim, h1_dim, h2_dim)
    _dense(z, W1, h1)
    for r in range(z.shape[0]):
        for j in range(h1_dim):
            h1[r, j] = math.tanh(h1[r, j] + b1[j])            # h1 = tanh(z W1 + b1)
    _dense(h1, W2, h2)
    for r in range(z.shape[0]):
        for j in range(h2_dim):
            h2[r, j] = math.tanh(h2[r, j] + b2[j])            # h2 = tanh(h1 W2 + b2)
        v[r] = _dot4(h2[r], w3) + b3[0]                       # V = h2 . w3 + b3


@jit
def _critic_backward(params, obs_dim, h1_dim, h2_dim, z, h1, h2, dv, grad):
    """critic.MLPCritic.backward: grad <- sum_r dv_r dV(z_r)/d params, from critic_forward's h1, h2."""
    _, _, W2, _, w3, _ = _critic_views(params, obs_dim, h1_dim, h2_dim)
    gW1, gb1, gW2, gb2, gw3, gb3 = _critic_views(grad, obs_dim, h1_dim, h2_dim)
    n = z.shape[0]
    d2 = np.empty((n, h2_dim))
    d1 = np.empty((n, h1_dim))
    W2T = W2.T.copy()
    grad[:] = 0.0
    for r in range(n):
        gb3[0] += dv[r]
        for j in range(h2_dim):
            gw3[j] += dv[r] * h2[r, j]                                # dV/dw3 = h2
            d2[r, j] = (dv[r] * w3[j]) * (1.0 - h2[r, j] * h2[r, j])  # dV/db2 = w3 (1 - h2^2)
    _dense(d2, W2T, d1)
    for r in range(n):
        for k in range(h1_dim):
            d1[r, k] *= 1.0 - h1[r, k] * h1[r, k]                     # dV/db1 = (W2 d2) (1 - h1^2)
        for k in range(h1_dim):
            hk = h1[r, k]
            for j in range(h2_dim):
                gW2[k, j] += hk * d2[r, j]                            # dV/dW2 = h1 d2^T
        for i in range(obs_dim):
            zi = z[r, i]
            for k in range(h1_dim):
                gW1[i, k] += zi * d1[r, k]                            # dV/dW1 = z d1^T
        for j in range(h2_dim):
            gb2[j] += d2[r, j]
        for k in range(h1_dim):
            gb1[k] += d1[r, k]


@jit
def gaussian_action_into(W, b, sigma, z, eps, out):
    """out = W z + b + sigma eps   (Eq. 22: policy.LinearGaussianPolicy.sample with the draws eps)."""
    _linear_action(W, b, z, out)
    for i in range(out.shape[0]):
        out[i] += sigma * eps[i]


@jit
def _gaussian_log_norm(act_dim, sigma) -> float:
    """The normaliser of Eq. 22's density: act_dim ln(sigma sqrt(2 pi))."""
    return act_dim * math.log(sigma * math.sqrt(2.0 * math.pi))


@jit
def _log_prob_row(W, b, sigma, z_row, a_row, log_norm, mu) -> float:
    """ln pi(a | z) of Eq. 22 for one row; mu <- W z + b; log_norm = _gaussian_log_norm(act_dim, sigma)."""
    _linear_action(W, b, z_row, mu)
    acc = 0.0
    for i in range(mu.shape[0]):
        u = (a_row[i] - mu[i]) / sigma
        acc += u * u
    return -0.5 * acc - log_norm


@jit
def log_prob_rows(W, b, sigma, z, a, out):
    """policy.log_prob_batch: out_r = ln pi(a_r | z_r) of Eq. 22, z (n, obs), a (n, act)."""
    log_norm = _gaussian_log_norm(W.shape[0], sigma)
    mu = np.empty(W.shape[0])
    for r in range(z.shape[0]):
        out[r] = _log_prob_row(W, b, sigma, z[r], a[r], log_norm, mu)


@jit
def _surrogate_gradient(W, b, sigma, z, a, logp_old, adv, clip, direction):
    """ppo_linear.clipped_surrogate's dL/dW, dL/db, written into direction = [dW (act, obs) flat, db]."""
    act_dim, obs_dim = W.shape
    n = z.shape[0]
    direction[:] = 0.0
    gW = direction[:act_dim * obs_dim].reshape((act_dim, obs_dim))
    gb = direction[act_dim * obs_dim:]
    mu = np.empty(act_dim)
    log_norm = _gaussian_log_norm(act_dim, sigma)
    for r in range(n):
        ratio = math.exp(_log_prob_row(W, b, sigma, z[r], a[r], log_norm, mu) - logp_old[r])  # pi / pi_old
        clipped = min(max(ratio, 1.0 - clip), 1.0 + clip)
        if ratio * adv[r] > clipped * adv[r]:                       # the clipped term is the min: no gradient
            continue
        weight = ratio * adv[r] / n
        for i in range(act_dim):
            wu = weight * ((a[r, i] - mu[i]) / sigma**2)            # d ln pi / dW = u z^T, u = (a - mu)/sigma^2
            gb[i] += wu
            for j in range(obs_dim):
                gW[i, j] += wu * z[r, j]


@jit
def ppo_epochs(orders, minibatch, z, actions, logp_old, adv, returns, clip, vf_coef, sigma, beta, alpha, eps,
               theta, act_dim, actor_m, actor_v, actor_t,
               params, obs_dim, h1_dim, h2_dim, critic_m, critic_v, critic_t):
    """ppo_linear.PPOLinear.update_epochs's loop: for each epoch's order (epochs, H) and each whole minibatch of it,
    one Adam ascent step on the clipped surrogate (step size beta), then one on the value loss
    -vf_coef mean((V - R)^2) (step size alpha). Returns the two Adam step counts."""
    n_w = act_dim * obs_dim
    W, b = theta[:n_w].reshape((act_dim, obs_dim)), theta[n_w:]
    actor_direction = np.empty(theta.shape[0])
    critic_grad = np.empty(params.shape[0])
    zb = np.empty((minibatch, obs_dim))
    ab = np.empty((minibatch, act_dim))
    h1 = np.empty((minibatch, h1_dim))
    h2 = np.empty((minibatch, h2_dim))
    v = np.empty(minibatch)
    dv = np.empty(minibatch)
    lb, advb, rb = np.empty(minibatch), np.empty(minibatch), np.empty(minibatch)
    H = orders.shape[1]
    for e in range(orders.shape[0]):
        for start in range(0, H - minibatch + 1, minibatch):
            for r in range(minibatch):
                t = orders[e, start + r]
                zb[r], ab[r] = z[t], actions[t]
                lb[r], advb[r], rb[r] = logp_old[t], adv[t], returns[t]
            _surrogate_gradient(W, b, sigma, zb, ab, lb, advb, clip, actor_direction)
            actor_t = _optimizer_step(OPT_ADAM, theta, actor_direction, 1.0, beta, actor_m, actor_v, actor_t, eps)
            critic_forward(params, obs_dim, h1_dim, h2_dim, zb, h1, h2, v)
            for r in range(minibatch):
                dv[r] = -2.0 * vf_coef * (v[r] - rb[r]) / minibatch     # ascent on -loss
            _critic_backward(params, obs_dim, h1_dim, h2_dim, zb, h1, h2, dv, critic_grad)
            critic_t = _optimizer_step(OPT_ADAM, params, critic_grad, 1.0, alpha, critic_m, critic_v, critic_t, eps)
    return actor_t, critic_t


# ----------------------------------------------------------------------------- the arena (plain Python)
class NoiseBlock:
    """Standard-normal action noise, drawn from the run's Generator NOISE_BLOCK rows at a time.

    Row t is exactly the reference's ``rng.standard_normal(act_dim)`` at sample t, because numpy draws
    a block in the same order as one row after another. ``rows`` may be a view (the arena's). ``next``
    is the next unused row between ``train_stepwise`` calls (its loop counts in a local meanwhile); a
    new block is drawn only when a row is needed and none is left, as the reference draws.
    """

    def __init__(self, act_dim: int, rows: np.ndarray | None = None) -> None:
        self.rows = np.zeros((NOISE_BLOCK, act_dim)) if rows is None else rows
        self.next = NOISE_BLOCK          # nothing drawn yet

    def refill(self, rng: np.random.Generator) -> int:
        """Draw the next NOISE_BLOCK rows; returns the first row's index, 0."""
        rng.standard_normal(out=self.rows)
        return 0


class ArenaLayout:
    """Where each array of the compiled step lives in one float64 ``arena`` (so a kernel call takes 2
    arrays, not 25: numba's per-argument dispatch cost was a tenth of a sample).

    ``meta`` (int64) holds the integer settings and state ``ints`` (N_INTS entries), then the start of
    each of the SEGMENTS and the arena's end, then the number of rows of the actor rule's window.
    """

    def __init__(self, sizes: dict[str, int], window_rows: int) -> None:
        starts = np.concatenate([[0], np.cumsum([sizes[name] for name in SEGMENTS])])
        self.meta = np.zeros(N_INTS + N_SEGMENTS + 2, dtype=np.int64)
        self.meta[N_INTS:N_INTS + N_SEGMENTS + 1] = starts
        self.meta[N_INTS + N_SEGMENTS + 1] = window_rows
        self.arena = np.zeros(int(starts[-1]))
        self._starts = {name: (int(starts[k]), int(starts[k + 1])) for k, name in enumerate(SEGMENTS)}

    @classmethod
    def for_dimensions(cls, obs_dim: int, act_dim: int, hidden: tuple[int, int], window_rows: int = 0,
                       adam: bool = False) -> ArenaLayout:
        """A zeroed arena for a policy (obs_dim, act_dim) and a critic of these hidden widths, with an actor
        window of ``window_rows`` rows and, with ``adam``, room for both optimisers' moments."""
        size, (h1, h2) = act_dim * obs_dim + act_dim, hidden
        n_params = param_count(obs_dim, hidden)
        sizes = {"floats": N_FLOATS, "noise": NOISE_BLOCK * act_dim, "params": n_params, "grad": n_params,
                 "critic_m": n_params * adam, "critic_v": n_params * adam, "actor_m": size * adam,
                 "actor_v": size * adam, "h1": 2 * h1, "h2": 2 * h2, "window": window_rows * size,
                 "z_pair": 2 * obs_dim, "obs_mean": obs_dim, "obs_std": obs_dim,
                 **dict.fromkeys(("a", "mu", "a_env", "low", "high"), act_dim),
                 **dict.fromkeys(("phi", "work", "theta", "anchor", "acc"), size)}
        return cls(sizes, window_rows)

    def view(self, name: str, shape: tuple[int, ...] | None = None) -> np.ndarray:
        start, stop = self._starts[name]
        flat = self.arena[start:stop]
        return flat if shape is None else flat.reshape(shape)
