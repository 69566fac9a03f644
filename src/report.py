"""Sec. VI: paper/REPORT.md, the reproduction report, its detail page paper/claims_detail.md, and the
README's results blocks, rendered from paper/verdicts.json (src/analysis/claims.py), data/ and paper/tables/.

REPORT.md has the shape of an ML Reproducibility Challenge report (SECTIONS): the summary, the claims (the
derivations of Sec. III, then the experiments of Sec. VI), Table II once (both presets, both measures, why), the
causes led by the 5M matched control, the methods and a glossary, the reruns and their cost, and the appendices
linked, never copied. The README's blocks between
render.README_BEGIN and README_END (and the rerun block) are rewritten from the same JSON. It reads files only (the
tables stage first: ./run_all.sh does).

    python src/report.py
"""
from __future__ import annotations

import argparse
import itertools
import json
import sys
from pathlib import Path
from typing import cast

from algorithms.names import PROBLEM_NAMES, SHORT_PROBLEM_NAMES
from algorithms.registry import in_order
from analysis import (
    render,
    render_causes,
    render_claims,
    render_methods,
    render_runs,
    render_summary,
    render_table2,
    runs_table,
)
from analysis.causes import rescored_shifts, signed_span
from analysis.claims import VERDICTS_JSON, read_verdicts
from analysis.records import Controls, JsonObject, Verdicts
from analysis.render_campaign import results_section
from analysis.runs_table import Run, add_data_arguments, describe_groups, group_runs
from runs.paths import REPO_ROOT
from runs.profiles import CAMPAIGN_PROFILE

PAPER_DIR = REPO_ROOT / "paper"


def what_was_run(runs: list[Run], verdicts: Verdicts) -> str:
    if not runs:
        return "_No training data yet: `./run_all.sh train` runs the quick profile._\n"
    groups = group_runs(runs)
    versions = sorted({f"{k} {v}" for r in runs for k, v in r.meta.get("versions", {}).items()})
    machines = sorted({str(r.meta.get("cpu", "unrecorded")).split(";")[0].strip() for r in runs})
    return (f"- Runs: {render_runs.counts_line(verdicts)} The Table II cells: {describe_groups(groups)}.\n"
            f"- Machines (run.json's CPU model; one core per run, every segment of a resumed run counted): "
            f"{', '.join(machines)}.\n"
            f"- Versions: {', '.join(versions)}.\n")


CONTROL_FILES = tuple(Controls.__annotations__)
"""The generated tables whose data (paper/tables/<name>.json) the causes are rendered from: records.Controls' fields."""


def control_records(tables: Path) -> Controls:
    """name -> the data of each CONTROL_FILES table (None where its stage has not run); ValueError naming the file
    if one is not JSON."""
    records: dict[str, JsonObject | None] = {}
    for name in CONTROL_FILES:
        path = tables / f"{name}.json"
        try:
            records[name] = json.loads(path.read_text()) if path.exists() else None
        except json.JSONDecodeError as err:
            raise ValueError(f"{path}: not JSON ({err})") from None
    return cast(Controls, records)                                   # every field of Controls, by name


def _derivation_row(name: str, derivations: JsonObject) -> str:
    """'PASS: <what it measured>' of one derivation check (derivations.json's record)."""
    record = derivations.get(name)
    return (f"`{name}`: not yet checked" if record is None else
            f"`{name}` {'PASS' if record['passed'] else 'FAIL'}: {record['note']}")


def causes_section(records: Controls) -> list[str]:
    """Why the gaps: the 5M matched control inlined, then every candidate cause of the PD-RAC-RAC gap with its
    test's verdict (render_causes.cause_lines), and the evaluation-protocol finding."""
    at_5m = records["matched_control_claims"]
    seeds = f" (runs per setting, PD-RAC/RAC: {render_causes.control_seeds(at_5m)})" if at_5m else ""
    return [f"The 5M matched-settings control{seeds}: the authors' PD-RAC against RAC as they ran it and against "
            "RAC given PD-RAC's step sizes (current policy's final performance; Holm within each statement's "
            "settings; a difference in return units, an undecided comparison's MDD as a % of the paper's PD-RAC value; "
            "[tables/matched_control_claims.md](tables/matched_control_claims.md)):", "",
            *render_causes.matched_control_table(at_5m), "",
            *(f"- {render_causes.control_line(v)}" for v in (at_5m or {}).get("verdicts", [])), "",
            "![The 5M matched-settings control: the learning curves per setting](figures/matched_control_claims.png)",
            "",
            "The same three arms on a second simulator, gymnasium's MuJoCo pendulums (not in the paper, errata E22; "
            "5M samples, the current policy's final performance; Holm over the two MuJoCo tasks, on Bullet over the "
            "control's settings; "
            "[tables/mujoco_control.md](tables/mujoco_control.md)):", "",
            *render_causes.second_simulator_table(records.get("mujoco_control"), at_5m), "",
            *([line, ""] if (line := render_causes.solved_line(records.get("mujoco_control"))) else []),
            "![The three arms on Bullet and on MuJoCo](figures/mujoco_control.png)", "",
            "Every candidate cause of the paper's PD-RAC-RAC gap and its test:", "",
            *render_causes.cause_lines(records, root=""),
            measurement_line(records.get("eval_protocol_rescored")), "",
            "![The authors' code of 21 November 2018 beside its last commit, cell by cell](figures/code_history.png)",
            ""]


def measurement_line(rescored: JsonObject | None) -> str:
    """The evaluation-protocol cause: the perfect-policy finding, and what the authors' test schemes do to the
    committed policies (eval_protocol_rescored.json): per problem the range of the shift they give the 5M final
    policies."""
    line = ("- **Measurement**: the authors' test schemes score a perfect InvertedPendulum policy below 1000 "
            "([tables/eval_protocol.md](tables/eval_protocol.md))")
    profiles = sorted({c["profile"] for c in (rescored or {}).get("cells", [])})
    shifts = rescored_shifts(rescored)
    if not shifts or rescored is None:
        return (line + (f"; the {', '.join(profiles)} policies re-scored" if profiles else "")
                + " (the 5M policies are not re-scored yet: `./run_all.sh rescore`).")
    return (line + f"; the committed policies ({', '.join(profiles)} profiles, {rescored['runs']} runs) re-scored "
            "under each scheme: the shift the authors' schemes give the final policies of the 5M runs (the claims "
            "profile; the table's ranges cover every profile), by problem: "
            + "; ".join(f"{SHORT_PROBLEM_NAMES.get(p, p)} {signed_span(shifts[p])}"
                        for p in in_order(shifts, PROBLEM_NAMES))
            + " ([tables/eval_protocol_rescored.md](tables/eval_protocol_rescored.md): which of Table II's gaps "
            "that accounts for).")


SECTIONS = ("Summary", "The claims of Sec. III: the derivations", "The claims of Sec. VI",
            "Table II at the paper's budget", "Why: the causes of the gaps", "Methods and rules", "Glossary",
            "Reruns and what they cost", "Appendices")
"""REPORT.md's sections, in order: the table of contents and the headings come from this one list."""


def anchor(title: str) -> str:
    """GitHub's anchor of a heading: lower case, spaces to hyphens, other punctuation dropped."""
    return "".join(ch for ch in title.lower().replace(" ", "-") if ch.isalnum() or ch in "-_")


APPENDICES = (("claims_detail.md", "the claims campaign in detail: the 5M runs seed by seed, what the seeds "
               "beyond stage one changed, what 10 seeds could decide, the claims at every budget, every rerun"),
              ("tables/table2.md", "Table II at every budget, in the paper's layout, with PD-RAC against each "
               "competitor"),
              ("tables/eval_protocol.md", "the evaluation-protocol finding"),
              ("tables/eval_protocol_rescored.md", "the committed policies re-scored under each scheme"),
              ("tables/matched_control.md", "the matched-settings control at 170k samples"),
              ("tables/matched_control_claims.md", "the matched-settings control at 5M samples"),
              ("tables/rho_k.md", "PD-RAC's sensitivity to rho and K (170k samples)"),
              ("tables/authors_switches.md", "the authors' switches one at a time, PD-RAC on IDP and "
               "InvertedPendulum at 5M (`./run_all.sh switches`)"),
              ("tables/authors_switches_reverse.md", "the same the other way: the paper preset plus one of the "
               "authors' switches"),
              ("tables/code_history.md", "the authors' code of 21 November 2018 on LunarLander's competitors and "
               "the pendulums' PD-RAC at 5M (`./run_all.sh history`)"),
              ("tables/mujoco_control.md", "the step-size finding on a second simulator: PD-RAC, RAC and RAC with "
               "PD-RAC's step sizes on MuJoCo's pendulums at 5M (`./run_all.sh mujoco`; not in the paper, E22)"),
              ("tables/authors_switches_ip.md", "every algorithm's switches on InvertedPendulum at 150k (a dated "
               "snapshot, its command and date at its top, made by src/authors_switches.py before it became the 5M "
               "experiment: `git show fa7530a:src/authors_switches.py`)"),
              ("tables/peer_check_sb3.md", "PPO-Linear against stable-baselines3 (a dated snapshot, its command and "
               "date at its top: no stage regenerates it)"),
              ("tables/benchmark.md", "throughput against the env and stable-baselines3, the MuJoCo pendulums beside "
               "their Bullet twins"),
              ("tables/derivations.md", "the derivation checks of Sec. III"),
              ("tables/table1.md", "Table I as the two presets run it"),
              ("errata.md", "every difference between the paper, the authors' code and this artifact"))
"""The appendices REPORT.md links (never copies), with what each holds."""


def detail_page(verdicts: Verdicts, results_root: Path) -> str:
    """paper/claims_detail.md: the claims campaign's detail, moved out of REPORT.md."""
    return "\n".join(["# The claims campaign in detail", "",
                      "Generated by `python src/report.py` from paper/verdicts.json and the run folders; REPORT.md "
                      "gives the verdicts.", "",
                      *results_section(results_root, verdicts),
                      *render_runs.seeds_changed_section(verdicts), *render_runs.stage_two_section(verdicts),
                      *render_runs.stage_three_section(verdicts),
                      "## The claims at every budget of the data (none of the shorter ones is the paper's protocol)",
                      "", *render_claims.claims_table(verdicts, only_paper_budget=False), "",
                      *render_runs.verifications_section(verdicts)])


def build(runs: list[Run], verdicts: Verdicts, records: Controls) -> str:
    latest = max((str(r.meta.get("started_at", ""))[:10] for r in runs), default="")
    dated = f" (runs started up to {latest})" if latest else ""
    body = {
        "Summary": render_summary.summary(verdicts, records),
        "The claims of Sec. VI": [f"Each claim on its measure at 5M samples ({render.seeds_label(verdicts)}), under "
                                  "each preset; the comparisons behind each verdict are in verdicts.json and "
                                  "[claims_detail.md](claims_detail.md).", "",
                                  *render_claims.claims_section(verdicts)],
        "Table II at the paper's budget": [
            f"5M samples per run, {render.seeds_label(verdicts)} (the paper: {verdicts['rules']['paper_runs']}). The "
            "policy the paper tests (the best so far), re-tested on 100 fresh episodes, decides the verdict; the "
            "current policy's is beside it. \\*: as a % of the paper's value, or in return units where that is at "
            "or below 0; the CI is unadjusted, the verdict Holm-adjusted over the preset's cells, so a CI that "
            "excludes 0 can stand beside *undecided*. *why*: the erratum, control or test that bears on a gap "
            "(a cause is named as tested or as a candidate), or what is still unexplained (src/analysis/causes.py).",
            "", *render_table2.cell_table(verdicts, records), "",
            *(lines + [""] if (lines := render_table2.lunar_lander_line(verdicts, records)) else []),
            "What the choice of measure moves:", "", *render_claims.sensitivity_lines(verdicts), "",
            "![Fig. 3 at 5M samples](figures/fig3_claims.png)", ""],
        "Why: the causes of the gaps": causes_section(records),
        "Methods and rules": [*render_methods.methods(verdicts), "",
                              "The code: src/analysis/claims.py (verdicts), stats.py (tests, checked against scipy "
                              "and statsmodels in tests/test_stats.py)."],
        "Glossary": render_methods.glossary(),
        "Reruns and what they cost": [
            "`python src/verify.py RUN_FOLDER...` (or `--cell PROFILE/PROBLEM/ALGO-PRESET`, `--workers N`) reruns "
            "committed runs from their run.json and compares curve.csv, policy.npz and the results with the shipped "
            "files byte for byte; `--record` appends each outcome to data/results/verifications.csv.", "",
            render_runs.verifications_line(verdicts, "../"), "", *render_runs.rerun_table(verdicts, "../"), "",
            *render_runs.campaign_cost_table(verdicts), "",
            what_was_run(runs, verdicts),
            f"The campaign's state, cell by cell: [PROGRESS.md](../{PROGRESS.relative_to(REPO_ROOT)})."],
        "The claims of Sec. III: the derivations": render.table(
            ["claim", "status", "evidence"],
            [list(row) for row in render_claims.derivation_rows(records["derivations"])]),
        "Appendices": [f"- [{path}]({path}): {what}" for path, what in APPENDICES],
    }
    parts = ["# PD-RAC reproduction report", "",
             f"Generated by `./run_all.sh report` (`python src/report.py`) from paper/verdicts.json, the run folders "
             f"in data/{dated} and paper/tables/. Every number says which profile, seeds and samples produced it.",
             "", "## Contents", "", *(f"{i}. [{t}](#{anchor(t)})" for i, t in enumerate(SECTIONS, 1)), ""]
    for title in SECTIONS:
        parts += [f"## {title}", "", *body[title], ""]
    return "\n".join(parts)


PROGRESS = REPO_ROOT / "data" / "results" / CAMPAIGN_PROFILE / "PROGRESS.md"


def update_readme(path: Path, blocks: list[list[str]]) -> None:
    """Replace each generated block of the README (from its first line, a begin marker, to its last, the end
    marker; markers kept) by the block given; ValueError naming the file if a block's markers are missing or
    out of order."""
    text = path.read_text()
    spans = []
    for block in blocks:
        first, last = block[0], block[-1]
        begin = text.find(first)
        end = text.find(last, begin) if begin >= 0 else -1
        if begin < 0 or end < 0:
            raise ValueError(f"{path}: no generated block (the lines {first!r} ... {last!r})")
        spans.append((begin, end + len(last), block))
    spans.sort(key=lambda span: span[0])
    if any(a[1] > b[0] for a, b in itertools.pairwise(spans)):
        raise ValueError(f"{path}: its generated blocks overlap")
    for begin, end, block in reversed(spans):         # from the end, so earlier offsets stay valid
        text = text[:begin] + "\n".join(block) + text[end:]
    path.write_text(text)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    add_data_arguments(parser, profile=False)
    parser.add_argument("--verdicts", type=Path, default=VERDICTS_JSON,
                        help="verdicts.json (python src/judge_claims.py)")
    parser.add_argument("--out", type=Path, default=PAPER_DIR / "REPORT.md")
    parser.add_argument("--readme", default=str(REPO_ROOT / "README.md"),
                        help="the README whose results block is rewritten ('' for none)")
    args = parser.parse_args(argv)
    every_run, problems = runs_table.load_runs(args.data)
    runs_table.report_problems(problems, args.skip_bad_runs)
    try:
        verdicts = read_verdicts(args.verdicts)
        table_path = args.data / "results" / "runs.csv"
        if table_path.exists():              # the table the verdicts were judged from: the run folders as they are
            runs_table.check_runs_table_current(runs_table.read_runs_table(table_path), every_run, table_path)
        records = control_records(PAPER_DIR / "tables")
    except (OSError, ValueError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 1
    runs = [run for run in every_run if runs_table.is_table_run(run)]
    args.out.write_text(build(runs, verdicts, records))
    detail = args.out.parent / "claims_detail.md"
    detail.write_text(detail_page(verdicts, args.data / "results"))
    print(f"wrote {args.out} and {detail} ({len(runs)} runs)")
    if args.readme:
        try:
            update_readme(Path(args.readme), [render_summary.readme_block(verdicts, records),
                                              render_runs.rerun_block(verdicts)])
        except (OSError, ValueError) as err:
            print(f"error: {err}", file=sys.stderr)
            return 1
        print(f"wrote the results and rerun-cost blocks of {args.readme}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
