"""The house style is enforced: ruff with pyproject.toml's rule set (E, W, F, B, UP, RUF, McCabe) passes."""
import subprocess
import sys

from conftest import REPO_ROOT


def test_ruff_passes_on_src_and_tests():
    done = subprocess.run([sys.executable, "-m", "ruff", "check", "--no-cache", "src", "tests"], cwd=REPO_ROOT,
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
