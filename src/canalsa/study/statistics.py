"""Paired comparison of study conditions, chosen as the paper did, with scipy.stats.

For each task and measure, the participants who have a value in both conditions are paired and
the test is chosen on the differences ``d = b - a``:

1. Shapiro-Wilk on ``d`` (:func:`scipy.stats.shapiro`);
2. ``p > 0.05`` (no evidence against normality): paired t-test (:func:`scipy.stats.ttest_rel`),
   effect size **Cohen's d_z** ``= mean(d) / sd(d)`` (sample SD, ``ddof = 1``);
3. otherwise: Wilcoxon signed-rank (:func:`scipy.stats.wilcoxon`, zero differences discarded,
   scipy's default p-value method), effect size the **matched-pairs rank-biserial
   correlation** ``r = (R+ - R-) / (R+ + R-)`` over the ranks of the non-zero ``|d|``, in
   [-1, 1].

The choice can be forced per measure (``tests``: ``"t"`` or ``"wilcoxon"``; ``"auto"`` is the
Shapiro-Wilk choice above, the default), as the paper did: a paired t-test for the USE
questionnaire and Wilcoxon for NASA-TLX. Shapiro-Wilk is still run and reported.

Both effect sizes are positive when condition ``b`` has the larger values. Outliers are flagged
per condition with Tukey's fences (outside ``[Q1 - 1.5 IQR, Q3 + 1.5 IQR]``, quartiles by linear
interpolation); they are reported, not removed. With more than two conditions every pair is
compared; Holm's correction may be applied within each task x measure. ``docs/study.md``
explains the choices.
"""

from __future__ import annotations

import itertools
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np
from scipy import stats

from ..errors import ConfigError
from .results import StudyTable

__all__ = [
    "NORMALITY_ALPHA",
    "TUKEY_K",
    "MIN_PAIRS",
    "T_TEST",
    "WILCOXON",
    "TEST_CHOICES",
    "TukeyFences",
    "ConditionSummary",
    "PairedTest",
    "PairedComparison",
    "StudyComparison",
    "tukey_fences",
    "paired_test",
    "rank_biserial",
    "holm_adjust",
    "compare_conditions",
]

#: Shapiro-Wilk p-value above which the differences are treated as normal.
NORMALITY_ALPHA = 0.05

#: Multiple of the interquartile range of Tukey's fences.
TUKEY_K = 1.5

#: Fewest pairs a test is run on (Shapiro-Wilk needs 3).
MIN_PAIRS = 3

#: Names of the two tests, as reported.
T_TEST = "paired t-test"
WILCOXON = "Wilcoxon signed-rank"

#: Values of the ``test`` choice: Shapiro-Wilk decides, or the test is forced.
TEST_CHOICES = ("auto", "t", "wilcoxon")


def _check_test(choice: object, where: str) -> str:
    if choice not in TEST_CHOICES:
        raise ConfigError(f"unknown test {choice!r}", where, f"Use one of {list(TEST_CHOICES)}")
    return str(choice)


@dataclass(frozen=True)
class TukeyFences:
    """Tukey's fences of a sample: values outside ``[lower, upper]`` are outliers.

    Attributes
    ----------
    q1, q3 : float
        First and third quartiles (linear interpolation, ``numpy.percentile`` default).
    lower, upper : float
        ``q1 - k IQR`` and ``q3 + k IQR`` with ``k =`` :data:`TUKEY_K`.
    """

    q1: float
    q3: float
    lower: float
    upper: float

    def outside(self, values: np.ndarray) -> np.ndarray:
        """Boolean mask (N,) of the values outside the fences."""
        values = np.asarray(values, dtype=float)
        return (values < self.lower) | (values > self.upper)


def tukey_fences(values: Sequence[float], k: float = TUKEY_K) -> TukeyFences:
    """Tukey's fences of ``values`` (at least one finite number).

    Raises
    ------
    ConfigError
        If ``values`` is empty or not finite, or ``k`` is negative.
    """
    values = np.asarray(values, dtype=float)
    if values.size == 0 or not np.isfinite(values).all() or not k >= 0.0:
        raise ConfigError("Tukey's fences need finite values and k >= 0", "tukey_fences")
    q1, q3 = (float(q) for q in np.percentile(values, [25.0, 75.0]))
    iqr = q3 - q1
    return TukeyFences(q1, q3, q1 - k * iqr, q3 + k * iqr)


@dataclass(frozen=True)
class ConditionSummary:
    """Descriptive statistics of one condition over the paired participants.

    Attributes
    ----------
    condition : str
    n : int
        Number of values (the paired participants).
    mean, sd, median : float
        Mean, sample standard deviation (``ddof = 1``; 0 for a single value) and median.
    fences : TukeyFences
    outliers : tuple of str
        Participants whose value is outside the fences.
    """

    condition: str
    n: int
    mean: float
    sd: float
    median: float
    fences: TukeyFences
    outliers: tuple[str, ...]

    @classmethod
    def of(cls, condition: str, participants: Sequence[str], values: np.ndarray) -> ConditionSummary:
        """Summarise ``values`` (N,) of ``participants`` (N) in ``condition``."""
        values = np.asarray(values, dtype=float)
        fences = tukey_fences(values)
        outside = fences.outside(values)
        return cls(
            condition=condition,
            n=len(values),
            mean=float(values.mean()),
            sd=float(values.std(ddof=1)) if len(values) > 1 else 0.0,
            median=float(np.median(values)),
            fences=fences,
            outliers=tuple(p for p, out in zip(participants, outside) if out),
        )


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
    test = _check_test(test, where)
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


@dataclass(frozen=True)
class PairedComparison:
    """Two conditions compared on one measure of one task.

    Attributes
    ----------
    task, measure : str
    condition_a, condition_b : str
        Differences are ``b - a``.
    participants : tuple of str
        The paired participants, in file order.
    dropped : tuple of str
        Participants with a value in only one of the two conditions (or in neither), left out.
    a, b : ConditionSummary or None
        Descriptives over the paired participants (None without pairs).
    mean_difference, sd_difference : float or None
        Mean and sample SD of ``b - a`` (None without pairs; SD None for one pair).
    test : PairedTest or None
        None when no test is defined; :attr:`note` says why.
    p_adjusted : float or None
        Holm-adjusted p-value when the correction was asked for, else None.
    note : str
        Why no test was run, or ``""``.
    """

    task: str
    measure: str
    condition_a: str
    condition_b: str
    participants: tuple[str, ...]
    dropped: tuple[str, ...]
    a: ConditionSummary | None
    b: ConditionSummary | None
    mean_difference: float | None
    sd_difference: float | None
    test: PairedTest | None
    p_adjusted: float | None = None
    note: str = ""

    @property
    def n(self) -> int:
        """Number of pairs."""
        return len(self.participants)


@dataclass(frozen=True)
class StudyComparison:
    """Every paired comparison of a study table.

    Attributes
    ----------
    comparisons : tuple of PairedComparison
        By task, then measure, then pair of conditions.
    conditions : tuple of str
        The conditions compared, in order.
    correction : {"holm"} or None
    source : str
        Where the table came from.
    ignored_columns : tuple of str
        Non-numeric columns of the table, not analysed.
    forced_tests : tuple of (str, str)
        ``(measure, test)`` for the measures whose test was forced ("t" or "wilcoxon").
    """

    comparisons: tuple[PairedComparison, ...]
    conditions: tuple[str, ...]
    correction: Literal["holm"] | None
    source: str = ""
    ignored_columns: tuple[str, ...] = ()
    forced_tests: tuple[tuple[str, str], ...] = ()

    @property
    def pairwise(self) -> bool:
        """Whether more than two conditions were compared pair by pair."""
        return len(self.conditions) > 2

    @property
    def tasks(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys(c.task for c in self.comparisons))

    @property
    def measures(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys(c.measure for c in self.comparisons))

    def of_task(self, task: str) -> tuple[PairedComparison, ...]:
        """The comparisons of one task."""
        return tuple(c for c in self.comparisons if c.task == task)

    @property
    def dropped_pairs(self) -> int:
        """Total number of participants left out of a comparison for lack of a pair."""
        return sum(len(c.dropped) for c in self.comparisons)


def compare_conditions(
    table: StudyTable,
    measures: Sequence[str] | None = None,
    conditions: Sequence[str] | None = None,
    correction: Literal["holm"] | None = None,
    tests: Mapping[str, str] | str = "auto",
) -> StudyComparison:
    """Paired comparison of conditions per task and measure.

    Parameters
    ----------
    table : StudyTable
    measures : sequence of str, optional
        Default: every measure of the table.
    conditions : sequence of str, optional
        Conditions to compare and their order (differences are later minus earlier). Default:
        every condition in order of first appearance. With more than two, every pair.
    correction : {"holm"} or None
        Holm's correction over the pairs of conditions within each task x measure.
    tests : str or mapping of str to str
        The test (:data:`TEST_CHOICES`) for every measure, or per measure name (measures not
        named: ``"auto"``).

    Returns
    -------
    StudyComparison

    Raises
    ------
    ConfigError
        For an unknown measure or condition, fewer than two conditions, an unknown correction,
        or an unknown test or a test given for a measure not compared.
    """
    where = "compare_conditions"
    measures = tuple(table.measures if measures is None else dict.fromkeys(measures))
    conditions = tuple(table.conditions if conditions is None else dict.fromkeys(conditions))
    unknown = [m for m in measures if m not in table.measures] + [c for c in conditions if c not in table.conditions]
    if unknown:
        raise ConfigError(
            f"unknown measure or condition {unknown}",
            table.source or where,
            f"Measures: {list(table.measures)}; conditions: {list(table.conditions)}",
        )
    if len(conditions) < 2:
        raise ConfigError(f"only the conditions {list(conditions)}", table.source or where, "Compare two or more conditions")
    if correction not in (None, "holm"):
        raise ConfigError(f"unknown correction {correction!r}", where, "Use 'holm' or None")
    if not measures:
        raise ConfigError("the table has no numeric measure", table.source or where, "Add measure columns of numbers")
    chosen = _tests_per_measure(tests, measures, where)
    comparisons = []
    for task in table.tasks:
        for measure in measures:
            pairs = itertools.combinations(conditions, 2)
            family = [_compare_pair(table, task, measure, a, b, chosen[measure]) for a, b in pairs]
            comparisons.extend(_holm(family) if correction == "holm" else family)
    forced = tuple((m, test) for m, test in chosen.items() if test != "auto")
    return StudyComparison(tuple(comparisons), conditions, correction, table.source, table.ignored_columns, forced)


def _values(table: StudyTable, task: str, measure: str, condition: str) -> dict[str, float]:
    return {
        row.participant: row.values[measure]
        for row in table.rows
        if row.task == task and row.condition == condition and row.values[measure] is not None
    }


def _tests_per_measure(tests: Mapping[str, str] | str, measures: Sequence[str], where: str) -> dict[str, str]:
    if isinstance(tests, str):
        return {m: _check_test(tests, where) for m in measures}
    unknown = [m for m in tests if m not in measures]
    if unknown:
        raise ConfigError(f"test given for {unknown}, not compared", where, f"Measures compared: {list(measures)}")
    return {m: _check_test(tests.get(m, "auto"), f"{where}: test of {m}") for m in measures}


def _compare_pair(table: StudyTable, task: str, measure: str, a: str, b: str, test: str = "auto") -> PairedComparison:
    values_a, values_b = _values(table, task, measure, a), _values(table, task, measure, b)
    in_task = dict.fromkeys(r.participant for r in table.rows if r.task == task)
    paired = tuple(p for p in in_task if p in values_a and p in values_b)
    dropped = tuple(p for p in in_task if p not in paired)
    base = dict(task=task, measure=measure, condition_a=a, condition_b=b, participants=paired, dropped=dropped)
    if not paired:
        return PairedComparison(**base, a=None, b=None, mean_difference=None, sd_difference=None, test=None,
                                note="no participant has a value in both conditions")  # fmt: skip
    xa = np.array([values_a[p] for p in paired])
    xb = np.array([values_b[p] for p in paired])
    d = xb - xa
    described = dict(
        a=ConditionSummary.of(a, paired, xa),
        b=ConditionSummary.of(b, paired, xb),
        mean_difference=float(d.mean()),
        sd_difference=float(d.std(ddof=1)) if len(d) > 1 else None,
    )
    try:
        result = paired_test(xa, xb, test=test)
    except ConfigError as exc:
        return PairedComparison(**base, **described, test=None, note=exc.what)
    return PairedComparison(**base, **described, test=result)


def _holm(family: list[PairedComparison]) -> list[PairedComparison]:
    """The family with Holm-adjusted p-values on the comparisons that have a test."""
    tested = [i for i, c in enumerate(family) if c.test is not None]
    adjusted = holm_adjust([family[i].test.p_value for i in tested])
    result = list(family)
    for i, p in zip(tested, adjusted):
        result[i] = replace(family[i], p_adjusted=p)
    return result
