"""rho_k_sweep.py (Sec. V-B's rho and K): the grid, the exact-RAC lines of the grid, end to end on a tiny budget."""
import dataclasses

import pytest

import rho_k_sweep as rk
from analysis import render
from runs.experiment import RunSpec, resolve_config, run
from runs.folders import format_curve


def test_the_grid_names_rho_and_k_in_every_cell_and_keeps_the_paper_preset_otherwise():
    cells = rk.grid_specs([0, 1])
    assert len(cells) == 3 * (4 * 4 - 3) and all(len(v) == 2 for v in cells.values())   # K = 1 run at rho = 1 only
    config = resolve_config(cells[("inverted_pendulum", 0.95, 5)][0])
    default = resolve_config(RunSpec(problem="inverted_pendulum", algo="pdrac"))
    assert config == default                         # Table I's rho = 0.95, K = 5: only the folder name differs
    assert resolve_config(cells[("inverted_pendulum", 0.5, 10)][0]).K == 10


def test_k_equal_1_is_rac_to_the_bit_whatever_rho():
    """With K = 1 the period's weight is 1 (acc = g, S = 1), so Eq. 18 lands where Eq. 19 did: the K = 1
    column of the grid is RAC's run, bit for bit, for every rho (a single-line bug in the rule breaks this)."""
    kwargs = dict(problem="inverted_pendulum", steps=3000, eval_every=1000, eval_episodes=1, best_retest_episodes=0,
                  seed=4)
    rac = format_curve(run(RunSpec(algo="rac", **kwargs)).curve)
    for rho in (0.5, 1.0):
        assert format_curve(run(RunSpec(algo="pdrac", overrides={"rho": rho, "K": 1}, **kwargs)).curve) == rac
    assert format_curve(run(RunSpec(algo="pdrac", overrides={"rho": 0.5, "K": 3}, **kwargs)).curve) != rac


def test_end_to_end_on_a_tiny_budget(tmp_path, monkeypatch):
    monkeypatch.setattr(rk, "PROBLEMS", ("inverted_pendulum",))
    monkeypatch.setattr(rk, "RHOS", (0.95, 1.0))
    monkeypatch.setattr(rk, "KS", (1, 5))
    monkeypatch.setattr(rk, "PROFILE", dataclasses.replace(rk.PROFILE, steps=2000, eval_every=1000, eval_episodes=1,
                                                           best_retest_episodes=0))
    argv = ["--seeds", "0-1", "--workers", "1", "--data", str(tmp_path / "runs"), "--out-dir", str(tmp_path), "--quiet"]
    assert rk.main(argv) == 0
    text = (tmp_path / "tables" / "rho_k.md").read_text()
    assert text.count("(n=2)") == 3 and text.count("vs rho=1:") == 1 and "NOT the paper's 5M-sample budget" in text
    assert "= rho 1 (RAC to the bit)" in text          # the K = 1 column: rho = 0.95 is the rho = 1 run
    assert (tmp_path / "figures" / "rho_k.pdf").exists()
    assert "- Inverted Pendulum: " in text
    assert "(0 of 1, Holm over the sweep's 1" in text or "of 1 cells differ" in text
    assert rk.main(argv[:2] + ["--no-train"] + argv[4:]) == 0
    assert (tmp_path / "tables" / "rho_k.md").read_text() == text


@pytest.mark.parametrize("argv,message", [(["--seeds", "1-0"], "malformed --seeds"),
                                          (["--workers", "0"], "--workers must be >= 1"),
                                          (["--max-hours", "-1"], "--max-hours must be > 0")])
def test_bad_input_is_refused(argv, message, capsys):
    with pytest.raises(SystemExit) as stop:
        rk.main(argv)
    assert stop.value.code == 2 and message in capsys.readouterr().err


def test_the_verdict_names_the_cells_that_differ_from_rac(monkeypatch):
    monkeypatch.setattr(rk, "PROBLEMS", ("inverted_pendulum", "lunar_lander"))
    rows = [{"problem": "inverted_pendulum", "rho": 0.5, "K": 3, "diff": -120.0, "p_holm": 0.01, "n": 5},
            {"problem": "inverted_pendulum", "rho": 0.8, "K": 3, "diff": 10.0, "p_holm": 0.6, "n": 5}]
    ip, ll = rk.verdicts(rows)
    assert ip == {"problem": "inverted_pendulum", "tested": 2, "family_size": 2, "n": 5,
                  "differ": [{"rho": 0.5, "K": 3, "diff": -120.0}], "largest_gain": {"rho": 0.8, "K": 3, "diff": 10.0}}
    assert ll == {"problem": "lunar_lander", "tested": 0, "family_size": 2, "n": None, "differ": [],
                  "largest_gain": None}
    assert render.rho_k_line(ip) == "Inverted Pendulum: 1 of 2 cells differ from RAC: rho 0.5, K 3 (-120)"
    assert render.rho_k_line(ll).endswith("not run")
    rows[0]["p_holm"] = 0.2
    assert render.rho_k_line(rk.verdicts(rows)[0]).startswith(
        "Inverted Pendulum: no cell differs significantly from RAC (0 of 2")
