"""Rerun committed runs and check them against the shipped files byte for byte (Sec. V-C: a run is a pure
function of its spec).

Each run is rerun from its run.json's spec into a temporary folder (src/sweep.py, so exactly as the shipped run was
made) and compared with the shipped run: curve.csv and policy.npz to the byte, and run.json's results (final
performance, best policy's, re-test, tests). One line per run: ``identical``, or ``differs`` naming the file and
the first differing row (curve.csv) or array (policy.npz). Exit 1 on any difference. A shipped run that the loaders
refuse (folders.check_run: a digest, curve.csv against run.json, its seal) is refused before anything is rerun, in
one line naming the file: it is never called identical nor recorded.

A run's bits depend on the OpenBLAS kernel numpy's BLAS ran on (ARS's update goes through it: paper/errata.md
E21), which run.json records per segment (``blas_cores``). A run made on one kernel throughout is rerun on that
kernel (a child process with OPENBLAS_CORETYPE set) when this machine's default is another and its OpenBLAS has
it; a run whose segments ran on different kernels, or whose kernel is unrecorded, is rerun on the default, and a
difference then says so. A run whose bits depend on the kernel and whose kernel is unrecorded (made before kernels were
recorded) that differs on the default is rerun on each kernel known to have made shipped runs (SHIPPED_KERNELS) that
this OpenBLAS runs; its line names the one that matched, or says that none did.

``--record`` appends one row per rerun that ran to the end to the ledger of reruns (``--ledger``; by default
verifications.csv beside the run folders, data/results/verifications.csv; analysis/verifications.py): the run, the
digest of the curve.csv compared, the machine that made it and this one, the code's commit, the time and the
result. The pages count the runs rerun identically on another machine from it.

    python src/verify.py                                            # a default sample: a few minutes on 2 cores
    python src/verify.py data/results/medium/lunar_lander/pdrac-paper/seed0
    python src/verify.py --cell claims/inverted_pendulum/pdrac-authors   # every seed of a cell (5M runs: slow)
    python src/verify.py --record data/results/claims/lunar_lander/rac-paper/seed3   # and add it to the ledger
"""
from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from algorithms.names import ALGORITHM_IDS
from analysis import verifications
from analysis.runs_table import DATA
from runs.batch import SweepOptions, run_sweep
from runs.cli import nonempty, nonempty_path
from runs.experiment import RunSpec, training_pace
from runs.folders import RunFolderError, check_run, compute_seconds, read_policy, run_folder
from runs.provenance import CODE_PATHS, blas_core, cpu_description, git_state

RESULT_KEYS = ("final_performance", "final_performance_best", "final_performance_episodes", "n_tests",
               "best_policy_retest_mean", "best_policy_retest_std", "best_policy_retest_episodes")
"""run.json's results a rerun must reproduce exactly (the rest is provenance: times, host, commit)."""
DEFAULT_SAMPLE = tuple(f"medium/inverted_pendulum/{algo}-paper/seed0" for algo in ALGORITHM_IDS) + (
    "quick/mountain_car/pdrac-paper/seed0",)
"""The default sample below data/results: one medium run per algorithm and a quick one."""


def shipped_meta(folder: Path) -> dict:
    """A shipped run's run.json, as data."""
    return json.loads((folder / "run.json").read_text())


def spec_of(folder: Path) -> RunSpec:
    """The spec a shipped run records in its run.json (RunFolderError naming the file if it has none)."""
    try:
        return RunSpec(**shipped_meta(folder)["spec"])
    except (OSError, ValueError, KeyError, TypeError) as err:
        raise RunFolderError(f"{folder / 'run.json'}: no readable spec ({type(err).__name__}: {err})") from None


def first_difference(shipped: Path, rerun: Path) -> str | None:
    """None if the two run folders agree, else what differs first: a file and its row or array, or a result."""
    for name in ("curve.csv", "policy.npz"):
        a, b = (shipped / name).read_bytes(), (rerun / name).read_bytes()
        if a == b:
            continue
        if name == "curve.csv":
            rows_a, rows_b = a.decode().splitlines(), b.decode().splitlines()
            # the two may differ in length: past the shorter one, the first differing row is its end
            row = next((i for i, (x, y) in enumerate(zip(rows_a, rows_b, strict=False)) if x != y),
                       min(len(rows_a), len(rows_b)))
            return f"curve.csv differs first at row {row} (of {len(rows_a)} shipped, {len(rows_b)} rerun)"
        try:
            pa, pb = read_policy(shipped / name), read_policy(rerun / name)
        except RunFolderError as err:
            return f"policy.npz differs: {err}"
        if list(pa) != list(pb):
            return f"policy.npz differs in its keys or their order ({', '.join(pa)} vs {', '.join(pb)})"
        key = next((k for k in pa if pa[k].dtype != pb[k].dtype or not np.array_equal(pa[k], pb[k])), None)
        return f"policy.npz differs first in {key}" if key else "policy.npz differs in its bytes (arrays equal)"
    meta_a, meta_b = shipped_meta(shipped), shipped_meta(rerun)
    key = next((k for k in RESULT_KEYS if meta_a.get(k) != meta_b.get(k)), None)
    return None if key is None else f"run.json's {key} differs ({meta_a.get(key)} shipped, {meta_b.get(key)} rerun)"


Outcome = tuple[Path, str | None, bool]
"""(shipped folder, its first difference or None, whether the rerun ran to the end and was compared: a rerun that
failed carries what went wrong as its difference, and is never recorded in the ledger)."""


def verify(folders: list[Path], workers: int, show_progress: bool = True) -> list[Outcome]:
    """An Outcome for every folder, rerun into a temporary folder."""
    specs = [spec_of(folder) for folder in folders]
    with tempfile.TemporaryDirectory(prefix="pdrac-verify-") as tmp:
        unique = list({run_folder(Path(tmp), spec): spec for spec in specs}.values())   # one rerun per spec
        done = dict(zip((run_folder(Path(tmp), spec) for spec in unique),
                        run_sweep(unique, Path(tmp), SweepOptions(workers, command=("verify.py",),
                                                             show_progress=show_progress)),
                        strict=True))
        results: list[tuple[Path, str | None, bool]] = []
        for folder, spec in zip(folders, specs, strict=True):
            outcome = done[run_folder(Path(tmp), spec)]
            if outcome.status != "complete":
                results.append((folder, f"the rerun {outcome.status}: {outcome.message}", False))
            else:
                results.append((folder, first_difference(folder, run_folder(Path(tmp), spec)), True))
    return results


UNKNOWN_KERNELS = ("unrecorded", "unknown")
"""What run.json's blas_cores holds for a segment whose kernel was not, or could not be, recorded."""


def recorded_cores(folder: Path) -> list[str]:
    """The BLAS kernel of each segment of a shipped run (run.json's blas_cores; ["unrecorded"] if it has none)."""
    return [str(core) for core in shipped_meta(folder).get("blas_cores", ["unrecorded"])]


def uses_blas(folder: Path) -> bool:
    """Whether the run's bits can depend on the BLAS kernel (E21): ARS's update, and the numpy reference learner;
    the compiled RAC, PD-RAC and PPO-Linear sum in loop order on any machine."""
    return spec_of(folder).algo == "ars" or shipped_meta(folder).get("config", {}).get("learner") == "reference"


def kernel_note(folder: Path, here: str) -> str:
    """What a difference can owe to the BLAS kernel (E21): the run's kernels against this process's."""
    cores = recorded_cores(folder)
    known = {core.lower() for core in cores if core not in UNKNOWN_KERNELS}
    if len(known) > 1:
        return f" (its segments ran on the BLAS kernels {', '.join(cores)}: one rerun cannot match them; errata E21)"
    if len(known) == 1 and len(set(cores)) > 1:
        return (f" (its segments' BLAS kernels: {', '.join(cores)}; the earlier ones are not recorded and may have "
                "been others; errata E21)")
    if not known:
        cpu = shipped_meta(folder).get("cpu", "unrecorded")
        return (f" (made on {cpu.split(';')[0]} with an unrecorded BLAS kernel, rerun on {here}; ARS's update depends "
                "on it: try OPENBLAS_CORETYPE=Haswell or SkylakeX; errata E21)")
    return ""


def kernel_available(core: str) -> bool:
    """Whether this machine's OpenBLAS runs ``core`` when asked (OPENBLAS_CORETYPE), checked in a child process that
    also multiplies once (OpenBLAS names a kernel whose instructions the CPU lacks, then dies at its first product)."""
    script = ("import sys; sys.path.insert(0, sys.argv[1]); import numpy as np; from runs import provenance; "
              "a = np.ones((64, 64)); a @ a; print(provenance.blas_core())")
    done = subprocess.run([sys.executable, "-c", script, str(Path(__file__).resolve().parent)], capture_output=True,
                          text=True, env={**os.environ, "OPENBLAS_CORETYPE": core})
    return done.returncode == 0 and done.stdout.strip().lower() == core.lower()


def by_kernel(folders: list[Path], here: str) -> tuple[list[Path], dict[str, list[Path]]]:
    """(runs to rerun in this process, {kernel: runs to rerun on that kernel}): a run whose bits can depend on the
    kernel (uses_blas), made on one recorded kernel other than this process's, goes to that kernel (names
    compared without case)."""
    local: list = []
    pinned: dict = {}
    for folder in folders:
        cores = {core.lower(): core for core in recorded_cores(folder)}
        core = next(iter(cores.values())) if len(cores) == 1 else None
        if not uses_blas(folder) or core is None or core in UNKNOWN_KERNELS or core.lower() == here.lower():
            local.append(folder)
        else:
            pinned.setdefault(core, []).append(folder)
    return local, pinned


def pace_ratio(folder: Path) -> float:
    """This machine's training pace on a shipped run's spec (experiment.training_pace, a few seconds) over the pace
    its run.json records (samples_per_second where it was made); 1 when the record has none."""
    recorded = shipped_meta(folder).get("samples_per_second")
    if not recorded or not recorded > 0:
        return 1.0
    return training_pace(spec_of(folder)) / float(recorded)


def verify_on_kernel(core: str, group: list[Path], args: argparse.Namespace,
                     here: str) -> tuple[list[Outcome], str, str]:
    """verify() for runs made on the BLAS kernel ``core``: in a child process on that kernel (OPENBLAS_CORETYPE,
    its answer returned as JSON), or, when this machine's OpenBLAS lacks it, here on the default kernel; with the
    note a difference then carries and the kernel the reruns used."""
    runs = f"{len(group)} run{'s' * (len(group) != 1)}"
    if not kernel_available(core):
        print(f"{runs} made on the BLAS kernel {core}, which this machine's OpenBLAS does not run: rerun on its "
              f"default, {here} (errata E21)", flush=True)
        return (verify(group, args.workers, show_progress=not args.quiet),
                f" (made on the BLAS kernel {core}, rerun on {here}; errata E21)", here)
    print(f"rerunning {runs} made on the BLAS kernel {core} on that kernel (OPENBLAS_CORETYPE={core}; this "
          f"machine's default: {here})", flush=True)
    return rerun_on_kernel(core, group, args), "", core


def rerun_on_kernel(core: str, group: list[Path], args: argparse.Namespace) -> list[Outcome]:
    """verify() in a child process on the BLAS kernel ``core`` (OPENBLAS_CORETYPE; its answer returned as JSON)."""
    with tempfile.TemporaryDirectory(prefix="pdrac-verify-kernel-") as tmp:
        answer = Path(tmp) / "results.json"
        with subprocess.Popen([sys.executable, __file__, "--data", str(args.data), "--workers", str(args.workers),
                               "--results-json", str(answer), *(["--quiet"] if args.quiet else []),
                               *map(str, group)], env={**os.environ, "OPENBLAS_CORETYPE": core}) as child:
            try:
                child.wait()
            except KeyboardInterrupt:           # the child cleans up its own reruns on SIGTERM, then we stop
                child.terminate()
                child.wait()
                raise
        if child.returncode != 0 or not answer.exists():
            return [(f, f"the rerun on the BLAS kernel {core} failed (exit {child.returncode})", False) for f in group]
        return [(Path(f), d, c) for f, d, c in json.loads(answer.read_text())]


SHIPPED_KERNELS = ("Haswell", "SkylakeX")
"""The OpenBLAS kernels known to have made shipped runs (run.json's blas_cores; tests/test_verify.py holds the list
to the runs table): what a run of an unrecorded kernel is tried on when it differs on this machine's default."""


def retry_unrecorded(results: list[Outcome], args: argparse.Namespace, kernels: dict[Path, str],
                     notes: dict[Path, str]) -> dict[Path, str]:
    """Rerun each run whose bits can depend on the BLAS kernel (uses_blas), whose kernel is unrecorded and that
    differs on this process's kernel on each SHIPPED_KERNELS kernel this OpenBLAS runs, until one is identical:
    ``results``, ``kernels`` and ``notes`` updated in place; {folder: the note an identical line carries}."""
    found = {}
    for index, (folder, difference, compared) in enumerate(results):
        if difference is None or not compared or not uses_blas(folder) or \
                any(core not in UNKNOWN_KERNELS for core in recorded_cores(folder)):
            continue
        tried = [kernels[folder]]
        for core in SHIPPED_KERNELS:
            if core.lower() in {t.lower() for t in tried} or not kernel_available(core):
                continue
            tried.append(core)
            print(f"{folder}: its BLAS kernel is unrecorded and it differs on {', '.join(tried[:-1])}: rerunning it "
                  f"on {core} (OPENBLAS_CORETYPE={core})", flush=True)
            (outcome,) = rerun_on_kernel(core, [folder], args)
            if not outcome[2]:
                tried[-1] = f"{core} (the rerun failed)"
            elif outcome[1] is None:
                results[index], kernels[folder] = outcome, core
                found[folder] = (f" (its BLAS kernel unrecorded: identical on {core}, after "
                                 f"{', '.join(tried[:-1])} differed; errata E21)")
                break
        else:
            notes[folder] = (" (its BLAS kernel unrecorded: it differs on every kernel known to have made shipped "
                             f"runs that this machine runs ({', '.join(tried)}); errata E21)")
    return found


def chosen_folders(args: argparse.Namespace) -> list[Path]:
    """The run folders asked for (RUN_FOLDER..., --cell's seeds, or DEFAULT_SAMPLE), each a complete run that passes
    the loaders' checks (folders.check_run: a run they refuse is never rerun, so never called identical)."""
    if args.cell:
        folders = sorted((args.data / args.cell).glob("seed*"), key=lambda f: int(f.name[len("seed"):]))
        folders = [f for f in folders if (f / "run.json").exists()]
        if not folders:
            raise RunFolderError(f"no complete run of cell {args.cell!r} under {args.data}")
    else:
        folders = [Path(f) for f in args.folders] or [args.data / name for name in DEFAULT_SAMPLE]
    for folder in folders:
        if not (folder / "run.json").exists():
            raise RunFolderError(f"{folder} is not a complete run folder (no run.json)")
        spec_of(folder)
        check_run(folder, shipped_meta(folder))
    return folders


def ledger_names(folders: list[Path], root: Path) -> dict[Path, tuple[str, str]]:
    """{folder: (its path below ``root`` (the ledger's folder), its shipped curve.csv's SHA-256)}; RunFolderError
    naming the folder when it is not below ``root`` or its run.json records no digest."""
    names = {}
    for folder in folders:
        try:
            run = folder.resolve().relative_to(root.resolve()).as_posix()
        except ValueError:
            raise RunFolderError(f"{folder} is not below {root}, the ledger's folder: a ledger names runs by their "
                                 "path there") from None
        digest, _ = verifications.shipped_run(folder)
        if digest is None:
            raise RunFolderError(f"{folder / 'run.json'} records no digest of curve.csv to name the rerun by "
                                 "(python src/tabulate_runs.py --upgrade-legacy)")
        names[folder] = (run, digest)
    return names


def ledger_rows(results: list[Outcome], kernels: dict[Path, str], names: dict[Path, tuple[str, str]],
                notes: dict[Path, str]) -> list[verifications.LedgerRow]:
    """One verifications.record per rerun that ran to the end (with its kernel note if it differs): made where
    run.json's ``cpu`` says, rerun here by this commit."""
    commit, dirty = git_state(CODE_PATHS)
    code = f"{commit}-dirty" if dirty else commit
    here = cpu_description()
    return [verifications.record(names[f][0], names[f][1], shipped_meta(f).get("cpu", verifications.UNRECORDED),
                                 here, kernels[f], code, None if d is None else d + notes.get(f, ""))
            for f, d, compared in results if compared]


def _interrupt(signum, frame) -> None:
    raise KeyboardInterrupt


def main(argv: list[str] | None = None) -> int:
    """verify's command line (command_line); Ctrl-C or SIGTERM stops it in one line, exit 130, its reruns'
    temporary folders (checkpoints, locks) removed and nothing recorded."""
    previous = signal.signal(signal.SIGTERM, _interrupt)
    try:
        return command_line(argv)
    except KeyboardInterrupt:
        print("interrupted: no rerun is kept and nothing was recorded; the shipped runs are untouched",
              file=sys.stderr)
        return 130
    finally:
        signal.signal(signal.SIGTERM, previous)


def command_line(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], epilog=__doc__.split("\n\n")[-1],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("folders", nargs="*", help="run folders to verify (default: a sample, see below)")
    parser.add_argument("--cell", type=nonempty,
                        help="every complete seed of this cell, e.g. medium/lunar_lander/pdrac-paper")
    parser.add_argument("--data", type=nonempty_path, default=DATA / "results", help="root of the shipped run folders")
    parser.add_argument("--workers", type=int, default=2, help="parallel reruns (default 2)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.add_argument("--record", action="store_true", help="append each rerun's outcome to the ledger of reruns")
    parser.add_argument("--ledger", type=nonempty_path,
                        help="the ledger --record appends to (default: DATA/verifications.csv); it names runs by "
                             "their path below its own folder")
    parser.add_argument("--results-json", type=Path, help=argparse.SUPPRESS)   # a pinned-kernel child's answer
    args = parser.parse_args(argv)
    if args.workers < 1:
        parser.error(f"--workers must be >= 1, got {args.workers}")
    if args.ledger and not args.record:
        parser.error("--ledger names the ledger --record appends to: give --record too")
    args.ledger = args.ledger or args.data / verifications.VERIFICATIONS_CSV.name
    try:
        folders = chosen_folders(args)
        recorded = sum(compute_seconds(shipped_meta(f)) for f in folders)
        workers = min(args.workers, len(folders))
        plural = "s" * (len(folders) != 1)
        here = blas_core()
        if args.record and not args.results_json:           # before any rerun: a bad ledger or run wastes none
            names = ledger_names(folders, args.ledger.parent)
            verifications.check_appendable(args.ledger)
        if not args.results_json:
            speed = pace_ratio(folders[0])
            print(f"verifying {len(folders)} run{plural}: {recorded:,.0f} core-seconds as recorded where they were "
                  f"made; this machine trains {folders[0].parent.name} at {speed:.2g}x the pace recorded for it, so "
                  f"about {recorded / speed / workers / 60:.1f} min on {workers} worker{'s' * (workers != 1)} (its "
                  f"BLAS kernel: {here})", flush=True)
        local, pinned = (folders, {}) if args.results_json else by_kernel(folders, here)
        results = verify(local, args.workers, show_progress=not args.quiet) if local else []
    except (RunFolderError, ValueError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 1
    if args.results_json:                       # a child on a pinned kernel: its answer as data, for the parent
        args.results_json.write_text(json.dumps([[str(f), d, c] for f, d, c in results]))
        return 0
    notes = {folder: kernel_note(folder, here) for folder, _, _ in results}
    kernels = {folder: here for folder, _, _ in results}
    for core, group in pinned.items():
        rerun, note, used = verify_on_kernel(core, group, args, here)
        results += rerun
        notes.update({folder: note for folder, _, _ in rerun})
        kernels.update({folder: used for folder, _, _ in rerun})
    found = retry_unrecorded(results, args, kernels, notes)
    for folder, difference, _ in results:
        print(f"{folder}: " + (f"identical{found.get(folder, '')}" if difference is None
                               else f"DIFFERS: {difference}{notes.get(folder, '')}"))
    differing = sum(difference is not None for _, difference, _ in results)
    print(f"{len(folders) - differing} of {len(folders)} runs identical to the shipped files")
    if args.record:
        rows = ledger_rows(results, kernels, names, notes)
        try:
            verifications.append(rows, args.ledger)
        except (OSError, ValueError) as err:
            print(f"error: the reruns were not recorded in {args.ledger}: {err}", file=sys.stderr)
            return 1
        failed = len(results) - len(rows)
        print(f"recorded {len(rows)} rerun{'s' * (len(rows) != 1)} in {args.ledger}"
              + (f" (not the {failed} that failed: they compared nothing)" if failed else ""))
    return 1 if differing else 0


if __name__ == "__main__":
    sys.exit(main())
