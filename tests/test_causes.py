"""Table II's why column (src/analysis/causes.py): each cell gets the first explanation that covers it, with its
numbers filled in from the data, never typed."""
from analysis import causes
from analysis.render import cell_verdict, percent, shown_number


def cell(problem="lunar_lander", algo="pdrac", status="higher", paper=(155.77, 4.37), ours=(214.5, 12.7), n=10,
         **extra):
    return {"problem": problem, "algo": algo, "status": status, "n": n, "paper": {"mean": paper[0], "std": paper[1]},
            "ours": {"mean": ours[0], "std": ours[1]}, "mdd_pct": 14.0, **extra}


def why(c, preset="paper", **kwargs):
    return causes.why(c, preset, None, {}, percent, shown_number, **kwargs)


RESCORED = {"runs": 3, "cells": [
    {"problem": "lunar_lander", "profile": "claims", "means": {"final": {
        "ours": 200.0, "full_training_seed": 203.5, "generator_rac": 195.25, "generator_ppo_linear": 201.0}}},
    {"problem": "lunar_lander", "profile": "medium", "means": {"final": {
        "ours": 0.0, "full_training_seed": 90.0, "generator_rac": -90.0, "generator_ppo_linear": 0.0}}},
    {"problem": "mountain_car", "profile": "claims", "means": {"final": {
        "ours": 93.0, "full_training_seed": 93.0, "generator_rac": 93.5, "generator_ppo_linear": 93.25}}}]}


def test_rescored_shifts_are_the_authors_schemes_minus_ours_on_the_5m_final_policies_only():
    shifts = causes.rescored_shifts(RESCORED)
    assert shifts == {"lunar_lander": (-4.75, 3.5), "mountain_car": (0.0, 0.5)}     # the medium cell left out
    assert causes.rescored_shifts(None) == {} and causes.signed_span((-4.75, 3.5)) == "-4.8 to +3.5"


def test_lunar_lander_names_what_its_tests_ruled_out_with_the_data_and_the_code_of_21_november():
    text = why(cell(), problem_means=(201.3, 257.4, 214.5), paper_means=(155.77, -16.73, -77.04, 188.04),
               shifts=causes.rescored_shifts(RESCORED))
    assert text.startswith("every algorithm is above the paper here (the LunarLander note below Table II")
    assert text.endswith("ruled out); the authors' code of 21 November 2018 had the last commit's settings for this "
                         "cell, so it cannot explain the gap")          # PD-RAC's Gym settings did not change
    history = {("lunar_lander", "rac"): "12.0 ± 3.0 (n = 5), closes the gap",
               ("inverted_double_pendulum", "pdrac"): "9000.0 ± 1.0 (n = 5), closes the gap"}
    rac = why(cell("lunar_lander", "rac"), history=history)
    assert rac.endswith("ruled out); with the authors' code of 21 November 2018 (E23, tables/code_history.md): "
                        "12.0 ± 3.0 (n = 5), closes the gap")
    note = causes.lunar_lander_note((201.3, 257.4, 214.5), (155.77, -16.73, -77.04, 188.04),
                                    causes.rescored_shifts(RESCORED), history)
    assert note.startswith("every algorithm reaches 201 to 257 here under both presets (the paper: -77 to 188). "
                           "Ruled out: the test protocol (the authors' test schemes move our 5M final policies' "
                           "scores by -4.8 to +3.5")
    assert note.endswith("(E23, tables/code_history.md): RAC 12.0 ± 3.0 (n = 5), closes the gap.")   # LL's only
    pending = causes.lunar_lander_note((201.3,), (155.77,), {}, {})
    assert "not yet re-scored" in pending and "Ruled out: the time limit" in pending
    assert pending.endswith(causes.NOT_RUN_YET + ".")


def test_a_reproduced_cell_is_explained_only_where_an_entry_covers_it():
    assert why(cell("mountain_car", status="reproduced", paper=(92.79, 0.07), ours=(93.6, 0.2))) == ""
    ppo = why(cell("inverted_pendulum", "ppo_linear", "reproduced", paper=(931.19, 3.56), ours=(1000.0, 0.0)))
    assert "the paper's 931.19 reads as a measurement artifact" in ppo
    assert why(cell(status="not run")) == "" and why(cell(status="not testable")) == ""


def test_an_undecided_cell_the_other_measure_decides_says_so_before_too_few_runs():
    best = cell("mountain_car", "ppo_linear", "undecided", paper=(90.19, 0.08), ours=(87.6, 7.7))
    current = {**cell("mountain_car", "ppo_linear", "reproduced", paper=(90.19, 0.08), ours=(93.07, 0.02)),
               "margin": 9.019, "p_holm": 0.001, "diff_pct": 3.2}
    text = why(best, current=current, verdict=lambda c: cell_verdict(c, bold=False))
    assert text.startswith("the measure decides it: on the current policy, 93.1, it is reproduced, within 10%")
    assert "re-test with std 7.7 against the current policy's 0.02" in text
    assert why(best, current={**current, "status": "undecided"}).startswith("too few runs to tell: MDD 14%")
    below = cell("lunar_lander", "ars", "undecided", paper=(-77.04, 83.59), ours=(10.0, 124.6), mdd=199.0)
    assert why(below) == ("too few runs to tell: MDD 199.0 in the return's units (the paper's value is at or below 0) "
                          "at n = 10")                                    # a % of a negative value says nothing
    rank = {**best, "problem": "inverted_pendulum", "mdd_pct": None}
    assert "the zero-spread rank test has no effect size" in why(rank)


def test_a_stronger_baseline_names_the_preset_it_was_run_under():
    paper = why(cell("bipedal_walker", "rac", paper=(39.76, 63.33), ours=(144.2, 14.8)))
    assert paper.startswith("unexplained: the paper's baseline does not reproduce") and "Table I's settings" in paper
    other = {"ours": {"mean": 144.2, "std": 14.8}}
    authors = causes.why(cell("bipedal_walker", "rac", paper=(39.76, 63.33), ours=(177.6, 19.1)), "authors", other,
                         {}, percent, shown_number)
    assert "stronger here under the authors' code too (144.2 with Table I's settings)" in authors
    assert "as printed" not in authors


def test_every_cause_formats_with_the_fields_why_fills():
    fields = {name: "x" for name in ("n", "mdd_size", "std", "successes", "paper_mean", "other_mean", "switches",
                                     "current_verdict", "current_mean", "current_std", "problem_range", "paper_range",
                                     "rescored_shift", "matched_mean", "history", "closed_by", "departures")}
    for cause in causes.CAUSES:
        assert cause.text.format(**fields)
        assert set(cause.statuses) <= {"reproduced", "higher", "lower", "undecided"}


def test_the_switches_finding_names_what_closes_a_gap_or_that_nothing_did_yet():
    rows = [{"problem": "inverted_pendulum", "switch": "a", "paper_status": "reproduced", "status": "ahead",
             "values": [1000.0, 999.0]},
            {"problem": "inverted_pendulum", "switch": "b", "paper_status": "lower", "status": "equivalent"},
            {"problem": "inverted_double_pendulum", "switch": "a", "paper_status": "lower", "status": "ahead"},
            {"problem": "inverted_double_pendulum", "switch": "b", "paper_status": "not run", "status": "not testable"},
            {"problem": "mountain_car", "switch": "a", "paper_status": "not run", "status": "not testable"}]
    found = causes.switch_findings({"rows": rows})
    assert found["inverted_pendulum"] == "closed alone by a (n = 2) (2 of 2 switches run)"
    assert found["inverted_double_pendulum"] == "none of the 1 switches run (of 2) closes it alone; a raise it"
    assert found["mountain_car"].startswith("none of its 1 switches has the two runs a test needs yet")
    lower = cell("inverted_pendulum", status="lower", paper=(1000.0, 0.0), ours=(632.8, 383.8), successes=4)
    assert ("tables/authors_switches.md): closed alone by a (n = 2) (2 of 2 switches run); the authors' code of 21 "
            "November 2018 not run on this cell") in why(lower, "authors", switches=found)


def test_a_switch_with_one_run_is_counted_as_begun_not_as_run():
    rows = [{"problem": "inverted_pendulum", "switch": s, "paper_status": "not testable", "status": "not testable",
             "n": [n, 5]} for s, n in (("a", 1), ("b", 0))]
    assert causes.switch_findings({"rows": rows})["inverted_pendulum"] == \
        "none of its 2 switches has the two runs a test needs yet (1 have one)"


def test_the_authors_ars_below_the_paper_names_its_settings_and_the_table_i_cell_beside_it():
    other = {"ours": {"mean": 9324.4, "std": 40.0}}
    lower = cell("inverted_double_pendulum", "ars", "lower", paper=(4000.0, 100.0), ours=(400.0, 30.0))
    text = causes.why(lower, "authors", other, {}, percent, shown_number)
    assert text.startswith("a candidate: the authors' ARS settings (errata A10, A12-A16: noise 0.03 (Table I 0.1), "
                           "gamma 1.0 (Table I 0.99), rollout_horizon 1000 (default none), reward_std_over all "
                           "(default selected), ")
    assert "step_size 0.005 (Table I 0.025));" in text                  # Bullet's step, from presets.py
    assert "the same cell with Table I's settings reaches 9324.4; not yet tested one switch at a time" in text
    assert why(lower).startswith("unexplained")                        # Table I's own ARS below the paper: no
    assert "step_size 0.03 (Table I 0.025)" in causes.departures("lunar_lander", "ars")        # Gym's step
    assert "reward_normalisation" not in causes.departures("inverted_pendulum", "ars")         # its exception


def test_every_cause_has_its_few_words_and_why_gives_them_on_request():
    """The README's compact Table II reads Cause.brief: every entry has one, and why(brief=True) gives the brief
    of the same entry the full text comes from, without the ruled-out list."""
    assert all(cause.brief for cause in causes.CAUSES)
    swingup = cell("inverted_pendulum_swingup", "pdrac", "higher", paper=(156.14, 7.54), ours=(187.6, 10.4), diff=31.5)
    shifts = {"inverted_pendulum_swingup": (-20.5, 8.0)}
    full, brief = why(swingup, shifts=shifts), why(swingup, shifts=shifts, brief=True)
    assert full == ("unexplained: no erratum, control or test accounts for it; ruled out: the test protocol (the "
                    "authors' test schemes move our 5M policies here by -20.5 to +8.0, "
                    "tables/eval_protocol_rescored.md)")
    assert brief == "unexplained"


def test_the_test_protocol_is_ruled_out_only_where_the_schemes_move_the_scores_by_less_than_the_gap():
    gap = cell("inverted_pendulum_swingup", "pdrac", "higher", diff=31.5)
    assert causes.ruled_out(gap, (-20.5, 8.0)) == ["the test protocol (the authors' test schemes move our 5M policies "
                                                   "here by -20.5 to +8.0, tables/eval_protocol_rescored.md)"]
    assert causes.ruled_out(gap, (-31.5, 0.0)) == []                     # a shift as large as the gap: not ruled out
    assert len(causes.ruled_out({**gap, "diff": -40.0}, (2.0, 39.0))) == 1       # a gap below: its size counts
    assert causes.ruled_out(gap, None) == []                              # not re-scored: nothing ruled out


def test_an_equivalent_step_size_comparison_names_tost_and_an_undecided_one_its_mdd_as_a_percent():
    row = {"status": "equivalent", "margin": 927.1}
    assert causes.step_size_reading(row) == "equivalent (TOST, margin ±927.1)"
    undecided = {"status": "undecided", "mdd": 669.0, "mdd_pct": 66.9}
    assert causes.step_size_reading(undecided) == "undecided, MDD 669.0 (67% of the paper's PD-RAC value)"
    assert causes.step_size_reading({**undecided, "mdd_pct": None}) == "undecided, MDD 669.0"
