"""src/analysis/claims.py: the claims of Sec. VI and Table II's cells judged by the fixed rules, on runs tables of known
effect; statuses and numbers, checked against scipy and statsmodels, never against sentences."""
import json
import math

import numpy as np
import pandas as pd
import pytest
from scipy import stats as scipy_stats
from statsmodels.stats.multitest import multipletests

import judge_claims
from algorithms.names import PAPER_PROBLEMS
from analysis import campaign_plan, claims, costs, judging
from analysis.records import Budget, CellStatus, ClaimStatus, ComparisonStatus
from analysis.runs_table import RUNS_COLUMNS, RUNS_CSV, format_runs_table, read_paper_table2, read_runs_table

PAPER = read_paper_table2()


def table(cells: dict, preset: str = "paper", profile: str = "claims", steps: int = 5_000_000,
          retested: bool = True) -> pd.DataFrame:
    """A runs table: cells maps (problem, algo) to its final performances (curve_area = final performance + 1; the
    best policy re-tested scores the same, unless not ``retested``)."""
    rows = []
    for (problem, algo), values in cells.items():
        for seed, value in enumerate(values):
            rows.append({"cell": f"{profile}/{problem}/{algo}-{preset}", "profile": profile, "problem": problem,
                         "algo": algo, "preset": preset, "overrides": "{}", "seed": seed, "steps": steps,
                         "eval_every": 10_000, "eval_episodes": 5, "n_tests": 501, "final_performance": float(value),
                         "final_performance_best": float(value),
                         "best_policy_retest_mean": float(value) if retested else float("nan"),
                         "curve_area": float(value) + 1.0, "compute_seconds": 60.0, "learner": "compiled",
                         "commit": "0" * 40, "config_hash": f"{problem}{algo}{preset}{seed}",
                         "cpu": "test machine", "blas_cores": "Haswell", "best_changes_in_final_tests": 0})
    return pd.DataFrame(rows, columns=list(RUNS_COLUMNS))


def noisy(mean: float, std: float, n: int = 10, seed: int = 0) -> np.ndarray:
    """n values with exactly this mean and std (ddof 1): their statistics are known without a random draw."""
    z = np.random.default_rng(seed).normal(size=n)
    z = (z - z.mean()) / z.std(ddof=1)
    return mean + std * z


def everywhere(pdrac: dict, others: dict) -> dict:
    """Every problem of the paper: PD-RAC's values from pdrac[problem] (or pdrac[None]), every competitor's from
    others."""
    cells = {}
    for problem in PAPER_PROBLEMS:
        cells[problem, "pdrac"] = pdrac.get(problem, pdrac.get(None))
        for algo in ("rac", "ars", "ppo_linear"):
            cells[problem, algo] = others.get((problem, algo), others.get(algo, others.get(None)))
    return cells


def budget(runs: pd.DataFrame, name: str = "claims/paper") -> Budget:
    verdicts = claims.evaluate(runs, PAPER)
    return next(b for b in verdicts["budgets"] if b["budget"] == name)


def claim(entry: dict, claim_id: str, measure: str | None = None) -> dict:
    """A claim's verdict on ``measure`` (default its headline measure, the first of Claim.measures)."""
    measure = measure or next(c for c in claims.CLAIMS if c.id == claim_id).measures[0]
    (found,) = [c for c in entry["claims"] if c["claim"] == claim_id and c["measure"] == measure]
    return found


def test_a_lead_everywhere_supports_the_directional_claims_with_holm_within_the_claims_own_family():
    runs = table(everywhere({None: noisy(200.0, 5.0, seed=1)}, {None: noisy(100.0, 5.0, seed=2)}))
    entry = budget(runs)
    better = claim(entry, "better-than-rac")
    assert better["status"] == "supported" and better["family"]["size"] == 6
    assert [c["status"] for c in better["comparisons"]] == ["ahead"] * 6
    p = [c["p"] for c in better["comparisons"]]
    assert [c["p_holm"] for c in better["comparisons"]] == pytest.approx(multipletests(p, method="holm")[1])
    row = better["comparisons"][0]
    expected = scipy_stats.ttest_ind(noisy(200.0, 5.0, seed=1), noisy(100.0, 5.0, seed=2), equal_var=False)
    assert row["p"] == pytest.approx(expected.pvalue) and row["diff"] == pytest.approx(100.0)
    assert better["measure"] == "curve_area" and claim(entry, "leads-on-four")["measure"] == "best_policy_retest_mean"
    assert claim(entry, "leads-on-four", "final_performance")["status"] == "supported"     # both measures alike
    assert claim(entry, "leads-on-four")["family"]["size"] == 12
    assert claim(entry, "ppo-ahead-lunar-lander")["status"] == "not supported"       # PD-RAC ahead instead


def test_one_comparison_the_other_way_or_equivalent_even_without_spread_makes_a_directional_claim_not_supported():
    ahead, behind = noisy(200.0, 5.0, seed=1), noisy(100.0, 5.0, seed=2)
    base = {None: behind}
    for problem, other, status in (("lunar_lander", noisy(300.0, 5.0, seed=3), "behind"),
                                   ("lunar_lander", noisy(200.0, 1.0, seed=3), "equivalent")):
        runs = table(everywhere({None: ahead}, {**base, (problem, "rac"): other}))
        result = claim(budget(runs), "better-than-rac")
        assert result["status"] == "not supported"
        assert {c["problem"]: c["status"] for c in result["comparisons"]}[problem] == status
    constant = np.full(10, 1000.0)
    runs = table(everywhere({None: ahead, "inverted_pendulum": constant},
                            {**base, ("inverted_pendulum", "rac"): constant}))
    result = claim(budget(runs), "better-than-rac")
    assert result["status"] == "not supported" and result["family"]["size"] == 5       # no spread: outside Holm
    spread_free = [c for c in result["comparisons"] if c.get("test") == "no spread"]
    assert [c["problem"] for c in spread_free] == ["inverted_pendulum"] and "p_holm" not in spread_free[0]
    assert spread_free[0]["status"] == "equivalent"


def test_an_undecided_comparison_is_inconclusive_and_states_the_mdd_at_the_holm_level_as_a_share_of_the_paper():
    """Neither significant nor within the margin: undecided, with the MDD (statsmodels' power solver at equal sizes
    and spreads, at the Holm level alpha / 6) also as a % of the paper's PD-RAC value on the problem."""
    from statsmodels.stats.power import TTestIndPower

    runs = table(everywhere({None: noisy(100.0, 40.0, seed=1)}, {None: noisy(110.0, 40.0, seed=2)}))
    entry = budget(runs)
    assert claim(entry, "ppo-ahead-lunar-lander")["status"] == "inconclusive"      # margin 15.6 not shown
    row = claim(entry, "better-than-rac")["comparisons"][0]           # BipedalWalker: margin 14.5 not shown
    assert row["status"] == "undecided" and row["mdd_alpha"] == pytest.approx(0.05 / 6)
    effect = TTestIndPower().solve_power(effect_size=None, nobs1=10, alpha=0.05 / 6, power=0.8, ratio=1.0)
    assert row["mdd"] == pytest.approx(effect * 40.0, rel=1e-5)
    assert row["mdd_pct"] == pytest.approx(100 * row["mdd"] / PAPER[("pdrac", "bipedal_walker")][0])
    assert row["diff_pct"] == pytest.approx(100 * -10.0 / PAPER[("pdrac", "bipedal_walker")][0])


def test_the_no_difference_claim_needs_equivalence_within_its_margin():
    """BipedalWalker: margin 10% of the smaller of the paper's PD-RAC 145.13 and our PD-RAC's mean 100 = 10.0. A
    30-point gap at a spread of 40 is neither significant nor inside 10 (inconclusive; a margin of 100% would call
    it equivalent); a 1-point gap at a spread of 2 is equivalent (supported); a 100-point gap at a spread of 5 is
    significant (not supported)."""
    cases = ((noisy(100.0, 40.0, seed=1), noisy(130.0, 40.0, seed=2), "inconclusive"),
             (noisy(100.0, 2.0, seed=1), noisy(101.0, 2.0, seed=2), "supported"),
             (noisy(100.0, 5.0, seed=1), noisy(200.0, 5.0, seed=2), "not supported"))
    for pdrac, ppo, status in cases:
        runs = table({("bipedal_walker", "pdrac"): pdrac, ("bipedal_walker", "ppo_linear"): ppo})
        result = claim(budget(runs), "no-difference-ppo-bipedal")
        assert result["status"] == status
        row = result["comparisons"][0]
        assert row["margin"] == pytest.approx(10.0) and result["family"]["size"] == 1
        assert row["p_holm"] == row["p"]                               # a family of one


def test_the_margin_is_never_wider_than_the_scale_our_pd_rac_reached():
    """At 5M the margin is 10% of the smaller of the paper's PD-RAC value (BipedalWalker 145.13) and our PD-RAC's
    mean. Arms at 20 and 24 (spread 6, n = 10; Welch p = 0.15) lie within the paper's 14.5 (TOST's 90% interval
    [-8.6, 0.6]) but not within 10% of the 20 our runs reached: inconclusive, not equivalent. Above the paper's
    value the paper's scale is the smaller and stays the margin."""
    runs = table({("bipedal_walker", "pdrac"): noisy(20.0, 6.0, seed=1), ("bipedal_walker", "ppo_linear"):
                  noisy(24.0, 6.0, seed=2)})
    result = claim(budget(runs), "no-difference-ppo-bipedal")
    (row,) = result["comparisons"]
    assert row["margin"] == pytest.approx(2.0) and row["status"] == "undecided"
    assert result["status"] == "inconclusive"
    assert row["p"] > 0.05 and row["ci95"][0] < 0 < row["ci95"][1]
    runs = table({("bipedal_walker", "pdrac"): noisy(300.0, 6.0, seed=1), ("bipedal_walker", "ppo_linear"):
                  noisy(304.0, 6.0, seed=2)})
    (row,) = claim(budget(runs), "no-difference-ppo-bipedal")["comparisons"]
    assert row["margin"] == pytest.approx(14.513) and row["status"] == "equivalent"


def test_a_pd_rac_mean_at_or_below_zero_reached_no_scale_and_nothing_is_equivalent_there():
    """Arms at -100 and -99 (spread 5, n = 10; Welch p = 0.66) are 1 apart, but a mean below 0 reached no scale: the
    margin is 0, TOST is not run (no p where the margin is 0) and the comparison stays *undecided* (in magnitude,
    -100 would give a margin of 10 and call them equivalent). Without PD-RAC runs the margin is NaN, not the paper's
    scale."""
    runs = table({("bipedal_walker", "pdrac"): noisy(-100.0, 5.0, seed=1), ("bipedal_walker", "ppo_linear"):
                  noisy(-99.0, 5.0, seed=2)})
    (row,) = claim(budget(runs), "no-difference-ppo-bipedal")["comparisons"]
    assert row["margin"] == 0.0 and row["status"] == "undecided" and row["p_tost"] is None
    assert row["tost_family"]["size"] == 0
    assert math.isnan(judging.equivalence_margin(PAPER, "bipedal_walker", "ppo_linear", np.array([]), True, False))


def test_a_claim_without_data_is_not_testable_and_competitors_short_of_runs_under_a_preset_come_from_paper():
    runs = pd.concat([table({("lunar_lander", "pdrac"): noisy(100.0, 5.0)}, preset="authors"),
                      table({("lunar_lander", "ppo_linear"): noisy(200.0, 5.0)}, preset="paper")])
    authors = budget(runs, "claims/authors")
    result = claim(authors, "ppo-ahead-lunar-lander")
    assert result["status"] == "supported" and result["comparisons"][0]["theirs_preset"] == "paper"
    assert claim(authors, "better-than-rac")["status"] == "not testable"
    cells = {(c["problem"], c["algo"]): c for c in authors["cells"]}
    assert cells["lunar_lander", "ppo_linear"]["status"] == "not run"   # not run under this preset
    for own, source in ((claims.OWN_COMPETITOR_RUNS - 1, "paper"), (claims.OWN_COMPETITOR_RUNS, "authors")):
        begun = pd.concat([runs, table({("lunar_lander", "ppo_linear"): noisy(300.0, 5.0, n=own)}, preset="authors")])
        (row,) = claim(budget(begun, "claims/authors"), "ppo-ahead-lunar-lander")["comparisons"]
        assert row["theirs_preset"] == source and row["n"][1] == (own if source == "authors" else 10)
    short = claims.OWN_COMPETITOR_RUNS - 2                  # short of runs, and the fallback has no more: its own
    assert claims.competitor_preset(short, "authors", 0) == claims.competitor_preset(short, "authors", short) == \
        "authors" != claims.competitor_preset(short, "authors", short + 1)


def test_table2_cells_higher_lower_reproduced_undecided_with_holm_over_the_presets_cells():
    paper = PAPER
    near = noisy(paper[("pdrac", "lunar_lander")][0], 2.0, n=10)       # 155.77 ± 2: within 10%, no difference
    cells = {("lunar_lander", "pdrac"): near,
             ("lunar_lander", "rac"): noisy(200.0, 5.0),                # paper -16.73 ± 37.79: far higher
             ("bipedal_walker", "pdrac"): noisy(100.0, 130.0, n=5),     # paper 145 ± 31: noisy, undecided
             ("mountain_car", "ars"): np.array([-0.003, -0.001, 0.0, -0.002, -0.0005])}   # 0.00 ± 0.00
    entry = budget(table(cells))
    found = {(c["problem"], c["algo"]): c for c in entry["cells"]}
    assert found["lunar_lander", "pdrac"]["status"] == "reproduced"
    assert found["lunar_lander", "rac"]["status"] == "higher"
    noisy_cell = found["bipedal_walker", "pdrac"]
    assert noisy_cell["status"] == "undecided" and noisy_cell["mdd"] > 0
    assert noisy_cell["mdd_pct"] == pytest.approx(100 * noisy_cell["mdd"] / 145.13)
    assert noisy_cell["diff_pct"] == pytest.approx(100 * (100.0 - 145.13) / 145.13)
    assert noisy_cell["ci95_pct"] == pytest.approx([100 * x / 145.13 for x in noisy_cell["ci95"]])
    assert found["mountain_car", "ars"]["status"] == "reproduced" and "p_holm" not in found["mountain_car", "ars"]
    assert found["inverted_pendulum", "pdrac"]["status"] == "not run"
    tested = [c for c in entry["cells"] if "p_holm" in c]
    assert len(tested) == 3 and all(c["family"]["size"] == 3 for c in entry["cells"])
    assert all(c["tost_family"]["size"] == 3 for c in entry["cells"])    # the zero-spread cell has no TOST
    assert [c["p_holm"] for c in tested] == pytest.approx(multipletests([c["p"] for c in tested], method="holm")[1])
    row = found["lunar_lander", "rac"]
    expected = scipy_stats.ttest_ind_from_stats(200.0, 5.0, 10, -16.73, 37.79, 30, equal_var=False).pvalue
    assert row["p"] == pytest.approx(expected) and row["ours"]["mean"] == pytest.approx(200.0)


def test_inverted_pendulum_is_judged_by_success_counts_and_the_zero_spread_rank_test():
    """PD-RAC's 1000.00 ± 0.00: 1 of 5 runs at the cap is lower (rank test p = 1e-4 on 4 off; Fisher's exact test
    of 1 of 5 against the paper's 30 of 30); all 5 at the cap is reproduced."""
    one = np.array([76.0, 10.9, 1000.0, 488.2, 362.9])
    entry = budget(table({("inverted_pendulum", "pdrac"): one, ("inverted_pendulum", "rac"): np.full(5, 1000.0)}))
    found = {(c["problem"], c["algo"]): c for c in entry["cells"]}
    cell = found["inverted_pendulum", "pdrac"]
    assert cell["status"] == "lower" and cell["successes"] == 1 and cell["paper_successes"] == 30
    assert cell["p"] == pytest.approx(5 / 52_360)                     # C(5, 4) / C(35, 4)
    assert cell["p_fisher"] == pytest.approx(scipy_stats.fisher_exact([[1, 4], [30, 0]]).pvalue)
    assert found["inverted_pendulum", "rac"]["successes"] == 5 and "p_fisher" not in found["inverted_pendulum", "rac"]
    entry = budget(table({("inverted_pendulum", "pdrac"): np.full(5, 1000.0)}))
    assert next(c for c in entry["cells"] if c["algo"] == "pdrac" and c["problem"] == "inverted_pendulum")[
        "status"] == "reproduced"


def test_cells_are_judged_only_at_the_papers_budget_and_claims_at_every_budget():
    short = table(everywhere({None: noisy(200.0, 5.0)}, {None: noisy(100.0, 5.0)}), profile="medium", steps=170_000)
    verdicts = claims.evaluate(short, PAPER)
    (entry,) = verdicts["budgets"]
    assert entry["budget"] == "medium/paper" and not entry["paper_budget"] and "cells" not in entry
    assert {c["claim"]: c["measure"] for c in entry["claims"]}["better-than-rac"] == "curve_area"
    medium = {"runs": 240, "cells": 24, "core_hours": pytest.approx(4.0)}
    assert verdicts["counts"] == {**medium, "per_profile": {"medium": medium},
                                  "one_run": {"profile": "claims", "machine": "", "median_core_minutes": {},
                                              "elsewhere": [], "machines": []},
                                  "to_paper_runs": {"cells": 0, "runs": 0, "core_hours": 0.0, "wall_hours": {}},
                                  "campaign": []}


def test_one_runs_cost_is_the_median_core_minutes_of_the_papers_budget_runs_per_problem_and_algorithm():
    runs = table({("inverted_pendulum", "pdrac"): noisy(1000.0, 1.0, n=3),
                  ("mountain_car", "ars"): noisy(0.0, 1.0, n=2)})
    runs.loc[runs["algo"] == "pdrac", "compute_seconds"] = [60.0, 120.0, 600.0]       # median 120 s = 2 minutes
    runs.loc[runs["algo"] == "ars", "cpu"] = ["AMD EPYC; X86_V3", "unrecorded"]
    cost = costs.one_run_cost(runs)
    assert cost["median_core_minutes"] == {"inverted_pendulum": {"pdrac": 2.0}, "mountain_car": {"ars": 1.0}}
    assert cost["machines"] == ["AMD EPYC", "test machine"] and cost["machine"] == "test machine"     # made 3 of 5
    assert cost["elsewhere"] == [["mountain_car", "ars", "AMD EPYC", "unrecorded"]]   # none made there: all its runs
    runs.loc[runs["algo"] == "pdrac", "cpu"] = "AMD EPYC; X86_V3"
    runs.loc[runs["algo"] == "pdrac", "compute_seconds"] = [30.0, 60.0, 90.0]
    on_epyc = costs.one_run_cost(runs)
    assert on_epyc["machine"] == "AMD EPYC" and on_epyc["elsewhere"] == []
    assert on_epyc["median_core_minutes"]["inverted_pendulum"]["pdrac"] == 1.0
    assert costs.one_run_cost(runs.assign(preset="authors"))["median_core_minutes"] == {}


def test_every_status_is_of_the_fixed_vocabulary_and_the_json_is_strict_and_stable():
    runs = read_runs_table(RUNS_CSV)
    verdicts = claims.evaluate(runs, PAPER)
    for entry in verdicts["budgets"]:
        for result in entry["claims"]:
            assert result["status"] in claims.CLAIM_STATUSES
            assert all(c["status"] in judging.COMPARISON_STATUSES for c in result["comparisons"])
        assert all(c["status"] in claims.CELL_STATUSES for c in entry.get("cells", []))
    text = claims.format_verdicts(verdicts)
    assert text == claims.format_verdicts(claims.evaluate(runs, PAPER))
    json.loads(text, parse_constant=lambda name: pytest.fail(f"non-JSON constant {name}"))


def test_the_committed_verdicts_are_those_of_the_committed_runs_table():
    """paper/verdicts.json regenerates to the byte from data/results/runs.csv (which test_runs_table.py holds to the
    run folders) and the ledger of reruns."""
    from analysis.verifications import read_ledger

    assert claims.format_verdicts(campaign_plan.judged(read_runs_table(RUNS_CSV), PAPER, read_ledger())) == \
        claims.VERDICTS_JSON.read_text()


def test_bad_inputs_are_refused_in_one_line(tmp_path, capsys):
    (tmp_path / "runs.csv").write_text("cell,seed\nx,0\n")
    assert judge_claims.main(["--runs", str(tmp_path / "runs.csv"), "--out", str(tmp_path / "v.json")]) == 1
    assert "columns cell, seed are not runs.csv's" in capsys.readouterr().err
    assert judge_claims.main(["--runs", str(tmp_path / "missing.csv"), "--out", str(tmp_path / "v.json")]) == 1
    assert "missing.csv" in capsys.readouterr().err
    (tmp_path / "v.json").write_text('{"rules": {}}')
    with pytest.raises(ValueError, match=r"not verdicts\.json of these rules"):
        claims.read_verdicts(tmp_path / "v.json")
    (tmp_path / "v.json").write_text("{")
    with pytest.raises(ValueError, match="not JSON"):
        claims.read_verdicts(tmp_path / "v.json")


def test_the_runs_table_of_a_synthetic_table_round_trips():
    runs = table({("lunar_lander", "pdrac"): noisy(100.0, 5.0)})
    text = format_runs_table(runs)
    assert text.splitlines()[0] == ",".join(RUNS_COLUMNS)
    assert "nan" not in text.splitlines()[1]
    unretested = table({("lunar_lander", "pdrac"): noisy(100.0, 5.0)}, retested=False)
    assert "nan" in format_runs_table(unretested).splitlines()[1]      # best_policy_retest_mean not re-tested


def test_what_more_seeds_changed_sets_stage_ones_verdicts_beside_all_seeds():
    """Seeds 0-4 alone, then with Swingup's seeds 5-9 added: each cell's n and status per stage are those of
    evaluate() on that stage's runs, and each claim's status and power are recorded before and after."""
    five = table(everywhere({None: noisy(200.0, 5.0, n=5)}, {None: noisy(200.0, 5.0, n=5, seed=1)}))
    more = table({("inverted_pendulum_swingup", "pdrac"): noisy(300.0, 5.0, n=5, seed=2),
                  ("inverted_pendulum_swingup", "rac"): noisy(100.0, 5.0, n=5, seed=3)})
    more["seed"] += 5
    runs = pd.concat([five, more], ignore_index=True)
    changed = claims.seeds_changed(runs, PAPER)
    assert changed["first_stage_seeds"] == 5
    swingup = {(c["problem"], c["algo"]): c for c in changed["cells"]}
    assert swingup["inverted_pendulum_swingup", "pdrac"]["n_before"] == 5
    assert swingup["inverted_pendulum_swingup", "pdrac"]["n_after"] == 10
    assert swingup["bipedal_walker", "pdrac"]["n_after"] == 5
    better = next(c for c in changed["claims"] if c["claim"] == "better-than-rac" and c["budget"] == "claims/paper")
    assert (better["before"], better["after"]) == ("not supported", "not supported")    # 5 ties stay ties
    assert better["mdd_after"] is None and better["mdd_before"] is None     # equivalent: nothing open, no MDD
    leads = next(c for c in changed["claims"] if c["claim"] == "leads-on-four" and c["budget"] == "claims/paper")
    assert leads["mdd_before"] is not None and leads["mdd_after"] is not None     # margins capped: undecided
    before = budget(five)
    assert [c["after"] for c in changed["cells"]] == [c["status"] for c in budget(runs)["cells"]]
    assert [c["before"] for c in changed["cells"]] == [c["status"] for c in before["cells"]]


def test_the_cost_of_the_papers_30_runs_is_the_runs_each_cell_lacks_at_its_median():
    runs = table({("inverted_pendulum", "pdrac"): noisy(1000.0, 1.0, n=3),
                  ("mountain_car", "ars"): noisy(0.0, 1.0, n=2)})
    runs.loc[runs["algo"] == "pdrac", "compute_seconds"] = [1800.0, 3600.0, 36000.0]   # median 1 h, longest 10 h
    runs.loc[runs["algo"] == "ars", "compute_seconds"] = [360.0, 360.0]                  # 0.1 h
    cost = costs.cost_to_paper_runs(runs)
    assert cost["cells"] == 2 and cost["runs"] == 27 + 28
    assert cost["core_hours"] == pytest.approx(27 * 1.0 + 28 * 0.1)
    assert cost["wall_hours"] == {"32": pytest.approx(10.0), "128": pytest.approx(10.0)}   # the longest run bounds
    beside = [runs.assign(overrides='{"sigma": 1.0}', cell="switch"),                  # a switch of the authors'
              runs.assign(problem="mujoco_inverted_pendulum", cell="mujoco")]          # the MuJoCo control
    assert costs.cost_to_paper_runs(pd.concat([runs, *beside], ignore_index=True)) == cost   # not the campaign's


def test_equivalence_decides_first_so_a_small_significant_gap_is_reproduced_within_the_margin():
    """LunarLander PD-RAC, the paper's 155.77 ± 4.37 over 30: ours at 160 ± 1 over 30 is significantly higher (Welch)
    and within 10% (TOST): *reproduced*, its significance kept beside it (p_holm < 0.05); at 250 it is *higher*."""
    entry = budget(table({("lunar_lander", "pdrac"): noisy(160.0, 1.0, n=30)}))
    cell = next(c for c in entry["cells"] if c["problem"] == "lunar_lander" and c["algo"] == "pdrac")
    assert cell["status"] == "reproduced" and cell["p_holm"] < 0.05 and cell["p_tost_holm"] < 0.05
    assert cell["diff_pct"] == pytest.approx(100 * (160.0 - 155.77) / 155.77)
    entry = budget(table({("lunar_lander", "pdrac"): noisy(250.0, 1.0, n=30)}))
    assert next(c for c in entry["cells"] if c["algo"] == "pdrac" and c["problem"] == "lunar_lander")[
        "status"] == "higher"
    words = judging.COMPARISON_WORDS
    assert judging.four_way(True, True, 1.0, words) is ComparisonStatus.EQUIVALENT     # equivalence decides first
    assert judging.four_way(True, False, -1.0, words) is ComparisonStatus.BEHIND
    assert judging.four_way(True, False, 1.0, words) is ComparisonStatus.AHEAD
    assert judging.four_way(False, False, 1.0, words) is ComparisonStatus.UNDECIDED
    assert judging.four_way(True, False, 1.0, judging.CELL_WORDS) is CellStatus.HIGHER
    assert judging.four_way(False, False, 1.0, judging.CELL_WORDS) is CellStatus.UNDECIDED


def test_every_status_a_judged_record_carries_is_its_kind_s_enum_member():
    """The judges write enum members, not loose strings: a Table II cell's status is a CellStatus, a comparison's a
    ComparisonStatus, a claim's a ClaimStatus (a string in the JSON, the member's value)."""
    entry = budget(table({("lunar_lander", "pdrac"): noisy(160.0, 20.0, n=10),
                          ("lunar_lander", "ppo_linear"): noisy(150.0, 20.0, n=10)}))
    assert entry["cells"] and all(type(c["status"]) is CellStatus for c in entry["cells"])
    assert all(type(r["status"]) is ClaimStatus for r in entry["claims"])
    comparisons = [c for r in entry["claims"] for c in r["comparisons"]]
    assert comparisons and all(type(c["status"]) is ComparisonStatus for c in comparisons)


def test_the_headline_measure_is_the_best_policy_re_tested_and_what_the_choice_moves_is_listed():
    """Table II's cells and the Sec. VI-B claims are judged on best_policy_retest_mean; the current policy's
    final_performance beside it. A cell whose current policy is far from the paper's but whose best policy is at it
    moves from *reproduced* to *higher*, and measure_sensitivity names it; runs whose best policy changed during the
    final tests are counted per cell."""
    runs = table({("lunar_lander", "pdrac"): noisy(156.0, 2.0, n=10)})
    runs["final_performance"] = noisy(250.0, 2.0, n=10)
    runs.loc[[2, 5], "best_changes_in_final_tests"] = [1, 3]
    entry = budget(runs)
    head = next(c for c in entry["cells"] if c["problem"] == "lunar_lander" and c["algo"] == "pdrac")
    (current,) = [c for c in entry["cells_by_measure"]["final_performance"]
                  if c["problem"] == "lunar_lander" and c["algo"] == "pdrac"]
    assert (head["measure"], head["status"]) == ("best_policy_retest_mean", "reproduced")
    assert (current["measure"], current["status"]) == ("final_performance", "higher")
    assert {"kind": "table2", "problem": "lunar_lander", "algo": "pdrac", "measure": "final_performance",
            "headline": "reproduced", "other": "higher"} in entry["measure_sensitivity"]
    assert entry["best_changed"] == {"runs": 2, "of": 10, "cells": {"claims/lunar_lander/pdrac-paper": [2, 5]}}


def test_a_rank_test_that_disagrees_with_welch_is_flagged():
    """All-or-nothing outcomes: 7 of 10 runs at 1000 against 3 of 10 (the rest near 20): Welch and Mann-Whitney are
    both recorded, Holm-adjusted in the same family, and a disagreement at alpha is flagged."""
    pdrac = np.array([1000.0] * 7 + [20.0, 21.0, 22.0])
    rac = np.array([1000.0] * 3 + [20.0, 21.0, 22.0, 23.0, 24.0, 25.0, 26.0])
    (row,) = claim(budget(table({("bipedal_walker", "pdrac"): pdrac, ("bipedal_walker", "ppo_linear"): rac})),
                   "no-difference-ppo-bipedal")["comparisons"]
    welch = scipy_stats.ttest_ind(pdrac, rac, equal_var=False).pvalue
    rank = scipy_stats.mannwhitneyu(pdrac, rac, alternative="two-sided").pvalue
    assert row["p"] == pytest.approx(welch) and row["p_mann_whitney_holm"] == pytest.approx(rank)
    assert row["rank_test_disagrees"] == ((welch < 0.05) != (rank < 0.05))


def test_verdicts_json_validates_against_its_schema_whose_words_are_the_rules():
    """paper/verdicts.schema.json (JSON Schema 2020-12): the committed verdicts.json and a synthetic one validate;
    the schema's status words are claims.py's vocabularies; a foreign status or a missing MDD is refused."""
    import jsonschema

    schema = json.loads((claims.VERDICTS_JSON.parent / "verdicts.schema.json").read_text())
    validator = jsonschema.Draft202012Validator(schema)
    validator.validate(json.loads(claims.VERDICTS_JSON.read_text()))
    synthetic = json.loads(claims.format_verdicts({**claims.all_verdicts(
        table(everywhere({None: noisy(100.0, 40.0, seed=1)}, {None: noisy(110.0, 40.0, seed=2)})), PAPER)}))
    validator.validate(synthetic)
    defs = schema["$defs"]
    assert defs["comparison"]["properties"]["status"]["enum"] == list(judging.COMPARISON_STATUSES)
    assert defs["claim_result"]["properties"]["status"]["enum"] == list(claims.CLAIM_STATUSES)
    assert defs["cell"]["properties"]["status"]["enum"] == list(claims.CELL_STATUSES)
    assert set(defs["measure"]["enum"]) == set(claims.MEASURES)
    bad = json.loads(json.dumps(synthetic))
    bad["budgets"][0]["cells"][0]["status"] = "consistent"
    assert not validator.is_valid(bad)
    undecided = next(c for c in synthetic["budgets"][0]["claims"][0]["comparisons"] if c["status"] == "undecided")
    del undecided["mdd"]
    assert not validator.is_valid(synthetic)


def test_the_campaigns_cost_is_stated_by_item_with_its_machines():
    """counts.campaign: the claims profile's runs by CAMPAIGN_ITEMS (preset, algorithm, overrides), each with its
    runs, cells, core-hours and machines; other profiles are not the campaign's."""
    runs = table({("lunar_lander", "pdrac"): noisy(100.0, 5.0, n=3), ("lunar_lander", "ars"): noisy(50.0, 5.0, n=2)},
                 preset="authors")
    runs["compute_seconds"] = 1800.0
    matched = runs[runs["algo"] == "pdrac"].assign(algo="rac", overrides='{"alpha": 0.0004, "beta": 4e-05}',
                                                   cell="matched")
    short = runs.assign(profile="medium")
    cost = {c["item"]: c for c in costs.campaign_cost(pd.concat([runs, matched, short], ignore_index=True))}
    assert list(cost) == [costs.CAMPAIGN_ITEMS[1], costs.CAMPAIGN_ITEMS[2], costs.CAMPAIGN_ITEMS[3]]
    assert (cost[costs.CAMPAIGN_ITEMS[1]]["runs"], cost[costs.CAMPAIGN_ITEMS[1]]["core_hours"]) == (3, 1.5)
    assert cost[costs.CAMPAIGN_ITEMS[2]]["runs"] == 2 and cost[costs.CAMPAIGN_ITEMS[3]]["cells"] == 1
    assert costs.campaign_item("lunar_lander", "paper", "ars", "{}") == costs.CAMPAIGN_ITEMS[0]
    assert costs.campaign_item("lunar_lander", "authors", "pdrac", '{"sigma": 1.0}') == costs.CAMPAIGN_ITEMS[4]
    assert costs.campaign_item("mujoco_inverted_pendulum", "authors", "rac", '{"alpha": 0.0003, "beta": 3e-05}') \
        == costs.CAMPAIGN_ITEMS[5]                                     # the MuJoCo control, not the matched one
    history = costs.CAMPAIGN_ITEMS[6]                                  # the code of 21 November 2018, not matched
    assert costs.campaign_item("lunar_lander", "authors", "rac", '{"alpha": 5e-05, "beta": 5e-06}') == history
    assert costs.campaign_item("inverted_double_pendulum", "authors", "pdrac", '{"K": 3}') == history
    assert costs.campaign_item("inverted_double_pendulum", "authors", "pdrac", '{"K": 10}') == costs.CAMPAIGN_ITEMS[4]


def test_the_typed_records_name_every_field_the_verdicts_hold_and_the_schema_requires():
    """analysis/records.py's TypedDicts and verdicts.json agree: every field of a committed cell, comparison and claim
    result is one its record names, and every field the schema requires is too."""
    from analysis import records

    schema = json.loads((claims.VERDICTS_JSON.parent / "verdicts.schema.json").read_text())["$defs"]
    verdicts = json.loads(claims.VERDICTS_JSON.read_text())
    kinds = {"cell": records.Cell, "comparison": records.Comparison, "claim_result": records.ClaimResult}
    for name, record in kinds.items():
        assert set(schema[name].get("required", [])) <= set(record.__annotations__), name
    budget = next(b for b in verdicts["budgets"] if b["cells"])
    assert {k for c in budget["cells"] for k in c} <= set(records.Cell.__annotations__)
    assert {k for r in budget["claims"] for k in r} <= set(records.ClaimResult.__annotations__)
    assert {k for r in budget["claims"] for c in r["comparisons"] for k in c} <= set(records.Comparison.__annotations__)


def test_the_typed_document_names_every_part_of_verdicts_json():
    """records.Verdicts and its parts (Budget, Rules, ClaimText, SeedsChanged's rows) name exactly the keys the
    committed verdicts.json has, and every key the schema requires; records.Controls names report.CONTROL_FILES."""
    from analysis import records

    schema = json.loads((claims.VERDICTS_JSON.parent / "verdicts.schema.json").read_text())
    verdicts = json.loads(claims.VERDICTS_JSON.read_text())
    assert set(verdicts) == set(records.Verdicts.__annotations__)
    assert set(schema["required"]) <= set(records.Verdicts.__annotations__)
    assert set(verdicts["rules"]) == set(records.Rules.__annotations__)
    assert {k for c in verdicts["claims"] for k in c} == set(records.ClaimText.__annotations__)
    assert {k for b in verdicts["budgets"] for k in b} == set(records.Budget.__annotations__)
    assert set(schema["$defs"]["budget"]["required"]) <= set(records.Budget.__annotations__)
    changed = verdicts["seeds_changed"]
    assert set(changed) == set(records.SeedsChanged.__annotations__)
    assert {k for c in changed["claims"] for k in c} == set(records.ClaimChange.__annotations__)
    assert {k for c in changed["cells"] for k in c} == set(records.CellChange.__annotations__)
    assert set(records.NO_CONTROLS) == set(records.Controls.__annotations__)


def test_the_stages_are_seed_ranges_that_follow_each_other():
    """claims.Stage: stage one is seeds 0-4, two 5-9, three 10-14, each starting where the one before ends;
    ``total`` is the seeds a cell has once a stage is complete."""
    assert [s.seeds for s in claims.Stage] == [tuple(range(0, 5)), tuple(range(5, 10)), tuple(range(10, 15))]
    assert [s.total for s in claims.Stage] == [5, 10, 15]
    starts = [s.seeds[0] for s in claims.Stage][1:]
    assert starts == [s.total for s in claims.Stage][:-1]
