"""Sec. III walkthrough: execute notebooks/sec3_primal_dual_derivation.ipynb headless, outputs saved in place.

    python src/notebook_walkthrough.py            # ./run_all.sh notebook
    python src/notebook_walkthrough.py --check    # execute without writing (what the test does)

Exit status 1 if any cell raises.
"""
from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import nbformat
from jupyter_client.manager import KernelManager
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError

NOTEBOOK = Path(__file__).resolve().parent.parent / "notebooks" / "sec3_primal_dual_derivation.ipynb"


def _merge_streams(nb: nbformat.NotebookNode) -> None:
    """Join consecutive stdout (stderr) chunks of a cell, so saved outputs do not depend on timing."""
    for cell in nb.cells:
        merged = []
        for out in cell.get("outputs", []):
            if merged and out.output_type == "stream" and merged[-1].output_type == "stream" \
                    and merged[-1].name == out.name:
                merged[-1].text += out.text
            else:
                merged.append(out)
        if cell.cell_type == "code":
            cell.outputs = merged


def execute(path: Path = NOTEBOOK, timeout: int = 600) -> nbformat.NotebookNode:
    """Run every cell of the notebook in a fresh kernel of this interpreter; raises on a cell error.

    The kernel talks over local IPC sockets in a temporary folder, not TCP on localhost (which the kernel
    warns is unencrypted): nothing leaves the process's machine, and no socket files are left behind.
    """
    nb = nbformat.read(path, as_version=4)
    with tempfile.TemporaryDirectory(prefix="pdrac-kernel-") as sockets:
        kernel = KernelManager(kernel_name="python3", transport="ipc", ip=str(Path(sockets) / "kernel"))
        try:
            NotebookClient(nb, km=kernel, timeout=timeout, record_timing=False,
                           resources={"metadata": {"path": str(path.parent)}}).execute()
        finally:
            if kernel.has_kernel:                 # a kernel we passed in is ours to stop
                kernel.shutdown_kernel()
    _merge_streams(nb)
    return nb


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--check", action="store_true", help="execute only; do not save the outputs")
    args = parser.parse_args(argv)
    try:
        nb = execute()
    except CellExecutionError as err:
        print(f"error: the notebook {NOTEBOOK.name} failed:\n{err}", file=sys.stderr)
        return 1
    if not args.check:
        nbformat.write(nb, NOTEBOOK)
        print(f"executed {NOTEBOOK.relative_to(NOTEBOOK.parent.parent)} and saved its outputs")
    else:
        print(f"executed {NOTEBOOK.name}: no errors")
    return 0


if __name__ == "__main__":
    sys.exit(main())
