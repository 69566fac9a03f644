"""Sec. II-B, Eqs. 3-5: RAC, the step-wise Regular-gradient Actor-Critic (Bhatnagar et al. 2009).

Every env step, in this order (Algorithm 1 lines 5-8 and Eq. 5):
  1. a_t ~ pi_theta(. | s_t)                                        (Eq. 22, policy.py)
  2. step the env: r_{t+1}, s_{t+1}, terminated, truncated
  3. delta_t = r_{t+1} + gamma (1 - terminated) V(s_{t+1}) - V(s_t)  (Eq. 3, critic.py)
  4. critic:  v <- v + alpha delta_t dV(s_t)/dv                      (Eq. 4)
  5. actor:   g_t = delta_t Phi(s_t, a_t), then the actor rule        (RAC: Eq. 5; PD-RAC: pdrac.py)
Both updates use the delta_t computed from the critic before its update. At an episode end
(termination or truncation) the state normaliser takes the episode's states, the actor rule is
told (PD-RAC re-anchors, Alg. 1 line 19) and the env is reset.

The ``paper`` preset runs exactly that with plain steps. The authors' code differs in named switches
(paper/authors_code.md §2): ``optimizer="adam"``, ``lr_schedule="linear"`` (step sizes times
max(1 - samples/total, 0), fixed at each episode start), ``terminal_mask=False``, the reward layer
(``reward_normalisation``, ``mountain_car_shaping``) and ``critic_loss_scale``.

PD-RAC (pdrac.py) is this same loop with another actor rule: that is how "with rho = 1 PD-RAC is
RAC" becomes a statement the tests can check on real trajectories.

This is the reference a reader checks the maths against: plain numpy, one line per equation (the runs use
compiled.py's fused version of the same loop, chosen by algorithms/agents.py and held to this one by
tests/test_compiled.py; tests/test_hot_loop.py holds it to a second, independently written copy).
"""
from __future__ import annotations

from dataclasses import dataclass

import gymnasium as gym
import numpy as np

from algorithms.actor_critic import LinearActorCriticAgent, LinearActorCriticConfig
from algorithms.critic import td_error
from algorithms.names import check_choice
from algorithms.optim import OPTIMIZERS, RunDiverged, make_optimizer


@dataclass(frozen=True)
class RACConfig(LinearActorCriticConfig):
    """Hyper-parameters of RAC (Table I): the shared ones plus RAC's step rule; PD-RAC adds rho and K."""

    terminal_mask: bool = True
    """Drop gamma V(s') at a true termination (Eq. 3 read correctly); the authors' code does not."""
    optimizer: str = "sgd"
    """Step rule of critic and actor: ``sgd`` = the paper's plain steps, ``adam`` = the authors' Adam."""
    critic_loss_scale: float = 1.0
    """Critic step on scale * delta * dV/dv: 1 = Eq. 4 (loss 0.5 (y - V)^2); the authors' PD-RAC uses (y - V)^2 = 2."""

    def __post_init__(self) -> None:
        super().__post_init__()
        if not self.critic_loss_scale > 0:
            raise ValueError(f"critic_loss_scale must be > 0, got {self.critic_loss_scale}")
        check_choice("optimizer", self.optimizer, OPTIMIZERS)


class RegularGradientStep:
    """Eq. 5: one optimiser step theta <- theta + beta g_t after every step (plain, or Adam)."""

    KIND = "rac"
    """The rule's kind, by which the compiled path picks its kernel branch (kernels.RULE_CODES)."""

    def __init__(self, optimizer) -> None:
        self.optimizer = optimizer

    def state(self) -> dict:
        """{"optimizer": the optimiser's state()}: the rule itself keeps nothing between steps."""
        return {"optimizer": self.optimizer.state()}

    def load_state(self, state: dict) -> None:
        self.optimizer.load_state(state["optimizer"])

    def step(self, theta: np.ndarray, g: np.ndarray, beta: float) -> None:
        self.optimizer.step(theta, g, beta)

    def end_episode(self, theta: np.ndarray, beta: float) -> None:
        pass


class StepwiseActorCritic(LinearActorCriticAgent):
    """The step-wise actor-critic loop shared by RAC and PD-RAC (see the module docstring)."""

    config: RACConfig
    HOOKS = ("train",)
    """Methods compiled.attach replaces on an instance (besides the parents'); see checkpoints.py's HOOKS."""
    RETIRED_FIELDS = ("_critic_step", "_g")
    """Scratch that older checkpoints still hold; see checkpoints.py's RETIRED_FIELDS."""

    def __init__(self, env: gym.Env, config: RACConfig, make_actor_rule, rng: np.random.Generator,
                 env_seed: int, total_steps: int) -> None:
        """``make_actor_rule(theta, optimizer)`` builds the actor rule for the initial policy parameters;
        ``total_steps`` is the run's budget (the horizon of a linear step-size schedule)."""
        super().__init__(env, config, rng, env_seed, total_steps)
        self.actor_rule = make_actor_rule(
            self.policy.theta, make_optimizer(config.optimizer, self.policy.theta.size, config.adam_eps))
        self.critic_optimizer = make_optimizer(config.optimizer, self.critic.params.size, config.adam_eps)
        self._z_pair = np.zeros((2, self.policy.obs_dim))
        self.compiled: object | None = None             # compiled.attach puts its arena (a StepwiseState) here;
        # kept on the reference class because a checkpoint saves the agent's fields (its noise block is run state)
        self._episode_states: list[np.ndarray] = []     # the episode's states, for the normaliser at its end
        self._alpha = self._beta = 0.0                  # the episode's step sizes (the schedule)

    @property
    def z_pair(self) -> np.ndarray:
        """[z(s_t), z(s_t+1)], shape (2, obs_dim), the array itself: row 0 is the current normalised state."""
        return self._z_pair

    @property
    def episode_states(self) -> list[np.ndarray]:
        """The raw states of the episode in progress (the list itself), for the normaliser at its end."""
        return self._episode_states

    @property
    def step_sizes(self) -> tuple[float, float]:
        """(alpha, beta) of the episode in progress: the schedule's value at its start."""
        return self._alpha, self._beta

    def begin_episode(self) -> np.ndarray:
        obs = super().begin_episode()
        self._episode_states = [obs]
        self._z_pair[0] = self.obs_norm(obs)
        decay = self.lr_multiplier()                    # the authors fix it for a whole episode
        self._alpha, self._beta = self.config.alpha * decay, self.config.beta * decay
        return obs

    def train(self, n_samples: int) -> None:
        """Run n_samples env steps, each followed by one critic and one actor update.

        On the compiled path compiled.train_stepwise replaces it (compiled.attach): the same loop, fused.
        """
        cfg, policy, critic, z_pair = self.config, self.policy, self.critic, self._z_pair
        mask_terminal, loss_scale, gamma = cfg.terminal_mask, cfg.critic_loss_scale, cfg.gamma
        identity_reward = self.reward_processor.is_identity
        for _ in range(n_samples):
            if self._obs is None:
                self.begin_episode()
            a, mu = policy.sample_with_mean(z_pair[0], self.rng)
            if not np.isfinite(a).all():
                raise RunDiverged.at(self.samples, "action", cfg)
            next_obs, reward, terminated, truncated, _ = self.env.step(self.clip_action(a))
            self._episode_return += reward
            r = float(reward if identity_reward else self.reward_processor(reward, next_obs))
            z_pair[1] = self.obs_norm(next_obs)                                         # z(s')
            v_s, v_next = critic.values_and_grad(z_pair)
            delta = td_error(r, v_s, v_next, gamma, terminated and mask_terminal)       # Eq. 3
            self.critic_optimizer.step(critic.params, critic.grad * (loss_scale * delta), self._alpha)  # Eq. 4
            g = policy.compatible_features(z_pair[0], a, mu) * delta                   # g_t
            self.actor_rule.step(policy.theta, g, self._beta)                        # Eq. 5 / 17-19
            self.samples += 1
            if terminated or truncated:
                self.obs_norm.update(np.asarray(self._episode_states))
                self._episode_states.clear()
                self.actor_rule.end_episode(policy.theta, self._beta)                # Alg. 1 l. 19
                self.end_episode()
                self.check_finite()
            else:
                self._obs = next_obs
                self._episode_states.append(next_obs)
                z_pair[0] = z_pair[1]


def make_rac(env: gym.Env, config: RACConfig, rng: np.random.Generator, env_seed: int,
             total_steps: int) -> StepwiseActorCritic:
    """RAC: the step-wise loop with the Eq. 5 actor rule."""
    return StepwiseActorCritic(env, config, lambda theta, optimizer: RegularGradientStep(optimizer), rng,
                               env_seed, total_steps)
