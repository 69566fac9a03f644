"""The main job on a fresh clone: it finds the committed runs complete, regenerates every table, figure,
notebook output and the report, and leaves `git status` clean (generated files depend on data/ and code only)."""
import os
import shutil
import subprocess

import pytest

from conftest import REPO_ROOT


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("git") is None or not (REPO_ROOT / ".git").exists(), reason="needs a git checkout")
def test_the_main_job_leaves_a_fresh_clone_clean(tmp_path):
    """Clones HEAD (committed state: uncommitted edits are not part of it) and runs ./run_all.sh there with
    this checkout's .venv linked in, so no packages are installed."""
    clone = tmp_path / "clone"
    cloned = subprocess.run(["git", "clone", "--quiet", str(REPO_ROOT), str(clone)], capture_output=True, text=True)
    if cloned.returncode != 0:                    # e.g. git's safe.directory refusal on a foreign-owned checkout
        pytest.skip(f"git cannot clone this checkout here: {cloned.stderr.strip()}")
    (clone / ".venv").symlink_to(REPO_ROOT / ".venv")
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTEST")}
    done = subprocess.run(["./run_all.sh"], cwd=clone, capture_output=True, text=True, env=env, timeout=1800)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-3000:]
    status = subprocess.run(["git", "status", "--porcelain"], cwd=clone, capture_output=True, text=True,
                            check=True).stdout
    assert status == "", status
