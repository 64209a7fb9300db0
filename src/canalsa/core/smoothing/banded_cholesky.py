"""Symmetric positive definite banded systems: a profile (skyline) Cholesky solve.

Row i of the factor is zero left of row i's first non-zero ``f_i``, so only
``sum_i (i - f_i)^2 / 2`` multiply-adds are needed. Few rows reach far (the band's width comes
from a handful of distant pairs), so this is about 7 times fewer than the full band's
``n W^2 / 2``. In plain Python for the build (a few hundred unknowns on a narrow band: about a
millisecond, and no numba import, which costs a fresh process half a second), or as the numba
kernel of :mod:`.cholesky_kernel`; both do the same operations in the same order, so their results
are identical.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["PYTHON_OPERATIONS", "solve_banded_cholesky"]

#: Largest factorisation (multiply-adds, ``sum_i (i - f_i)(i - f_i + 1) / 2``) done in Python,
#: a few milliseconds; larger ones (canals whose distant disks press against each other) use the
#: numba kernel, imported then.
PYTHON_OPERATIONS = 30_000


def _profile_starts(rows: list, width: int) -> list:
    """First non-zero column ``f_i`` of every row (``i`` for a row that is zero left of the diagonal)."""
    starts = []
    for i, row in enumerate(rows):
        start = i
        for c, value in enumerate(row):
            if value != 0.0:
                start = max(i - width + c, 0)
                break
        starts.append(start)
    return starts


def _factor(rows: list, starts: list, width: int) -> list | None:
    """Rows of the Cholesky factor, row i holding columns ``starts[i]`` to i; None when the matrix
    is not positive definite. (Index loops: on rows of a few entries they beat slicing.)"""
    factor = []
    for i, row in enumerate(rows):
        fi, offset = starts[i], width - i
        row_i = []
        for k in range(fi, i + 1):
            total = row[offset + k]
            fk = starts[k]
            row_k = factor[k] if k < i else row_i
            for m in range(fi if fi > fk else fk, k):
                total -= row_i[m - fi] * row_k[m - fk]
            if k < i:
                row_i.append(total / row_k[k - fk])
            elif total > 0.0:
                row_i.append(math.sqrt(total))
            else:
                return None
        factor.append(row_i)
    return factor


def _substitute(factor: list, starts: list, rhs: list) -> list:
    """Solve ``L L^T x = rhs`` with the factor's rows: forward by rows, backward by columns."""
    x = list(rhs)
    for i, row_i in enumerate(factor):  # L y = rhs
        fi = starts[i]
        value = x[i]
        for a, b in zip(row_i, x[fi:i]):
            value -= a * b
        x[i] = value / row_i[-1]
    for i in range(len(factor) - 1, -1, -1):  # L^T x = y, one row of L at a time
        fi, row_i = starts[i], factor[i]
        x[i] /= row_i[-1]
        xi = x[i]
        for k in range(fi, i):
            x[k] -= row_i[k - fi] * xi
    return x


def solve_banded_cholesky(band: np.ndarray, rhs: np.ndarray, compiled: bool = False) -> tuple[np.ndarray, bool]:
    """Solve ``A x = rhs`` for a symmetric positive definite ``A`` in lower row band storage.

    Parameters
    ----------
    band : ndarray, shape (n, W + 1)
        ``band[i, W - i + k] = A[i, k]`` for ``i - W <= k <= i`` (diagonal last); entries left of
        the matrix are zero. Not modified.
    rhs : ndarray, shape (n,)
    compiled : bool
        Use the numba kernel (:func:`~canalsa.core.smoothing.cholesky_kernel.cholesky_kernel`),
        as is done anyway beyond :data:`PYTHON_OPERATIONS`; the result is the same.

    Returns
    -------
    x : ndarray, shape (n,)
        The solution, or ``rhs`` when ``A`` is not positive definite (or not finite).
    solved : bool
    """
    if not compiled:
        width = band.shape[1] - 1
        rows = np.asarray(band, dtype=float).tolist()
        starts = _profile_starts(rows, width)
        compiled = sum((i - f) * (i - f + 1) for i, f in enumerate(starts)) > 2 * PYTHON_OPERATIONS
    if compiled:
        from .cholesky_kernel import cholesky_kernel

        return cholesky_kernel(np.array(band, dtype=float), np.asarray(rhs, dtype=float))
    factor = _factor(rows, starts, width)
    if factor is None:
        return rhs, False
    return np.array(_substitute(factor, starts, np.asarray(rhs, dtype=float).tolist())), True
