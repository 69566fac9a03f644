"""Sec. VI-A, Fig. 3: learning curves from data/, one panel per problem.

x = training samples, y = test return (5 deterministic episodes per test); for every algorithm (and
preset) the mean over runs with a shaded 95% t-interval; the best-so-far curve (the score of "the
best policy learned so far", Sec. V-C) as a thin dotted second variant; the paper's final Table II
value as a marker at 5M samples when the x-range reaches it. Reads data/ only.

    python src/fig3_curves.py                     # paper/figures/fig3.png and .pdf, and fig3_claims.png and .pdf
    python src/fig3_curves.py --profile quick     # only one profile's runs, as fig3.png and .pdf

Without --profile each (problem, algorithm, preset) is drawn from its longest runs only (the largest
profile present), so that one panel does not mix budgets; and when the claims campaign (src/campaign.py) has
complete runs, fig3_claims shows them alone: Fig. 3 over the paper's 5M samples, with the seeds each curve
has (each panel's title says). Where a curve's t-interval would leave the range its seeds span (an
all-or-nothing cell such as InvertedPendulum's) the seeds are drawn instead of the band (draw_runs).
"""
from __future__ import annotations

import argparse
import sys
import textwrap
from pathlib import Path

import numpy as np

from algorithms.names import ALGORITHM_NAMES, PROBLEM_NAMES
from analysis.plots import BAND_OVERSHOOT, draw_runs, legend_below, seeds_range
from analysis.runs_table import (
    FIGURE_MIN_RUNS,
    add_data_arguments,
    describe_groups,
    group_runs,
    largest_groups,
    load_runs_reporting,
    no_runs_message,
    read_paper_table2,
)
from runs.paths import REPO_ROOT
from runs.profiles import CAMPAIGN_PROFILE

COLOURS = {"pdrac": "tab:red", "rac": "tab:blue", "ars": "tab:green", "ppo_linear": "tab:purple"}
PRESET_STYLES = {"paper": "-", "authors": "--"}


def make_figure(groups: dict, paper: dict, title: str = "Fig. 3 from our runs"):
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    fig, axes = plt.subplots(2, 3, figsize=(15, 9))
    entries, seed_panels = {}, []
    for ax, problem in zip(axes.ravel(), PROBLEM_NAMES):
        reaches_5m, counts = False, []
        for (prob, algo, preset, _profile, _steps), group in groups.items():
            if prob != problem:
                continue
            n_tests = min(len(r.samples) for r in group)
            x = group[0].samples[:n_tests]
            current = np.array([r.eval_return_mean[:n_tests] for r in group])
            best = np.array([r.best_return_mean[:n_tests] for r in group])
            colour, style = COLOURS.get(algo, "k"), PRESET_STYLES.get(preset, ":")
            if draw_runs(ax, x, current, colour, style):
                seed_panels.append(PROBLEM_NAMES[problem])
            ax.plot(x, best.mean(axis=0), ":", color=colour, lw=0.9)
            entries.setdefault(f"{ALGORITHM_NAMES.get(algo, algo)} ({preset})",
                               Line2D([], [], color=colour, ls=style, lw=1.5))
            counts.append(len(group))
            reaches_5m |= x[-1] >= 5_000_000
        if reaches_5m:
            for algo in ALGORITHM_NAMES:
                if (algo, problem) in paper:
                    ax.plot(5_000_000, paper[(algo, problem)][0], "D", color=COLOURS[algo], ms=6, mfc="none")
                    entries.setdefault("the paper's Table II", Line2D([], [], marker="D", color="0.3", ls="",
                                                                      mfc="none"))
        ax.set_title(PROBLEM_NAMES[problem] + (f" ({seeds_range(counts)} per curve)" if counts else ""),
                     fontsize=10)
        ax.set_xlabel("training samples")
        ax.set_ylabel("test return")
        ax.grid(alpha=0.3)
        if not ax.lines:
            ax.text(0.5, 0.5, "no runs", transform=ax.transAxes, ha="center", va="center", color="0.5")
    entries["best-so-far policy"] = Line2D([], [], color="0.3", ls=":", lw=0.9)
    legend_below(fig, entries)
    seeds_note = (f" Thin lines: every seed, where the band would leave the seeds' range by more than "
                  f"{BAND_OVERSHOOT:.0%} of it ({', '.join(sorted(set(seed_panels)))})."
                  if seed_panels else "")
    caption = (f"{title}: {describe_groups(groups)}. Solid/dashed = current policy (mean; shaded: 95% t-interval "
               f"where a curve has {FIGURE_MIN_RUNS} or more runs, else thin lines per seed); dotted = best-so-far "
               f"policy; diamonds = the paper's Table II at 5M samples.{seeds_note}")
    fig.suptitle("\n".join(textwrap.wrap(caption, 200)), fontsize=9)
    fig.tight_layout(rect=(0, 0.05, 1, 0.95))
    return fig


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    add_data_arguments(parser)
    parser.add_argument("--out-dir", type=Path, default=REPO_ROOT / "paper" / "figures")
    args = parser.parse_args(argv)
    all_groups = group_runs(load_runs_reporting(args.data, args.profile, args.skip_bad_runs))
    groups = largest_groups(all_groups)
    if not groups:
        print(no_runs_message(args.data, args.profile), file=sys.stderr)
        return 1
    import matplotlib
    matplotlib.use("Agg")
    paper = read_paper_table2()
    figures = {"fig3": make_figure(groups, paper)}
    campaign_groups = {k: g for k, g in all_groups.items() if k.profile == CAMPAIGN_PROFILE}
    if args.profile is None and campaign_groups:
        figures["fig3_claims"] = make_figure(campaign_groups, paper, f"Fig. 3 at the paper's budget (profile "
                                             f"{CAMPAIGN_PROFILE})")
    args.out_dir.mkdir(parents=True, exist_ok=True)
    for name, fig in figures.items():
        for ext in ("png", "pdf"):
            fig.savefig(args.out_dir / f"{name}.{ext}", dpi=120,
                        metadata={"CreationDate": None} if ext == "pdf" else None)
    print(f"wrote {args.out_dir / 'fig3.png'} and .pdf ({sum(len(g) for g in groups.values())} runs: "
          f"{describe_groups(groups)})")
    if "fig3_claims" in figures:
        print(f"wrote {args.out_dir / 'fig3_claims.png'} and .pdf "
              f"({describe_groups(campaign_groups)})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
