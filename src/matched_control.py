"""Sec. VI-A: the matched-settings control. Does PD-RAC beat RAC when both get the same step sizes?

Table I says PD-RAC and RAC share their settings; in the authors' code PD-RAC's critic and actor step sizes
are 6x RAC's on the Bullet problems and 2x on the Gym ones (paper/authors_code.md). This experiment separates
the two causes of the paper's PD-RAC-over-RAC gap, four arms under the ``authors`` preset:

  * ``pdrac``              PD-RAC as the authors ran it (its alpha, beta; the windowed Adam rule, rho, K);
  * ``rac``                RAC as the authors ran it (its own, smaller alpha and beta);
  * ``rac_matched``        RAC with PD-RAC's alpha and beta;
  * ``rac_matched_sqrt_k`` RAC with PD-RAC's alpha and beta / sqrt(K) (an Adam step on a K-sample mean moves
                           like RAC-Adam with a step between beta / sqrt(K) and beta / K; derivations.py).

Settings: the authors' code as it ran (no terminal mask) on InvertedPendulum, InvertedDoublePendulum,
InvertedPendulumSwingup and LunarLander, and with the terminal mask restored on InvertedPendulum and
InvertedDoublePendulum. Runs of the ``control`` profile (profiles.py: the medium budget, seeds 0-9, paired
by seed); with the authors' 5M-sample schedule horizon a short run is the first part of a 5M run. With
``--profile claims``: the campaign's 5M runs (campaign.py), which have the first three arms, without the
mask, on each of the campaign's problems (MountainCar's too). Per
setting, PD-RAC against each RAC arm by src/analysis/claims.py's rules: Welch's t-test, Holm within the arm's settings,
Mann-Whitney U, the paired (by seed) mean difference, and an equivalence test (TOST) within judging.equivalence_margin
(at a short budget 10% of PD-RAC's mean in that setting, the paper's values being 5M-sample scores; with
``--profile claims`` the claims' 5M margin). The verdicts and numbers are
also written as data (tables/matched_control*.json), which report.py reads.

    python src/matched_control.py                 # train missing runs (2 workers), then table and figure
    python src/matched_control.py --no-train      # table and figure from the committed runs only
    python src/matched_control.py --profile claims --no-train   # the campaign's 5M runs of the matched arm
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from algorithms.names import PROBLEM_NAMES
from algorithms.presets import preset_values
from analysis.campaign_plan import PROBLEMS as CAMPAIGN_PROBLEMS
from analysis.claims import Claim, claim_status, json_safe
from analysis.control_runs import (
    add_arguments,
    budget_spec,
    checked_seeds,
    finals,
    load_or_explain,
    mean_ci,
    paired_difference,
    save_figure,
    train_missing,
)
from analysis.judging import (
    COMPARISON_STATUSES,
    UNDECIDED,
    adjust_family,
    compare_arms,
    equivalence_margin,
    is_paper_budget,
    margin_rule,
)
from analysis.plots import (
    CONTROL_ARM_STYLES,
    caption,
    draw_runs,
    legend_below,
    mean_and_band,
    panel_title,
    seeds_range,
)
from analysis.records import ClaimStatus, ControlStatement, PairedComparison
from analysis.render import number
from analysis.render_causes import control_line
from analysis.runs_table import Run, publish, read_paper_table2
from analysis.stats import ALPHA, EQUIVALENCE_MARGIN
from runs.experiment import RunSpec, resolve_config
from runs.profiles import CAMPAIGN_PROFILE, PROFILES

PRESET = "authors"
PAPER = read_paper_table2()
"""The paper's Table II, for the equivalence margin at the paper's budget."""
ARMS = {
    "pdrac": "PD-RAC, its own step sizes",
    "rac": "RAC, its own step sizes",
    "rac_matched": "RAC, PD-RAC's alpha and beta",
    "rac_matched_sqrt_k": "RAC, PD-RAC's alpha and beta/sqrt(K)",
}
"""Arm id -> label; the first arm is PD-RAC, the others the RAC arms it is compared with."""


@dataclass(frozen=True)
class Setting:
    """One problem, with the authors' code as it ran (no terminal mask) or with the mask restored."""

    problem: str
    mask_restored: bool

    @property
    def label(self) -> str:
        return PROBLEM_NAMES[self.problem] + (", terminal mask restored" if self.mask_restored else "")


SETTINGS = (*(Setting(p, False) for p in ("inverted_pendulum", "inverted_double_pendulum",
                                            "inverted_pendulum_swingup", "lunar_lander")),
            *(Setting(p, True) for p in ("inverted_pendulum", "inverted_double_pendulum")))
"""The control profile's settings."""
CAMPAIGN_SETTINGS = tuple(Setting(p, False) for p in CAMPAIGN_PROBLEMS)
"""The claims profile's: campaign.py runs the matched RAC on each of its problems, without the mask restored."""
CAMPAIGN_ARMS = ("pdrac", "rac", "rac_matched")
"""The arms campaign.py runs (not beta / sqrt(K))."""


def profile_settings(profile: str) -> tuple[Setting, ...]:
    """The settings whose runs a profile has: the campaign's for the claims profile, else the control's."""
    return CAMPAIGN_SETTINGS if profile == CAMPAIGN_PROFILE else SETTINGS


def profile_arms(profile: str) -> tuple[str, ...]:
    """The arms whose runs a profile has: the campaign's for the claims profile, else all four."""
    return CAMPAIGN_ARMS if profile == CAMPAIGN_PROFILE else tuple(ARMS)


def arm_overrides(arm: str, setting: Setting) -> tuple[str, dict]:
    """(algorithm, config overrides) of an arm in a setting; beta / sqrt(K) is rounded to 3 digits."""
    if arm not in ARMS:
        raise ValueError(f"unknown arm {arm!r}; valid arms: {', '.join(ARMS)}")
    pdrac = preset_values(PRESET, setting.problem, "pdrac")
    overrides: dict = {}
    if arm == "rac_matched":
        overrides = {"alpha": pdrac["alpha"], "beta": pdrac["beta"]}
    elif arm == "rac_matched_sqrt_k":
        overrides = {"alpha": pdrac["alpha"], "beta": float(f"{pdrac['beta'] / math.sqrt(pdrac['K']):.3g}")}
    if setting.mask_restored:
        overrides["terminal_mask"] = True
    return ("pdrac" if arm == "pdrac" else "rac"), overrides


def control_spec(setting: Setting, arm: str, seed: int, profile: str = "control") -> RunSpec:
    algo, overrides = arm_overrides(arm, setting)
    spec = budget_spec(setting.problem, algo, PRESET, seed, overrides, PROFILES[profile])
    resolve_config(spec)
    return spec


def control_specs(seeds, profile: str = "control") -> dict[tuple[Setting, str], list[RunSpec]]:
    """(setting, arm) -> the runs of that cell, one per seed."""
    return {(setting, arm): [control_spec(setting, arm, seed, profile) for seed in seeds]
            for setting in profile_settings(profile) for arm in profile_arms(profile)}


def comparisons(loaded: dict[tuple[Setting, str], list[Run]], settings: tuple[Setting, ...],
                paper_budget: bool = False) -> list[PairedComparison]:
    """PD-RAC against each RAC arm in each setting, by claims.py's rules: Welch, Holm within each RAC arm's family
    of settings (its statement below is one claim), TOST within judging.equivalence_margin (at a short budget 10% of
    PD-RAC's own mean in the setting; at the paper's, as the claims are judged: the same data, the same margin);
    with the paired (by seed) mean difference."""
    rows: list[PairedComparison] = []
    for arm in list(ARMS)[1:]:
        family: list[PairedComparison] = []
        for setting in settings:
            ours, theirs = loaded.get((setting, "pdrac"), []), loaded.get((setting, arm), [])
            if len(ours) < 2 or len(theirs) < 2:
                continue
            a, b = finals(ours), finals(theirs)
            pairs, paired_mean, *paired_ci = paired_difference(ours, theirs)
            margin = equivalence_margin(PAPER, setting.problem, arm, a, paper_budget, directional=True)
            value = PAPER[("pdrac", setting.problem)][0] if ("pdrac", setting.problem) in PAPER else 0.0
            scale = value if paper_budget and value > 0 else None   # at 5M: MDD and difference also as a % of it
            family.append({"setting": setting.label, "arm": arm, "scale": scale, **compare_arms(a, b, margin),
                           "pairs": pairs, "paired_mean": paired_mean, "paired_ci": paired_ci})
        adjust_family(family, f"matched-control/{arm}")
        rows += family
    return rows


STATEMENTS = {"rac_matched": "PD-RAC beats RAC when both get the same step sizes (PD-RAC's)",
              "rac": "PD-RAC beats RAC as the authors ran them (each with its own step sizes)",
              "rac_matched_sqrt_k": "PD-RAC beats RAC with PD-RAC's alpha and beta/sqrt(K)"}
"""RAC arm -> the statement its comparisons with PD-RAC test (a directional claim: PD-RAC ahead in every setting)."""


def verdicts(rows: list[PairedComparison], arms: Iterable[str]) -> list[ControlStatement]:
    """Per RAC arm among ``arms`` its statement's status (claims.claim_status, directional) and its settings by
    comparison status, with the MDD of each undecided one (and as a % of the paper's PD-RAC value at 5M)."""
    statement = Claim(id="matched", brief="", section="", quote="", kind="directional", comparisons=())
    out: list[ControlStatement] = []
    for arm, text in STATEMENTS.items():
        if arm not in arms:
            continue
        mine = [r for r in rows if r["arm"] == arm]
        by_status = [(status, [r["setting"] for r in mine if r["status"] == status]) for status in COMPARISON_STATUSES
                     if any(r["status"] == status for r in mine)]
        out.append({"arm": arm, "statement": text,
                    "status": claim_status(statement, mine) if mine else ClaimStatus.NOT_TESTABLE,
                    "settings": by_status, "family_size": mine[0]["family"]["size"] if mine else 0,
                    "mdd": [(r["setting"], r["mdd"]) for r in mine if r["status"] == UNDECIDED],
                    "mdd_pct": [(r["setting"], pct) for r in mine
                                if r["status"] == UNDECIDED and (pct := r.get("mdd_pct")) is not None]})
    return out


def results_json(rows: list[PairedComparison], arms: Iterable[str], profile: str) -> str:
    """The control's verdicts and comparisons as data (report.py reads them; the .md is their rendering)."""
    record = {"profile": profile, "verdicts": verdicts(rows, arms), "comparisons": rows}
    return json.dumps(json_safe(record), indent=1, sort_keys=True, allow_nan=False) + "\n"


def output_name(profile: str) -> str:
    """The table's and the figure's file name without extension: the control profile's, or one per other profile."""
    return "matched_control" + ("" if profile == "control" else f"_{profile}")


def build(loaded: dict[tuple[Setting, str], list[Run]], rows: list[PairedComparison], profile: str, seeds: list[int],
          command: str) -> str:
    budget = PROFILES[profile]
    runs = [r for group in loaded.values() for r in group]
    versions = runs[0].meta["versions"] if runs else {}
    lines = ["# The matched-settings control: PD-RAC against RAC at equal step sizes", "",
             f"Generated by `{command}` (with `--no-train`: from the committed runs only) from the run folders of "
             f"profile `{budget.name}` ({budget.steps:,} samples "
             f"per run, a {budget.eval_episodes}-episode test every {budget.eval_every:,}, "
             f"{budget.final_performance_text}; seeds {seeds[0]}-{seeds[-1]} asked for, paired by seed; "
             f"{len(runs)} runs found); `authors` preset, whose schedules decay over 5M samples, so each run is the "
             "first part of a 5M run. "
             + ("This is the paper's budget, not its 30 runs." if is_paper_budget(budget.steps) else
                "NOT the paper's 5M-sample budget: a short-budget experiment.")
             + (f" numpy {versions.get('numpy')}, gymnasium {versions.get('gymnasium')}, pybullet "
                f"{versions.get('pybullet')}." if versions else ""), "",
             "## Verdict", ""]
    lines += [f"- {control_line(v)}" for v in verdicts(rows, profile_arms(profile))]
    lines += ["", "Reading (src/analysis/claims.py's rules, REPORT.md's opening): per setting PD-RAC is *ahead* / "
              f"*behind* the RAC arm at Holm p < {ALPHA} (Welch, Holm within the arm's settings), else *equivalent* "
              f"where TOST puts the difference within the margin ("
              f"{margin_rule(f'{EQUIVALENCE_MARGIN:.0%}', is_paper_budget(budget.steps))}, our PD-RAC being the "
              "setting's PD-RAC arm; TOST decides first), else *undecided*, with the minimum detectable "
              "difference (Welch, noncentral t, power 0.8) at the family's strictest Holm level; a statement is "
              "*supported* when PD-RAC is ahead in every setting, *not supported* when it is behind or equivalent "
              "in one.", "",
              "## Final performance per arm", "",
              "| setting | arm | alpha | beta | runs | mean ± std | 95% CI | best, re-tested | per seed |",
              "|---|---|---|---|---|---|---|---|---|"]
    for setting in profile_settings(profile):
        for arm in profile_arms(profile):
            label = ARMS[arm]
            group = loaded.get((setting, arm), [])
            if not group:
                lines.append(f"| {setting.label} | {label} | | | 0 | not run | | | |")
                continue
            values = finals(group)
            mean, low, high = mean_ci(values)
            std = float(np.std(values, ddof=1)) if len(values) > 1 else float("nan")
            retest = np.array([r.best_policy_retest for r in group])
            config = group[0].meta["config"]
            retest_text = number(np.nanmean(retest)) if np.isfinite(retest).any() else "-"
            lines.append(f"| {setting.label} | {label} | {config['alpha']:.3g} | {config['beta']:.3g} | {len(group)} | "
                         f"{number(mean)} ± {number(std)} | [{number(low)}, {number(high)}] | {retest_text} "
                         f"| {', '.join(f'{v:.0f}' for v in values)} |")
    lines += ["", "## PD-RAC against each RAC arm", "",
              "| setting | PD-RAC vs | mean difference | paired difference [95% CI] (pairs) | Welch p | Holm p | "
              "Mann-Whitney p | TOST p (margin) | reading |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        low, high = r["paired_ci"]
        lines.append(f"| {r['setting']} | {ARMS[r['arm']]} | {r['diff']:+.1f} | {r['paired_mean']:+.1f} "
                     f"[{number(low)}, {number(high)}] ({r['pairs']}) | {r['p']:.3g} | "
                     f"{r['p_holm'] if 'p_holm' in r else float('nan'):.3g} | {r['p_mann_whitney']:.3g} | "
                     f"{r['p_tost']:.3g} (±{r['margin']:.3g}) | {r['status']} |")
    lines += ["", f"Figure: paper/figures/{output_name(profile)}.png (the current policy's test return, mean over "
              "seeds with its 95% percentile bootstrap band; right of each panel's curves, the mean final performance "
              "of the table above with a 95% percentile bootstrap interval. A curve's last point is one test's "
              f"{budget.eval_episodes} episodes at {budget.steps:,} samples, the table's final performance the mean "
              f"of {min(100, budget.test_episodes)} test episodes, so the two differ where the curve still moves)."]
    if profile != "control":          # this page is not part of REPORT.md, which shows the control profile's figure
        lines += ["", f"![the matched-settings control, profile {profile}](../figures/{output_name(profile)}.png)"]
    return "\n".join(lines) + "\n"


ARM_LEGEND = {"pdrac": ARMS["pdrac"], "rac": ARMS["rac"],
              "rac_matched": ARMS["rac_matched"] + " (dashed, an arm of RAC)",
              "rac_matched_sqrt_k": ARMS["rac_matched_sqrt_k"] + " (dash-dot, an arm of RAC)"}


def make_figure(loaded: dict, profile: str):
    """Per setting, each arm's test return over training: the mean over seeds with its 95% percentile-bootstrap
    band (plots.draw_runs: within the seeds' returns, so within the problem's bounds); right of each panel's
    curves, each arm's final performance, the table's mean over seeds with its 95% percentile bootstrap interval
    (the table's t-interval can leave a bounded problem's range, InvertedPendulum's [0, 1000]): a
    different quantity from a curve's last point (one 5-episode test), which the caption says. One legend under
    the panels; the grid sized from the settings."""
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.ticker import EngFormatter

    settings = profile_settings(profile)
    budget = PROFILES[profile]
    ncols = min(3, len(settings))
    nrows = math.ceil(len(settings) / ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(5.4 * ncols, 3.6 * nrows + 1.8), squeeze=False)
    axes = axes.ravel()
    for ax in axes[len(settings):]:
        ax.set_visible(False)
    entries: dict[str, Line2D] = {}
    for ax, setting in zip(axes[:len(settings)], settings, strict=True):
        counts = []
        for k, arm in enumerate(ARMS):
            group = loaded.get((setting, arm), [])
            if not group:
                continue
            style = CONTROL_ARM_STYLES[arm]
            n_tests = min(len(r.samples) for r in group)
            x = group[0].samples[:n_tests]
            draw_runs(ax, x, np.array([r.eval_return_mean[:n_tests] for r in group]), style,
                      linestyle=style["linestyle"], gid=arm, stagger=k)
            mean, (low,), (high,) = mean_and_band(finals(group)[:, None])
            at = budget.steps * (1.03 + 0.025 * k)
            bar = ax.errorbar([at], mean, yerr=[[mean[0] - low], [high - mean[0]]],
                              color=style["color"], marker=style["marker"], ms=5, mfc="none", capsize=2, lw=1)
            bar.lines[0].set_gid(f"final {arm}")
            entries.setdefault(ARM_LEGEND[arm], Line2D([], [], color=style["color"], marker=style["marker"],
                                                       ls=style["linestyle"], mfc="none", lw=1.3))
            counts.append(len(group))
        ax.axvline(budget.steps * 1.015, color="0.6", lw=0.6, ls=":")
        ax.set_xlim(-0.02 * budget.steps, budget.steps * 1.13)
        panel_title(ax, setting.label + (f" ({seeds_range(counts)} per arm)" if counts else ""), width=60)
        ax.set_xlabel("training samples")
        ax.set_ylabel("test return")
        ax.xaxis.set_major_formatter(EngFormatter(sep=""))      # 100k, not 100000 (labels collide otherwise)
        ax.grid(alpha=0.3)
    entries["final performance: the table's mean, 95% bootstrap interval (right of the dotted line)"] = Line2D(
        [], [], color="0.3", marker="o", mfc="none", ls="")
    legend_below(fig, entries, ncol=3)
    top = caption(fig, f"Matched-settings control, authors preset, profile {budget.name} ({budget.steps:,} samples "
                  f"per run). Curves: the current policy's test return (one {budget.eval_episodes}-episode test every "
                  f"{budget.eval_every:,} samples), mean over seeds, shaded its 95% percentile bootstrap interval "
                  "(within the seeds' returns). Right of the dotted line: each arm's final performance, the table's "
                  f"mean over seeds ({budget.final_performance_text}) with a 95% percentile bootstrap interval, "
                  "which averages more tests than a curve's last point and so differs from it.", fontsize=9)
    fig.tight_layout(rect=(0, 0.7 / fig.get_figheight(), 1, 1 - top))
    return fig


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--profile", default="control", choices=["control", str(CAMPAIGN_PROFILE)],
                        help="budget: control (170k samples) or claims (the campaign's 5M runs; --no-train)")
    add_arguments(parser, "0-9", "tables/matched_control.md and figures/matched_control.png/.pdf")
    args = parser.parse_args(argv)
    try:
        seeds = checked_seeds(args)
        if args.profile == CAMPAIGN_PROFILE and not args.no_train:
            raise ValueError("the claims profile's runs are trained by src/campaign.py: use --no-train")
    except ValueError as err:
        parser.error(str(err))
    cells = control_specs(seeds, args.profile)
    if not args.no_train and not train_missing(cells, args, "matched-settings control", "matched_control.py"):
        return 1
    loaded = load_or_explain(cells, args.data, "the matched-settings control",
                             "python src/matched_control.py (or ./run_all.sh control)")
    if loaded is None:
        return 1
    command = "python src/matched_control.py" + ("" if args.profile == "control" else f" --profile {args.profile}")
    budget = PROFILES[args.profile]
    rows = comparisons(loaded, profile_settings(args.profile), paper_budget=is_paper_budget(budget.steps))
    tables = args.out_dir / "tables"
    publish(build(loaded, rows, args.profile, seeds, command), tables / f"{output_name(args.profile)}.md")
    (tables / f"{output_name(args.profile)}.json").write_text(results_json(rows, profile_arms(args.profile),
                                                                           args.profile))
    import matplotlib
    matplotlib.use("Agg")
    save_figure(make_figure(loaded, args.profile), args.out_dir / "figures", output_name(args.profile))
    return 0


if __name__ == "__main__":
    sys.exit(main())
