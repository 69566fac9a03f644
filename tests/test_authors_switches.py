"""src/authors_switches.py (side experiment): the switch-by-switch table of the authors' preset still runs end
to end (a tiny budget; the real run takes minutes)."""
import authors_switches


def test_authors_switches_writes_its_table(tmp_path):
    out = tmp_path / "switches.md"
    assert authors_switches.main(["--steps", "10000", "--seeds", "0", "--algos", "ars", "--workers", "1",
                                  "--out", str(out)]) == 0
    text = out.read_text()
    assert "| ars | authors preset |" in text and "| ars | paper preset |" in text
    assert text.count("| ars |") == 2 + len(authors_switches.SWITCHES["ars"])
