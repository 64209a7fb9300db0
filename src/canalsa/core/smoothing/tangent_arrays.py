"""The tangent problem's residuals and normal equations in numpy, vectorised over disks and pairs.

:mod:`.tangent_problem` defines the problem (the residuals, their Jacobian, and why); this module
computes them without numba, whose import and kernel loading cost a fresh ``canalsa build`` about
half a second, more than the whole smoothing. Every quantity is computed with the operations, in
the order, of the numba kernels in :mod:`.tangent_kernels` (sums from 0.0 term by term, products
left to right), and the normal matrix is accumulated with :func:`numpy.add.at`, which adds in the
order of its indices: the kernels' loop order. The results are therefore identical to theirs, to
the last bit (``tests/test_smoothing.py`` checks it).
"""

from __future__ import annotations

import numpy as np

__all__ = ["tangents_and_residuals", "NormalLayout", "normal_matrix"]

#: The sine of the angle between two disks is rounded off by this much, ``sqrt(sin^2 + e^2)``
#: (:func:`.tangent_problem.evaluate` says why).
SINE_ROUNDING = 1e-3


def _sum3(a0, b0, a1, b1, a2, b2):
    """``0.0 + a0 b0 + a1 b1 + a2 b2`` in that order, elementwise."""
    return ((0.0 + a0 * b0) + a1 * b1) + a2 * b2


def _tangents(x, start, basis, free):
    """Tangents (N, 3) and ``dn/da`` (N, 3, 2) at unknowns ``x`` (2F,)."""
    tangents = start.copy()
    derivative = np.zeros((start.shape[0], 3, 2))
    a1, a2 = x[0::2, None], x[1::2, None]
    w = start[free] + basis[:, :, 0] * a1 + basis[:, :, 1] * a2
    norm = np.sqrt(w[:, 0] ** 2 + w[:, 1] ** 2 + w[:, 2] ** 2)
    n = w / norm[:, None]
    tangents[free] = n
    for c in range(2):
        along = _sum3(n[:, 0], basis[:, 0, c], n[:, 1], basis[:, 1, c], n[:, 2], basis[:, 2, c])
        derivative[free, :, c] = (basis[:, :, c] - n * along[:, None]) / norm[:, None]
    return tangents, derivative


def tangents_and_residuals(x, start, basis, free, reference, triples, pairs, chords, lengths, radii, margin,
                           smoothness, crossing):  # fmt: skip
    """Tangents (N, 3), ``dn/da`` (N, 3, 2), residuals (3F + 3M + P,) and the separation's pieces
    ``(slope (P,), dM/dn_i (P, 3), dM/dn_j (P, 3))``; see :func:`.tangent_problem.evaluate`."""
    n, derivative = _tangents(x, start, basis, free)
    fidelity = (n[free] - reference[free]).ravel()
    smooth = (smoothness * ((n[triples - 1] - 2.0 * n[triples]) + n[triples + 1])).ravel()
    i, j = pairs[:, 0], pairs[:, 1]
    ni, nj = n[i], n[j]
    a = _sum3(chords[:, 0], ni[:, 0], chords[:, 1], ni[:, 1], chords[:, 2], ni[:, 2])
    b = _sum3(chords[:, 0], nj[:, 0], chords[:, 1], nj[:, 1], chords[:, 2], nj[:, 2])
    cos = _sum3(ni[:, 0], nj[:, 0], ni[:, 1], nj[:, 1], ni[:, 2], nj[:, 2])
    sine = np.sqrt(np.maximum(1.0 - cos * cos, 0.0) + SINE_ROUNDING * SINE_ROUNDING)
    g_a = a - radii[j] * sine
    g_b = b - radii[i] * sine
    half = 0.5 * (g_a - g_b)
    tau = 0.5 * margin
    root = np.sqrt(half * half + tau * tau)
    weight_a = 0.5 * (1.0 + half / root)
    weight_b = 1.0 - weight_a
    tilt = (weight_a * radii[j] + weight_b * radii[i]) * cos / sine
    grad_i = weight_a[:, None] * chords + tilt[:, None] * nj
    grad_j = weight_b[:, None] * chords + tilt[:, None] * ni
    t = margin - (0.5 * (g_a + g_b) + root - tau)
    inside = np.minimum(np.maximum(t / margin, 0.0), 1.0)
    value = np.where(t >= margin, t - 0.5 * margin, 0.5 * margin * inside * inside)
    residuals = np.concatenate([fidelity, smooth, crossing * value])
    return n, derivative, residuals, (inside, grad_i, grad_j)


def _pairwise_layout(columns: np.ndarray, width_hint: int | None = None):
    """Where residual rows add to ``J^T J`` and ``J^T r``, in the kernels' loop order.

    ``columns`` (R, K) are the first unknown of the K disks of each row (-1 for a fixed disk).
    Each row's Jacobian is R blocks of 1 x 2, flattened to ``(R, 2K)`` (disk e, entry p at
    ``2e + p``). Returns the lower bandwidth the rows need, and a function of the band width
    giving, for the band: row, first and second flat entry and flat band index (row by row; disk
    e1, disk e2, then entries p, q of the 2 x 2 block, lower triangle only); for the gradient: row,
    flat entry and unknown (row by row; disk, entry).
    """
    r, k = columns.shape
    free = columns >= 0
    entry = np.arange(2)
    unknown = columns[:, :, None] + entry  # (R, K, 2): c + p
    row_unknown = unknown[:, :, None, :, None]  # c1 + p
    col_unknown = unknown[:, None, :, None, :]  # c2 + q
    keep = free[:, :, None, None, None] & free[:, None, :, None, None] & (row_unknown >= col_unknown)
    rows, e1, e2, p, q = np.nonzero(keep)  # C order: the kernels' loop order
    band_rows = unknown[rows, e1, p]
    band_cols = unknown[rows, e2, q]
    coupled = np.abs(columns[:, :, None] - columns[:, None, :]) + 1
    both = free[:, :, None] & free[:, None, :]
    width = int(coupled[both].max()) if both.any() else 1
    g_rows, g_e, g_p = np.nonzero(np.broadcast_to(free[:, :, None], unknown.shape))

    def layout(band_width: int):
        flat = band_rows * (band_width + 1) + (band_width - band_rows + band_cols)
        return (rows, 2 * e1 + p, 2 * e2 + q, flat), (g_rows, 2 * g_e + g_p, unknown[g_rows, g_e, g_p])

    return width, layout


def _contributions(layout, blocks: np.ndarray, residual: np.ndarray):
    """Band and gradient entries (indices and values) of residual rows with Jacobian blocks
    ``blocks`` (R, 2K) and residuals (R,), laid out by :func:`_pairwise_layout`."""
    (rows, first, second, flat), (g_rows, g_entry, g_unknown) = layout
    return flat, blocks[rows, first] * blocks[rows, second], g_unknown, blocks[g_rows, g_entry] * residual[g_rows]


class NormalLayout:
    """The fixed part of the normal equations' structure of one tangent problem.

    The fidelity and smoothness rows couple the same unknowns at every evaluation: their index
    arrays are computed once per problem. Only the separation rows change (a pair contributes
    while its hinge is active).

    Parameters
    ----------
    free : ndarray of int, shape (F,)
    column : ndarray of int, shape (N,)
    triples : ndarray of int, shape (M,)
        As in :class:`~canalsa.core.smoothing.tangent_problem.TangentProblem`.
    """

    def __init__(self, free: np.ndarray, column: np.ndarray, triples: np.ndarray):
        self.n_unknowns = 2 * len(free)
        self.fidelity_width, self._fidelity = _pairwise_layout(np.repeat(column[free], 3)[:, None])
        self.disks = triples[:, None] + np.arange(-1, 2)  # (M, 3)
        self.smoothness_width, self._smoothness = _pairwise_layout(np.repeat(column[self.disks], 3, axis=0))
        self._cache: dict[int, tuple] = {}

    def fixed(self, width: int) -> tuple:
        """The fidelity and smoothness layouts for a band of lower width ``width``."""
        if width not in self._cache:
            self._cache[width] = (self._fidelity(width), self._smoothness(width))
        return self._cache[width]


def normal_matrix(layout: NormalLayout, derivative, residuals, slope, grad_i, grad_j, free, column, triples, pairs,
                  smoothness, crossing):  # fmt: skip
    """``J^T J`` in lower row band storage (2F, W + 1) and ``J^T r`` (2F,); see
    :func:`.tangent_problem.normal_equations`."""
    n_free, n_triples = len(free), len(triples)
    active = np.flatnonzero(slope > 0.0)
    pair_columns = column[pairs[active]]  # (A, 2)
    pair_width, pair_layout = _pairwise_layout(pair_columns)
    width = max(1, pair_width if len(active) else 1, layout.smoothness_width if n_triples else 1)
    fidelity, smooth = layout.fixed(width)
    pieces = [_contributions(fidelity, derivative[free].reshape(n_free * 3, 2), residuals[: 3 * n_free])]
    row = 3 * n_free
    if n_triples:
        coefficients = smoothness * np.array([1.0, -2.0, 1.0])
        blocks = coefficients[None, None, :, None] * np.transpose(derivative[layout.disks], (0, 2, 1, 3))
        pieces.append(_contributions(smooth, blocks.reshape(n_triples * 3, 6), residuals[row : row + 3 * n_triples]))
    row += 3 * n_triples
    if len(active):
        scale = -crossing * slope[active]
        blocks = np.empty((len(active), 4))
        for e, grads in enumerate((grad_i[active], grad_j[active])):
            d = derivative[pairs[active, e]]  # (A, 3, 2)
            for c in range(2):
                blocks[:, 2 * e + c] = scale * _sum3(grads[:, 0], d[:, 0, c], grads[:, 1], d[:, 1, c], grads[:, 2], d[:, 2, c])
        pieces.append(_contributions(pair_layout(width), blocks, residuals[row + active]))
    band = np.zeros(2 * n_free * (width + 1))
    gradient = np.zeros(2 * n_free)
    np.add.at(band, np.concatenate([p[0] for p in pieces]), np.concatenate([p[1] for p in pieces]))
    np.add.at(gradient, np.concatenate([p[2] for p in pieces]), np.concatenate([p[3] for p in pieces]))
    return band.reshape(2 * n_free, width + 1), gradient
