"""PPO-Linear: the clipped-surrogate and value-loss gradients against torch, GAE by hand."""
import numpy as np
import pytest
import torch

from algorithms.ppo_linear import PPOConfig, clipped_surrogate, gae, log_prob_batch


def test_clipped_surrogate_gradient_matches_autograd():
    rng = np.random.default_rng(0)
    n, obs_dim, act_dim, sigma, clip = 200, 5, 2, 0.8, 0.2
    W, b = rng.standard_normal((act_dim, obs_dim)) * 0.3, rng.standard_normal(act_dim) * 0.3
    z, a, adv = rng.standard_normal((n, obs_dim)), rng.standard_normal((n, act_dim)), rng.standard_normal(n)
    logp_old = log_prob_batch(W, b, sigma, z, a) + rng.normal(0, 0.3, n)   # ratios spread over the clip range
    objective, dW, db = clipped_surrogate(W, b, sigma, z, a, logp_old, adv, clip)

    Wt, bt = torch.tensor(W, requires_grad=True), torch.tensor(b, requires_grad=True)
    mean = torch.tensor(z) @ Wt.T + bt
    logp = torch.distributions.Normal(mean, sigma).log_prob(torch.tensor(a)).sum(dim=1)
    ratio = torch.exp(logp - torch.tensor(logp_old))
    advt = torch.tensor(adv)
    surrogate = torch.min(ratio * advt, torch.clamp(ratio, 1 - clip, 1 + clip) * advt).mean()
    surrogate.backward()
    clipped_share = float(((ratio < 1 - clip) | (ratio > 1 + clip)).double().mean())
    assert 0.2 < clipped_share < 0.8                                        # both branches are exercised
    assert objective == pytest.approx(surrogate.item(), abs=1e-12)
    np.testing.assert_allclose(dW, Wt.grad.numpy(), atol=1e-12)
    np.testing.assert_allclose(db, bt.grad.numpy(), atol=1e-12)


class RecordingStep:
    """Stands in for an optimiser: records each direction it is given and leaves the parameters alone."""

    def __init__(self) -> None:
        self.directions: list[np.ndarray] = []

    def step(self, params, direction, lr) -> None:
        self.directions.append(np.array(direction))


def test_value_step_of_learn_matches_autograd_of_the_value_loss():
    """PPOLinear._learn's critic direction is -d/dv [vf_coef mean((V(z) - R)^2)] with R = GAE + V(z), by torch.

    Driven through _learn itself (one epoch, one minibatch = the whole batch, so the shuffle does not matter):
    a dropped factor 2 or a target R = GAE (without + V) changes the direction and fails here. The numpy
    reference path (the compiled one is held to it by tests/test_compiled.py)."""
    from algorithms.agents import ALGORITHMS
    from algorithms.problems import derive_seeds, get_problem, make_env
    from runs.experiment import RunSpec, resolve_config

    config = resolve_config(RunSpec(problem="inverted_pendulum", algo="ppo_linear",
                                    overrides={"horizon": 64, "minibatch_size": 64, "epochs": 1, "vf_coef": 0.7,
                                               "learner": "reference"}))
    seeds = derive_seeds(2)
    agent = ALGORITHMS["ppo_linear"][1](make_env(get_problem("inverted_pendulum")), config,
                                        np.random.default_rng(seeds.agent), seeds.train_env, 10_000)
    agent.critic.params[...] += 0.1 * np.random.default_rng(4).standard_normal(agent.critic.params.shape)
    agent.train(63)                                        # one sample short of the first _learn
    agent.critic_optimizer = RecordingStep()
    batch = [np.array(x) for x in (agent._states, agent._actions, agent._rewards, agent._next_states,
                                   agent._terminated, agent._ended)]
    agent.train(1)
    states, _, rewards, next_states, terminated, ended = batch
    states[63], rewards[63] = agent._states[63], agent._rewards[63]
    next_states[63], terminated[63], ended[63] = agent._next_states[63], agent._terminated[63], agent._ended[63]
    norm = agent.obs_norm                                  # already updated with the batch, as _learn did
    z, z_next = norm(states), norm(next_states)
    critic = agent.critic
    R = gae(rewards, critic.values(z), critic.values(z_next), terminated, ended, config.gamma,
            config.gae_lambda) + critic.values(z)
    params = [torch.tensor(p, requires_grad=True) for p in (critic.W1, critic.b1, critic.W2, critic.b2,
                                                            critic.w3, critic.b3)]
    W1, b1, W2, b2, w3, b3 = params
    vt = torch.tanh(torch.tanh(torch.tensor(z) @ W1 + b1) @ W2 + b2) @ w3 + b3[0]
    (0.7 * ((vt - torch.tensor(R)) ** 2).mean()).backward()
    torch_direction = -np.concatenate([p.grad.numpy().ravel() for p in params])   # ascent on -loss
    assert len(agent.critic_optimizer.directions) == 1
    np.testing.assert_allclose(agent.critic_optimizer.directions[0], torch_direction, rtol=1e-9, atol=1e-12)


def test_gae_hand_computed():
    """Three steps: a truncation after step 0 (bootstraps, cuts the trace), a termination at step 2."""
    gamma, lam = 0.9, 0.5
    rewards = np.array([1.0, 2.0, 3.0])
    values = np.array([0.5, 1.0, 1.5])
    next_values = np.array([4.0, 2.0, 7.0])          # V of the true next states
    terminated = np.array([0.0, 0.0, 1.0])
    ended = np.array([1.0, 0.0, 1.0])
    d0 = 1.0 + 0.9 * 4.0 - 0.5                       # truncation: bootstrap on V(s_1^final)
    d1 = 2.0 + 0.9 * 2.0 - 1.0
    d2 = 3.0 - 1.5                                   # termination: no future
    expected = [d0, d1 + gamma * lam * d2, d2]       # step 0 does not see step 1 (a new episode)
    np.testing.assert_allclose(gae(rewards, values, next_values, terminated, ended, gamma, lam), expected)


def test_gae_with_lambda_one_is_the_discounted_return_minus_value():
    rewards, values = np.array([1.0, 1.0, 1.0, 1.0]), np.zeros(4)
    next_values, flags = np.zeros(4), np.array([0.0, 0.0, 0.0, 1.0])
    adv = gae(rewards, values, next_values, flags, flags, 0.5, 1.0)
    np.testing.assert_allclose(adv, [1.875, 1.75, 1.5, 1.0])


@pytest.mark.parametrize("kwargs, message", [
    ({"horizon": 0}, "horizon must be an integer >= 1"), ({"minibatch_size": 4096}, "must not exceed horizon"),
    ({"clip": 0.0}, "clip must lie in"), ({"gae_lambda": 1.5}, "gae_lambda must lie in"),
    ({"clip_schedule": "cosine"}, "valid clip_schedules: constant, linear"),
    ({"lr_schedule": "cosine"}, "valid lr_schedules: constant, linear"),
])
def test_bad_ppo_config(kwargs, message):
    with pytest.raises(ValueError, match=message):
        PPOConfig(**kwargs)


@pytest.mark.parametrize("switch", [False, True])
def test_truncation_as_termination_drops_the_bootstrap_at_a_time_limit(switch):
    """The authors' PPO1 marks a time-limit end like a termination, so GAE's delta there is
    r - V(s) instead of r + gamma V(s') - V(s). MountainCar under a near-zero policy always truncates at 999."""
    import dataclasses

    from algorithms.agents import ALGORITHMS
    from algorithms.problems import derive_seeds, get_problem, make_env
    from runs.experiment import RunSpec, resolve_config

    config = dataclasses.replace(resolve_config(RunSpec(problem="mountain_car", algo="ppo_linear")),
                                 truncation_as_termination=switch)
    seeds = derive_seeds(0)
    agent = ALGORITHMS["ppo_linear"][1](make_env(get_problem("mountain_car")), config,
                                        np.random.default_rng(seeds.agent), seeds.train_env, 2048)
    agent.train(1000)
    assert agent._ended[998] == 1.0 and agent._ended[:998].sum() == 0.0          # the time limit, at step 999
    assert agent._terminated[998] == float(switch) and agent._terminated[:998].sum() == 0.0
    rewards, values, next_values = np.array([1.0, 2.0]), np.array([0.5, 0.25]), np.array([4.0, 8.0])
    adv = gae(rewards, values, next_values, agent._terminated[997:999], agent._ended[997:999], 0.9, 1.0)
    expected_last = 2.0 - 0.25 + (0.0 if switch else 0.9 * 8.0)                    # by hand
    assert adv[1] == pytest.approx(expected_last)
