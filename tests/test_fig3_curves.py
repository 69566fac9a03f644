"""src/fig3_curves.py (Sec. VI-A): Fig. 3's learning curves are written as PNG and PDF from synthetic runs."""
import fig3_curves
from synthetic_runs import synthetic, write_run


def test_fig3_writes_png_and_pdf(tmp_path):
    synthetic(tmp_path / "data", {"pdrac": 30.0}, n=2)
    assert fig3_curves.main(["--data", str(tmp_path / "data"), "--out-dir", str(tmp_path / "out")]) == 0
    assert (tmp_path / "out" / "fig3.png").stat().st_size > 20_000
    assert (tmp_path / "out" / "fig3.pdf").exists()


def test_the_campaigns_runs_get_their_own_fig3(tmp_path, capsys):
    """fig3_claims: Fig. 3 over the 5M campaign's runs alone, written beside fig3 when there are any (not with
    --profile, which draws one profile's runs as fig3)."""
    write_run(tmp_path / "data", "inverted_pendulum", "pdrac", 0, 100.0)
    write_run(tmp_path / "data", "inverted_pendulum", "pdrac", 0, 1000.0, profile="claims", steps=5_000_000)
    assert fig3_curves.main(["--data", str(tmp_path / "data"), "--out-dir", str(tmp_path / "out")]) == 0
    assert "fig3_claims.png and .pdf (profile claims (1 seed, 5,000,000 samples per run))" in capsys.readouterr().out
    assert (tmp_path / "out" / "fig3_claims.png").stat().st_size > 20_000
    assert fig3_curves.main(["--data", str(tmp_path / "data"), "--out-dir", str(tmp_path / "one"),
                             "--profile", "synthetic"]) == 0
    assert sorted(p.name for p in (tmp_path / "one").iterdir()) == ["fig3.pdf", "fig3.png"]
