"""GeoSACS's step filter and the smooth curves through the kept aligned samples.

:func:`step_filter_spline` and :func:`step_filter_rotations` keep every k-th aligned sample
(k = L // 10 by default) and fit a not-a-knot cubic spline, or a rotation spline for
quaternions, against a curve parameter u in [0, 1]: the normalised aligned index, or the chord
length of :func:`chord_length_parameters`. The splines are the package's own
(:mod:`.cubic_spline`, :mod:`.rotation_spline`): importing scipy's would cost ``canalsa build``
most of its second.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from ...errors import ConfigError, DemonstrationError
from ...typed_config import is_integer
from ..canal_config import CanalConfig
from ..demos import check_finite_rows
from ..geometry import make_quaternions_continuous
from .cubic_spline import PiecewiseCubic, not_a_knot_spline
from .rotation_spline import RotationSpline

__all__ = [
    "default_step",
    "step_filter_indices",
    "chord_length_parameters",
    "step_filter_spline",
    "RotationCurve",
    "step_filter_rotations",
]


def default_step(n_samples: int, fraction: float = CanalConfig.step_fraction) -> int:
    """Step of the step filter: ``max(1, floor(fraction * n_samples))``.

    The default fraction, :attr:`CanalConfig.step_fraction` (0.1, GeoSACS's), keeps about 11 knots.
    """
    return max(1, int(fraction * n_samples))


def step_filter_indices(n_samples: int, step: int | None = None) -> np.ndarray:
    """Indices of the samples the step filter keeps.

    Every ``step``-th sample from 0, and always the last one. When the last regular sample is
    closer than ``step / 2`` to the end, it is replaced by the last sample instead of adding a
    very short final interval, which would let noise decide the curve's end tangent.

    Parameters
    ----------
    n_samples : int
        Number L >= 2 of aligned samples.
    step : int, optional
        Keep every ``step``-th sample; default :func:`default_step`.

    Returns
    -------
    ndarray of int, shape (n_kept,)
        Strictly increasing, from 0 to ``n_samples - 1``.

    Raises
    ------
    DemonstrationError
        When ``n_samples < 2``.
    ConfigError
        When ``step`` is not an integer >= 1.
    """
    if n_samples < 2:
        raise DemonstrationError(
            f"{n_samples} aligned sample(s), a spline needs at least 2",
            fix="Give longer demonstrations",
        )
    if step is None:
        step = default_step(n_samples)
    if not is_integer(step) or step < 1:
        raise ConfigError(
            f"step filter step {step!r} is not an integer >= 1", "step", "Use e.g. 10, or None for L // 10"
        )
    kept = np.arange(0, n_samples, int(step))
    last = n_samples - 1
    if kept[-1] != last:
        if len(kept) > 1 and 2 * (last - kept[-1]) < step:
            kept[-1] = last
        else:
            kept = np.append(kept, last)
    return kept


def _knot_parameters(kept: np.ndarray, n_samples: int, parameters: np.ndarray | None) -> np.ndarray:
    """Curve parameter u of the kept samples: ``parameters[kept]``, or the normalised index."""
    if parameters is None:
        return kept / (n_samples - 1)
    parameters = np.asarray(parameters, dtype=float)
    u = parameters[kept] if parameters.shape == (n_samples,) else None
    if u is None or u[0] != 0.0 or u[-1] != 1.0 or (np.diff(u) <= 0.0).any():
        raise ConfigError(
            "spline parameters must be one value per aligned sample, from 0 to 1, increasing at the kept samples",
            "parameters",
            "Use chord_length_parameters() or leave them out",
        )
    return u


def chord_length_parameters(values: np.ndarray, step: int | None = None, uniform_share: float = 0.1) -> np.ndarray:
    """Curve parameters of aligned samples by the chord length between step-filtered samples.

    Fitting the spline against chord length instead of sample index keeps it from
    overshooting where the demonstrator slowed down (hesitations at the ends): with the index
    parameter, a slow start makes a not-a-knot cubic swing backwards by a few millimetres.

    Parameters
    ----------
    values : ndarray, shape (L, D)
        Aligned samples, e.g. the mean of the aligned demonstrations' positions, metres.
    step : int, optional
        Step of the step filter, as in :func:`step_filter_spline`.
    uniform_share : float
        Share of the normalised index mixed in, so that the parameter increases strictly even
        where the samples do not move.

    Returns
    -------
    ndarray, shape (L,)
        Non-decreasing parameters from 0 to 1, linear in the index between kept samples.
    """
    values = np.asarray(values, dtype=float).reshape(len(values), -1)
    kept = step_filter_indices(len(values), step)
    chords = np.concatenate(([0.0], np.cumsum(np.linalg.norm(np.diff(values[kept], axis=0), axis=1))))
    index_share = kept / kept[-1]
    u_kept = index_share if chords[-1] <= 0.0 else (1 - uniform_share) * chords / chords[-1] + uniform_share * index_share
    u = np.interp(np.arange(len(values)), kept, u_kept)
    u[0], u[-1] = 0.0, 1.0
    return u


def step_filter_spline(
    values: np.ndarray, step: int | None = None, parameters: np.ndarray | None = None
) -> PiecewiseCubic:
    """Step filter plus not-a-knot cubic spline through aligned samples.

    Parameters
    ----------
    values : ndarray, shape (L,) or (L, D)
        Aligned samples, e.g. the mean of the aligned demonstrations' positions (L, 3).
    step : int, optional
        Keep every ``step``-th sample (and the last); default ``max(1, L // 10)``, about 11
        knots, which is the intended smoothing.
    parameters : ndarray, shape (L,), optional
        Curve parameter of every aligned sample, from 0 to 1 (e.g.
        :func:`chord_length_parameters`); default the normalised index ``i / (L - 1)``.

    Returns
    -------
    PiecewiseCubic
        The not-a-knot spline (:func:`~.cubic_spline.not_a_knot_spline`, equal to scipy's
        ``CubicSpline``) through the kept samples. ``spline(u)`` has shape (M,) or (M, D) for u
        of shape (M,), u in [0, 1], 0 at the first sample and 1 at the last. It passes exactly
        through the kept samples.

    Raises
    ------
    DemonstrationError
        When there are fewer than 2 samples or a value is NaN or infinite.
    ConfigError
        When ``step`` is invalid.
    """
    values = np.asarray(values, dtype=float)
    if values.ndim not in (1, 2):
        raise DemonstrationError(
            f"values have shape {values.shape}, expected (L,) or (L, D)", fix="Give one row per aligned sample"
        )
    check_finite_rows(values.reshape(len(values), -1), "aligned values")
    kept = step_filter_indices(len(values), step)
    u = _knot_parameters(kept, len(values), parameters)
    return not_a_knot_spline(u, values[kept])



@dataclass(frozen=True, eq=False)
class RotationCurve:
    """Smooth orientation along the normalised aligned index u in [0, 1].

    Parameters
    ----------
    spline : RotationSpline
        Rotation spline (:class:`~.rotation_spline.RotationSpline`) through the step-filtered
        orientations, over u in [0, 1].
    """

    spline: RotationSpline

    def __call__(self, u: np.ndarray | float) -> np.ndarray:
        """Orientations at ``u``.

        Parameters
        ----------
        u : float or ndarray, shape (M,)
            Normalised aligned index, in [0, 1].

        Returns
        -------
        ndarray, shape (M, 4)
            Unit scalar-last quaternions, signs continuous along ``u`` as given.

        Raises
        ------
        ConfigError
            When a ``u`` is outside [0, 1] or not finite.
        """
        u = np.atleast_1d(np.asarray(u, dtype=float))
        if u.ndim != 1 or not ((u >= 0.0) & (u <= 1.0)).all():
            raise ConfigError(
                "orientation curve parameter u must be a 1-D array of values in [0, 1]", fix="Clip u to [0, 1]"
            )
        return make_quaternions_continuous(self.spline(u))


def step_filter_rotations(
    quaternions: np.ndarray, step: int | None = None, parameters: np.ndarray | None = None
) -> RotationCurve:
    """Step filter plus rotation spline through aligned orientations.

    The kept samples are the same as :func:`step_filter_spline` keeps for ``L`` samples, and a
    :class:`~.rotation_spline.RotationSpline` (C2-continuous angular rate, as scipy's) is fitted
    through them against u = i / (L - 1).

    Parameters
    ----------
    quaternions : ndarray, shape (L, 4)
        Aligned scalar-last quaternions ``(x, y, z, w)``; normalised here.
    step : int, optional
        Keep every ``step``-th sample (and the last); default ``max(1, L // 10)``.
    parameters : ndarray, shape (L,), optional
        Curve parameter of every aligned sample, as in :func:`step_filter_spline`.

    Returns
    -------
    RotationCurve
        Callable ``u -> (M, 4)`` unit quaternions, equal to the kept samples at their u (up to sign).

    Raises
    ------
    DemonstrationError
        When the array is not (L, 4) with L >= 2, holds NaN or inf, or a quaternion has zero norm.
    ConfigError
        When ``step`` is invalid.
    """
    quaternions = np.asarray(quaternions, dtype=float)
    if quaternions.ndim != 2 or quaternions.shape[1] != 4:
        raise DemonstrationError(
            f"quaternions have shape {quaternions.shape}, expected (L, 4)",
            fix="Give one scalar-last quaternion (x, y, z, w) per aligned sample",
        )
    check_finite_rows(quaternions, "aligned quaternions")
    norms = np.linalg.norm(quaternions, axis=1)
    if (norms < 1e-6).any():
        raise DemonstrationError(
            "quaternion has zero norm",
            f"aligned quaternions, sample {int(np.flatnonzero(norms < 1e-6)[0])}",
            "A quaternion must describe a rotation; check the column order (x, y, z, w)",
        )
    kept = step_filter_indices(len(quaternions), step)
    knots = quaternions[kept] / norms[kept, None]
    return RotationCurve(RotationSpline(_knot_parameters(kept, len(quaternions), parameters), knots))
