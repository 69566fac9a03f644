"""Sec. VI / paper/authors_code.md §1.6-§1.7: what a perfect InvertedPendulum policy reads under the
authors' three evaluation schemes and under ours.

A perfect policy keeps the pole up for the whole 1000-step episode, earning +1 a step, so every full
test episode returns 1000. The schemes (re-created from the facts in paper/authors_code.md §1.6):
  * RAC: a test generator on a separate test env, called at step 0 and then at the end of every
    training episode during which the sample count crossed a multiple of 10,000. Each call runs until
    its global step counter is a multiple of 2048 *and* at least 5 episodes finished in the call; it
    then zeroes the running return but does not reset the env, so the next call's first "episode" is
    the tail of one in progress. The logged score is the mean of the last 100 recorded episodes.
  * PPO-Linear: the same generator, called at every PPO iteration (every 2048 training samples).
  * PD-RAC and ARS: only full episodes are recorded (PD-RAC throws the unfinished one away; ARS plays
    exactly 5 episodes from a reset), so a perfect policy reads 1000.
  * ours (src/experiment.py): full episodes from a reset in a separate env: 1000.
The training run is simulated too: 5M samples of 1000-step episodes (the perfect policy trains on
them), so the test calls fall where they would in the authors' loop. Writes
paper/tables/eval_protocol.md.

    python src/eval_protocol.py
"""
from __future__ import annotations

import argparse
import sys
from collections import deque
from pathlib import Path

import numpy as np

from results import publish
from names import REPO_ROOT

EPISODE = 1000          # InvertedPendulumBulletEnv-v0's time limit
HORIZON = 2048          # the authors' timesteps_per_actorbatch, the test generator's segment length
MIN_EPISODES = 5
TRAINING_SAMPLES = 5_000_000


def authors_test_generator(episode_length: int = EPISODE, horizon: int = HORIZON, min_episodes: int = MIN_EPISODES):
    """The authors' test generator with a perfect policy (reward 1 a step, episodes of ``episode_length``).

    Each ``next`` is one test call and returns the episode returns it recorded. The env and the global
    step counter persist across calls; the running return is zeroed at the start of a call (the env is not).
    """
    t, position, running = 0, 0, 0.0
    while True:
        returns = []
        while True:
            if t > 0 and t % horizon == 0 and len(returns) >= min_episodes:
                break
            running += 1.0                                   # one step, reward 1
            position += 1
            t += 1
            if position == episode_length:                  # the episode ends; the env resets
                returns.append(running)
                running, position = 0.0, 0
        yield returns
        running = 0.0                                       # zeroed, but the env is not reset


def simulate(scheme: str, training_samples: int = TRAINING_SAMPLES, seed: int = 0) -> np.ndarray:
    """The logged score (mean of the last <= 100 recorded test episodes) after every test call."""
    buffer, logged = deque(maxlen=100), []
    if scheme in ("rac", "ppo_linear"):
        generator = authors_test_generator()
        buffer.extend(next(generator))                      # the call at step 0
        if scheme == "rac":                                 # after each training episode crossing a 10k multiple
            calls = sum(1 for end in range(EPISODE, training_samples + 1, EPISODE)
                        if end // 10_000 > (end - EPISODE) // 10_000)
        else:                                               # after every PPO iteration
            calls = training_samples // HORIZON
        for _ in range(calls):
            buffer.extend(next(generator))
            logged.append(np.mean(buffer))
    else:                                                   # pdrac, ars, ours: full episodes only
        for _ in range(training_samples // 10_000):
            buffer.extend([float(EPISODE)] * 5)
            logged.append(np.mean(buffer))
    return np.asarray(logged)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=REPO_ROOT / "paper" / "tables" / "eval_protocol.md")
    args = parser.parse_args(argv)
    schemes = [("rac", "RAC: separate test env, never reset between tests, >= 5 episodes and a multiple of 2048 "
                       "steps per test, a test every 10k samples"),
               ("ppo_linear", "PPO-Linear: the same test generator, called every 2048 samples"),
               ("pdrac", "PD-RAC: tests on the training env, only full episodes recorded"),
               ("ars", "ARS: exactly 5 full episodes from a reset"),
               ("ours", "ours: full episodes from a reset in a separate env, every 10k samples")]
    lines = ["# What a perfect InvertedPendulum policy scores under each evaluation scheme", "",
             "Generated by `python src/eval_protocol.py`: a simulation of each scheme with a perfect policy "
             "(1000-step episodes, reward 1 a step) over a 5M-sample run; the logged score is the mean of the "
             "last 100 recorded test episodes. 'last logged' is the final value (what Table II reports); the "
             "range is over the logged values of the second half of the run. Table II has PD-RAC 1000.00 ± 0.00 "
             "and PPO-Linear 931.19 ± 3.56.", "",
             "| scheme | last logged | mean ± std over the second half | range |", "|---|---|---|---|"]
    for name, label in schemes:
        logged = simulate(name)
        half = logged[len(logged) // 2:]
        lines.append(f"| {label} | {logged[-1]:.1f} | {half.mean():.1f} ± {half.std():.1f} | "
                     f"{half.min():.1f} - {half.max():.1f} |")
    publish("\n".join(lines) + "\n", args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
