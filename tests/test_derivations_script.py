"""The derivation-check script: one line per check, non-zero exit when any check fails."""
import derivations
from derivations import Check


def test_every_check_passes_and_the_table_is_written(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(derivations, "REPO_ROOT", tmp_path)
    assert derivations.main([]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[-1].startswith("15 of 15 derivation checks passed")
    assert all(line.startswith("PASS") for line in out[:-1])
    table = (tmp_path / "paper" / "tables" / "derivations.md").read_text()
    assert table.count("| PASS |") == 15
    assert "| `fig2-critic-vs-autograd` | Fig. 2 / Eq. 4: dV/dv | < 1e-" in table     # a decade, not BLAS digits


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
