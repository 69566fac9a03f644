"""Many runs (Sec. V-C): the plan, a local pool of workers (or a Ray cluster: runs/ray_backend.py), time boxes,
pause and resume. Every run is runs.experiment.run of its spec; its folder is written by runs.folders; the command
line every training script shares is runs/cli.py.

Length: over 400 lines: the driver's side of a run (prepare, record), the worker's (compute) and the pool that
joins them share the time box, the locks and the outcomes, so they stay in one file."""
from __future__ import annotations

import dataclasses
import datetime as dt
import json
import multiprocessing
import os
import sys
import time
import traceback
from collections.abc import Callable, Mapping
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from pathlib import Path
from queue import Empty
from typing import TYPE_CHECKING, Any, TypeAlias

from runs.experiment import (
    RunPaused,
    RunResult,
    RunSpec,
    checkpoint_progress,
    config_record,
    run,
)
from runs.folders import (
    RunFolderError,
    atomic_write_bytes,
    check_run,
    check_writable,
    existing_run_status,
    run_folder,
    write_run,
)
from runs.locks import lock_run_folder, unlock_run_folder
from runs.profiles import projected_core_hours
from runs.provenance import CODE_PATHS, git_state

if TYPE_CHECKING:
    from multiprocessing.context import BaseContext
    from multiprocessing.queues import Queue

BACKENDS = ("local", "ray")
CHECKPOINT = "checkpoint.npz"
ERROR_FILE = "error.txt"
PAUSED = "paused"
"""What a worker returns in place of a result when its run paused at the time box (``--max-hours``)."""
TIME_BOX_MARGIN = 0.05
"""Runs are asked to pause this fraction of ``--max-hours`` (at least a minute) before it ends, so that the
stretch in progress, the way to an episode boundary and the checkpoint fit inside the box."""
RunKey: TypeAlias = tuple[str, str, str, int]
"""A run as its progress reports name it: (problem, algo, preset, seed)."""
Computed: TypeAlias = tuple[RunResult, dt.datetime, float] | tuple[str, int, float] | tuple[None, str, float]
"""What a worker computed (compute): (result, its start, wall seconds), (PAUSED, samples done, 0) or (None, the
traceback, 0)."""


# ----------------------------------------------------------------------------- one run, any backend
@dataclass(frozen=True)
class Outcome:
    """What became of one run of a sweep."""

    spec: RunSpec
    status: str
    """``complete`` (computed now), ``skipped`` (already complete), ``paused`` (time box), ``held`` (another live
    sweep is computing it: left to that one, not done by this one) or ``failed``."""
    final_performance: float = float("nan")
    message: str = ""
    samples: int = 0
    """Samples done when paused."""


_PROGRESS_QUEUE: Queue[tuple[RunKey, int]] | None = None
"""A local pool worker's queue to the driver's progress bar (set by _init_worker when the pool starts it)."""
_DRIVER_PID: int | None = None
"""A local pool worker's driver (its parent when the pool started it); None under Ray, whose raylet is the parent."""


def _init_worker(queue: Queue[tuple[RunKey, int]]) -> None:
    global _PROGRESS_QUEUE, _DRIVER_PID
    _PROGRESS_QUEUE, _DRIVER_PID = queue, os.getppid()


def _orphaned() -> bool:
    """Whether this local pool worker's driver is gone (the worker has been re-parented)."""
    return _DRIVER_PID is not None and os.getppid() != _DRIVER_PID


def compute(spec: RunSpec, checkpoint_path: str, checkpoint_every: int,
            progress_queue: Queue[tuple[RunKey, int]] | None = None, deadline: float | None = None) -> Computed:
    """The worker's part: run (or resume) one spec; returns (result, started, wall), (None, traceback, 0),
    or (PAUSED, samples done, 0) when the run paused at ``deadline`` (seconds since the epoch). A local pool worker
    whose driver has died does not start a run, pauses a running one at its next stretch (the checkpoint written
    at an episode boundary) and exits, whatever the run's end: nothing computes for a driver that cannot write the
    result, nor waits for one."""
    if _orphaned():
        os._exit(0)
    started = dt.datetime.now(dt.UTC)
    t0 = time.perf_counter()
    progress = None
    queue = progress_queue if progress_queue is not None else _PROGRESS_QUEUE
    if queue is not None:
        key = (spec.problem, spec.algo, spec.preset, spec.seed)
        progress = lambda samples, row: queue.put((key, samples))  # noqa: E731
    should_pause = lambda: _orphaned() or (deadline is not None and time.time() >= deadline)  # noqa: E731
    outcome: Computed                                  # (result or PAUSED or None, its detail, seconds)
    try:
        result = run(spec, progress, Path(checkpoint_path), checkpoint_every, should_pause)
    except RunPaused as paused:
        outcome = PAUSED, paused.samples, 0.0
    except Exception:
        outcome = None, traceback.format_exc(), 0.0
    else:
        outcome = result, started, time.perf_counter() - t0
    if _orphaned():
        os._exit(0)
    return outcome


def prepare(spec: RunSpec, out: Path) -> Outcome | None:
    """The driver's check before a run: an Outcome if nothing is to be computed, else None."""
    folder = run_folder(out, spec)
    try:
        status = existing_run_status(folder, config_record(spec)["config_hash"])
    except RunFolderError as err:
        return Outcome(spec, "failed", message=str(err))
    if status == "complete":
        meta = json.loads((folder / "run.json").read_text())
        try:
            check_run(folder, meta)
        except RunFolderError as err:                  # corrupt, not complete: reported, never overwritten
            return Outcome(spec, "failed", message=f"{err}; not overwriting it")
        return Outcome(spec, "skipped", meta.get("final_performance", float("nan")))
    return None


def record(spec: RunSpec, out: Path, computed: Computed, command: list[str],
           code_state: tuple[str, bool | None] | None = None) -> Outcome:
    """The driver's write after a run: the run folder, or error.txt with the traceback; then the folder's lock is
    released. The folder is checked again first: a run another process completed there meanwhile, or a foreign
    one, is never overwritten."""
    folder = run_folder(out, spec)
    try:
        return _record(spec, out, folder, computed, command, code_state)
    except OSError as err:                             # a full disk: this run fails in one line, the sweep goes on
        return Outcome(spec, "failed", message=f"could not write to {folder}: {err.strerror or err}")
    finally:
        unlock_run_folder(folder)


def _record(spec: RunSpec, out: Path, folder: Path, computed: Computed, command: list[str],
            code_state: tuple[str, bool | None] | None) -> Outcome:
    result: Any                                        # one of Computed's three shapes, told apart by result:
    started: Any                                       # mypy does not narrow started (its detail) by result
    result, started, wall = computed
    if result == PAUSED:
        return Outcome(spec, "paused", samples=started, message="paused by the time box; rerun to resume")
    if result is None:
        atomic_write_bytes(folder / ERROR_FILE, started.encode())
        last = started.strip().splitlines()[-1] if started.strip() else "unknown error"
        return Outcome(spec, "failed", message=f"{last} (traceback in {folder / ERROR_FILE})")
    try:
        if existing_run_status(folder, config_record(spec)["config_hash"]) == "complete":
            kept = json.loads((folder / "run.json").read_text()).get("final_performance", float("nan"))
            return Outcome(spec, "skipped", kept, message="completed by another process meanwhile; its files kept")
    except RunFolderError as err:
        return Outcome(spec, "failed", message=f"not written: {err}")
    write_run(folder, config_record(spec), result, started, wall, command, code_state)
    for stale in (CHECKPOINT, ERROR_FILE):
        (folder / stale).unlink(missing_ok=True)
    return Outcome(spec, "complete", result.summary["final_performance"])


# ----------------------------------------------------------------------------- backends
ONE_THREAD = {"OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
"""One BLAS thread per worker: a run's matrices are small, and one run per core is the parallelism."""


POOL_RESTARTS = 2
"""How many times a local sweep runs a run alone again after its worker died (kill -9, the OOM killer) before it
fails the run; a pool whose worker died is started again for the runs still to do."""


@dataclass(frozen=True)
class Sweep:
    """What every run of one sweep shares, set once by run_sweep and handed to its backend."""

    out: Path
    """The root of the run folders."""
    workers: int
    """Runs at a time."""
    checkpoint_every: int
    """Samples between a running run's checkpoints (0: only at a pause)."""
    command: list[str]
    """The command line, recorded in each run.json."""
    code_state: tuple[str, bool | None]
    """(commit, whether src/ or environment.txt differed: provenance.CODE_PATHS) of the code the sweep runs, in each
    run.json."""
    deadline: float | None
    """time.time() at which running runs pause (the time box, less its margin); None: no time box."""
    address: str | None = None
    """A Ray cluster's head (the ray backend; None: a local Ray instance)."""
    on_done: Callable[[Outcome], None] = lambda outcome: None
    """Called with each run's Outcome as it is recorded."""
    on_progress: Callable[[RunKey, int], None] = lambda key, samples: None
    """Called with (problem, algo, preset, seed) and the samples a run has done, as its progress reports arrive."""

    def record(self, spec: RunSpec, computed: Computed) -> None:
        """Record what a worker computed for ``spec`` (record) and pass the Outcome to on_done."""
        self.on_done(record(spec, self.out, computed, self.command, self.code_state))


def _run_local(due: list[RunSpec], sweep: Sweep) -> None:
    """The due runs on a local pool of ``workers`` processes. A worker that dies (the pool breaks) costs no run: the
    pool is started again, the runs that were running rerun alone first (each resumes from its checkpoint; so
    the one that kills its worker is known), each at most POOL_RESTARTS more times, then failed; the others are
    resubmitted."""
    for name, value in ONE_THREAD.items():       # read by the spawned workers when they import numpy
        os.environ.setdefault(name, value)
    context = multiprocessing.get_context("spawn")
    queue = context.Queue()                      # inherited by each worker (no manager process to outlive us)

    def pool_round(specs: list[RunSpec], size: int) -> tuple[list[RunSpec], list[RunSpec]]:
        return _run_pool(specs, size, context, queue, sweep)

    try:
        todo, breaks = list(due), 0
        while todo:
            started, waiting = pool_round(todo, sweep.workers)
            if not started and not waiting:
                break
            breaks += 1
            if breaks > POOL_RESTARTS:           # runs that die before they are seen running: every one alone
                started, waiting = started + waiting, []
            print(f"a worker died (killed: kill -9, or out of memory): the pool is started again, resubmitting the "
                  f"{len(started) + len(waiting)} unfinished runs ({len(started)} that were running, alone first; "
                  "each resumes from its checkpoint)", file=sys.stderr, flush=True)
            for spec in started:
                for death in range(2, POOL_RESTARTS + 2):
                    if not any(pool_round([spec], 1)):
                        break
                    print(f"a worker died again running {run_folder(sweep.out, spec)} alone ({death} times)",
                          file=sys.stderr, flush=True)
                else:
                    sweep.record(spec, (None, f"its worker died {POOL_RESTARTS + 1} times (killed: kill -9, or out "
                                              "of memory); not resubmitted again", 0.0))
            todo = waiting
    finally:
        _drain(queue, sweep.on_progress)
        queue.close()


def _run_pool(specs: list[RunSpec], size: int, context: BaseContext, queue: Queue[tuple[RunKey, int]],
              sweep: Sweep) -> tuple[list[RunSpec], list[RunSpec]]:
    """One pool of ``size`` workers for ``specs``, each finished run passed to on_done; the runs a broken pool (a
    worker died) left unfinished: (those seen running, those not started)."""
    pool = ProcessPoolExecutor(max_workers=size, mp_context=context, initializer=_init_worker, initargs=(queue,))
    started, broken = set(), []
    try:
        futures = {pool.submit(compute, spec, str(run_folder(sweep.out, spec) / CHECKPOINT), sweep.checkpoint_every,
                               None, sweep.deadline): spec for spec in specs}
        pending = set(futures)
        while pending:
            started |= {future for future in pending if future.running()}
            done, pending = wait(pending, timeout=0.5, return_when=FIRST_COMPLETED)
            _drain(queue, sweep.on_progress)
            for future in done:
                spec = futures[future]
                try:
                    computed = future.result()
                except BrokenProcessPool:
                    broken.append(future)
                    continue
                except Exception:
                    computed = (None, traceback.format_exc(), 0.0)
                sweep.record(spec, computed)
    except KeyboardInterrupt:
        workers_alive = list((pool._processes or {}).values())
        pool.shutdown(wait=False, cancel_futures=True)
        for process in workers_alive:
            process.terminate()
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
    return ([futures[f] for f in broken if f in started], [futures[f] for f in broken if f not in started])


def _drain(queue: Queue[tuple[RunKey, int]], on_progress: Callable[[RunKey, int], None]) -> None:
    """Pass every progress report waiting in the workers' queue to ``on_progress``."""
    while True:
        try:
            on_progress(*queue.get_nowait())
        except Empty:
            return


@dataclass(frozen=True)
class SweepOptions:
    """How run_sweep runs its specs: the caller's choices (Sweep adds what the sweep derives from them)."""

    workers: int = 1
    """Runs at a time."""
    backend: str = "local"
    """"local" (a process pool) or "ray" (runs.ray_backend)."""
    checkpoint_every: int = 0
    """Samples between a running run's checkpoints (0: only at a pause)."""
    address: str | None = None
    """A Ray cluster's head (the ray backend; None: a local Ray instance)."""
    command: tuple[str, ...] = ()
    """The command line, recorded in each run.json."""
    show_progress: bool = True
    """A progress bar and a line per finished run on stderr."""
    max_hours: float | None = None
    """The time box: shortly before it ends (TIME_BOX_MARGIN) running runs checkpoint at their next episode
    boundary and stop, runs not started yet do not start, and all of them come back ``paused``; the same sweep run
    again resumes them. None: no time box."""


DEFAULT_OPTIONS = SweepOptions()
"""One worker, local, no checkpoints but at a pause, a progress bar, no time box."""


def run_sweep(specs: list[RunSpec], out: Path, options: SweepOptions = DEFAULT_OPTIONS) -> list[Outcome]:
    """Run every spec (skipping complete ones) under ``options`` and return their outcomes, in the order of
    ``specs``."""
    deadline = None
    if options.max_hours is not None:
        box = options.max_hours * 3600.0
        deadline = time.time() + box - max(60.0, TIME_BOX_MARGIN * box)
    check_writable(Path(out))
    code_state = git_state(CODE_PATHS)                 # the code this sweep runs, recorded in every run.json
    outcomes: dict[Path, Outcome] = {}                 # keyed by run folder
    due: list[RunSpec] = []
    try:
        for spec in specs:
            early = prepare(spec, out)
            if early is None:
                taken, note = lock_run_folder(run_folder(out, spec))
                if note:
                    print(note, file=sys.stderr)
                if taken:
                    due.append(spec)
                else:
                    outcomes[run_folder(out, spec)] = Outcome(spec, "held", message=note or "")
            else:
                outcomes[run_folder(out, spec)] = early
        sweep = Sweep(out, options.workers, options.checkpoint_every, list(options.command), code_state, deadline,
                      options.address)
        return _run_due(specs, due, outcomes, sweep, options.backend, options.show_progress)
    finally:
        for spec in due:                               # runs that never came back (Ctrl-C, a crash): let them go
            unlock_run_folder(run_folder(out, spec))


def _run_due(specs: list[RunSpec], due: list[RunSpec], outcomes: dict[Path, Outcome], sweep: Sweep, backend: str,
             show_progress: bool) -> list[Outcome]:
    """run_sweep's part once the due runs are locked: the progress bar, the backend, the outcomes in order."""
    out = sweep.out
    from tqdm import tqdm
    total = sum(s.steps for s in due)
    bar = tqdm(total=total, unit="sample", unit_scale=True, file=sys.stderr, disable=not show_progress or None,
               desc=f"{len(due)} runs ({len(specs) - len(due)} done or unusable)")
    seen: dict[RunKey, int] = {}

    def on_progress(key: RunKey, samples: int) -> None:
        bar.update(samples - seen.get(key, 0))
        seen[key] = samples

    def on_done(outcome: Outcome) -> None:
        outcomes[run_folder(out, outcome.spec)] = outcome
        finished = len(outcomes) - (len(specs) - len(due))
        if outcome.status == "failed":
            bar.write(f"[{finished}/{len(due)}] FAILED {run_folder(out, outcome.spec)}: {outcome.message}",
                      file=sys.stderr)
        elif outcome.status == "paused" and show_progress:
            where = (f"paused at {outcome.samples:,} samples (checkpoint written)" if outcome.samples
                     else "not started: the time box ended first")
            bar.write(f"[{finished}/{len(due)}] {run_folder(out, outcome.spec)}: {where}", file=sys.stderr)
        elif show_progress:
            bar.write(f"[{finished}/{len(due)}] {run_folder(out, outcome.spec)}: final performance "
                      f"{outcome.final_performance:.2f}", file=sys.stderr)

    sweep = dataclasses.replace(sweep, on_done=on_done, on_progress=on_progress)
    try:
        if due and backend == "local":
            _run_local(due, sweep)
        elif due:
            from runs.ray_backend import run_ray
            run_ray(due, sweep)
    finally:
        bar.close()
    return [outcomes[run_folder(out, s)] for s in specs]


# ----------------------------------------------------------------------------- what a sweep has left


def print_plan(label: str, specs: list[RunSpec], out: Path, workers: int, list_runs: bool,
               rates: Mapping[str, Mapping[str, float]] | None = None,
               rates_source: str = "the rates in profiles.TRAINING_SAMPLES_PER_SECOND") -> None:
    """How many runs are complete already and the rest's projected core-hours (remaining_core_hours at
    ``rates``, which come from ``rates_source``) and, with ``list_runs``, every run's folder: what --dry-run
    prints."""
    left = [spec for spec in specs if not (run_folder(out, spec) / "run.json").exists()]
    hours = remaining_core_hours(left, out, rates)
    print(f"{label}: {len(specs)} runs x {specs[0].steps:,} samples, {len(specs) - len(left)} complete; the "
          f"{len(left)} left projected at {hours:,.1f} core-hours ({hours / workers:,.1f} h on {workers} "
          f"worker{'' if workers == 1 else 's'}), from {rates_source}")
    for spec in specs if list_runs else ():
        print(f"  {run_folder(out, spec)}")


def samples_done(out: Path, spec: RunSpec) -> int:
    """Samples an unfinished run has trained, as its checkpoint records (0 without a readable one)."""
    progress = checkpoint_progress(run_folder(out, spec) / CHECKPOINT)
    return 0 if progress is None else min(progress[0], spec.steps)


def remaining_core_hours(specs: list[RunSpec], out: Path,
                         rates: Mapping[str, Mapping[str, float]] | None = None) -> float:
    """Core-hours unfinished runs still need at ``rates`` (as in profiles.projected_core_hours), less what
    their checkpoints in ``out`` have done."""
    return sum(projected_core_hours([spec], rates) * (1.0 - samples_done(out, spec) / spec.steps) for spec in specs)


def resumable_line(outcomes: list[Outcome], out: Path,
                   rates: Mapping[str, Mapping[str, float]] | None = None) -> str | None:
    """"resumable: N runs left, about X core-hours" (remaining_core_hours) for the paused runs of a time-boxed
    sweep, or None."""
    paused = [o.spec for o in outcomes if o.status == "paused"]
    if not paused:
        return None
    return (f"resumable: {len(paused)} runs left, about {remaining_core_hours(paused, out, rates):,.1f} core-hours "
            "(run the same command again)")
