"""How the figures draw a cell's runs: a mean with its 95% t-interval, or the seeds themselves where the band would
leave their range (draw_runs), and the legend under the panels. Fig. 3 and the matched control share them.
"""
from __future__ import annotations

import numpy as np

from analysis import stats
from analysis.runs_table import FIGURE_MIN_RUNS


def mean_and_ci(curves: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean over runs (axis 0) and the 95% t-interval of the mean, per test."""
    mean = curves.mean(axis=0)
    if len(curves) < 2:
        return mean, mean, mean
    half = stats.t_half_width(curves.std(axis=0, ddof=1), len(curves))
    return mean, mean - half, mean + half


BAND_OVERSHOOT = 0.05
"""A band that leaves the seeds' range by more than this share of that range is not drawn (draw_runs)."""


def band_leaves_the_seeds(curves: np.ndarray, low: np.ndarray, high: np.ndarray) -> bool:
    """True when the t-interval of the mean leaves the range of returns the seeds reach over the whole curve by
    more than BAND_OVERSHOOT of that range: the mark of an all-or-nothing cell (InvertedPendulum: 5 seeds at 0
    or 1000 give [-400, 1350]), whose band would show returns no run has."""
    floor, ceiling = curves.min(), curves.max()
    overshoot = max(float(floor - low.min()), float(high.max() - ceiling), 0.0)
    return overshoot > BAND_OVERSHOOT * max(float(ceiling - floor), 1e-12)


def draw_runs(ax, x: np.ndarray, curves: np.ndarray, colour: str, style: str = "-") -> bool:
    """The mean of `curves` (runs x tests) with its 95% t-interval shaded, or, where there are fewer than
    FIGURE_MIN_RUNS runs or that band would leave the range of the seeds (band_leaves_the_seeds), the seeds
    themselves as thin lines; nothing is clipped. True when a band was replaced because it left the seeds'
    range (what a caption must say)."""
    mean, low, high = mean_and_ci(curves)
    ax.plot(x, mean, style, color=colour, lw=1.5)
    enough = len(curves) >= FIGURE_MIN_RUNS
    if enough and not band_leaves_the_seeds(curves, low, high):
        ax.fill_between(x, low, high, color=colour, alpha=0.15, lw=0)
        return False
    for curve in curves:
        ax.plot(x, curve, style, color=colour, lw=0.5, alpha=0.35)
    return enough


def seeds_range(counts: list[int]) -> str:
    """'5 seeds' or '5-10 seeds' for a panel's curves."""
    low, high = min(counts), max(counts)
    return f"{low} seed{'s' * (high != 1)}" if low == high else f"{low}-{high} seeds"


def legend_below(fig, entries: dict) -> None:
    """One legend for the whole figure, under the panels (so it covers no curve and no marker)."""
    fig.legend(list(entries.values()), list(entries.keys()), loc="lower center", ncol=min(len(entries), 6),
               fontsize=8, frameon=False)
