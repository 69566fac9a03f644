"""Sec. V-C sweeps: resume after a kill (bit-identical), Ctrl-C, crash isolation, the Ray backend, profiles."""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from conftest import REPO_ROOT
from runs.batch import SweepOptions, run_sweep
from runs.cli import main, parse_seeds
from runs.experiment import RunSpec
from runs.folders import run_folder

SWEEP = [sys.executable, str(REPO_ROOT / "src" / "sweep.py")]
ENV = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "PYTHONPATH": str(REPO_ROOT / "tests")}


def _files(folder):
    return {name: (folder / name).read_bytes() for name in ("curve.csv",)}


def _policies_equal(a, b):
    pa, pb = np.load(a / "policy.npz"), np.load(b / "policy.npz")
    return pa.files == pb.files and all(np.array_equal(pa[k], pb[k]) for k in pa.files)


def _wait_for(path, process, timeout=120.0):
    start = time.time()
    while not path.exists():
        assert process.poll() is None, "the sweep ended before the file appeared"
        assert time.time() - start < timeout, f"{path} did not appear"
        time.sleep(0.05)


@pytest.mark.slow
def test_a_killed_run_resumes_bit_identically(tmp_path):
    args = ["--problem", "inverted_pendulum", "--algo", "pdrac", "--seed", "0", "--steps", "40000",
            "--eval-every", "2000", "--eval-episodes", "1", "--best-retest-episodes", "3", "--workers", "1",
            "--checkpoint-every", "3000",
            "--quiet"]
    folder = tmp_path / "killed" / "custom" / "inverted_pendulum" / "pdrac-paper" / "seed0"
    process = subprocess.Popen([*SWEEP, *args, "--out", str(tmp_path / "killed")], env=ENV,
                               start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _wait_for(folder / "checkpoint.npz", process)
    os.killpg(process.pid, signal.SIGKILL)                  # the driver and its worker, mid-run
    process.wait()
    assert not (folder / "run.json").exists()
    resumed = subprocess.run([*SWEEP, *args, "--out", str(tmp_path / "killed")], env=ENV, capture_output=True,
                             text=True)
    assert resumed.returncode == 0, resumed.stderr
    assert "took over a stale lock of pid" in resumed.stderr and not (folder / ".lock").exists()
    assert json.loads((folder / "run.json").read_text())["resumed_at_samples"]          # it did resume
    assert not (folder / "checkpoint.npz").exists()
    whole = subprocess.run([*SWEEP, *args, "--out", str(tmp_path / "whole")], env=ENV, capture_output=True,
                           text=True)
    assert whole.returncode == 0, whole.stderr
    uninterrupted = tmp_path / "whole" / "custom" / "inverted_pendulum" / "pdrac-paper" / "seed0"
    assert (folder / "curve.csv").read_bytes() == (uninterrupted / "curve.csv").read_bytes()
    assert (folder / "policy.npz").read_bytes() == (uninterrupted / "policy.npz").read_bytes()


@pytest.mark.slow
def test_a_second_sweep_leaves_the_runs_a_live_one_holds_and_nothing_is_overwritten(tmp_path):
    """Two sweeps into one --out, of different configs sharing run folders (the issue's case): the second finds
    every run folder locked by the first, says so naming its pid, computes nothing and overwrites nothing; the
    first completes all four runs with its own config and leaves no lock behind. The first is held stopped (SIGSTOP
    to its process group: its locks stay live) while the second runs, so no run can finish before the second looks,
    however loaded the machine."""
    base = ["--problem", "inverted_pendulum", "--algo", "pdrac", "--seeds", "0-3", "--steps", "20000",
            "--eval-every", "5000", "--best-retest-episodes", "2", "--checkpoint-every", "5000", "--quiet",
            "--workers", "1", "--out", str(tmp_path)]
    first = subprocess.Popen([*SWEEP, *base, "--eval-episodes", "2"], env=ENV, start_new_session=True,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    folders = [tmp_path / "custom" / "inverted_pendulum" / "pdrac-paper" / f"seed{seed}" for seed in range(4)]
    try:
        _wait_for(folders[3] / ".lock", first)
        os.killpg(first.pid, signal.SIGSTOP)
        try:
            second = subprocess.run([*SWEEP, *base, "--eval-episodes", "3"], env=ENV, capture_output=True, text=True,
                                    timeout=300)
        finally:
            os.killpg(first.pid, signal.SIGCONT)
        assert second.returncode == 0, second.stderr
        assert second.stderr.count(f"is being computed by pid {first.pid}") == 4
        assert "0 of 4 runs complete (0 were already); 4 left to the live sweep computing them" in second.stdout
        _, err = first.communicate(timeout=600)
        assert first.returncode == 0, err
    finally:
        if first.poll() is None:                       # a failed assertion leaves no sweep running behind
            os.killpg(first.pid, signal.SIGKILL)
            first.wait()
    for folder in folders:
        assert json.loads((folder / "run.json").read_text())["spec"]["eval_episodes"] == 2
        assert not (folder / ".lock").exists()


def test_a_run_folder_lock_is_exclusive_and_a_stale_one_is_taken_over(tmp_path):
    """A lock held by a live process is left to it (the message names the lock file); once that process is gone,
    or if its pid now belongs to another process (another start time), or after a reboot (another boot id), the
    lock is taken over; this process's own leftover lock is taken back; no temporary file stays."""
    from runs.locks import LOCK_FILE, _process_start, lock_run_folder, unlock_run_folder

    folder = tmp_path / "run"
    assert lock_run_folder(folder) == (True, None)
    assert lock_run_folder(folder)[0]                          # this process's own: taken back
    unlock_run_folder(folder)
    assert not (folder / LOCK_FILE).exists()
    sleeper = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        holder = {"pid": sleeper.pid, "host": os.uname().nodename, "boot": Path(
            "/proc/sys/kernel/random/boot_id").read_text().strip(), "process_start": _process_start(sleeper.pid),
            "started": "2026-12-20T00:00:00+00:00"}
        (folder / LOCK_FILE).write_text(json.dumps(holder))
        taken, note = lock_run_folder(folder)
        assert not taken and f"being computed by pid {sleeper.pid}" in note and f"remove {folder / LOCK_FILE}" in note
        for stale in ({"process_start": "1"}, {"boot": "another-boot"}):
            (folder / LOCK_FILE).write_text(json.dumps({**holder, **stale}))
            taken, note = lock_run_folder(folder)
            assert taken and f"took over a stale lock of pid {sleeper.pid}" in note
            unlock_run_folder(folder)
    finally:
        sleeper.kill()
        sleeper.wait()
    (folder / LOCK_FILE).write_text(json.dumps(holder))
    taken, note = lock_run_folder(folder)
    assert taken and "took over a stale lock" in note
    assert json.loads((folder / LOCK_FILE).read_text())["pid"] == os.getpid()
    assert sorted(p.name for p in folder.iterdir()) == [LOCK_FILE]


@pytest.mark.slow
def test_ctrl_c_keeps_completed_runs_and_exits_130(tmp_path):
    args = ["--problem", "inverted_pendulum", "--algo", "rac", "--seeds", "0-1", "--steps", "60000",
            "--eval-every", "2000", "--eval-episodes", "1", "--best-retest-episodes", "3", "--workers", "1",
            "--checkpoint-every", "3000",
            "--quiet", "--out", str(tmp_path)]
    first = tmp_path / "custom" / "inverted_pendulum" / "rac-paper" / "seed0"
    second = tmp_path / "custom" / "inverted_pendulum" / "rac-paper" / "seed1"
    # A shell starts background jobs (`nohup ./run_all.sh test &`) with SIGINT ignored, and children inherit
    # that; the sweep must see Ctrl-C as a terminal would deliver it, so its SIGINT is reset to the default.
    process = subprocess.Popen([*SWEEP, *args], env=ENV, start_new_session=True, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True,
                               preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    _wait_for(first / "run.json", process)
    _wait_for(second / "checkpoint.npz", process)
    os.killpg(process.pid, signal.SIGINT)                   # what Ctrl-C in a terminal does
    _, err = process.communicate(timeout=60)
    assert process.returncode == 130
    assert "interrupted" in err
    kept = (first / "run.json").read_bytes()
    assert not (second / "run.json").exists() and (second / "checkpoint.npz").exists()
    again = subprocess.run([*SWEEP, *args], env=ENV, capture_output=True, text=True)
    assert again.returncode == 0, again.stderr
    assert (first / "run.json").read_bytes() == kept        # skipped, untouched
    assert (second / "run.json").exists()


def test_a_crashing_run_is_recorded_and_the_others_complete(tmp_path):
    specs = [RunSpec(problem="crashing_env:CrashingEnv-v0", algo="rac", steps=1000, eval_every=500, eval_episodes=1),
             RunSpec(problem="inverted_pendulum", algo="rac", steps=1000, eval_every=500, eval_episodes=1)]
    outcomes = run_sweep(specs, tmp_path, SweepOptions(workers=2, show_progress=False))
    assert [o.status for o in outcomes] == ["failed", "complete"]
    error = (run_folder(tmp_path, specs[0]) / "error.txt").read_text()
    assert "Traceback" in error and "the env broke down" in error
    assert "the env broke down" in outcomes[0].message
    assert not (run_folder(tmp_path, specs[0]) / "run.json").exists()
    assert (run_folder(tmp_path, specs[1]) / "run.json").exists()


@pytest.mark.parametrize("once", [True, False])
def test_a_worker_killed_is_replaced_and_the_unfinished_runs_resubmitted_a_bounded_number_of_times(
        tmp_path, monkeypatch, capsys, once):
    """Issue 47 item 13: kill -9 of one worker of two once failed both runs (BrokenProcessPool). The pool is started
    again and every unfinished run resubmitted (it resumes from its checkpoint), at most POOL_RESTARTS times: a
    worker killed once costs nothing; a run that kills its worker every time fails, named, and the others complete."""
    from runs import batch

    if once:
        monkeypatch.setenv("DYING_ENV_ONCE", str(tmp_path / "died"))
    specs = [RunSpec(problem="crashing_env:DyingEnv-v0", algo="rac", steps=1000, eval_every=500, eval_episodes=1),
             RunSpec(problem="inverted_pendulum", algo="rac", steps=1000, eval_every=500, eval_episodes=1)]
    outcomes = run_sweep(specs, tmp_path / "out", SweepOptions(workers=2, checkpoint_every=200, show_progress=False))
    err = capsys.readouterr().err
    assert "a worker died" in err and "resubmitting" in err
    assert outcomes[1].status == "complete" and (run_folder(tmp_path / "out", specs[1]) / "run.json").exists()
    if once:
        assert outcomes[0].status == "complete" and err.count("a worker died") == 1
    else:
        assert outcomes[0].status == "failed" and err.count("a worker died") == batch.POOL_RESTARTS + 1
        assert f"its worker died {batch.POOL_RESTARTS + 1} times" in outcomes[0].message


def test_a_run_folder_appears_with_its_first_file_and_may_vanish_while_the_run_waits(tmp_path, monkeypatch):
    """No empty folder for a run not yet started; one removed meanwhile (find -empty -delete) is made again by the
    run's checkpoint or the crash's error.txt, so neither the run nor the sweep fails for it."""
    from runs import batch

    specs = [RunSpec(problem="crashing_env:CrashingEnv-v0", algo="rac", steps=1000, eval_every=500, eval_episodes=1),
             RunSpec(problem="inverted_pendulum", algo="rac", steps=1000, eval_every=500, eval_episodes=1)]
    prepare = batch.prepare

    def prepare_then_clean(spec, out):
        early = prepare(spec, out)
        assert not run_folder(out, spec).exists()
        run_folder(out, spec).mkdir(parents=True)      # as an older sweep left it, then cleaned away
        run_folder(out, spec).rmdir()
        return early

    monkeypatch.setattr(batch, "prepare", prepare_then_clean)
    outcomes = run_sweep(specs, tmp_path, SweepOptions(checkpoint_every=200, show_progress=False))
    assert [o.status for o in outcomes] == ["failed", "complete"]
    assert (run_folder(tmp_path, specs[0]) / "error.txt").exists()
    assert (run_folder(tmp_path, specs[1]) / "run.json").exists()


@pytest.mark.parametrize("problem", ["inverted_pendulum", "lunar_lander"])
def test_a_diverging_run_stops_with_error_txt_and_the_others_complete(tmp_path, problem):
    diverging = RunSpec(problem=problem, algo="rac", steps=5000, eval_every=2500, eval_episodes=1,
                        overrides={"alpha": 1e10, "beta": 1e300})
    healthy = RunSpec(problem=problem, algo="rac", steps=1000, eval_every=500, eval_episodes=1)
    outcomes = run_sweep([diverging, healthy], tmp_path, SweepOptions(workers=2, show_progress=False))
    assert [o.status for o in outcomes] == ["failed", "complete"]
    error = (run_folder(tmp_path, diverging) / "error.txt").read_text()
    assert "RunDiverged: diverged at sample" in error and "non-finite" in error and "alpha=1e+10, beta=1e+300" in error
    assert not (run_folder(tmp_path, diverging) / "run.json").exists()


def test_the_cli_exits_non_zero_and_names_the_failed_runs(tmp_path, capsys):
    code = main(["--env-id", "crashing_env:CrashingEnv-v0", "--algo", "rac", "--seed", "0", "--steps", "1000",
                 "--eval-every", "500", "--eval-episodes", "1", "--workers", "1", "--quiet", "--out", str(tmp_path)])
    assert code == 1
    err = capsys.readouterr().err
    assert "1 failed" in err and "rac-paper/seed0" in err and "error.txt" in err


@pytest.mark.slow
def test_ray_backend_writes_the_same_files_as_the_local_one(tmp_path):
    pytest.importorskip("ray")
    args = ["--problem", "inverted_pendulum,mountain_car", "--algo", "pdrac", "--seed", "0", "--steps", "1500",
            "--eval-every", "500", "--eval-episodes", "1", "--workers", "2", "--quiet"]
    assert main([*args, "--out", str(tmp_path / "local")]) == 0
    assert main([*args, "--out", str(tmp_path / "ray"), "--backend", "ray"]) == 0
    for problem in ("inverted_pendulum", "mountain_car"):
        local = tmp_path / "local" / "custom" / problem / "pdrac-paper" / "seed0"
        ray = tmp_path / "ray" / "custom" / problem / "pdrac-paper" / "seed0"
        assert (local / "curve.csv").read_bytes() == (ray / "curve.csv").read_bytes()
        assert _policies_equal(local, ray)
    assert not (tmp_path / "ray" / ".ray").exists()


def test_unreachable_ray_address_is_a_clear_error(tmp_path, capsys):
    code = main(["--problem", "inverted_pendulum", "--algo", "rac", "--seed", "0", "--backend", "ray",
                 "--address", "127.0.0.1:1", "--quiet", "--out", str(tmp_path)])
    assert code == 1
    assert "cannot reach a Ray cluster at '127.0.0.1:1'" in capsys.readouterr().err
    assert not any(tmp_path.iterdir())


def test_env_id_trains_any_continuous_gymnasium_env(tmp_path):
    assert main(["--env-id", "Pendulum-v1", "--algo", "pdrac", "--seed", "0", "--steps", "400", "--eval-every",
                 "200", "--eval-episodes", "1", "--workers", "1", "--quiet", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "custom" / "Pendulum-v1" / "pdrac-paper" / "seed0" / "run.json").exists()


@pytest.mark.parametrize("args, message", [
    (["--env-id", "CartPole-v1"], "not continuous"),
    (["--env-id", "NoSuchEnv-v9"], "unknown problem 'NoSuchEnv-v9'"),
    (["--problem", "cartpole"], "unknown problem 'cartpole'; valid problems: bipedal_walker"),
])
def test_bad_problems(tmp_path, capsys, args, message):
    with pytest.raises(SystemExit) as err:
        main([*args, "--quiet", "--out", str(tmp_path)])
    assert err.value.code == 2
    assert message in capsys.readouterr().err


def test_profiles_and_dry_run(capsys, tmp_path):
    assert main(["--profile", "paper", "--dry-run", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "paper profile: 1440 runs x 5,000,000 samples, 0 complete; the 1440 left projected" in out  # 6x4x2x30
    assert "core-hours" in out and not any(tmp_path.iterdir())
    assert main(["--profile", "quick", "--dry-run", "--out", str(tmp_path)]) == 0
    assert "quick profile: 72 runs x 150,000 samples" in capsys.readouterr().out


def test_parse_seeds():
    assert parse_seeds("0-3,7,2") == [0, 1, 2, 3, 7]
    assert parse_seeds("5") == [5]
    with pytest.raises(ValueError, match="malformed --seeds"):
        parse_seeds("-1")


def test_a_time_boxed_run_pauses_at_an_episode_boundary_and_resumes_bit_identically(tmp_path):
    """should_pause (what --max-hours asks) stops a run with a checkpoint; resuming ends as one whole run."""
    from runs.experiment import RunPaused, run
    from runs.folders import format_curve

    spec = RunSpec(problem="inverted_pendulum", algo="pdrac", steps=12_000, eval_every=2_000, eval_episodes=1,
                   best_retest_episodes=2)
    calls = {"n": 0}

    def pause_on_third_ask():
        calls["n"] += 1
        return calls["n"] >= 3

    checkpoint = tmp_path / "checkpoint.npz"
    with pytest.raises(RunPaused) as paused:
        run(spec, checkpoint_path=checkpoint, should_pause=pause_on_third_ask)
    assert 2_000 <= paused.value.samples < 4_000 and checkpoint.exists()     # asked at the start and per stretch
    resumed = run(spec, checkpoint_path=checkpoint, should_pause=lambda: False)
    whole = run(spec)
    assert format_curve(resumed.curve) == format_curve(whole.curve)       # curve.csv, byte for byte
    assert resumed.summary["resumed_at_samples"] == [paused.value.samples]
    from runs.provenance import blas_core
    assert resumed.summary["blas_cores"] == [blas_core()] * 2 and whole.summary["blas_cores"] == [blas_core()]
    for key, value in whole.parameters.items():
        np.testing.assert_array_equal(resumed.parameters[key], value, err_msg=key)
    with pytest.raises(RunPaused) as not_started:          # past the box: a run does not start at all
        run(spec, checkpoint_path=tmp_path / "other.pkl", should_pause=lambda: True)
    assert not_started.value.samples == 0 and not (tmp_path / "other.pkl").exists()


def test_max_hours_exits_0_and_says_what_is_left(tmp_path, capsys):
    args = ["--problem", "inverted_pendulum", "--algo", "rac", "--seeds", "0-1", "--steps", "4000", "--eval-every",
            "2000", "--eval-episodes", "1", "--workers", "1", "--quiet", "--out", str(tmp_path)]
    assert main([*args, "--max-hours", "0.0001"]) == 0      # the box is over before anything starts
    out = capsys.readouterr().out
    assert "0 of 2 runs complete" in out and "resumable: 2 runs left, about" in out
    assert main([*args[:-3], "--out", str(tmp_path / "shown"), "--max-hours", "0.0001"]) == 0   # with progress
    shown = capsys.readouterr().err
    assert shown.count("not started: the time box ended first") == 2 and "nan" not in shown
    assert main(args) == 0 and "2 of 2 runs complete" in capsys.readouterr().out
    with pytest.raises(SystemExit) as bad:
        main([*args, "--max-hours", "0"])
    assert bad.value.code == 2 and "--max-hours must be > 0" in capsys.readouterr().err


def test_a_full_disk_fails_the_run_in_one_line_and_leaves_no_temporary_file(tmp_path, monkeypatch):
    """ENOSPC while the driver writes a run's files (here the error.txt of a crashed run, and a result): the run
    is failed with one line naming the folder and the cause, the sweep goes on, no hidden temporary file stays,
    and the folder's lock is released."""
    import errno

    from runs import batch, folders
    from runs.locks import LOCK_FILE, lock_run_folder

    spec = RunSpec(problem="inverted_pendulum", algo="pdrac", steps=1_000, eval_every=500, eval_episodes=1,
                   best_retest_episodes=0)
    folder = run_folder(tmp_path, spec)
    lock_run_folder(folder)
    real_open = open

    def full_disk(path, mode="r", *args, **kwargs):
        if "w" in mode and ".tmp-" in str(path):
            handle = real_open(path, mode, *args, **kwargs)
            handle.close()                                  # the temporary file exists, then the disk is full
            raise OSError(errno.ENOSPC, "No space left on device")
        return real_open(path, mode, *args, **kwargs)

    monkeypatch.setattr("builtins.open", full_disk)
    outcome = batch.record(spec, tmp_path, (None, "Traceback ...\nRuntimeError: boom\n", 0.0), ["test"])
    monkeypatch.setattr("builtins.open", real_open)
    assert outcome.status == "failed" and outcome.message == f"could not write to {folder}: No space left on device"
    assert not any(p.name.startswith(".") and ".tmp-" in p.name for p in folder.iterdir())
    assert not (folder / LOCK_FILE).exists()
    with pytest.raises(OSError):                            # the helper itself leaves nothing behind either
        monkeypatch.setattr("builtins.open", full_disk)
        folders.atomic_write_bytes(folder / "x.bin", b"data")
    monkeypatch.setattr("builtins.open", real_open)
    assert list(folder.iterdir()) == []


@pytest.mark.slow
def test_killing_the_driver_ends_its_workers_and_keeps_the_checkpoint(tmp_path):
    """kill -9 of the sweep's driver alone: its worker notices at its next stretch, checkpoints at an episode
    boundary and exits; no process of the sweep outlives it, and the same command resumes the run."""
    import psutil

    args = ["--problem", "inverted_pendulum", "--algo", "pdrac", "--seed", "0", "--steps", "400000",
            "--eval-every", "2000", "--eval-episodes", "1", "--best-retest-episodes", "2", "--workers", "1",
            "--checkpoint-every", "1000000", "--quiet", "--out", str(tmp_path)]
    folder = tmp_path / "custom" / "inverted_pendulum" / "pdrac-paper" / "seed0"
    driver = subprocess.Popen([*SWEEP, *args], env=ENV, start_new_session=True, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    _wait_for(folder / ".lock", driver)
    deadline = time.time() + 60
    while len(psutil.Process(driver.pid).children(recursive=True)) < 2 and time.time() < deadline:
        time.sleep(0.2)                                    # the pool worker and the resource tracker
    children = psutil.Process(driver.pid).children(recursive=True)
    time.sleep(3)                                          # into its training
    os.kill(driver.pid, signal.SIGKILL)
    driver.wait()
    _, alive = psutil.wait_procs(children, timeout=60)
    assert not alive, [p.cmdline()[-1][:60] for p in alive]
    assert (folder / "checkpoint.npz").exists() and not (folder / "run.json").exists()


def test_a_cluster_out_folder_the_workers_do_not_share_is_refused(tmp_path):
    """With --address, a worker writes a token under --out and the driver must see it: a worker on a node whose
    --out is another folder (here: writes elsewhere) is refused in one line; a shared one passes, leaving nothing."""
    from runs.ray_backend import _write_token, check_shared_out

    check_shared_out(tmp_path, {"head": _write_token, "node1": _write_token})
    assert list(tmp_path.iterdir()) == []
    elsewhere = tmp_path / "node2"
    elsewhere.mkdir()
    with pytest.raises(ConnectionError, match="is not shared with the Ray worker on node node2"):
        check_shared_out(tmp_path, {"head": _write_token, "node2": lambda path, token: _write_token(
            str(elsewhere / Path(path).name), token)})
    with pytest.raises(ConnectionError, match="on node node3"):          # the folder missing there: not shared
        check_shared_out(tmp_path, {"node3": lambda path, token: _write_token(str(tmp_path / "no" / "x"), token)})


def test_ray_is_sent_the_checkpoint_path_resolved_from_a_relative_out(tmp_path, monkeypatch):
    """Issue 47 item 14: with a relative --out, Ray's workers (whose working folder is the raylet's) once wrote the
    checkpoints relative to it; the driver resolves --out before it sends a path. A stand-in for ray records what is
    sent."""
    from types import SimpleNamespace

    from runs import batch

    sent = []

    class FakeRay(SimpleNamespace):
        def remote(self, **options):
            return lambda function: SimpleNamespace(remote=lambda spec, checkpoint, *args: sent.append(checkpoint)
                                                    or len(sent))

    fake = FakeRay(init=lambda **kwargs: None, shutdown=lambda: None, get=lambda ref: (batch.PAUSED, 0, 0.0),
                   wait=lambda pending, num_returns: (pending[:1], pending[1:]))
    monkeypatch.setitem(sys.modules, "ray", fake)
    monkeypatch.chdir(tmp_path)
    spec = RunSpec(problem="inverted_pendulum", algo="rac", steps=1000, eval_every=500, eval_episodes=1)
    (outcome,) = run_sweep([spec], Path("relative"), SweepOptions(backend="ray", show_progress=False))
    assert outcome.status == "paused"
    assert sent == [str(run_folder(tmp_path / "relative", spec) / batch.CHECKPOINT)]


def test_a_runs_git_dirty_is_the_codes_not_the_data_a_campaign_changes(tmp_path, monkeypatch):
    """A campaign resumes committed checkpoints and rewrites its progress page while it runs, so tracked files
    below data/ differ from the commit; a run's ``git_dirty`` asks only about src/ and environment.txt
    (provenance.CODE_PATHS), the paths a rerun's bits depend on."""
    from runs import batch, provenance

    asked = []
    monkeypatch.setattr(batch, "git_state", lambda paths=(): asked.append(paths) or ("abc123", False))
    spec = RunSpec(problem="inverted_pendulum", algo="ars", steps=200, eval_every=200, eval_episodes=1)
    run_sweep([spec], tmp_path, SweepOptions(show_progress=False))
    meta = json.loads((run_folder(tmp_path, spec) / "run.json").read_text())
    assert asked == [provenance.CODE_PATHS] == [("src", "environment.txt")]
    assert (meta["git_commit"], meta["git_dirty"]) == ("abc123", False)
