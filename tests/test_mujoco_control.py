"""The step-size finding on MuJoCo's pendulums at 5M (src/mujoco_control.py, issue 48 §2): its cells are the
campaign's three arms at the claims budget, the sweeps' ``all`` stays the paper's six problems, the comparisons read
as claims.py reads them, and the page before any run says so."""
import json
from pathlib import Path

import numpy as np
import pytest

import mujoco_control as mc
from algorithms.names import PAPER_PROBLEMS
from algorithms.presets import preset_values
from analysis.campaign_plan import matched_overrides
from analysis.control_runs import budget_spec
from analysis.runs_table import Run, read_paper_table2
from runs.cli import build_parser, specs_from_args
from runs.experiment import resolve_config
from runs.profiles import PROFILES, projected_core_hours


def test_the_cells_are_three_arms_on_the_two_mujoco_pendulums_at_the_claims_budget():
    cells = mc.control_cells([0, 1, 2, 3, 4])
    assert set(cells) == {(p, a) for p in ("mujoco_inverted_pendulum", "mujoco_inverted_double_pendulum")
                          for a in ("pdrac", "rac", "rac_matched")}
    claims = PROFILES["claims"]
    for (problem, arm), specs in cells.items():
        assert [s.seed for s in specs] == [0, 1, 2, 3, 4]
        algo = "pdrac" if arm == "pdrac" else "rac"
        overrides = matched_overrides(problem, "authors") if arm == "rac_matched" else {}
        assert specs == [budget_spec(problem, algo, "authors", seed, overrides, claims) for seed in range(5)]
        assert (specs[0].steps, specs[0].profile) == (5_000_000, "claims")
    pdrac = preset_values("authors", "mujoco_inverted_double_pendulum", "pdrac")
    matched = resolve_config(cells["mujoco_inverted_double_pendulum", "rac_matched"][0])
    rac = resolve_config(cells["mujoco_inverted_double_pendulum", "rac"][0])
    assert (matched.alpha, matched.beta) == (pdrac["alpha"], pdrac["beta"]) == (3e-4, 3e-5)
    assert (rac.alpha, rac.beta) == (5e-5, 5e-6)                        # RAC's own, 6x smaller


def test_the_sweeps_all_is_the_papers_six_problems_and_a_mujoco_one_runs_when_named():
    def problems(*argv):
        return {s.problem for s in specs_from_args(build_parser(None).parse_args(["--profile", "smoke", *argv]), None)}

    assert problems() == problems("--problem", "all") == set(PAPER_PROBLEMS)
    assert problems("--problem", "mujoco_inverted_pendulum") == {"mujoco_inverted_pendulum"}


def test_the_dry_run_lists_the_30_runs_and_their_projected_core_hours(tmp_path, capsys):
    assert mc.main(["--dry-run", "--data", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    hours = projected_core_hours([s for specs in mc.control_cells(range(5)).values() for s in specs])
    assert f"30 runs x 5,000,000 samples, 0 complete; the 30 left projected at {hours:,.1f} core-hours" in out
    assert out.count("/claims/mujoco_inverted_") == 30


def fake_runs(values) -> list[Run]:
    """Runs whose best policy re-tested and final performance are both ``values``."""
    return [Run(Path(f"seed{i}"), {"best_policy_retest_mean": float(v), "final_performance": float(v),
                                   "spec": {"seed": i}}, np.zeros(1), np.zeros(1), np.zeros(1))
            for i, v in enumerate(values)]


def exactly(mean: float, std: float, seed: int) -> np.ndarray:
    """Five values with exactly this mean and std (ddof 1)."""
    z = np.random.default_rng(seed).normal(size=5)
    return mean + std * (z - z.mean()) / z.std(ddof=1)


def test_each_rac_arm_against_pdrac_reads_ahead_behind_equivalent_or_undecided():
    ip, idp = mc.PROBLEMS
    loaded = {(ip, "pdrac"): fake_runs(exactly(900.0, 10.0, 0)),
              (ip, "rac"): fake_runs(exactly(300.0, 10.0, 1)),                 # PD-RAC far ahead
              (ip, "rac_matched"): fake_runs(exactly(900.0, 10.0, 2)),         # the same within 10% of 900
              (idp, "pdrac"): fake_runs(exactly(4000.0, 50.0, 3)),
              (idp, "rac"): fake_runs(exactly(3900.0, 2000.0, 4)),             # too noisy to tell
              (idp, "rac_matched"): fake_runs(exactly(9000.0, 50.0, 5))}       # PD-RAC far behind
    rows = mc.comparisons(loaded, read_paper_table2())
    assert len(rows) == len(mc.MEASURES) * 2 * 2
    for measure in mc.MEASURES:
        mine = {(r["problem"], r["arm"]): r for r in rows if r["measure"] == measure}
        assert {key: r["status"] for key, r in mine.items()} == {
            (ip, "rac"): "ahead", (ip, "rac_matched"): "equivalent", (idp, "rac"): "undecided",
            (idp, "rac_matched"): "behind"}
        assert all(r["family"]["size"] == 2 for r in mine.values())                   # Holm over the two problems
        assert mine[ip, "rac"]["margin"] == pytest.approx(90.0)                       # 10% of our PD-RAC's mean
        assert mine[idp, "rac"]["p_holm"] >= mine[idp, "rac"]["p"]
        assert mc.reading(mine[idp, "rac"]).startswith("undecided (MDD ")
    bullet = {(idp, "rac_matched"): {"status": "behind", "diff": -5371.4, "n": [10, 10]}}
    page = mc.build(loaded, rows, bullet, [0, 1, 2, 3, 4], 3.6, "cmd")
    assert "Not run yet" not in page and "30 of the 30 runs complete" in page
    assert "| Inverted Pendulum (MuJoCo) | RAC as run | 5 / 5 | +600.0 [" in page
    assert "| **behind** | behind: -5371.4 (n 10 / 10) |" in page
    assert "| Inverted Pendulum (MuJoCo) | PD-RAC (authors) | 5 | 900.0 ± 10.0 | 900.0 ± 10.0 | 0 of 5 (≥ 950) |" \
        in page
    assert mc.solved_threshold("mujoco_inverted_double_pendulum") == 9100.0
    assert page.count("**equivalent**") == 2 and page.count("**undecided (MDD ") == 2


def test_the_page_of_no_runs_says_not_run_yet_and_reads_the_bullet_control_beside(tmp_path):
    out = tmp_path / "paper"
    (out / "tables").mkdir(parents=True)
    bullet_rows = [{"setting": "Inverted Double Pendulum", "arm": "rac_matched", "status": "behind", "diff": -5371.4,
                    "n": [10, 10]},
                   {"setting": "Inverted Pendulum", "arm": "rac", "status": "undecided", "mdd": 787.4, "diff": 91.5,
                    "n": [10, 10]}]
    (out / "tables" / mc.BULLET_CONTROL).write_text(json.dumps({"comparisons": bullet_rows}))
    assert mc.main(["--no-train", "--quiet", "--data", str(tmp_path / "none"), "--out-dir", str(out)]) == 0
    page = (out / "tables" / "mujoco_control.md").read_text()
    assert "**Not run yet.**" in page and "0 of the 30 runs complete" in page
    assert page.count("| not run yet |") == len(mc.MEASURES) * 2 * 2 and page.count("| not run yet | - |") == 2
    assert "| not run yet | behind: -5371.4 (n 10 / 10) |" in page
    assert "| not run yet | undecided (MDD 787.4): +91.5 (n 10 / 10) |" in page
    data = json.loads((out / "tables" / "mujoco_control.json").read_text())
    assert len(data["cells"]) == 6 and all(c["seeds"] == [] for c in data["cells"])
    assert {r["status"] for r in data["comparisons"]} == {"not testable"}
    with pytest.raises(SystemExit):
        mc.main(["--seeds", "x", "--no-train"])


def _curve_runs(finals, steps=5_000_000, every=500_000):
    """Run stand-ins with a curve rising to each final value (what make_figure reads of a run)."""
    x = np.arange(0, steps + 1, every, dtype=float)
    return [Run(Path(f"seed{i}"), {"spec": {"seed": i}}, x, np.where(x >= steps / 2, v, 0.0), np.zeros_like(x))
            for i, v in enumerate(finals)]


def test_the_figure_sets_each_task_on_bullet_beside_mujoco_on_one_scale(tmp_path):
    """A row per task, Bullet left and MuJoCo right each on its own y-axis; the three arms in the matched control's
    styles (plots.CONTROL_ARM_STYLES); a panel without runs says so; no text leaves the figure; main writes the
    figure beside the page, which embeds it."""
    import matplotlib.pyplot as plt

    from analysis import plots

    bullet = {(p, arm): _curve_runs([100.0, 200.0, 300.0]) for p in mc.PROBLEMS for arm in mc.ARMS}
    loaded = {(mc.PROBLEMS[1], arm): _curve_runs([10.0, 20.0]) for arm in mc.ARMS}
    fig = mc.make_figure(loaded, bullet)
    fig.canvas.draw()
    axes = [ax for ax in fig.axes if ax.get_visible()]
    assert len(axes) == 4 and plots.texts_outside(fig) == []
    assert [ax.get_title().split(",")[1].split("(")[0].strip() for ax in axes] == ["Bullet", "MuJoCo"] * 2
    for left, right in (axes[:2], axes[2:]):
        assert not left.get_shared_y_axes().joined(left, right)          # scales 30x apart
    for ax in (axes[0], axes[2], axes[3]):
        means = {line.get_gid()[5:]: line for line in ax.lines if (line.get_gid() or "").startswith("mean ")}
        assert list(means) == list(mc.ARMS)
        for arm, line in means.items():
            assert line.get_color() == plots.CONTROL_ARM_STYLES[arm]["color"]
    assert [t.get_text() for t in axes[1].texts] == ["no runs yet"] and not axes[1].lines
    plt.close("all")
    out = tmp_path / "paper"
    assert mc.main(["--no-train", "--quiet", "--data", str(tmp_path / "none"), "--out-dir", str(out)]) == 0
    assert (out / "figures" / "mujoco_control.png").stat().st_size > 0
    assert "![the three arms on Bullet and on MuJoCo](../figures/mujoco_control.png)" in (
        out / "tables" / "mujoco_control.md").read_text()
    data = json.loads((out / "tables" / "mujoco_control.json").read_text())
    assert data["bullet_twins"] == [{"problem": p, "bullet": mc.BULLET_TWINS[p]} for p in mc.PROBLEMS]
