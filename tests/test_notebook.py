"""The Sec. III walkthrough notebook executes headless without an error, its checks pass, and the outputs it
saves are the committed ones."""
import os
import subprocess
import sys

import pytest

from conftest import REPO_ROOT
from notebook_walkthrough import NOTEBOOK

EXECUTE_SAVE_AND_PRINT = """
import sys
import nbformat
from notebook_walkthrough import execute
nb = execute()
nbformat.write(nb, sys.argv[1])
print("".join(o.get("text", "") for cell in nb.cells if cell.cell_type == "code" for o in cell.outputs))
"""


@pytest.mark.slow
def test_notebook_executes_without_error_or_kernel_warnings_into_the_committed_outputs(tmp_path):
    """The kernel talks over IPC (no "running over TCP without encryption" warning) and is shut down by
    us (no "parent appears to have exited"); every check printed in the notebook passes. This test stands for
    the main job's notebook stage in tests/test_fresh_clone.py, so the saved notebook must be the committed
    one to the byte."""
    saved = tmp_path / NOTEBOOK.name
    done = subprocess.run([sys.executable, "-c", EXECUTE_SAVE_AND_PRINT, str(saved)], capture_output=True,
                          text=True, cwd=REPO_ROOT / "src", env={**os.environ, "MPLBACKEND": "Agg"})
    assert done.returncode == 0, done.stderr
    assert "WARNING" not in done.stderr, done.stderr
    assert "FAIL" not in done.stdout
    assert done.stdout.count("PASS") >= 9
    assert saved.read_bytes() == NOTEBOOK.read_bytes(), \
        f"{NOTEBOOK.relative_to(REPO_ROOT)} is stale: run ./run_all.sh notebook and commit it"


EXECUTE_RESULTS = """
import sys
import nbformat
from notebook_walkthrough import NOTEBOOKS, execute
nbformat.write(execute(NOTEBOOKS["results"]), sys.argv[1])
"""


@pytest.mark.slow
def test_the_results_notebook_rebuilds_the_cells_from_runs_csv_into_the_committed_outputs(tmp_path):
    """notebooks/results.ipynb loads runs.csv with pandas, rebuilds Table II's 5M cells, checks their means
    against verdicts.json (a cell asserts it), draws a Fig. 3 panel and a cell's seeds; headless, no error, and
    the saved outputs are the committed ones (the `report` stage rewrites it with the data)."""
    from notebook_walkthrough import NOTEBOOKS

    saved = tmp_path / "results.ipynb"
    done = subprocess.run([sys.executable, "-c", EXECUTE_RESULTS, str(saved)], capture_output=True, text=True,
                          cwd=REPO_ROOT / "src", env={**os.environ, "MPLBACKEND": "Agg"})
    assert done.returncode == 0, done.stderr
    assert "WARNING" not in done.stderr, done.stderr
    assert saved.read_bytes() == NOTEBOOKS["results"].read_bytes(), \
        "notebooks/results.ipynb is stale: run ./run_all.sh report and commit it"


@pytest.mark.parametrize("name", ["walkthrough", "results"])
def test_each_notebooks_show_saves_the_labels_a_tight_canvas_would_cut(name, monkeypatch):
    """The notebooks' figures were saved at the canvas's size, which cut their x labels and the bar chart's y tick
    labels; each notebook's show() (its own source, run here) saves the whole of a figure whose labels leave the
    canvas."""
    import ast
    import io

    import matplotlib.pyplot as plt
    import nbformat
    from matplotlib.image import imread

    from analysis import plots
    from notebook_walkthrough import NOTEBOOKS

    nb = nbformat.read(NOTEBOOKS[name], as_version=4)
    (show,) = [node for cell in nb.cells if cell.cell_type == "code" for node in ast.parse(cell.source).body
               if isinstance(node, ast.FunctionDef) and node.name == "show"]
    import IPython.display

    shown = []
    monkeypatch.setattr(IPython.display, "display", lambda image: shown.append(image.data))
    namespace = {"plt": plt, "io": io, "png_bytes": plots.png_bytes, "Image": IPython.display.Image,
                 "display": IPython.display.display}
    exec(compile(ast.Module([show], []), name, "exec"), namespace)
    fig, ax = plt.subplots(figsize=(6, 2.6))
    ax.barh(["PD-RAC (rho 0.95, K 5)", "RAC, beta x 1.05"], [0.07, 0.08])
    ax.set_xlabel("relative distance to RAC (seed 0) after 30,000 samples")
    fig.canvas.draw()
    assert plots.texts_outside(fig)                                 # the canvas cuts them
    needed = fig.get_tightbbox(fig.canvas.get_renderer())
    namespace["show"](fig)
    (png,) = shown
    image = imread(io.BytesIO(png))
    saved_dpi = 100 if name == "walkthrough" else 90
    assert image.shape[1] >= needed.width * saved_dpi and image.shape[0] >= needed.height * saved_dpi


@pytest.mark.parametrize("name", ["walkthrough", "results"])
def test_a_committed_notebook_holds_no_stream_on_stderr_and_no_path_of_this_machine(name):
    """A warning printed into a notebook carries the path of the checkout's .venv, so the main job on another
    clone would rewrite the file (issue: a cell of one run warned on its std): no stderr output, no absolute path."""
    import json

    from notebook_walkthrough import NOTEBOOKS

    cells = json.loads(NOTEBOOKS[name].read_text())["cells"]
    outputs = [o for cell in cells for o in cell.get("outputs", [])]
    assert not [o for o in outputs if o.get("name") == "stderr"], f"{name}: a cell wrote to stderr"
    text = json.dumps(outputs)
    assert str(REPO_ROOT) not in text and "site-packages" not in text, f"{name}: a machine's path in its outputs"
