"""Sec. VI / paper/authors_code.md §1.6-§1.7: what a policy reads under the authors' three evaluation schemes
and under ours, first for a perfect InvertedPendulum policy (simulated), then for every committed policy of Table
II's profiles.

The schemes (re-created from the facts in paper/authors_code.md §1.6):
  * RAC: a test generator on a separate test env, called at step 0 and then at the end of every
    training episode during which the sample count crossed a multiple of 10,000. Each call runs until
    its global step counter is a multiple of 2048 *and* at least 5 episodes finished in the call; it
    then zeroes the running return but does not reset the env, so the next call's first "episode" is
    the tail of one in progress. The logged score is the mean of the last 100 recorded episodes.
  * PPO-Linear: the same generator, called at every PPO iteration (every 2048 training samples).
  * PD-RAC and ARS: only full episodes are recorded (PD-RAC throws the unfinished one away; ARS plays
    exactly 5 episodes from a reset), on the training env.
  * ours (src/runs/experiment.py): full episodes from a reset in a separate env.

Part 1, the perfect policy (``python src/eval_protocol.py``, a second): a perfect policy keeps the pole up
for the whole 1000-step episode, earning +1 a step, so every full test episode returns 1000. A 5M-sample
training run of 1000-step episodes is simulated too, so the test calls fall where they would in the
authors' loop. Writes paper/tables/eval_protocol.md.

Part 2, the committed policies (``--rescore``, tens of minutes on one core, most of it BipedalWalker's): the
final and the best-so-far policy of every run of the profiles given (default: every Table II profile, the 5M
claims runs and the short-budget quick and medium ones) are frozen (policy.FrozenLinearPolicy from
policy.npz) and played under each scheme. For a frozen policy the schemes differ in measurement only, which
is the point: a difference between columns is what the protocol alone does to a score, with nothing learnt
in between. Per policy:
  * ours: the first ``--episodes`` full episodes from a reset of an env seeded with the run's re-test seed
    (problems.derive_seeds(seed).retest_env): the very episodes whose first 100 gave the best policy's
    ``best_policy_retest_mean`` in run.json (experiment.retest_best_policy), which the tests reproduce.
  * full episodes, training-env seed (PD-RAC, ARS): the same measurement, on an env seeded with the run's
    training-env seed (the authors' test env also gets the training env's seed, §1.1). What the authors'
    PD-RAC and ARS tests differ in is the env's stream of start states (and LunarLander's per-step
    dispersion): they test on the training env, whose stream is interleaved with training episodes; for a
    frozen policy those are other draws from the same distribution. PD-RAC's discarded unfinished episode
    does not exist when whole episodes are played, and ARS's update of its state statistics with the test
    states changes the policy (learning), so it is left out. The scheme is thus ours in distribution; its
    column is kept because its difference to ours is the noise floor: how far two equal-size samples of
    full episodes of one policy fall apart by chance.
  * the authors' generator (RAC, PPO-Linear), at RAC's cadence and at PPO-Linear's: the generator run
    through all the calls of a 5M-sample run (1 + 500 at RAC's, 1 + 2441 at PPO-Linear's) and scored as
    Table II is, the mean of the last 100 records after the last call. Its test env plays whole episodes
    back-to-back (a call boundary only zeroes the running return and decides what is recorded) and
    between two calls nothing touches it (training runs on the other env), so for a frozen policy the
    calls can be made one after the other, and the cadences differ only in the phase at which the last
    call ends; the cadence matters otherwise only through the policy changing between calls (learning).
    Playing the thousands of episodes of those calls would take hours; a frozen deterministic policy's
    episodes from successive resets are independent draws, so the generator is fed the episodes of the
    previous scheme (the very same ones, so the difference between the two columns is the measurement
    alone), drawn with replacement from a Generator of fixed seed. With a perfect InvertedPendulum policy
    this gives exactly part 1's last logged values (its table; a test checks it).
The output is paper/tables/eval_protocol_rescored.md: per (problem, algorithm, preset, profile) the mean
over runs of each score and each authors' scheme minus ours, for the final and the best policy, and the
paper's Table II gaps between PD-RAC and each competitor set against what the measurement alone does to that
competitor. It takes minutes, so ./run_all.sh (which runs this script without flags in its tables stage)
never re-scores: the re-scored table is a file of its own, committed, linked from eval_protocol.md, and
rewritten only by ``--rescore``. Every seed is fixed and every number rounded, so the same code and data
give byte-identical files.

    python src/eval_protocol.py                   # part 1: paper/tables/eval_protocol.md
    python src/eval_protocol.py --rescore         # and part 2: paper/tables/eval_protocol_rescored.md

Length: over 400 lines of one purpose, the authors' test schemes: modelled (the generator, the cadences),
scored on a perfect policy, and applied to every committed Table II policy (--rescore), each part on the same
episode records.
"""
from __future__ import annotations

import argparse
import itertools
import json
import sys
from collections import deque
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from algorithms.agents import frozen_policy
from algorithms.names import ALGORITHM_NAMES, PROBLEM_NAMES
from algorithms.problems import action_box, derive_seeds, get_problem, make_env
from analysis.runs_table import (
    PAPER_PROTOCOL,
    Run,
    add_data_arguments,
    group_runs,
    load_runs_reporting,
    no_runs_message,
    publish,
    read_paper_table2,
)
from runs.experiment import Episode, play_episode
from runs.folders import RunFolderError, read_policies
from runs.paths import REPO_ROOT

EPISODE = 1000          # InvertedPendulumBulletEnv-v0's time limit
HORIZON = 2048          # the authors' timesteps_per_actorbatch, the test generator's segment length
MIN_EPISODES = 5
BUFFER = 100            # the authors log the mean of the last 100 recorded test episodes (§1.6)
TRAINING_SAMPLES = 5_000_000

TABLES = REPO_ROOT / "paper" / "tables"
RESCORED_PROFILES = ("quick", "medium", "claims")
RESCORE_EPISODES = 10
RESAMPLE_SEED = 20181203        # fixed: the generator's stream of resampled episodes (with the run seed)
POLICIES = ("final", "best")
CADENCES = ("rac", "ppo_linear")
SCHEMES = ("ours", "full_training_seed", "generator_rac", "generator_ppo_linear")
OWN_SCHEME = {"pdrac": "full_training_seed", "ars": "full_training_seed", "rac": "generator_rac",
              "ppo_linear": "generator_ppo_linear"}
"""The scheme each algorithm's Table II value was measured with (§1.6)."""


# ----------------------------------------------------------------------------- the authors' test generator
def episode_of(rewards: list[float]) -> Episode:
    """An Episode of these rewards, its return their sum in float64, step by step, as the authors' running return
    is (a test of ours sums the env's own reward type: float32 on BipedalWalker; runs/experiment.Episode)."""
    total = 0.0
    for reward in rewards:
        total += reward
    return Episode(rewards, total)


def authors_test_calls(episodes: Iterator[Episode], horizon: int = HORIZON,
                       min_episodes: int = MIN_EPISODES) -> Iterator[list[float]]:
    """The authors' test generator (§1.6) over the whole episodes its test env plays back-to-back.

    Each ``next`` is one test call and returns the episode returns it recorded. The env and the global
    step counter persist across calls; the running return is zeroed at the start of a call (the env is
    not reset), so a call's first record is the tail of the episode the previous call stopped in.
    """
    t, episode, position = 0, next(episodes), 0
    while True:
        returns: list[float] = []
        counted_from = position                           # the running return is zeroed, the env is not reset
        while not (t > 0 and t % horizon == 0 and len(returns) >= min_episodes):
            steps = len(episode.rewards) - position         # play to the episode's end ...
            if len(returns) >= min_episodes:                # ... or to the next multiple of the horizon
                steps = min(steps, horizon - t % horizon)
            t += steps
            position += steps
            if position == len(episode.rewards):            # the episode ends: record it, reset the env
                returns.append(episode.total if counted_from == 0 else float(sum(episode.rewards[counted_from:])))
                episode, position, counted_from = next(episodes), 0, 0
        yield returns


def authors_test_generator(episode_length: int = EPISODE, horizon: int = HORIZON, min_episodes: int = MIN_EPISODES):
    """The authors' test generator with a perfect policy (reward 1 a step, episodes of ``episode_length``)."""
    return authors_test_calls(itertools.repeat(episode_of([1.0] * episode_length)), horizon, min_episodes)


def generator_calls(cadence: str, training_samples: int = TRAINING_SAMPLES) -> int:
    """The generator's calls after the one at step 0 in a run of ``training_samples`` (§1.6): RAC's after
    the training episode crossing each multiple of 10,000 (one per multiple: no episode is 10,000 steps
    long), PPO-Linear's after every iteration of 2048 samples."""
    return training_samples // 10_000 if cadence == "rac" else training_samples // HORIZON


def generator_log(calls: Iterator[list[float]], n_calls: int) -> np.ndarray:
    """The logged score (mean of the last <= 100 recorded returns) after each of ``n_calls`` calls that
    follow the call at step 0 (whose returns enter the buffer but are not logged)."""
    buffer, logged = deque(next(calls), maxlen=BUFFER), []
    for _ in range(n_calls):
        buffer.extend(next(calls))
        logged.append(np.mean(buffer))
    return np.asarray(logged)


def simulate(scheme: str, training_samples: int = TRAINING_SAMPLES) -> np.ndarray:
    """The logged score (mean of the last <= 100 recorded test episodes) after every test call."""
    if scheme in ("rac", "ppo_linear"):
        return generator_log(authors_test_generator(), generator_calls(scheme, training_samples))
    buffer: deque[float] = deque(maxlen=BUFFER)              # pdrac, ars, ours: full episodes only
    logged: list[np.floating] = []
    for _ in range(training_samples // 10_000):
        buffer.extend([float(EPISODE)] * 5)
        logged.append(np.mean(buffer))
    return np.asarray(logged)


def perfect_policy_table(rescored_out: Path) -> str:
    """Part 1: paper/tables/eval_protocol.md, the perfect policy under each scheme, and where part 2 is."""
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
    lines += ["", f"The committed final and best policies of every algorithm, re-scored under each of these "
                  f"schemes: `{_shown(rescored_out)}` (`python src/eval_protocol.py --rescore`, minutes; "
                  "not part of the main job: `./run_all.sh rescore` reruns it)."]
    return "\n".join(lines) + "\n"


def _shown(path: Path) -> str:
    """``path`` relative to the repository root when it is inside it."""
    path = Path(path).resolve()
    return str(path.relative_to(REPO_ROOT)) if path.is_relative_to(REPO_ROOT) else str(path)


# ----------------------------------------------------------------------------- re-scoring committed policies
def play_episodes(policy, env, first_seed: int) -> Iterator[Episode]:
    """Whole deterministic episodes from resets, back-to-back, with their raw per-step rewards.

    As experiment.evaluate: ``first_seed`` seeds the env's first reset only, later resets continue its stream.
    """
    seed: int | None = first_seed
    while True:
        yield episode_of(play_episode(env, policy.deterministic_action, seed).rewards)
        seed = None


def full_episodes(policy, problem, seed: int, episodes: int) -> list[Episode]:
    """``episodes`` whole episodes from resets of a fresh env of ``problem`` first seeded with ``seed``."""
    env = make_env(problem)
    played = list(itertools.islice(play_episodes(policy, env, seed), episodes))
    env.close()
    return played


def resampled(episodes: list[Episode], rng: np.random.Generator) -> Iterator[Episode]:
    """An endless stream of episodes drawn uniformly with replacement from ``episodes``.

    A frozen deterministic policy's episodes from successive resets are independent draws (each from a new
    start state), so this stands in for the thousands of test episodes a 5M-sample run's generator plays.
    """
    while True:
        yield episodes[int(rng.integers(len(episodes)))]


def generator_score(episodes: list[Episode], cadence: str, seed: int) -> float:
    """What the authors' generator logs at the end of a 5M-sample run (the mean of the last 100 records
    after its last call) for a frozen policy whose test episodes are drawn from ``episodes``."""
    calls = authors_test_calls(resampled(episodes, np.random.default_rng((RESAMPLE_SEED, seed))))
    return float(generator_log(calls, generator_calls(cadence))[-1])


def _same(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> bool:
    """Whether two policies' parameters are identical (a best policy that is the final one)."""
    return a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a)


def rescore_policy(parameters: dict[str, np.ndarray], problem, run_seed: int, episodes: int,
                   learner: str = "compiled") -> dict[str, float]:
    """Scheme -> the score of one frozen policy (module docstring, part 2), its actions summed as ``learner``."""
    env = make_env(problem)
    box = action_box(env)
    policy = frozen_policy(parameters, box.low, box.high, learner)
    env.close()
    seeds = derive_seeds(run_seed)
    on_training_seed = full_episodes(policy, problem, seeds.train_env, episodes)
    return {"ours": float(np.mean([e.total for e in full_episodes(policy, problem, seeds.retest_env, episodes)])),
            "full_training_seed": float(np.mean([e.total for e in on_training_seed])),
            **{f"generator_{cadence}": generator_score(on_training_seed, cadence, run_seed) for cadence in CADENCES}}


def rescore_run(run: Run, episodes: int = RESCORE_EPISODES) -> dict[tuple[str, str], float]:
    """(policy, scheme) -> the score of the run's final and of its best-so-far policy under each scheme
    (a best policy identical to the final one is played once: the same policy, seeds and so scores)."""
    problem = get_problem(run.meta["spec"]["problem"])
    seed = run.seed
    learner = run.meta["config"].get("learner", "compiled")      # as retest_best_policy
    parameters = read_policies(run.folder / "policy.npz")
    final = rescore_policy(parameters["final"], problem, seed, episodes, learner)
    best = final if _same(parameters["final"], parameters["best"]) else \
        rescore_policy(parameters["best"], problem, seed, episodes, learner)
    return {**{("final", s): v for s, v in final.items()}, **{("best", s): v for s, v in best.items()}}


def _number(value: float) -> str:
    """One decimal, never "-0.0"."""
    return f"{round(value, 1) + 0.0:.1f}"


def _signed(value: float) -> str:
    """One decimal with its sign, never "-0.0"."""
    return f"{round(value, 1) + 0.0:+.1f}"


def cell_means(groups: dict, scores: dict) -> dict:
    """Per cell key, (policy, scheme) -> the mean over the cell's runs of rescore_run's scores."""
    return {key: {ps: float(np.mean([scores[run.folder][ps] for run in group])) for ps in scores[group[0].folder]}
            for key, group in groups.items()}


def policy_table(policy: str, groups: dict, means: dict, paper: dict) -> list[str]:
    """The markdown table of one policy (final or best): each scheme's mean score and its difference to ours."""
    lines = ["| problem | algorithm | preset | profile | runs | ours | full episodes, training seed | − ours "
             "| generator, RAC's cadence | − ours | generator, PPO's cadence | − ours | paper Table II |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for key, group in groups.items():
        problem, algo, preset, profile, _ = key
        ours, *authors = (means[key][policy, scheme] for scheme in SCHEMES)
        reference = paper.get((algo, problem))
        lines.append(f"| {PROBLEM_NAMES.get(problem, problem)} | {ALGORITHM_NAMES.get(algo, algo)} | {preset} | "
                     f"{profile} | {len(group)} | {_number(ours)} | "
                     + " | ".join(f"{_number(score)} | {_signed(score - ours)}" for score in authors)
                     + f" | {_number(reference[0]) if reference else 'n/a'} |")
    return lines


def verdict(paper_gap: float, gap_standard_error: float, shift: float) -> str:
    """How much of a Table II gap PD-RAC − X the measurement alone accounts for.

    X's Table II value was read by the generator, PD-RAC's on full episodes; read like PD-RAC's, X's would
    be about X − shift, so the gap under one protocol is paper_gap + shift, the measurement's share −shift / gap.
    A gap within two standard errors (from Table II's stds over its 30 runs) is no clear gap to share out.
    """
    if abs(paper_gap) <= 2 * gap_standard_error:
        return "no clear gap in Table II"
    share = -shift / paper_gap
    if share >= 0.5:
        return "mostly measurement"
    if share >= 0.1:
        return "partly measurement"
    if share <= -0.1:
        return "learning; the measurement hides part of it"
    return "learning (measurement negligible)"


VERDICTS = ("mostly measurement", "partly measurement", "learning; the measurement hides part of it",
            "learning (measurement negligible)", "no clear gap in Table II")


@dataclass(frozen=True)
class Gap:
    """One Table II gap PD-RAC − X, X a generator-tested competitor, against what the generator does."""

    problem: str
    algo: str
    paper_gap: float
    nearest: tuple
    """The cell (any algorithm) whose final policies' generator score at X's cadence is nearest X's Table II value."""
    nearest_score: float
    shift: float
    """That cell's generator score at X's cadence minus its full-episode score of the same episodes."""
    largest_shift: float
    """The shift of largest size over all cells of the problem."""
    verdict: str


def table2_gaps(means: dict, paper: dict) -> list[Gap]:
    """Per problem and competitor X in (RAC, PPO-Linear) of Table II: the gap PD-RAC − X against X's shift.

    The measurement depends on a frozen policy's episodes, not on which algorithm learnt it, so the shift is
    taken on the final policies (Table II scores the current policy) of the cell nearest in score to X's
    Table II value: the policies here most like the paper's.
    """
    gaps = []
    for problem in sorted({key[0] for key in means}):
        cells = [key for key in means if key[0] == problem]
        for algo in CADENCES:
            if (algo, problem) not in paper or ("pdrac", problem) not in paper:
                continue
            scheme, (reported, spread) = OWN_SCHEME[algo], paper[algo, problem]
            shifts = {key: means[key]["final", scheme] - means[key]["final", "full_training_seed"] for key in cells}
            nearest = min(cells, key=lambda key: (abs(means[key]["final", scheme] - reported), key))
            gap = paper["pdrac", problem][0] - reported
            standard_error = float(np.hypot(paper["pdrac", problem][1], spread) / np.sqrt(PAPER_PROTOCOL["runs"]))
            gaps.append(Gap(problem, algo, gap, nearest, means[nearest]["final", scheme], shifts[nearest],
                            max(shifts.values(), key=abs), verdict(gap, standard_error, shifts[nearest])))
    return gaps


def _cell_name(key: tuple) -> str:
    """"PPO-Linear paper / medium": a cell's algorithm, preset and profile."""
    _, algo, preset, profile, _ = key
    return f"{ALGORITHM_NAMES.get(algo, algo)} {preset} / {profile}"


def findings(means: dict, gaps: list[Gap]) -> list[str]:
    """The generated paragraphs: the noise floor, where the generator moves scores, and the gaps' verdicts."""
    noise = [abs(m[p, "full_training_seed"] - m[p, "ours"]) for m in means.values() for p in POLICIES]
    cadence = [abs(m[p, "generator_rac"] - m[p, "generator_ppo_linear"]) for m in means.values() for p in POLICIES]
    per_problem = []
    for problem in sorted({key[0] for key in means}):
        shifts = [m["final", f"generator_{c}"] - m["final", "full_training_seed"]
                  for key, m in means.items() if key[0] == problem for c in CADENCES]
        per_problem.append(f"{PROBLEM_NAMES.get(problem, problem)} {_signed(min(shifts))} to {_signed(max(shifts))}")
    lines = [f"**Noise floor.** Full episodes on the training seed and ours are the same measurement of other start "
             f"states: over all cells and both policies their means differ by {_number(float(np.median(noise)))} "
             f"(median), at most {_number(float(np.max(noise)))} (policies whose episodes vary widely), so a "
             "column's difference to ours of that order can be noise. The generator plays the very episodes of the "
             "full-episode column, so its shift from that column (below) carries none of it, only the resampling: "
             f"its two cadences differ by {_number(float(np.median(cadence)))} (median), at most "
             f"{_number(float(np.max(cadence)))} (the phase at which the last call ends, and which draws the last "
             "100 records are).", "",
             "**What the generator does to a frozen final policy** (its score minus the full episodes' score of the "
             "same episodes; range over the cells and both cadences): " + "; ".join(per_problem) + ". A call's "
             "first record is only the tail of an episode, so where a policy's episodes are long (a few per "
             "2048-step segment) the generator pulls its score toward 0: 1000-step episodes of a constant reward "
             f"read {simulate('rac')[-1] / EPISODE:.1%} of their return at RAC's cadence (part 1), whatever its sign "
             "(Swingup's failing policies read higher). Where the reward comes at an episode's end (Mountain Car's "
             "goal, Lunar Lander's landing) the tail keeps it and loses only costs, and where episodes are short "
             "(many whole ones per call) the generator hardly matters.", ""]
    judged: dict[str, list[str]] = {}
    for gap in gaps:
        judged.setdefault(gap.verdict, []).append(
            f"{PROBLEM_NAMES.get(gap.problem, gap.problem)} PD-RAC − {ALGORITHM_NAMES[gap.algo]} "
            f"({_signed(gap.paper_gap)}; shift {_signed(gap.shift)})")
    lines.append("**Table II's gaps.** PD-RAC and ARS were tested on full episodes, RAC and PPO-Linear by the "
                 "generator, so only a gap of PD-RAC (or ARS) to RAC or PPO-Linear can hold measurement; a gap "
                 "between PD-RAC and ARS is learning. By the measurement's share of each gap: "
                 + " ".join(f"*{label}*: {'; '.join(judged[label])}." for label in VERDICTS if label in judged)
                 + " The shifts are measured on this artifact's short-run policies (the cell nearest in score to "
                 "each competitor's Table II value, table below), not on the paper's 5M-sample ones; a Table II "
                 "mean over a mix of solved and failed runs (e.g. RAC's 215 ± 356 on Inverted Pendulum) has the "
                 "mix's shift, which the largest shift on the problem bounds.")
    return lines


def rescored_table(runs: list[Run], scores: dict, episodes: int, paper: dict) -> str:
    """Part 2: paper/tables/eval_protocol_rescored.md from every run's scores (run folder -> rescore_run)."""
    groups = group_runs(runs)
    means = cell_means(groups, scores)
    gaps = table2_gaps(means, paper)
    profiles = ", ".join(sorted({key.profile for key in groups}))
    lines = ["# The committed policies re-scored under every evaluation scheme", "",
             f"Generated by `python src/eval_protocol.py --rescore` (profiles {profiles}, {len(runs)} runs, "
             f"`--episodes {episodes}`): the final and the best-so-far policy of every run, frozen, played under "
             "each scheme of paper/authors_code.md §1.6 (how each is re-created: the docstring of "
             "src/eval_protocol.py). For a frozen policy a difference between schemes is the measurement alone. "
             f"*Ours*: {episodes} full episodes from a reset in an env of the run's re-test seed stream. *Full "
             f"episodes, training seed* (PD-RAC's and ARS's scheme): {episodes} full episodes from a reset in an "
             "env of the run's training-env seed; ours in distribution, so its difference to ours is noise. "
             "*Generator* (RAC's and PPO-Linear's scheme): the authors' test generator (segments of a multiple "
             "of 2048 steps with >= 5 episodes, never reset, partial episodes recorded) run through a 5M-sample "
             "run's calls at RAC's cadence (one every 10,000 samples) or PPO-Linear's (every 2048), on those same "
             "training-seed episodes drawn with replacement; the score is the mean of the last 100 records after "
             "the last call, what Table II reports. Means over the cell's runs; *paper Table II* (5M samples) for "
             "orientation.", ""]
    lines += findings(means, gaps)
    lines += ["", "## Table II's gaps against the measurement", "",
              "Paper gap: PD-RAC − X in Table II. Nearest cell: the cell here (any algorithm: the measurement depends "
              "on a policy's episodes only) whose final policies' generator score at X's cadence is nearest X's "
              "Table II value. Shift: that score minus the same policies' full-episode score of the same episodes. "
              "One protocol: the paper gap + the shift (X read as PD-RAC was). Largest shift: over every cell of the "
              "problem. A gap within two standard errors of Table II's 30 runs is no clear gap.", "",
              "| problem | X | paper gap | nearest cell | its generator score | shift | gap under one protocol "
              "| largest shift | verdict |", "|---|---|---|---|---|---|---|---|---|"]
    for gap in gaps:
        lines.append(f"| {PROBLEM_NAMES.get(gap.problem, gap.problem)} | {ALGORITHM_NAMES[gap.algo]} | "
                     f"{_signed(gap.paper_gap)} | {_cell_name(gap.nearest)} | {_number(gap.nearest_score)} | "
                     f"{_signed(gap.shift)} | {_signed(gap.paper_gap + gap.shift)} | {_signed(gap.largest_shift)} | "
                     f"{gap.verdict} |")
    for policy, title in (("final", "## The final policies (what Table II scores)"),
                          ("best", "## The best-so-far policies")):
        lines += ["", title, ""] + policy_table(policy, groups, means, paper)
    return "\n".join(lines) + "\n"


def rescored_record(runs: list[Run], scores: dict, episodes: int) -> dict:
    """The re-scored table's data (paper/tables/eval_protocol_rescored.json, which the report reads): per cell its
    key, run count and, per policy and scheme, the mean over its runs of rescore_run's scores."""
    groups = group_runs(runs)
    means = cell_means(groups, scores)
    return {"episodes": episodes, "runs": len(runs), "schemes": list(SCHEMES), "policies": list(POLICIES),
            "cells": [{**key._asdict(), "runs": len(group),
                       "means": {policy: {scheme: round(means[key][policy, scheme], 4) for scheme in SCHEMES}
                                 for policy in POLICIES}}
                      for key, group in groups.items()]}


def rescore(runs: list[Run], episodes: int, progress=None) -> dict:
    """Run folder -> rescore_run's scores, for every run; ``progress(i, n, run)`` before each."""
    scores = {}
    for i, run in enumerate(runs):
        if progress is not None:
            progress(i, len(runs), run)
        scores[run.folder] = rescore_run(run, episodes)
    return scores


def main(argv: list[str] | None = None) -> int:
    """The command line: part 1 always, part 2 with --rescore (see the module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], epilog=__doc__.split("\n\n")[-1],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=TABLES / "eval_protocol.md",
                        help="the perfect-policy table (default: %(default)s)")
    parser.add_argument("--rescore", action="store_true",
                        help="also re-score every committed final and best policy (minutes) into --rescored-out")
    parser.add_argument("--rescored-out", type=Path, default=TABLES / "eval_protocol_rescored.md",
                        help="the re-scored table (default: %(default)s) and, beside it, its data (.json)")
    add_data_arguments(parser, profile=False)
    parser.add_argument("--profiles", nargs="+", default=list(RESCORED_PROFILES),
                        help="re-score the Table II runs of these profiles (default: %(default)s)")
    parser.add_argument("--episodes", type=int, default=RESCORE_EPISODES,
                        help="full episodes per policy and scheme, ours and the training seed's; the generator "
                             "resamples the latter (default: %(default)s)")
    args = parser.parse_args(argv)
    if args.episodes < 1:
        parser.error("--episodes must be >= 1")
    if args.rescore:
        runs = [r for r in load_runs_reporting(args.data, skip_bad=args.skip_bad_runs)
                if r.key.profile in args.profiles]
        if not runs:
            print(no_runs_message(args.data, ", ".join(args.profiles)), file=sys.stderr)
            return 1
        runs.sort(key=lambda r: (r.key, r.meta["spec"]["seed"]))
        try:
            scores = rescore(runs, args.episodes, lambda i, n, run: print(f"[{i + 1}/{n}] {_shown(run.folder)}",
                                                                         file=sys.stderr, flush=True))
        except RunFolderError as err:
            print(f"error: {err}", file=sys.stderr)
            return 1
        publish(rescored_table(runs, scores, args.episodes, read_paper_table2()), args.rescored_out)
        args.rescored_out.with_suffix(".json").write_text(
            json.dumps(rescored_record(runs, scores, args.episodes), indent=1, sort_keys=True) + "\n")
    publish(perfect_policy_table(args.rescored_out), args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
