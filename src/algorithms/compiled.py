"""The compiled learner: the Python side of the fast path of RAC / PD-RAC, ARS and PPO-Linear, whose numba kernels
are in kernels.py.

The code a reader follows for the maths is the numpy reference in rac.py, pdrac.py, critic.py, policy.py and
optim.py (Eqs. 3-5, 17-19, 22 and Fig. 2); kernels.py computes the same steps in the same order, fused into
compiled functions, because at these sizes numpy's fixed per-call cost, not arithmetic, was most of a sample
(paper/tables/benchmark.md). ``attach`` puts an agent the reference code built on this path, replacing the methods
its class lists in HOOKS on that instance with kernels of the same signatures (StepwiseHooks, PPOHooks, ARSHooks:
the type checker holds each to its class's method); algorithms/agents.py calls it when the config field
``learner`` says ``compiled`` (``--set learner=reference`` keeps the numpy); tests/test_compiled.py holds the two
paths to 1e-10 relative after 5,000 samples on every problem and preset. This module reaches the reference objects
only through public names (StepwiseState through state() / load_state() and a rule's KIND; the PPO and ARS kernels
through the optimiser's and the statistics' public arrays); tests/test_layout.py checks that it touches no private
attribute.

What stays in Python (train_stepwise): env.step, the training-reward layer (problems.py), the state normaliser's
episode-end update and the step-size schedule (rac.py), and refilling the noise block. During a ``train_stepwise``
call the arena holds working copies of the agent's arrays, copied in before and back after it (StepwiseState).

Noise: the standard-normal draws come from the run's own numpy Generator in blocks of NOISE_BLOCK rows, so row t
of the blocks is exactly what the reference draws at sample t; a block's unused rest is part of the agent (and so
of a checkpoint).
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from algorithms.critic import param_count
from algorithms.kernels import (
    F_ADAM_EPS,
    F_ALPHA,
    F_BETA,
    F_GAMMA,
    F_LOSS_SCALE,
    F_OBS_CLIP,
    F_RHO,
    F_SIGMA,
    F_WEIGHT_SUM,
    I_ACTOR_ADAM_T,
    I_ACTOR_OPT,
    I_CRITIC_ADAM_T,
    I_CRITIC_OPT,
    I_K,
    I_OFF_BY_ONE,
    I_PERIOD_K,
    I_RULE,
    I_STORED,
    I_T,
    I_T0,
    N_FLOATS,
    N_INTS,
    NOISE_BLOCK,
    OPT_ADAM,
    OPT_SGD,
    RULE_CODES,
    RULE_PERIODIC,
    RULE_RAC,
    RULE_WINDOWED,
    ArenaLayout,
    NoiseBlock,
    critic_forward,
    gaussian_action_into,
    linear_policy_action,
    log_prob_rows,
    ppo_epochs,
    stepwise_first_action,
    stepwise_sample,
    welford_add_one,
    welford_apply,
)
from algorithms.optim import RunDiverged
from algorithms.policy import FrozenLinearPolicy


class StepwiseState:
    """The compiled path's arrays for one RAC / PD-RAC agent.

    Between ``train_stepwise`` calls the agent's own objects hold all learned state (checkpoints,
    ``parameters()`` and the test episodes read them). During a call the kernels work on copies in
    one arena: ``load`` copies the agent's arrays and the scalar state of its optimisers and actor
    rule in, ``store`` copies them back, so there is one truth at any time outside a call. The
    step's own arrays (the pending action, its noise block, the settings) live in the arena
    throughout, as views; ``ints`` and ``floats`` carry the settings and the scalar state.
    """

    _VIEWS = ("layout", "_agent_arrays")

    def __init__(self, agent) -> None:
        cfg, policy, critic, rule = agent.config, agent.policy, agent.critic, agent.actor_rule
        act_dim, obs_dim, size = policy.act_dim, policy.obs_dim, policy.theta.size
        rule_state, empty = rule.state(), np.zeros(0)
        critic_moments, actor_moments = agent.critic_optimizer.state(), rule_state.get("optimizer", {})
        self._agent_arrays = {       # segment -> the agent's array it mirrors during a call (copied both ways)
            "theta": policy.theta, **critic.state(), "z_pair": agent.z_pair,
            "critic_m": critic_moments.get("m", empty), "critic_v": critic_moments.get("v", empty),
            "actor_m": actor_moments.get("m", empty), "actor_v": actor_moments.get("v", empty),
            "anchor": rule_state.get("anchor", empty), "acc": rule_state.get("acc", empty),
            "window": rule_state.get("buffer", np.zeros((0, size)))}
        h1_dim, h2_dim = critic.b1.size, critic.b2.size
        sizes = {"floats": N_FLOATS, "a": act_dim, "mu": act_dim, "a_env": act_dim, "phi": size, "work": size,
                 "noise": NOISE_BLOCK * act_dim, "obs_mean": obs_dim, "obs_std": obs_dim, "low": act_dim,
                 "high": act_dim, "h1": 2 * h1_dim, "h2": 2 * h2_dim,      # the critic's activations: scratch
                 **{name: array.size for name, array in self._agent_arrays.items()}}
        self.layout = ArenaLayout(sizes, self._agent_arrays["window"].shape[0])
        view = self.layout.view
        view("low")[...], view("high")[...] = agent.action_low, agent.action_high      # fixed by the env
        self.noise = NoiseBlock(act_dim, view("noise", (NOISE_BLOCK, act_dim)))
        self.a, self.mu, self.a_env, self.phi, self.work = (view(n) for n in ("a", "mu", "a_env", "phi", "work"))
        self.ints, self.floats = self.layout.meta[:N_INTS], view("floats")
        self.ints[I_CRITIC_OPT] = self.ints[I_ACTOR_OPT] = OPT_ADAM if cfg.optimizer == "adam" else OPT_SGD
        self.ints[I_RULE] = RULE_CODES[rule.KIND]
        self.ints[I_K] = getattr(cfg, "K", 1)
        self.ints[I_OFF_BY_ONE] = int(getattr(cfg, "window_off_by_one", False))
        self.floats[F_GAMMA], self.floats[F_LOSS_SCALE] = cfg.gamma, cfg.critic_loss_scale
        self.floats[F_SIGMA], self.floats[F_RHO] = policy.sigma, getattr(cfg, "rho", 1.0)
        self.floats[F_ADAM_EPS], self.floats[F_OBS_CLIP] = cfg.adam_eps, cfg.obs_clip

    def load(self, agent) -> None:
        """The agent's arrays, its state normaliser and its scalar state into the arena."""
        for name, array in self._agent_arrays.items():
            self.layout.view(name, array.shape)[...] = array
        self.load_normaliser(agent.obs_norm)
        ints, floats, rule_state = self.ints, self.floats, agent.actor_rule.state()
        ints[I_CRITIC_ADAM_T] = agent.critic_optimizer.state().get("t", 0)
        ints[I_ACTOR_ADAM_T] = rule_state.get("optimizer", {}).get("t", 0)
        ints[I_PERIOD_K], floats[F_WEIGHT_SUM] = rule_state.get("k", 0), rule_state.get("weight_sum", 0.0)
        ints[I_STORED], ints[I_T], ints[I_T0] = (rule_state.get(name, 0) for name in ("stored", "t", "t0"))
        if not agent.at_episode_boundary:
            floats[F_ALPHA], floats[F_BETA] = agent.step_sizes

    def load_normaliser(self, obs_norm) -> None:
        """The state normaliser's mean and std into the arena (read only by the kernels; its episode-end
        update replaces the arrays, so they are read afresh, not mirrored)."""
        self.layout.view("obs_mean")[...] = obs_norm.mean
        self.layout.view("obs_std")[...] = obs_norm.std

    def store(self, agent) -> None:
        """The arena's learned arrays back into the agent's own (the arrays its objects' state() handed out, in
        place), then its scalar state through load_state."""
        for name, array in self._agent_arrays.items():
            array[...] = self.layout.view(name, array.shape)
        ints, floats, optimizer, rule = self.ints, self.floats, agent.critic_optimizer, agent.actor_rule
        optimizer.load_state(_replaced(optimizer.state(), t=int(ints[I_CRITIC_ADAM_T])))
        rule_state = _replaced(rule.state(), k=int(ints[I_PERIOD_K]), weight_sum=float(floats[F_WEIGHT_SUM]),
                               stored=int(ints[I_STORED]), t=int(ints[I_T]), t0=int(ints[I_T0]))
        if "optimizer" in rule_state:
            rule_state["optimizer"] = _replaced(rule_state["optimizer"], t=int(ints[I_ACTOR_ADAM_T]))
        rule.load_state(rule_state)


def _replaced(state: dict, **scalars) -> dict:
    """``state`` (an object's state()) with those of ``scalars`` it has replaced: the rest stays as it was."""
    return {key: scalars.get(key, value) for key, value in state.items()}


def train_stepwise(agent, n_samples: int) -> None:
    """rac.StepwiseActorCritic.train on the compiled path: the same loop, one kernel call per sample.

    The per-sample Python is kept to env.step, the reward layer and the kernel call; the counters
    live in locals and are written back to the agent where Python code reads them (episode ends, the
    loop's end).
    """
    state: StepwiseState = agent.compiled
    cfg, env, rng, obs_norm = agent.config, agent.env, agent.rng, agent.obs_norm
    arena, meta, floats, noise, a_env = state.layout.arena, state.layout.meta, state.floats, state.noise, state.a_env
    view = state.layout.view
    z_pair, theta, params = view("z_pair", (2, -1)), view("theta"), view("params")     # the working copies
    reward_processor = agent.reward_processor
    mask_terminal, identity_reward = cfg.terminal_mask, reward_processor.is_identity
    state.load(agent)
    samples, row, episode_return = agent.samples, noise.next, agent.episode_return
    states, next_obs = agent.episode_states, None
    try:
        for _ in range(n_samples):
            if next_obs is None and agent.at_episode_boundary:
                agent.samples = samples          # the episode's step sizes follow the sample count
                agent.begin_episode()           # env reset, z(s_0), the episode's step sizes
                states, episode_return = agent.episode_states, 0.0
                z_pair[0] = agent.z_pair[0]
                floats[F_ALPHA], floats[F_BETA] = agent.step_sizes
                if row == NOISE_BLOCK:
                    row = noise.refill(rng)
                finite = stepwise_first_action(row, arena, meta)
                row += 1
                if not finite:
                    raise RunDiverged.at(samples, "action", cfg)
            next_obs, reward, terminated, truncated, _ = env.step(a_env)
            episode_return += reward
            r = float(reward if identity_reward else reward_processor(reward, next_obs))
            done = bool(terminated or truncated)
            if not done and row == NOISE_BLOCK:
                row = noise.refill(rng)
            status = stepwise_sample(next_obs, r, bool(terminated and mask_terminal), done, row, arena, meta)
            samples += 1
            if done:
                agent.samples, agent.episode_return = samples, episode_return
                obs_norm.update(np.asarray(states))
                state.load_normaliser(obs_norm)
                states.clear()
                agent.end_episode()
                next_obs = None
                agent.check_finite(theta, params)
            else:
                row += 1
                states.append(next_obs)
                if status:
                    raise RunDiverged.at(samples, "action", cfg)
    finally:
        agent.samples, noise.next = samples, row
        if next_obs is not None:                 # mid-episode: the env's current state
            agent.hold_episode(next_obs, episode_return)
        state.store(agent)


def gaussian_action(policy, z: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """policy.sample(z, rng) on the compiled path: the same draw from ``rng``, W z + b summed in order."""
    out = np.empty(policy.act_dim)
    gaussian_action_into(policy.W, policy.b, policy.sigma, z, rng.standard_normal(policy.act_dim), out)
    return out


def critic_values(critic, z: np.ndarray) -> np.ndarray:
    """critic.values(z) on the compiled path: V for a batch (n, obs_dim) -> (n,)."""
    n, h1_dim, h2_dim = z.shape[0], critic.b1.shape[0], critic.b2.shape[0]
    v = np.empty(n)
    critic_forward(critic.params, z.shape[1], h1_dim, h2_dim, np.ascontiguousarray(z, dtype=np.float64),
                    np.empty((n, h1_dim)), np.empty((n, h2_dim)), v)
    return v


def log_probs(policy, z: np.ndarray, a: np.ndarray) -> np.ndarray:
    """policy.log_prob_batch(W, b, sigma, z, a) on the compiled path: (n, obs), (n, act) -> (n,)."""
    out = np.empty(z.shape[0])
    log_prob_rows(policy.W, policy.b, policy.sigma, z, a, out)
    return out


def ppo_update(agent, orders: np.ndarray, z: np.ndarray, actions: np.ndarray, logp_old: np.ndarray,
               adv: np.ndarray, returns: np.ndarray, clip: float, alpha: float, beta: float) -> None:
    """The epochs of ppo_linear.PPOLinear.update_epochs on the compiled path, in place on the agent's policy,
    critic and both Adam states; ``orders`` (epochs, H) are the epochs' shuffles, drawn by the caller."""
    cfg, policy, critic = agent.config, agent.policy, agent.critic
    actor_adam, critic_adam = agent.actor_optimizer, agent.critic_optimizer
    actor_adam.t, critic_adam.t = ppo_epochs(
        orders, cfg.minibatch_size, z, actions, logp_old, adv, returns, clip, cfg.vf_coef, policy.sigma, beta,
        alpha, cfg.adam_eps, policy.theta, policy.act_dim, actor_adam.m, actor_adam.v, actor_adam.t,
        critic.params, policy.obs_dim, critic.b1.shape[0], critic.b2.shape[0], critic_adam.m, critic_adam.v,
        critic_adam.t)


class FrozenCompiledPolicy(FrozenLinearPolicy):
    """policy.FrozenLinearPolicy's deterministic action on this path: W z(s) + b summed in order
    (linear_policy_action), the sums a compiled run's own tests took."""

    def __init__(self, parameters: dict[str, np.ndarray], low: np.ndarray, high: np.ndarray) -> None:
        super().__init__(parameters, low, high)
        self.action = np.zeros(self.W.shape[0])

    def deterministic_action(self, obs: np.ndarray) -> np.ndarray:
        linear_policy_action(obs, self.mean, self.std, self.clip, self.W, self.b, self.low, self.high, self.action)
        return self.action


TestAction = Callable[[np.ndarray], np.ndarray]
"""Learner.deterministic_action: obs -> the test action."""


@dataclass(frozen=True)
class StepwiseHooks:
    """What attach puts on a RAC / PD-RAC agent (rac.StepwiseActorCritic's HOOKS and its parent's), each field typed
    as the method it replaces: the type checker holds the kernels to these types here and the reference methods to
    them in tests/test_compiled.py, so the compiled agent is a Learner as the reference one is."""

    train: Callable[[int], None]
    deterministic_action: TestAction


@dataclass(frozen=True)
class PPOHooks:
    """What attach puts on a PPO-Linear agent (ppo_linear.PPOLinear's HOOKS and its parent's), typed likewise."""

    deterministic_action: TestAction
    sample_action: Callable[[np.ndarray], np.ndarray]
    batch_values: Callable[[np.ndarray], np.ndarray]
    batch_log_probs: Callable[[np.ndarray, np.ndarray], np.ndarray]
    update_epochs: Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, float, float, float], None]


@dataclass(frozen=True)
class ARSHooks:
    """What attach puts on an ARS agent (ars.ARS's HOOKS), typed likewise."""

    policy_action: Callable[[np.ndarray, np.ndarray], np.ndarray]


@dataclass(frozen=True)
class StatsHooks:
    """What attach puts on an ARS agent's state statistics (ars.RunningStateStats's HOOKS), typed likewise."""

    add_and_apply_one: Callable[[np.ndarray], None]


def attach(agent: object) -> None:
    """Put ``agent``, as the reference code built it, on the compiled path: each method its class lists in HOOKS is
    replaced on this instance by this module's kernel for it (the same maths, the same draws from the run's
    Generator, sums in a fixed order), as a typed hook record (StepwiseHooks, PPOHooks, ARSHooks, StatsHooks).
    algorithms/agents.py calls it when ``config.learner == "compiled"``."""
    from algorithms.ars import ARS
    from algorithms.ppo_linear import PPOLinear
    from algorithms.rac import StepwiseActorCritic

    if any(name in vars(agent) for name in getattr(type(agent), "HOOKS", ())):
        raise ValueError("this agent is on the compiled path already (a second arena would drop its drawn noise)")
    if isinstance(agent, StepwiseActorCritic):                 # RAC and PD-RAC: one kernel call per sample
        agent.compiled = StepwiseState(agent)
        _put(agent, StepwiseHooks(train=lambda n_samples: train_stepwise(agent, n_samples),
                                  deterministic_action=_linear_test_action(agent)))
    elif isinstance(agent, PPOLinear):                         # PPO-Linear: the batch passes
        _put(agent, PPOHooks(deterministic_action=_linear_test_action(agent),
                             sample_action=lambda z: gaussian_action(agent.policy, z, agent.rng),
                             batch_values=lambda z: critic_values(agent.critic, z),
                             batch_log_probs=lambda z, actions: log_probs(agent.policy, z, actions),
                             update_epochs=lambda z, actions, logp_old, adv, returns, clip, alpha, beta:
                             _ppo_update_epochs(agent, z, actions, logp_old, adv, returns, clip, alpha, beta)))
    elif isinstance(agent, ARS):                               # ARS: each step's action and state statistics
        _put(agent, ARSHooks(policy_action=_ars_action(agent)))
        _put(agent.stats, StatsHooks(add_and_apply_one=_welford_step(agent.stats)))
    else:
        raise TypeError(f"no compiled path for a {type(agent).__qualname__}")


def _put(target: object, hooks: StepwiseHooks | PPOHooks | ARSHooks | StatsHooks) -> None:
    """Each of ``hooks`` on the instance ``target``, under its field's name (the method it stands in for)."""
    vars(target).update({field.name: getattr(hooks, field.name) for field in fields(hooks)})


def _linear_test_action(agent: Any) -> TestAction:
    """An actor-critic agent's deterministic_action on this path: clip(W z(s) + b) into one buffer."""
    out = np.zeros(agent.policy.act_dim)

    def deterministic_action(obs: np.ndarray) -> np.ndarray:
        norm, policy = agent.obs_norm, agent.policy
        if not linear_policy_action(obs, norm.mean, norm.std, norm.clip, policy.W, policy.b, agent.action_low,
                                    agent.action_high, out):
            raise RunDiverged.at(agent.samples, "test action", agent.config)
        return out
    return deterministic_action


def _ppo_update_epochs(agent: Any, z: np.ndarray, actions: np.ndarray, logp_old: np.ndarray, adv: np.ndarray,
                       returns: np.ndarray, clip: float, alpha: float, beta: float) -> None:
    """ppo_linear.PPOLinear.update_epochs on this path: the epochs' shuffles drawn first, in the reference's order."""
    cfg = agent.config
    orders = np.stack([agent.rng.permutation(cfg.horizon) for _ in range(cfg.epochs)])
    ppo_update(agent, orders, z, actions, logp_old, adv, returns, clip, alpha, beta)


def _ars_action(agent: Any) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
    """ars.ARS.policy_action on this path: clip(policy z(s)) (no bias, no state clip) into one buffer."""
    act_dim = agent.action_low.shape[0]
    no_bias, out, stats = np.zeros(act_dim), np.zeros(act_dim), agent.stats

    def policy_action(policy: np.ndarray, obs: np.ndarray) -> np.ndarray:
        if not linear_policy_action(obs, stats.applied_mean, stats.applied_std, np.inf, policy, no_bias,
                                    agent.action_low, agent.action_high, out):
            raise RunDiverged.at(agent.samples, "action", agent.config)
        return out
    return policy_action


def _welford_step(stats: Any) -> Callable[[np.ndarray], None]:
    """ars.RunningStateStats.add_and_apply_one on this path: one Welford update, then the applied statistics."""
    def add_and_apply_one(state: np.ndarray) -> None:
        stats.count = welford_add_one(state, stats.mean, stats.m2, stats.count)
        welford_apply(stats.mean, stats.m2, stats.count, stats.applied_mean, stats.applied_std)
    return add_and_apply_one


def warm_up() -> None:
    """Run every kernel once on small inputs (float32 and float64 states): compiles them, or loads them
    from the JIT cache, so that a process pays this once before its first sample (see the benchmark)."""
    obs_dim, act_dim = 3, 2
    layout = ArenaLayout.for_dimensions(obs_dim, act_dim, (4, 4), window_rows=3, adam=True)
    ints, floats = layout.meta[:N_INTS], layout.view("floats")
    ints[I_K], floats[F_SIGMA], floats[F_OBS_CLIP], floats[F_RHO] = 2, 1.0, 5.0, 0.5
    layout.view("obs_std")[:] = layout.view("high")[:] = 1.0
    layout.view("low")[:] = -1.0
    ones, vec = np.ones(obs_dim), np.zeros(act_dim)
    for dtype in (np.float32, np.float64):
        state = np.ones(obs_dim, dtype=dtype)
        stepwise_first_action(0, layout.arena, layout.meta)
        for rule in (RULE_RAC, RULE_PERIODIC, RULE_WINDOWED):
            ints[I_RULE] = rule
            stepwise_sample(state, 0.0, False, False, 0, layout.arena, layout.meta)
        linear_policy_action(state, np.zeros(obs_dim), ones, 5.0, np.zeros((act_dim, obs_dim)), vec,
                             -ones[:act_dim], ones[:act_dim], vec.copy())
        count = welford_add_one(state, np.zeros(obs_dim), np.zeros(obs_dim), 0)
        welford_apply(np.zeros(obs_dim), np.zeros(obs_dim), count, np.zeros(obs_dim), np.ones(obs_dim))
    # PPO-Linear's batch passes (its states are always float64: the normaliser's output).
    n_params = param_count(obs_dim, (4, 4))
    params, theta = np.zeros(n_params), np.zeros(act_dim * obs_dim + act_dim)
    z, actions, rows = np.ones((2, obs_dim)), np.zeros((2, act_dim)), np.zeros(2)
    W, b = theta[:act_dim * obs_dim].reshape((act_dim, obs_dim)), theta[act_dim * obs_dim:]
    gaussian_action_into(W, b, 1.0, z[0], vec, vec.copy())
    critic_forward(params, obs_dim, 4, 4, z, np.empty((2, 4)), np.empty((2, 4)), rows.copy())
    log_prob_rows(W, b, 1.0, z, actions, rows.copy())
    ppo_epochs(np.zeros((1, 2), dtype=np.int64), 2, z, actions, rows, rows, rows, 0.2, 0.5, 1.0, 1e-4, 1e-4, 1e-5,
                theta, act_dim, np.zeros_like(theta), np.zeros_like(theta), 0, params, obs_dim, 4, 4,
                np.zeros(n_params), np.zeros(n_params), 0)
