"""src/report.py (Sec. VI): paper/REPORT.md opens with the verdict rules, Table II cell by cell and the claims,
rendered from paper/verdicts.json; the README's results block is rewritten from the same file; the causes
section lists the controls' verdict lines."""
import json

import pytest

from algorithms.names import PAPER_ALGORITHMS, PAPER_PROBLEMS
from analysis import claims, render, render_causes, render_runs, render_summary, render_table2
from analysis.records import NO_CONTROLS, UNJUDGED
from analysis.runs_table import RUNS_COLUMNS, load_runs, read_paper_table2, read_runs_table, runs_table
from synthetic_runs import synthetic, write_run


def verdicts_file(tmp_path, data):
    """verdicts.json of the run folders under ``data``, as the tables stage writes it."""
    path = tmp_path / "verdicts.json"
    path.write_text(claims.format_verdicts(claims.evaluate(runs_table(load_runs(data)[0]), read_paper_table2())))
    return path


def readme(tmp_path, body="intro\n"):
    path = tmp_path / "README.md"
    path.write_text(f"# R\n\n{body}{render.README_BEGIN}\nSTALE-BLOCK\n{render.README_END}\n\nafter\n"
                    f"{render.RERUN_BEGIN}\nSTALE-COST\n{render.RERUN_END}\n")
    return path


def test_the_report_has_its_sections_in_order_under_a_table_of_contents_and_its_cells_from_the_verdicts(tmp_path):
    import report

    data = tmp_path / "data"
    synthetic(data, {"pdrac": 30.0}, n=3)
    for seed, final in enumerate((76.0, 1000.0, 488.2)):
        write_run(data, "inverted_pendulum", "pdrac", seed, final, preset="authors", profile="claims",
                  steps=5_000_000)
    path = verdicts_file(tmp_path, data)
    args = ["--data", str(data), "--verdicts", str(path), "--out", str(tmp_path / "R.md"),
            "--readme", str(readme(tmp_path))]
    assert report.main(args) == 0
    text = (tmp_path / "R.md").read_text()
    headings = [line[3:] for line in text.splitlines() if line.startswith("## ")]
    assert headings == ["Contents", *report.SECTIONS]
    assert all(f"[{title}](#{report.anchor(title)})" in text for title in report.SECTIONS)
    assert report.anchor("Table II at the paper's budget") == "table-ii-at-the-papers-budget"
    verdicts = claims.read_verdicts(path)
    (cell,) = [c for b in verdicts["budgets"] if b["paper_budget"] for c in b["cells"]
               if (c["problem"], c["algo"]) == ("inverted_pendulum", "pdrac") and c["status"] != "not run"]
    assert cell["status"] == "lower" and cell["successes"] == 1
    assert render.cell_verdict(cell) in text and "1 of 3 runs reach 1000" in text           # the why column
    assert (tmp_path / "claims_detail.md").exists() and "[claims_detail.md](claims_detail.md)" in text
    block = (tmp_path / "README.md").read_text()
    assert block.startswith("# R\n\nintro\n" + render.README_BEGIN)
    assert render.README_END + "\n\nafter\n" + render.RERUN_BEGIN in block and block.endswith(render.RERUN_END + "\n")
    assert "STALE-" not in block and render_table2.compact_cell_table(verdicts)[2] in block


def test_a_readme_without_the_markers_or_a_foreign_verdicts_file_is_refused_in_one_line(tmp_path, capsys):
    import report

    data = tmp_path / "data"
    synthetic(data, {"pdrac": 30.0}, n=2)
    path = tmp_path / "README.md"
    path.write_text("# R\n\nno block\n")
    args = ["--data", str(data), "--verdicts", str(verdicts_file(tmp_path, data)), "--out", str(tmp_path / "R.md")]
    assert report.main([*args, "--readme", str(path)]) == 1
    assert "no generated block" in capsys.readouterr().err and path.read_text() == "# R\n\nno block\n"
    (tmp_path / "foreign.json").write_text(json.dumps({"rules": {"alpha": 0.1}}))
    args[3] = str(tmp_path / "foreign.json")
    assert report.main([*args, "--readme", ""]) == 1
    assert "not verdicts.json of these rules" in capsys.readouterr().err


def test_the_committed_pages_are_rendered_from_the_committed_verdicts():
    """The README's blocks and REPORT.md regenerate to the byte from paper/verdicts.json and the tables' data; the
    README's summary is on its first screen and REPORT.md stays a report (at most about 400 lines)."""
    import report
    from conftest import REPO_ROOT

    text = (REPO_ROOT / "README.md").read_text()
    begin, end = text.index(render.README_BEGIN), text.index(render.README_END) + len(render.README_END)
    block = text[begin:end].splitlines()
    verdicts = claims.read_verdicts()
    records = report.control_records(REPO_ROOT / "paper" / "tables")
    assert block == render_summary.readme_block(verdicts, records)
    assert text[:begin].count("\n") < 40                  # the summary on the first screen
    begin, end = text.index(render.RERUN_BEGIN), text.index(render.RERUN_END) + len(render.RERUN_END)
    assert text[begin:end].splitlines() == render_runs.rerun_block(verdicts)
    assert len((REPO_ROOT / "paper" / "REPORT.md").read_text().splitlines()) <= 400


def test_the_summary_says_what_reproduces_by_how_much_and_why_from_the_numbers():
    """render_summary.summary on the committed verdicts: at most 15 lines; a line per preset with its cells' counts,
    and the 5M matched control's IDP numbers as the strongest evidence on the cause."""
    import report
    from conftest import REPO_ROOT

    verdicts = claims.read_verdicts()
    records = report.control_records(REPO_ROOT / "paper" / "tables")
    lines = render_summary.summary(verdicts, records)
    assert len(lines) <= 15 and sum(len(line.split()) for line in lines) < 900      # about four minutes' reading
    table2 = next(line for line in lines if line.startswith("- **Table II**"))
    for budget in render.paper_budgets(verdicts):
        reproduced = sum(c["status"] == "reproduced" for c in budget["cells"])
        judged = sum(c["status"] not in UNJUDGED for c in budget["cells"])
        assert f"{reproduced} of {judged} reproduce" in table2
    idp = render_summary._matched_idp(records)
    assert idp and f"reaches {render.number(idp['mean'][1])}" in "\n".join(lines)


def test_the_causes_section_renders_the_controls_and_derivations_data(tmp_path):
    """Why the gaps, from the controls' and the derivations' JSON (never their Markdown): the 5M matched control's
    table and its statements with the runs per setting (a statement without data still named as not testable), the
    derivation checks, and the rho x K sweep not yet run."""
    import report

    tables = tmp_path / "paper" / "tables"
    tables.mkdir(parents=True)
    verdict = {"arm": "rac_matched", "statement": "PD-RAC beats RAC at equal steps", "status": "not supported",
               "settings": [["behind", ["Inverted Pendulum"]]], "family_size": 1, "mdd": []}
    untested = {**verdict, "arm": "rac", "statement": "PD-RAC beats RAC as run", "status": "not testable",
                "settings": []}
    row = {"arm": "rac_matched", "setting": "Inverted Pendulum", "n": [7, 5], "mean": [400.0, 900.0],
           "std": [10.0, 20.0], "status": "behind", "diff": -500.0}
    (tables / "matched_control.json").write_text(json.dumps({"verdicts": [verdict], "comparisons": [row]}))
    (tables / "matched_control_claims.json").write_text(json.dumps({"verdicts": [verdict, untested],
                                                                    "comparisons": [row]}))
    (tables / "derivations.json").write_text(json.dumps({"periodic-rule-is-reweighted-rac": {
        "passed": True, "note": "c_j measured"}}))
    text = "\n".join(report.causes_section(report.control_records(tables)))
    assert "| Inverted Pendulum | 400.0 ± 10.0 (7) | - | 900.0 ± 20.0 (5) | not testable | behind (-500.0) |" in text
    assert "(runs per setting, PD-RAC/RAC: Inverted Pendulum 7/5)" in text
    assert "- PD-RAC beats RAC at equal steps: **not supported** (Holm over 1 settings; behind in 1" in text
    assert "PD-RAC beats RAC as run: **not testable**" in text
    assert "`periodic-rule-is-reweighted-rac` PASS" in text and "rho and K" in text and "not run" in text


def test_a_report_of_no_runs_says_so(tmp_path):
    import report

    (tmp_path / "empty").mkdir()
    empty = tmp_path / "runs.csv"
    empty.write_text(",".join(RUNS_COLUMNS) + "\n")
    verdicts = claims.evaluate(read_runs_table(empty), read_paper_table2())
    (tmp_path / "v.json").write_text(claims.format_verdicts(verdicts))
    assert report.main(["--data", str(tmp_path / "empty"), "--verdicts", str(tmp_path / "v.json"), "--out",
                        str(tmp_path / "R.md"), "--readme", ""]) == 0
    text = (tmp_path / "R.md").read_text()
    assert "No training data yet" in text and "No runs at the paper's 5M samples yet" in text


def test_a_missing_verdicts_file_names_the_file(tmp_path, capsys):
    import report

    assert report.main(["--verdicts", str(tmp_path / "none.json"), "--out", str(tmp_path / "R.md"),
                        "--readme", ""]) == 1
    assert "none.json" in capsys.readouterr().err


def test_the_front_page_is_at_most_150_lines():
    """A reviewer's five minutes: the summary, Table II compact (a row per cell), the claims, how to rerun, where
    each equation lives."""
    from conftest import REPO_ROOT

    assert len((REPO_ROOT / "README.md").read_text().splitlines()) <= 150


def test_overlapping_generated_blocks_are_refused(tmp_path):
    import report

    path = tmp_path / "README.md"
    path.write_text(f"{render.RERUN_BEGIN}\n{render.README_BEGIN}\nx\n{render.README_END}\n{render.RERUN_END}\n")
    with pytest.raises(ValueError, match="generated blocks overlap"):
        report.update_readme(path, [[render.README_BEGIN, "a", render.README_END],
                                    [render.RERUN_BEGIN, "b", render.RERUN_END]])


def test_what_more_seeds_changed_marks_each_row_changed_or_same_and_lists_only_grown_cells():
    """render_runs.seeds_changed_section on a hand-made verdicts.json: a claim whose verdict moved is **changed**, one
    that held is *same* (with both MDDs), and a Table II cell appears only when it has more seeds than stage one's."""
    claim = {"claim": "better-than-rac", "budget": "claims/paper", "measure": "curve_area"}
    cell = {"problem": "lunar_lander", "algo": "pdrac", "budget": "claims/paper", "n_before": 5}
    verdicts = {"rules": {"power": 0.8, "paper_runs": 30}, "counts": {},
                "seeds_changed": {"first_stage_seeds": 5, "claims": [
                    {**claim, "before": "inconclusive", "mdd_before": 24.9, "after": "not supported",
                     "mdd_after": None},
                    {**claim, "budget": "claims/authors", "before": "inconclusive", "mdd_before": 849.7,
                     "after": "inconclusive", "mdd_after": 531.6}],
                    "cells": [{**cell, "before": "undecided", "after": "higher", "n_after": 10, "mdd_before": 26.4},
                              {**cell, "algo": "rac", "before": "higher", "after": "higher", "n_after": 10},
                              {**cell, "algo": "ars", "before": "higher", "after": "higher", "n_after": 5}]}}
    lines = render_runs.seeds_changed_section(verdicts)
    assert "| claim | preset | measure | seeds 0-4 | all seeds | verdict |" in lines
    assert "| PD-RAC clearly better than RAC on all six | paper | curve area | inconclusive (MDD 24.9) " \
           "| not supported | **changed** |" in lines
    assert "| PD-RAC clearly better than RAC on all six | authors | curve area | inconclusive (MDD 849.7) " \
           "| inconclusive (MDD 531.6) | same |" in lines
    assert ("| Lunar Lander Continuous | PD-RAC | paper | undecided (n = 5; MDD 26.4) | higher (n = 10) "
            "| **changed** |") in lines
    assert "| Lunar Lander Continuous | RAC | paper | higher (n = 5) | higher (n = 10) | same |" in lines
    assert not any(line.startswith("| Lunar Lander Continuous | ARS") for line in lines)      # no seeds added


def test_small_values_get_the_decimals_that_keep_them_from_printing_as_zero():
    assert render.digits_to_show([93.0, 0.4, 92.7, 93.3]) == 1
    assert render.digits_to_show([-0.0037, 0.002, -0.0051, -0.0022]) == 3        # MountainCar ARS: not "-0.0 ± 0.0"
    assert render.digits_to_show([0.0, 0.0, 0.0]) == 1                           # exact zeros need no more
    assert render.digits_to_show([1e-9]) == 4                                    # at most 4


def cell(problem, algo, status, mean, paper_mean, **extra):
    """A Table II cell of verdicts.json, as claims.evaluate_cells writes it."""
    return {"problem": problem, "algo": algo, "status": status, "n": 10, "paper": {"mean": paper_mean, "std": 0.07,
            "n": 30}, "ours": {"mean": mean, "std": 0.1, "ci95": [mean - 0.1, mean + 0.1]},
            "diff_pct": 100 * (mean - paper_mean) / abs(paper_mean) if paper_mean else None, "margin": 0.1 * paper_mean,
            **extra}


def test_the_readme_table_gives_each_preset_n_the_verdict_with_its_size_and_why():
    """One row per problem and algorithm: the paper's value, per preset n and the verdict with the difference as a %
    of the paper's (a significant difference inside the margin: "reproduced, within 10%"), an undecided cell with its
    MDD %, and the why of the cells that do not reproduce in a few words (Cause.brief), once where the presets agree."""
    unrun = [{"problem": p, "algo": a, "status": "not run", "paper": {"mean": 1.0, "std": 0.0, "n": 30}, "n": 0}
             for p in PAPER_PROBLEMS for a in PAPER_ALGORITHMS
             if p != "mountain_car" or a in ("ars", "ppo_linear")]
    budgets = [{"paper_budget": True, "preset": preset, "cells": unrun + [
        cell("mountain_car", "pdrac", status, mean, 92.79, p_holm=p_holm, test="Welch against the paper's summary"),
        cell("mountain_car", "rac", "undecided", 93.0, 91.1, mdd_pct=14.2, test="Welch against the paper's summary")]}
        for preset, status, mean, p_holm in (("paper", "reproduced", 93.0, 0.001), ("authors", "reproduced", 92.76,
                                                                                    0.5))]
    rows = [line for line in render_table2.compact_cell_table({"budgets": budgets}) if line.startswith("| MountainCar")]
    assert rows[0] == ("| MountainCar | PD-RAC | 93 | 10: **reproduced**, within 10% (+0.2%) | 10: **reproduced** "
                       "(0.0%) | - |")
    assert rows[1] == "| MountainCar | RAC | 91 | 10: undecided, MDD 14% | 10: undecided, MDD 14% | too few runs |"


def test_a_cell_verdict_carries_its_size_and_a_rank_tested_cell_names_its_test():
    higher = cell("lunar_lander", "pdrac", "higher", 210.0, 155.77, p_holm=1e-6,
                  test="Welch against the paper's summary")
    assert render.cell_verdict(higher) == "**higher** (+35%)"
    assert render.cell_verdict({**higher, "status": "undecided", "mdd_pct": 321.4}) == "undecided, MDD 321%"
    assert render.cell_verdict({**higher, "status": "undecided", "mdd_pct": 321.4}, with_mdd=False) == "undecided"
    rank = cell("mountain_car", "ars", "reproduced", -0.0037, 0.0, p=1.0, bound=0.0319, test="zero-spread rank test")
    assert render.cell_verdict(rank) == "**reproduced** (all 10 within ± 0.032)"
    off = {**rank, "status": "lower", "p_holm": 0.00038}
    assert render.cell_verdict(off) == "**lower** (rank test, Holm p = 0.00038)"
    assert render.percent(0.94, signed=True) == "+0.9%" and render.percent(-37.2, signed=True) == "-37%"


def stage_two_plan(in_stage_two_walker: list[bool]) -> dict:
    """A stage_two plan with one IP cell and BipedalWalker cells that run or stay as given."""
    cells = [{"cell": "inverted_pendulum/pdrac-paper", "problem": "inverted_pendulum", "in_stage_two": True}]
    cells += [{"cell": f"bipedal_walker/c{i}", "problem": "bipedal_walker", "in_stage_two": run}
              for i, run in enumerate(in_stage_two_walker)]
    return {"stage_two": {"seeds": 10, "tests": [], "cells": cells}, "rules": {"power": 0.8, "paper_runs": 30}}


@pytest.mark.parametrize("walker,says", [([False, False], "none could, so its 2 cells stay at the seeds they have."),
                                         ([True, False], "1 of its 2 cells, so 1 stay at the seeds they have."),
                                         ([True, True], "decided at 10 seeds a side: all its cells.")])
def test_the_stage_two_section_says_which_cells_it_runs(walker, says):
    text = "\n".join(render_runs.stage_two_section(stage_two_plan(walker)))
    assert "whatever its projection (1 cells, 5 runs: cheap enough to add seeds to every verdict)" in text
    assert says in text


def test_the_step_size_pattern_holds_only_where_both_halves_are_decided_its_way():
    """render_causes.step_size_pattern: "RAC with PD-RAC's step sizes ≥ PD-RAC > RAC" from PD-RAC's two comparisons;
    either half decided against it contradicts it."""
    def c(status):
        return {"status": status}

    pattern = render_causes.step_size_pattern
    assert pattern(c("ahead"), c("behind")) == pattern(c("ahead"), c("equivalent")) == "holds"
    assert pattern(c("behind"), c("behind")) == pattern(c("undecided"), c("ahead")) == "contradicted"
    assert pattern(c("equivalent"), c("behind")) == "contradicted"            # equivalence refutes "PD-RAC > RAC"
    assert pattern(c("ahead"), c("undecided")) == pattern(c("undecided"), c("behind")) == "undecided"
    assert pattern(c("ahead"), {"status": "not testable", "n": [1, 1]}) == "too few runs"
    assert pattern(None, c("not testable")) == pattern(None, None) == "not run"
    assert pattern({"status": "not testable", "n": [1, 1]}, {"status": "not testable", "n": [1, 0]}) == "too few runs"
    ceiling = {"status": "equivalent", "test": "no spread"}                # every arm at 1000, no spread
    assert pattern(ceiling, ceiling) == "uninformative" and pattern(ceiling, c("behind")) == "contradicted"


def _second_simulator_records():
    """A MuJoCo control's data (mujoco_control.json's shape) and the 5M Bullet control's (matched_control_claims)."""
    mujoco = {"bullet_twins": [{"problem": "mujoco_inverted_pendulum", "bullet": "inverted_pendulum"},
                               {"problem": "mujoco_inverted_double_pendulum", "bullet": "inverted_double_pendulum"}],
              "cells": [{"problem": "mujoco_inverted_double_pendulum", "arm": arm, "final_performance": values,
                         "best_policy_retest": values}
                        for arm, values in (("pdrac", [4000.0, 4200.0]), ("rac", [1000.0, 1100.0]),
                                            ("rac_matched", [9300.0, 9350.0]))]
              + [{"problem": "mujoco_inverted_pendulum", "arm": arm, "final_performance": [], "best_policy_retest": []}
                 for arm in ("pdrac", "rac", "rac_matched")],
              "comparisons": [
                  {"problem": "mujoco_inverted_double_pendulum", "arm": "rac", "measure": "final_performance",
                   "status": "ahead", "diff": 3050.0, "n": [2, 2]},
                  {"problem": "mujoco_inverted_double_pendulum", "arm": "rac_matched", "measure": "final_performance",
                   "status": "behind", "diff": -5225.0, "n": [2, 2]},
                  {"problem": "mujoco_inverted_double_pendulum", "arm": "rac_matched", "measure": "best_policy_retest",
                   "status": "ahead", "diff": 1.0, "n": [2, 2]},
                  *({"problem": "mujoco_inverted_pendulum", "arm": arm, "measure": "final_performance",
                     "status": "not testable", "n": [0, 0]} for arm in ("rac", "rac_matched"))]}
    bullet = {"comparisons": [
        {"setting": "Inverted Double Pendulum", "arm": "rac", "status": "ahead", "diff": 2755.7,
         "mean": [3988.1, 1232.4], "std": [426.2, 64.6], "n": [10, 10]},
        {"setting": "Inverted Double Pendulum", "arm": "rac_matched", "status": "behind", "diff": -5371.4,
         "mean": [3988.1, 9359.5], "std": [426.2, 0.05], "n": [10, 10]},
        {"setting": "Inverted Pendulum", "arm": "rac", "status": "undecided", "mdd": 787.4, "diff": 91.5,
         "mean": [406.6, 315.1], "std": [438.8, 472.6], "n": [10, 10]},
        {"setting": "Inverted Pendulum", "arm": "rac_matched", "status": "undecided", "mdd": 717.1, "diff": -409.3,
         "mean": [406.6, 815.8], "std": [438.8, 389.6], "n": [10, 10]}]}
    return mujoco, bullet


def test_the_second_simulator_is_read_beside_bullet_on_the_current_policy_task_by_task():
    """render_causes.second_simulator_rows / _table / _line and the summary's line: each MuJoCo task beside its
    Bullet twin, in the data's order, on the final performance (the Bullet control's measure, not the best-so-far
    comparison that says "ahead" here), the arms as mean ± std (n), the pattern per row; before any run, "not run"."""
    mujoco, bullet = _second_simulator_records()
    rows = render_causes.second_simulator_rows(mujoco, bullet)
    assert [(r["task"], r["simulator"], r["pattern"]) for r in rows] == [
        ("Inverted Pendulum", "Bullet", "undecided"), ("Inverted Pendulum", "MuJoCo", "not run"),
        ("Inverted Double Pendulum", "Bullet", "holds"), ("Inverted Double Pendulum", "MuJoCo", "holds")]
    assert rows[3]["arms"] == ["4100.0 ± 141.4 (2)", "1050.0 ± 70.7 (2)", "9325.0 ± 35.4 (2)"]
    assert rows[2]["arms"] == ["3988.1 ± 426.2 (10)", "1232.4 ± 64.6 (10)", "9359.5 ± 0.1 (10)"]
    table = render_causes.second_simulator_table(mujoco, bullet)
    assert table[3] == ("| Inverted Pendulum | MuJoCo | - | - | - | not testable | not testable | not run |")
    assert table[5].endswith("| ahead (+3050.0) | behind (-5225.0) | holds |")
    line = render_causes.second_simulator_line(mujoco, bullet, root="")
    assert "Inverted Double Pendulum: holds on MuJoCo (n = 2/2; holds on Bullet)" in line
    assert "Inverted Pendulum:" not in line and "(tables/mujoco_control.md)" in line
    summary = render_summary._second_simulator({**NO_CONTROLS, "mujoco_control": mujoco,
                                                 "matched_control_claims": bullet})
    assert summary.endswith("holds on Inverted Double Pendulum (Bullet: holds).")      # the numbers: the causes
    assert "not run yet" in render_causes.second_simulator_line(None, bullet)
    assert render_causes.second_simulator_table(None, bullet)[0].startswith("_The MuJoCo control has not been")
    assert "not run yet" in render_summary._second_simulator(NO_CONTROLS)


def test_the_solved_line_counts_each_mujoco_cells_runs_at_gymnasiums_threshold():
    """render_causes.solved_line from mujoco_control.json's cells: per problem its threshold and each arm's solved runs
    of its runs, in the arms' labels; nothing before any run."""
    mujoco = {"arm_labels": {"pdrac": "PD-RAC (authors)", "rac": "RAC (authors)"},
              "cells": [{"problem": "mujoco_inverted_pendulum", "arm": "pdrac", "final_performance": [1000.0, 400.0],
                         "solved_threshold": 950.0, "solved_runs": 1},
                        {"problem": "mujoco_inverted_pendulum", "arm": "rac", "final_performance": [1000.0],
                         "solved_threshold": 950.0, "solved_runs": 1}]}
    line = render_causes.solved_line(mujoco)
    assert line.endswith(": IP (MuJoCo), at 950: PD-RAC (authors) 1 of 2, RAC (authors) 1 of 1.")
    assert render_causes.solved_line({"cells": [{**mujoco["cells"][0], "final_performance": []}]}) == ""
    assert render_causes.solved_line(None) == ""


def test_the_conclusion_sentence_says_step_sizes_only_where_rac_at_pdracs_step_sizes_is_level_or_ahead():
    """render_summary._so: the one-sentence conclusion needs no supported lead claim, a problem where PD-RAC beats
    RAC as run and RAC given its step sizes is level with it or ahead, and no such problem where PD-RAC stays
    ahead of that RAC; a problem whose test of that RAC is undecided is named as left open, with its MDD."""
    def arms(own, matched, **extra):
        return {"rac": {"status": own}, "rac_matched": {"status": matched, **extra}}

    idp = ("Inverted Double Pendulum", arms("ahead", "behind"))
    ll = ("Lunar Lander Continuous", arms("ahead", "undecided", mdd=20.4, mdd_pct=13.1))
    text = render_summary._so(False, [idp, ll])
    assert text == (" So where PD-RAC beats RAC as the authors ran them, RAC given PD-RAC's step sizes does better "
                    "than PD-RAC on Inverted Double Pendulum: there the step sizes alone reach PD-RAC's level, and "
                    "PD-RAC's update as the authors coded it adds nothing detectable at 5M; left open: Lunar Lander "
                    "Continuous (undecided, MDD 13%).")
    assert render_summary._so(False, [idp, ("Swingup", {"rac": {"status": "ahead"}})]).endswith(
        "left open: Swingup (not run).")
    level = render_summary._so(False, [("Swingup", arms("ahead", "equivalent")), idp])
    assert "matches PD-RAC within the margin on Swingup; does better than PD-RAC on Inverted Double" in level
    assert render_summary._so(True, [idp]) == ""                        # a supported lead: no such sentence
    assert render_summary._so(False, [ll]) == ""                        # nothing level or ahead of PD-RAC
    assert render_summary._so(False, [idp, ("Swingup", arms("ahead", "ahead"))]) == ""   # PD-RAC ahead somewhere


def test_the_summary_lines_count_by_preset_and_name_the_preset_where_only_one_has_runs():
    """_cell_counts: one preset's cells by verdict, the lower ones with their gaps, the undecided ones' MDD range
    collapsed where its ends print alike; _claims_line says "under each preset" ("under either" after "none") with
    two presets and names the one preset otherwise."""
    cells = [cell("mountain_car", "pdrac", "reproduced", 93.0, 92.79),
             cell("inverted_double_pendulum", "pdrac", "lower", 441.0, 9271.13),
             cell("lunar_lander", "rac", "undecided", 10.0, 100.0, mdd=12.0, mdd_pct=12.0),
             cell("lunar_lander", "ars", "undecided", 10.0, 100.0, mdd=12.04, mdd_pct=12.04),
             {**cell("bipedal_walker", "ppo_linear", "not testable", 1.0, 146.32), "n": 1}]
    budget = {"preset": "paper", "paper_budget": True, "cells": cells, "claims": []}
    assert render_summary._cell_counts(budget) == ("1 of 4 reproduce, 0 higher, 1 lower (IDP PD-RAC -95%), "
                                                   "2 undecided (MDD 12%), 1 with one run")
    one = render_summary._claims_line([budget])
    assert "none is supported with Table I's settings" in one and "either" not in one
    two = render_summary._claims_line([budget, {**budget, "preset": "authors"}])
    assert "none is supported under either preset" in two
    assert "not run under each preset" in two                # a claim without results under both


def test_one_runs_cost_is_priced_on_its_named_machine_and_a_cell_made_elsewhere_says_where():
    cost = {"profile": "claims", "machine": "AMD EPYC", "machines": ["AMD EPYC", "Xeon"],
            "median_core_minutes": {"bipedal_walker": {"pdrac": 56.2, "rac": 28.0}, "mountain_car": {"ars": 0.44}},
            "elsewhere": [["bipedal_walker", "pdrac", "Xeon"]]}
    lines = render_runs.rerun_table({"counts": {"one_run": cost}})
    assert lines[0].startswith("Core-minutes of one claims run (5M samples, Table I's settings, one core) on AMD EPYC, "
                               "the machine that made the most of them")
    assert "*: no run of that cell was made there, the median of its runs (Bipedal Walker PD-RAC on Xeon)" in lines[0]
    assert "| Bipedal Walker | 56* | 28 | - |" in lines and "| Mountain Car Continuous | - | - | 0.4 |" in lines
    assert "*:" not in render_runs.rerun_table({"counts": {"one_run": {**cost, "elsewhere": []}}})[0]


def test_a_5m_control_comparison_gives_its_mdd_as_a_percent_of_the_papers_value_where_it_has_that_scale():
    undecided = {"status": "undecided", "mdd": 787.4, "mdd_pct": 78.7, "diff": 91.5}
    assert render_causes.comparison_verdict(undecided) == "undecided, MDD 79%"
    assert render_causes.comparison_verdict({**undecided, "mdd_pct": None}) == "undecided, MDD 787.4"
    assert render_causes.comparison_verdict({**undecided, "status": "ahead"}) == "ahead (+91.5)"
    statement = {"statement": "S", "status": "not supported", "family_size": 2, "settings": [["undecided", ["IP"]]],
                 "mdd": [["IP", 787.4]], "mdd_pct": [["IP", 78.7]]}
    assert render_causes.control_line(statement).endswith("undecided in 1 (IP); MDD IP 79%)")
    assert render_causes.control_line({**statement, "mdd_pct": []}).endswith("MDD IP 787.4)")   # 170k: no scale


def test_the_summary_says_which_of_the_authors_departures_alone_closes_a_gap():
    """The switch table's findings (causes.switch_findings) reach the summary, problem by problem."""
    import report
    from conftest import REPO_ROOT

    controls = report.control_records(REPO_ROOT / "paper" / "tables")
    rows = [{"problem": "inverted_pendulum", "switch": "Adam -> plain steps", "paper_status": "reproduced",
             "status": "ahead", "values": [1000.0, 1000.0]}]
    lines = render_summary.summary(claims.read_verdicts(), {**controls, "authors_switches": {"rows": rows}})
    line = next(line for line in lines if line.startswith("- **The authors' departures one at a time**"))
    assert line.endswith("InvertedPendulum: closed alone by Adam -> plain steps (n = 2) (1 of 1 switches run).")
    assert not any("departures one at a time" in line
                   for line in render_summary.summary(claims.read_verdicts(), {**controls, "authors_switches": None}))
