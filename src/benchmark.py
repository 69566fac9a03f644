"""Performance: our throughput as ratios to raw env stepping and to stable-baselines3, taken in one run.

For each (problem, algorithm, preset, learner) and repeat, in a fresh process each (so peak memory is
that run's), with one BLAS thread as in a sweep:
  * raw env steps per second with pre-drawn actions: drawn like training's (a ~ N(0, 1) clipped, the
    initial policy's distribution; the ratios' denominator) and uniform over the action box;
  * our training samples per second (tests excluded) on the compiled and on the reference path
    (``learner``), their ratios to raw, and the learner's µs per sample besides the env;
  * test-time steps per second (deterministic test episodes, measured separately) and peak memory;
and SB3 PPO with a linear actor and a 64-64 critic on the same problem and the same samples (a multiple
of its 2048-step rollout, rated by its own ``num_timesteps``): its samples per second and our PPO-Linear's
ratio to it. Medians over ``--repeats`` interleaved rounds; each ratio the median of its per-round values (a
round's measurement over the same round's raw stepping) with their range, its noise. Then the JIT compile time
(cold cache, and a warm cache as every later worker process sees it), the projected core-hours of the paper
profile per preset against the env-stepping floor (and against the floor with the tests' own env steps), the
time of each piece of a reference-path learner step and of the compiled step, and where a run's memory goes. Writes
paper/tables/benchmark.md with the machine, versions and date. Compare ratios, taken in one run.

    python src/benchmark.py                               # ./run_all.sh benchmark
    python src/benchmark.py --problems inverted_pendulum --algos pdrac,rac --presets paper --repeats 1
    python src/benchmark.py --problems mountain_car --rollouts 1 --repeats 1 --quick --out /tmp/bench.md
                                                          # a smoke run: does the benchmark work here?

Length: over 400 lines of one purpose, the benchmark page: the measurements (each in a fresh process), the
breakdowns of a step into its pieces, and the page that reports them with the machine and versions.
"""
from __future__ import annotations

import argparse
import datetime as dt
import json
import multiprocessing
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from algorithms.names import ALGORITHM_IDS as ALGOS
from algorithms.names import LEARNERS, PAPER_PROBLEMS
from algorithms.policy import clip_to_bounds
from algorithms.problems import PROBLEMS as PROBLEM_SPECS
from runs.batch import ONE_THREAD
from runs.folders import RunFolderError, check_output
from runs.paths import REPO_ROOT

PROBLEMS = tuple(PROBLEM_SPECS)
SB3_ROLLOUT = 2048
"""stable-baselines3 PPO collects 2048 samples per update: measured budgets are multiples of it."""
LEARNER_VARIANTS = {"pdrac": LEARNERS, "rac": LEARNERS, "ars": LEARNERS, "ppo_linear": ("compiled",)}
"""Which learner paths are timed per algorithm (PPO-Linear on its compiled path only: compiled.py runs its
batch passes, and the numpy passes of ppo_linear.py are the reference tests/test_compiled.py checks them with)."""
AUTHORS_MEASURED = ("pdrac", "rac", "ars")
"""Algorithms measured under the authors preset too (their per-sample work changes with it)."""
TRAINING_TARGETS = {"pdrac": 0.8, "rac": 0.8, "ars": 0.9}
"""The compiled path's speed targets as a fraction of raw env stepping ..."""
MOUNTAIN_CAR_TARGETS = {"pdrac": 0.3, "rac": 0.3, "ars": 0.6}
"""... and on MountainCar, whose env steps in a few µs."""
TEST_TARGET, SB3_TARGET, COST_TARGET, MEMORY_TARGET_MB = 0.9, 5.0, 1.3, 200.0
"""Test episodes >= 0.9x raw; PPO-Linear >= 5x SB3; paper profile <= 1.3x the floor; < 200 MB a run."""


def _peak_mb() -> float:
    """This process's peak resident MB: VmHWM (Linux; getrusage's ru_maxrss would carry the parent's peak
    across fork and exec), else ru_maxrss."""
    status = Path("/proc/self/status")
    if status.exists():
        for line in status.read_text().splitlines():
            if line.startswith("VmHWM:"):
                return float(line.split()[1]) / 1024.0
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def measure_raw(problem_name: str, steps: int) -> tuple[float, float, float]:
    """Raw env steps/s with pre-drawn actions like training's (N(0, 1), clipped) and uniform ones; peak MB."""
    from algorithms.problems import action_box, get_problem, make_env

    env = make_env(get_problem(problem_name))
    box = action_box(env)
    low, high = box.low, box.high
    rng = np.random.default_rng(0)
    draws = {"training": clip_to_bounds(rng.standard_normal((steps, *low.shape)), low, high),
             "uniform": rng.uniform(low, high, size=(steps, *low.shape))}
    rates = {}
    for kind, actions in draws.items():
        env.reset(seed=0)
        start = time.perf_counter()
        for a in actions:
            _, _, terminated, truncated, _ = env.step(a)
            if terminated or truncated:
                env.reset()
        rates[kind] = steps / (time.perf_counter() - start)
    return rates["training"], rates["uniform"], _peak_mb()


def measure_training(problem_name: str, algo: str, preset: str, learner: str, steps: int) -> tuple[float, float, float]:
    """Our training samples/s (no tests), the process's peak memory (MB), and test-time steps/s.

    Compiled kernels are loaded (or compiled) before the clock starts. The test-time rate is measured
    afterwards, separately: deterministic test episodes of the trained policy in a separate env
    (experiment.evaluate), at least ``steps // 10`` env steps of them.
    """
    from algorithms.agents import ALGORITHMS
    from algorithms.problems import derive_seeds, get_problem, make_env
    from runs.experiment import RunSpec, evaluate, resolve_config

    spec = RunSpec(problem=problem_name, algo=algo, preset=preset, steps=steps, overrides={"learner": learner})
    seeds = derive_seeds(0)
    agent = ALGORITHMS[algo][1](make_env(get_problem(problem_name)), resolve_config(spec),
                                np.random.default_rng(seeds.agent), seeds.train_env, steps)
    warm_up = 200
    agent.train(warm_up)
    start = time.perf_counter()
    agent.train(steps - warm_up)
    train_rate = (steps - warm_up) / (time.perf_counter() - start)
    eval_env = make_env(get_problem(problem_name))
    evaluate(agent, eval_env, 1, seeds.eval_env)
    eval_steps, start = 0, time.perf_counter()
    while eval_steps < steps // 10:
        eval_steps += sum(evaluate(agent, eval_env, 1, None)[1])
    return train_rate, _peak_mb(), eval_steps / (time.perf_counter() - start)


def measure_sb3(problem_name: str, steps: int) -> tuple[float, float]:
    """SB3 PPO (linear actor) training samples/s by its own sample count, and the process's peak memory (MB)."""
    from algorithms.sb3_ppo import make_sb3_ppo

    model, _ = make_sb3_ppo(problem_name, 0)
    start = time.perf_counter()
    model.learn(total_timesteps=steps)
    return model.num_timesteps / (time.perf_counter() - start), _peak_mb()


def measure_compile_seconds(cache_dir: str | None) -> float:
    """Seconds a fresh process needs to import the compiled learner (compiled.py and its kernels.py) and run every
    kernel once, with this cache dir (None: the cache every run uses, warm once anything ran)."""
    code = ("import sys, time; sys.path.insert(0, 'src'); t = time.perf_counter(); from algorithms import compiled; "
            "compiled.warm_up(); print(time.perf_counter() - t)")
    env = {**os.environ, **({} if cache_dir is None else {"NUMBA_CACHE_DIR": cache_dir})}
    done = subprocess.run([sys.executable, "-c", code], cwd=REPO_ROOT, env=env, capture_output=True, text=True,
                          check=True)
    return float(done.stdout.strip().splitlines()[-1])


def critic_outer_inputs(critic, z_pair: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The operands of dV/dW2 = h1 d2^T for z(s) = z_pair[0] (Fig. 2): h1 (64,), d2 = dV/db2 (64,).

    Taken from critic.forward's activations (dV/db2 as values_and_grad computes it), so that the timed product runs on
    the values a real step has (not on whatever memory np.empty gives: often subnormal numbers, 10x slower).
    """
    _, (_, h1, h2) = critic.forward(z_pair[:1])
    return h1[0], critic.w3 * (1.0 - h2[0] * h2[0])             # dV/db2 = w3 (1 - h2^2), as values_and_grad


def learner_breakdown(obs_dim: int, act_dim: int, number: int) -> list[tuple[str, float]]:
    """Microseconds of each piece of one RAC / PD-RAC learner step (timeit, best of 5), paper preset.

    The pieces are the calls rac.StepwiseActorCritic.train makes per sample, on random inputs of the
    problem's dimensions; their sum is the learner's share of a training step (the env excluded). Each
    timing runs a piece ``number`` times.
    """
    import timeit

    from algorithms.critic import MLPCritic
    from algorithms.optim import PlainStep
    from algorithms.pdrac import PeriodicPrimalDualRule
    from algorithms.policy import LinearGaussianPolicy, ObservationNormaliser

    rng = np.random.default_rng(0)
    policy, critic = LinearGaussianPolicy(obs_dim, act_dim, 1.0, rng), MLPCritic(obs_dim, rng)
    obs_norm, z_pair = ObservationNormaliser(obs_dim), rng.uniform(-1, 1, (2, obs_dim))
    state = rng.standard_normal(obs_dim)
    low, high = -np.ones(act_dim), np.ones(act_dim)
    a, mu = policy.sample_with_mean(z_pair[0], rng)
    critic_opt = PlainStep(critic.params.size)
    g, rule = np.zeros_like(policy.theta), PeriodicPrimalDualRule(0.95, 5, policy.theta)
    h1_row, d2 = critic_outer_inputs(critic, z_pair)
    pieces = [
        ("a drawn from pi_theta, Eq. 22", lambda: policy.sample_with_mean(z_pair[0], rng)),
        ("clip a to the action bounds", lambda: clip_to_bounds(a, low, high)),
        ("z(s') = clip((s' - m) / sd)", lambda: obs_norm(state)),
        ("critic V(s), V(s') and dV(s)/dv, Fig. 2", lambda: critic.values_and_grad(z_pair)),
        ("  of which dV/dW2 = h1 d2^T (64 x 64)",
         lambda: h1_row[:, None] * d2[None, :]),
        ("critic step, Eq. 4 (delta dV, alpha x, +=)",
         lambda: critic_opt.step(critic.params, critic.grad * 0.1, 3e-4)),
        ("g = delta Phi(s, a)", lambda: policy.compatible_features(z_pair[0], a, mu) * 0.1),
        ("actor rule, Eqs. 18-19", lambda: rule.step(policy.theta, g, 3e-5)),
    ]
    return [(name, min(timeit.repeat(fn, number=number, repeat=5)) / number * 1e6) for name, fn in pieces]


BREAKDOWN_SHAPES = {"inverted_pendulum (obs 5, act 1)": (5, 1), "bipedal_walker (obs 24, act 4)": (24, 4)}
"""The smallest and the largest problem's (obs, act) dimensions, for the two per-piece breakdowns."""
QUICK_LOOPS = 10
"""``--quick`` divides the breakdowns' timing loops by this and times the smallest problem's shapes only."""
BREAKDOWN_ROUNDS = 3
"""Rounds of each breakdown, the shapes alternating; each piece's time is its best over the rounds (each round's
value is already a best of 5 back-to-back repeats). ``--quick`` runs one."""


def _breakdown_table(title: str, intro: str, measure, number: int, digits: int,
                     quick: bool) -> tuple[list[str], dict]:
    """A per-piece breakdown section: ``measure(obs_dim, act_dim, number)`` -> [(piece, µs)] for each of
    BREAKDOWN_SHAPES (``quick``: the first only, and ``number // QUICK_LOOPS``)."""
    shapes = dict(list(BREAKDOWN_SHAPES.items())[:1]) if quick else BREAKDOWN_SHAPES
    number = number // QUICK_LOOPS if quick else number
    rounds: dict[str, list] = {name: [] for name in shapes}
    for _ in range(1 if quick else BREAKDOWN_ROUNDS):          # the shapes interleaved, so that a slow spell of
        for name, dims in shapes.items():                      # the machine costs one round of each, not one shape
            rounds[name].append(measure(*dims, number))
    rows = {name: [(piece, min(r[i][1] for r in measured)) for i, (piece, _) in enumerate(measured[0])]
            for name, measured in rounds.items()}
    lines = ["", title, "", intro, "", "| piece | " + " | ".join(shapes) + " |", "|---|" + "---|" * len(shapes)]
    for i, (piece, _) in enumerate(next(iter(rows.values()))):
        lines.append(f"| {piece} | " + " | ".join(f"{rows[n][i][1]:.{digits}f}" for n in shapes) + " |")
    return lines, rows


def rounds_text(quick: bool) -> str:
    """How a breakdown's times were taken, as _breakdown_table takes them."""
    return ("best of 5 repeats, one round (--quick)" if quick
            else f"best of 5 repeats in each of {BREAKDOWN_ROUNDS} rounds, the problems alternating")


def breakdown_section(quick: bool = False) -> list[str]:
    """Where the reference path's microseconds go, for the smallest and the largest problem."""
    lines, rows = _breakdown_table(
        "## Why the learner is compiled: where a reference-path learner step spends its time",
        "Each numpy call of the reference per-sample loop (rac.py, `learner=reference`) timed alone with timeit "
        f"({rounds_text(quick)}), in µs. The critic's "
        "forward/backward pass is 20 numpy calls and each other piece 2-4; at "
        "these sizes most of a call is numpy's fixed per-call cost, not arithmetic. The compiled path "
        "(compiled.py) does all of it in one call per sample.", learner_breakdown, 3000, 1, quick)
    totals = [sum(us for piece, us in rows[n] if not piece.startswith("  ")) for n in rows]
    lines.append("| **sum** | " + " | ".join(f"**{t:.1f}**" for t in totals) + " |")
    return lines


def compiled_breakdown(obs_dim: int, act_dim: int, number: int) -> list[tuple[str, float]]:
    """Microseconds of the compiled step and of its costliest pieces (best of 5), RAC, paper preset.

    The pieces run in compiled loops, so they exclude the Python call; the whole step is timed both ways,
    and the difference is what one call from Python costs.
    """
    import math

    import numba

    from algorithms import kernels
    from algorithms.kernels import ArenaLayout

    hidden = 64
    layout, rng = ArenaLayout.for_dimensions(obs_dim, act_dim, (hidden, hidden)), np.random.default_rng(0)
    floats = layout.view("floats")
    floats[kernels.F_SIGMA], floats[kernels.F_OBS_CLIP] = 1.0, 5.0
    floats[kernels.F_GAMMA], floats[kernels.F_LOSS_SCALE] = 0.99, 1.0
    floats[kernels.F_ALPHA], floats[kernels.F_BETA], floats[kernels.F_RHO] = 1e-9, 1e-9, 1.0
    from algorithms.critic import MLPCritic

    net = MLPCritic(obs_dim, rng)                            # the run's initialisation (normc)
    layout.view("params")[:] = net.params
    z_rows = np.clip(rng.standard_normal((2, obs_dim)), -5.0, 5.0)
    layout.view("z_pair", (2, obs_dim))[:] = z_rows
    pre1 = z_rows @ net.W1 + net.b1                          # the tanh units' inputs, as in a real step
    pre2 = np.tanh(pre1) @ net.W2 + net.b2
    layout.view("obs_std")[:], layout.view("high")[:], layout.view("low")[:] = 1.0, 1.0, -1.0
    layout.view("noise")[:] = rng.standard_normal(layout.view("noise").size)
    arena, meta, state = layout.arena, layout.meta, rng.standard_normal(obs_dim)
    params, grad = layout.view("params"), layout.view("grad")
    z_pair, h1, h2 = (layout.view(n, (2, -1)) for n in ("z_pair", "h1", "h2"))
    moments = np.zeros((2, params.size))

    @numba.njit
    def whole(n, state, arena, meta):
        for _ in range(n):
            kernels.stepwise_sample(state, 0.0, False, False, 0, arena, meta)

    @numba.njit
    def critic(n, params, obs_dim, z_pair, h1, h2, grad):
        for _ in range(n):
            kernels._critic_values_and_grad(params, obs_dim, 64, 64, z_pair, h1, h2, grad)

    @numba.njit
    def tanh_calls(n, pre, out):
        for _ in range(n):
            for k in range(pre.shape[0]):
                out[k] = math.tanh(pre[k])

    @numba.njit
    def critic_step(n, kind, params, grad, m, v):
        for _ in range(n):
            kernels._optimizer_step(kind, params, grad, 1e-9, 1e-9, m, v, 1, 1e-5)

    def from_python(n):
        for _ in range(n):
            kernels.stepwise_sample(state, 0.0, False, False, 0, arena, meta)

    pieces: list[tuple[str, Callable[..., Any], tuple]] = [
              ("one step, called from Python (stepwise_sample)", from_python, ()),
              ("one step, inside a compiled loop", whole, (state, arena, meta)),
              ("  of which V(s), V(s'), dV(s)/dv (Fig. 2)", critic, (params, obs_dim, z_pair, h1, h2, grad)),
              ("    of which its 256 libm tanh calls", tanh_calls,
               (np.concatenate([pre1.ravel(), pre2.ravel()]), np.zeros(4 * hidden))),
              ("  of which the plain critic step (Eq. 4)", critic_step, (kernels.OPT_SGD, params, grad, *moments)),
              ("an Adam critic step instead (authors preset)", critic_step, (kernels.OPT_ADAM, params, grad, *moments))]
    out = []
    for name, function, args in pieces:
        function(10, *args)                                    # compile outside the clock
        best = min(_seconds(function, number, args) for _ in range(5))
        out.append((name, best / number * 1e6))
    return out


def _seconds(function, number: int, args: tuple) -> float:
    start = time.perf_counter()
    function(number, *args)
    return time.perf_counter() - start


def compiled_breakdown_section(quick: bool = False) -> list[str]:
    """Where the compiled step's microseconds go, for the smallest and the largest problem."""
    return _breakdown_table(
        "## Where the compiled step spends its time",
        "compiled.stepwise_sample (RAC, paper preset) and its costliest pieces, each in a compiled loop "
        f"({rounds_text(quick)}), in µs; the first two rows' "
        "difference is the cost of one call from Python. The numerics are frozen "
        "(the committed runs must rerun bit for bit), so the critic's tanh stays libm's, one call per unit, and "
        "Adam's square root and division per parameter stay as they are.", compiled_breakdown, 20_000, 2, quick)[0]


_MEMORY_PROBE = """
import json, sys
sys.path.insert(0, "src")
def peak():
    for line in open("/proc/self/status"):
        if line.startswith("VmHWM:"):
            return float(line.split()[1]) / 1024.0
import gymnasium
steps = [("python, numpy, gymnasium", peak())]
import numba
steps.append(("+ numba (LLVM)", peak()))
from algorithms import compiled
compiled.warm_up()
steps.append(("+ the compiled kernels, loaded from the JIT cache", peak()))
from algorithms.problems import get_problem, make_env
envs = []
for name in ("+ the training env", "+ the separate test env"):
    envs.append(make_env(get_problem(sys.argv[1])))
    envs[-1].reset(seed=0)
    steps.append((name, peak()))
print(json.dumps(steps))
"""
"""Run in a new interpreter (not a spawned worker, which would import this module and numba first)."""


def memory_breakdown(problem_name: str) -> list[tuple[str, float]]:
    """Peak resident MB of a new process after each thing a run loads, in the order a run loads them."""
    done = subprocess.run([sys.executable, "-c", _MEMORY_PROBE, problem_name], cwd=REPO_ROOT, capture_output=True,
                          text=True, check=True)
    return [tuple(step) for step in json.loads(done.stdout.strip().splitlines()[-1])]


def memory_section() -> list[str]:
    """Where a run's peak memory comes from, for a Box2D and a Bullet problem (Linux only: VmHWM)."""
    if not Path("/proc/self/status").exists():
        return []
    problems = ("lunar_lander", "inverted_pendulum")
    rows = {p: memory_breakdown(p) for p in problems}
    lines = ["", "## Where a run's memory goes", "",
             "Peak resident MB (VmHWM) of a new process after each thing a run loads (cumulative; shared library "
             "pages count in every process that maps them, though the OS keeps one copy for all workers).", "",
             "| loaded | " + " | ".join(problems) + " |", "|---|" + "---|" * len(problems)]
    for i, (step, _) in enumerate(rows[problems[0]]):
        lines.append(f"| {step} | " + " | ".join(f"{rows[p][i][1]:.0f}" for p in problems) + " |")
    return lines


def _in_fresh_process(function, *args) -> tuple:
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
        return pool.submit(function, *args).result()


def test_steps_per_run(problem: str) -> int:
    """Test steps of one paper-profile run, an upper bound: 500 tests x 5 full-length episodes."""
    from algorithms.problems import get_problem, make_env

    env = make_env(get_problem(problem))
    limit = env.spec.max_episode_steps if env.spec is not None else None
    env.close()
    if limit is None:
        raise ValueError(f"{problem}: its env has no time limit, so its tests' length has no bound")
    return 500 * 5 * limit


def projected_paper_cost(rates: dict, eval_rates: dict, raw: dict, algos=ALGOS, seeds: int = 30) -> dict:
    """Core-hours of one preset of the paper profile (the paper's protocol: 4 x 6 x 30 runs of 5M samples).

    ``floor``: 5M env steps per run at the raw env rate, nothing else (45 to 95 core-hours on this
    project's machines); ``test_floor``: the tests' env steps (upper bound) at the raw env rate, which
    the protocol needs on top; ``training``: at our measured training rates; ``tests``: the tests'
    upper bound at our measured test-time rates.
    """
    floor = test_floor = training = tests = 0.0
    for problem in raw:
        n_test = test_steps_per_run(problem)
        for algo in algos:
            floor += seeds * 5_000_000 / raw[problem]
            test_floor += seeds * n_test / raw[problem]
            training += seeds * 5_000_000 / rates[(problem, algo)]
            tests += seeds * n_test / eval_rates[(problem, algo)]
    return {"floor": floor / 3600.0, "test_floor": test_floor / 3600.0, "training": training / 3600.0,
            "tests": tests / 3600.0}


def command_line(args: argparse.Namespace) -> str:
    """The command that made a benchmark page: every option that shapes its rows (``--problems``, ``--algos`` and
    the flags only where they differ from the defaults; ``--out`` left out: where the page went is not what it
    measured)."""
    parts = ["python src/benchmark.py", f"--rollouts {args.rollouts}", f"--repeats {args.repeats}",
             f"--presets {args.presets}"]
    parts += [f"--{name} {value}" for name, value, default in (("problems", args.problems, ",".join(PROBLEMS)),
                                                               ("algos", args.algos, ",".join(ALGOS)))
              if value != default]
    parts += [f"--{flag.replace('_', '-')}" for flag in ("no_sb3", "no_breakdown", "quick") if getattr(args, flag)]
    return " ".join(parts)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--problems", default=",".join(PROBLEMS), help="comma-separated problems")
    parser.add_argument("--algos", default=",".join(ALGOS), help="comma-separated algorithms")
    parser.add_argument("--presets", default="paper,authors",
                        help="comma-separated presets; the authors preset is measured for "
                             f"{', '.join(AUTHORS_MEASURED)}, whose per-sample work it changes (Adam, windowed rule)")
    parser.add_argument("--rollouts", type=int, default=5,
                        help=f"samples per measurement, in units of SB3's {SB3_ROLLOUT}-sample rollout")
    parser.add_argument("--repeats", type=int, default=5,
                        help="interleaved rounds; medians are reported, each ratio with its range over the rounds")
    parser.add_argument("--no-sb3", action="store_true", help="skip the stable-baselines3 measurements")
    parser.add_argument("--no-breakdown", action="store_true", help="skip the per-piece timing of the reference step")
    parser.add_argument("--quick", action="store_true",
                        help=f"a smoke run, to check the benchmark works here: no cold-cache compile (about a minute), "
                             f"the breakdowns on the smallest problem only with 1/{QUICK_LOOPS} of their timing loops; "
                             "needs --out (paper/tables/benchmark.md is the full run's)")
    parser.add_argument("--out", type=Path, default=None, help="default: paper/tables/benchmark.md")
    args = parser.parse_args(argv)
    problems = [p for p in args.problems.split(",") if p]
    algos = [a for a in args.algos.split(",") if a]
    presets = [p for p in args.presets.split(",") if p]
    bad = ([p for p in problems if p not in PROBLEMS] + [a for a in algos if a not in ALGOS]
           + [p for p in presets if p not in ("paper", "authors")])
    if bad or not presets:
        parser.error(f"unknown {', '.join(bad) or 'empty --presets'} (problems: {', '.join(PROBLEMS)}; algorithms: "
                     f"{', '.join(ALGOS)}; presets: paper, authors)")
    if args.rollouts < 1 or args.repeats < 1:
        parser.error("--rollouts and --repeats must be >= 1")
    if args.quick and args.out is None:
        parser.error("--quick needs --out: paper/tables/benchmark.md holds the full benchmark's report")
    args.out = args.out or REPO_ROOT / "paper" / "tables" / "benchmark.md"
    try:
        check_output(args.out, folder=False)
    except RunFolderError as err:
        parser.error(str(err))
    args.steps = args.rollouts * SB3_ROLLOUT
    args.load_at_start = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    variants = [(a, p) for p in presets for a in algos if p == "paper" or a in AUTHORS_MEASURED]
    timed = [(a, p, learner) for a, p in variants for learner in LEARNER_VARIANTS[a]]

    for name, value in ONE_THREAD.items():      # as in a sweep: one BLAS thread per process, for us and SB3
        os.environ.setdefault(name, value)
    from tqdm import tqdm
    total = len(problems) * args.repeats * (1 + len(timed) + (0 if args.no_sb3 else 1)) + 2
    bar = tqdm(total=total, desc="measurements", file=sys.stderr)
    with tempfile.TemporaryDirectory() as cache:      # a cold JIT cache, then the same cache warm
        compile_s = {} if args.quick else {"cold": measure_compile_seconds(cache)}
        bar.update()
        compile_s["warm"] = measure_compile_seconds(None if args.quick else cache)
        bar.update()
    m = Measurements(compile_s=compile_s)
    for problem in problems:
        samples: dict = {"raw": [], "sb3": [], **{v: [] for v in timed}}
        for _ in range(args.repeats):        # interleaved, so that a noisy minute hits every measurement alike
            samples["raw"].append(_in_fresh_process(measure_raw, problem, args.steps))
            bar.update()
            for variant in timed:
                samples[variant].append(_in_fresh_process(measure_training, problem, *variant, args.steps))
                bar.update()
            if not args.no_sb3:
                samples["sb3"].append(_in_fresh_process(measure_sb3, problem, args.steps))
                bar.update()
        m.add(problem, samples, timed)
    bar.close()
    text = report(args, problems, variants, m)
    if not args.no_breakdown:
        text += "\n".join([*_in_fresh_process(breakdown_section, args.quick),
                            *_in_fresh_process(compiled_breakdown_section, args.quick), *memory_section()]) + "\n"
    print(text)
    from analysis.runs_table import publish
    publish(text, args.out)
    return 0


def _target(algo: str, problem: str) -> float:
    return (MOUNTAIN_CAR_TARGETS if problem == "mountain_car" else TRAINING_TARGETS)[algo]


@dataclass
class Measurements:
    """The benchmark's medians over its rounds, keyed by problem or by (problem, algo, preset, learner), and the
    ranges of the ratios taken within each round (the raw env's rate and a learner's, or the compiled and reference
    learners', measured in the same round)."""

    compile_s: dict[str, float]
    """JIT compile seconds: "cold" (an empty cache; not with --quick) and "warm"."""
    raw: dict[str, float] = field(default_factory=dict)
    """Raw env steps/s with training-like actions (every ratio's denominator)."""
    raw_uniform: dict[str, float] = field(default_factory=dict)
    rates: dict[tuple, float] = field(default_factory=dict)
    """Training samples/s."""
    memory: dict[tuple, float] = field(default_factory=dict)
    """Peak MB, the largest over the rounds."""
    eval_rates: dict[tuple, float] = field(default_factory=dict)
    """Test steps/s."""
    sb3: dict[str, float] = field(default_factory=dict)
    """stable-baselines3 PPO samples/s."""
    ratios: dict[tuple, list[float]] = field(default_factory=dict)
    """Per round, a learner's rate / the same round's raw rate."""
    speedups: dict[tuple, list[float]] = field(default_factory=dict)
    """Per round, the compiled rate / the same round's reference rate (keyed by the compiled learner)."""
    test_ratios: dict[tuple, list[float]] = field(default_factory=dict)
    """Per round, a learner's test steps/s / the same round's raw rate."""
    sb3_ratios: dict[tuple, list[float]] = field(default_factory=dict)
    """Per round, a learner's rate / the same round's stable-baselines3 PPO rate (where SB3 was measured)."""

    def add(self, problem: str, samples: dict, timed: list[tuple]) -> None:
        """One problem's rounds: ``samples`` maps "raw", "sb3" and each timed (algo, preset, learner) to its
        per-round measurements (measure_raw's, measure_sb3's, measure_training's tuples), in round order."""
        raw_rounds = [r[0] for r in samples["raw"]]
        self.raw[problem] = float(np.median(raw_rounds))
        self.raw_uniform[problem] = float(np.median([r[1] for r in samples["raw"]]))
        for variant in timed:
            key, measured = (problem, *variant), samples[variant]
            self.rates[key] = float(np.median([r[0] for r in measured]))
            self.memory[key] = float(max(r[1] for r in measured))
            self.eval_rates[key] = float(np.median([r[2] for r in measured]))
            self.ratios[key] = [r[0] / raw for r, raw in zip(measured, raw_rounds, strict=True)]
            self.test_ratios[key] = [r[2] / raw for r, raw in zip(measured, raw_rounds, strict=True)]
            if samples["sb3"]:
                self.sb3_ratios[key] = [r[0] / s[0] for r, s in zip(measured, samples["sb3"], strict=True)]
            if variant[2] == "compiled" and (*variant[:2], "reference") in samples:
                reference = samples[(*variant[:2], "reference")]
                self.speedups[key] = [c[0] / r[0] for c, r in zip(measured, reference, strict=True)]
        if samples["sb3"]:
            self.sb3[problem] = float(np.median([r[0] for r in samples["sb3"]]))


def with_range(per_round: list[float], unit: str = "") -> str:
    """The median of a ratio's per-round values with their range: "0.87 [0.80-0.92]" (one round: the value)."""
    text = f"{float(np.median(per_round)):.2f}{unit}"
    return text if len(per_round) < 2 else f"{text} [{min(per_round):.2f}-{max(per_round):.2f}]"


def report(args, problems, variants, m: Measurements) -> str:
    """The markdown of paper/tables/benchmark.md."""
    raw, raw_uniform, rates, memory, eval_rates, sb3 = m.raw, m.raw_uniform, m.rates, m.memory, m.eval_rates, m.sb3
    from importlib.metadata import version

    from runs.provenance import package_versions

    versions = {**package_versions(), "numba": version("numba"), "stable_baselines3": version("stable_baselines3")}
    cpu = platform.processor()
    if Path("/proc/cpuinfo").exists():
        cpu = next((line.split(":", 1)[1].strip() for line in Path("/proc/cpuinfo").read_text().splitlines()
                    if line.startswith("model name")), cpu)
    mark = lambda ok: "met" if ok else "**not met**"  # noqa: E731
    lines = ["# Benchmark: throughput against raw env stepping and stable-baselines3", "",
             *(["**A smoke run (`--quick`)**: it checks that the benchmark works here; its numbers are not for "
                "publishing.", ""] if args.quick else []),
             f"Generated by `{command_line(args)}` on {dt.date.today().isoformat()}: {cpu}, "
             f"{multiprocessing.cpu_count()} cores, "
             f"{platform.platform()}; python {versions['python']}, numpy {versions['numpy']}, "
             f"numba {versions['numba']}, "
             f"gymnasium {versions['gymnasium']}, pybullet {versions['pybullet']}, mujoco {versions['mujoco']}, "
             f"torch {versions['torch']}, "
             f"stable-baselines3 {versions['stable_baselines3']}; 1-minute load average at the start "
             f"{args.load_at_start:.1f} (other processes then running count in it). One fresh process per "
             "measurement with one BLAS "
             f"thread, medians of {args.repeats} interleaved rounds; a ratio is the median of its per-round values "
             "(a round's rate over the same round's raw stepping, or the compiled over the reference learner's) "
             f"with their range in brackets, how much of it is noise; {args.steps:,} training samples each "
             f"({args.rollouts} x SB3's {SB3_ROLLOUT}-sample rollout; tests excluded). Absolute rates depend on the "
             "machine (3-4x between machines of this project); compare the ratios, which are taken in one run.", "",
             "*Raw env*: our `make_env` stepped with pre-drawn actions, drawn like training's (N(0, 1) clipped: the "
             "initial policy's distribution; the ratios use this) or uniformly over the action box. *Compiled* and "
             "*reference*: the `learner` config field (compiled.py, or the numpy code of rac.py and its parts). "
             "*Learner µs/sample*: 1e6/compiled − 1e6/raw, everything per sample that is not the env. *Test steps/s*: "
             "deterministic test episodes of the trained policy on the compiled path, measured separately. Targets "
             f"(the compiled path's): RAC and PD-RAC ≥ {TRAINING_TARGETS['rac']}x raw "
             f"(MountainCar ≥ {MOUNTAIN_CAR_TARGETS['rac']}x), "
             f"ARS ≥ {TRAINING_TARGETS['ars']}x (MountainCar ≥ {MOUNTAIN_CAR_TARGETS['ars']}x), test episodes ≥ "
             f"{TEST_TARGET}x, PPO-Linear ≥ {SB3_TARGET:g}x SB3, peak memory < {MEMORY_TARGET_MB:.0f} MB.", "",
             "| problem | algorithm | preset | raw steps/s (training-like) | raw, uniform actions | compiled samples/s "
             "| ratio to raw | reference samples/s | ratio to raw | compiled / reference | learner µs/sample | target "
             "| test steps/s | test ratio | peak MB | SB3 PPO samples/s | ours / SB3 |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for problem in problems:
        for algo, preset in variants:
            key = (problem, algo, preset, "compiled")
            rate, ratio = rates[key], float(np.median(m.ratios[key]))
            ref_key = (problem, algo, preset, "reference")
            reference = rates.get(ref_key)
            ref_cells = (f"{reference:,.0f} | {with_range(m.ratios[ref_key])} | {with_range(m.speedups[key], 'x')}"
                         if reference else " | | ")
            test_ratio = float(np.median(m.test_ratios[key]))
            if algo == "ppo_linear":
                versus = f"{sb3[problem]:,.0f} | {with_range(m.sb3_ratios[key], 'x')}" if problem in sb3 else " | "
                met = mark(float(np.median(m.sb3_ratios[key])) >= SB3_TARGET) if problem in sb3 else ""
            else:
                versus, met = " | ", mark(ratio >= _target(algo, problem))
            met += "; tests " + mark(test_ratio >= TEST_TARGET) if met else ""
            lines.append(f"| {problem} | {algo} | {preset} | {raw[problem]:,.0f} | {raw_uniform[problem]:,.0f} | "
                         f"{rate:,.0f} | {with_range(m.ratios[key])} | {ref_cells} | "
                         f"{1e6 / rate - 1e6 / raw[problem]:,.1f} | {met} | "
                         f"{eval_rates[key]:,.0f} | {with_range(m.test_ratios[key])} | {memory[key]:.0f} | {versus} |")
    peak = max(memory.values())
    cold = "not measured (--quick)" if args.quick else f"{m.compile_s['cold']:.1f} s"
    lines += ["", f"Peak memory of any run: {peak:.0f} MB ({mark(peak < MEMORY_TARGET_MB)}). "
                  f"JIT compile time (compiled.warm_up in a fresh process): {cold} with an "
                  f"empty cache, once per machine and code version; {m.compile_s['warm']:.2f} s with the cache filled, "
                  "which is what every later process (each sweep or Ray worker) pays once. The cache lives under .venv "
                  "(numba-cache/), or in the system temp folder where there is no .venv."]
    algos = {a for a, _ in variants}
    if set(PAPER_PROBLEMS) <= set(problems) and algos == set(ALGOS):        # the paper's protocol: its problems
        lines += ["", "Projected cost of the paper profile on the compiled path (per preset: the paper's protocol, "
                      "720 runs of 5M samples and a 5-episode test every 10k), in core-hours (the authors preset at "
                      "the paper preset's rates where it was not measured):", "",
                  "| preset | env-stepping floor (5M raw steps per run) | training | tests (upper bound: full-length "
                  f"episodes) | total | total / floor | target ({COST_TARGET}x floor) | the tests' env steps at raw "
                  "speed | total / (floor + tests' steps) |",
                  "|---|---|---|---|---|---|---|---|---|"]
        totals = []
        for preset in sorted({p for _, p in variants}, key=("paper", "authors").index):
            pick = {(problem, algo): (problem, algo, preset, "compiled")
                    if (problem, algo, preset, "compiled") in rates else (problem, algo, "paper", "compiled")
                    for problem in PAPER_PROBLEMS for algo in ALGOS}
            cost = projected_paper_cost({k: rates[v] for k, v in pick.items()},
                                        {k: eval_rates[v] for k, v in pick.items()},
                                        {problem: raw[problem] for problem in PAPER_PROBLEMS})
            total = cost["training"] + cost["tests"]
            totals.append(total)
            met = mark(total <= COST_TARGET * cost["floor"])
            lines.append(f"| {preset} | {cost['floor']:,.0f} | {cost['training']:,.0f} | {cost['tests']:,.0f} | "
                         f"{total:,.0f} | {total / cost['floor']:.2f}x | {met} | {cost['test_floor']:,.0f} | "
                         f"{total / (cost['floor'] + cost['test_floor']):.2f}x |")
        lines += ["", "The target's floor counts the training samples only; the protocol's test episodes step the "
                      "env too (up to 0.5x as many steps again, 0.8x on BipedalWalker, with full-length episodes), "
                      "so no implementation can go below the last column's 1.0x, while the target's ratio cannot go "
                      "below 1 + tests / floor."]
        both = sum(totals) if len(totals) == 2 else 2 * totals[0]
        lines += ["", f"Our `paper` profile runs both presets: about {both:,.0f} core-hours on this machine, "
                      f"{both / 32:,.1f} h on a 32-core machine like it."]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    sys.exit(main())
