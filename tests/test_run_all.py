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
