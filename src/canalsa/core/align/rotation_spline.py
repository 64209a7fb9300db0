"""A rotation spline with a C2 angular rate, without scipy: :class:`RotationSpline`.

The mathematics of :class:`scipy.spatial.transform.RotationSpline` (scipy 1.17; after F. C. Park
and B. Ravani, "Smooth invariant interpolation of rotations", ACM TOG 16(3), 1997): between two
key orientations ``R_i`` and ``R_{i+1}`` the rotation is ``R_i exp(p(t))`` with ``p`` a cubic in
rotation-vector space, ``p(t_i) = 0`` and ``p(t_{i+1}) = log(R_i^-1 R_{i+1})``; the angular rates
at the knots make the angular acceleration continuous (a block-tridiagonal system with a
nonlinear term, solved by fixed-point iteration), and the angular acceleration is zero at both
ends.

It does scipy's arithmetic step by step with the same numpy calls, except the linear solve of the
3(n - 2) knot rates: a dense LU solve (``numpy.linalg.solve``) here, scipy's banded one
(``solve_banded``) there. The results agree to round-off, not to the last bit: within 1e-14 on
random tracks, and ``tests/test_splines.py`` checks 1e-12 against scipy with hypothesis.
"""

from __future__ import annotations

import numpy as np

from ..rotations import (
    compose_quaternions,
    invert_quaternions,
    normalise_quaternions,
    quaternions_from_rotvecs,
    rotvecs_from_quaternions,
)
from .cubic_spline import PiecewiseCubic

__all__ = ["RotationSpline"]

# The fixed-point iteration for the knot rates: at most this many rounds, until the rates
# change by less than this (relative to 1 + |rate|).
_MAX_ROUNDS = 10
_TOLERANCE = 1e-9
# Below this rotation angle, radians, the coefficients use their Taylor series.
_SERIES_ANGLE = 1e-4


def _skew(vectors: np.ndarray) -> np.ndarray:
    """Cross-product matrices (N, 3, 3) of vectors (N, 3)."""
    result = np.zeros((len(vectors), 3, 3))
    result[:, 0, 1] = -vectors[:, 2]
    result[:, 0, 2] = vectors[:, 1]
    result[:, 1, 0] = vectors[:, 2]
    result[:, 1, 2] = -vectors[:, 0]
    result[:, 2, 0] = -vectors[:, 1]
    result[:, 2, 1] = vectors[:, 0]
    return result


def _stack_times_vectors(matrices: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    return np.einsum("ijk,ik->ij", matrices, vectors)


def _rate_to_rotvec_rate(rotvecs: np.ndarray) -> np.ndarray:
    """Matrices (N, 3, 3) taking an angular rate to the rate of change of the rotation vector."""
    norm = np.linalg.norm(rotvecs, axis=1)
    k = np.empty_like(norm)
    large = norm > _SERIES_ANGLE
    nm = norm[large]
    k[large] = (1 - 0.5 * nm / np.tan(0.5 * nm)) / nm**2
    nm = norm[~large]
    k[~large] = 1 / 12 + 1 / 720 * nm**2
    skew = _skew(rotvecs)
    result = np.empty((len(rotvecs), 3, 3))
    result[:] = np.identity(3)
    result[:] += 0.5 * skew
    result[:] += k[:, None, None] * np.matmul(skew, skew)
    return result


def _rotvec_rate_to_rate(rotvecs: np.ndarray) -> np.ndarray:
    """Matrices (N, 3, 3) taking the rate of change of the rotation vector to the angular rate."""
    norm = np.linalg.norm(rotvecs, axis=1)
    k1 = np.empty_like(norm)
    k2 = np.empty_like(norm)
    large = norm > _SERIES_ANGLE
    nm = norm[large]
    k1[large] = (1 - np.cos(nm)) / nm**2
    k2[large] = (nm - np.sin(nm)) / nm**3
    nm = norm[~large]
    k1[~large] = 0.5 - nm**2 / 24
    k2[~large] = 1 / 6 - nm**2 / 120
    skew = _skew(rotvecs)
    result = np.empty((len(rotvecs), 3, 3))
    result[:] = np.identity(3)
    result[:] -= k1[:, None, None] * skew
    result[:] += k2[:, None, None] * np.matmul(skew, skew)
    return result


def _acceleration_nonlinear_term(rotvecs: np.ndarray, rotvecs_dot: np.ndarray) -> np.ndarray:
    """The part (N, 3) of the angular acceleration quadratic in the rotation vector's rate."""
    norm = np.linalg.norm(rotvecs, axis=1)
    dp = np.sum(rotvecs * rotvecs_dot, axis=1)
    cp = np.cross(rotvecs, rotvecs_dot)
    ccp = np.cross(rotvecs, cp)
    dccp = np.cross(rotvecs_dot, cp)
    k1 = np.empty_like(norm)
    k2 = np.empty_like(norm)
    k3 = np.empty_like(norm)
    large = norm > _SERIES_ANGLE
    nm = norm[large]
    k1[large] = (-nm * np.sin(nm) - 2 * (np.cos(nm) - 1)) / nm**4
    k2[large] = (-2 * nm + 3 * np.sin(nm) - nm * np.cos(nm)) / nm**5
    k3[large] = (nm - np.sin(nm)) / nm**3
    nm = norm[~large]
    k1[~large] = 1 / 12 - nm**2 / 180
    k2[~large] = -1 / 60 + nm**2 / 12604
    k3[~large] = 1 / 6 - nm**2 / 120
    dp = dp[:, None]
    return dp * (k1[:, None] * cp + k2[:, None] * ccp) + k3[:, None] * dccp


def _block_tridiagonal(lower: np.ndarray, upper: np.ndarray, diagonal: np.ndarray) -> np.ndarray:
    """The dense (3m, 3m) matrix with 3 x 3 blocks ``lower`` (m - 1) below the diagonal, ``upper``
    (m - 1) above it, and ``diagonal`` (m,) times the identity on it."""
    m = len(diagonal)
    matrix = np.zeros((3 * m, 3 * m))
    for block in range(m - 1):
        rows = slice(3 * block + 3, 3 * block + 6)
        columns = slice(3 * block, 3 * block + 3)
        matrix[rows, columns] = lower[block]
        matrix[columns, rows] = upper[block]
    matrix[np.arange(3 * m), np.arange(3 * m)] = np.repeat(diagonal, 3)
    return matrix


def _knot_rates(dt: np.ndarray, angular_rates: np.ndarray, rotvecs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Angular rates (n, 3) at the knots and the rotation vectors' rates (n - 1, 3) at each
    interval's start, from the first guess ``angular_rates`` (n - 1, 3) (changed in place)."""
    first = angular_rates[0].copy()
    to_rotvec_rate = _rate_to_rotvec_rate(rotvecs)
    to_rate = _rotvec_rate_to_rate(rotvecs)
    matrix = _block_tridiagonal(
        2 * to_rate[1:-1] / dt[1:-1, None, None],
        2 * to_rotvec_rate[1:-1] / dt[1:-1, None, None],
        4 * (1 / dt[:-1] + 1 / dt[1:]),
    )
    b0 = 6 * (rotvecs[:-1] * dt[:-1, None] ** -2 + rotvecs[1:] * dt[1:, None] ** -2)
    b0[0] -= 2 / dt[0] * to_rate[0].dot(first)
    b0[-1] -= 2 / dt[-1] * to_rotvec_rate[-1].dot(angular_rates[-1])
    for _ in range(_MAX_ROUNDS):
        rotvecs_dot = _stack_times_vectors(to_rotvec_rate, angular_rates)
        b = b0 - _acceleration_nonlinear_term(rotvecs[:-1], rotvecs_dot[:-1])
        new = np.linalg.solve(matrix, b.ravel()).reshape((-1, 3))
        delta = np.abs(new - angular_rates[:-1])
        angular_rates[:-1] = new
        if np.all(delta < _TOLERANCE * (1 + np.abs(new))):
            break
    rotvecs_dot = _stack_times_vectors(to_rotvec_rate, angular_rates)
    return np.vstack((first, angular_rates[:-1])), rotvecs_dot


class RotationSpline:
    """Interpolate unit quaternions with a continuous angular rate and acceleration.

    Parameters
    ----------
    times : ndarray, shape (n,)
        Strictly increasing knot times, n >= 2.
    quaternions : ndarray, shape (n, 4)
        Unit scalar-last quaternions at the knots.
    """

    def __init__(self, times: np.ndarray, quaternions: np.ndarray):
        self.times = np.asarray(times, dtype=float)
        self.quaternions = normalise_quaternions(quaternions)
        dt = np.diff(self.times)
        steps = normalise_quaternions(compose_quaternions(invert_quaternions(self.quaternions[:-1]), self.quaternions[1:]))
        rotvecs = rotvecs_from_quaternions(steps)
        angular_rates = rotvecs / dt[:, None]
        if len(self.times) == 2:
            rotvecs_dot = angular_rates
        else:
            angular_rates, rotvecs_dot = _knot_rates(dt, angular_rates, rotvecs)
        dt = dt[:, None]
        coefficients = np.empty((4, len(self.times) - 1, 3))
        coefficients[0] = (-2 * rotvecs + dt * angular_rates + dt * rotvecs_dot) / dt**3
        coefficients[1] = (3 * rotvecs - 2 * dt * angular_rates - dt * rotvecs_dot) / dt**2
        coefficients[2] = angular_rates
        coefficients[3] = 0
        self._rotvecs = PiecewiseCubic(self.times, coefficients)

    def __call__(self, times: np.ndarray) -> np.ndarray:
        """Unit quaternions (M, 4) at ``times`` (M,) (the end pieces extend outside the knots)."""
        times = np.atleast_1d(np.asarray(times, dtype=float))
        rotvecs = self._rotvecs(times)
        index = np.clip(np.searchsorted(self.times, times, side="right") - 1, 0, len(self.times) - 2)
        return normalise_quaternions(compose_quaternions(self.quaternions[index], quaternions_from_rotvecs(rotvecs)))
