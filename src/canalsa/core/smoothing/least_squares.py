"""Levenberg-Marquardt for nonlinear least squares with banded normal equations.

Generic: it sees unknowns, residuals and the Gauss-Newton normal equations in row band storage,
not canals. :mod:`canalsa.core.smoothing.tangent_problem` uses it to turn crossing disks apart.
"""

from __future__ import annotations

import math
from typing import Any, Callable

import numba
import numpy as np


__all__ = ["solve_banded_cholesky", "levenberg_marquardt"]


# An optimisation round stops when its last _STALL_STEPS accepted steps together lowered the
# cost by less than this fraction.
_RELATIVE_TOLERANCE = 1e-3

_STALL_STEPS = 5


@numba.njit(cache=True)
def solve_banded_cholesky(band, rhs):
    """Solve ``A x = rhs`` for symmetric positive definite ``A`` in row band storage
    (``band[i, W - i + k] = A[i, k]`` for ``i - W <= k <= i``, (n, W + 1)); ``band`` is
    overwritten by the Cholesky factor.

    Returns ``(x, True)``, or ``(rhs, False)`` when ``A`` is not positive definite (or not
    finite). A profile (skyline) factorisation: row i of the factor is zero left of row i's first
    non-zero ``f_i``, so only ``sum_i (i - f_i)^2 / 2`` multiply-adds are needed over contiguous
    rows. Few rows reach far (the band's width comes from a handful of distant pairs), so this
    is about 7 times fewer than the full band's ``n W^2 / 2``; single-threaded, it is also
    faster for a few hundred unknowns than a threaded LAPACK call, whose threads compete for a
    busy machine's cores.
    """
    n, width = band.shape[0], band.shape[1] - 1
    first = np.empty(n, np.int64)
    for i in range(n):
        first[i] = i
        for c in range(width + 1):
            if band[i, c] != 0.0:
                first[i] = max(i - width + c, 0)
                break
    for i in range(n):
        row_i, offset_i = band[i], width - i
        for k in range(first[i], i + 1):
            row_k, offset_k = band[k], width - k
            total = row_i[offset_i + k]
            for m in range(max(first[i], first[k]), k):
                total -= row_i[offset_i + m] * row_k[offset_k + m]
            if k < i:
                row_i[offset_i + k] = total / row_k[width]
            elif total > 0.0:
                row_i[width] = math.sqrt(total)
            else:
                return rhs, False
    x = rhs.copy()
    for i in range(n):  # L y = rhs
        for k in range(first[i], i):
            x[i] -= band[i, width - i + k] * x[k]
        x[i] /= band[i, width]
    for i in range(n - 1, -1, -1):  # L^T x = y, one row of L at a time
        x[i] /= band[i, width]
        for k in range(first[i], i):
            x[k] -= band[i, width - i + k] * x[i]
    return x, True


def levenberg_marquardt(
    evaluate: Callable[[np.ndarray], tuple[np.ndarray, Any]],
    linearise: Callable[[np.ndarray, Any], tuple[np.ndarray, np.ndarray]],
    x0: np.ndarray,
    max_evaluations: int,
) -> tuple[np.ndarray, Any, int]:
    """Minimise ``|r(x)|^2`` from ``x0``.

    Levenberg-Marquardt with Nielsen's damping update and a banded Cholesky solve
    (:func:`solve_banded_cholesky`) of the normal equations, for problems whose ``J^T J`` is
    banded: one factorisation per step is then cheap, and unlike an iterative solver it is
    unaffected by stiff residuals. It stops at a vanishing gradient, when no step can lower the
    cost, when the last few accepted steps together gained less than 0.1 %, or after
    ``max_evaluations`` evaluations.

    Parameters
    ----------
    evaluate : callable
        ``evaluate(x) -> (r, state)``: the residuals (R,) at the unknowns ``x`` (n,), and what
        ``linearise`` needs of that evaluation.
    linearise : callable
        ``linearise(r, state) -> (band, g)``: the Gauss-Newton normal matrix ``J^T J`` in lower
        row band storage ((n, W + 1), ``band[i, W - i + k] = (J^T J)[i, k]``, diagonal last)
        and the gradient ``J^T r`` (n,).
    x0 : ndarray, shape (n,)
        Start.
    max_evaluations : int
        Largest number of calls of ``evaluate``.

    Returns
    -------
    x : ndarray, shape (n,)
        The last accepted unknowns.
    state
        ``evaluate``'s state at ``x``.
    evaluations : int
        Calls of ``evaluate``.
    """
    x = np.asarray(x0, dtype=float)
    residuals, state = evaluate(x)
    cost = float(residuals @ residuals)
    normal, gradient = linearise(residuals, state)
    evaluations, damping, growth = 1, None, 2.0
    history = [cost]
    while evaluations < max_evaluations:
        if np.abs(gradient).max() <= 1e-12 * max(cost, 1.0):
            break
        if damping is None:
            damping = 1e-3 * normal[:, -1].max()
        damped = normal.copy()
        damped[:, -1] += damping
        step, solved = solve_banded_cholesky(damped, -gradient)
        if not solved:  # an overflowing damping: no step can be taken
            break
        trial_residuals, trial_state = evaluate(x + step)
        trial_cost = float(trial_residuals @ trial_residuals)
        evaluations += 1
        predicted = float(step @ (damping * step - gradient))
        if not predicted > 1e-12 * cost:  # also catches NaN from an overflowing damping
            break  # no step can lower the cost any more: a minimum, to round-off
        gain = (cost - trial_cost) / predicted
        if gain <= 0.0:
            damping *= growth
            growth *= 2.0
            continue
        x, state, residuals, cost = x + step, trial_state, trial_residuals, trial_cost
        history.append(cost)
        window = history[-1 - _STALL_STEPS :]
        if len(window) > _STALL_STEPS and window[-1] >= (1.0 - _RELATIVE_TOLERANCE) * window[0]:
            break  # the last few steps together gained too little: a minimum, closely enough
        damping *= max(1.0 / 3.0, 1.0 - (2.0 * gain - 1.0) ** 3)
        growth = 2.0
        normal, gradient = linearise(residuals, state)
    return x, state, evaluations
