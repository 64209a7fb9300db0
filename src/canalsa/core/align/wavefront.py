"""The DTW recursion in numpy, one anti-diagonal at a time, and the choice between it and numba.

The cells of one anti-diagonal ``i + j = d`` of the accumulated-cost matrix depend only on the
two anti-diagonals before it, so numpy computes a whole anti-diagonal per step. It does the same
additions and minima as the numba kernel (:func:`~canalsa.core.align.kernel.dtw_kernel`) in the
same order, so cost and path are identical to the last bit (``tests/test_align.py`` checks it).
It needs no compilation, and ``import numba`` plus loading its cached kernels costs a fresh
``canalsa build`` about half a second, more than the alignment itself: :func:`dtw_cells` uses
this for up to :data:`WAVEFRONT_CELLS` cells (the bundled demonstrations have 0.5 to 0.9 million)
and the numba kernel, which is faster per cell and needs 1 byte per cell instead of about 40,
beyond.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.lib.stride_tricks import as_strided

from .. import compiled as _compiled

__all__ = ["WAVEFRONT_CELLS", "dtw_cells", "dtw_wavefront"]

#: Largest N x M for which :func:`dtw_cells` uses the numpy recursion: its work arrays take about
#: 40 bytes per cell (60 MB here; the numba kernel's, 1 byte).
WAVEFRONT_CELLS = 1_500_000


def dtw_cells(a: np.ndarray, b: np.ndarray, lo: np.ndarray, hi: np.ndarray, squared: bool) -> tuple[float, np.ndarray]:
    """The DTW of ``a`` (N, D) and ``b`` (M, D) over the cells ``lo[i] <= j <= hi[i]`` of each row.

    :func:`dtw_wavefront` for up to :data:`WAVEFRONT_CELLS` cells, the numba kernel beyond, or
    where numba is imported already (both give the same result; arguments and result as
    :func:`~canalsa.core.align.kernel.dtw_kernel`).
    """
    if len(a) * len(b) <= WAVEFRONT_CELLS and not _compiled.numba_imported():
        return dtw_wavefront(a, b, lo, hi, squared)
    from .kernel import dtw_kernel  # numba: imported only for the large alignments that need it

    return dtw_kernel(a, b, lo, hi, squared)


def _skewed_local_costs(a: np.ndarray, b: np.ndarray, lo: np.ndarray, hi: np.ndarray, squared: bool) -> np.ndarray:
    """Local costs by anti-diagonal, a (N, N + M) view: entry ``[i, d]`` is the cost of cell
    ``(i, d - i)``; infinite outside the matrix and outside the rows' limits ``lo``, ``hi`` (N,)."""
    n, m = len(a), len(b)
    # Row i of the buffer seen with stride N + M + 1 is row i of the cost matrix; seen with stride
    # N + M, it is that row shifted right by i, which puts cell (i, d - i) in column d.
    buffer = np.full(n * (n + m), math.inf)
    itemsize = buffer.itemsize
    local = as_strided(buffer, (n, m), ((n + m + 1) * itemsize, itemsize), writeable=True)
    with np.errstate(over="ignore"):  # an overflow gives inf, as in the kernel: the caller reports it
        np.subtract(a[:, None, 0], b[None, :, 0], out=local)
        np.square(local, out=local)
        if a.shape[1] > 1:
            term = np.empty((n, m))
            for k in range(1, a.shape[1]):
                np.subtract(a[:, None, k], b[None, :, k], out=term)
                np.square(term, out=term)
                local += term
    if not squared:
        np.sqrt(local, out=local)
    if lo.any() or (hi < m - 1).any():
        columns = np.arange(m)
        local[(columns < lo[:, None]) | (columns > hi[:, None])] = math.inf
    return buffer.reshape(n, n + m)


def dtw_wavefront(a: np.ndarray, b: np.ndarray, lo: np.ndarray, hi: np.ndarray, squared: bool) -> tuple[float, np.ndarray]:
    """Accumulated-cost recursion and backtracking of DTW, an anti-diagonal per numpy step.

    Arguments and result as :func:`~canalsa.core.align.kernel.dtw_kernel`, and equal to it: the
    cost at ``(N - 1, M - 1)`` (infinite when it overflowed) and the warping path (L, 2) from
    ``(0, 0)`` (empty after an overflow). Ties prefer the diagonal, then ``(i - 1, j)``, then
    ``(i, j - 1)``.
    """
    n, m = len(a), len(b)
    local = _skewed_local_costs(a, b, lo, hi, squared)
    # total[d + 2, i + 1] is the accumulated cost of cell (i, d - i); the virtual cell (-1, -1),
    # from which (0, 0) is reached diagonally, costs 0, every other cell outside the matrix inf.
    total = np.full((n + m + 1, n + 1), math.inf)
    total[0, 0] = 0.0
    for d in range(n + m - 1):
        first, last = max(0, d - m + 1), min(d, n - 1)
        best = np.minimum(total[d, first : last + 1], total[d + 1, first : last + 1])  # diagonal, up
        np.minimum(best, total[d + 1, first + 1 : last + 2], out=best)  # left
        np.add(local[first : last + 1, d], best, out=total[d + 2, first + 1 : last + 2])
    cost = float(total[n + m, n])
    if not math.isfinite(cost):
        return cost, np.empty((0, 2), np.int64)
    return cost, _backtrack(total, n, m)


def _backtrack(total: np.ndarray, n: int, m: int) -> np.ndarray:
    """The warping path (L, 2) to ``(N - 1, M - 1)``, choosing each step as the recursion did."""
    path = []
    i, j = n - 1, m - 1
    while True:
        path.append((i, j))
        if i == 0 and j == 0:
            break
        d = i + j + 2
        diagonal, up, left = total.item(d - 2, i), total.item(d - 1, i), total.item(d - 1, i + 1)
        best, step_i, step_j = diagonal, 1, 1
        if up < best:
            best, step_i, step_j = up, 1, 0
        if left < best:
            step_i, step_j = 0, 1
        i, j = i - step_i, j - step_j
    return np.array(path[::-1], dtype=np.int64)
