"""The reference loop of RAC / PD-RAC / ARS (``learner="reference"``) gives bit-identical results to a second,
independently written textbook copy of it (the compiled path is tests/test_compiled.py).

The reference replaces np.clip by min(max(.)), reuses mu(z) and converts values to Python floats. None of that may
change a single bit: here the textbook copy (written out below) runs beside it on every problem, under both presets,
and the parameters, episode returns and RNG state must be equal with ``==``, not ``allclose``. Being computed on the
same machine, the comparison holds whatever BLAS kernel the CPU selects.
"""
import numpy as np
import pytest

from algorithms.agents import ALGORITHMS
from algorithms.ars import ARS
from algorithms.critic import MLPCritic, td_error
from algorithms.optim import PlainStep
from algorithms.pdrac import PeriodicPrimalDualRule
from algorithms.problems import PROBLEMS, derive_seeds, get_problem, make_env
from runs.experiment import RunSpec, resolve_config

STEPS = 1500


def plain_values_and_grad(critic: MLPCritic, z_pair: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Fig. 2's forward pass for both rows and dV(s)/dparams, allocating as it goes."""
    h1 = np.tanh(z_pair @ critic.W1 + critic.b1)
    h2 = np.tanh(h1 @ critic.W2 + critic.b2)
    v = h2 @ critic.w3 + critic.b3[0]
    d2 = critic.w3 * (1.0 - h2[0] * h2[0])
    d1 = (critic.W2 @ d2) * (1.0 - h1[0] * h1[0])
    grad = np.concatenate([(z_pair[0][:, None] * d1[None, :]).ravel(), d1,
                           (h1[0][:, None] * d2[None, :]).ravel(), d2, h2[0], [1.0]])
    return v, grad


def plain_train(agent, n_samples: int) -> None:
    """The step-wise loop of rac.py written plainly: np.clip, fresh arrays, mu recomputed."""
    cfg, policy, critic = agent.config, agent.policy, agent.critic
    plain_steps = isinstance(agent.critic_optimizer, PlainStep)
    z_next = None                      # z(s') of the previous sample, the next sample's z(s)
    for _ in range(n_samples):
        if agent._obs is None:
            agent.begin_episode()
            z = np.clip((agent._obs - agent.obs_norm.mean) / agent.obs_norm.std, -cfg.obs_clip, cfg.obs_clip)
        else:
            z = z_next
        a = (policy.W @ z + policy.b) + policy.sigma * agent.rng.standard_normal(policy.act_dim)
        next_obs, reward, terminated, truncated, _ = agent.env.step(np.clip(a, agent.action_low, agent.action_high))
        agent._episode_return += reward
        r = reward if agent.reward_processor.is_identity else agent.reward_processor(reward, next_obs)
        z_next = np.clip((next_obs - agent.obs_norm.mean) / agent.obs_norm.std, -cfg.obs_clip, cfg.obs_clip)
        v, grad = plain_values_and_grad(critic, np.stack([z, z_next]))
        delta = td_error(r, v[0], v[1], cfg.gamma, terminated and cfg.terminal_mask)
        critic_step = grad * (cfg.critic_loss_scale * delta)
        if plain_steps:
            critic.params += agent._alpha * critic_step
        else:
            agent.critic_optimizer.step(critic.params, critic_step, agent._alpha)
        u = (a - (policy.W @ z + policy.b)) / policy.sigma**2
        g = np.concatenate([(u[:, None] * z[None, :]).ravel(), u]) * delta
        rule = agent.actor_rule
        if isinstance(rule, PeriodicPrimalDualRule):         # Eqs. 18-19, plainly
            policy.theta += agent._beta * g
            rule.acc = rule.rho * rule.acc + g
            rule.weight_sum = rule.rho * rule.weight_sum + 1.0
            rule.k += 1
            if rule.k == rule.K:
                policy.theta[...] = rule.anchor + rule.acc * (agent._beta * (rule.K / rule.weight_sum))
                rule._restart(policy.theta)
        elif plain_steps and type(rule).__name__ == "RegularGradientStep":
            policy.theta += agent._beta * g
        else:
            rule.step(policy.theta, g, agent._beta)
        agent.samples += 1
        if terminated or truncated:
            agent.obs_norm.update(np.asarray(agent._episode_states))
            rule.end_episode(policy.theta, agent._beta)
            agent.end_episode()
        else:
            agent._obs = next_obs
            agent._episode_states.append(next_obs)


def plain_ars_train(agent: ARS, n_samples: int) -> None:
    """ARS.train with its action written plainly with np.clip (ARS's only hot-loop change: clip_to_bounds), put on
    the instance where the compiled path puts its own (ARS.HOOKS)."""
    def plain_action(policy: np.ndarray, obs: np.ndarray) -> np.ndarray:
        return np.clip(policy @ agent.stats(obs), agent.action_low, agent.action_high)

    vars(agent)["policy_action"] = plain_action
    agent.train(n_samples)


def _agent(problem: str, algo: str, preset: str):
    spec = RunSpec(problem=problem, algo=algo, preset=preset, steps=STEPS, overrides={"learner": "reference"})
    seeds = derive_seeds(3)
    return ALGORITHMS[algo][1](make_env(get_problem(problem)), resolve_config(spec),
                               np.random.default_rng(seeds.agent), seeds.train_env, STEPS)


def test_plain_critic_pass_equals_the_reference_one():
    rng = np.random.default_rng(0)
    for obs_dim in (2, 5, 24):
        critic = MLPCritic(obs_dim, rng)
        critic.params += 0.3 * rng.standard_normal(critic.params.size)
        for _ in range(50):
            z_pair = rng.uniform(-5, 5, (2, obs_dim))
            v_plain, grad_plain = plain_values_and_grad(critic, z_pair)
            v_s, v_next = critic.values_and_grad(z_pair)
            assert (v_s, v_next) == tuple(v_plain.tolist())
            assert np.array_equal(critic.grad, grad_plain)


@pytest.mark.slow
@pytest.mark.parametrize("problem", sorted(PROBLEMS))
@pytest.mark.parametrize("preset", ["paper", "authors"])
@pytest.mark.parametrize("algo", ["rac", "pdrac", "ars"])
def test_fast_loop_is_bit_identical_to_the_plain_loop(problem, preset, algo):
    fast, plain = _agent(problem, algo, preset), _agent(problem, algo, preset)
    fast.train(STEPS)
    (plain_ars_train if algo == "ars" else plain_train)(plain, STEPS)
    a, b = fast.parameters(), plain.parameters()
    assert a.keys() == b.keys()
    for key in a:
        assert np.array_equal(a[key], b[key]), key
    assert fast.finished_episode_returns == plain.finished_episode_returns
    assert fast.rng.bit_generator.state == plain.rng.bit_generator.state
