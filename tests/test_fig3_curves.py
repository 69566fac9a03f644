"""src/fig3_curves.py (Sec. VI-A): Fig. 3's learning curves are written as PNG and PDF from synthetic runs."""
import fig3_curves
from synthetic_runs import synthetic


def test_fig3_writes_png_and_pdf(tmp_path):
    synthetic(tmp_path / "data", {"pdrac": 30.0}, n=2)
    assert fig3_curves.main(["--data", str(tmp_path / "data"), "--out-dir", str(tmp_path / "out")]) == 0
    assert (tmp_path / "out" / "fig3.png").stat().st_size > 20_000
    assert (tmp_path / "out" / "fig3.pdf").exists()
