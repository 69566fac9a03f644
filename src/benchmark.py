"""Performance: our training throughput as ratios to raw env stepping and to stable-baselines3, in one run.

For each (problem, algorithm, preset) and repeat, in a fresh process each (so peak memory is that run's),
with one BLAS thread as in a sweep:
  * raw env steps per second, actions drawn beforehand with numpy (the physical limit);
  * our training samples per second (tests excluded), their ratio to raw, the learner's µs per sample;
  * test-time steps per second (deterministic test episodes, measured separately); peak resident memory;
and SB3 PPO with a linear actor and a 64-64 critic on the same problem and budget: its samples per
second and our PPO-Linear's ratio to it. Medians over ``--repeats``. Then the projected core-hours of
the paper profile per preset against the env-stepping floor, and the time of each piece of a RAC /
PD-RAC learner step. Prints the tables and writes paper/tables/benchmark.md with the machine,
versions and date. Timings on a shared 2-core machine are noisy: compare the ratios, taken in one run.

    python src/benchmark.py                               # ./run_all.sh benchmark
    python src/benchmark.py --problems inverted_pendulum --algos pdrac,rac --presets paper --repeats 1
"""
from __future__ import annotations

import argparse
import datetime as dt
import multiprocessing
import os
import platform
import resource
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from policy import clip_to_bounds
from problems import PROBLEMS as PROBLEM_SPECS
from profiles import ALL_ALGORITHMS as ALGOS
from sweep import ONE_THREAD

REPO_ROOT = Path(__file__).resolve().parent.parent
PROBLEMS = tuple(PROBLEM_SPECS)
AUTHORS_MEASURED = ("pdrac", "rac")
"""Algorithms measured under the authors preset too (issue 6: RAC and PD-RAC under both presets)."""
TARGETS = {"pdrac": 0.5, "rac": 0.5, "ars": 0.8}
"""Issue 6's throughput targets as a fraction of raw env stepping (PPO-Linear's is 5x SB3 instead)."""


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


def measure_training(problem_name: str, algo: str, preset: str, steps: int) -> tuple[float, float, float]:
    """Our training samples/s (no tests), the process's peak memory (MB), and test-time steps/s.

    The test-time rate is measured afterwards, separately: deterministic test episodes of the trained
    policy in a separate env (experiment.evaluate), at least ``steps // 10`` env steps of them.
    """
    from experiment import ALGORITHMS, RunSpec, evaluate, resolve_config
    from problems import derive_seeds, get_problem, make_env

    spec = RunSpec(problem=problem_name, algo=algo, preset=preset, steps=steps)
    seeds = derive_seeds(0)
    agent = ALGORITHMS[algo][1](make_env(get_problem(problem_name)), resolve_config(spec),
                                np.random.default_rng(seeds.agent), seeds.train_env, steps)
    start = time.perf_counter()
    agent.train(steps)
    train_rate = steps / (time.perf_counter() - start)
    eval_env, eval_steps, seed = make_env(get_problem(problem_name)), 0, seeds.eval_env
    start = time.perf_counter()
    while eval_steps < steps // 10:
        eval_steps += sum(evaluate(agent, eval_env, 1, seed)[1])
        seed = None
    return train_rate, _peak_mb(), eval_steps / (time.perf_counter() - start)


def measure_sb3(problem_name: str, steps: int) -> tuple[float, float]:
    """SB3 PPO (linear actor) training samples/s, and the process's peak memory (MB)."""
    from peer_check_sb3 import make_sb3_ppo

    model, _ = make_sb3_ppo(problem_name, 0)
    start = time.perf_counter()
    model.learn(total_timesteps=steps)
    return steps / (time.perf_counter() - start), _peak_mb()


def learner_breakdown(obs_dim: int, act_dim: int, number: int = 3000) -> list[tuple[str, float]]:
    """Microseconds of each piece of one RAC / PD-RAC learner step (timeit, best of 5), paper preset.

    The pieces are the calls rac.StepwiseActorCritic.train makes per sample, on random inputs of the
    problem's dimensions; their sum is the learner's share of a training step (the env excluded).
    """
    import timeit

    from critic import MLPCritic
    from optim import PlainStep
    from pdrac import PeriodicPrimalDualRule
    from policy import LinearGaussianPolicy, ObservationNormaliser

    rng = np.random.default_rng(0)
    policy, critic = LinearGaussianPolicy(obs_dim, act_dim, 1.0, rng), MLPCritic(obs_dim, rng)
    obs_norm, z_pair, state = ObservationNormaliser(obs_dim), rng.uniform(-1, 1, (2, obs_dim)), rng.standard_normal(obs_dim)
    low, high = -np.ones(act_dim), np.ones(act_dim)
    a, mu = policy.sample_with_mean(z_pair[0], rng)
    critic_step, critic_opt = np.zeros_like(critic.params), PlainStep(critic.params.size)
    g, rule = np.zeros_like(policy.theta), PeriodicPrimalDualRule(0.95, 5, policy.theta)
    pieces = [
        ("a drawn from pi_theta, Eq. 22", lambda: policy.sample_with_mean(z_pair[0], rng)),
        ("clip a to the action bounds", lambda: clip_to_bounds(a, low, high)),
        ("z(s') = clip((s' - m) / sd)", lambda: obs_norm(state, out=z_pair[1])),
        ("critic V(s), V(s') and dV(s)/dv, Fig. 2", lambda: critic.values_and_grad(z_pair)),
        ("  of which dV/dW2 = h1 d2^T (64 x 64)", lambda: np.multiply(critic._h1_0_col, critic._gb2_row, out=critic._gW2)),
        ("critic step, Eq. 4 (delta dV, alpha x, +=)",
         lambda: (np.multiply(critic.grad, 0.1, out=critic_step), critic_opt.step(critic.params, critic_step, 3e-4))),
        ("g = delta Phi(s, a)", lambda: np.multiply(policy.compatible_features(z_pair[0], a, mu), 0.1, out=g)),
        ("actor rule, Eqs. 18-19", lambda: rule.step(policy.theta, g, 3e-5)),
    ]
    return [(name, min(timeit.repeat(fn, number=number, repeat=5)) / number * 1e6) for name, fn in pieces]


def batched_critic_estimate(obs_dim: int, batch: int, number: int = 2000) -> float:
    """Microseconds per seed-step of the critic's forward, backward and step if ``batch`` seeds ran in
    lockstep on stacked arrays (an estimate of what batching runs would buy; not used for training)."""
    import timeit

    rng, hidden = np.random.default_rng(0), 64
    W1, b1 = rng.standard_normal((batch, obs_dim, hidden)), rng.standard_normal((batch, 1, hidden))
    W2, b2 = rng.standard_normal((batch, hidden, hidden)), rng.standard_normal((batch, 1, hidden))
    w3, z_pair = rng.standard_normal((batch, hidden, 1)), rng.standard_normal((batch, 2, obs_dim))
    h1, h2, v = np.empty((batch, 2, hidden)), np.empty((batch, 2, hidden)), np.empty((batch, 2, 1))
    gW1, gW2 = np.empty((batch, obs_dim, hidden)), np.empty((batch, hidden, hidden))
    t, d1, d2, t1 = (np.empty((batch, hidden)) for _ in range(4))
    n_params = obs_dim * hidden + hidden * hidden + 3 * hidden + 1
    params, grad, step = (rng.standard_normal((batch, n_params)) for _ in range(3))
    delta = rng.standard_normal((batch, 1))

    def critic_pass():
        np.matmul(z_pair, W1, out=h1); np.add(h1, b1, out=h1); np.tanh(h1, out=h1)
        np.matmul(h1, W2, out=h2); np.add(h2, b2, out=h2); np.tanh(h2, out=h2)
        np.matmul(h2, w3, out=v)
        np.multiply(h2[:, 0], h2[:, 0], out=t); np.subtract(1.0, t, out=t); np.multiply(w3[:, :, 0], t, out=d2)
        np.multiply(h1[:, 0, :, None], d2[:, None, :], out=gW2)
        np.matmul(W2, d2[:, :, None], out=t1[:, :, None])
        np.multiply(h1[:, 0], h1[:, 0], out=t); np.subtract(1.0, t, out=t); np.multiply(t1, t, out=d1)
        np.multiply(z_pair[:, 0, :, None], d1[:, None, :], out=gW1)
        np.multiply(grad, delta, out=step); np.multiply(step, 3e-4, out=step); params.__iadd__(step)

    return min(timeit.repeat(critic_pass, number=number, repeat=5)) / number * 1e6 / batch


def breakdown_section() -> list[str]:
    """Where the learner's microseconds go, for the smallest and the largest problem."""
    shapes = {"inverted_pendulum (obs 5, act 1)": (5, 1), "bipedal_walker (obs 24, act 4)": (24, 4)}
    rows = {name: learner_breakdown(*dims) for name, dims in shapes.items()}
    lines = ["", "## Where a RAC / PD-RAC learner step spends its time", "",
             "Each call of the per-sample loop (rac.py) timed alone with timeit (best of 5), in µs. The critic's "
             "forward/backward pass is 20 numpy calls and each other piece 2-4; at these sizes most of a call is "
             "numpy's fixed per-call cost (about 1 µs here), not arithmetic. Only the 64 x 64 outer product and "
             "the passes over the 4,500-5,800 critic parameters are arithmetic-bound. Any further gain needs "
             "fewer calls per sample: several seeds per call (below) or a compiled kernel.", "",
             "| piece | " + " | ".join(shapes) + " |", "|---|" + "---|" * len(shapes)]
    for i, (piece, _) in enumerate(next(iter(rows.values()))):
        lines.append(f"| {piece} | " + " | ".join(f"{rows[n][i][1]:.1f}" for n in shapes) + " |")
    totals = [sum(us for piece, us in rows[n] if not piece.startswith("  ")) for n in shapes]
    lines.append("| **sum** | " + " | ".join(f"**{t:.1f}**" for t in totals) + " |")
    lines += ["", "What running B seeds in lockstep on stacked arrays would cost per seed-step for the critic's "
                  "forward, backward and step (an estimate from a stand-alone kernel; not implemented):", "",
              "| B | " + " | ".join(shapes) + " |", "|---|" + "---|" * len(shapes)]
    for batch in (1, 5, 10):
        lines.append(f"| {batch} | " + " | ".join(f"{batched_critic_estimate(dims[0], batch):.1f}"
                                                   for dims in shapes.values()) + " |")
    return lines


def _in_fresh_process(function, *args) -> tuple:
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
        return pool.submit(function, *args).result()


def test_steps_per_run(problem: str) -> int:
    """Test steps of one paper-profile run, an upper bound: 500 tests x 5 full-length episodes."""
    from problems import get_problem, make_env

    env = make_env(get_problem(problem))
    limit = env.spec.max_episode_steps
    env.close()
    return 500 * 5 * limit


def projected_core_hours(rates: dict, eval_rates: dict, raw: dict, algos=ALGOS, seeds: int = 30) -> dict:
    """Core-hours of one preset of the paper profile (the paper's protocol: 4 x 6 x 30 runs of 5M samples).

    ``floor``: 5M env steps per run at the raw env rate, nothing else (reproduction-notes' 45 core-hours
    is this on the machine they were measured on); ``training``: at our measured training rates;
    ``tests``: the tests' upper bound at our measured test-time rates.
    """
    floor = training = tests = 0.0
    for problem in raw:
        n_test = test_steps_per_run(problem)
        for algo in algos:
            floor += seeds * 5_000_000 / raw[problem]
            training += seeds * 5_000_000 / rates[(problem, algo)]
            tests += seeds * n_test / eval_rates[(problem, algo)]
    return {"floor": floor / 3600.0, "training": training / 3600.0, "tests": tests / 3600.0}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--problems", default=",".join(PROBLEMS), help="comma-separated problems")
    parser.add_argument("--algos", default=",".join(ALGOS), help="comma-separated algorithms")
    parser.add_argument("--presets", default="paper,authors",
                        help="comma-separated presets; the authors preset is measured for the step-wise methods "
                             f"({', '.join(AUTHORS_MEASURED)}), whose per-sample work it changes (Adam, windowed rule)")
    parser.add_argument("--steps", type=int, default=20_000, help="samples per measurement")
    parser.add_argument("--repeats", type=int, default=3, help="repeats; medians are reported")
    parser.add_argument("--no-sb3", action="store_true", help="skip the stable-baselines3 measurements")
    parser.add_argument("--no-breakdown", action="store_true", help="skip the per-piece timing of the learner step")
    parser.add_argument("--out", type=Path, default=REPO_ROOT / "paper" / "tables" / "benchmark.md")
    args = parser.parse_args(argv)
    problems = [p for p in args.problems.split(",") if p]
    algos = [a for a in args.algos.split(",") if a]
    presets = [p for p in args.presets.split(",") if p]
    bad = ([p for p in problems if p not in PROBLEMS] + [a for a in algos if a not in ALGOS]
           + [p for p in presets if p not in ("paper", "authors")])
    if bad or not presets:
        parser.error(f"unknown {', '.join(bad) or 'empty --presets'} (problems: {', '.join(PROBLEMS)}; algorithms: "
                     f"{', '.join(ALGOS)}; presets: paper, authors)")
    variants = [(a, p) for p in presets for a in algos if p == "paper" or a in AUTHORS_MEASURED]
    if args.steps < 2048 or args.repeats < 1:
        parser.error("--steps must be >= 2048 and --repeats >= 1")

    for name, value in ONE_THREAD.items():      # as in a sweep: one BLAS thread per process, for us and SB3
        os.environ.setdefault(name, value)
    from tqdm import tqdm
    total = len(problems) * args.repeats * (1 + len(variants) + (0 if args.no_sb3 else 1))
    bar = tqdm(total=total, desc="measurements", file=sys.stderr)
    raw, rates, memory, eval_rates, sb3 = {}, {}, {}, {}, {}
    for problem in problems:
        samples = {"raw": [], "sb3": [], **{v: [] for v in variants}}
        for _ in range(args.repeats):        # interleaved, so that a noisy minute hits every measurement alike
            samples["raw"].append(_in_fresh_process(measure_raw, problem, args.steps))
            bar.update()
            for algo, preset in variants:
                samples[(algo, preset)].append(_in_fresh_process(measure_training, problem, algo, preset, args.steps))
                bar.update()
            if not args.no_sb3:
                samples["sb3"].append(_in_fresh_process(measure_sb3, problem, args.steps))
                bar.update()
        raw[problem] = float(np.median([m[0] for m in samples["raw"]]))
        for algo, preset in variants:
            key, measured = (problem, algo, preset), samples[(algo, preset)]
            rates[key] = float(np.median([m[0] for m in measured]))
            memory[key] = float(max(m[1] for m in measured))
            eval_rates[key] = float(np.median([m[2] for m in measured]))
        if samples["sb3"]:
            sb3[problem] = float(np.median([m[0] for m in samples["sb3"]]))
    bar.close()
    text = report(args, problems, variants, raw, rates, memory, eval_rates, sb3)
    if not args.no_breakdown:
        text += "\n".join(_in_fresh_process(breakdown_section)) + "\n"
    print(text)
    from results import publish
    publish(text, args.out)
    return 0


def report(args, problems, variants, raw, rates, memory, eval_rates, sb3) -> str:
    """The markdown of paper/tables/benchmark.md."""
    from importlib.metadata import version

    from experiment import package_versions

    versions = {**package_versions(), "stable_baselines3": version("stable_baselines3")}
    cpu = platform.processor()
    if Path("/proc/cpuinfo").exists():
        cpu = next((line.split(":", 1)[1].strip() for line in Path("/proc/cpuinfo").read_text().splitlines()
                    if line.startswith("model name")), cpu)
    lines = ["# Benchmark: training throughput against raw env stepping and stable-baselines3", "",
             f"Generated by `python src/benchmark.py --steps {args.steps} --repeats {args.repeats} --presets "
             f"{args.presets}` on {dt.date.today().isoformat()}: {cpu}, {multiprocessing.cpu_count()} cores, "
             f"{platform.platform()}; python {versions['python']}, numpy {versions['numpy']}, gymnasium "
             f"{versions['gymnasium']}, pybullet {versions['pybullet']}, torch {versions['torch']}, stable-baselines3 "
             f"{versions['stable_baselines3']}. One fresh process per measurement with one BLAS thread, medians of "
             f"{args.repeats} interleaved repeats; {args.steps:,} training samples each (tests excluded). *Raw env*: "
             "our `make_env` stepped with pre-drawn actions. *Learner µs/step*: 1e6/ours − 1e6/raw, the per-step cost "
             "of everything that is not the env. *Test steps/s*: deterministic test episodes of the trained policy, "
             "measured separately. Targets: ≥ 0.5x raw for RAC and PD-RAC, ≥ 0.8x for ARS, ≥ 5x SB3 for PPO-Linear.",
             "", "| problem | algorithm | preset | raw env steps/s | our samples/s | ratio to raw | learner µs/step | "
             "target | test steps/s | peak memory (MB) | SB3 PPO samples/s | ours / SB3 |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for problem in problems:
        for algo, preset in variants:
            key = (problem, algo, preset)
            rate, ratio = rates[key], rates[key] / raw[problem]
            if algo == "ppo_linear":
                versus = f"{sb3[problem]:,.0f} | {rate / sb3[problem]:.1f}x" if problem in sb3 else " | "
                met = ("met" if rate / sb3[problem] >= 5 else "**not met**") if problem in sb3 else ""
            else:
                versus, met = " | ", "met" if ratio >= TARGETS[algo] else "**not met**"
            lines.append(f"| {problem} | {algo} | {preset} | {raw[problem]:,.0f} | {rate:,.0f} | {ratio:.2f} | "
                         f"{1e6 / rate - 1e6 / raw[problem]:,.0f} | {met} | {eval_rates[key]:,.0f} | "
                         f"{memory[key]:.0f} | {versus} |")
    algos = {a for a, _ in variants}
    if set(problems) == set(PROBLEMS) and algos == set(ALGOS):
        lines += ["", "Projected cost of the paper profile (per preset: the paper's protocol, 720 runs of 5M samples "
                      "and a 5-episode test every 10k) at these rates, in core-hours (the authors preset at the "
                      "paper preset's rates where it was not measured):", "",
                  "| preset | env-stepping floor (5M raw steps per run) | training | tests (upper bound: full-length "
                  "episodes) | total | total / floor | target (2x floor) |", "|---|---|---|---|---|---|---|"]
        totals = []
        for preset in sorted({p for _, p in variants}, key=("paper", "authors").index):
            pick = {(problem, algo): (problem, algo, preset) if (problem, algo, preset) in rates
                    else (problem, algo, "paper") for problem in problems for algo in ALGOS}
            cost = projected_core_hours({k: rates[v] for k, v in pick.items()},
                                        {k: eval_rates[v] for k, v in pick.items()}, raw)
            total = cost["training"] + cost["tests"]
            totals.append(total)
            lines.append(f"| {preset} | {cost['floor']:,.0f} | {cost['training']:,.0f} | {cost['tests']:,.0f} | "
                         f"{total:,.0f} | {total / cost['floor']:.1f}x | "
                         f"{'met' if total <= 2 * cost['floor'] else '**not met**'} |")
        both = sum(totals) if len(totals) == 2 else 2 * totals[0]
        lines += ["", f"Our `paper` profile runs both presets: about {both:,.0f} core-hours, {both / 32:,.0f} h on a "
                      "32-core machine."]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    sys.exit(main())
