"""Property tests of the statistics' invariants (src/analysis/stats.py, judging.compare_arms), by hypothesis: each
holds for every input hypothesis draws, not only for the hand-picked values of test_stats.py."""
import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from analysis import stats
from analysis.judging import adjust_family, compare_arms

PROPERTY = settings(max_examples=60, deadline=None, derandomize=True, database=None)
"""A fixed, derandomized budget and no example database: the suite stays fast, reruns the same examples and
leaves no .hypothesis folder behind."""

p_values = st.lists(st.floats(min_value=0.0, max_value=1.0), min_size=1, max_size=12)
returns = st.lists(st.floats(min_value=-1000.0, max_value=1000.0, allow_nan=False), min_size=3, max_size=12)


def spread(values) -> bool:
    return float(np.std(values)) > 1e-6 * max(1.0, float(np.max(np.abs(values))))


@PROPERTY
@given(p_values)
def test_holm_never_lowers_a_p_value_and_keeps_their_order(ps):
    adjusted = stats.holm(ps)
    assert all(a >= p - 1e-15 and a <= 1.0 for a, p in zip(adjusted, ps, strict=True))
    for i, j in ((i, j) for i in range(len(ps)) for j in range(len(ps)) if ps[i] < ps[j]):
        assert adjusted[i] <= adjusted[j] + 1e-15                      # monotone in the raw p's rank


@PROPERTY
@given(returns, returns, st.floats(min_value=0.1, max_value=500.0))
def test_tost_is_symmetric_under_swapping_the_groups(a, b, margin):
    if not (spread(a) and spread(b)):
        return
    assert math.isclose(stats.tost(a, b, margin), stats.tost(b, a, margin), rel_tol=1e-9, abs_tol=1e-12)


@PROPERTY
@given(st.floats(min_value=0.1, max_value=500.0), st.floats(min_value=0.1, max_value=500.0),
       st.integers(min_value=3, max_value=40), st.integers(min_value=3, max_value=40))
def test_the_mdd_shrinks_with_more_runs_and_grows_with_the_spread(std_a, std_b, n_a, n_b):
    mdd = stats.mdd_summary(std_a, n_a, std_b, n_b, 0.05 / 6)
    assert stats.mdd_summary(std_a, n_a + 1, std_b, n_b + 1, 0.05 / 6) < mdd
    assert stats.mdd_summary(std_a * 1.5, n_a, std_b * 1.5, n_b, 0.05 / 6) > mdd


def test_one_arm_alone_can_move_the_mdd_against_its_own_direction_as_welchs_df_moves():
    """Not invariants (hypothesis found both): one arm's n or spread alone need not move Welch's MDD the way the
    two together do, because Welch's df depends on how balanced the two standard errors are. Another run in the
    tighter arm unbalances them, df falls and the noncentral-t quantile grows faster than the standard error shrinks;
    a wider tighter arm balances them, df rises and the MDD falls. At small n (3 here) the df dominates."""
    level = 0.05 / 6
    base = stats.mdd_summary(1.0, 3, 2.0, 3, level)
    assert stats.mdd_summary(1.0, 4, 2.0, 3, level) > base                    # one more run, a larger MDD
    assert stats.welch_se_df(1.0, 4, 2.0, 3)[1] < stats.welch_se_df(1.0, 3, 2.0, 3)[1]
    assert stats.mdd_summary(1.5, 3, 2.0, 3, level) < base                    # a wider arm, a smaller MDD
    assert stats.welch_se_df(1.5, 3, 2.0, 3)[1] > stats.welch_se_df(1.0, 3, 2.0, 3)[1]


@PROPERTY
@given(returns, returns, returns, st.randoms(use_true_random=False))
def test_a_verdict_does_not_depend_on_which_seed_is_which(a, b, c, rng):
    """A family of two comparisons (a against b, a against c) judged by adjust_family (Welch and TOST, Holm over
    the family, the four-way verdict): relabelling the seeds within each arm changes no number and no verdict."""
    if not (spread(a) and spread(b) and spread(c)):
        return
    margin = 0.1 * abs(float(np.mean(a))) + 1.0

    def family(arms):
        rows = [{**compare_arms(np.array(arms[0]), np.array(other), margin), "scale": 100.0} for other in arms[1:]]
        adjust_family(rows, "relabelled")
        return rows

    shuffled = [list(arm) for arm in (a, b, c)]
    for arm in shuffled:
        rng.shuffle(arm)
    for row, relabelled in zip(family([a, b, c]), family(shuffled), strict=True):
        for key in ("diff", "p", "p_holm", "p_tost", "p_tost_holm", "p_mann_whitney", "p_mann_whitney_holm", "mdd"):
            if row.get(key) is None:
                assert relabelled.get(key) is None, key
            else:
                assert math.isclose(row[key], relabelled[key], rel_tol=1e-9, abs_tol=1e-9), key
        assert row["status"] in ("equivalent", "ahead", "behind", "undecided")      # a verdict was reached
        assert row["status"] == relabelled["status"]


@PROPERTY
@given(returns, returns)
def test_welchs_interval_contains_the_difference_and_its_p_matches_the_interval(a, b):
    if not (spread(a) and spread(b)):
        return
    result = stats.welch(a, b)
    low, high = result["ci95"]
    assert low <= result["diff"] <= high
    assert (result["p"] < 0.05) == (low > 0 or high < 0) or math.isclose(result["p"], 0.05, abs_tol=1e-6)
