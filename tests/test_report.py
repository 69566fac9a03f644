"""src/report.py (Sec. VI): paper/REPORT.md opens with the verdict rules, Table II cell by cell and the claims,
rendered from paper/verdicts.json; the README's results block is rewritten from the same file; the causes
section lists the controls' verdict lines."""
import json

import pytest

from analysis import claims, render
from analysis.runs_table import RUNS_COLUMNS, load_runs, read_paper_table2, read_runs_table, runs_table
from synthetic_runs import synthetic, write_run


def verdicts_file(tmp_path, data):
    """verdicts.json of the run folders under ``data``, as the tables stage writes it."""
    path = tmp_path / "verdicts.json"
    path.write_text(claims.format_verdicts(claims.evaluate(runs_table(load_runs(data)[0]), read_paper_table2())))
    return path


def readme(tmp_path, body="intro\n"):
    path = tmp_path / "README.md"
    path.write_text(f"# R\n\n{body}{render.README_BEGIN}\nold\n{render.README_END}\n\nafter\n"
                    f"{render.RERUN_BEGIN}\nold cost\n{render.RERUN_END}\n")
    return path


def test_the_report_opens_with_the_rules_the_cells_and_the_claims(tmp_path):
    data = tmp_path / "data"
    synthetic(data, {"pdrac": 30.0}, n=3)
    for seed, final in enumerate((76.0, 1000.0, 488.2)):
        write_run(data, "inverted_pendulum", "pdrac", seed, final, preset="authors", profile="claims",
                  steps=5_000_000)
    import report

    args = ["--data", str(data), "--verdicts", str(verdicts_file(tmp_path, data)), "--out", str(tmp_path / "R.md"),
            "--readme", str(readme(tmp_path))]
    assert report.main(args) == 0
    text = (tmp_path / "R.md").read_text()
    opening = text.split("\n## ")[1]
    assert opening.startswith("Table II and the claims of Sec. VI, cell by cell")
    assert "How a verdict is reached" in opening and "Holm within each claim's own family" in opening
    assert "| InvertedPendulum | PD-RAC | 1000.00 ± 0.00 | 521.4 ± 462.9" in opening
    assert "**lower** (1 of 3 at the cap; the paper's 30 of 30: Fisher p" in opening
    assert '| Sec. VI-A: "the proposed algorithm PD-RAC performed clearly better than RAC across all six problems" |' \
        in opening
    assert "paper preset, synthetic (20,000 samples)" not in opening and "synthetic (20,000 samples)" in opening
    block = (tmp_path / "README.md").read_text()
    assert block.startswith("# R\n\nintro\n" + render.README_BEGIN)
    assert render.README_END + "\n\nafter\n" + render.RERUN_BEGIN in block and block.endswith(render.RERUN_END + "\n")
    assert "old" not in block and "| InvertedPendulum | 1000; (a) 521 lower | 215; not run |" in block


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


def test_the_committed_readme_block_is_rendered_from_the_committed_verdicts_and_fits_40_lines():
    from conftest import REPO_ROOT

    text = (REPO_ROOT / "README.md").read_text()
    begin, end = text.index(render.README_BEGIN), text.index(render.README_END) + len(render.README_END)
    block = text[begin:end].splitlines()
    import report

    verdicts = claims.read_verdicts()
    assert block == render.readme_block(verdicts, report.control_records(REPO_ROOT / "paper" / "tables"))
    assert len(block) <= 40
    assert text[:begin].count("\n") < 40                  # on the first screen
    begin, end = text.index(render.RERUN_BEGIN), text.index(render.RERUN_END) + len(render.RERUN_END)
    assert text[begin:end].splitlines() == render.rerun_block(verdicts)


def test_the_causes_section_renders_the_controls_and_derivations_data(tmp_path):
    """What might explain the PD-RAC-RAC gap, from the controls' and the derivations' JSON (never their Markdown): the
    matched-settings control's statements (170k, and at 5M the runs per setting), a statement without data left
    out at 5M, the derivation checks' notes, the rho x K sweep's problems."""
    import report

    tables = tmp_path / "paper" / "tables"
    tables.mkdir(parents=True)
    verdict = {"arm": "rac_matched", "statement": "PD-RAC beats RAC at equal steps", "status": "not supported",
               "settings": {"behind": ["Inverted Pendulum"]}, "family_size": 1, "mdd": []}
    untested = {**verdict, "arm": "rac", "statement": "PD-RAC beats RAC as run", "status": "not testable"}
    row = {"arm": "rac_matched", "setting": "Inverted Pendulum", "n": [7, 5]}
    verdict = {**verdict, "settings": [["behind", ["Inverted Pendulum"]]]}
    untested = {**untested, "settings": []}
    (tables / "matched_control.json").write_text(json.dumps({"verdicts": [verdict], "comparisons": [row]}))
    (tables / "matched_control_claims.json").write_text(json.dumps({"verdicts": [verdict, untested],
                                                                    "comparisons": [row]}))
    (tables / "derivations.json").write_text(json.dumps({"periodic-rule-is-reweighted-rac": {
        "passed": True, "note": "c_j measured"}}))
    text = "\n".join(report.causes_section(report.control_records(tables)))
    assert ("- Matched-settings control ([tables/matched_control.md](tables/matched_control.md)): PD-RAC beats RAC at "
            "equal steps: **not supported** (Holm over 1 settings; behind in 1 (Inverted Pendulum))") in text
    assert "(5M; runs per setting, PD-RAC/RAC: Inverted Pendulum 7/5;" in text and "PD-RAC beats RAC as run" not in text
    assert "- Derivation `periodic-rule-is-reweighted-rac` PASS: c_j measured" in text
    assert "`periodic-rule-moves-like-rac`: not yet checked" in text and "rho x K sensitivity: not yet run" in text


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
    """render.seeds_changed_section on a hand-made verdicts.json: a claim whose verdict moved is **changed**, one that
    held is *same* (with both MDDs), and a Table II cell appears only when it has more seeds than stage one's."""
    claim = {"claim": "better-than-rac", "budget": "claims/paper", "measure": "curve_area"}
    cell = {"problem": "lunar_lander", "algo": "pdrac", "budget": "claims/paper", "n_before": 5}
    verdicts = {"rules": {"power": 0.8, "paper_runs": 30}, "counts": {},
                "seeds_changed": {"first_stage_seeds": 5, "claims": [
                    {**claim, "before": "inconclusive", "mdd_before": 24.9, "after": "not supported",
                     "mdd_after": None},
                    {**claim, "budget": "claims/authors", "before": "inconclusive", "mdd_before": 849.7,
                     "after": "inconclusive", "mdd_after": 531.6}],
                    "cells": [{**cell, "before": "consistent", "after": "higher", "n_after": 10, "mdd_before": 26.4},
                              {**cell, "algo": "rac", "before": "higher", "after": "higher", "n_after": 10},
                              {**cell, "algo": "ars", "before": "higher", "after": "higher", "n_after": 5}]}}
    lines = render.seeds_changed_section(verdicts)
    assert "| claim | preset | measure | seeds 0-4 | all seeds | verdict |" in lines
    assert "| PD-RAC clearly better than RAC on all six | paper | curve area | inconclusive (MDD 24.9) " \
           "| not supported | **changed** |" in lines
    assert "| PD-RAC clearly better than RAC on all six | authors | curve area | inconclusive (MDD 849.7) " \
           "| inconclusive (MDD 531.6) | same |" in lines
    assert ("| Lunar Lander Continuous | PD-RAC | paper | consistent (n = 5; MDD 26.4) | higher (n = 10) "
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
            "n": 30}, "ours": {"mean": mean, "std": 0.1, "ci95": [mean - 0.1, mean + 0.1]}, **extra}


def test_the_readme_table_shows_the_decimals_that_tell_a_higher_cell_from_the_papers_value():
    """92.79 against our 93.00 prints "93; ours 93 higher" at whole numbers: the cell gets one decimal, both presets
    alike; a cell whose whole numbers differ stays whole."""
    unrun = [{"problem": p, "algo": a, "status": "not run", "paper": {"mean": 1.0, "std": 0.0, "n": 30}}
             for p in render.PROBLEM_NAMES for a in render.ALGORITHM_IDS
             if p != "mountain_car" or a in ("ars", "ppo_linear")]
    budgets = [{"paper_budget": True, "preset": preset, "cells": unrun + [
        cell("mountain_car", "pdrac", "higher" if preset == "paper" else "reproduced", mean, 92.79),
        cell("mountain_car", "rac", "higher", 93.0, 91.1)]}
        for preset, mean in (("paper", 93.0), ("authors", 92.76))]
    row = next(line for line in render.compact_cell_table({"budgets": budgets}) if line.startswith("| MountainCar"))
    assert "| 92.8; ours 93.0 higher, (a) 92.8 reproduced | 91; ours 93 higher, (a) 93 higher |" in row


def test_a_reproduced_cell_names_the_test_that_licensed_it():
    tost = cell("mountain_car", "pdrac", "reproduced", 92.76, 92.79, p_tost_holm=1.4e-22, margin=9.279,
                test="Welch against the paper's summary")
    assert render.cell_verdict(tost) == "**reproduced** (TOST Holm p < 1e-4 within ± 9.28)"
    rank = cell("mountain_car", "ars", "reproduced", -0.0037, 0.0, p=1.0, bound=0.0319, test="zero-spread rank test")
    assert render.cell_verdict(rank) == ("**reproduced** (zero-spread rank test: all 10 runs within ± 0.032, outside "
                                         "the Holm family)")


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
    text = "\n".join(render.stage_two_section(stage_two_plan(walker)))
    assert "whatever its projection (1 cells, 5 runs: cheap enough to add seeds to every verdict)" in text
    assert says in text
