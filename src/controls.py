"""What the control experiments share (matched_control.py, rho_k_sweep.py): their cells' runs read from
the run folders their specs name, the paired-by-seed difference, and a figure written as PNG and PDF.

A control experiment is a set of cells, each a list of RunSpecs (one per seed) of the ``control`` profile
(profiles.py); its runs stay out of Table II's cells (results.is_table_run) and are read here.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy import stats

from experiment import RunSpec
from records import run_folder
from results import Run, read_run

SPEC_FIELDS = ("problem", "algo", "preset", "seed", "steps", "overrides")
"""The fields of a run.json spec that must equal the control's spec for the run to count."""


def load_cells(cells: dict, data: Path) -> dict:
    """Cell -> its complete runs (seed order of the specs); a folder holding another spec is refused."""
    loaded = {}
    for key, specs in cells.items():
        runs = []
        for spec in specs:
            folder = run_folder(data, spec)
            if not (folder / "run.json").exists():
                continue
            run = read_run(folder)
            recorded = {k: run.meta["spec"].get(k) for k in SPEC_FIELDS}
            expected = {k: getattr(spec, k) for k in SPEC_FIELDS}
            if recorded != expected:
                raise ValueError(f"{folder}/run.json records {recorded}, not the control's {expected}")
            runs.append(run)
        loaded[key] = runs
    return loaded


def finals(runs: list[Run]) -> np.ndarray:
    return np.array([r.final_performance for r in runs])


def mean_ci(values: np.ndarray) -> tuple[float, float, float]:
    """(mean, low, high): the 95% t-interval of the mean (nan bounds below two values)."""
    values = np.asarray(values, float)
    if len(values) == 0:
        return float("nan"), float("nan"), float("nan")
    mean = float(np.mean(values))
    if len(values) < 2:
        return mean, float("nan"), float("nan")
    half = float(stats.t.ppf(0.975, len(values) - 1) * np.std(values, ddof=1) / np.sqrt(len(values)))
    return mean, mean - half, mean + half


def paired_difference(a: list[Run], b: list[Run]) -> tuple[int, float, float, float]:
    """(pairs, mean of a - b over the seeds both cells have, its 95% paired t-interval)."""
    by_seed = {r.meta["spec"]["seed"]: r.final_performance for r in b}
    diffs = [r.final_performance - by_seed[r.meta["spec"]["seed"]] for r in a if r.meta["spec"]["seed"] in by_seed]
    return (len(diffs), *mean_ci(np.array(diffs)))


def save_figure(fig, folder: Path, name: str) -> None:
    """``name``.png and ``name``.pdf in ``folder`` (the PDF without a creation date: stable bytes)."""
    folder.mkdir(parents=True, exist_ok=True)
    for ext in ("png", "pdf"):
        fig.savefig(folder / f"{name}.{ext}", dpi=110, metadata={"CreationDate": None} if ext == "pdf" else None)


def control_spec(problem: str, algo: str, preset: str, seed: int, overrides: dict, profile) -> RunSpec:
    """A RunSpec of ``profile``'s budget (a profiles.Profile)."""
    return RunSpec(problem=problem, algo=algo, preset=preset, seed=seed, steps=profile.steps,
                   eval_every=profile.eval_every, eval_episodes=profile.eval_episodes,
                   best_retest_episodes=profile.best_retest_episodes, profile=profile.name, overrides=overrides)
