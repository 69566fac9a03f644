"""src/algorithms/rac.py (Sec. II): RAC's actor rule, the regular gradient step of Eq. 5."""
import numpy as np

from algorithms.optim import PlainStep
from algorithms.rac import RegularGradientStep


def test_rac_rule_is_eq5():
    theta = np.array([1.0, -1.0])
    RegularGradientStep(PlainStep(2)).step(theta, np.array([2.0, 4.0]), beta=0.5)
    np.testing.assert_allclose(theta, [2.0, 1.0])
