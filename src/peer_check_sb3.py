"""Sec. V-B peer check: our PPO-Linear against stable-baselines3's PPO with a linear actor.

Both train on the same problem, budget and seeds with the same settings (lr 3e-4, 2048-step batches,
10 epochs, minibatch 64, clip 0.2, GAE lambda 0.95, gamma 0.99, states normalised and clipped at 5,
a 64-64 tanh critic, a linear actor with sigma starting at 1) and are tested the same way: every
``--eval-every`` samples, 5 deterministic episodes in a separate env. Differences that remain: SB3
learns its log-std (ours is fixed, as in the paper), and normalises states with its own VecNormalize.
Prints both final performances (mean of the last 100 test episodes) and both training throughputs,
and writes paper/tables/peer_check_sb3.md. Not a test: it takes minutes.

    python src/peer_check_sb3.py                                  # inverted_pendulum, 100k samples, seeds 0-2
    python src/peer_check_sb3.py --problem lunar_lander --steps 200000 --seeds 0
"""
from __future__ import annotations

import argparse
import datetime as dt
import sys
import time
from pathlib import Path

import numpy as np

from experiment import RunSpec, evaluate, run
from records import package_versions
from problems import PROBLEMS, derive_seeds, get_problem, make_env
from results import publish
from names import REPO_ROOT



class _SB3Policy:
    """Adapter: SB3's deterministic action on VecNormalize-normalised states, for experiment.evaluate."""

    def __init__(self, model, normaliser) -> None:
        self.model, self.normaliser = model, normaliser

    def deterministic_action(self, obs: np.ndarray) -> np.ndarray:
        action, _ = self.model.predict(self.normaliser.normalize_obs(obs[None, :]), deterministic=True)
        return action[0]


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


def run_sb3(problem_name: str, seed: int, steps: int, eval_every: int) -> tuple[float, float]:
    """Final performance and training samples/s of SB3 PPO with a linear actor."""
    from stable_baselines3.common.callbacks import BaseCallback

    problem = get_problem(problem_name)
    seeds = derive_seeds(seed)
    model, vec_env = make_sb3_ppo(problem_name, seed)
    eval_env = make_env(problem)
    returns_all: list[float] = []
    eval_seed = [seeds.eval_env]

    def test() -> None:
        returns, _ = evaluate(_SB3Policy(model, vec_env), eval_env, 5, eval_seed[0])
        eval_seed[0] = None
        returns_all.extend(returns)

    class EvalEvery(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.eval_time = 0.0

        def _on_step(self) -> bool:
            if self.num_timesteps % eval_every == 0:
                start = time.perf_counter()
                test()
                self.eval_time += time.perf_counter() - start
            return True

    callback = EvalEvery()
    test()
    start = time.perf_counter()
    model.learn(total_timesteps=steps, callback=callback)
    train_time = time.perf_counter() - start - callback.eval_time
    return float(np.mean(returns_all[-100:])), steps / train_time


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--problem", choices=list(PROBLEMS), default="inverted_pendulum")
    parser.add_argument("--steps", type=int, default=100_000, help="training samples per run")
    parser.add_argument("--eval-every", type=int, default=10_000, help="test every N samples")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--out", type=Path, default=REPO_ROOT / "paper" / "tables" / "peer_check_sb3.md")
    args = parser.parse_args(argv)
    if args.steps < args.eval_every or args.eval_every < 1:
        parser.error("--steps must be >= --eval-every >= 1")
    rows = []
    for seed in args.seeds:
        ours = run(RunSpec(problem=args.problem, algo="ppo_linear", preset="paper", seed=seed, steps=args.steps,
                           eval_every=args.eval_every, eval_episodes=5))
        theirs = run_sb3(args.problem, seed, args.steps, args.eval_every)
        rows.append((seed, ours.summary["final_performance"], ours.summary["samples_per_second"], *theirs))
        print(f"seed {seed}: ours {rows[-1][1]:.1f} ({rows[-1][2]:.0f} samples/s), "
              f"SB3 {rows[-1][3]:.1f} ({rows[-1][4]:.0f} samples/s)", flush=True)
    ours_perf, ours_rate, sb3_perf, sb3_rate = (np.array([r[i] for r in rows]) for i in (1, 2, 3, 4))
    v = package_versions()
    from importlib.metadata import version
    lines = ["# Peer check: PPO-Linear against stable-baselines3 PPO with a linear actor", "",
             f"Generated by `python src/peer_check_sb3.py --problem {args.problem} --steps {args.steps} --seeds "
             f"{' '.join(map(str, args.seeds))}` on {dt.date.today().isoformat()}: {get_problem(args.problem).env_id}, "
             f"{args.steps:,} training samples per run, a 5-episode test every {args.eval_every:,} samples, "
             f"one core; stable-baselines3 {version('stable_baselines3')}, torch {v['torch']}, "
             f"gymnasium {v['gymnasium']}. Final performance = mean of the last 100 test episodes (fewer in "
             "short runs). A short check, not the paper's protocol.", "",
             "| seed | ours: final performance | ours: samples/s | SB3: final performance | SB3: samples/s "
             "| speed ratio |",
             "|---|---|---|---|---|---|"]
    lines += [f"| {s} | {a:.1f} | {b:.0f} | {c:.1f} | {d:.0f} | {b / d:.1f}x |" for s, a, b, c, d in rows]
    lines.append(f"| mean | {ours_perf.mean():.1f} | {ours_rate.mean():.0f} | {sb3_perf.mean():.1f} | "
                 f"{sb3_rate.mean():.0f} | {ours_rate.mean() / sb3_rate.mean():.1f}x |")
    publish("\n".join(lines) + "\n", args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
