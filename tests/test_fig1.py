"""Sec. III-B, Fig. 1: the bias of Eq. 17 for large t, as numbers and as a figure."""
import numpy as np
import pytest

import fig1_bias
from fig1_bias import THETA0, eq17_point, improvement_share, periodic_trajectory, rac_trajectory


def _shares(rho, t, beta=0.02, K=5):
    rac_end = rac_trajectory(THETA0, beta, t)[0][-1]
    return (improvement_share(eq17_point(THETA0, beta, rho, t), rac_end),
            improvement_share(periodic_trajectory(THETA0, beta, rho, K, t)[-1], rac_end))


def test_rho1_eq17_is_exactly_rac():
    for t in (1, 10, 90):
        np.testing.assert_allclose(eq17_point(THETA0, 0.02, 1.0, t), rac_trajectory(THETA0, 0.02, t)[0][-1],
                                   atol=1e-12)


def test_eq17_bias_grows_with_t_and_the_periodic_rule_removes_it():
    eq17_small_t, _ = _shares(0.95, 5)
    eq17_large_t, periodic_large_t = _shares(0.95, 90)
    assert eq17_small_t > 0.9                    # little history: Eq. 17 still makes RAC's progress
    assert eq17_large_t < 0.25                   # large t: it lands near theta_0's contour line
    assert periodic_large_t > 0.99               # the periodic rule keeps RAC's progress


def test_script_writes_png_and_pdf_and_prints_values(tmp_path, capsys):
    assert fig1_bias.main(["--out-dir", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    for name in ("J(theta_0)", "J(RAC end, Eq. 5)", "J(Eq. 17 from theta_0", "J(periodic rule"):
        assert name in out
    for ext in ("png", "pdf"):
        assert (tmp_path / f"fig1_bias.{ext}").stat().st_size > 10_000


def test_bad_arguments(tmp_path):
    with pytest.raises(SystemExit) as err:
        fig1_bias.main(["--rho", "1.2", "--out-dir", str(tmp_path)])
    assert err.value.code == 2


def test_unwritable_output_folder(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert fig1_bias.main(["--out-dir", str(blocker / "figs")]) == 1
    assert "cannot write" in capsys.readouterr().err
