"""Paired comparison of study conditions, chosen as the paper did, with scipy.stats.

For each task and measure, the participants who have a value in both conditions are paired and
compared by :func:`~canalsa.study.paired_tests.paired_test` (:mod:`.paired_tests`): Shapiro-Wilk
on the differences ``d = b - a``, then a paired t-test (Cohen's d_z) or Wilcoxon signed-rank
(matched-pairs rank-biserial correlation). The choice can be forced per measure (``tests``:
``"t"`` or ``"wilcoxon"``; ``"auto"``, the default, lets Shapiro-Wilk decide), as the paper did:
a paired t-test for the USE questionnaire and Wilcoxon for NASA-TLX.

Each condition is summarised with its outliers by Tukey's fences
(:class:`~canalsa.study.condition_summary.ConditionSummary`); they are reported, not removed.
With more than two conditions every pair is compared; Holm's correction may be applied within
each task x measure. ``docs/study.md`` explains the choices. The names of :mod:`.paired_tests`
and :mod:`.condition_summary` are importable from here too.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np

from ..errors import ConfigError
from .condition_summary import TUKEY_K, ConditionSummary, TukeyFences, tukey_fences
from .paired_tests import (
    MIN_PAIRS,
    NORMALITY_ALPHA,
    T_TEST,
    TEST_CHOICES,
    WILCOXON,
    PairedTest,
    check_test,
    holm_adjust,
    paired_test,
    rank_biserial,
)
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
        return {m: check_test(tests, where) for m in measures}
    unknown = [m for m in tests if m not in measures]
    if unknown:
        raise ConfigError(f"test given for {unknown}, not compared", where, f"Measures compared: {list(measures)}")
    return {m: check_test(tests.get(m, "auto"), f"{where}: test of {m}") for m in measures}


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
