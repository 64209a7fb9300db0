"""The banded Cholesky solve as a numba kernel (the same results as :mod:`.banded_cholesky`'s)."""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["cholesky_kernel"]


@numba.njit(cache=True)
def cholesky_kernel(band, rhs):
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
