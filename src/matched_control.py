"""Sec. VI-A, issue 11 B: the matched-settings control. Does PD-RAC beat RAC when both get the same step sizes?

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
setting, PD-RAC against each RAC arm: Welch's t-test, Holm-corrected over all comparisons, Mann-Whitney U,
the paired (by seed) mean difference, and an equivalence test (TOST) within 10% of PD-RAC's mean in that
setting (the paper's values are 5M-sample scores, out of scale at a short budget).

    python src/matched_control.py                 # train missing runs (2 workers), then table and figure
    python src/matched_control.py --no-train      # table and figure from the committed runs only
    python src/matched_control.py --profile claims --no-train   # the campaign's 5M runs of the matched arm
"""
from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass

import numpy as np

from campaign import PROBLEMS as CAMPAIGN_PROBLEMS
from controls import (add_arguments, budget_spec, checked_seeds, finals, load_or_explain, mean_ci, paired_difference,
                      save_figure, train_missing)
from experiment import RunSpec, resolve_config
from fig3_curves import mean_and_ci
from names import PROBLEM_NAMES
from presets import preset_values
from profiles import CAMPAIGN_PROFILE, PROFILES
from results import publish
from stats import ALPHA, EQUIVALENCE_MARGIN, compare, holm, minimum_detectable_difference, tost

PRESET = "authors"
ARMS = {
    "pdrac": "PD-RAC, its own step sizes",
    "rac": "RAC, its own step sizes",
    "rac_matched": "RAC, PD-RAC's alpha and beta",
    "rac_matched_sqrt_k": "RAC, PD-RAC's alpha and beta/sqrt(K)",
}
"""Arm id -> label; the first arm is PD-RAC, the others the RAC arms it is compared with."""
COLOURS = {"pdrac": "tab:red", "rac": "tab:blue", "rac_matched": "tab:green", "rac_matched_sqrt_k": "tab:olive"}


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


def comparisons(loaded: dict, settings: tuple[Setting, ...]) -> list[dict]:
    """PD-RAC against each RAC arm in each setting, Holm-corrected over every comparison made."""
    rows = []
    for setting in settings:
        ours = loaded.get((setting, "pdrac"), [])
        for arm in list(ARMS)[1:]:
            theirs = loaded.get((setting, arm), [])
            if len(ours) < 2 or len(theirs) < 2:
                continue
            a, b = finals(ours), finals(theirs)
            margin = EQUIVALENCE_MARGIN * abs(float(np.mean(a)))      # 10% of PD-RAC's own level here
            pairs, paired_mean, *paired_ci = paired_difference(ours, theirs)
            rows.append({"setting": setting, "arm": arm, **compare(a, b), "margin": margin,
                         "p_tost": tost(a, b, margin) if np.isfinite(margin) else float("nan"),
                         "mdd": minimum_detectable_difference(a, b), "n": (len(a), len(b)),
                         "pairs": pairs, "paired_mean": paired_mean, "paired_ci": paired_ci})
    for row, adjusted in zip(rows, holm([r["p_welch"] for r in rows])):
        row["p_holm"] = adjusted
        row["outcome"] = outcome(row)
    return rows


def outcome(row: dict) -> str:
    """One comparison's reading: equivalent (TOST p < ALPHA: the difference is shown to lie within the margin, even
    if Welch's test finds it), else PD-RAC ahead / RAC ahead (Holm p < ALPHA), else inconclusive."""
    if row["p_tost"] < ALPHA:
        return "equivalent"
    if row["p_holm"] < ALPHA:
        return "PD-RAC ahead" if row["diff"] > 0 else "RAC ahead"
    return "inconclusive"


NOT_TESTABLE = "not testable: no setting has 2 or more runs of both arms"
"""A verdict's answer when its arm has no data (report.py leaves such lines out of REPORT.md's 5M bullets)."""


def verdict(rows: list[dict], arm: str, question: str) -> str:
    """A one-line answer to ``question`` from the comparisons of PD-RAC with ``arm`` over the settings."""
    mine = [r for r in rows if r["arm"] == arm]
    if not mine:
        return f"{question} {NOT_TESTABLE}"
    counts = {k: [r["setting"].label for r in mine if r["outcome"] == k]
              for k in ("PD-RAC ahead", "RAC ahead", "equivalent", "inconclusive")}
    detail = "; ".join(f"{k} in {len(v)} ({', '.join(v)})" for k, v in counts.items() if v)
    n = len(mine)
    if len(counts["PD-RAC ahead"]) == n:
        answer = "yes"
    elif not counts["PD-RAC ahead"]:
        answer = "no" if not counts["inconclusive"] else "not shown"
    else:
        answer = "in part"
    if counts["inconclusive"]:
        mdd = ", ".join(f"{r['mdd']:.3g}" for r in mine if r["outcome"] == "inconclusive")
        detail += f"; minimum detectable difference there: {mdd}"
    return f"{question} **{answer}**: of {n} settings, {detail}"


QUESTIONS = {"rac_matched": "Does PD-RAC beat RAC when both get the same step sizes (PD-RAC's)?",
             "rac": "Does PD-RAC beat RAC as the authors ran them (each with its own step sizes)?",
             "rac_matched_sqrt_k": "Does PD-RAC beat RAC with PD-RAC's alpha and beta/sqrt(K)?"}
"""RAC arm -> the question its comparisons with PD-RAC answer, in the verdict's order."""


def verdict_lines(rows: list[dict], arms) -> list[str]:
    """The verdicts on the questions of the RAC arms among ``arms``."""
    return [verdict(rows, arm, question) for arm, question in QUESTIONS.items() if arm in arms]


def _fmt(x: float, digits: int = 1) -> str:
    return "-" if x is None or not np.isfinite(x) else f"{x:.{digits}f}"


def output_name(profile: str) -> str:
    """The table's and the figure's file name without extension: the control profile's, or one per other profile."""
    return "matched_control" + ("" if profile == "control" else f"_{profile}")


def build(loaded: dict, rows: list[dict], profile: str, seeds: list[int], command: str) -> str:
    budget = PROFILES[profile]
    runs = [r for group in loaded.values() for r in group]
    versions = runs[0].meta["versions"] if runs else {}
    lines = ["# The matched-settings control: PD-RAC against RAC at equal step sizes", "",
             f"Generated by `{command}` (with `--no-train`: from the committed runs only) from the run folders of "
             f"profile `{budget.name}` ({budget.steps:,} samples "
             f"per run, a {budget.eval_episodes}-episode test every {budget.eval_every:,}, final performance = mean of "
             f"the last 100 test episodes; seeds {seeds[0]}-{seeds[-1]} asked for, paired by seed; "
             f"{len(runs)} runs found); `authors` preset, whose schedules decay over 5M samples, so each run is the "
             "first part of a 5M run. "
             + ("This is the paper's budget, not its 30 runs." if budget.steps >= 5_000_000 else
                "NOT the paper's 5M-sample budget: a short-budget experiment.")
             + (f" numpy {versions.get('numpy')}, gymnasium {versions.get('gymnasium')}, pybullet "
                f"{versions.get('pybullet')}." if versions else ""), "",
             "## Verdict", ""]
    lines += [f"- {line}" for line in verdict_lines(rows, profile_arms(profile))]
    lines += ["", f"Reading: *equivalent* = TOST p < {ALPHA} for a difference within ±{EQUIVALENCE_MARGIN:.0%} of "
              "the PD-RAC arm's mean in the setting (a difference shown to be that small is no lead, even where "
              "Welch's test finds it); otherwise *PD-RAC ahead* / *RAC ahead* = Welch's t-test, Holm-corrected over "
              f"the {len(rows)} comparisons, p < {ALPHA}; otherwise *inconclusive*, with the minimum detectable "
              "difference (Welch, power 0.8) at these n.", "",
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
            retest_text = _fmt(np.nanmean(retest)) if np.isfinite(retest).any() else "-"
            lines.append(f"| {setting.label} | {label} | {config['alpha']:.3g} | {config['beta']:.3g} | {len(group)} | "
                         f"{_fmt(mean)} ± {_fmt(std)} | [{_fmt(low)}, {_fmt(high)}] | {retest_text} "
                         f"| {', '.join(f'{v:.0f}' for v in values)} |")
    lines += ["", "## PD-RAC against each RAC arm", "",
              "| setting | PD-RAC vs | mean difference | paired difference [95% CI] (pairs) | Welch p | Holm p | "
              "Mann-Whitney p | TOST p (margin) | reading |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        low, high = r["paired_ci"]
        lines.append(f"| {r['setting'].label} | {ARMS[r['arm']]} | {r['diff']:+.1f} | {r['paired_mean']:+.1f} "
                     f"[{_fmt(low)}, {_fmt(high)}] ({r['pairs']}) | {r['p_welch']:.3g} | {r['p_holm']:.3g} | "
                     f"{r['p_mwu']:.3g} | {r['p_tost']:.3g} (±{r['margin']:.3g}) | {r['outcome']} |")
    lines += ["", f"Figure: paper/figures/{output_name(profile)}.png (test return of the current policy, mean over "
              "seeds with its 95% t-interval)."]
    return "\n".join(lines) + "\n"


def make_figure(loaded: dict, profile: str):
    import matplotlib.pyplot as plt

    settings = profile_settings(profile)
    fig, axes = plt.subplots(2, 3, figsize=(15, 8.5))
    for ax in axes.ravel()[len(settings):]:
        ax.set_visible(False)
    for ax, setting in zip(axes.ravel(), settings):
        for arm, label in ARMS.items():
            group = loaded.get((setting, arm), [])
            if not group:
                continue
            n_tests = min(len(r.samples) for r in group)
            mean, low, high = mean_and_ci(np.array([r.eval_return_mean[:n_tests] for r in group]))
            x = group[0].samples[:n_tests]
            ax.plot(x, mean, color=COLOURS[arm], lw=1.5, label=f"{label} ({len(group)} runs)")
            ax.fill_between(x, low, high, color=COLOURS[arm], alpha=0.15, lw=0)
        ax.set_title(setting.label, fontsize=10)
        ax.set_xlabel("training samples")
        ax.set_ylabel("test return")
        ax.grid(alpha=0.3)
        if ax.lines:
            ax.legend(fontsize=7, loc="best")
    budget = PROFILES[profile]
    fig.suptitle(f"Matched-settings control, authors preset, profile {budget.name} ({budget.steps:,} samples per run): "
                 "current policy's test return, mean over seeds and 95% CI", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    return fig


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--profile", default="control", choices=["control", CAMPAIGN_PROFILE],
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
    publish(build(loaded, comparisons(loaded, profile_settings(args.profile)), args.profile, seeds, command),
            args.out_dir / "tables" / f"{output_name(args.profile)}.md")
    import matplotlib
    matplotlib.use("Agg")
    save_figure(make_figure(loaded, args.profile), args.out_dir / "figures", output_name(args.profile))
    return 0


if __name__ == "__main__":
    sys.exit(main())
