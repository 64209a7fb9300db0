"""One paired test of two conditions, chosen as the paper did: :func:`paired_test`.

The test is chosen on the differences ``d = b - a``:

1. Shapiro-Wilk on ``d`` (:func:`scipy.stats.shapiro`);
2. ``p > 0.05`` (no evidence against normality): paired t-test (:func:`scipy.stats.ttest_rel`),
   effect size **Cohen's d_z** ``= mean(d) / sd(d)`` (sample SD, ``ddof = 1``);
3. otherwise: Wilcoxon signed-rank (:func:`scipy.stats.wilcoxon`, zero differences discarded,
   scipy's default p-value method), effect size the **matched-pairs rank-biserial
   correlation** ``r = (R+ - R-) / (R+ + R-)`` over the ranks of the non-zero ``|d|``, in
   [-1, 1].

The choice can be forced (``test``: ``"t"`` or ``"wilcoxon"``). Both effect sizes are positive
when condition ``b`` has the larger values. :func:`holm_adjust` corrects a family of p-values.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats

from ..errors import ConfigError

__all__ = [
    "NORMALITY_ALPHA",
    "MIN_PAIRS",
    "T_TEST",
    "WILCOXON",
    "TEST_CHOICES",
    "PairedTest",
    "paired_test",
    "rank_biserial",
    "holm_adjust",
]

#: Shapiro-Wilk p-value above which the differences are treated as normal.
NORMALITY_ALPHA = 0.05

#: Fewest pairs a test is run on (Shapiro-Wilk needs 3).
MIN_PAIRS = 3

#: Names of the two tests, as reported.
T_TEST = "paired t-test"
WILCOXON = "Wilcoxon signed-rank"

#: Values of the ``test`` choice: Shapiro-Wilk decides, or the test is forced.
TEST_CHOICES = ("auto", "t", "wilcoxon")


def check_test(choice: object, where: str) -> str:
    if choice not in TEST_CHOICES:
        raise ConfigError(f"unknown test {choice!r}", where, f"Use one of {list(TEST_CHOICES)}")
    return str(choice)



@dataclass(frozen=True)
class PairedTest:
    """The result of :func:`paired_test` on differences ``d = b - a``.

    Attributes
    ----------
    test : str
        :data:`T_TEST` or :data:`WILCOXON`.
    statistic : float
        t (t-test) or W, the smaller of the signed-rank sums (Wilcoxon, as scipy reports it).
    p_value : float
        Two-sided p-value.
    df : int or None
        Degrees of freedom of the t-test (n - 1); None for Wilcoxon.
    effect_size : float
        Cohen's d_z (t-test) or the matched-pairs rank-biserial correlation (Wilcoxon).
    effect_size_name : str
        ``"d_z"`` or ``"rank-biserial r"``.
    normality_statistic, normality_p : float
        Shapiro-Wilk W and p-value of the differences.
    """

    test: str
    statistic: float
    p_value: float
    df: int | None
    effect_size: float
    effect_size_name: str
    normality_statistic: float
    normality_p: float


def rank_biserial(differences: Sequence[float]) -> float:
    """Matched-pairs rank-biserial correlation of paired differences.

    ``r = (R+ - R-) / (R+ + R-)``, where ``R+`` and ``R-`` are the sums of the ranks of ``|d|``
    (average ranks for ties) of the positive and negative differences; zero differences are
    discarded, as in the Wilcoxon test.

    Raises
    ------
    ConfigError
        If every difference is zero.
    """
    d = np.asarray(differences, dtype=float)
    d = d[d != 0.0]
    if d.size == 0:
        raise ConfigError("every difference is zero", "rank_biserial", "There is no effect to measure")
    ranks = stats.rankdata(np.abs(d))
    positive, negative = ranks[d > 0].sum(), ranks[d < 0].sum()
    return float((positive - negative) / (positive + negative))


def paired_test(
    a: Sequence[float], b: Sequence[float], alpha: float = NORMALITY_ALPHA, test: str = "auto"
) -> PairedTest:
    """Compare paired samples: Shapiro-Wilk on ``b - a``, then a paired t-test or Wilcoxon.

    Parameters
    ----------
    a, b : sequence of float, shape (N,)
        Values of the same N participants in conditions a and b.
    alpha : float
        Shapiro-Wilk p-values above ``alpha`` choose the t-test.
    test : {"auto", "t", "wilcoxon"}
        ``"auto"``: Shapiro-Wilk chooses; otherwise the test is forced (Shapiro-Wilk is still
        reported).

    Returns
    -------
    PairedTest

    Raises
    ------
    ConfigError
        If the samples differ in length or are not finite, there are fewer than
        :data:`MIN_PAIRS` pairs, every difference is the same (no test is defined), or the
        test is unknown.
    """
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    where = "paired_test"
    test = check_test(test, where)
    if a.shape != b.shape or a.ndim != 1 or not (np.isfinite(a).all() and np.isfinite(b).all()):
        raise ConfigError("the samples must be finite and of equal length", where, "Pass one value per participant")
    if len(a) < MIN_PAIRS:
        raise ConfigError(f"only {len(a)} pairs", where, f"A paired test here needs at least {MIN_PAIRS} participants")
    d = b - a
    if np.ptp(d) == 0.0:
        raise ConfigError(f"every difference equals {d[0]:g}", where, "No test is defined on constant differences")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # scipy warns about small samples
        normality = stats.shapiro(d)
    if test == "t" or (test == "auto" and normality.pvalue > alpha):
        result = stats.ttest_rel(b, a)
        return PairedTest(
            test=T_TEST,
            statistic=float(result.statistic),
            p_value=float(result.pvalue),
            df=int(result.df),
            effect_size=float(d.mean() / d.std(ddof=1)),
            effect_size_name="d_z",
            normality_statistic=float(normality.statistic),
            normality_p=float(normality.pvalue),
        )
    result = stats.wilcoxon(d)
    return PairedTest(
        test=WILCOXON,
        statistic=float(result.statistic),
        p_value=float(result.pvalue),
        df=None,
        effect_size=rank_biserial(d),
        effect_size_name="rank-biserial r",
        normality_statistic=float(normality.statistic),
        normality_p=float(normality.pvalue),
    )


def holm_adjust(p_values: Sequence[float]) -> tuple[float, ...]:
    """Holm's step-down adjustment of a family of p-values, in the input order.

    The k-th smallest of m p-values becomes ``max_{j <= k} min(1, (m - j + 1) p_(j))``.

    Raises
    ------
    ConfigError
        If a p-value is outside [0, 1].
    """
    p = np.asarray(p_values, dtype=float)
    if not ((p >= 0.0) & (p <= 1.0)).all():
        raise ConfigError("p-values must lie in [0, 1]", "holm_adjust")
    m = len(p)
    order = np.argsort(p, kind="stable")
    scaled = np.minimum(1.0, (m - np.arange(m)) * p[order])
    adjusted = np.empty(m)
    adjusted[order] = np.maximum.accumulate(scaled)
    return tuple(float(x) for x in adjusted)

