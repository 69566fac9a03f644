"""Where the repository lies: every path the runs and the analysis write or read is below REPO_ROOT."""
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[2]
"""The repository's root folder (src/, data/, paper/, tests/ are below it)."""
