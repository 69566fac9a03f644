"""The command line every training script shares (src/sweep.py and src/train_<problem>.py call main): the runs it
asks for as RunSpecs, validated before anything runs, then runs.batch.run_sweep and a summary."""
from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import typing
from pathlib import Path

import numpy as np

from algorithms.agents import ALGORITHMS
from algorithms.names import PAPER_PROBLEMS, parse_names
from algorithms.presets import PRESETS
from algorithms.problems import PROBLEMS, get_problem
from runs.batch import BACKENDS, Outcome, SweepOptions, print_plan, resumable_line, run_sweep
from runs.experiment import DEFAULT_OUT, RunSpec, resolve_config
from runs.folders import RunFolderError, run_folder
from runs.profiles import CAMPAIGN_PROFILE, PROFILES
from runs.ray_backend import check_ray_address

OVERRIDABLE = ("alpha", "beta", "gamma", "sigma", "rho", "K")
"""Hyper-parameters with a flag of their own; every other config field is set with --set FIELD=VALUE."""


MAX_SEEDS = 10_000
"""The most seeds one command line may ask for (the paper's protocol is 30)."""


def nonempty(text: str) -> str:
    """An argparse type: the text, refused when empty (an empty value is never read as "not given")."""
    if not text.strip():
        raise argparse.ArgumentTypeError("empty: give a value or leave the flag out")
    return text


def nonempty_path(text: str) -> Path:
    """An argparse type: a path, refused when empty (Path('') is the current folder)."""
    return Path(nonempty(text))


def finite_float(text: str) -> float:
    """An argparse type: a finite number (inf and nan are refused)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid float value: {text!r}") from None
    if not np.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text} is not a finite number")
    return value


OverrideValue = bool | int | float | str | tuple[int, ...] | None
"""A ``--set`` value, typed like its config field (parse_override)."""


def parse_override(algo: str, text: str) -> tuple[str, OverrideValue]:
    """``FIELD=VALUE`` -> (field, value typed like the field of the algorithm's config)."""
    config_cls, _ = ALGORITHMS[algo]
    name, sep, raw = text.partition("=")
    types = typing.get_type_hints(config_cls)
    if not sep or name not in types:
        raise ValueError(f"--set takes FIELD=VALUE with FIELD one of {algo}'s hyper-parameters: "
                         f"{', '.join(f.name for f in dataclasses.fields(config_cls))}; got {text!r}")
    kind = types[name]
    try:
        if kind is bool:
            if raw.lower() not in ("true", "false", "1", "0"):
                raise ValueError("expected true or false")
            return name, raw.lower() in ("true", "1")
        if kind == (int | None):
            return name, None if raw.lower() == "none" else int(raw)
        if kind == tuple[int, int]:
            sizes = tuple(int(x) for x in raw.split(","))
            if len(sizes) != 2 or min(sizes) < 1:
                raise ValueError("expected two positive integers, e.g. 64,64")
            return name, sizes
        if kind is float and not np.isfinite(float(raw)):
            raise ValueError("not a finite number")
        return name, kind(raw)
    except ValueError as err:
        raise ValueError(f"--set {name}: cannot read {raw!r} as {getattr(kind, '__name__', kind)} ({err})") from None


def parse_seeds(text: str) -> list[int]:
    """``0-29``, ``0,3,7`` or ``0-4,10`` -> sorted distinct seeds."""
    ranges = []
    try:
        for part in text.split(","):
            first, dash, last = part.strip().partition("-")
            lo, hi = int(first), int(last) if dash else int(first)
            if lo < 0 or hi < lo:
                raise ValueError
            ranges.append((lo, hi))
    except ValueError:
        raise ValueError(f"malformed --seeds {text!r}: use non-negative integers and ranges, "
                         "e.g. 0-29, 0,3,7 or 0-4,10") from None
    asked = sum(hi - lo + 1 for lo, hi in ranges)
    if asked > MAX_SEEDS:
        raise ValueError(f"--seeds {text} asks for {asked:,} seeds; at most {MAX_SEEDS:,} in one command")
    return sorted({seed for lo, hi in ranges for seed in range(lo, hi + 1)})


def build_parser(problem: str | None) -> argparse.ArgumentParser:
    if problem is None:
        prog, what = "sweep.py", "the chosen problems (--problem) or any gymnasium id (--env-id)"
    else:
        p = get_problem(problem)
        prog, what = f"train_{problem}.py", f"{p.paper_name} ({p.env_id}; the paper used {p.paper_env_id})"
    parser = argparse.ArgumentParser(
        prog=prog, formatter_class=argparse.RawDescriptionHelpFormatter,
        description=f"Train on {what}, testing the deterministic policy in a separate env every eval-every "
                    "samples (Sec. V-C). One folder per run under OUT/PROFILE/PROBLEM/ALGO-PRESET/seedN with "
                    "curve.csv, run.json and policy.npz. Complete runs are skipped, interrupted ones resume "
                    "from their checkpoint, crashed ones leave error.txt.",
        epilog="profiles:\n" + "\n".join(f"  {p.name:<7s} {p.description}" for p in PROFILES.values()))
    if problem is None:
        group = parser.add_mutually_exclusive_group()
        group.add_argument("--problem", default="all", type=nonempty,
                           help=f"one of {', '.join(PROBLEMS)}, a comma-separated list, or all (default: the "
                                f"paper's {len(PAPER_PROBLEMS)}, {', '.join(PAPER_PROBLEMS)}; a problem not in the "
                                "paper only when named)")
        group.add_argument("--env-id", type=nonempty,
                           help="any gymnasium id with a continuous action space, e.g. Pendulum-v1")
    parser.add_argument("--algo", default=None, type=nonempty,
                        help=f"{', '.join(ALGORITHMS)}: one, a comma-separated list, or all "
                             "(default: the profile's)")
    parser.add_argument("--preset", default=None, type=nonempty,
                        help=f"{', '.join(PRESETS)}: one, a list, or all (default: the profile's)")
    parser.add_argument("--profile", choices=[str(name) for name in PROFILES], default="quick",
                        help="budget (see below); default quick")
    parser.add_argument("--seeds", type=nonempty, help="seeds, e.g. 0-29, 0,3,7 (default: the profile's)")
    parser.add_argument("--seed", type=int, help="one seed (the same as --seeds N)")
    parser.add_argument("--steps", type=int, help="training samples per run (default: the profile's)")
    parser.add_argument("--eval-every", type=int, help="test every N samples (default: the profile's)")
    parser.add_argument("--eval-episodes", type=int, help="episodes per test (default: the profile's)")
    parser.add_argument("--best-retest-episodes", type=int,
                        help="fresh episodes of the best-so-far policy at the end of a run, 0 = none "
                             "(default: the profile's)")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="parallel runs (default: cores)")
    parser.add_argument("--backend", choices=list(BACKENDS), default="local", help="local process pool or Ray")
    parser.add_argument("--address", type=nonempty, help="with --backend ray: a running cluster's address (host:port)")
    parser.add_argument("--checkpoint-every", type=int, default=100_000,
                        help="write a resumable checkpoint every N samples (0 = never; default 100000)")
    parser.add_argument("--out", type=nonempty_path, default=DEFAULT_OUT,
                        help=f"root of the run folders (default {DEFAULT_OUT})")
    parser.add_argument("--max-hours", type=float,
                        help="time box: shortly before H hours, running runs checkpoint at an episode boundary and "
                             "stop, the rest wait; exit 0 and say what is left (rerun the same command to resume; "
                             "what a Slurm walltime needs)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.add_argument("--dry-run", action="store_true",
                        help="print the runs and their projected cost, then stop without training")
    overrides = parser.add_argument_group("hyper-parameter overrides (on top of the preset)")
    overrides.add_argument("--alpha", type=finite_float, help="critic step size (Eq. 4)")
    overrides.add_argument("--beta", type=finite_float, help="actor step size (Eqs. 5, 17-19)")
    overrides.add_argument("--gamma", type=finite_float, help="discount factor")
    overrides.add_argument("--sigma", type=finite_float, help="policy standard deviation (Eq. 22)")
    overrides.add_argument("--rho", type=finite_float, help="PD-RAC: weight of historical gradients, in (0, 1]")
    overrides.add_argument("--K", type=int, help="PD-RAC: period of the periodic update, an integer >= 1")
    overrides.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE",
                           help="any other field of the algorithm's config, e.g. --set terminal_mask=false "
                                "(repeatable; an unknown field lists the valid ones)")
    return parser


def specs_from_args(args: argparse.Namespace, problem: str | None) -> list[RunSpec]:
    """Every RunSpec the command line asks for, validated before anything runs."""
    profile = PROFILES[args.profile]
    if profile.name == CAMPAIGN_PROFILE:
        raise ValueError("the claims profile is run by src/campaign.py (./run_all.sh campaign), which picks its "
                         "algorithms, presets and the matched-settings control per problem")
    if profile.name == "control":
        raise ValueError("the control profile is run by its experiments: src/matched_control.py "
                         "(./run_all.sh control) and src/rho_k_sweep.py (./run_all.sh rho_k)")
    if problem is not None:
        problems = [problem]
    elif args.env_id:
        import gymnasium as gym

        from algorithms.problems import make_env
        env = make_env(get_problem(args.env_id))
        if not isinstance(env.action_space, gym.spaces.Box):
            raise ValueError(f"--env-id {args.env_id}: the action space is {env.action_space}, not continuous (Box)")
        env.close()
        problems = [args.env_id]
    else:
        problems = parse_names("problem", args.problem, list(PROBLEMS), everything=PAPER_PROBLEMS)
    algos = parse_names("algorithm", args.algo, list(ALGORITHMS)) if args.algo else list(profile.algorithms)
    presets = parse_names("preset", args.preset, list(PRESETS)) if args.preset else list(profile.presets)
    if args.seed is not None and args.seeds is not None:
        raise ValueError("give --seed or --seeds, not both")
    seeds = [args.seed] if args.seed is not None else (parse_seeds(args.seeds) if args.seeds else list(profile.seeds))
    budget = {"steps": args.steps, "eval_every": args.eval_every, "eval_episodes": args.eval_episodes,
              "best_retest_episodes": args.best_retest_episodes}
    custom = any(v is not None for v in budget.values())
    budget = {k: getattr(profile, k) if v is None else v for k, v in budget.items()}
    if args.max_hours is not None and not args.max_hours > 0:
        raise ValueError(f"--max-hours must be > 0, got {args.max_hours}")
    if args.workers < 1:
        raise ValueError(f"--workers must be >= 1, got {args.workers}")
    if args.checkpoint_every < 0:
        raise ValueError(f"--checkpoint-every must be >= 0, got {args.checkpoint_every}")
    if args.address and args.backend != "ray":
        raise ValueError("--address goes with --backend ray")
    specs = []
    for algo in algos:
        overrides = {k: getattr(args, k) for k in OVERRIDABLE if getattr(args, k) is not None}
        overrides.update(parse_override(algo, text) for text in args.set)
        for prob in problems:
            for preset in presets:
                for seed in seeds:
                    spec = RunSpec(problem=prob, algo=algo, preset=preset, seed=seed,
                                   profile="custom" if custom else profile.name, overrides=overrides, **budget)
                    resolve_config(spec)  # rho, K, step sizes, --set values: checked before anything runs
                    specs.append(spec)
    return specs


def summary_table(outcomes: list[Outcome]) -> str:
    groups: dict[tuple[str, str, str], list[Outcome]] = {}
    for o in outcomes:
        groups.setdefault((o.spec.problem, o.spec.algo, o.spec.preset), []).append(o)
    lines = [f"{'problem':<27s} {'algorithm':<11s} {'preset':<8s} {'runs ok':>7s}  final performance (mean ± std)"]
    for (problem, algo, preset), group in groups.items():
        values = [o.final_performance for o in group if o.status in ("complete", "skipped")]
        spread = float(np.std(values, ddof=1)) if len(values) > 1 else float("nan")     # ddof 1, as the tables
        perf = f"{np.mean(values):10.2f} ± {spread:.2f}" if values else "         -"
        lines.append(f"{problem:<27s} {algo:<11s} {preset:<8s} {len(values):>3d}/{len(group):<3d}  {perf}")
    return "\n".join(lines)


def main(argv: list[str] | None = None, problem: str | None = None) -> int:
    """The command line of sweep.py and of every train_<problem>.py; returns the exit code."""
    parser = build_parser(problem)
    args = parser.parse_args(argv)
    try:
        specs = specs_from_args(args, problem)
    except (ValueError, TypeError) as err:
        parser.error(str(err))
    if args.profile == "paper" or args.dry_run:
        print_plan(f"{specs[0].profile} profile", specs, args.out, args.workers, args.dry_run)
    if args.dry_run:
        return 0
    try:
        if args.backend == "ray" and args.address:
            check_ray_address(args.address)
        outcomes = run_sweep(specs, args.out, SweepOptions(
            workers=args.workers, backend=args.backend, checkpoint_every=args.checkpoint_every, address=args.address,
            command=(parser.prog, *(sys.argv[1:] if argv is None else argv)), show_progress=not args.quiet,
            max_hours=args.max_hours))
    except (RunFolderError, ConnectionError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("\ninterrupted: every completed run is kept; interrupted runs resume from their checkpoints "
              "when the same command is run again", file=sys.stderr)
        return 130
    print(summary_table(outcomes))
    failed = [o for o in outcomes if o.status == "failed"]
    paused = [o for o in outcomes if o.status == "paused"]
    held = [o for o in outcomes if o.status == "held"]
    skipped = sum(o.status == "skipped" for o in outcomes)
    print(f"{len(outcomes) - len(failed) - len(paused) - len(held)} of {len(outcomes)} runs complete ({skipped} were "
          f"already)" + (f"; {len(held)} left to the live sweep computing them" if held else "")
          + f"; results in {args.out}")
    if paused:
        print(resumable_line(outcomes, args.out))
    if failed:
        print(f"{len(failed)} failed:", file=sys.stderr)
        for o in failed:
            print(f"  {run_folder(args.out, o.spec)}: {o.message}", file=sys.stderr)
        return 1
    return 0
