"""Sec. VI-B, Table II: final performance from our runs beside the paper's, with the statistics the paper
claims but does not show.

Per (problem, algorithm, preset, profile): runs, samples per run, final performance mean ± std over runs
(the paper's format; std with ddof = 1), a 95% t-interval of the mean, and the interquartile mean with a
95% percentile-bootstrap interval (scipy.stats.bootstrap, 2,000 resamples, seed 0), next to the paper's
Table II value; PD-RAC against each competitor per problem: the difference, Welch's t-test and a Mann-Whitney U
test, unadjusted. The verdicts (Holm within each claim's family, Table II cell by cell) are src/analysis/claims.py's,
in paper/verdicts.json and REPORT.md's opening. Reads data/ only; the statistics are src/analysis/stats.py's.

    python src/table2.py                          # paper/tables/table2.md and table2.tex
    python src/table2.py --data DIR --profile quick
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TypedDict

import numpy as np

from algorithms.names import ALGORITHM_NAMES, PAPER_PROBLEMS, PROBLEM_NAMES
from algorithms.registry import in_order
from analysis import stats
from analysis.claims import COMPETITOR_FALLBACK_PRESET, COMPETITORS, OWN_COMPETITOR_RUNS, competitor_preset
from analysis.render import number
from analysis.runs_table import (
    CellKey,
    Run,
    add_data_arguments,
    describe_groups,
    group_runs,
    is_paper_protocol,
    load_runs_reporting,
    no_runs_message,
    publish,
    read_paper_table2,
)
from runs.paths import REPO_ROOT


class CellStats(TypedDict):
    """One cell's runs summarised (cell_stats)."""

    n: int
    mean: float
    std: float
    """ddof 1."""
    ci95: tuple[float, float]
    """The 95% t-interval of the mean."""
    iqm: float
    iqm_ci: tuple[float, float]
    """The IQM's 95% bootstrap interval."""


class CompetitorTest(stats.TwoTests):
    """PD-RAC against one competitor on one problem (comparisons): the two tests, unadjusted."""

    problem: str
    other: str
    other_preset: str
    """The competitor's preset: this budget's, or COMPETITOR_FALLBACK_PRESET where it has too few runs."""


def cell_stats(values: np.ndarray) -> CellStats:
    """n, mean, std (ddof 1), 95% t-interval, IQM and its 95% bootstrap interval of one cell's runs."""
    values = np.asarray(values, dtype=float)
    mean, std = stats.mean_std(values)
    iqm, iqm_ci = stats.iqm(values)
    return {"n": len(values), "mean": mean, "std": std,
            "ci95": stats.t_interval(values), "iqm": iqm, "iqm_ci": iqm_ci}


def comparisons(groups: dict[CellKey, list[Run]], preset: str, profile: str, steps: int) -> list[CompetitorTest]:
    """PD-RAC against each competitor on each problem, on the final performance (unadjusted: Holm belongs to a
    claim's family). A competitor with too few runs under this preset is taken from the same budget's
    COMPETITOR_FALLBACK_PRESET, as the claims take it (claims.competitor_preset); ``other_preset`` says which. Every
    problem with runs, in the registry's order (one the registry lacks after)."""
    rows: list[CompetitorTest] = []
    for problem in in_order({k.problem for k in groups}, PROBLEM_NAMES):
        ours = groups.get(CellKey(problem, "pdrac", preset, profile, steps), [])
        for other in COMPETITORS:
            own, fallback = (len(groups.get(CellKey(problem, other, p, profile, steps), []))
                             for p in (preset, COMPETITOR_FALLBACK_PRESET))
            other_preset = competitor_preset(own, preset, fallback)
            theirs = groups.get(CellKey(problem, other, other_preset, profile, steps), [])
            if len(ours) > 1 and len(theirs) > 1:
                result = stats.compare([r.final_performance for r in ours], [r.final_performance for r in theirs])
                rows.append({"problem": problem, "other": other, "other_preset": other_preset, **result})
    return rows


def caption(groups: dict) -> str:
    runs = [r for g in groups.values() for r in g]
    if groups and all(is_paper_protocol(g) for g in groups.values()):
        text = "The paper's protocol (Sec. V-C): 30 runs x 5M samples per cell; " + describe_groups(groups) + "."
    else:
        text = ("Not the paper's protocol of 30 runs x 5M samples per cell (fewer runs, or a shorter budget): "
                + describe_groups(groups)
                + ". The paper's column is its Table II at 5M samples, for orientation only.")
    short: dict[str, set[int]] = {}
    for r in runs:
        if int(r.meta.get("final_performance_episodes", 100)) < 100:
            short.setdefault(r.key.profile, set()).add(int(r.meta["final_performance_episodes"]))
    if short:
        text += (" Runs of " + ", ".join(f"profile {p} ({', '.join(map(str, sorted(n)))} test episodes in all)"
                                        for p, n in sorted(short.items()))
                 + " have fewer than 100 test episodes, so their final performance averages every test of the run, "
                 "the untrained policy's at 0 samples included.")
    return text + (" *Best, re-tested*: the best-so-far policy (the one whose test scored highest) played again for "
                   "fresh episodes at the end of the run, in an env of its own seed stream; the best test's own "
                   "score would select on its noise. Mean ± std over runs.")


def paper_layout(groups: dict, paper: dict, profile: str, steps: int) -> list[str]:
    """Table II as the paper prints it (algorithms x problems) for one (profile, samples): per cell the
    mean ± std over runs of the `paper` preset, of the `authors` preset marked (a) (the legend names it only where
    this budget has such runs), and the paper's value. The
    paper's six problems, then any other with runs at this budget, without a paper value."""
    problems = in_order([*PAPER_PROBLEMS, *(k.problem for k in groups if (k.profile, k.steps) == (profile, steps))],
                        PROBLEM_NAMES)
    has_authors = any(k.preset == "authors" for k in groups if (k.profile, k.steps) == (profile, steps))
    lines = [f"### In the paper's layout: profile {profile}, {steps:,} samples per run", "",
             "Per cell: `paper` preset; " + ("`authors` preset (a); " if has_authors else "")
             + "the paper's Table II at 5M samples. Mean ± std over runs (runs per cell in the table above).", "",
             "| algorithm | " + " | ".join(PROBLEM_NAMES.get(p, p) for p in problems) + " |",
             "|---|" + "---|" * len(problems)]
    for algo, name in ALGORITHM_NAMES.items():
        cells = []
        for problem in problems:
            parts = []
            for preset, mark in (("paper", ""), ("authors", " (a)")):
                group = groups.get((problem, algo, preset, profile, steps))
                if group:
                    parts.append(stats.format_mean_std([r.final_performance for r in group], 1) + mark)
            ref = paper.get((algo, problem))
            if problem in PAPER_PROBLEMS:
                parts.append(f"paper {ref[0]:.1f} ± {ref[1]:.1f}" if ref else "paper -")
            cells.append(" <br>".join(parts) or "-")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return lines + [""]


def build(groups: dict, paper: dict) -> tuple[str, str]:
    """(markdown, latex) of Table II for the given groups."""
    md = ["# Table II: the current policy's final performance (the mean of its last 100 test episodes)", "",
          "Every budget's cells on the current policy, and the best-so-far policy re-tested beside it; REPORT.md's "
          "Table II judges the 5M cells on the latter, the policy the paper tests.", "", caption(groups), ""]
    tex = [r"\begin{tabular}{llllrrrr}", r"\hline",
           r"problem & algorithm & preset & profile & runs & mean $\pm$ std & IQM & paper \\", r"\hline"]
    md += ["| problem | algorithm | preset | profile | runs | samples/run | mean ± std | 95% CI | IQM [95% CI] | "
           "best, re-tested | paper (5M) |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for key, group in groups.items():
        problem, algo, preset, profile = key.problem, key.algo, key.preset, key.profile
        finals = [r.final_performance for r in group]
        s = cell_stats(np.array(finals))
        ref = paper.get((algo, problem))
        ref_text = f"{ref[0]:.2f} ± {ref[1]:.2f}" if ref else "-"
        retests = np.array([r.best_policy_retest for r in group])
        retests = retests[np.isfinite(retests)]
        retest_text = stats.format_mean_std(retests, 2) if len(retests) else "-"
        md.append(f"| {PROBLEM_NAMES.get(problem, problem)} | {ALGORITHM_NAMES.get(algo, algo)} | {preset} | {profile} "
                  f"| {s['n']} | {group[0].steps:,} | {stats.format_mean_std(finals, 2)} | "
                  f"[{number(s['ci95'][0], 2)}, {number(s['ci95'][1], 2)}] | {number(s['iqm'], 2)} "
                  f"[{number(s['iqm_ci'][0], 2)}, {number(s['iqm_ci'][1], 2)}] | {retest_text} | {ref_text} |")
        ref_tex = f"${ref[0]:.2f} \\pm {ref[1]:.2f}$" if ref else "-"
        spread_tex = stats.format_mean_std(finals, 2, plus_minus=r"$\pm$")
        tex.append(f"{PROBLEM_NAMES.get(problem, problem)} & {ALGORITHM_NAMES.get(algo, algo)} & {preset} & "
                   f"{profile} & {s['n']} & {spread_tex} & {number(s['iqm'], 2)} & "
                   f"{ref_tex} \\\\")
    tex += [r"\hline", r"\end{tabular}"]
    md.append("")
    for profile, steps in sorted({(k.profile, k.steps) for k in groups}, key=lambda k: (k[1], k[0])):
        md += paper_layout(groups, paper, profile, steps)
    for preset, profile, steps in sorted({(k.preset, k.profile, k.steps) for k in groups}):
        tests = comparisons(groups, preset, profile, steps)
        md += ["", f"## PD-RAC against each competitor: preset {preset}, profile {profile}, {steps:,} samples", "",
               "The current policy's final performance; unadjusted Welch and Mann-Whitney p-values; a competitor "
               f"with fewer than {OWN_COMPETITOR_RUNS} runs under this preset is compared from the "
               f"`{COMPETITOR_FALLBACK_PRESET}` preset's runs where those are more, as the claims compare it, and "
               "named so; each claim's Holm family and verdict, on its own measure: REPORT.md (paper/verdicts.json).",
               "",
               "| problem | PD-RAC vs | mean difference | Welch p | Mann-Whitney p |", "|---|---|---|---|---|"]
        md += [f"| {PROBLEM_NAMES.get(t['problem'], t['problem'])} | {ALGORITHM_NAMES[t['other']]}"
               + ("" if t["other_preset"] == preset else f" ({t['other_preset']})")
               + f" | {t['diff']:+.2f} | {t['p_welch']:.3g} | {t['p_mwu']:.3g} |" for t in tests]
    return "\n".join(md) + "\n", "\n".join(tex) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    add_data_arguments(parser)
    parser.add_argument("--out-dir", type=Path, default=REPO_ROOT / "paper" / "tables")
    parser.add_argument("--as-paper-protocol", action="store_true",
                        help="insist that the table is the paper's 5M-sample protocol: fails if it is not")
    args = parser.parse_args(argv)
    groups = group_runs(load_runs_reporting(args.data, args.profile, args.skip_bad_runs))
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
