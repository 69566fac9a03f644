"""Sec. VI: paper/REPORT.md, the reproduction report, regenerated from data/ and paper/tables/.

What was run (profiles, presets, seeds, samples, versions, hardware, core-hours, all read from the
runs' run.json), the derivation checks, Fig. 1, Fig. 3, Table I, Table II beside the paper with the
claim verdicts, the evaluation-protocol finding, the authors' switches, the peer check, the errata,
and one row per claim of the paper: reproduced / not reproduced / at the paper's budget with fewer than
its 30 runs / not yet run at the paper's scale.
It reads files only (run tables, figures and derivations first: ./run_all.sh does).

    python src/report.py
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from campaign import matched_control_seeds, results_section, stage_one_finals
from derivations import read_table_row
from matched_control import NOT_TESTABLE
from names import ALGORITHM_NAMES, PROBLEM_NAMES, REPO_ROOT
from profiles import CAMPAIGN_PROFILE
from records import compute_seconds
from results import (DATA, PAPER_PROTOCOL, add_data_arguments, describe_groups, group_runs, is_paper_budget,
                     is_paper_protocol, load_runs_reporting, read_paper_table2)
from table2 import ALPHA, cell_stats, claim_verdicts, comparisons, zero_spread_test

PAPER_DIR = REPO_ROOT / "paper"


def _include(path: Path, missing: str) -> str:
    """A generated table's body (its own title dropped), or a note saying how to make it."""
    if not path.exists():
        return f"_{missing}_\n"
    lines = path.read_text().splitlines()
    return "\n".join(lines[1:] if lines and lines[0].startswith("# ") else lines).strip() + "\n"


def what_was_run(runs) -> str:
    if not runs:
        return "_No training data yet: `./run_all.sh train` runs the quick profile._\n"
    groups = group_runs(runs)
    versions = sorted({f"{k} {v}" for r in runs for k, v in r.meta.get("versions", {}).items()})
    hosts = sorted({f"{r.meta.get('host', '?')} ({r.meta.get('cores', '?')} cores)" for r in runs})
    hours = sum(compute_seconds(r.meta) for r in runs) / 3600.0
    presets = sorted({k[2] for k in groups})
    return (f"- Runs: {len(runs)} complete, in {len(groups)} cells (problem x algorithm x preset); "
            f"{describe_groups(groups)}; presets {', '.join(presets)}.\n"
            f"- Compute: {hours:.2f} core-hours of training, tests and re-tests (one core per run; every segment "
            f"of a resumed run) on {', '.join(hosts)}.\n"
            f"- Versions: {', '.join(versions)}.\n")


def _short_of_protocol(groups: list[list]) -> str:
    """The status of a claim whose cells are short of Sec. V-C's protocol: at the paper's budget (5M samples
    tested every 10,000) with fewer than its 30 runs, or not run at that budget at all."""
    budget = [g for g in groups if is_paper_budget(g)]
    if not budget:
        return "not yet run at the paper's scale"
    return f"paper budget (5M), up to {max(map(len, budget))} of its {PAPER_PROTOCOL['runs']} runs: not a verdict"


def _zero_spread_status(mean: float, std: float, cells: dict) -> str | None:
    """The status of a Table II entry "m ± 0.00" on which runs at the paper's budget end beyond what the entry
    allows its own runs (table2.zero_spread_test), else None: per preset, whether that many such runs refute it."""
    if std != 0.0:
        return None
    runs = PAPER_PROTOCOL["runs"]
    tested = [(preset, len(group), zero_spread_test([r.final_performance for r in group], mean, runs))
              for (_, _, preset, *_), group in cells.items() if is_paper_budget(group)]
    if not any(test["n_off"] for *_, test in tested):
        return None

    def status(preset: str, n: int, test: dict) -> str:
        if not test["n_off"]:
            return f"{preset} preset: all {n} runs at the paper budget (5M) end within {test['bound']:.2g} of " \
                   f"{mean:.2f} ({n} of its {runs}: not a verdict)"
        off = (f"{test['n_off']} of {n} runs at the paper budget (5M) end farther than {test['bound']:.2g} from "
               f"{mean:.2f}, beyond all of its {runs} runs given ± 0.00")
        rank = f"rank test p = {test['p']:.2g}"
        return f"not reproduced under the {preset} preset: {off} ({rank})" if test["p"] < ALPHA else \
            f"{preset} preset: {off}, which chance explains too ({rank}): not a verdict"
    return "; ".join(status(*entry) for entry in tested)


def claim_rows(runs) -> list[tuple[str, str, str]]:
    """(claim, status, evidence) for every claim of the paper."""
    def check(name: str) -> str:
        row = read_table_row(name, PAPER_DIR / "tables" / "derivations.md")
        return "not yet checked" if row is None else "reproduced" if row[0] == "PASS" else "not reproduced"

    rows = [
        ("Eq. 17 is the closed-form maximiser of the dual problem Eq. 11", check("eq17-maximises-eq11"),
         "derivations: eq17-maximises-eq11 (with mu_t from the text after Eq. 16; Eq. 15 as printed is wrong, E3)"),
        ("With rho = 1 the dual is the arithmetic average of Eq. 8 and the update is RAC's",
         check("rho1-is-eq8-average"),
         "derivations: rho1-is-eq8-average (Eq. 9 as printed is wrong, E1)"),
        ("With rho = 1, Eqs. 18-19 are equivalent to Eq. 5 (PD-RAC generalises RAC)", check("pdrac-rho1-is-rac"),
         "derivations: eq18-rho1-is-eq5 and pdrac-rho1-is-rac (real trajectories, 1e-8)"),
        ("Fig. 1: Eq. 17 applied once for large t is biased; the periodic rule is not", "reproduced",
         "paper/figures/fig1_bias.png (src/fig1_bias.py; numbers printed by ./run_all.sh fig1)"),
    ]
    groups = group_runs(runs)
    paper = read_paper_table2()
    for (algo, problem), (mean, std) in sorted(paper.items()):
        cells = {k: g for k, g in groups.items() if k[0] == problem and k[1] == algo}
        claim = f"Table II: {ALGORITHM_NAMES[algo]} on {PROBLEM_NAMES[problem]} = {mean:.2f} ± {std:.2f}"
        paper_scale = {k: g for k, g in cells.items() if is_paper_protocol(g)}
        if paper_scale:
            key, group = next(iter(paper_scale.items()))
            s = cell_stats([r.final_performance for r in group])
            inside = s["ci95"][0] <= mean <= s["ci95"][1]
            rows.append((claim, "reproduced" if inside else "not reproduced",
                         f"{key[2]} preset: {s['mean']:.2f} ± {s['std']:.2f}, 95% CI [{s['ci95'][0]:.2f}, "
                         f"{s['ci95'][1]:.2f}] over {s['n']} runs"))
        else:
            seen = "; ".join(f"{k[3]}/{k[2]}: {np.mean([r.final_performance for r in g]):.2f} "
                             f"({len(g)} run{'s' * (len(g) != 1)} x {k[4]:,} samples)" for k, g in cells.items())
            status = _zero_spread_status(mean, std, cells) or _short_of_protocol(list(cells.values()))
            rows.append((claim, status, seen or "no runs"))
    for preset, profile, steps in sorted({k[2:] for k in groups}):
        cell_groups = [g for k, g in groups.items() if k[2:] == (preset, profile, steps)]
        at_scale = all(is_paper_protocol(g) for g in cell_groups)
        tests = comparisons(groups, preset, profile, steps)
        for claim, verdict in claim_verdicts(groups, tests, preset, profile, steps):
            if at_scale and not verdict.startswith("not testable"):
                status = ("reproduced" if verdict.startswith("supported") else
                          "inconclusive" if verdict.startswith("inconclusive") else "not reproduced")
            else:
                status = _short_of_protocol(cell_groups)
            rows.append((claim, status, f"{preset} preset, profile {profile} ({steps:,} samples): {verdict}"))
    rows.append(("Table II: PPO-Linear 931.19 ± 3.56 on Inverted Pendulum (below PD-RAC's 1000)",
                 "explained (a measurement artifact)",
                 "a perfect policy reads ~928 under the authors' PPO/RAC test protocol "
                 "(paper/tables/eval_protocol.md)"))
    return rows


def _verdict_bullets(path: Path) -> list[str]:
    """The bullet lines of a generated table's "## Verdict" section (empty when the table is missing)."""
    if not path.exists():
        return []
    lines, inside = [], False
    for line in path.read_text().splitlines():
        if line.startswith("## "):
            inside = line.startswith("## Verdict")
        elif inside and line.startswith("- "):
            lines.append(line[2:])
    return lines


def _derivation_row(name: str) -> str:
    """'PASS: <what it measured>' of one derivation check from paper/tables/derivations.md."""
    row = read_table_row(name, PAPER_DIR / "tables" / "derivations.md")
    return f"`{name}`: not yet checked" if row is None else f"`{name}` {row[0]}: {row[1]}"


def verdict_section(runs, results_root: Path = DATA / "results") -> list[str]:
    """Per claim of Sec. VI one row with the evidence at each budget, then what explains the PD-RAC-RAC gap."""
    groups = group_runs(runs)
    budgets = sorted({k[2:] for k in groups}, key=lambda b: (b[2], b[1], b[0] != "paper"))
    columns, verdicts = [], {}
    for preset, profile, steps in budgets:
        cell_groups = [g for k, g in groups.items() if k[2:] == (preset, profile, steps)]
        seeds = max(len(g) for g in cell_groups)
        plural = "s" * (seeds != 1)
        columns.append(f"{preset} preset, paper budget (5M), up to {seeds} seed{plural} (profile {profile})"
                       if steps == PAPER_PROTOCOL["steps"] else
                       f"{preset} preset, {profile} ({steps:,} samples, up to {seeds} seed{plural})")
        tests = comparisons(groups, preset, profile, steps)
        for claim, verdict in claim_verdicts(groups, tests, preset, profile, steps):
            verdicts.setdefault(claim, []).append(verdict.split(";")[0])
    lines = ["## Verdicts at a glance", "",
             "Each claim of Sec. VI at each budget of the data (Table II's tests: Holm-corrected Welch, TOST for no "
             "difference; *supported* needs the claimed direction at Holm p < 0.05). None of these budgets is the "
             "paper's 30 runs of 5M samples.", "",
             "| claim of Sec. VI | " + " | ".join(columns) + " |", "|---|" + "---|" * len(columns)]
    lines += [f"| {claim} | " + " | ".join(cells) + " |" for claim, cells in verdicts.items()]
    lines += ["", "Why the paper's PD-RAC beats its RAC:", ""]
    control = _verdict_bullets(PAPER_DIR / "tables" / "matched_control.md")
    lines += ([f"- Matched-settings control ([tables/matched_control.md](tables/matched_control.md)): {v}"
               for v in control] or ["- Matched-settings control: not yet run (`./run_all.sh control`)"])
    claims_control = [v for v in _verdict_bullets(PAPER_DIR / "tables" / "matched_control_claims.md")
                      if NOT_TESTABLE not in v]                 # a question without data yet
    if claims_control:
        seeds = matched_control_seeds(stage_one_finals(results_root))
        lines += [f"- Matched-settings control at the paper's budget (5M; seeds per setting: {seeds}; fewer than 5 "
                  "is not a verdict; [tables/matched_control_claims.md](tables/matched_control_claims.md)):",
                  *(f"  - {v}" for v in claims_control)]
    lines += [f"- Derivation {_derivation_row(name)}" for name in
              ("periodic-rule-is-reweighted-rac", "periodic-rule-moves-like-rac",
               "windowed-adam-moves-like-smaller-rac-steps")]
    rho_k = _verdict_bullets(PAPER_DIR / "tables" / "rho_k.md")
    lines += ([f"- rho x K sensitivity ([tables/rho_k.md](tables/rho_k.md)), {v}" for v in rho_k]
              or ["- rho x K sensitivity: not yet run (`./run_all.sh rho_k`)"])
    progress = REPO_ROOT / "data" / "results" / CAMPAIGN_PROFILE / "PROGRESS.md"
    done = next((line for line in progress.read_text().splitlines() if line.endswith("runs complete.")),
                None) if progress.exists() else None
    lines += ["", f"At the paper's budget: the claims campaign ([PROGRESS.md](../{progress.relative_to(REPO_ROOT)})): "
              f"{done or 'not started'}", ""]
    return lines


def build(runs, results_root: Path = DATA / "results") -> str:
    latest = max((str(r.meta.get("started_at", ""))[:10] for r in runs), default="")
    dated = f" (runs started up to {latest})" if latest else ""
    parts = ["# PD-RAC reproduction report", "",
             f"Generated by `./run_all.sh report` (`python src/report.py`) from the run folders in data/{dated} "
             "and the generated tables in paper/tables/. Every number says which profile, "
             "seeds and samples produced it; nothing here is the paper's 5M-sample, 30-run protocol unless it says "
             "so.", "",
             *results_section(results_root),
             *verdict_section(runs, results_root),
             "## What was run", "", what_was_run(runs),
             "## Claims of the paper", "", "| claim | status | evidence |", "|---|---|---|"]
    parts += [f"| {c} | {s} | {e} |" for c, s, e in claim_rows(runs)]
    parts += ["", "## Derivation checks (Sec. III)", "",
              _include(PAPER_DIR / "tables" / "derivations.md", "run ./run_all.sh derivations"),
              "## Fig. 1 (Sec. III-B)", "", "![Fig. 1](figures/fig1_bias.png)", "",
              "## Fig. 3 (Sec. VI-A)", "",
              "![Fig. 3](figures/fig3.png)" if (PAPER_DIR / "figures" / "fig3.png").exists()
              else "_run ./run_all.sh figures_", "",
              "## Table I (Sec. V-B)", "", _include(PAPER_DIR / "tables" / "table1.md", "run ./run_all.sh tables"),
              "## Table II and the paper's claims (Sec. VI-B)", "",
              _include(PAPER_DIR / "tables" / "table2.md", "run ./run_all.sh tables"),
              "## The evaluation-protocol finding", "",
              _include(PAPER_DIR / "tables" / "eval_protocol.md", "run ./run_all.sh tables"),
              "## One protocol for everyone: the committed policies re-scored", "",
              _include(PAPER_DIR / "tables" / "eval_protocol_rescored.md", "run ./run_all.sh rescore"),
              "## The matched-settings control", "",
              _include(PAPER_DIR / "tables" / "matched_control.md", "run ./run_all.sh control"),
              "![matched-settings control](figures/matched_control.png)" if
              (PAPER_DIR / "figures" / "matched_control.png").exists() else "", "",
              "## PD-RAC's sensitivity to rho and K", "",
              _include(PAPER_DIR / "tables" / "rho_k.md", "run ./run_all.sh rho_k"),
              "![rho x K](figures/rho_k.png)" if (PAPER_DIR / "figures" / "rho_k.png").exists() else "", "",
              "## What the authors' settings do (InvertedPendulum)", "",
              _include(PAPER_DIR / "tables" / "authors_switches_ip.md", "run python src/authors_switches.py"),
              "## Peer check: PPO-Linear against stable-baselines3", "",
              _include(PAPER_DIR / "tables" / "peer_check_sb3.md", "run python src/peer_check_sb3.py"),
              "## Performance: throughput against the env and stable-baselines3", "",
              _include(PAPER_DIR / "tables" / "benchmark.md", "run ./run_all.sh benchmark"),
              "## Errata", "",
              "Every inconsistency in the paper and every difference between the paper, the authors' code and this "
              "artifact: [errata.md](errata.md).", ""]
    return "\n".join(parts)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    add_data_arguments(parser, profile=False)
    parser.add_argument("--out", type=Path, default=PAPER_DIR / "REPORT.md")
    args = parser.parse_args(argv)
    runs = load_runs_reporting(args.data)
    args.out.write_text(build(runs, args.data / "results"))
    print(f"wrote {args.out} ({len(runs)} runs)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
