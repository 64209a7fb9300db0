"""The DTW recursion as a numba kernel, over a band of cells: for alignments too large for numpy.

The kernel visits, in row ``i`` of the N x M cost matrix, only the columns ``lo[i] <= j <= hi[i]``;
:func:`~canalsa.core.align.band.band_limits` gives those limits for a Sakoe-Chiba band (or every
cell), and :mod:`canalsa.core.align.coarse` gives them around a coarse path.
:func:`~canalsa.core.align.wavefront.dtw_cells` calls it beyond
:data:`~canalsa.core.align.wavefront.WAVEFRONT_CELLS` cells, and the numpy recursion of
:mod:`~canalsa.core.align.wavefront`, which gives the same result, below: importing numba costs a
fresh process about half a second.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["dtw_kernel"]

# Step codes of the DTW kernel: which neighbour a cell's cheapest path came from.
_DIAGONAL = 0  # (i - 1, j - 1)
_UP = 1  # (i - 1, j)
_LEFT = 2  # (i, j - 1)


@numba.njit(cache=True)
def dtw_kernel(a, b, lo, hi, squared):
    """Accumulated-cost recursion and backtracking; row ``i`` is computed for ``lo[i] <= j <= hi[i]``.

    Two rows of accumulated cost are kept, shifted by one: entry ``j + 1`` holds column ``j``,
    entry ``lo[i]`` (the column left of the band) is infinite, and so is every entry beyond
    the previous row's band because the band's limits never decrease. The step chosen at
    every cell of the band is stored as one byte: memory is about N * M bytes, less with a band.

    Parameters
    ----------
    a : ndarray, shape (N, D)
        First sequence, C-contiguous floats (checked by :func:`~canalsa.core.align.dtw.dtw`).
    b : ndarray, shape (M, D)
        Second sequence.
    lo, hi : ndarray of int64, shape (N,)
        First and last column visited in each row, non-decreasing, ``lo[0] = 0``,
        ``hi[N - 1] = M - 1``, neighbouring rows overlapping
        (:func:`~canalsa.core.align.band.band_limits`).
    squared : bool
        Squared Euclidean local cost instead of Euclidean.

    Returns
    -------
    cost : float
        Accumulated cost at ``(N - 1, M - 1)``; infinite when it overflowed.
    path : ndarray of int64, shape (L, 2)
        The warping path from ``(0, 0)`` to ``(N - 1, M - 1)``; empty when the cost overflowed.
    """
    n = a.shape[0]
    m = b.shape[0]
    dims = a.shape[1]
    starts = np.empty(n + 1, np.int64)
    starts[0] = 0
    for i in range(n):
        starts[i + 1] = starts[i] + hi[i] - lo[i] + 1
    steps = np.empty(starts[n], np.uint8)
    previous = np.full(m + 1, np.inf)
    current = np.full(m + 1, np.inf)
    previous[0] = 0.0  # the virtual cell (-1, -1) from which (0, 0) is reached diagonally
    for i in range(n):
        current[lo[i]] = np.inf
        offset = starts[i] - lo[i]
        for j in range(lo[i], hi[i] + 1):
            local = 0.0
            for k in range(dims):
                difference = a[i, k] - b[j, k]
                local += difference * difference
            if not squared:
                local = np.sqrt(local)
            # Ties prefer the diagonal, then (i - 1, j), then (i, j - 1), like dtaidistance.
            best = previous[j]
            step = _DIAGONAL
            if previous[j + 1] < best:
                best = previous[j + 1]
                step = _UP
            if current[j] < best:
                best = current[j]
                step = _LEFT
            current[j + 1] = local + best
            steps[offset + j] = step
        previous, current = current, previous
        current[0] = np.inf
    cost = previous[m]
    if not np.isfinite(cost):  # overflow: no path to follow, the caller reports it
        return cost, np.empty((0, 2), np.int64)

    path = np.empty((n + m - 1, 2), np.int64)
    i = n - 1
    j = m - 1
    length = 0
    while True:
        path[length, 0] = i
        path[length, 1] = j
        length += 1
        if i == 0 and j == 0:
            break
        step = steps[starts[i] + j - lo[i]]
        if step != _LEFT:
            i -= 1
        if step != _UP:
            j -= 1
    return cost, path[:length][::-1].copy()
