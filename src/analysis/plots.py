"""What every figure shares: one colour and one marker per algorithm (ALGORITHM_STYLES, used by Fig. 3, the
matched control and the notebooks), a cell's runs drawn as their mean with a percentile-bootstrap band
(draw_runs), titles wrapped to their panel, the legend under the panels, a PNG cut to its contents (png_bytes),
and the check that no text leaves its figure (texts_outside).

Why a bootstrap band and not a t-interval: a test return is bounded (InvertedPendulum's in [0, 1000]), and the
t-interval of an all-or-nothing cell (5 seeds at 0 or 1000) spans [-400, 1350], returns no run can have. The
percentile bootstrap interval of the mean is made of means of the seeds resampled, so at every test it lies
within the range of the seeds' returns, and so within the problem's bounds, whatever they are.
"""
from __future__ import annotations

import io
import textwrap
from typing import TYPE_CHECKING, Any, TypedDict

import numpy as np

from algorithms.names import ALGORITHM_NAMES
from analysis.runs_table import FIGURE_MIN_RUNS

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure


class Style(TypedDict):
    """How an algorithm's curve is drawn: matplotlib's keyword arguments of that name."""

    color: str
    marker: str


class ArmStyle(Style):
    """A control arm's: also its line style (a matplotlib format string)."""

    linestyle: str


ALGORITHM_STYLES: dict[str, Style] = {
    "pdrac": {"color": "tab:red", "marker": "o"}, "rac": {"color": "tab:blue", "marker": "s"},
    "ars": {"color": "tab:green", "marker": "^"}, "ppo_linear": {"color": "tab:purple", "marker": "v"}}
"""Algorithm id -> its colour and marker in every figure (the markers tell apart curves that coincide, e.g. three
algorithms at InvertedPendulum's 1000)."""
ALGORITHM_COLOURS = {algo: style["color"] for algo, style in ALGORITHM_STYLES.items()}
OTHER_STYLE: Style = {"color": "0.2", "marker": "x"}
"""An algorithm without an entry above (a new one is drawn, in black, rather than dropped)."""
assert set(ALGORITHM_STYLES) == set(ALGORITHM_NAMES)

CONTROL_ARM_STYLES: dict[str, ArmStyle] = {"pdrac": {**ALGORITHM_STYLES["pdrac"], "linestyle": "-"},
                      "rac": {**ALGORITHM_STYLES["rac"], "linestyle": "-"},
                      "rac_matched": {"color": "tab:cyan", "marker": "D", "linestyle": "--"},
                      "rac_matched_sqrt_k": {"color": "tab:gray", "marker": "x", "linestyle": "-."}}
"""The control experiments' arms (matched_control.py, mujoco_control.py) -> colour, marker, line style: PD-RAC and
RAC as in every figure; the RAC arms with PD-RAC's step sizes in colours no algorithm has, dashed and dash-dotted
(the legends say so)."""

BOOTSTRAP_RESAMPLES = 2000
BOOTSTRAP_SEED = 0
"""The band's resamples are drawn from a fixed generator: the same runs give the same figure, to the byte."""
MARKERS_PER_CURVE = 8


def algorithm_style(algo: str) -> Style:
    return ALGORITHM_STYLES.get(algo, OTHER_STYLE)


def mean_and_band(curves: np.ndarray, level: float = 0.95) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean over runs (axis 0) and the percentile-bootstrap ``level`` interval of the mean per test (the seeds
    resampled with replacement, BOOTSTRAP_RESAMPLES times, from a fixed generator); with one run, the run. Each
    bound is a mean of seeds, so it lies within the seeds' range at that test (module docstring)."""
    curves = np.asarray(curves, float)
    mean = curves.mean(axis=0)
    n = len(curves)
    if n < 2:
        return mean, mean, mean
    weights = np.random.default_rng(BOOTSTRAP_SEED).multinomial(n, np.full(n, 1.0 / n), BOOTSTRAP_RESAMPLES) / n
    means = weights @ curves
    low, high = np.percentile(means, [100 * (1 - level) / 2, 100 * (1 + level) / 2], axis=0)
    return mean, np.clip(low, curves.min(axis=0), mean), np.clip(high, mean, curves.max(axis=0))


def draw_runs(ax: Axes, x: np.ndarray, curves: np.ndarray, style: Style, linestyle: str = "-", gid: str = "",
              stagger: int = 0, lw: float = 1.3) -> None:
    """The mean of ``curves`` (runs x tests) in ``style`` (colour, marker every 1/MARKERS_PER_CURVE of the curve,
    shifted by ``stagger`` so that coinciding curves show each marker) with its 95% bootstrap band shaded
    (mean_and_band); with fewer than FIGURE_MIN_RUNS runs, the seeds themselves as thin lines instead of a band.
    The artists get gids "mean <gid>", "band <gid>" and "seed <gid>" (what the tests count)."""
    mean, low, high = mean_and_band(curves)
    every = max(1, len(x) // MARKERS_PER_CURVE)
    line, = ax.plot(x, mean, linestyle, color=style["color"], marker=style["marker"], ms=4.5, mfc="none", lw=lw,
                    markevery=(min(len(x) - 1, (stagger % 4) * every // 4 + every // 8), every), zorder=3)
    line.set_gid(f"mean {gid}")
    if len(curves) >= FIGURE_MIN_RUNS:
        ax.fill_between(x, low, high, color=style["color"], alpha=0.15, lw=0, zorder=1).set_gid(f"band {gid}")
        return
    for curve in curves:
        ax.plot(x, curve, linestyle, color=style["color"], lw=0.5, alpha=0.4, zorder=2)[0].set_gid(f"seed {gid}")


def training_axes(ax: Axes, steps: int) -> None:
    """A learning-curve panel's axes over a run of ``steps`` samples: 2% margins, "training samples" in engineering
    notation (100k, 5M: full numbers collide), "test return", a light grid."""
    from matplotlib.ticker import EngFormatter

    ax.set_xlim(-0.02 * steps, steps * 1.02)
    ax.set_xlabel("training samples")
    ax.set_ylabel("test return")
    ax.xaxis.set_major_formatter(EngFormatter(sep=""))
    ax.grid(alpha=0.3)


def seeds_range(counts: list[int]) -> str:
    """'5 seeds' or '5-10 seeds' for a panel's curves."""
    low, high = min(counts), max(counts)
    return f"{low} seed{'s' * (high != 1)}" if low == high else f"{low}-{high} seeds"


def panel_title(ax: Axes, text: str, width: int = 48, fontsize: float = 9.5) -> None:
    """A panel's title wrapped to ``width`` characters, so that it stays within its panel."""
    ax.set_title("\n".join(textwrap.wrap(text, width)), fontsize=fontsize)


def caption(fig: Figure, text: str, fontsize: float = 9) -> float:
    """The figure's caption on top, wrapped to the figure's width; the share of the figure's height it takes
    (the top of the panels' tight_layout rect is 1 minus it)."""
    width = int(fig.get_figwidth() * 72 / (fontsize * 0.55))
    lines = textwrap.wrap(text, width)
    fig.suptitle("\n".join(lines), fontsize=fontsize)
    return (0.05 + len(lines) * fontsize * 1.25 / 72) / fig.get_figheight()


def legend_below(fig: Figure, entries: dict[str, Any], ncol: int = 6) -> None:
    """One legend for the whole figure, under the panels (so it covers no curve and no marker)."""
    fig.legend(list(entries.values()), list(entries.keys()), loc="lower center", ncol=min(len(entries), ncol),
               fontsize=8, frameon=False)


def png_bytes(fig: Figure, dpi: int = 100) -> bytes:
    """The figure as PNG bytes, cut to its contents (bbox_inches="tight": no label cut off at the canvas edge)."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi, bbox_inches="tight", pad_inches=0.1)
    return buffer.getvalue()


def texts_outside(fig: Figure, tolerance: float = 1.0) -> list[str]:
    """The visible texts of ``fig`` (titles, labels, tick labels, legends, captions) whose box leaves the canvas
    by more than ``tolerance`` pixels: what a saved figure would cut off."""
    from matplotlib.text import Text

    renderer = fig.canvas.get_renderer()       # type: ignore[attr-defined]  # Agg canvases have one
    width, height = fig.canvas.get_width_height()
    undrawn: set[int] = set()                     # the labels of ticks beyond an axis's limits are not drawn
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            low, high = sorted(axis.get_view_interval())
            for tick in [*axis.get_major_ticks(), *axis.get_minor_ticks()]:
                if not low - 1e-9 * abs(high - low) <= tick.get_loc() <= high + 1e-9 * abs(high - low):
                    undrawn.update((id(tick.label1), id(tick.label2)))
    out = []
    for text in fig.findobj(Text):
        if not text.get_visible() or not text.get_text().strip() or id(text) in undrawn:
            continue
        if text.axes is not None and not text.axes.get_visible():
            continue
        box = text.get_window_extent(renderer)
        if box.x0 < -tolerance or box.y0 < -tolerance or box.x1 > width + tolerance or box.y1 > height + tolerance:
            out.append(text.get_text())
    return out
