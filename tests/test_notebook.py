"""The Sec. III walkthrough notebook executes headless without an error, and its checks pass."""
import os
import subprocess
import sys

import pytest

from conftest import REPO_ROOT

EXECUTE_AND_PRINT = """
from notebook_walkthrough import execute
nb = execute()
print("".join(o.get("text", "") for cell in nb.cells if cell.cell_type == "code" for o in cell.outputs))
"""


@pytest.mark.slow
def test_notebook_executes_without_error_or_kernel_warnings():
    """The kernel talks over IPC (no "running over TCP without encryption" warning) and is shut down by
    us (no "parent appears to have exited"); every check printed in the notebook passes."""
    done = subprocess.run([sys.executable, "-c", EXECUTE_AND_PRINT], capture_output=True, text=True,
                          cwd=REPO_ROOT / "src", env={**os.environ, "MPLBACKEND": "Agg"})
    assert done.returncode == 0, done.stderr
    assert "WARNING" not in done.stderr, done.stderr
    assert "FAIL" not in done.stdout
    assert done.stdout.count("PASS") >= 9
