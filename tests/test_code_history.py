"""The authors' code of 21 November 2018 at 5M (src/code_history.py): which cells it changes and how, and the two
readings of each cell (against the paper's value, and against the last commit's runs of the cell)."""
import json
from pathlib import Path

import numpy as np
import pytest

import code_history as ch
from algorithms.presets import AUTHORS_CODE_2018_11_21, code_state_overrides, preset_values
from analysis import causes, render, render_causes
from analysis.records import NO_CONTROLS
from analysis.runs_table import Run, read_paper_table2
from synthetic_runs import final_runs, retested_runs


def test_the_cells_take_the_settings_of_that_day_on_top_of_the_authors_preset():
    assert code_state_overrides("lunar_lander", "rac") == {"alpha": 5e-5, "beta": 5e-6}
    assert code_state_overrides("lunar_lander", "ars") == {"step_size": 0.005, "noise": 0.025}
    assert code_state_overrides("inverted_double_pendulum", "pdrac") == {"K": 3}
    assert code_state_overrides("lunar_lander", "pdrac") == {}          # PD-RAC's Gym settings did not change
    cells = ch.history_cells([0, 1])
    assert list(cells) == list(ch.CELLS)
    assert {cell: [s.seed for s in specs] for cell, specs in cells.items()} == {
        cell: [0, 1, 5, 6, 7, 8, 9] if cell[0] == "inverted_pendulum" else [0, 1] for cell in ch.CELLS}   # MORE_SEEDS
    spec = cells["lunar_lander", "ppo_linear"][1]
    assert (spec.preset, spec.overrides, spec.steps, spec.profile, spec.seed) == (
        "authors", {"alpha": 3e-5, "beta": 3e-5}, 5_000_000, "claims", 1)
    last = ch.last_commit_cells({cell: [0] for cell in ch.CELLS})["lunar_lander", "ppo_linear", "last commit"][0]
    assert (last.preset, last.overrides) == ("authors", {})


def test_the_comparisons_take_the_seeds_the_cell_has_run_and_the_page_names_the_added_ones():
    """The last commit's and the RAC arms' runs are those of the seeds the cell of 21 November has complete, so a
    cell whose MORE_SEEDS are still running is compared at the seeds it has."""
    history = {("inverted_pendulum", "pdrac"): retested_runs([1000.0, 500.0]), ("lunar_lander", "rac"): []}
    for run, seed in zip(history["inverted_pendulum", "pdrac"], (0, 7), strict=True):
        run.meta["spec"]["seed"] = seed
    ran = ch.ran_seeds(history)
    assert ran == {("inverted_pendulum", "pdrac"): [0, 7], ("lunar_lander", "rac"): []}
    seeds = {**{cell: [] for cell in ch.CELLS}, **ran}
    assert [s.seed for s in ch.last_commit_cells(seeds)["inverted_pendulum", "pdrac", "last commit"]] == [0, 7]
    assert [s.seed for s in ch.step_size_cells(seeds)["inverted_pendulum", "rac", "rac_matched"]] == [0, 7]
    assert ch.last_commit_cells(seeds)["lunar_lander", "rac", "last commit"] == []
    assert "(Inverted Pendulum also 5, 6, 7, 8, 9: where five left" in ch._more_seeds([0, 1, 2, 3, 4])
    assert ch._more_seeds(list(range(10))) == ""                        # nothing added to seeds 0-9


@pytest.mark.parametrize("family, problem", [("gym", "lunar_lander"), ("bullet", "inverted_double_pendulum")])
def test_every_setting_of_that_day_differs_from_the_last_commits(family, problem):
    """Each entry of AUTHORS_CODE_2018_11_21 changes what the authors preset runs (none restates it)."""
    for algo, fields in AUTHORS_CODE_2018_11_21[family].items():
        now = preset_values("authors", problem, algo)
        assert fields and all(now[k] != v for k, v in fields.items()), (family, algo)
    assert code_state_overrides("inverted_pendulum_swingup", "ars") == {"noise": 0.025}
    assert code_state_overrides("inverted_pendulum", "ppo_linear") == {"alpha": 3e-5, "beta": 3e-5}
    assert code_state_overrides("inverted_pendulum", "rac") == {}        # Bullet's RAC rate did not change


def test_a_cell_the_code_of_that_day_does_not_change_is_refused(monkeypatch):
    monkeypatch.setattr(ch, "CELLS", (("lunar_lander", "pdrac"),))
    with pytest.raises(ValueError, match="equals the authors preset"):
        ch.history_cells([0])


def test_each_cell_is_read_against_the_paper_and_against_the_last_commit():
    rng = np.random.default_rng(0)
    ll, idp = "lunar_lander", "inverted_double_pendulum"
    loaded = {(ll, "rac"): retested_runs(-17 + 3 * rng.standard_normal(5)),            # the paper's -16.73 ± 37.79
              (ll, "rac", "last commit"): retested_runs(200 + 5 * rng.standard_normal(5)),
              (ll, "ars"): retested_runs(250 + 5 * rng.standard_normal(5)),            # far above the paper's -77
              (ll, "ars", "last commit"): retested_runs(250 + 5 * rng.standard_normal(5)),
              (idp, "pdrac"): retested_runs(9280 + 20 * rng.standard_normal(5)),       # the paper's 9271.13 ± 131.03
              (idp, "pdrac", "last commit"): retested_runs(3700 + 50 * rng.standard_normal(5)),
              ("inverted_pendulum", "pdrac"): retested_runs([1000.0])}                   # one run: not testable
    rows = {(r["problem"], r["algo"]): r for r in ch.comparisons(loaded, read_paper_table2())}
    assert list(rows) == list(ch.CELLS)
    rac, ars, pdrac = rows[ll, "rac"], rows[ll, "ars"], rows[idp, "pdrac"]
    assert (pdrac["paper_status"], pdrac["status"]) == ("reproduced", "ahead")
    assert (ars["paper_status"], ars["status"]) == ("higher", "equivalent")
    assert (rac["paper_status"], rac["status"]) == ("undecided", "behind")     # 10% of -16.73 is no margin at all
    assert rac["against_paper"]["family"]["size"] == 3                            # the cells with two runs
    assert rac["against_last_commit"]["p_holm"] >= rac["against_last_commit"]["p"]
    assert rac["against_last_commit"]["margin"] == pytest.approx(0.1 * 155.77)     # 10% of the paper's PD-RAC
    last_idp = np.mean(ch.retested(loaded[idp, "pdrac", "last commit"]))
    assert pdrac["against_last_commit"]["margin"] == pytest.approx(0.1 * last_idp)  # far below the paper's scale
    assert rows["inverted_pendulum", "pdrac"]["paper_status"] == "not testable"
    assert rows[ll, "ppo_linear"]["paper_status"] == "not run"
    page = ch.build(list(rows.values()), [], read_paper_table2(), [0, 1, 2, 3, 4], "cmd")
    assert "| Lunar Lander Continuous | RAC | alpha 5e-05, beta 5e-06 | -16.73 ± 37.79 | 5 |" in page
    assert "| higher | **closes it** |" in page and "| equivalent | no (above) |" in page
    findings = causes.history_findings(json.loads(ch.results_json(list(rows.values()), [])))
    assert findings[idp, "pdrac"].endswith("(n = 5), reproduced (" + render.percent(
        rows[idp, "pdrac"]["against_paper"]["diff_pct"], signed=True) + ") against the paper")    # render.cell_verdict
    assert "(n = 5), undecided, MDD " in findings[ll, "rac"]
    assert findings["inverted_pendulum", "pdrac"] == "one run so far, 1000.0 (a test needs two)"
    assert findings[ll, "ppo_linear"] == causes.NOT_RUN_YET


def test_the_campaigns_rac_arms_stand_for_that_days_where_it_changes_no_step_size(monkeypatch):
    cells = ch.step_size_cells({cell: [0, 1] for cell in ch.PDRAC_CELLS})
    idp = "inverted_double_pendulum"
    assert list(cells) == [(p, "rac", arm) for p, _ in ch.PDRAC_CELLS for arm in ch.STEP_SIZE_ARMS]
    pdrac = preset_values("authors", idp, "pdrac")
    own, matched = cells[idp, "rac", "rac"][1], cells[idp, "rac", "rac_matched"][1]
    assert (own.algo, own.preset, own.overrides, own.steps, own.seed) == ("rac", "authors", {}, 5_000_000, 1)
    assert matched.overrides == {"alpha": pdrac["alpha"], "beta": pdrac["beta"]}
    monkeypatch.setattr(ch, "PDRAC_CELLS", (("lunar_lander", "pdrac"),))        # that day changed RAC's Gym rate
    with pytest.raises(ValueError, match="changes a step size there"):
        ch.step_size_cells({cell: [0] for cell in ch.PDRAC_CELLS})
    monkeypatch.setattr(ch, "PDRAC_CELLS", ((idp, "pdrac"),))
    monkeypatch.setattr(ch, "code_state_overrides", lambda problem, algo: {"K": 3, "beta": 1e-5} if algo == "pdrac"
                        else {})                                             # a PD-RAC step size changed that day
    with pytest.raises(ValueError, match="changes a step size there"):
        ch.step_size_cells({cell: [0] for cell in ch.PDRAC_CELLS})


def test_pdrac_with_that_days_k_is_read_against_rac_at_its_step_sizes_on_the_current_policy():
    rng = np.random.default_rng(1)
    idp, ip = "inverted_double_pendulum", "inverted_pendulum"
    paper = {**read_paper_table2(), ("rac", idp): (9000.0, 50.0)}    # a PD-RAC-RAC lead of 271.13 < 10% of 9271.13
    loaded = {(idp, "pdrac"): final_runs(9300 + 20 * rng.standard_normal(5)),    # above the paper's 9271.13
              (idp, "rac", "rac"): final_runs(1260 + 50 * rng.standard_normal(5)),
              (idp, "rac", "rac_matched"): final_runs(9359.4 + 0.05 * rng.standard_normal(5)),
              (idp, "pdrac", "last commit"): retested_runs([1.0, 2.0]),          # not this comparison's runs
              (ip, "pdrac"): final_runs([1000.0]), (ip, "rac", "rac_matched"): final_runs([1000.0, 10.0])}
    rows = ch.step_size_comparisons(loaded, paper)
    by = {(r["problem"], r["arm"]): r for r in rows}
    assert [by[idp, arm]["status"] for arm in ("rac", "rac_matched")] == ["ahead", "equivalent"]
    assert by[idp, "rac_matched"]["margin"] == pytest.approx(927.113)   # 10% of the paper's PD-RAC: the smaller
    assert by[idp, "rac"]["margin"] == pytest.approx(271.13)            # capped by the paper's PD-RAC-RAC lead
    assert by[idp, "rac_matched"]["family"]["size"] == 1 and by[ip, "rac_matched"]["status"] == "not testable"
    assert by[idp, "rac"]["diff_pct"] == pytest.approx(100 * by[idp, "rac"]["diff"] / 9271.13)
    section = ch.step_size_section(rows)
    own_name, matched_name = "RAC (authors)", "RAC with PD-RAC's alpha, beta (authors)"
    assert [(cells[0], cells[2]) for line in section if line.startswith("| Inverted")
            for cells in [line.split(" | ")]] == [("| Inverted Double Pendulum", own_name),
                                                   ("| Inverted Double Pendulum", matched_name),
                                                   ("| Inverted Pendulum", own_name),
                                                   ("| Inverted Pendulum", matched_name)]   # a problem's arms together
    text = "\n".join(section)
    assert "| RAC with PD-RAC's alpha, beta (authors) | 9359.4 ± 0.0 (5) |" in text
    assert text.count("| equivalent (TOST, margin ±927.1) |") == 1 and text.count("| PD-RAC ahead |") == 1
    record = json.loads(ch.results_json([], rows))
    finding = causes.step_size_findings(record)
    assert list(finding) == [idp]
    assert finding[idp].startswith("PD-RAC reaches 9") and finding[idp].endswith(
        "(n = 5): equivalent (TOST, margin ±927.1)")
    assert "and RAC at PD-RAC's step sizes 9359.4" in finding[idp]
    from analysis import render_summary
    controls = {**NO_CONTROLS, "code_history": record}
    assert render_summary._k3_idp(controls) == f"; with their code of 21 November 2018 (K = 3; current policy), " \
                                               f"{finding[idp]}"
    assert render_summary._k3_idp(NO_CONTROLS) == ""
    step = next(line for line in render_causes.cause_lines(controls, root="") if line.startswith("- **Step sizes**"))
    assert f"(K = 3; 5M, current policy): IDP {finding[idp]} ([table](tables/code_history.md))." in step


def test_the_why_names_the_code_of_that_day_or_says_it_had_the_last_commits_settings():
    findings = {("lunar_lander", "rac"): "12.0 ± 3.0 (n = 5), closes the gap"}
    assert causes.history_text("lunar_lander", "rac", findings).endswith("): 12.0 ± 3.0 (n = 5), closes the gap")
    assert "the last commit's settings for this cell" in causes.history_text("lunar_lander", "pdrac", findings)
    assert "not run on this cell" in causes.history_text("mountain_car", "rac", findings)
    waiting = {("lunar_lander", "rac"): causes.NOT_RUN_YET}
    assert causes.history_text("lunar_lander", "rac", waiting) == ("the authors' code of 21 November 2018 (E23): "
                                                                   + causes.NOT_RUN_YET)
    record = {"rows": [{"problem": "lunar_lander", "algo": "rac", "values": [10.0, 14.0], "paper_status": "undecided",
                        "against_paper": {"status": "undecided", "mdd": 60.0, "paper": {"mean": -16.73}}}]}
    lines = render_causes.cause_lines({**NO_CONTROLS, "code_history": record}, root="")
    history = next(line for line in lines if line.startswith("- **An earlier state of the authors' code**"))
    assert "LunarLander RAC: 12.0 ± 2.8 (n = 2), undecided, MDD 60.0 against the paper" in history
    empty = {"rows": [{**record["rows"][0], "values": []}]}
    assert "5M samples): not run yet (`./run_all.sh history`" in next(
        line for line in render_causes.cause_lines({**NO_CONTROLS, "code_history": empty}, root="")
        if line.startswith("- **An earlier state"))


def test_the_dry_run_lists_every_run_and_trains_nothing(tmp_path, capsys):
    assert ch.main(["--dry-run", "--data", str(tmp_path), "--seeds", "0-1"]) == 0
    out = capsys.readouterr().out
    assert f"{2 * len(ch.CELLS) + 5} runs x 5,000,000 samples, 0 complete" in out          # IP's MORE_SEEDS
    assert "lunar_lander/rac-authors-alpha5e-05-beta5e-06/seed1" in out and not any(tmp_path.iterdir())
    assert ch.main(["--dry-run", "--data", str(tmp_path), "--seeds", "2-4", "--cells",
                    "inverted_pendulum/pdrac,inverted_double_pendulum/pdrac"]) == 0
    out = capsys.readouterr().out
    assert "11 runs x 5,000,000 samples" in out and "lunar_lander" not in out
    with pytest.raises(SystemExit):
        ch.main(["--dry-run", "--cells", "lunar_lander/pdrac"])
    assert "--cells: unknown lunar_lander/pdrac" in capsys.readouterr().err


def test_the_table_of_no_runs_yet_says_so_and_bad_seeds_are_refused(tmp_path, capsys):
    out = tmp_path / "paper"
    assert ch.main(["--no-train", "--data", str(tmp_path / "none"), "--out-dir", str(out), "--seeds", "0-1"]) == 0
    page = (out / "tables" / "code_history.md").read_text()
    assert page.count("| 0 | - | - | - |") == len(ch.CELLS)
    data = json.loads((out / "tables" / "code_history.json").read_text())
    assert [[r["problem"], r["algo"]] for r in data["rows"]] == [list(c) for c in ch.CELLS]
    with pytest.raises(SystemExit):
        ch.main(["--seeds", "x", "--no-train"])
    assert "seed" in capsys.readouterr().err


def test_the_summary_says_what_the_code_of_that_day_gave_beside_the_papers_value():
    from analysis import render_summary

    assert render_summary._code_history(NO_CONTROLS).endswith("not run yet (`./run_all.sh history`).")
    row = {"problem": "lunar_lander", "algo": "ars", "values": [-150.0, -140.0], "paper_status": "undecided",
           "against_paper": {"status": "undecided", "mdd": 80.0, "paper": {"mean": -77.04}}}
    waiting = {**row, "algo": "rac", "values": [], "against_paper": {"paper": {"mean": -16.73}}}
    line = render_summary._code_history({**NO_CONTROLS, "code_history": {"rows": [row, waiting]}})
    assert line.endswith("re-tested): LunarLander ARS: -145.0 ± 7.1 (n = 2), undecided, MDD 80.0 against the "
                         "paper.")          # the MDD in return units (the paper's value is below 0); not run: left out


def test_the_figure_has_a_panel_per_cell_with_both_arms_and_the_papers_value():
    import matplotlib

    matplotlib.use("Agg")
    rng = np.random.default_rng(1)

    def runs(level, n):
        return [Run(Path(f"seed{i}"), {"spec": {"seed": i}}, np.arange(0, 50_000, 10_000), level + rng.random(5),
                    np.zeros(5)) for i in range(n)]

    loaded = {("lunar_lander", "rac"): runs(0.0, 2), ("lunar_lander", "rac", "last commit"): runs(200.0, 3)}
    fig = ch.make_figure(loaded, read_paper_table2())
    visible = [ax for ax in fig.axes if ax.get_visible()]
    assert len(visible) == len(ch.CELLS)                              # a seventh cell would get a panel, not be lost
    gids = [{line.get_gid() for line in ax.get_lines()} for ax in visible]
    assert {"mean history", "mean last commit", "paper"} <= gids[0]
    assert all("paper" in g and "mean history" not in g for g in gids[1:])
    assert visible[0].get_title().endswith("(runs: 2 / 3)")
    assert "no runs yet" in [t.get_text() for t in visible[1].texts]


def test_a_cell_the_code_of_that_day_reproduces_says_so_first_with_the_setting_that_differs():
    record = {"rows": [{"problem": "inverted_double_pendulum", "algo": "pdrac", "overrides": {"K": 3},
                        "values": [9000.0, 9300.0], "paper_status": "reproduced",
                        "against_paper": {"status": "reproduced", "diff_pct": -1.3, "paper": {"mean": 9271.13}}},
                       {"problem": "lunar_lander", "algo": "rac", "overrides": {"alpha": 5e-5, "beta": 5e-6},
                        "values": [60.0, 160.0], "paper_status": "higher",
                        "against_paper": {"status": "higher", "diff": 126.7, "paper": {"mean": -16.73}}}]}
    assert causes.history_closes(record) == {("inverted_double_pendulum", "pdrac"): "K = 3, the last commit's 5"}
    lower = {"problem": "inverted_double_pendulum", "algo": "pdrac", "status": "lower", "n": 10,
             "paper": {"mean": 9271.13, "std": 131.03}, "ours": {"mean": 3863.1, "std": 442.2}, "mdd_pct": None}
    text = causes.why(lower, "authors", None, {"inverted_double_pendulum": 9359.5}, lambda x: f"{x}%", str,
                      history=causes.history_findings(record), closed=causes.history_closes(record))
    assert text.startswith("with the authors' code of 21 November 2018 (E23, tables/code_history.md): 9150.0 ± 212.1 "
                           "(n = 2), reproduced (-1.3%) against the paper (K = 3, the last commit's 5); bearing on "
                           "why: RAC given PD-RAC's")
    assert "9359.5" in text
