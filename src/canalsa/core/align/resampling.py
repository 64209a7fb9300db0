"""Parameters of a curve equally spaced in arc length: where the canal's disks are placed."""

from __future__ import annotations

from typing import Callable

import numpy as np

from ...errors import ConfigError, DemonstrationError
from ...typed_config import is_real
from ..demos import check_finite_rows
from ..geometry import arc_length

__all__ = ["MAX_RESAMPLED_POINTS", "resample_by_arc_length"]

#: Most points :func:`resample_by_arc_length` gives (a canal of 20 m at 1 mm): more means the
#: curve is not in metres or the spacing is far too fine, and would only exhaust memory.
MAX_RESAMPLED_POINTS = 20_000

#: Arc length is measured on at least this many curve samples ...
_ARC_MIN_SAMPLES = 2049
#: ... and on at least this many samples per output interval.
_ARC_OVERSAMPLE = 20


def _sampled_arc_length(curve: Callable[[np.ndarray], np.ndarray], u: np.ndarray) -> np.ndarray:
    points = np.asarray(curve(u), dtype=float)
    if points.ndim != 2 or len(points) != len(u):
        raise DemonstrationError(
            f"the curve returned shape {points.shape} for {len(u)} parameters, expected ({len(u)}, D)",
            fix="Give a curve u -> points of shape (M, 3), e.g. a spline of the step filter",
        )
    check_finite_rows(points, "curve")
    return arc_length(points)


def resample_by_arc_length(
    curve: Callable[[np.ndarray], np.ndarray], spacing: float
) -> tuple[np.ndarray, np.ndarray]:
    """Parameters of a curve equally spaced in arc length.

    The number of points is ``n = max(2, round(length / spacing) + 1)`` and they are exactly
    ``length / (n - 1)`` apart along the curve, from u = 0 to u = 1. The arc length is
    measured as the cumulative chord on a dense sampling; a first uniform-in-u sampling is
    inverted to get a second one nearly uniform in arc length (at least 20 samples per output
    interval), which is measured again and inverted by linear interpolation. This stays
    accurate when the parameter speed of the curve varies strongly.

    Parameters
    ----------
    curve : callable
        ``curve(u)`` for u of shape (M,) in [0, 1] returns points of shape (M, D), metres;
        e.g. the mean of the step filter's splines (:func:`~canalsa.core.align.step_filter_spline`).
    spacing : float
        Wanted distance between consecutive points along the curve, metres, > 0.

    Returns
    -------
    u_values : ndarray, shape (n,)
        Non-decreasing curve parameters, ``u_values[0] = 0`` and ``u_values[-1] = 1``.
    s_values : ndarray, shape (n,)
        Arc length at each parameter, metres: ``linspace(0, length, n)``.

    Raises
    ------
    ConfigError
        When ``spacing`` is not a finite number > 0.
    DemonstrationError
        When the curve returns a wrong shape, NaN or inf, has zero length, or would need more
        than :data:`MAX_RESAMPLED_POINTS` points (checked before they are allocated).
    """
    if not is_real(spacing) or not np.isfinite(spacing) or spacing <= 0:
        raise ConfigError(
            f"disk spacing {spacing!r} is not a number > 0", "spacing", "Give the spacing in metres, e.g. 0.005"
        )
    u_uniform = np.linspace(0.0, 1.0, _ARC_MIN_SAMPLES)
    s_uniform = _sampled_arc_length(curve, u_uniform)
    if s_uniform[-1] <= 0.0:
        raise DemonstrationError(
            "the curve has zero length",
            fix="The demonstrations do not move; record them again",
        )
    n_points = max(2, round(s_uniform[-1] / spacing) + 1)
    if n_points > MAX_RESAMPLED_POINTS:
        raise DemonstrationError(
            f"the curve is {s_uniform[-1]:.4g} m long: {n_points} points {spacing:g} m apart, more than "
            f"{MAX_RESAMPLED_POINTS}",
            fix=f"Use a spacing of at least {s_uniform[-1] / (MAX_RESAMPLED_POINTS - 1):.2g} m, or check the units",
        )
    n_dense = max(_ARC_MIN_SAMPLES, _ARC_OVERSAMPLE * (n_points - 1) + 1)
    u_dense = np.interp(np.linspace(0.0, s_uniform[-1], n_dense), s_uniform, u_uniform)
    u_dense[0], u_dense[-1] = 0.0, 1.0
    s_dense = _sampled_arc_length(curve, u_dense)
    length = s_dense[-1]
    n_points = max(2, round(length / spacing) + 1)
    s_values = np.linspace(0.0, length, n_points)
    u_values = np.interp(s_values, s_dense, u_dense)
    u_values[0], u_values[-1] = 0.0, 1.0
    return u_values, s_values
