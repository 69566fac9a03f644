"""src/results.py (Sec. VI): loading and validating run folders: a corrupt run is named and skipped, empty data
is a clear message, a run found twice counts once, override and control-profile runs stay out of table cells,
and the data's one-line label gives each profile's seeds per cell once."""
import json

import fig3_curves
import table2
from results import describe_groups, group_runs, load_runs, load_runs_reporting
from synthetic_runs import synthetic, write_run


def test_empty_data_is_a_clear_message_not_a_traceback(tmp_path, capsys):
    assert table2.main(["--data", str(tmp_path), "--out-dir", str(tmp_path / "out")]) == 1
    assert fig3_curves.main(["--data", str(tmp_path), "--out-dir", str(tmp_path / "out")]) == 1
    assert "no complete runs under" in capsys.readouterr().err


def test_a_corrupt_run_is_named_and_skipped(tmp_path, capsys):
    synthetic(tmp_path / "data", {"pdrac": 30.0}, n=2)
    broken = tmp_path / "data" / "synthetic" / "lunar_lander" / "rac-paper" / "seed1"
    (broken / "run.json").write_text("{ truncated")
    bad_curve = tmp_path / "data" / "synthetic" / "mountain_car" / "ars-paper" / "seed0"
    (bad_curve / "curve.csv").write_text("samples\n0\n")
    runs, problems = load_runs(tmp_path / "data")
    assert {p for p, _ in problems} == {broken, bad_curve} and len(runs) == 46
    assert table2.main(["--data", str(tmp_path / "data"), "--out-dir", str(tmp_path / "out")]) == 0
    err = capsys.readouterr().err
    assert f"skipped {broken}" in err and f"skipped {bad_curve}" in err


def test_a_run_found_twice_counts_once(tmp_path):
    for copy in ("committed", "local"):
        folder = write_run(tmp_path / copy, "inverted_pendulum", "rac", 0, 5.0)
        meta = json.loads((folder / "run.json").read_text())
        meta["config_hash"] = "same-run"
        (folder / "run.json").write_text(json.dumps(meta))
    runs, problems = load_runs(tmp_path)
    assert len(runs) == 1 and not problems


def test_runs_with_overrides_or_of_a_control_profile_stay_out_of_table_cells(tmp_path):
    """The matched-settings arm (RAC with PD-RAC's step sizes) shares algo and preset with RAC: without the
    filter it would be averaged into RAC's Table II cell. Control-profile runs are read by their script."""
    write_run(tmp_path, "inverted_pendulum", "rac", 0, 10.0, preset="authors")
    write_run(tmp_path, "inverted_pendulum", "rac", 0, 900.0, preset="authors", overrides={"alpha": 3e-4})
    write_run(tmp_path, "inverted_pendulum", "rac", 1, 500.0, preset="authors", profile="control")
    assert len(load_runs(tmp_path)[0]) == 3
    groups = group_runs(load_runs_reporting(tmp_path))
    assert [[r.final_performance for r in g] for g in groups.values()] == [[10.0]]
    assert load_runs_reporting(tmp_path, "control") == []


def test_the_label_gives_a_profiles_seeds_per_cell_once_as_a_range(tmp_path):
    """Cells of one profile holding 2 and 3 seeds read "2-3 seeds per cell", not one clause per count."""
    for seed in range(3):
        write_run(tmp_path, "inverted_pendulum", "pdrac", seed, 1000.0, profile="claims", steps=5_000_000)
    for seed in range(2):
        write_run(tmp_path, "lunar_lander", "pdrac", seed, 200.0, profile="claims", steps=5_000_000)
        write_run(tmp_path, "lunar_lander", "rac", seed, 150.0, profile="quick", steps=150_000)
    runs, _ = load_runs(tmp_path)
    assert describe_groups(group_runs(runs)) == ("profile claims (2-3 seeds per cell, 5,000,000 samples per run); "
                                                 "profile quick (2 seeds, 150,000 samples per run)")
