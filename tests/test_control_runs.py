"""analysis/control_runs.py (what matched_control.py and rho_k_sweep.py share): final performances, the 95%
t-interval (scipy as the oracle), the pairing by seed and the paired difference (by hand), a profile's RunSpec, the
shared command line and its checks, the figure's two files, and reading the cells from synthetic run folders."""
import argparse
import json
import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy import stats

from analysis import control_runs as cr
from runs.experiment import DEFAULT_OUT, RunSpec
from runs.paths import REPO_ROOT
from runs.profiles import PROFILES
from synthetic_runs import write_run

PROBLEM, PROFILE, STEPS = "inverted_pendulum", "synthetic", 20_000     # synthetic_runs.write_run's defaults
HALF_WIDTH_3 = 0.95 / math.sqrt(1 - 0.95**2) * math.sqrt(2) / math.sqrt(3)
"""Half the 95% t-interval of 3 values with sd 1: t_{0.975, 2} / sqrt(3), t_{0.975, 2} = 0.95 sqrt(2 / (1 - 0.95^2))
= 4.3026527 from Student's t with 2 degrees of freedom, F(t) = 1/2 + t / (2 sqrt(2 + t^2))."""


def runs_of(seeds_and_finals):
    """Run stand-ins (what these functions read of a run): final performance and the spec's seed."""
    return [SimpleNamespace(final_performance=float(final), meta={"spec": {"seed": seed}})
            for seed, final in seeds_and_finals]


def scipy_interval(values):
    values = np.asarray(values, float)
    return stats.t.interval(0.95, len(values) - 1, loc=np.mean(values), scale=stats.sem(values))


def spec(seed, algo="rac", steps=STEPS, overrides=None):
    """A control spec whose run folder is the one write_run(root, PROBLEM, algo, seed, ...) writes."""
    return RunSpec(problem=PROBLEM, algo=algo, preset="authors", seed=seed, steps=steps, eval_every=STEPS // 2,
                   eval_episodes=1, profile=PROFILE, overrides=overrides or {})


def write(root, seed, final, algo="rac", overrides=None):
    return write_run(root, PROBLEM, algo, seed, final, preset="authors", profile=PROFILE, steps=STEPS,
                     overrides=overrides)


# ----------------------------------------------------------------------------- numbers
def test_finals_are_the_runs_final_performances_in_order():
    np.testing.assert_array_equal(cr.finals(runs_of([(3, 7.5), (0, -2.0), (9, 100.0)])), [7.5, -2.0, 100.0])
    assert cr.finals([]).shape == (0,)


@pytest.mark.parametrize("values", [[1.0, 2.5, 4.0, 7.5, 3.0], [-10.0, 30.0], [100.0, 101.0, 99.5, 250.0] * 3])
def test_mean_ci_is_the_mean_and_scipys_95_percent_t_interval(values):
    mean, low, high = cr.mean_ci(np.array(values))
    assert mean == pytest.approx(np.mean(values), rel=1e-15)
    assert (low, high) == pytest.approx(scipy_interval(values), rel=1e-12)
    assert all(type(x) is float for x in (mean, low, high))


def test_mean_ci_by_hand():
    """Values 1, 2, 3: mean 2, sd 1, so 2 ± t_{0.975, 2} / sqrt(3) = 2 ± 2.4841377."""
    assert cr.mean_ci([1.0, 2.0, 3.0]) == pytest.approx((2.0, 2.0 - HALF_WIDTH_3, 2.0 + HALF_WIDTH_3), rel=1e-12)
    assert HALF_WIDTH_3 == pytest.approx(2.4841377, rel=1e-7)


def test_mean_ci_below_two_values_has_nan_bounds():
    mean, low, high = cr.mean_ci(np.array([4.25]))
    assert mean == 4.25 and math.isnan(low) and math.isnan(high)
    assert all(math.isnan(x) for x in cr.mean_ci(np.array([])))


def test_mean_ci_of_equal_values_is_a_point():
    assert cr.mean_ci(np.array([5.0, 5.0, 5.0])) == (5.0, 5.0, 5.0)


def test_paired_finals_keep_the_seeds_both_cells_have_in_the_first_cells_order():
    """a has seeds 0-4, b has 4, 2, 0 and 7 (another order, one seed of its own): pairs for seeds 0, 2, 4."""
    a = runs_of([(0, 100.0), (1, 110.0), (2, 95.0), (3, 120.0), (4, 105.0)])
    b = runs_of([(4, 101.0), (2, 90.0), (0, 97.0), (7, 300.0)])
    ours, theirs = cr.paired_finals(a, b)
    np.testing.assert_array_equal(ours, [100.0, 95.0, 105.0])
    np.testing.assert_array_equal(theirs, [97.0, 90.0, 101.0])
    reversed_ours, reversed_theirs = cr.paired_finals(b, a)
    np.testing.assert_array_equal(reversed_ours, [101.0, 90.0, 97.0])
    np.testing.assert_array_equal(reversed_theirs, [105.0, 95.0, 100.0])


def test_paired_difference_by_hand():
    """Differences 3, 5, 4 on the common seeds: mean 4, sd 1, so 4 ± t_{0.975, 2} / sqrt(3) = 4 ± 2.4841377."""
    a = runs_of([(0, 100.0), (1, 110.0), (2, 95.0), (3, 120.0), (4, 105.0)])
    b = runs_of([(4, 101.0), (2, 90.0), (0, 97.0), (7, 300.0)])
    pairs, mean, low, high = cr.paired_difference(a, b)
    assert pairs == 3 and mean == pytest.approx(4.0, rel=1e-15)
    assert (low, high) == pytest.approx((4.0 - HALF_WIDTH_3, 4.0 + HALF_WIDTH_3), rel=1e-12)
    assert (low, high) == pytest.approx(scipy_interval([3.0, 5.0, 4.0]), rel=1e-12)
    assert cr.paired_difference(b, a)[1:] == pytest.approx((-4.0, -4.0 - HALF_WIDTH_3, -4.0 + HALF_WIDTH_3), rel=1e-12)


def test_the_paired_difference_takes_out_the_seeds_common_effect():
    """Each seed shifts both cells by 100 x seed: the cells spread over hundreds, their seed-matched differences
    (2.1, 1.9, ...) only by 0.1, and so does the paired interval (b is given in the other seed order)."""
    a = runs_of([(s, 100.0 * s + 2.0 + 0.1 * (-1) ** s) for s in range(6)])
    b = runs_of([(s, 100.0 * s) for s in reversed(range(6))])
    pairs, mean, low, high = cr.paired_difference(a, b)
    assert pairs == 6 and mean == pytest.approx(2.0, rel=1e-12)
    assert (low, high) == pytest.approx(scipy_interval([2.1, 1.9, 2.1, 1.9, 2.1, 1.9]), rel=1e-10)
    assert 1.8 < low < high < 2.2 and np.std(cr.finals(a)) > 100


def test_no_common_seed_gives_no_pairs():
    ours, theirs = cr.paired_finals(runs_of([(0, 1.0), (1, 2.0)]), runs_of([(2, 3.0)]))
    assert ours.shape == theirs.shape == (0,)
    pairs, *numbers = cr.paired_difference(runs_of([(0, 1.0)]), runs_of([(2, 3.0)]))
    assert pairs == 0 and all(math.isnan(x) for x in numbers)


# ----------------------------------------------------------------------------- specs and the command line
def test_budget_spec_takes_the_profiles_budget():
    """The control profile: 170,000 samples, a 5-episode test every 10,000, 100 re-test episodes."""
    made = cr.budget_spec("inverted_pendulum", "rac", "authors", 3, {"beta": 1e-5}, PROFILES["control"])
    assert made == RunSpec(problem="inverted_pendulum", algo="rac", preset="authors", seed=3, steps=170_000,
                           eval_every=10_000, eval_episodes=5, best_retest_episodes=100, profile="control",
                           overrides={"beta": 1e-5})
    claims = cr.budget_spec("lunar_lander", "pdrac", "paper", 0, {}, PROFILES["claims"])
    assert (claims.steps, claims.eval_every, claims.profile, claims.problem, claims.algo) == \
        (5_000_000, 10_000, "claims", "lunar_lander", "pdrac")


def test_budget_spec_follows_any_profile_given():
    tiny = SimpleNamespace(name="tiny", steps=2000, eval_every=1000, eval_episodes=1, best_retest_episodes=0)
    made = cr.budget_spec("mountain_car", "pdrac", "authors", 8, {"rho": 0.5, "K": 3}, tiny)
    assert (made.steps, made.eval_every, made.eval_episodes, made.best_retest_episodes, made.profile) == \
        (2000, 1000, 1, 0, "tiny")
    assert made.overrides == {"rho": 0.5, "K": 3} and made.seed == 8


def parser_with_control_flags(default_seeds="0-9"):
    parser = argparse.ArgumentParser(prog="control")
    cr.add_arguments(parser, default_seeds, "the tables and figures")
    return parser


def test_the_flags_default_to_two_workers_the_shipped_data_and_paper():
    args = parser_with_control_flags("0-4").parse_args([])
    assert (args.seeds, args.no_train, args.workers, args.max_hours, args.quiet) == ("0-4", False, 2, None, False)
    assert args.data == DEFAULT_OUT and args.out_dir == REPO_ROOT / "paper"
    assert cr.checked_seeds(args) == [0, 1, 2, 3, 4]
    assert "the tables and figures go here" in " ".join(parser_with_control_flags().format_help().split())


def test_the_flags_are_read():
    args = parser_with_control_flags().parse_args(["--seeds", "7,2-4,3", "--no-train", "--workers", "1",
                                                   "--max-hours", "0.5", "--data", "/x/runs", "--out-dir", "/y",
                                                   "--quiet"])
    assert cr.checked_seeds(args) == [2, 3, 4, 7]
    assert (args.no_train, args.workers, args.max_hours, args.quiet) == (True, 1, 0.5, True)
    assert str(args.data) == "/x/runs" and str(args.out_dir) == "/y"


@pytest.mark.parametrize("seeds", ["x", "1-0", "-1", "", "0-", "0,,2", "1.5"])
def test_bad_seeds_are_refused_naming_the_flag(seeds):
    args = parser_with_control_flags().parse_args(["--seeds", seeds])
    with pytest.raises(ValueError, match=f"malformed --seeds {seeds!r}: use non-negative integers and ranges"):
        cr.checked_seeds(args)


@pytest.mark.parametrize("argv, message", [(["--workers", "0"], "--workers must be >= 1, got 0"),
                                           (["--workers", "-3"], "--workers must be >= 1, got -3"),
                                           (["--max-hours", "0"], "--max-hours must be > 0, got 0.0"),
                                           (["--max-hours", "-1"], "--max-hours must be > 0, got -1.0"),
                                           (["--max-hours", "nan"], "--max-hours must be > 0, got nan")])
def test_bad_workers_or_time_box_are_refused_naming_the_flag(argv, message):
    with pytest.raises(ValueError, match=f"^{message}$"):
        cr.checked_seeds(parser_with_control_flags().parse_args(argv))


# ----------------------------------------------------------------------------- reading the cells
def test_an_empty_data_folder_gives_empty_cells_and_an_explanation(tmp_path, capsys):
    cells = {"pdrac": [spec(0, "pdrac"), spec(1, "pdrac")], "rac": [spec(0)]}
    assert cr.load_cells(cells, tmp_path) == {"pdrac": [], "rac": []}
    assert cr.load_or_explain(cells, tmp_path, "the widget control", "python src/widget.py") is None
    assert capsys.readouterr().err == \
        f"error: no runs of the widget control under {tmp_path}; train them with python src/widget.py\n"


def test_the_cells_hold_their_complete_runs_in_the_specs_seed_order(tmp_path, capsys):
    for seed, final in ((2, 30.0), (0, 10.0), (5, 99.0)):          # seed 5 is in no cell; seed 1 was not run
        write(tmp_path, seed, final)
    write(tmp_path, 1, 50.0, algo="pdrac", overrides={"beta": 1e-05})
    cells = {"rac": [spec(0), spec(1), spec(2)], "pdrac-beta": [spec(1, "pdrac", overrides={"beta": 1e-5})],
             "pdrac": [spec(1, "pdrac")]}
    loaded = cr.load_or_explain(cells, tmp_path, "the control", "python src/control.py")
    assert capsys.readouterr().err == ""
    assert [r.meta["spec"]["seed"] for r in loaded["rac"]] == [0, 2]
    np.testing.assert_array_equal(cr.finals(loaded["rac"]), [10.0, 30.0])
    np.testing.assert_array_equal(cr.finals(loaded["pdrac-beta"]), [50.0])
    assert loaded["pdrac"] == []                                    # the same seed without the override: not run
    assert [r.folder for r in cr.load_cells(cells, tmp_path)["rac"]] == [r.folder for r in loaded["rac"]]


def test_pairing_synthetic_runs_matches_them_by_seed(tmp_path):
    for seed, (ours, theirs) in enumerate([(110.0, 100.0), (90.0, 85.0), (130.0, 124.0)]):
        write(tmp_path, seed, ours, algo="pdrac")
        if seed != 1:
            write(tmp_path, seed, theirs)
    loaded = cr.load_cells({"pdrac": [spec(s, "pdrac") for s in range(3)], "rac": [spec(s) for s in (2, 1, 0)]},
                           tmp_path)
    assert [r.meta["spec"]["seed"] for r in loaded["rac"]] == [2, 0]
    pairs, mean, low, high = cr.paired_difference(loaded["pdrac"], loaded["rac"])
    assert pairs == 2 and mean == pytest.approx(8.0)                 # (10 + 6) / 2; seed 1 has no RAC run
    assert (low, high) == pytest.approx(scipy_interval([10.0, 6.0]), rel=1e-12)


def test_a_folder_holding_another_spec_is_refused(tmp_path, capsys):
    """Same folder, other budget (steps are not in the folder's name): the run is not the control's."""
    folder = write(tmp_path, 0, 10.0)
    cells = {"rac": [spec(0, steps=30_000)]}
    with pytest.raises(ValueError, match=r"run\.json records .*'steps': 20000.*, not the control's .*'steps': 30000"):
        cr.load_cells(cells, tmp_path)
    assert cr.load_or_explain(cells, tmp_path, "the control", "python src/control.py") is None
    err = capsys.readouterr().err
    assert err.startswith(f"error: {folder}/run.json records ") and "not the control's" in err


def test_an_edited_override_in_run_json_is_refused(tmp_path):
    folder = write(tmp_path, 0, 10.0, overrides={"beta": 1e-05})
    meta = json.loads((folder / "run.json").read_text())
    meta["spec"]["overrides"] = {"beta": 2e-05}
    (folder / "run.json").write_text(json.dumps(meta))
    with pytest.raises(ValueError, match="not the control's"):
        cr.load_cells({"rac": [spec(0, overrides={"beta": 1e-05})]}, tmp_path)


@pytest.mark.parametrize("damage, message", [("curve", "curve.csv is not the file its run.json records"),
                                             ("json", "Expecting property name")])
def test_a_damaged_run_is_explained_not_raised(tmp_path, capsys, damage, message):
    folder = write(tmp_path, 0, 10.0)
    if damage == "curve":
        (folder / "curve.csv").write_text((folder / "curve.csv").read_text().replace("10.0", "11.0"))
    else:
        (folder / "run.json").write_text("{not json")
    assert cr.load_or_explain({"rac": [spec(0)]}, tmp_path, "the control", "python src/control.py") is None
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1 and message in err


def test_save_figure_writes_png_and_a_pdf_with_stable_bytes(tmp_path):
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(2, 2))
    ax.plot([0, 1], [1, 0])
    cr.save_figure(fig, tmp_path / "figures", "control")
    first = (tmp_path / "figures" / "control.pdf").read_bytes()
    assert (tmp_path / "figures" / "control.png").read_bytes().startswith(b"\x89PNG")
    assert first.startswith(b"%PDF") and b"CreationDate" not in first
    cr.save_figure(fig, tmp_path / "figures", "control")
    plt.close(fig)
    assert (tmp_path / "figures" / "control.pdf").read_bytes() == first


def test_a_run_with_a_tuple_override_is_its_cells_not_refused(tmp_path):
    """run.json holds a tuple override as a JSON list (``--set hidden=32,32``); the spec's tuple still matches it."""
    write(tmp_path, 0, 10.0, overrides={"hidden": (32, 32)})
    loaded = cr.load_cells({"rac": [spec(0, overrides={"hidden": (32, 32)})]}, tmp_path)
    np.testing.assert_array_equal(cr.finals(loaded["rac"]), [10.0])
