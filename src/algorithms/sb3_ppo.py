"""stable-baselines3's PPO set up like our PPO-Linear (a linear actor, a 64-64 tanh critic, normalised states):
the peer check (src/peer_check_sb3.py) and the benchmark compare against it. Needs stable-baselines3 (environment.txt).
"""
from __future__ import annotations

from algorithms.problems import derive_seeds, get_problem, make_env


def make_sb3_ppo(problem_name: str, seed: int):
    """SB3 PPO with a linear actor and a 64-64 tanh critic, set up like our PPO-Linear; (model, VecNormalize)."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.logger import Logger
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    torch.set_num_threads(1)
    problem = get_problem(problem_name)
    seeds = derive_seeds(seed)
    vec_env = VecNormalize(DummyVecEnv([lambda: make_env(problem)]), norm_obs=True, norm_reward=False,
                           clip_obs=5.0)
    vec_env.seed(seeds.train_env)
    model = PPO("MlpPolicy", vec_env, learning_rate=3e-4, n_steps=2048, batch_size=64, n_epochs=10,
                gamma=0.99, gae_lambda=0.95, clip_range=0.2, ent_coef=0.0, seed=seeds.agent, device="cpu",
                policy_kwargs={"net_arch": {"pi": [], "vf": [64, 64]}, "activation_fn": torch.nn.Tanh,
                               "log_std_init": 0.0})
    model.set_logger(Logger(folder=None, output_formats=[]))   # SB3's default makes a /tmp/SB3-<date> folder per run
    return model, vec_env
