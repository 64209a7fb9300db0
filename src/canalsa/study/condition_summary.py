"""Descriptive statistics of one condition, with outliers flagged by Tukey's fences.

Outliers are the values outside ``[Q1 - 1.5 IQR, Q3 + 1.5 IQR]`` (quartiles by linear
interpolation); they are reported, not removed.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError

__all__ = ["TUKEY_K", "TukeyFences", "tukey_fences", "ConditionSummary"]

#: Multiple of the interquartile range of Tukey's fences.
TUKEY_K = 1.5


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
