"""The statistics every verdict of this artifact rests on, in one place (Sec. VI: the tests the paper claims).

Each function takes plain arrays (or a cell's summary: mean, std with ddof 1, n) and returns numbers; what they
mean for a claim is decided in claims.py, how they read on a page in render.py. Holm and Welch's TOST are checked
against statsmodels in tests/test_stats.py, the rest against hand-computed values and scipy.

    a, b     1-D arrays of final performances (one per run); std is always ddof = 1 (the paper's ± column)
    alpha    ALPHA unless a family's Holm adjustment says otherwise (minimum_detectable_difference)
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, TypedDict

import numpy as np
from numpy.typing import NDArray
from scipy import optimize, stats

Values = Sequence[float] | NDArray[Any]
"""A set of runs' values (or p-values): a sequence of floats or an array."""

ALPHA = 0.05
"""Significance level of every test, before Holm's adjustment."""
POWER = 0.8
"""Power at which a minimum detectable difference is stated."""
EQUIVALENCE_MARGIN = 0.10
"""Equivalence is tested within this fraction: of the paper's value for a Table II cell's *reproduced*; of a scale
for a claim's comparison (judging.equivalence_margin)."""


def mean_std(values: Values) -> tuple[float, float]:
    """(mean, std with ddof 1) of a cell's runs; std is nan for a single run (it has no spread, not "± 0")."""
    values = np.asarray(values, dtype=float)
    return float(np.mean(values)), float(np.std(values, ddof=1)) if len(values) > 1 else float("nan")


def t_half_width(std: float | NDArray[Any], n: int, level: float = 0.95) -> NDArray[np.float64]:
    """Half the ``level`` t-interval of a mean of n values with this std (ddof 1): t_{(1+level)/2, n-1} std / sqrt(n);
    ``std`` may be an array (e.g. per test of a learning curve, over seeds)."""
    half: NDArray[np.float64] = stats.t.ppf((1 + level) / 2, n - 1) * np.asarray(std) / np.sqrt(n)
    return half


def t_interval(values: Values, level: float = 0.95) -> tuple[float, float]:
    """The ``level`` t-interval of the mean: mean ± t_half_width; (nan, nan) below 2 runs."""
    values = np.asarray(values, dtype=float)
    n = len(values)
    if n < 2:
        return float("nan"), float("nan")
    mean, std = mean_std(values)
    half = float(t_half_width(std, n, level))
    return mean - half, mean + half


def welch_df(var_a: float, n_a: int, var_b: float, n_b: int) -> float:
    """Welch-Satterthwaite degrees of freedom from the two variances (ddof 1) and sizes."""
    va, vb = var_a / n_a, var_b / n_b
    if va + vb == 0:
        return float(n_a + n_b - 2)
    return float((va + vb) ** 2 / (va**2 / (n_a - 1) + vb**2 / (n_b - 1)))


class WelchTest(TypedDict):
    """Welch's t-test of a - b (welch, welch_summary)."""

    diff: float
    se: float
    """The standard error of the difference."""
    df: float
    """Welch's degrees of freedom."""
    ci95: tuple[float, float]
    p: float
    """Two-sided."""


class TwoTests(TypedDict):
    """Welch's t-test and Mann-Whitney U of a - b (compare)."""

    diff: float
    p_welch: float
    p_mwu: float


class ZeroSpreadTest(TypedDict):
    """The rank test of our runs against an entry printed "m ± 0.00" (zero_spread_test)."""

    n_off: int
    """Our runs farther from m than any of the paper's can lie."""
    bound: float
    """That distance."""
    p: float


def welch_se_df(std_a: float, n_a: int, std_b: float, n_b: int) -> tuple[float, float]:
    """The standard error of mean_a - mean_b, sqrt(std_a^2 / n_a + std_b^2 / n_b), and its Welch df."""
    return float(np.sqrt(std_a**2 / n_a + std_b**2 / n_b)), welch_df(std_a**2, n_a, std_b**2, n_b)


def welch_summary(mean_a: float, std_a: float, n_a: int, mean_b: float, std_b: float, n_b: int) -> WelchTest:
    """Welch's t-test of two groups given by their summaries: diff = mean_a - mean_b, its standard error, df, its
    95% interval diff ± t_{0.975, df} se and the two-sided p. Two spread-free groups: p = 1 if their means are
    equal, else 0 (no noise can explain it)."""
    diff = float(mean_a - mean_b)
    se, df = welch_se_df(std_a, n_a, std_b, n_b)
    if se == 0.0:
        return {"diff": diff, "se": 0.0, "df": df, "ci95": (diff, diff), "p": 1.0 if diff == 0 else 0.0}
    half = float(stats.t.ppf(0.975, df) * se)
    p = float(stats.ttest_ind_from_stats(mean_a, std_a, n_a, mean_b, std_b, n_b, equal_var=False).pvalue)
    return {"diff": diff, "se": se, "df": df, "ci95": (diff - half, diff + half), "p": p}


def welch(a: Values, b: Values) -> WelchTest:
    """welch_summary of two samples (ddof 1): the same p as scipy.stats.ttest_ind(a, b, equal_var=False)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    return welch_summary(float(np.mean(a)), float(np.std(a, ddof=1)), len(a),
                         float(np.mean(b)), float(np.std(b, ddof=1)), len(b))


def paired_t(a: Values, b: Values) -> float:
    """Two-sided p of the paired t-test of a - b (pairs by index); identical pairs throughout give 1."""
    diffs = np.asarray(a, float) - np.asarray(b, float)
    if np.ptp(diffs) == 0 and diffs[0] == 0:
        return 1.0
    return float(stats.ttest_rel(a, b).pvalue)


def mann_whitney(a: Values, b: Values) -> float:
    """Two-sided Mann-Whitney U p-value (a rank check of Welch that assumes no normality)."""
    return float(stats.mannwhitneyu(np.asarray(a, float), np.asarray(b, float), alternative="two-sided").pvalue)


def compare(a: Values, b: Values) -> TwoTests:
    """Welch's t-test and Mann-Whitney U of two groups: diff = mean(a) - mean(b), p_welch, p_mwu."""
    return {"diff": float(np.mean(a) - np.mean(b)), "p_welch": welch(a, b)["p"], "p_mwu": mann_whitney(a, b)}


def holm(p_values: Values) -> list[float]:
    """Holm-Bonferroni adjusted p-values of one family, in the input order: the i-th smallest times (m - i + 1),
    made monotone, capped at 1 (statsmodels' multipletests(method="holm"))."""
    ps = list(p_values)
    m = len(ps)
    order = np.argsort(ps, kind="stable")
    adjusted, running = np.empty(m), 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * ps[i]))
        adjusted[i] = running
    return adjusted.tolist()


def tost_summary(mean_a: float, std_a: float, n_a: int, mean_b: float, std_b: float, n_b: int,
                 margin: float) -> float:
    """p of Welch's two one-sided tests that |mean_a - mean_b| < margin (small p: equivalent within the margin):
    the larger of the p of H0 diff <= -margin and of H0 diff >= +margin. Spread-free groups: 0 inside, 1 outside."""
    diff = float(mean_a - mean_b)
    se, df = welch_se_df(std_a, n_a, std_b, n_b)
    if se == 0.0:
        return 0.0 if abs(diff) < margin else 1.0
    p_lower = float(stats.t.sf((diff + margin) / se, df))        # H0: diff <= -margin
    p_upper = float(stats.t.cdf((diff - margin) / se, df))       # H0: diff >= +margin
    return max(p_lower, p_upper)


def tost_reach(std_a: float, n_a: int, std_b: float, n_b: int, alpha: float = ALPHA, power: float = POWER) -> float:
    """How far inside the margin a true difference must lie for Welch's TOST at ``alpha`` to declare equivalence
    with ``power`` at these spreads and sizes: (t_{1-alpha, df} + t_{power, df}) * se (the one-sided test against
    the nearer bound decides; the farther one is taken as passed). TOST concludes with that power where
    |difference| + tost_reach < margin."""
    return _detectable(std_a, n_a, std_b, n_b, 1 - alpha, power)


def tost(a: Values, b: Values, margin: float) -> float:
    """tost_summary of two samples (statsmodels' ttost_ind(a, b, -margin, margin, usevar="unequal"))."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    return tost_summary(float(np.mean(a)), float(np.std(a, ddof=1)), len(a),
                        float(np.mean(b)), float(np.std(b, ddof=1)), len(b), margin)


def _two_sided_power(shift: float, df: float, alpha: float) -> float:
    """Power of a two-sided t-test at ``alpha`` with ``df`` degrees of freedom when the true difference is
    ``shift`` >= 0 standard errors: P(T' > t_crit) + P(T' < -t_crit), T' noncentral t with noncentrality
    ``shift``. The far tail is below alpha / 2 and vanishes as the shift grows; scipy returns nan for it where it
    underflows (df 2, shift 13), which counts as 0."""
    critical = stats.t.ppf(1 - alpha / 2, df)
    far_tail = float(stats.nct.cdf(-critical, df, shift))
    return float(stats.nct.sf(critical, df, shift)) + (far_tail if math.isfinite(far_tail) else 0.0)


def _detectable_shift(df: float, alpha: float, power: float) -> float:
    """The noncentrality (true difference in standard errors) a two-sided t-test at ``alpha`` with ``df`` finds
    with ``power``: the root of _two_sided_power = power (statsmodels' power solver does the same for the pooled
    t-test)."""
    low = 0.0
    high = stats.t.ppf(1 - alpha / 2, df) + stats.t.ppf(power, df) + 1.0       # the central guess, plus room
    while _two_sided_power(high, df, alpha) < power:
        high *= 2.0
    return float(optimize.brentq(lambda shift: _two_sided_power(shift, df, alpha) - power, low, high,
                                 xtol=1e-12, rtol=1e-12))


def mdd_summary(std_a: float, n_a: int, std_b: float, n_b: int, alpha: float = ALPHA, power: float = POWER) -> float:
    """The mean difference a two-sided Welch test at ``alpha`` detects with ``power`` at these spreads and sizes:
    delta * se, where delta solves the noncentral-t power equation at Welch's df (_detectable_shift; the central
    approximation (t_{1-alpha/2} + t_power) * se is about 10% low at df ~ 4). With ``alpha`` a Holm-adjusted level
    (ALPHA / family size, the strictest step) it is what the family's verdict could have detected."""
    se, df = welch_se_df(std_a, n_a, std_b, n_b)
    return 0.0 if se == 0.0 else _detectable_shift(df, alpha, power) * se


def paired_mdd(std_diff: float, n: int, alpha: float = ALPHA, power: float = POWER) -> float:
    """The mean difference a two-sided paired t-test at ``alpha`` detects with ``power`` over ``n`` pairs whose
    differences spread ``std_diff``: delta * std_diff / sqrt(n), delta from the noncentral t at n - 1 df
    (mdd_summary's form, for pairs)."""
    se = std_diff / np.sqrt(n)
    return 0.0 if se == 0.0 else float(_detectable_shift(n - 1, alpha, power) * se)


def _detectable(std_a: float, n_a: int, std_b: float, n_b: int, quantile: float, power: float) -> float:
    """(t_{quantile, df} + t_{power, df}) * se of Welch's difference: a test whose critical t is that quantile
    finds a true difference this size with ``power`` (tost_reach's one-sided form: the farther bound is taken as
    passed)."""
    se, df = welch_se_df(std_a, n_a, std_b, n_b)
    return float((stats.t.ppf(quantile, df) + stats.t.ppf(power, df)) * se)


def zero_spread_test(values: Values, printed_mean: float, paper_runs: int, decimals: int = 2) -> ZeroSpreadTest:
    """Do our runs refute a Table II entry "printed_mean ± 0.00" over ``paper_runs`` runs?

    Printed to ``decimals`` places, the entry says the paper's runs have a std below h = 0.5 * 10^-decimals and a
    mean within h of ``printed_mean``. By Samuelson's inequality no run then lies farther than h sqrt(n - 1) from
    the mean of its n (ddof 0; with ddof 1 the bound is h (n - 1) / sqrt(n), tighter), so none of the paper's runs
    lies farther than ``bound`` = h + h sqrt(paper_runs - 1) from ``printed_mean``. A run of ours beyond that lies
    beyond all of theirs. Were ours and theirs drawn alike (exchangeable), the chance that the k runs farthest from
    ``printed_mean`` among all of them are ours is C(n, k) / C(n + paper_runs, k): a rank test that assumes nothing
    about the distribution (ties only make it conservative). A single run off, even of a handful, can be chance.

    Returns n_off (our runs farther than bound), bound and p (1 when none is off)."""
    values = np.asarray(values, dtype=float)
    half_unit = 0.5 * 10.0 ** -decimals
    bound = half_unit * (1.0 + np.sqrt(paper_runs - 1))
    n, n_off = len(values), int(np.sum(np.abs(values - printed_mean) > bound))
    p = float(math.comb(n, n_off) / math.comb(n + paper_runs, n_off))
    return {"n_off": n_off, "bound": float(bound), "p": p}


def fisher_exact(successes_a: int, n_a: int, successes_b: int, n_b: int) -> float:
    """Two-sided Fisher's exact test of two success counts (an all-or-nothing outcome such as InvertedPendulum's
    1000: a run reaches it or not)."""
    table = [[successes_a, n_a - successes_a], [successes_b, n_b - successes_b]]
    return float(stats.fisher_exact(table, alternative="two-sided").pvalue)


def iqm(values: Values) -> tuple[float, tuple[float, float]]:
    """The interquartile mean and its 95% percentile-bootstrap interval (2,000 resamples, seed 0); the interval is
    the point where all runs agree, nan below two runs."""
    values = np.asarray(values, dtype=float)
    mean = float(stats.trim_mean(values, 0.25))
    if len(values) < 2:
        return mean, (float("nan"), float("nan"))
    if np.ptp(values) == 0:
        return mean, (mean, mean)
    boot = stats.bootstrap((values,), lambda x, axis: stats.trim_mean(x, 0.25, axis=axis), n_resamples=2000,
                           confidence_level=0.95, method="percentile", rng=np.random.default_rng(0))
    return mean, (float(boot.confidence_interval.low), float(boot.confidence_interval.high))


def format_mean_std(values: Values, digits: int = 1, plus_minus: str = "±") -> str:
    """"mean ± std" (ddof 1) of a cell's runs; a single run reads "x (1 run)", no runs "-"."""
    values = np.asarray(values, dtype=float)
    if len(values) == 0:
        return "-"
    mean, std = mean_std(values)
    if len(values) == 1:
        return f"{mean:.{digits}f} (1 run)"
    return f"{mean:.{digits}f} {plus_minus} {std:.{digits}f}"
