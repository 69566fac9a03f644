"""Performance: our training throughput as ratios to raw env stepping and to stable-baselines3, in one run.

For each (problem, algorithm) and repeat, in a fresh process each (so peak memory is that run's):
  * raw env steps per second, actions drawn beforehand with numpy (the physical limit);
  * our training samples per second (tests excluded), and the ratio of the two;
  * peak resident memory of the process;
and SB3 PPO with a linear actor and a 64-64 critic on the same problem and budget: its samples per
second and our PPO-Linear's ratio to it. Medians over ``--repeats``. Then the projected core-hours of
the paper profile (1,440 runs of 5M samples, plus its tests at raw env speed) from the measured
rates. Prints a table and writes paper/tables/benchmark.md with the machine, versions and date.
Timings on a shared 2-core machine are noisy: compare the ratios, which are taken in one run.

    python src/benchmark.py                               # ./run_all.sh benchmark
    python src/benchmark.py --problems inverted_pendulum --algos pdrac,rac --steps 20000 --repeats 1
"""
from __future__ import annotations

import argparse
import datetime as dt
import multiprocessing
import platform
import resource
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

REPO_ROOT = Path(__file__).resolve().parent.parent
ALGOS = ("pdrac", "rac", "ars", "ppo_linear")
PROBLEMS = ("bipedal_walker", "lunar_lander", "mountain_car", "inverted_pendulum", "inverted_double_pendulum",
            "inverted_pendulum_swingup")


def _peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def measure_raw(problem_name: str, steps: int) -> tuple[float, float]:
    """Raw env steps/s with pre-drawn uniform actions, and the process's peak memory (MB)."""
    from problems import get_problem, make_env

    env = make_env(get_problem(problem_name))
    env.reset(seed=0)
    low, high = env.action_space.low, env.action_space.high
    actions = np.random.default_rng(0).uniform(low, high, size=(steps, *low.shape)).astype(np.float32)
    start = time.perf_counter()
    for a in actions:
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - start), _peak_mb()


def measure_training(problem_name: str, algo: str, preset: str, steps: int) -> tuple[float, float]:
    """Our training samples/s (no tests), and the process's peak memory (MB)."""
    from experiment import ALGORITHMS, RunSpec, resolve_config
    from problems import derive_seeds, get_problem, make_env

    spec = RunSpec(problem=problem_name, algo=algo, preset=preset, steps=steps)
    seeds = derive_seeds(0)
    agent = ALGORITHMS[algo][1](make_env(get_problem(problem_name)), resolve_config(spec),
                                np.random.default_rng(seeds.agent), seeds.train_env, steps)
    start = time.perf_counter()
    agent.train(steps)
    return steps / (time.perf_counter() - start), _peak_mb()


def measure_sb3(problem_name: str, steps: int) -> tuple[float, float]:
    """SB3 PPO (linear actor) training samples/s, and the process's peak memory (MB)."""
    from peer_check_sb3 import make_sb3_ppo

    model, _ = make_sb3_ppo(problem_name, 0)
    start = time.perf_counter()
    model.learn(total_timesteps=steps)
    return steps / (time.perf_counter() - start), _peak_mb()


def _in_fresh_process(function, *args) -> tuple[float, float]:
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
        return pool.submit(function, *args).result()


def projected_paper_core_hours(rates: dict, raw: dict) -> float:
    """1,440 runs x 5M samples at the measured training rates, plus 5 test episodes per 10k samples at raw speed."""
    from problems import get_problem, make_env

    hours = 0.0
    for problem in raw:
        env = make_env(get_problem(problem))
        test_steps_per_run = 500 * 5 * env.spec.max_episode_steps      # an upper bound: full-length episodes
        env.close()
        for algo in ALGOS:
            rate = rates.get((problem, algo))
            if rate:
                hours += 2 * 30 * (5_000_000 / rate + test_steps_per_run / raw[problem]) / 3600.0
    return hours


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--problems", default=",".join(PROBLEMS), help="comma-separated problems")
    parser.add_argument("--algos", default=",".join(ALGOS), help="comma-separated algorithms")
    parser.add_argument("--preset", default="paper", choices=("paper", "authors"))
    parser.add_argument("--steps", type=int, default=50_000, help="samples per measurement")
    parser.add_argument("--repeats", type=int, default=3, help="repeats; medians are reported")
    parser.add_argument("--no-sb3", action="store_true", help="skip the stable-baselines3 measurements")
    parser.add_argument("--out", type=Path, default=REPO_ROOT / "paper" / "tables" / "benchmark.md")
    args = parser.parse_args(argv)
    problems = [p for p in args.problems.split(",") if p]
    algos = [a for a in args.algos.split(",") if a]
    bad = [p for p in problems if p not in PROBLEMS] + [a for a in algos if a not in ALGOS]
    if bad or args.steps < 2048 or args.repeats < 1:
        parser.error(f"unknown {', '.join(bad)} (problems: {', '.join(PROBLEMS)}; algorithms: {', '.join(ALGOS)}), "
                     "or --steps < 2048, or --repeats < 1" if bad else "--steps must be >= 2048 and --repeats >= 1")

    from tqdm import tqdm
    total = len(problems) * args.repeats * (1 + len(algos) + (0 if args.no_sb3 else 1))
    bar = tqdm(total=total, desc="measurements", file=sys.stderr)
    raw, rates, memory, sb3 = {}, {}, {}, {}
    for problem in problems:
        samples = {"raw": [], "sb3": [], **{a: [] for a in algos}}
        for _ in range(args.repeats):        # interleaved, so that a noisy minute hits every measurement alike
            samples["raw"].append(_in_fresh_process(measure_raw, problem, args.steps))
            bar.update()
            for algo in algos:
                samples[algo].append(_in_fresh_process(measure_training, problem, algo, args.preset, args.steps))
                bar.update()
            if not args.no_sb3:
                samples["sb3"].append(_in_fresh_process(measure_sb3, problem, args.steps))
                bar.update()
        raw[problem] = float(np.median([r for r, _ in samples["raw"]]))
        for algo in algos:
            rates[(problem, algo)] = float(np.median([r for r, _ in samples[algo]]))
            memory[(problem, algo)] = float(max(m for _, m in samples[algo]))
        if samples["sb3"]:
            sb3[problem] = float(np.median([r for r, _ in samples["sb3"]]))
    bar.close()

    from experiment import package_versions
    versions = package_versions()
    cpu = next((line.split(":", 1)[1].strip() for line in Path("/proc/cpuinfo").read_text().splitlines()
                if line.startswith("model name")), platform.processor()) if Path("/proc/cpuinfo").exists() else platform.processor()
    lines = ["# Benchmark: training throughput against raw env stepping and stable-baselines3", "",
             f"Generated by `python src/benchmark.py --steps {args.steps} --repeats {args.repeats} --preset {args.preset}` "
             f"on {dt.date.today().isoformat()}: {cpu}, {multiprocessing.cpu_count()} cores, {platform.platform()}; "
             f"python {versions['python']}, numpy {versions['numpy']}, gymnasium {versions['gymnasium']}, pybullet "
             f"{versions['pybullet']}, torch {versions['torch']}. One process per measurement, medians of "
             f"{args.repeats}; {args.steps:,} samples each.", "",
             "| problem | algorithm | raw env steps/s | our samples/s | ratio to raw | peak memory (MB) | SB3 PPO samples/s | ours / SB3 |",
             "|---|---|---|---|---|---|---|---|"]
    for problem in problems:
        for algo in algos:
            rate = rates[(problem, algo)]
            versus = (f"{sb3[problem]:,.0f} | {rate / sb3[problem]:.1f}x" if algo == "ppo_linear" and problem in sb3
                      else " | ")
            lines.append(f"| {problem} | {algo} | {raw[problem]:,.0f} | {rate:,.0f} | {rate / raw[problem]:.2f} | "
                         f"{memory[(problem, algo)]:.0f} | {versus} |")
    if set(problems) == set(PROBLEMS) and set(algos) == set(ALGOS):
        lines += ["", f"Projected cost of the paper profile (1,440 runs of 5M samples and their tests) at these rates: "
                      f"{projected_paper_core_hours(rates, raw):,.0f} core-hours (an upper bound on the tests)."]
    from results import publish
    publish("\n".join(lines) + "\n", args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
