"""The main job on a fresh clone: it finds the committed runs complete, regenerates every table, figure and the
report, and leaves `git status` clean (generated files depend on data/ and code only)."""
import os
import re
import shutil
import subprocess

import pytest

from conftest import REPO_ROOT

STAGES_CHECKED_BY_THEIR_OWN_TESTS = {"derivations": "tests/test_derivations.py", "notebook": "tests/test_notebook.py"}
"""The two slowest stages of the main job (about 80% of its time) are left out here: their own tests run them on
the working tree and require the files they write to equal the committed ones to the byte."""


def main_stages() -> list[str]:
    """The main job's stages as run_all.sh lists them (its MAIN_STAGES line)."""
    line = re.search(r"^MAIN_STAGES=\(([^)]*)\)$", (REPO_ROOT / "run_all.sh").read_text(), re.MULTILINE)
    assert line, "run_all.sh has no MAIN_STAGES line"
    return line.group(1).split()


def test_the_stages_left_out_are_main_stages_with_a_test_of_their_own():
    for stage, test_file in STAGES_CHECKED_BY_THEIR_OWN_TESTS.items():
        assert stage in main_stages() and (REPO_ROOT / test_file).exists(), stage


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("git") is None or not (REPO_ROOT / ".git").exists(), reason="needs a git checkout")
def test_the_main_job_leaves_a_fresh_clone_clean(tmp_path):
    """Clones HEAD (committed state: uncommitted edits are not part of it) and runs ./run_all.sh's main stages
    there with this checkout's .venv linked in, so no packages are installed."""
    clone = tmp_path / "clone"
    cloned = subprocess.run(["git", "clone", "--quiet", str(REPO_ROOT), str(clone)], capture_output=True, text=True)
    if cloned.returncode != 0:                    # e.g. git's safe.directory refusal on a foreign-owned checkout
        pytest.skip(f"git cannot clone this checkout here: {cloned.stderr.strip()}")
    (clone / ".venv").symlink_to(REPO_ROOT / ".venv")
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTEST")}
    stages = [stage for stage in main_stages() if stage not in STAGES_CHECKED_BY_THEIR_OWN_TESTS]
    done = subprocess.run(["./run_all.sh", *stages], cwd=clone, capture_output=True, text=True, env=env,
                          timeout=1800)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-3000:]
    status = subprocess.run(["git", "status", "--porcelain"], cwd=clone, capture_output=True, text=True,
                            check=True).stdout
    assert status == "", status
