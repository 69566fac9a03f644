"""The house style is enforced: ruff with pyproject.toml's rule set (E, W, F, B, UP, RUF, McCabe) passes, and so
does the type checker (mypy, pyproject.toml's [tool.mypy]: every source and test file at its default level,
analysis/ and runs/ strict; the learner interface algorithms.agents.Learner checked against each agent class, and
the compiled path's hook records against the methods they replace, tests/test_compiled.py)."""
import subprocess
import sys
import tomllib

from conftest import REPO_ROOT


def test_ruff_passes_on_src_and_tests():
    done = subprocess.run([sys.executable, "-m", "ruff", "check", "--no-cache", "src", "tests"], cwd=REPO_ROOT,
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr


def test_the_type_checker_passes_on_src_and_tests(tmp_path):
    """mypy from a cold cache (in tmp_path: nothing written to the checkout) over src/ and tests/, as configured."""
    done = subprocess.run([sys.executable, "-m", "mypy", "--cache-dir", str(tmp_path / "mypy"), "--no-error-summary"],
                          cwd=REPO_ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr


def test_the_analysis_and_the_run_machinery_are_checked_strictly(tmp_path):
    """pyproject.toml holds analysis.* and runs.* to mypy's strict flags, and they bite: an unannotated function in
    a module of either package is an error where the same function in a script is not."""
    config = tomllib.loads((REPO_ROOT / "pyproject.toml").read_text())["tool"]["mypy"]
    strict = next(o for o in config["overrides"] if set(o["module"]) == {"analysis.*", "runs.*"})
    assert all(strict[flag] for flag in ("disallow_untyped_defs", "disallow_any_generics", "warn_return_any",
                                         "no_implicit_reexport", "disallow_untyped_calls"))
    for package in ("analysis", "runs", "scripts"):
        (tmp_path / package).mkdir()
        (tmp_path / package / "__init__.py").write_text("")
        (tmp_path / package / "loose.py").write_text("def loose(x):\n    return {}\n")
    done = subprocess.run([sys.executable, "-m", "mypy", "--config-file", str(REPO_ROOT / "pyproject.toml"),
                           "--cache-dir", str(tmp_path / "cache"), "analysis", "runs", "scripts"], cwd=tmp_path,
                          capture_output=True, text=True)
    flagged = {line.split("/")[0] for line in done.stdout.splitlines() if ": error:" in line}
    assert flagged == {"analysis", "runs"}, done.stdout
