"""Test envs for the sweep's crash isolation: one that raises on its 300th step (a run that crashes), one whose process
is killed there (a worker that dies)."""
import os
import signal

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


gym.register("CrashingEnv-v0", entry_point=CrashingEnv,  # type: ignore[arg-type]  # gymnasium wants a **kwargs ctor
             max_episode_steps=1000)


class DyingEnv(CrashingEnv):
    """An env whose process is killed (SIGKILL, as kill -9 or the OOM killer would) on its 300th step: once, if the
    environment variable DYING_ENV_ONCE names a file that does not exist yet (made as it dies), else every time."""

    def step(self, action):
        if self.steps == 299:
            once = os.environ.get("DYING_ENV_ONCE")
            if not once or not os.path.exists(once):
                if once:
                    open(once, "w").close()
                os.kill(os.getpid(), signal.SIGKILL)
        self.steps += 1
        return self.np_random.uniform(-1, 1, 2).astype(np.float32), 0.0, False, self.steps % 50 == 0, {}


gym.register("DyingEnv-v0", entry_point=DyingEnv, max_episode_steps=1000)  # type: ignore[arg-type]  # as above
