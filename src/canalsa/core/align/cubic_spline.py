"""Not-a-knot cubic splines without scipy: :class:`PiecewiseCubic` and :func:`not_a_knot_spline`.

``import scipy.interpolate`` costs ``canalsa build`` 0.7 to 1 s, more than everything else it
does; the step filter needs only a not-a-knot cubic spline through about 11 knots. This module
builds it with the arithmetic of :class:`scipy.interpolate.CubicSpline` (scipy 1.17), step by step:
the same tridiagonal system for the knot slopes, solved by Gaussian elimination with partial
pivoting in LAPACK ``dgtsv``'s order, the same Hermite coefficients, and the same evaluation of the
local polynomials as ``PPoly``. The splines are equal to scipy's to the last bit
(``tests/test_cubic_spline.py`` checks it with hypothesis), except through exactly three knots,
where both fit the parabola by a dense solve (equal to round-off).
"""

from __future__ import annotations

import numpy as np

from ...errors import DemonstrationError

__all__ = ["PiecewiseCubic", "not_a_knot_spline"]


class PiecewiseCubic:
    """A piecewise cubic polynomial ``u -> values``, like scipy's ``PPoly`` with ``k = 3``.

    On interval ``x[i] <= u < x[i + 1]`` it is
    ``c[3, i] + c[2, i] t + c[1, i] t^2 + c[0, i] t^3`` with ``t = u - x[i]``; the last interval is
    closed on the right, and outside ``[x[0], x[-1]]`` the first and last pieces extend.

    Parameters
    ----------
    x : ndarray, shape (n,)
        Strictly increasing breakpoints.
    c : ndarray, shape (4, n - 1, ...)
        Coefficients, highest power first.
    """

    def __init__(self, x: np.ndarray, c: np.ndarray):
        self.x = np.ascontiguousarray(x, dtype=float)
        self.c = np.ascontiguousarray(c, dtype=float)

    def __call__(self, u: np.ndarray | float) -> np.ndarray:
        """Values at ``u``: shape ``u.shape + c.shape[2:]``."""
        u = np.asarray(u, dtype=float)
        flat = u.ravel()
        interval = np.clip(np.searchsorted(self.x, flat, side="right") - 1, 0, len(self.x) - 2)
        t = (flat - self.x[interval]).reshape((-1,) + (1,) * (self.c.ndim - 2))
        c = self.c[:, interval]
        # PPoly's order: a running sum of c_k t^k with t^k built by repeated multiplication.
        power = t
        value = 0.0 + c[3]
        value = value + c[2] * power
        power = power * t
        value = value + c[1] * power
        power = power * t
        value = value + c[0] * power
        return value.reshape(u.shape + self.c.shape[2:])


def _tridiagonal_solve(lower: list, diagonal: list, upper: list, rhs: np.ndarray) -> np.ndarray:
    """Solve a tridiagonal system (n unknowns, ``rhs`` (n, k)) like LAPACK ``dgtsv``.

    Gaussian elimination with partial pivoting (rows i and i + 1 swap when the sub-diagonal entry
    is larger), then back substitution, in ``dgtsv``'s order of operations. ``lower``, ``diagonal``
    and ``upper`` (lists of floats, n - 1, n and n - 1 long) are overwritten.
    """
    n = len(diagonal)
    b = np.array(rhs, dtype=float, copy=True)
    second = [0.0] * max(n - 2, 0)  # the second super-diagonal that row swaps create
    for i in range(n - 1):
        if abs(diagonal[i]) >= abs(lower[i]):
            if diagonal[i] == 0.0:
                raise DemonstrationError("the spline's knots make a singular system", fix="Give distinct knots")
            factor = lower[i] / diagonal[i]
            diagonal[i + 1] = diagonal[i + 1] - factor * upper[i]
            b[i + 1] = b[i + 1] - factor * b[i]
            if i < n - 2:
                second[i] = 0.0
        else:
            factor = diagonal[i] / lower[i]
            diagonal[i] = lower[i]
            temp = diagonal[i + 1]
            diagonal[i + 1] = upper[i] - factor * temp
            if i < n - 2:
                second[i] = upper[i + 1]
                upper[i + 1] = -factor * second[i]
            upper[i] = temp
            swapped = b[i] - factor * b[i + 1]
            b[i] = b[i + 1]
            b[i + 1] = swapped
    if diagonal[n - 1] == 0.0:
        raise DemonstrationError("the spline's knots make a singular system", fix="Give distinct knots")
    b[n - 1] = b[n - 1] / diagonal[n - 1]
    if n > 1:
        b[n - 2] = (b[n - 2] - upper[n - 2] * b[n - 1]) / diagonal[n - 2]
    for i in range(n - 3, -1, -1):
        b[i] = (b[i] - upper[i] * b[i + 1] - second[i] * b[i + 2]) / diagonal[i]
    return b


def _knot_slopes(x: np.ndarray, dx: np.ndarray, y: np.ndarray) -> np.ndarray:
    """First derivatives (n, k) at the knots of the not-a-knot spline through ``y`` (n, k)."""
    n = len(x)
    dxr = dx[:, None]
    slope = np.diff(y, axis=0) / dxr
    if n == 2:  # a straight line
        return np.array([slope[0], slope[0]])
    if n == 3:  # both conditions are the same: the parabola through the three points
        matrix = np.array([[1.0, 1.0, 0.0], [dx[1], 2 * (dx[0] + dx[1]), dx[0]], [0.0, 1.0, 1.0]])
        rhs = np.array([2 * slope[0], 3 * (dxr[0] * slope[1] + dxr[1] * slope[0]), 2 * slope[1]])
        return np.linalg.solve(matrix, rhs)
    b = np.empty_like(y)
    b[1:-1] = 3 * (dxr[1:] * slope[:-1] + dxr[:-1] * slope[1:])
    start, end = x[2] - x[0], x[-1] - x[-3]
    b[0] = ((dxr[0] + 2 * start) * dxr[1] * slope[0] + dxr[0] ** 2 * slope[1]) / start
    b[-1] = (dxr[-1] ** 2 * slope[-2] + (2 * end + dxr[-1]) * dxr[-2] * slope[-1]) / end
    diagonal = [float(dx[1]), *(2 * (dx[:-1] + dx[1:])).tolist(), float(dx[-2])]
    upper = [float(start), *dx[:-1].tolist()]
    lower = [*dx[1:].tolist(), float(end)]
    return _tridiagonal_solve(lower, diagonal, upper, b)


def not_a_knot_spline(x: np.ndarray, y: np.ndarray) -> PiecewiseCubic:
    """The not-a-knot cubic spline through ``(x[i], y[i])``, as ``scipy.interpolate.CubicSpline``.

    Parameters
    ----------
    x : ndarray, shape (n,)
        Strictly increasing knots, n >= 2.
    y : ndarray, shape (n,) or (n, D)
        Values at the knots.

    Returns
    -------
    PiecewiseCubic
        ``spline(u)`` has shape ``u.shape + y.shape[1:]``; it passes through every knot, is C2,
        and has a continuous third derivative at the second and the next-to-last knot (a line
        through two knots, a parabola through three).
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    columns = y.reshape(len(y), -1)
    dx = np.diff(x)
    slopes = _knot_slopes(x, dx, columns)
    dxr = dx[:, None]
    slope = np.diff(columns, axis=0) / dxr
    t = (slopes[:-1] + slopes[1:] - 2 * slope) / dxr
    c = np.stack((t / dxr, (slope - slopes[:-1]) / dxr - t, slopes[:-1], columns[:-1]))
    return PiecewiseCubic(x, c.reshape((4, len(x) - 1) + y.shape[1:]))
