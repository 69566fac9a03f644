"""Sec. V-C: one training run, its periodic deterministic tests, and the run folder it writes.

A run is a pure function of its RunSpec (problem, algorithm, preset, seed, budget, overrides):
``run(spec)`` trains, tests the deterministic (mean-action) policy every ``eval_every`` samples in a
separate evaluation env, and returns the curve, the final parameters and a summary. folders.py
stores them in a run folder (run.json last, so a folder with a run.json is complete).

Sweeps of many runs are in batch.py (Ray's backend in ray_backend.py), their command line in cli.py (src/sweep.py
runs it).
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NamedTuple, Protocol, TypedDict, cast

import gymnasium as gym
import numpy as np

from algorithms.actor_critic import LinearActorCriticConfig
from algorithms.agents import ALGORITHMS, Learner, frozen_policy
from algorithms.ars import ARSConfig
from algorithms.names import check_choice
from algorithms.presets import PRESETS, preset_values
from algorithms.problems import Problem, RunSeeds, action_box, derive_seeds, get_problem, make_env
from runs import checkpoints
from runs.folders import RunFolderError, RunSummary, policy_order
from runs.paths import REPO_ROOT
from runs.provenance import blas_core

DEFAULT_OUT = REPO_ROOT / "data" / "results"


class RunPaused(Exception):
    """A run stopped on request (a time box) after writing its checkpoint; rerunning resumes it."""

    def __init__(self, samples: int) -> None:
        super().__init__(f"paused at sample {samples}")
        self.samples = samples


@dataclass(frozen=True)
class RunSpec:
    """Everything that determines one run's results."""

    problem: str
    """Short problem name (problems.PROBLEMS)."""
    algo: str
    """Algorithm name (ALGORITHMS)."""
    preset: str = "paper"
    """Hyper-parameter preset (presets.PRESETS)."""
    seed: int = 0
    """Run seed; the env and agent seeds are derived from it (problems.derive_seeds)."""
    steps: int = 100_000
    """Training samples."""
    eval_every: int = 10_000
    """Test the deterministic policy every this many samples (and at 0 and at the end)."""
    eval_episodes: int = 5
    """Full test episodes per test."""
    best_retest_episodes: int = 100
    """At the end, fresh test episodes of the best-so-far policy in an env of its own seed stream
    (choosing the best test selects on its noise; a re-test does not); 0 = none."""
    profile: str = "custom"
    """Label of the budget (profiles.PROFILES name, or ``custom``)."""
    overrides: dict[str, Any] = field(default_factory=dict)
    """Hyper-parameters set on the command line on top of the preset."""

    def __post_init__(self) -> None:
        get_problem(self.problem)
        check_choice("algorithm", self.algo, list(ALGORITHMS))
        check_choice("preset", self.preset, list(PRESETS))
        for name in ("steps", "eval_every", "eval_episodes"):
            if not getattr(self, name) >= 1:
                raise ValueError(f"{name} must be a positive integer, got {getattr(self, name)}")
        if self.best_retest_episodes < 0:
            raise ValueError(f"best_retest_episodes must be >= 0, got {self.best_retest_episodes}")
        if self.seed < 0:
            raise ValueError(f"seed must be a non-negative integer, got {self.seed}")


def resolve_config(spec: RunSpec) -> LinearActorCriticConfig | ARSConfig:
    """The algorithm's typed config: the preset's values for the problem's family, then overrides."""
    config_cls, _ = ALGORITHMS[spec.algo]
    values = preset_values(spec.preset, spec.problem, spec.algo)
    valid = {f.name for f in dataclasses.fields(config_cls)}
    unknown = sorted(set(spec.overrides) - valid)
    if unknown:
        raise ValueError(f"{', '.join(unknown)} is not a hyper-parameter of {spec.algo}; "
                         f"valid: {', '.join(sorted(valid))}")
    values.update(spec.overrides)
    return cast("LinearActorCriticConfig | ARSConfig", config_cls(**values))   # ALGORITHMS types its classes as type


class ConfigRecord(TypedDict):
    """What identifies a run (config_record): its spec, its resolved config, its env and their hash."""

    spec: dict[str, Any]
    config: dict[str, Any]
    env_id: str
    config_hash: str
    """The first 16 hex digits of the SHA-256 of the other three as sorted JSON."""


def config_record(spec: RunSpec) -> ConfigRecord:
    """The JSON-ready resolved configuration of a run, and its hash (identifies the run)."""
    spec_json, config_json = dataclasses.asdict(spec), dataclasses.asdict(resolve_config(spec))
    env_id = get_problem(spec.problem).env_id
    identity = {"spec": spec_json, "config": config_json, "env_id": env_id}
    digest = hashlib.sha256(json.dumps(identity, sort_keys=True).encode()).hexdigest()[:16]
    return ConfigRecord(spec=spec_json, config=config_json, env_id=env_id, config_hash=digest)


# ----------------------------------------------------------------------------- one run
class Episode(NamedTuple):
    """One whole test episode: its raw per-step rewards and their sum."""

    rewards: list[float]
    total: float
    """The return, summed step by step from 0.0 (the order every test of this project sums in)."""


def play_episode(env: gym.Env[np.ndarray, np.ndarray], act: Callable[[np.ndarray], np.ndarray], seed: int | None,
                 after_step: Callable[[int], None] | None = None) -> Episode:
    """The one test-episode loop (the runs' tests and re-tests, the re-scoring under the authors' schemes, the
    rendered policies and the SB3 peer check all play through it): reset ``env`` with ``seed`` (None continues its
    stream), then step it with ``act(obs)`` until the episode terminates or is truncated; raw env rewards.
    ``after_step(length)`` is called after the reset (length 0) and after each step (where the renderer draws a
    frame). Training steps its env inside each algorithm's own loop, which learns at every step."""
    obs, _ = env.reset(seed=seed)
    rewards: list[float] = []
    total, done = 0.0, False
    if after_step is not None:
        after_step(0)
    while not done:
        obs, reward, terminated, truncated, _ = env.step(act(obs))
        total += reward                  # type: ignore[operator]  # gymnasium's SupportsFloat; ours are floats
        rewards.append(float(reward))
        done = terminated or truncated
        if after_step is not None:
            after_step(len(rewards))
    return Episode(rewards, float(total))


class DeterministicPolicy(Protocol):
    """What a test plays (evaluate): an agent, a saved policy or the SB3 peer's, by its deterministic action."""

    def deterministic_action(self, obs: np.ndarray) -> np.ndarray: ...


def evaluate(agent: DeterministicPolicy, env: gym.Env[np.ndarray, np.ndarray], episodes: int,
             first_seed: int | None) -> tuple[list[float], list[int]]:
    """Play ``episodes`` full episodes with the deterministic policy (play_episode): their returns and lengths.

    ``first_seed`` seeds the evaluation env's very first reset only; later tests continue its stream.
    """
    returns, lengths = [], []
    for _ in range(episodes):
        episode = play_episode(env, agent.deterministic_action, first_seed)
        first_seed = None
        returns.append(episode.total)
        lengths.append(len(episode.rewards))
    return returns, lengths


@dataclass(frozen=True)
class RunResult:
    """What one run produced."""

    curve: list[CurveRow]
    """One row per test, keys CURVE_COLUMNS."""
    parameters: dict[str, np.ndarray]
    """Final policy (and critic) parameters, and the best-so-far policy's under ``best_*`` keys."""
    summary: RunSummary
    """final_performance, final_performance_best and timings."""


@dataclass
class _Bookkeeping:
    """A run's record besides the agent: what a checkpoint saves with it."""

    curve: list[CurveRow] = field(default_factory=list)
    test_returns: list[float] = field(default_factory=list)
    """Every test episode's return, in order."""
    best_test_returns: list[float] = field(default_factory=list)
    """Per test, the episodes of the best-so-far policy's test (the paper tests "the best policy so far")."""
    best: tuple[float, int, list[float]] = field(default_factory=lambda: (-np.inf, 0, []))
    """(mean, samples, returns) of the best test so far."""
    best_parameters: dict[str, np.ndarray] = field(default_factory=dict)
    train_episodes: int = 0
    train_time: float = 0.0
    eval_time: float = 0.0
    next_checkpoint: int = 0
    resumed_at: list[int] = field(default_factory=list)
    """Samples at which this run was resumed from a checkpoint."""


class CurveRow(TypedDict):
    """One test's row of curve.csv (folders.CURVE_COLUMNS)."""

    samples: int
    train_episodes: int
    train_return_mean: float
    eval_return_mean: float
    eval_return_std: float
    eval_return_min: float
    eval_return_max: float
    eval_length_mean: float
    best_return_mean: float
    best_samples: int
    eval_returns: list[float]
    eval_lengths: list[int]


class Retest(TypedDict):
    """The best-so-far policy re-tested on fresh episodes (retest_best_policy; run.json's summary keys)."""

    best_policy_retest_mean: float | None
    best_policy_retest_std: float | None
    best_policy_retest_episodes: int


def _test(agent: Learner, eval_env: gym.Env, spec: RunSpec, book: _Bookkeeping, first_seed: int | None) -> CurveRow:
    """One deterministic test of the current policy; updates the best-so-far record; returns the curve row."""
    start = time.perf_counter()
    returns, lengths = evaluate(agent, eval_env, spec.eval_episodes, first_seed)
    book.eval_time += time.perf_counter() - start
    mean = float(np.mean(returns))
    if mean > book.best[0]:
        book.best = (mean, agent.samples, returns)
        book.best_parameters = agent.parameters()
    book.test_returns.extend(returns)
    book.best_test_returns.extend(book.best[2])
    finished = agent.finished_episode_returns
    book.train_episodes += len(finished)
    row: CurveRow = {"samples": agent.samples, "train_episodes": book.train_episodes,
                     "train_return_mean": float(np.mean(finished)) if finished else float("nan"),
                     "eval_return_mean": mean, "eval_return_std": float(np.std(returns)),
                     "eval_return_min": float(np.min(returns)), "eval_return_max": float(np.max(returns)),
                     "eval_length_mean": float(np.mean(lengths)), "best_return_mean": book.best[0],
                     "best_samples": book.best[1], "eval_returns": returns, "eval_lengths": lengths}
    finished.clear()
    book.curve.append(row)
    return row


def _env_rng_state(env: gym.Env) -> Mapping[str, Any]:
    return env.unwrapped.np_random.bit_generator.state


def _restored_env(problem: Problem, seed: int, rng_state: Mapping[str, Any]) -> gym.Env:
    """A new env in the state of a checkpointed one between episodes: initialised, then its RNG restored."""
    env = make_env(problem)
    env.reset(seed=seed)
    env.unwrapped.np_random.bit_generator.state = rng_state
    return env


def new_agent(spec: RunSpec, env: gym.Env, seeds: RunSeeds) -> Learner:
    return ALGORITHMS[spec.algo][1](env, resolve_config(spec), np.random.default_rng(seeds.agent), seeds.train_env,
                                    spec.steps)


def training_pace(spec: RunSpec, samples: int = 3_000, warm_up: int = 500) -> float:
    """This machine's training samples per second on ``spec``'s problem and algorithm: ``samples`` samples timed
    after ``warm_up`` (which loads the compiled code); what a projection scales recorded compute times by."""
    problem = get_problem(spec.problem)
    env = make_env(problem)
    try:
        agent = new_agent(spec, env, derive_seeds(spec.seed))
        agent.train(warm_up)
        first, start = agent.samples, time.perf_counter()
        agent.train(warm_up + samples)
        return (agent.samples - first) / max(time.perf_counter() - start, 1e-9)
    finally:
        env.close()


def _save_checkpoint(path: Path, spec: RunSpec, agent: Learner, train_env: gym.Env, eval_env: gym.Env,
                     book: _Bookkeeping, blas_cores: list[str]) -> None:
    """checkpoints.save: the agent and the bookkeeping as data, the envs by their RNG states (between episodes),
    and the BLAS kernel of every segment so far (provenance.blas_core)."""
    header: checkpoints.RunFields = {"config_hash": config_record(spec)["config_hash"],
                                     "train_env_rng": _env_rng_state(train_env),
                                     "eval_env_rng": _env_rng_state(eval_env), "blas_cores": blas_cores}
    checkpoints.save(path, header, {"agent": agent, "book": book})


def load_checkpoint(path: Path, spec: RunSpec, problem: Problem,
                    seeds: RunSeeds) -> tuple[Learner, _Bookkeeping, gym.Env, gym.Env, list[str]]:
    """(agent, book, train_env, eval_env, blas_cores) from a checkpoint of this very run (blas_cores: the BLAS
    kernel of each segment before it, "unrecorded" for checkpoints older than that record); raises
    RunFolderError otherwise.

    The agent is built afresh from the spec and the saved state copied into it (checkpoints.restore)."""
    keep = "not using or overwriting it. Move it away to start the run afresh."
    try:
        header, arrays = checkpoints.load(path)
        if header.get("config_hash") != config_record(spec)["config_hash"]:
            raise RunFolderError(f"{path} belongs to a run with a different config (hash "
                                 f"{header.get('config_hash')}); {keep}")
        train_env = _restored_env(problem, seeds.train_env, header["train_env_rng"])
        eval_env = _restored_env(problem, seeds.eval_env, header["eval_env_rng"])
        agent, book = new_agent(spec, train_env, seeds), _Bookkeeping()
        live = checkpoints.restore(agent, header["objects"]["agent"], arrays, "agent")
        checkpoints.restore(book, header["objects"]["book"], arrays, "book", live)
        blas_cores = [str(core) for core in header.get("blas_cores", ["unrecorded"] * (len(book.resumed_at) + 1))]
    except checkpoints.CheckpointError as err:
        raise RunFolderError(f"{err}; {keep}") from None
    except (KeyError, TypeError, ValueError) as err:
        raise RunFolderError(f"{path} is not a valid checkpoint of this run ({type(err).__name__}: {err}); "
                             f"{keep}") from None
    return agent, book, train_env, eval_env, blas_cores


def _saved_number(tree: float | dict[str, Any]) -> float:
    """A number as checkpoints.capture saved it: plain, or {"scalar": dtype, "value": v} for a numpy scalar."""
    return tree["value"] if isinstance(tree, dict) else tree


def checkpoint_progress(path: Path) -> tuple[int, float] | None:
    """(samples trained, seconds spent training and testing) that a paused run's checkpoint records, over all
    its segments; None if the file cannot be read as a checkpoint. Reads data only, like load_checkpoint."""
    try:
        header, _ = checkpoints.load(path)
        agent, book = header["objects"]["agent"]["fields"], header["objects"]["book"]["fields"]
        return (int(_saved_number(agent["samples"])),
                float(_saved_number(book["train_time"])) + float(_saved_number(book["eval_time"])))
    except (checkpoints.CheckpointError, KeyError, TypeError, ValueError):
        return None


def run(spec: RunSpec, progress: Callable[[int, CurveRow], None] | None = None, checkpoint_path: Path | None = None,
        checkpoint_every: int | None = None, should_pause: Callable[[], bool] | None = None) -> RunResult:
    """Train one run and test it every ``eval_every`` samples (and at 0 and at the end).

    ``progress(samples, row)`` is called after every test. With ``checkpoint_path`` the run resumes
    from that file if it exists (bit-identically: same curve, same parameters) and, with
    ``checkpoint_every``, writes one there at the first episode boundary after every
    ``checkpoint_every`` samples (an episode boundary, because an env mid-episode cannot be saved).
    ``should_pause()`` (with ``checkpoint_path``) is asked before every stretch of ``eval_every``
    samples: once it says True the run checkpoints at its next episode boundary and raises RunPaused.
    """
    pausing = should_pause is not None and checkpoint_path is not None   # if True, should_pause is not None
    if pausing and should_pause():  # type: ignore[misc]  # not started, or nothing new since its checkpoint
        raise RunPaused(0)
    problem = get_problem(spec.problem)
    seeds = derive_seeds(spec.seed)
    if checkpoint_path is not None and checkpoint_path.exists():
        agent, book, train_env, eval_env, blas_cores = load_checkpoint(checkpoint_path, spec, problem, seeds)
        book.resumed_at.append(agent.samples)
        blas_cores.append(blas_core())
    else:
        blas_cores = [blas_core()]
        train_env, eval_env = make_env(problem), make_env(problem)
        agent = new_agent(spec, train_env, seeds)
        book = _Bookkeeping(next_checkpoint=checkpoint_every or 0)
        row = _test(agent, eval_env, spec, book, seeds.eval_env)
        if progress is not None:
            progress(agent.samples, row)
    try:                                                 # the envs are closed however the loop ends
        while agent.samples < spec.steps:
            target = min((agent.samples // spec.eval_every + 1) * spec.eval_every, spec.steps)
            start = time.perf_counter()
            pause = pausing and should_pause()  # type: ignore[misc]  # pausing: not None
            if checkpoint_path is not None and (pause or (checkpoint_every and agent.samples >= book.next_checkpoint)):
                while agent.samples < target and not agent.at_episode_boundary:
                    agent.train(1)
                if agent.samples < target:
                    book.train_time += time.perf_counter() - start
                    book.next_checkpoint = agent.samples + (checkpoint_every or 0)
                    _save_checkpoint(checkpoint_path, spec, agent, train_env, eval_env, book, blas_cores)
                    if pause:
                        raise RunPaused(agent.samples)
                    start = time.perf_counter()
            agent.train(target - agent.samples)
            book.train_time += time.perf_counter() - start
            row = _test(agent, eval_env, spec, book, None)
            if progress is not None:
                progress(agent.samples, row)
    finally:
        train_env.close()
        eval_env.close()
    start = time.perf_counter()
    retest = retest_best_policy(book.best_parameters, problem, seeds.retest_env, spec.best_retest_episodes,
                                agent.config.learner)  # type: ignore[attr-defined]  # Learner omits it, agents have it

    last, last_best = book.test_returns[-100:], book.best_test_returns[-100:]
    summary: RunSummary = {
        "final_performance": float(np.mean(last)), "final_performance_best": float(np.mean(last_best)),
        "final_performance_episodes": len(last), **retest, "train_time_s": book.train_time,
        "eval_time_s": book.eval_time, "retest_time_s": time.perf_counter() - start,
        "samples_per_second": spec.steps / book.train_time if book.train_time > 0 else float("nan"),
        "resumed_at_samples": book.resumed_at, "blas_cores": blas_cores, "seeds": dataclasses.asdict(seeds)}
    parameters = policy_order({**agent.parameters(), **{f"best_{k}": v for k, v in book.best_parameters.items()}})
    return RunResult(curve=book.curve, parameters=parameters, summary=summary)


def retest_best_policy(best_parameters: dict[str, np.ndarray], problem: Problem, seed: int, episodes: int,
                       learner: str) -> Retest:
    """Mean and std of ``episodes`` fresh deterministic episodes of the best-so-far policy (run.json keys)."""
    if episodes == 0:
        return {"best_policy_retest_mean": None, "best_policy_retest_std": None, "best_policy_retest_episodes": 0}
    env = make_env(problem)
    box = action_box(env)
    policy = frozen_policy(best_parameters, box.low, box.high, learner)
    returns, _ = evaluate(policy, env, episodes, seed)
    env.close()
    return {"best_policy_retest_mean": float(np.mean(returns)), "best_policy_retest_std": float(np.std(returns)),
            "best_policy_retest_episodes": episodes}


# ----------------------------------------------------------------------------- the run folder
