"""The Sec. III walkthrough notebook executes headless without an error, and its checks pass."""
from notebook_walkthrough import execute


def test_notebook_executes_without_error():
    nb = execute()
    outputs = "".join(o.get("text", "") for cell in nb.cells if cell.cell_type == "code" for o in cell.outputs)
    assert "FAIL" not in outputs
    assert outputs.count("PASS") >= 7
