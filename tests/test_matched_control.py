"""matched_control.py (the matched-settings control): the arms' settings, each comparison's reading, the verdict."""
import dataclasses
import json

import pytest

import matched_control as mc
from runs.experiment import resolve_config
from runs.profiles import PROFILES


def test_the_arms_have_the_step_sizes_of_the_authors_code():
    """Bullet: PD-RAC 3e-4 / 3e-5 (K = 5), RAC 5e-5 / 5e-6; Gym: PD-RAC 4e-4 / 4e-5 (K = 3), RAC 2e-4 / 2e-5
    (paper/authors_code.md). beta / sqrt(K): 3e-5 / sqrt(5) = 1.342e-5, 4e-5 / sqrt(3) = 2.309e-5."""
    expected = {("inverted_pendulum", "pdrac"): (3e-4, 3e-5), ("inverted_pendulum", "rac"): (5e-5, 5e-6),
                ("inverted_pendulum", "rac_matched"): (3e-4, 3e-5),
                ("inverted_pendulum", "rac_matched_sqrt_k"): (3e-4, 1.34e-5),
                ("lunar_lander", "pdrac"): (4e-4, 4e-5), ("lunar_lander", "rac"): (2e-4, 2e-5),
                ("lunar_lander", "rac_matched"): (4e-4, 4e-5), ("lunar_lander", "rac_matched_sqrt_k"): (4e-4, 2.31e-5)}
    for (problem, arm), (alpha, beta) in expected.items():
        config = resolve_config(mc.control_spec(mc.Setting(problem, False), arm, 0))
        assert (config.alpha, config.beta) == pytest.approx((alpha, beta), rel=1e-12), (problem, arm)
        assert config.terminal_mask is False and config.optimizer == "adam"
    masked = resolve_config(mc.control_spec(mc.Setting("inverted_pendulum", True), "rac_matched", 0))
    assert masked.terminal_mask is True and masked.alpha == 3e-4
    assert len(mc.SETTINGS) == 6 and sum(s.mask_restored for s in mc.SETTINGS) == 2
    with pytest.raises(ValueError, match="valid arms: pdrac, rac, rac_matched, rac_matched_sqrt_k"):
        mc.arm_overrides("ppo", mc.SETTINGS[0])


def test_the_claims_profile_reads_the_campaigns_runs_mountain_car_included():
    """--profile claims compares the runs campaign.py trains: the same specs, of its three arms (not beta / sqrt(K)),
    on each of its problems (MountainCar too, which the control profile has not), without the terminal mask."""
    from analysis.campaign_plan import PROBLEMS, arm_spec

    cells = mc.control_specs([0, 3], "claims")
    assert [s.problem for s in mc.profile_settings("claims")] == list(PROBLEMS)
    assert not any(setting.mask_restored for setting, _ in cells) and mc.profile_settings("control") == mc.SETTINGS
    campaign_arms = {"pdrac": ("pdrac", "authors"), "rac": ("rac", "authors"),
                     "rac_matched": ("rac", "authors", "matched")}
    assert {arm for _, arm in cells} == set(campaign_arms) and mc.profile_arms("control") == tuple(mc.ARMS)
    for (setting, arm), specs in cells.items():
        assert specs == [arm_spec(setting.problem, campaign_arms[arm], seed) for seed in (0, 3)], (setting, arm)
    table = mc.build({}, [], "claims", [0, 3], "python src/matched_control.py --profile claims")
    assert "beta/sqrt(K)" not in table and table.count("| Mountain Car Continuous | ") == 3
    assert "beta/sqrt(K)" in mc.build({}, [], "control", [0, 3], "python src/matched_control.py")


def _runs(values):
    """Run stand-ins with these final performances, seeds 0, 1, ... (what comparisons reads of a run)."""
    from types import SimpleNamespace

    return [SimpleNamespace(final_performance=float(v), meta={"spec": {"seed": i}}) for i, v in enumerate(values)]


def test_each_comparison_is_read_by_the_claims_rules_holm_within_the_arms_settings():
    """Per RAC arm a family of settings: PD-RAC 10 ahead at a spread of 1 is ahead; 10 behind is behind; equal means
    at a spread of 1 are equivalent (within 10% of PD-RAC's 100); a spread of 40 leaves it undecided (MDD given)."""
    a, b, c, d = mc.SETTINGS[:4]
    spread = [-1.5, -0.5, 0.5, 1.5]
    loaded = {(a, "pdrac"): _runs([110 + x for x in spread]), (a, "rac_matched"): _runs([100 + x for x in spread]),
              (b, "pdrac"): _runs([100 + x for x in spread]), (b, "rac_matched"): _runs([110 + x for x in spread]),
              (c, "pdrac"): _runs([100 + x for x in spread]), (c, "rac_matched"): _runs([100 - x for x in spread]),
              (d, "pdrac"): _runs([100 + 30 * x for x in spread]),
              (d, "rac_matched"): _runs([110 - 30 * x for x in spread])}
    rows = mc.comparisons(loaded, (a, b, c, d))
    assert [r["status"] for r in rows] == ["ahead", "behind", "equivalent", "undecided"]
    assert all(r["family"] == {"name": "matched-control/rac_matched", "size": 4} for r in rows)
    assert rows[0]["paired_mean"] == pytest.approx(10.0) and rows[3]["mdd"] > 0
    (verdict,) = mc.verdicts(rows, ("pdrac", "rac_matched"))
    assert verdict["status"] == "not supported" and dict(verdict["settings"])["ahead"] == [a.label]
    (ahead,) = mc.verdicts(rows[:1], ("pdrac", "rac_matched"))
    assert ahead["status"] == "supported"
    (open_,) = mc.verdicts(rows[3:], ("pdrac", "rac_matched"))
    assert open_["status"] == "inconclusive" and open_["mdd"] == [(d.label, rows[3]["mdd"])]
    assert mc.verdicts([], ("pdrac", "rac_matched"))[0]["status"] == "not testable"
    record = json.loads(mc.results_json(rows, ("pdrac", "rac_matched"), "control"))
    assert record["verdicts"][0]["status"] == "not supported" and len(record["comparisons"]) == 4


@pytest.mark.slow
def test_end_to_end_on_a_tiny_budget(tmp_path, monkeypatch, capsys):
    """Train every arm of one setting for 3 seeds at 2,000 samples, then the table and the figure."""
    monkeypatch.setattr(mc, "SETTINGS", (mc.Setting("inverted_pendulum", False),))
    monkeypatch.setitem(PROFILES, "control", dataclasses.replace(PROFILES["control"], steps=2000, eval_every=1000,
                                                                 eval_episodes=1, best_retest_episodes=2))
    argv = ["--seeds", "0-2", "--workers", "1", "--data", str(tmp_path / "runs"), "--out-dir", str(tmp_path), "--quiet"]
    assert mc.main(argv) == 0
    table = (tmp_path / "tables" / "matched_control.md").read_text()
    assert "NOT the paper's 5M-sample budget" in table and "PD-RAC beats RAC when both get the same" in table
    assert json.loads((tmp_path / "tables" / "matched_control.json").read_text())["profile"] == "control"
    assert table.count("| Inverted Pendulum | ") == 4 + 3
    assert (tmp_path / "figures" / "matched_control.png").stat().st_size > 10_000
    assert "Figure: paper/figures/matched_control.png " in table           # the table names its own figure
    claims = mc.build({}, [], "claims", [0, 1], "python src/matched_control.py --profile claims")
    assert mc.output_name("claims") == "matched_control_claims" and "figures/matched_control_claims.png " in claims
    assert mc.main(argv[:2] + ["--no-train"] + argv[4:]) == 0            # the committed runs only, no training
    assert (tmp_path / "tables" / "matched_control.md").read_text().split("\n", 3)[3] == table.split("\n", 3)[3]
    meta = tmp_path / "runs" / "control" / "inverted_pendulum" / "rac-authors" / "seed1" / "run.json"
    record = json.loads(meta.read_text())
    record["spec"]["overrides"] = {"beta": 1.0}
    meta.write_text(json.dumps(record))
    assert mc.main(argv[:2] + ["--no-train"] + argv[4:]) == 1
    assert "not the control's" in capsys.readouterr().err


def test_bad_input_is_refused(tmp_path, capsys):
    for argv, message in ((["--profile", "claims"], "trained by src/campaign.py"),
                          (["--seeds", "x"], "malformed --seeds"), (["--workers", "0"], "--workers must be >= 1"),
                          (["--profile", "paper", "--no-train"], "invalid choice")):
        with pytest.raises(SystemExit) as stop:
            mc.main(argv)
        assert stop.value.code == 2 and message in capsys.readouterr().err
    assert mc.main(["--no-train", "--data", str(tmp_path)]) == 1
    assert "no runs of the matched-settings control" in capsys.readouterr().err


def _curve_runs(finals_, steps=170_000, every=10_000):
    """Run stand-ins with a curve rising to each final performance (what make_figure reads of a run)."""
    from types import SimpleNamespace

    import numpy as np

    x = np.arange(0, steps + 1, every, dtype=float)
    return [SimpleNamespace(samples=x, eval_return_mean=np.where(x >= steps / 2, v, 0.0), final_performance=float(v),
                            meta={"spec": {"seed": i}}) for i, v in enumerate(finals_)]


def test_the_figure_one_panel_per_setting_the_shared_colours_and_the_tables_values_at_the_end(monkeypatch):
    """Seven settings (a grid sized from them, none dropped), each arm in its style: PD-RAC and RAC in the colours
    every figure gives them, the matched arms in colours no algorithm has; right of the curves each arm's marker at
    the table's mean final performance; an all-or-nothing InvertedPendulum arm's band and bar within [0, 1000]; no
    title cut off (the mask-restored IDP title was)."""
    import matplotlib.pyplot as plt
    import numpy as np

    from analysis import plots

    settings = (*mc.SETTINGS, mc.Setting("mountain_car", True))
    monkeypatch.setattr(mc, "SETTINGS", settings)
    loaded = {(s, arm): _curve_runs([0, 1000, 0, 1000, 1000] if arm == "rac_matched" else [10, 20, 30])
              for s in settings for arm in mc.ARMS}
    fig = mc.make_figure(loaded, "control")
    fig.canvas.draw()
    visible = [ax for ax in fig.axes if ax.get_visible()]
    assert len(visible) == 7 and plots.texts_outside(fig) == []
    for ax in visible:
        means = {line.get_gid()[5:]: line for line in ax.lines if (line.get_gid() or "").startswith("mean ")}
        assert list(means) == list(mc.ARMS)
        assert means["pdrac"].get_color() == plots.ALGORITHM_COLOURS["pdrac"]
        assert means["rac"].get_color() == plots.ALGORITHM_COLOURS["rac"]
        for arm in ("rac_matched", "rac_matched_sqrt_k"):
            assert means[arm].get_color() not in plots.ALGORITHM_COLOURS.values()
            assert means[arm].get_linestyle() != "-"
        finals_ = {line.get_gid()[6:]: line.get_ydata()[0] for line in ax.lines
                   if (line.get_gid() or "").startswith("final ")}
        assert finals_ == pytest.approx({"pdrac": 20.0, "rac": 20.0, "rac_matched": 600.0, "rac_matched_sqrt_k": 20.0})
        assert ax.get_xlim()[0] <= 0 and 170_000 < ax.get_xlim()[1] <= 1.2 * 170_000
        (band,) = [c for c in ax.collections if c.get_gid() == "band rac_matched"]
        y = np.concatenate([p.vertices[:, 1] for p in band.get_paths()])
        assert y.min() >= 0 and y.max() <= 1000
        bars = [c for c in ax.collections if c.get_gid() != "band rac_matched" and not (c.get_gid() or "")]
        assert all(seg[:, 1].min() >= 0 and seg[:, 1].max() <= 1000 for c in bars for seg in c.get_segments())
    plt.close("all")


def test_the_5m_page_embeds_its_figure_and_says_why_its_end_points_differ_from_the_table():
    claims = mc.build({}, [], "claims", [0, 1], "python src/matched_control.py --profile claims")
    control = mc.build({}, [], "control", [0, 1], "python src/matched_control.py")
    assert "![the matched-settings control, profile claims](../figures/matched_control_claims.png)" in claims
    assert "![" not in control            # REPORT.md includes this page and embeds its figure itself
    for page in (claims, control):
        assert "A curve's last point is one test's 5 episodes" in page
