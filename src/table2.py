"""Sec. VI-B, Table II: final performance from our runs beside the paper's, with the statistics the paper
claims but does not show.

Per (problem, algorithm, preset, profile): runs, samples per run, final performance mean ± std over runs
(the paper's format; std with ddof = 1), a 95% t-interval of the mean, and the interquartile mean with a
95% percentile-bootstrap interval (scipy.stats.bootstrap, 2,000 resamples, seed 0), next to the paper's
Table II value. Significance of PD-RAC against each competitor per problem: Welch's t-test (alpha 0.05),
Holm-corrected over the 18 comparisons of a (preset, profile), and a Mann-Whitney U test as a
robustness check. Each claim of Sec. VI gets a verdict line. Reads data/ only.

    python src/table2.py                          # paper/tables/table2.md and table2.tex
    python src/table2.py --data DIR --profile quick
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np
from scipy import stats

from names import ALGORITHM_NAMES, PROBLEM_NAMES, REPO_ROOT
from results import (add_data_arguments, describe_groups, group_runs, is_paper_protocol, load_runs_reporting,
                     no_runs_message, publish, read_paper_table2)

ALPHA = 0.05
COMPETITORS = ("rac", "ars", "ppo_linear")


def cell_stats(values: np.ndarray) -> dict:
    """n, mean, std (ddof 1), 95% t-interval, IQM and its 95% bootstrap interval of one cell's runs."""
    values = np.asarray(values, dtype=float)
    n, mean = len(values), float(np.mean(values))
    std = float(np.std(values, ddof=1)) if n > 1 else 0.0
    half = float(stats.t.ppf(0.975, n - 1) * std / np.sqrt(n)) if n > 1 else float("nan")
    iqm = float(stats.trim_mean(values, 0.25))
    if n > 1 and np.ptp(values) > 0:
        boot = stats.bootstrap((values,), lambda x, axis: stats.trim_mean(x, 0.25, axis=axis), n_resamples=2000,
                               confidence_level=0.95, method="percentile", rng=np.random.default_rng(0))
        iqm_ci = (float(boot.confidence_interval.low), float(boot.confidence_interval.high))
    else:
        iqm_ci = (iqm, iqm) if n > 1 else (float("nan"), float("nan"))
    return {"n": n, "mean": mean, "std": std, "ci95": (mean - half, mean + half), "iqm": iqm, "iqm_ci": iqm_ci}


def zero_spread_test(values, printed_mean: float, paper_runs: int, decimals: int = 2) -> dict:
    """Do our runs refute a Table II entry "printed_mean ± 0.00" over ``paper_runs`` runs?

    Printed to ``decimals`` places, the entry says the paper's runs have a std below h = 0.5 * 10^-decimals and a
    mean within h of ``printed_mean``. By Samuelson's inequality no run then lies farther than h sqrt(n - 1) from
    the mean of its n (ddof 0; with ddof 1 the bound is h (n - 1) / sqrt(n), tighter), so none of the paper's runs
    lies farther than ``bound`` = h + h sqrt(paper_runs - 1) from ``printed_mean``. A run of ours beyond that lies
    beyond all of theirs. Were ours and theirs drawn alike (exchangeable), the chance that the k runs farthest from
    ``printed_mean`` among all of them are ours is C(n, k) / C(n + paper_runs, k): a rank test that assumes nothing
    about the distribution (ties only make it conservative). A single run off, even of a handful, can be chance.

    Returns n_off (our runs farther than bound), bound and p (1 when none is off)."""
    values = np.asarray(values, dtype=float)
    half_unit = 0.5 * 10.0 ** -decimals
    bound = half_unit * (1.0 + np.sqrt(paper_runs - 1))
    n, n_off = len(values), int(np.sum(np.abs(values - printed_mean) > bound))
    p = float(math.comb(n, n_off) / math.comb(n + paper_runs, n_off))
    return {"n_off": n_off, "bound": float(bound), "p": p}


def holm(p_values: list[float]) -> list[float]:
    """Holm-Bonferroni adjusted p-values, in the input order."""
    m = len(p_values)
    order = np.argsort(p_values, kind="stable")
    adjusted, running = np.empty(m), 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * p_values[i]))
        adjusted[i] = running
    return adjusted.tolist()


def compare(a: np.ndarray, b: np.ndarray) -> dict:
    """Welch's t-test and Mann-Whitney U of two groups; identical constant groups get p = 1."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if np.ptp(a) == 0 and np.ptp(b) == 0:
        p_welch = 1.0 if a[0] == b[0] else 0.0
    else:
        p_welch = float(stats.ttest_ind(a, b, equal_var=False).pvalue)
    p_mwu = float(stats.mannwhitneyu(a, b, alternative="two-sided").pvalue) if len(a) and len(b) else float("nan")
    return {"diff": float(np.mean(a) - np.mean(b)), "p_welch": p_welch, "p_mwu": p_mwu}


def comparisons(groups: dict, preset: str, profile: str, steps: int) -> list[dict]:
    """PD-RAC against each competitor on each problem, Holm-corrected over all comparisons made."""
    rows = []
    for problem in PROBLEM_NAMES:
        ours = groups.get((problem, "pdrac", preset, profile, steps))
        for other in COMPETITORS:
            theirs = groups.get((problem, other, preset, profile, steps))
            if ours and theirs and len(ours) > 1 and len(theirs) > 1:
                result = compare([r.final_performance for r in ours], [r.final_performance for r in theirs])
                rows.append({"problem": problem, "other": other, **result})
    for row, adjusted in zip(rows, holm([r["p_welch"] for r in rows])):
        row["p_holm"] = adjusted
        row["significant"] = adjusted < ALPHA
    return rows


EQUIVALENCE_MARGIN = 0.10
"""A claim of no difference is tested for equivalence within this fraction of the paper's PD-RAC value."""
POWER = 0.8
"""Power at which the minimum detectable difference is stated."""


def tost(a: np.ndarray, b: np.ndarray, margin: float) -> float:
    """p-value of Welch's two one-sided tests that |mean(a) - mean(b)| < margin (small p: equivalent)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    diff = float(np.mean(a) - np.mean(b))
    va, vb = np.var(a, ddof=1) / len(a), np.var(b, ddof=1) / len(b)
    se = float(np.sqrt(va + vb))
    if se == 0.0:
        return 0.0 if abs(diff) < margin else 1.0
    df = (va + vb) ** 2 / (va**2 / (len(a) - 1) + vb**2 / (len(b) - 1))
    p_lower = float(stats.t.sf((diff + margin) / se, df))        # H0: diff <= -margin
    p_upper = float(stats.t.cdf((diff - margin) / se, df))       # H0: diff >= +margin
    return max(p_lower, p_upper)


def minimum_detectable_difference(a: np.ndarray, b: np.ndarray, alpha: float = ALPHA, power: float = POWER) -> float:
    """The mean difference a two-sided Welch test at ``alpha`` detects with ``power`` at these sizes and spreads."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    va, vb = np.var(a, ddof=1) / len(a), np.var(b, ddof=1) / len(b)
    df = (va + vb) ** 2 / (va**2 / (len(a) - 1) + vb**2 / (len(b) - 1)) if va + vb > 0 else len(a) + len(b) - 2
    return float((stats.t.ppf(1 - alpha / 2, df) + stats.t.ppf(power, df)) * np.sqrt(va + vb))


def claim_verdicts(groups: dict, tests: list[dict], preset: str, profile: str, steps: int,
                   paper: dict | None = None) -> list[tuple[str, str]]:
    """(claim, verdict) for each claim of Sec. VI, from this (preset, profile, steps)'s data.

    A directional claim is *supported* only with the claimed direction at Holm-adjusted p < ALPHA, and *not
    supported* when a comparison goes significantly the other way; a claim of no difference is *supported*
    only by an equivalence test (TOST within EQUIVALENCE_MARGIN of the paper's value) and *not supported* by a
    significant difference. Anything else is *inconclusive*, stated with the minimum detectable difference
    (two-sided Welch at ALPHA, power POWER) at the runs' n.

    A lead needs no minimum size here, unlike matched_control.outcome (where a gap inside the margin reads
    *equivalent*): the paper's own leads on Mountain Car are gaps of 2-3% at a spread of 0.07 (92.79 against
    91.10 and 90.19), which a 10% margin would rule out by construction. How big each lead is, Table II shows.
    """
    paper = read_paper_table2() if paper is None else paper
    found = {(t["problem"], t["other"]): t for t in tests}
    cell = lambda p, a: [r.final_performance for r in groups.get((p, a, preset, profile, steps), [])]  # noqa: E731

    def mdd(pairs) -> str:
        values = [minimum_detectable_difference(cell(p, "pdrac"), cell(p, o)) for p, o in pairs]
        n = len(cell(pairs[0][0], "pdrac"))
        low, high = min(values), max(values)
        span = f"{low:.3g}" if f"{low:.3g}" == f"{high:.3g}" else f"{low:.3g} to {high:.3g}"
        return f"minimum detectable difference at n = {n}: {span}"

    def pdrac_ahead(pairs: list[tuple[str, str]]) -> str:
        """PD-RAC significantly ahead of ``other`` on each (problem, other)."""
        rows = [found.get(pair) for pair in pairs]
        if any(r is None for r in rows):
            return f"not testable: data for {sum(r is not None for r in rows)} of {len(rows)} comparisons"
        name = lambda p, o: f"{ALGORITHM_NAMES[o]} on {PROBLEM_NAMES[p]}"  # noqa: E731
        wins = [name(p, o) for (p, o), r in zip(pairs, rows) if r["significant"] and r["diff"] > 0]
        losses = [name(p, o) for (p, o), r in zip(pairs, rows) if r["significant"] and r["diff"] < 0]
        if len(wins) == len(pairs):
            return f"supported: PD-RAC significantly ahead in all {len(pairs)} comparisons (Holm p < {ALPHA})"
        if losses:
            return (f"not supported: the competitor is significantly ahead in {len(losses)} of {len(pairs)} "
                    f"({', '.join(losses)}); PD-RAC significantly ahead in {len(wins)}")
        return (f"inconclusive: PD-RAC significantly ahead in {len(wins)} of {len(pairs)}, no significant "
                f"difference in the rest; {mdd(pairs)}")

    def no_difference(problem: str, other: str) -> str:
        row = found.get((problem, other))
        if row is None:
            return "not testable: no data"
        margin = EQUIVALENCE_MARGIN * abs(paper.get(("pdrac", problem), (np.nan,))[0])
        if row["significant"]:
            return f"not supported: difference {row['diff']:+.1f}, Holm p = {row['p_holm']:.3g}"
        p_equiv = tost(cell(problem, "pdrac"), cell(problem, other), margin)
        if p_equiv < ALPHA:
            return f"supported: equivalent within ±{margin:.3g} (TOST p = {p_equiv:.3g})"
        return (f"inconclusive: no significant difference (Holm p = {row['p_holm']:.3g}) but not shown equivalent "
                f"within ±{margin:.3g} (TOST p = {p_equiv:.3g}); {mdd([(problem, other)])}")

    def competitor_ahead(problem: str, other: str) -> str:
        row = found.get((problem, other))
        if row is None:
            return "not testable: no data"
        if row["significant"]:
            ahead = f"{-row['diff']:.1f}, Holm p = {row['p_holm']:.3g}"
            return (f"supported: {ALGORITHM_NAMES[other]} ahead by {ahead}" if row["diff"] < 0 else
                    f"not supported: PD-RAC ahead by {row['diff']:.1f}, Holm p = {row['p_holm']:.3g}")
        return (f"inconclusive: difference {row['diff']:+.1f}, Holm p = {row['p_holm']:.3g}; "
                f"{mdd([(problem, other)])}")

    lead_problems = ["mountain_car", "inverted_pendulum", "inverted_pendulum_swingup", "inverted_double_pendulum"]
    return [
        ("Sec. VI-A: PD-RAC performed clearly better than RAC across all six problems",
         pdrac_ahead([(p, "rac") for p in PROBLEM_NAMES])),
        ("Sec. VI-A: PD-RAC outperforms ARS on all six problems", pdrac_ahead([(p, "ars") for p in PROBLEM_NAMES])),
        ("Sec. VI-B: PD-RAC leads on Mountain Car, Inverted Pendulum, Inverted Pendulum Swingup and Inverted "
         "Double Pendulum", pdrac_ahead([(p, o) for p in lead_problems for o in COMPETITORS])),
        ("Sec. VI-B: no significant difference between PD-RAC and PPO-Linear on Bipedal Walker",
         no_difference("bipedal_walker", "ppo_linear")),
        ("Sec. VI-B: PPO-Linear is ahead of PD-RAC on Lunar Lander (a small gap)",
         competitor_ahead("lunar_lander", "ppo_linear")),
    ]


def _fmt(x: float, digits: int = 2) -> str:
    return "-" if x is None or not np.isfinite(x) else f"{x:.{digits}f}"


def _mean_std(values, digits: int = 2, plus_minus: str = "±") -> str:
    """mean ± std (ddof 1) of a cell's runs; a single run has no spread to show (not "± 0")."""
    values = np.asarray(values, dtype=float)
    if len(values) == 1:
        return f"{_fmt(values[0], digits)} (1 run)"
    return f"{_fmt(np.mean(values), digits)} {plus_minus} {_fmt(np.std(values, ddof=1), digits)}"


def caption(groups: dict) -> str:
    runs = [r for g in groups.values() for r in g]
    if groups and all(is_paper_protocol(g) for g in groups.values()):
        text = "The paper's protocol (Sec. V-C): 30 runs x 5M samples per cell; " + describe_groups(groups) + "."
    else:
        text = ("NOT the paper's 5M-sample, 30-run protocol: " + describe_groups(groups)
                + ". The paper's column is its Table II at 5M samples, for orientation only.")
    short = sorted({int(r.meta["final_performance_episodes"]) for r in runs
                    if int(r.meta.get("final_performance_episodes", 100)) < 100})
    if short:
        text += (f" Runs here have only {', '.join(map(str, short))} test episodes in all, fewer than 100, so their "
                 "final performance averages every test of the run, the untrained policy's at 0 samples included.")
    return text + (" *Best, re-tested*: the best-so-far policy (the one whose test scored highest) played again for "
                   "fresh episodes at the end of the run, in an env of its own seed stream; the best test's own "
                   "score would select on its noise. Mean ± std over runs.")


def paper_layout(groups: dict, paper: dict, profile: str, steps: int) -> list[str]:
    """Table II as the paper prints it (algorithms x problems) for one (profile, samples): per cell the
    mean ± std over runs of the `paper` preset, of the `authors` preset marked (a), and the paper's value."""
    lines = [f"### In the paper's layout: profile {profile}, {steps:,} samples per run", "",
             "Per cell: `paper` preset; `authors` preset (a); the paper's Table II at 5M samples. Mean ± std over "
             "runs (runs per cell in the table above).", "",
             "| algorithm | " + " | ".join(PROBLEM_NAMES.values()) + " |", "|---|" + "---|" * len(PROBLEM_NAMES)]
    for algo, name in ALGORITHM_NAMES.items():
        cells = []
        for problem in PROBLEM_NAMES:
            parts = []
            for preset, mark in (("paper", ""), ("authors", " (a)")):
                group = groups.get((problem, algo, preset, profile, steps))
                if group:
                    parts.append(_mean_std([r.final_performance for r in group], 1) + mark)
            ref = paper.get((algo, problem))
            parts.append(f"paper {ref[0]:.1f} ± {ref[1]:.1f}" if ref else "paper -")
            cells.append(" <br>".join(parts))
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return lines + [""]


def build(groups: dict, paper: dict) -> tuple[str, str]:
    """(markdown, latex) of Table II for the given groups."""
    md = ["# Table II: final performance (mean of the last 100 test episodes)", "", caption(groups), ""]
    tex = [r"\begin{tabular}{llllrrrr}", r"\hline",
           r"problem & algorithm & preset & profile & runs & mean $\pm$ std & IQM & paper \\", r"\hline"]
    md += ["| problem | algorithm | preset | profile | runs | samples/run | mean ± std | 95% CI | IQM [95% CI] | "
           "best, re-tested | paper (5M) |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for (problem, algo, preset, profile, _), group in groups.items():
        finals = [r.final_performance for r in group]
        s = cell_stats(finals)
        ref = paper.get((algo, problem))
        ref_text = f"{ref[0]:.2f} ± {ref[1]:.2f}" if ref else "-"
        retests = np.array([r.best_policy_retest for r in group])
        retests = retests[np.isfinite(retests)]
        retest_text = _mean_std(retests) if len(retests) else "-"
        md.append(f"| {PROBLEM_NAMES.get(problem, problem)} | {ALGORITHM_NAMES.get(algo, algo)} | {preset} | {profile} "
                  f"| {s['n']} | {group[0].steps:,} | {_mean_std(finals)} | "
                  f"[{_fmt(s['ci95'][0])}, {_fmt(s['ci95'][1])}] | {_fmt(s['iqm'])} "
                  f"[{_fmt(s['iqm_ci'][0])}, {_fmt(s['iqm_ci'][1])}] | {retest_text} | {ref_text} |")
        ref_tex = f"${ref[0]:.2f} \\pm {ref[1]:.2f}$" if ref else "-"
        spread_tex = _mean_std(finals, plus_minus=r"$\pm$")
        tex.append(f"{PROBLEM_NAMES.get(problem, problem)} & {ALGORITHM_NAMES.get(algo, algo)} & {preset} & "
                   f"{profile} & {s['n']} & {spread_tex} & {_fmt(s['iqm'])} & "
                   f"{ref_tex} \\\\")
    tex += [r"\hline", r"\end{tabular}"]
    md.append("")
    for profile, steps in sorted({k[3:] for k in groups}, key=lambda k: (k[1], k[0])):
        md += paper_layout(groups, paper, profile, steps)
    for preset, profile, steps in sorted({k[2:] for k in groups}):
        tests = comparisons(groups, preset, profile, steps)
        md += ["", f"## PD-RAC against each competitor: preset {preset}, profile {profile}, {steps:,} samples", "",
               f"Welch's t-test, alpha = {ALPHA}, Holm-corrected over the {len(tests)} comparisons made here; "
               "Mann-Whitney U as a robustness check.", "",
               "| problem | PD-RAC vs | mean difference | Welch p | Holm p | significant | Mann-Whitney p |",
               "|---|---|---|---|---|---|---|"]
        md += [f"| {PROBLEM_NAMES[t['problem']]} | {ALGORITHM_NAMES[t['other']]} | {t['diff']:+.2f} | "
               f"{t['p_welch']:.3g} | {t['p_holm']:.3g} | {'yes' if t['significant'] else 'no'} | "
               f"{t['p_mwu']:.3g} |" for t in tests]
        md += ["", "Verdicts: *supported* needs the claimed direction at Holm p < 0.05, or for a claim of no "
               f"difference an equivalence test (TOST, margin {EQUIVALENCE_MARGIN:.0%} of the paper's PD-RAC "
               "value); *not supported* needs a significant difference against the claim; otherwise *inconclusive*, "
               "with the "
               f"minimum detectable difference (Welch, alpha {ALPHA}, power {POWER}) at this n.", ""]
        md += ["| claim of the paper | verdict on this data |", "|---|---|"]
        md += [f"| {claim} | {verdict} |" for claim, verdict in claim_verdicts(groups, tests, preset, profile, steps,
                                                                              paper)]
    return "\n".join(md) + "\n", "\n".join(tex) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    add_data_arguments(parser)
    parser.add_argument("--out-dir", type=Path, default=REPO_ROOT / "paper" / "tables")
    parser.add_argument("--as-paper-protocol", action="store_true",
                        help="insist that the table is the paper's 5M-sample protocol: fails if it is not")
    args = parser.parse_args(argv)
    groups = group_runs(load_runs_reporting(args.data, args.profile))
    if not groups:
        print(no_runs_message(args.data, args.profile), file=sys.stderr)
        return 1
    if args.as_paper_protocol and not all(is_paper_protocol(g) for g in groups.values()):
        print("error: refusing to label this table as the paper's protocol: " + describe_groups(groups)
              + " (the paper's is 30 runs x 5M samples, a test every 10,000)", file=sys.stderr)
        return 1
    markdown, latex = build(groups, read_paper_table2())
    publish(markdown, args.out_dir / "table2.md")
    (args.out_dir / "table2.tex").write_text(latex)
    return 0


if __name__ == "__main__":
    sys.exit(main())
