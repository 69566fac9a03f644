"""Shared test set-up: import src/ modules directly, quiet single-threaded BLAS, headless plots."""
import os
import sys
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("MPLBACKEND", "Agg")

REPO_ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO_ROOT / "src"))


def pytest_collection_modifyitems(items):
    """Slow tests first: under ./run_all.sh test (pytest -n 2) the two workers take the long tests in turn
    while the short ones fill in behind them, so no long test starts last. The order is otherwise kept."""
    items.sort(key=lambda item: item.get_closest_marker("slow") is None)
