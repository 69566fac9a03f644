"""A test env that raises on its 300th step: a run that crashes, for the sweep's crash isolation test."""
import gymnasium as gym
import numpy as np


class CrashingEnv(gym.Env):
    observation_space = gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
    action_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)

    def __init__(self) -> None:
        self.steps = 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return self.np_random.uniform(-1, 1, 2).astype(np.float32), {}

    def step(self, action):
        self.steps += 1
        if self.steps == 300:
            raise RuntimeError("the env broke down (a deliberate test crash)")
        return self.np_random.uniform(-1, 1, 2).astype(np.float32), 0.0, False, self.steps % 50 == 0, {}


gym.register("CrashingEnv-v0", entry_point=CrashingEnv, max_episode_steps=1000)
