"""src/report.py (Sec. VI): paper/REPORT.md has one row per claim labelled with its scale, and opens with the
verdicts per budget and the controls' verdict lines."""
from results import load_runs_reporting
from synthetic_runs import synthetic, write_run


def test_report_has_one_row_per_claim_and_labels_the_scale(tmp_path):
    import report
    synthetic(tmp_path / "data", {"pdrac": 30.0}, n=3)
    assert report.main(["--data", str(tmp_path / "data"), "--out", str(tmp_path / "REPORT.md")]) == 0
    text = (tmp_path / "REPORT.md").read_text()
    assert text.count("| Table II: ") == 25                 # 24 cells and the PPO-Linear artifact
    assert "not yet run at the paper's scale" in text and "| reproduced |" not in text.split("Table II: ARS")[1]
    assert "Sec. VI-A: PD-RAC performed clearly better than RAC" in text
    assert report.main(["--data", str(tmp_path / "empty"), "--out", str(tmp_path / "R2.md")]) == 0
    assert "No training data yet" in (tmp_path / "R2.md").read_text()


def test_a_claim_at_the_papers_budget_with_few_runs_says_so(tmp_path):
    """Table II's row of a cell with 5M-sample runs, but fewer than the paper's 30, says "paper budget (5M), up to
    n of its 30 runs: not a verdict"; a cell with short runs only stays "not yet run at the paper's scale"."""
    import report
    from results import load_runs

    for seed in range(3):
        write_run(tmp_path, "inverted_pendulum", "pdrac", seed, 1000.0, profile="claims", steps=5_000_000)
        write_run(tmp_path, "inverted_pendulum", "pdrac", seed, 500.0, profile="quick", steps=150_000)
        write_run(tmp_path, "lunar_lander", "rac", seed, 100.0, profile="quick", steps=150_000)
    for run in (runs := load_runs(tmp_path)[0]):
        run.meta["spec"]["eval_every"] = 10_000                 # Sec. V-C's test interval
    status = {claim: status for claim, status, _ in report.claim_rows(runs)}
    assert status["Table II: PD-RAC on Inverted Pendulum = 1000.00 ± 0.00"] == \
        "paper budget (5M), up to 3 of its 30 runs: not a verdict"
    assert status["Table II: RAC on Lunar Lander Continuous = -16.73 ± 37.79"] == "not yet run at the paper's scale"


def test_runs_beyond_a_zero_spread_claim_at_the_papers_budget_refute_it_when_chance_cannot_explain_them(tmp_path):
    """Table II's "1000.00 ± 0.00" puts all 30 of the paper's runs within 0.032 of 1000 (table2.zero_spread_test):
    authors-preset runs at 5M ending below that make the row "not reproduced" under that preset when they are too
    many for chance (2 of 3: rank test p = 3 / 528); 1 of 3 (p = 3 / 33) is no verdict; the paper preset's runs at
    1000 stay "not a verdict"; ARS's "0.00 ± 0.00" on MountainCar is not refuted by runs at -0.0065, which round
    to -0.01 but lie within the bound."""
    import report
    from results import load_runs

    for seed, (two_off, one_off) in enumerate(((1000.0, 1000.0), (488.2, 488.2), (76.0, 1000.0))):
        write_run(tmp_path / "two", "inverted_pendulum", "pdrac", seed, 1000.0, profile="claims", steps=5_000_000)
        write_run(tmp_path / "two", "inverted_pendulum", "pdrac", seed, two_off, preset="authors", profile="claims",
                  steps=5_000_000)
        write_run(tmp_path / "one", "inverted_pendulum", "pdrac", seed, one_off, preset="authors", profile="claims",
                  steps=5_000_000)
        write_run(tmp_path / "two", "mountain_car", "ars", seed, -0.0065, profile="claims", steps=5_000_000)
    status = {}
    for name in ("two", "one"):
        for run in (runs := load_runs(tmp_path / name)[0]):
            run.meta["spec"]["eval_every"] = 10_000                 # Sec. V-C's test interval
        status[name] = {claim: status for claim, status, _ in report.claim_rows(runs)}
    claim = "Table II: PD-RAC on Inverted Pendulum = 1000.00 ± 0.00"
    assert status["two"][claim] == (
        "not reproduced under the authors preset: 2 of 3 runs at the paper budget (5M) end farther than 0.032 from "
        "1000.00, beyond all of its 30 runs given ± 0.00 (rank test p = 0.0057); paper preset: all 3 runs at the "
        "paper budget (5M) end within 0.032 of 1000.00 (3 of its 30: not a verdict)")
    assert status["one"][claim] == (
        "authors preset: 1 of 3 runs at the paper budget (5M) end farther than 0.032 from 1000.00, beyond all of its "
        "30 runs given ± 0.00, which chance explains too (rank test p = 0.091): not a verdict")
    assert status["two"]["Table II: ARS on Mountain Car Continuous = 0.00 ± 0.00"] == \
        "paper budget (5M), up to 3 of its 30 runs: not a verdict"


def test_the_report_opens_with_verdicts_per_budget_and_the_controls(tmp_path, monkeypatch):
    """REPORT.md's first section: one row per Sec. VI claim with a column per (preset, profile), then the
    verdict lines of the matched-settings control and the rho x K sweep, read from their generated tables."""
    import report

    synthetic(tmp_path / "data", {"pdrac": 30.0}, n=4)
    write_run(tmp_path / "data", "inverted_pendulum", "pdrac", 0, 1000.0, preset="authors", profile="claims",
              steps=5_000_000)
    tables = tmp_path / "paper" / "tables"
    tables.mkdir(parents=True)
    (tables / "matched_control.md").write_text("# M\n\n## Verdict\n\n- Does PD-RAC beat RAC? **no**: of 6 ...\n\n"
                                               "## Final performance per arm\n\n- not a verdict\n")
    monkeypatch.setattr(report, "PAPER_DIR", tmp_path / "paper")
    text = "\n".join(report.verdict_section(load_runs_reporting(tmp_path / "data")))
    assert "| paper preset, synthetic (20,000 samples, up to 4 seeds) |" in text
    assert "| authors preset, paper budget (5M), up to 1 seed (profile claims) |" in text
    assert "| Sec. VI-A: PD-RAC performed clearly better than RAC across all six problems | supported:" in text
    assert "Matched-settings control ([tables/matched_control.md](tables/matched_control.md)): Does PD-RAC beat RAC? " \
           "**no**: of 6 ..." in text and "not a verdict" not in text
    assert "rho x K sensitivity: not yet run" in text and "`periodic-rule-moves-like-rac`: not yet checked" in text
    assert "at the paper's budget (5M" not in text         # no 5M matched-control table: no line about it


def test_the_5m_matched_control_verdict_names_its_seeds_per_setting(tmp_path, monkeypatch):
    """The 5M matched-settings control's verdict lines (tables/matched_control_claims.md) are listed under one
    line naming the seeds each setting compares (the fewest among its three arms); questions about arms the
    campaign has no data for yet ("not testable") are left out."""
    import json

    import report
    from campaign import ARMS, arm_spec
    from records import run_folder

    campaign_root = tmp_path / "results"
    for problem, seeds in (("inverted_pendulum", 5), ("lunar_lander", 3)):
        for arm in (a for a in ARMS if a[1] == "authors"):
            for seed in range(seeds - (problem == "lunar_lander" and len(arm) == 3)):
                folder = run_folder(campaign_root, arm_spec(problem, arm, seed))
                folder.mkdir(parents=True)
                (folder / "run.json").write_text(json.dumps({"final_performance": 1.0}))
    tables = tmp_path / "paper" / "tables"
    tables.mkdir(parents=True)
    (tables / "matched_control_claims.md").write_text(
        "# M\n\n## Verdict\n\n- Does PD-RAC beat RAC at equal steps? **no**: of 2 ...\n"
        "- Does PD-RAC beat RAC with beta/sqrt(K)? not testable: no setting has 2 or more runs of both arms\n\n"
        "## Final performance per arm\n\n- not a verdict\n")
    monkeypatch.setattr(report, "PAPER_DIR", tmp_path / "paper")
    synthetic(tmp_path / "data", {"pdrac": 30.0}, n=2)
    text = "\n".join(report.verdict_section(load_runs_reporting(tmp_path / "data"), campaign_root))
    assert "- Matched-settings control at the paper's budget (5M; seeds per setting: Inverted Pendulum 5, Lunar " \
           "Lander Continuous 2; fewer than 5 is not a verdict; [tables/matched_control_claims.md](tables/" \
           "matched_control_claims.md)):\n  - Does PD-RAC beat RAC at equal steps? **no**: of 2 ...\n- " in text
    assert "beta/sqrt(K)? not testable" not in text
