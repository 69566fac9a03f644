"""src/derivations.py (Sec. III-A/B): the numerical checks of Eqs. 8-19 (Eq. 17 maximises Eq. 11, Eq. 9's
lines as printed, the periodic rule's accumulator, rho = 1 or K = 1 => RAC on real trajectories) and the
derivation-check script (one line per check, non-zero exit when any check fails)."""
from pathlib import Path

import numpy as np
import pytest

import derivations
from algorithms.pdrac import PDRACConfig
from conftest import REPO_ROOT
from derivations import (
    Check,
    check_eq9_lines,
    check_eq15_as_printed,
    check_eq17_is_eq11_maximiser,
    check_pdrac_is_rac_on_trajectories,
    check_periodic_rule_accumulator,
    check_periodic_rule_reduces_to_rac,
    check_rho1_is_arithmetic_average,
    train_theta,
)

TABLE = Path("paper") / "tables" / "derivations.md"


@pytest.mark.slow
def test_every_check_passes_and_the_table_is_the_committed_one(tmp_path, monkeypatch, capsys):
    """The main job's derivations stage: this test stands for it in tests/test_fresh_clone.py, so the table
    it writes must be the committed one to the byte (no timings, no machine-dependent digits)."""
    monkeypatch.setattr(derivations, "REPO_ROOT", tmp_path)
    assert derivations.main([]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[-1].startswith("15 of 15 derivation checks passed")
    assert all(line.startswith("PASS") for line in out[:-1])
    table = (tmp_path / TABLE).read_text()
    assert table.count("| PASS |") == 15
    assert "| `fig2-critic-vs-autograd` | Fig. 2 / Eq. 4: dV/dv | < 1e-" in table     # a decade, not BLAS digits
    assert table == (REPO_ROOT / TABLE).read_text(), f"{TABLE} is stale: run ./run_all.sh derivations and commit it"
    assert (tmp_path / TABLE.with_suffix(".json")).read_text() == (REPO_ROOT / TABLE.with_suffix(".json")).read_text()


def test_a_failing_check_fails_the_script(monkeypatch, capsys):
    bad = Check("broken", "Eq. 0", 1.0, 1e-9, "match", "a deliberately failing check")
    monkeypatch.setattr(derivations, "run_checks", lambda: [bad])
    assert derivations.main(["--no-write"]) == 1
    assert "FAIL  broken" in capsys.readouterr().out


def test_expect_differ_semantics():
    assert Check("e", "E", 0.5, 1e-3, "differ", "").passed
    assert not Check("e", "E", 1e-6, 1e-3, "differ", "").passed


def test_errors_are_published_as_decades():
    assert Check("m", "E", 3.33e-16, 1e-12, "match", "").bound == "< 1e-15"
    assert Check("m", "E", 4.86e-16, 1e-12, "match", "").bound == "< 1e-15"
    assert Check("d", "E", 7.14e-4, 1e-6, "differ", "").bound == ">= 1e-4"
    assert Check("z", "E", 0.0, 1e-15, "match", "").bound == "0"


@pytest.mark.parametrize("check", [check_eq17_is_eq11_maximiser, check_rho1_is_arithmetic_average,
                                   check_eq15_as_printed, check_periodic_rule_accumulator,
                                   check_periodic_rule_reduces_to_rac])
def test_derivation_check(check):
    result = check()
    assert result.passed, result.line()


def test_eq9_lines_as_printed_disagree_with_eq8():
    for result in check_eq9_lines():
        assert result.passed, result.line()


def test_pdrac_with_rho1_or_K1_is_rac_on_real_trajectories():
    equal, differs = check_pdrac_is_rac_on_trajectories(steps=4_000)
    assert equal.passed, equal.line()
    assert differs.passed, differs.line()


def test_same_seed_same_parameters_different_seed_different():
    a = train_theta("pdrac", PDRACConfig(), steps=1_500, seed=3)
    b = train_theta("pdrac", PDRACConfig(), steps=1_500, seed=3)
    c = train_theta("pdrac", PDRACConfig(), steps=1_500, seed=4)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)


def test_the_checks_outcomes_are_data_report_reads(tmp_path):
    """derivations.json (what report.py reads): per check its result, decade and note; {} when it is missing."""
    path = tmp_path / "derivations.json"
    path.write_text(derivations.results_json([Check("broken", "Eq. 0", 1.0, 1e-9, "match", "on purpose")]))
    assert derivations.read_results(path) == {"broken": {"equation": "Eq. 0", "passed": False, "bound": "< 1e1",
                                                         "tolerance": 1e-9, "expect": "match", "note": "on purpose"}}
    assert derivations.read_results(tmp_path / "missing.json") == {}
