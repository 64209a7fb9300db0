"""Levenberg-Marquardt for nonlinear least squares with banded normal equations.

Generic: it sees unknowns, residuals and the Gauss-Newton normal equations in row band storage,
not canals. :mod:`canalsa.core.smoothing.tangent_problem` uses it to turn crossing disks apart.
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np

from .banded_cholesky import solve_banded_cholesky

__all__ = ["levenberg_marquardt"]


# An optimisation round stops when its last _STALL_STEPS accepted steps together lowered the
# cost by less than this fraction.
_RELATIVE_TOLERANCE = 1e-3

_STALL_STEPS = 5


def levenberg_marquardt(
    evaluate: Callable[[np.ndarray], tuple[np.ndarray, Any]],
    linearise: Callable[[np.ndarray, Any], tuple[np.ndarray, np.ndarray]],
    x0: np.ndarray,
    max_evaluations: int,
    solve: Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, bool]] = solve_banded_cholesky,
) -> tuple[np.ndarray, Any, int]:
    """Minimise ``|r(x)|^2`` from ``x0``.

    Levenberg-Marquardt with Nielsen's damping update and a banded Cholesky solve
    (:func:`~canalsa.core.smoothing.banded_cholesky.solve_banded_cholesky`) of the normal equations, for problems whose ``J^T J`` is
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
    solve : callable
        ``solve(band, rhs) -> (x, solved)`` for a damped normal matrix in the same storage;
        default :func:`~canalsa.core.smoothing.banded_cholesky.solve_banded_cholesky`.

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
        step, solved = solve(damped, -gradient)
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
