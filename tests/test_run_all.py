"""run_all.sh: help, and bad stages or profiles fail before anything is set up or run."""
import subprocess

from conftest import REPO_ROOT

RUN_ALL = str(REPO_ROOT / "run_all.sh")


def test_help_lists_stages_and_profiles():
    out = subprocess.run([RUN_ALL, "--help"], capture_output=True, text=True, check=True).stdout
    for word in ("derivations", "fig1", "notebook", "train", "test", "smoke", "quick"):
        assert word in out


def test_unknown_stage_and_profile_fail_with_valid_choices():
    bad_stage = subprocess.run([RUN_ALL, "tabels"], capture_output=True, text=True)
    assert bad_stage.returncode != 0
    assert "unknown stage 'tabels'" in bad_stage.stderr and "derivations" in bad_stage.stderr
    bad_profile = subprocess.run([RUN_ALL, "--profile", "huge", "train"], capture_output=True, text=True)
    assert bad_profile.returncode != 0
    assert "unknown profile 'huge'" in bad_profile.stderr and "quick" in bad_profile.stderr


def test_the_verify_stage_passes_run_folders_and_a_cell_to_verify(tmp_path):
    """Issue 47 item 7: ``./run_all.sh verify RUN...`` (and ``--cell``, ``--record``): everything after the verify
    stage goes to src/verify.py; ``./run_all.sh verify`` alone is the default sample. Run on a copy whose .venv's python
    only echoes what it is given."""
    import shutil

    shutil.copy(RUN_ALL, tmp_path / "run_all.sh")
    shutil.copy(REPO_ROOT / "environment.txt", tmp_path / "environment.txt")
    (tmp_path / ".venv" / "bin").mkdir(parents=True)
    shutil.copy(REPO_ROOT / "environment.txt", tmp_path / ".venv" / ".environment.txt")
    python = tmp_path / ".venv" / "bin" / "python"
    python.write_text('#!/bin/sh\necho "python $*"\n')
    python.chmod(0o755)
    run = [str(tmp_path / "run_all.sh"), "verify", "data/results/claims/x/pdrac-paper/seed0", "--cell",
           "claims/x/pdrac-paper", "--record"]
    done = subprocess.run(run, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert ("python src/verify.py data/results/claims/x/pdrac-paper/seed0 --cell claims/x/pdrac-paper --record"
            in done.stdout)
    alone = subprocess.run(run[:2], capture_output=True, text=True)
    assert alone.returncode == 0 and "python src/verify.py\n" in alone.stdout
    first = subprocess.run([str(tmp_path / "run_all.sh"), "verify", "fig1"], capture_output=True, text=True)
    assert first.returncode == 0 and "python src/verify.py fig1\n" in first.stdout


def test_the_mujoco_and_history_stages_train_time_boxed_and_the_tables_stage_rereads_their_runs(tmp_path):
    """``./run_all.sh mujoco`` and ``history`` pass --max-hours, --workers and --seeds to src/mujoco_control.py and
    src/code_history.py; the tables stage regenerates their pages with --no-train (a copy whose .venv's python only
    logs what it is given)."""
    import shutil

    shutil.copy(RUN_ALL, tmp_path / "run_all.sh")
    shutil.copy(REPO_ROOT / "environment.txt", tmp_path / "environment.txt")
    (tmp_path / ".venv" / "bin").mkdir(parents=True)
    shutil.copy(REPO_ROOT / "environment.txt", tmp_path / ".venv" / ".environment.txt")
    python = tmp_path / ".venv" / "bin" / "python"
    log = tmp_path / "calls.log"
    python.write_text(f'#!/bin/sh\necho "python $*" >> {log}\n')
    python.chmod(0o755)
    done = subprocess.run([str(tmp_path / "run_all.sh"), "--max-hours", "2", "--workers", "1", "--seeds", "0-1",
                           "mujoco", "history", "tables"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    calls = log.read_text().splitlines()
    assert calls[0] == "python src/mujoco_control.py --max-hours 2 --workers 1 --seeds 0-1"
    assert calls[1] == "python src/code_history.py --max-hours 2 --workers 1 --seeds 0-1"
    assert calls[-1] == "python src/mujoco_control.py --no-train --quiet"                # the tables stage's last
    assert "python src/code_history.py --no-train --quiet" in calls[2:]
    usage = subprocess.run([RUN_ALL, "--help"], capture_output=True, text=True, check=True).stdout
    assert "mujoco" in usage and "history" in usage
