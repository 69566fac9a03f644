"""src/'s layout holds: the scripts stand flat on top, the shared modules in three wings beneath, imported one way
(scripts -> analysis -> runs -> algorithms); no script imports another; and the compiled path reaches the reference
objects only through their explicit state (state() / load_state(), a rule's KIND), never a private attribute."""
import ast
import json
import subprocess
import sys

import pytest

from conftest import REPO_ROOT

SRC = REPO_ROOT / "src"
WINGS = ("algorithms", "runs", "analysis")
"""Bottom to top: a wing may import the wings before it in this tuple, never one after it."""
SCRIPTS = sorted(path.stem for path in SRC.glob("*.py"))


def wing_modules(wing: str) -> list[str]:
    return sorted(f"{wing}.{path.stem}" for path in (SRC / wing).glob("*.py") if path.stem != "__init__")


def imported_roots(path) -> set[str]:
    """The top-level names of every module a file imports (at any depth of its code)."""
    roots = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            roots |= {alias.name.split(".")[0] for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            roots.add(node.module.split(".")[0])
    return roots


def test_the_wings_hold_the_shared_modules_and_src_holds_only_scripts():
    assert {path.name for path in SRC.iterdir() if path.is_dir() and path.name != "__pycache__"} == set(WINGS)
    for script in SCRIPTS:
        text = (SRC / f"{script}.py").read_text()
        assert 'if __name__ == "__main__":' in text, f"src/{script}.py is not a script: move it into a wing"


@pytest.mark.parametrize("wing", WINGS)
def test_importing_a_wing_pulls_in_nothing_from_a_higher_wing_or_a_script(wing):
    """Every module of the wing imported in a fresh interpreter: sys.modules then holds no module of a wing above
    it and no script."""
    higher = WINGS[WINGS.index(wing) + 1:]
    code = ("import json, sys; sys.path.insert(0, sys.argv[1]); import importlib\n"
            "for name in sys.argv[2:]: importlib.import_module(name)\n"
            "print(json.dumps(sorted(sys.modules)))")
    done = subprocess.run([sys.executable, "-c", code, str(SRC), *wing_modules(wing)], capture_output=True,
                          text=True, cwd=REPO_ROOT, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    loaded = json.loads(done.stdout)
    wrong = [m for m in loaded if m.split(".")[0] in higher or m in SCRIPTS]
    assert not wrong, f"importing {wing} loads {wrong}"


def test_no_wing_module_imports_upward_and_no_script_imports_a_script():
    """The same rule read from the source, import statements inside functions included."""
    for wing in WINGS:
        higher = set(WINGS[WINGS.index(wing) + 1:]) | set(SCRIPTS)
        for path in (SRC / wing).glob("*.py"):
            upward = imported_roots(path) & higher
            assert not upward, f"{path.relative_to(REPO_ROOT)} imports {sorted(upward)}"
    for script in SCRIPTS:
        others = imported_roots(SRC / f"{script}.py") & (set(SCRIPTS) - {script})
        assert not others, f"src/{script}.py imports the script(s) {sorted(others)}: what they share belongs in a wing"


@pytest.mark.parametrize("module", ["compiled", "kernels"])
def test_the_compiled_path_touches_no_private_attribute_and_dispatches_on_no_class_name(module):
    """The compiled path (compiled.py and its kernels.py) reads the reference objects only through their public
    state: no ``x._name`` of another object (its own ``self._name`` is its own), no ``type(x).__name__`` dispatch;
    compiled.py imports no private kernel."""
    tree = ast.parse((SRC / "algorithms" / f"{module}.py").read_text())
    private = sorted({f"{ast.unparse(node.value)}.{node.attr}" for node in ast.walk(tree)
                      if isinstance(node, ast.Attribute) and node.attr.startswith("_")
                      and not (node.attr.startswith("__") and node.attr.endswith("__"))
                      and not (isinstance(node.value, ast.Name) and node.value.id in ("self", "cls"))})
    assert not private, f"{module}.py reaches into private attributes: {private}"
    names = [ast.unparse(node) for node in ast.walk(tree)
             if isinstance(node, ast.Attribute) and node.attr == "__name__"]
    assert not names, f"{module}.py dispatches on class names: {names}"
    imported = [alias.name for node in ast.walk(tree) if isinstance(node, ast.ImportFrom) for alias in node.names]
    assert not [name for name in imported if name.startswith("_")], f"{module}.py imports private names"


REFERENCE_MODULES = ("policy", "critic", "optim", "actor_critic", "rac", "pdrac", "ars", "ppo_linear")
"""The algorithm modules a reader checks the maths in: plain numpy, no compiled path."""


def test_the_reference_modules_import_no_compiled_code_and_the_path_is_chosen_in_one_place():
    """The algorithm modules import neither compiled.py, kernels.py nor numba, and write no ``out=`` buffer; in the
    algorithms and runs wings only algorithms/agents.py reads which path a config names."""
    for name in REFERENCE_MODULES:
        path = SRC / "algorithms" / f"{name}.py"
        tree = ast.parse(path.read_text())
        modules = {node.module for node in ast.walk(tree) if isinstance(node, ast.ImportFrom) and node.module}
        aliases = {alias.name for node in ast.walk(tree) if isinstance(node, (ast.Import, ast.ImportFrom))
                   for alias in node.names}
        assert not {"algorithms.compiled", "algorithms.kernels", "numba"} & (modules | aliases), name
        assert not {"compiled", "kernels"} & aliases, name
        out_buffers = [ast.unparse(node) for node in ast.walk(tree) if isinstance(node, ast.keyword)
                       and node.arg == "out"]
        assert not out_buffers, f"{name}.py writes into out= buffers: {out_buffers}"
    for wing in ("algorithms", "runs"):
        for path in (SRC / wing).glob("*.py"):
            chooses = [ast.unparse(node) for node in ast.walk(ast.parse(path.read_text()))
                       if isinstance(node, ast.Compare) and "learner" in ast.unparse(node.left)]
            assert path.name == "agents.py" or not chooses, f"{path.name} chooses the path: {chooses}"


LONG_FILE = 420
"""About 400 lines: a source file longer than this states why at its top (issue 49 §3)."""


def test_a_long_source_file_states_why_it_is_long():
    """Every src/ file over LONG_FILE lines has a "Length:" paragraph in its module docstring, the reason it stays
    one file (files of one purpose; the others were split along their seams)."""
    long_without = []
    for path in sorted(SRC.rglob("*.py")):
        text = path.read_text()
        if len(text.splitlines()) > LONG_FILE and "\nLength: " not in (ast.get_docstring(ast.parse(text)) or ""):
            long_without.append(path.relative_to(SRC).as_posix())
    assert not long_without, f"over {LONG_FILE} lines without a stated reason: {long_without}"


LOOSE_RETURNS = ("JsonObject", "Any", "object", "Dict[", "Optional[dict")
"""Names in a return annotation that name no record's fields: a loose JSON object, Any, object."""
FREE_FORM = {"runs/checkpoints.py:capture": "the JSON-ready tree of any object's state",
             "runs/checkpoints.py:_rebuild": "a saved tree of plain values, of any shape",
             "runs/experiment.py:_env_rng_state": "numpy's bit-generator state, whatever numpy puts in it"}
"""The functions whose return is free-form by nature, each with why."""


def test_no_function_of_analysis_or_runs_returns_a_bare_dict():
    """A record returned by analysis/ or runs/ is typed (analysis/records.py's TypedDicts for JSON on disk, frozen
    dataclasses otherwise); a mapping whose keys are data (problem -> value) names its value type; only FREE_FORM's
    functions return a free-form shape. Issue 49 §1."""
    loose = []
    for wing in ("analysis", "runs"):
        for path in sorted((SRC / wing).glob("*.py")):
            for node in ast.walk(ast.parse(path.read_text())):
                if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                    returned = ast.unparse(node.returns) if node.returns is not None else "(none)"
                    bare = (returned in ("dict", "(none)") or "| dict" in returned or returned.startswith("dict |")
                            or any(name in returned.replace("[", " ").replace("]", " ").replace(",", " ").split()
                                   for name in LOOSE_RETURNS) or any(name in returned for name in LOOSE_RETURNS
                                                                    if name.endswith("[")))
                    if bare and f"{wing}/{path.name}:{node.name}" not in FREE_FORM:
                        loose.append(f"{wing}/{path.name}:{node.lineno} {node.name} -> {returned}")
    assert not loose, loose
