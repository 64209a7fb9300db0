"""The tangent problem's residuals and normal equations as numba kernels.

The same computation as :mod:`.tangent_arrays` (numpy), with identical results, faster per call
once numba is loaded: :func:`~canalsa.core.smoothing.tangent_problem.optimise_tangents` switches
to these kernels when numba is already imported or the optimisation runs long enough to repay its
import. The problem and its residuals are described in :mod:`.tangent_problem`.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from .tangent_arrays import SINE_ROUNDING

__all__ = ["evaluate_kernel", "normal_kernel"]


@numba.njit(cache=True)
def evaluate_kernel(x, start, basis, free, reference, triples, pairs, chords, lengths, radii, margin, smoothness, crossing):
    """:func:`~canalsa.core.smoothing.tangent_problem.evaluate` (tangents, ``dn/da``, residuals, separation)."""
    tangents, derivative = _tangents_kernel(x, start, basis, free)
    residuals, slope, grad_i, grad_j = _residuals_kernel(
        tangents, reference, free, triples, pairs, chords, lengths, radii, margin, smoothness, crossing
    )
    return tangents, derivative, residuals, (slope, grad_i, grad_j)


@numba.njit(cache=True, inline="always")
def _tangents_kernel(x, start, basis, free):
    tangents = start.copy()
    derivative = np.zeros((start.shape[0], 3, 2))
    for f in range(free.shape[0]):
        disk = free[f]
        for k in range(3):
            tangents[disk, k] = start[disk, k] + basis[f, k, 0] * x[2 * f] + basis[f, k, 1] * x[2 * f + 1]
        norm = math.sqrt(tangents[disk, 0] ** 2 + tangents[disk, 1] ** 2 + tangents[disk, 2] ** 2)
        for k in range(3):
            tangents[disk, k] /= norm
        for c in range(2):
            along = 0.0
            for k in range(3):
                along += tangents[disk, k] * basis[f, k, c]
            for k in range(3):
                derivative[disk, k, c] = (basis[f, k, c] - tangents[disk, k] * along) / norm
    return tangents, derivative


@numba.njit(cache=True, inline="always")
def _residuals_kernel(n, reference, free, triples, pairs, chords, lengths, radii, margin, smoothness, crossing):
    """Residuals: fidelity (3F), smoothness (3M), separation (P); and the separation's pieces.

    The terms are those of :func:`~canalsa.core.smoothing.tangent_problem.evaluate` (its
    docstring gives the clearances, the smooth maximum and the soft hinge).

    Returns ``residuals`` (3F + 3M + P,) and the separation's pieces: the hinge's slope ``h'``
    (P,), ``dM / dn_i`` and ``dM / dn_j`` (P, 3).
    """
    n_free, n_triples, n_pairs = free.shape[0], triples.shape[0], pairs.shape[0]
    residuals = np.empty(3 * n_free + 3 * n_triples + n_pairs)
    for f in range(n_free):
        for k in range(3):
            residuals[3 * f + k] = n[free[f], k] - reference[free[f], k]
    row = 3 * n_free
    for m in range(n_triples):
        middle = triples[m]
        for k in range(3):
            residuals[row + 3 * m + k] = smoothness * (n[middle - 1, k] - 2.0 * n[middle, k] + n[middle + 1, k])
    row += 3 * n_triples
    slope = np.empty(n_pairs)
    grad_i = np.empty((n_pairs, 3))
    grad_j = np.empty((n_pairs, 3))
    for p in range(n_pairs):
        i, j = pairs[p, 0], pairs[p, 1]
        a = b = cos = 0.0
        for k in range(3):
            a += chords[p, k] * n[i, k]
            b += chords[p, k] * n[j, k]
            cos += n[i, k] * n[j, k]
        sine = math.sqrt(max(1.0 - cos * cos, 0.0) + SINE_ROUNDING * SINE_ROUNDING)
        g_a = a - radii[j] * sine
        g_b = b - radii[i] * sine
        half = 0.5 * (g_a - g_b)
        tau = 0.5 * margin[p]
        root = math.sqrt(half * half + tau * tau)
        weight_a = 0.5 * (1.0 + half / root)
        weight_b = 1.0 - weight_a
        tilt = (weight_a * radii[j] + weight_b * radii[i]) * cos / sine
        for k in range(3):
            grad_i[p, k] = weight_a * chords[p, k] + tilt * n[j, k]
            grad_j[p, k] = weight_b * chords[p, k] + tilt * n[i, k]
        t = margin[p] - (0.5 * (g_a + g_b) + root - tau)
        inside = min(max(t / margin[p], 0.0), 1.0)
        value = t - 0.5 * margin[p] if t >= margin[p] else 0.5 * margin[p] * inside * inside
        residuals[row + p] = crossing * value
        slope[p] = inside
    return residuals, slope, grad_i, grad_j


@numba.njit(cache=True, inline="always")
def _add_outer(band, c1, v1, c2, v2):
    """Add the 2 x 2 block ``v1 v2^T`` at columns ``c1``, ``c2`` to the lower band of ``J^T J``."""
    width = band.shape[1] - 1
    for p in range(2):
        for q in range(2):
            if c1 + p >= c2 + q:
                band[c1 + p, width - c1 - p + c2 + q] += v1[p] * v2[q]


@numba.njit(cache=True, inline="always")
def _add_rows(band, gradient, columns, rows, residual):
    """Add one residual row to ``J^T J`` and ``J^T r``: its 1 x 2 blocks ``rows`` (K, 2) at the
    unknowns of K disks, first columns ``columns`` (K,) (-1 for a fixed disk)."""
    for e1 in range(columns.shape[0]):
        if columns[e1] < 0:
            continue
        for c in range(2):
            gradient[columns[e1] + c] += rows[e1, c] * residual
        for e2 in range(columns.shape[0]):
            if columns[e2] >= 0:
                _add_outer(band, columns[e1], rows[e1], columns[e2], rows[e2])


@numba.njit(cache=True, inline="always")
def _band_width(column, triples, pairs, slope):
    """Largest distance between coupled unknowns plus one (the lower bandwidth of ``J^T J``)."""
    width = 1
    for m in range(triples.shape[0]):
        for o1 in range(-1, 2):
            for o2 in range(-1, 2):
                c1, c2 = column[triples[m] + o1], column[triples[m] + o2]
                if c1 >= 0 and c2 >= 0:
                    width = max(width, abs(c1 - c2) + 1)
    for p in range(pairs.shape[0]):
        c1, c2 = column[pairs[p, 0]], column[pairs[p, 1]]
        if slope[p] > 0.0 and c1 >= 0 and c2 >= 0:
            width = max(width, abs(c1 - c2) + 1)
    return width


@numba.njit(cache=True)
def normal_kernel(derivative, residuals, slope, grad_i, grad_j, free, column, triples, pairs, smoothness, crossing):
    """:func:`~canalsa.core.smoothing.tangent_problem.normal_equations`: the band and the gradient."""
    n_free, n_triples = free.shape[0], triples.shape[0]
    band = np.zeros((2 * n_free, _band_width(column, triples, pairs, slope) + 1))
    gradient = np.zeros(2 * n_free)
    one = np.empty(1, np.int64)
    rows1 = np.empty((1, 2))
    for f in range(n_free):  # fidelity: three rows per free disk
        one[0] = column[free[f]]
        for h in range(3):
            rows1[0, 0], rows1[0, 1] = derivative[free[f], h, 0], derivative[free[f], h, 1]
            _add_rows(band, gradient, one, rows1, residuals[3 * f + h])
    row = 3 * n_free
    three = np.empty(3, np.int64)
    rows3 = np.empty((3, 2))
    coefficients = np.array([1.0, -2.0, 1.0])
    for m in range(n_triples):  # smoothness: three rows per triple, three disks each
        for e in range(3):
            three[e] = column[triples[m] + e - 1]
        for h in range(3):
            for e in range(3):
                for c in range(2):
                    rows3[e, c] = smoothness * coefficients[e] * derivative[triples[m] + e - 1, h, c]
            _add_rows(band, gradient, three, rows3, residuals[row + 3 * m + h])
    row += 3 * n_triples
    two = np.empty(2, np.int64)
    rows2 = np.empty((2, 2))
    for p in range(pairs.shape[0]):  # separation: one row per active pair, two disks
        if slope[p] <= 0.0:
            continue
        scale = -crossing * slope[p]
        for e in range(2):
            disk = pairs[p, e]
            two[e] = column[disk]
            for c in range(2):
                total = 0.0
                for k in range(3):
                    total += (grad_i[p, k] if e == 0 else grad_j[p, k]) * derivative[disk, k, c]
                rows2[e, c] = scale * total
        _add_rows(band, gradient, two, rows2, residuals[row + p])
    return band, gradient
