"""Removing disk crossings as a least-squares problem over the canal's tangents.

The unknowns are two chart coordinates per free disk (its tangent in the plane orthogonal to
its start); the residuals keep the tangents close to the reference and smooth, and push pairs
of disks apart with a soft hinge on their separation. The snapped end disks are held fixed.
:func:`optimise_tangents` solves it by a penalty continuation with
:func:`~canalsa.core.smoothing.least_squares.levenberg_marquardt`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from ..canal import Canal
from ..geometry import normalize
from .crossings import crossing_pairs_of, reach_pairs
from .least_squares import levenberg_marquardt
from .smoothing_config import SmoothingConfig

__all__ = ["TangentProblem", "make_problem", "evaluate", "normal_equations", "optimise_tangents"]


# Index offsets j - i of the pairs the optimiser separates (about 8 per doubling of distance);
# the exact count checks every pair within reach, and crossing pairs left over are added.
_OFFSETS = np.unique(np.round(np.geomspace(1, 4096, 40)).astype(int))

# The sine of the angle between two disks is rounded off by this much, sqrt(sin^2 + e^2), so the
# clearance stays smooth where the disks turn parallel (only pairs far from parallel ever meet
# their margin: a disk of radius r clears a neighbour d away until sin ~ d / r).
_SINE_ROUNDING = 1e-3

# Crossing weight of the successive optimisation rounds, as multiples of the configured one.
_WEIGHT_SCHEDULE = (0.01, 0.1, 1.0, 10.0)


# ------------------------------------------------------------------------------ optimiser
@dataclass(frozen=True)
class TangentProblem:
    """The tangent optimisation: data shared by the residuals and the Jacobian.

    Each free tangent is ``n = w / |w|`` with ``w = base + a_1 e_1 + a_2 e_2``: two unknowns
    per disk in the plane orthogonal to its starting tangent ``base`` (no gauge freedom).
    """

    radii: np.ndarray  # (N,)
    reference: np.ndarray  # (N, 3) reference tangents; the fixed disks' final tangents
    start: np.ndarray  # (N, 3) tangents the optimisation starts from (base of the chart)
    basis: np.ndarray  # (F, 3, 2) orthonormal basis of the plane orthogonal to each base
    free: np.ndarray  # (F,) indices of the optimised disks
    column: np.ndarray  # (N,) first column of each disk's unknowns, -1 when fixed
    triples: np.ndarray  # (M,) middle disks of the second differences
    pairs: np.ndarray  # (P, 2) disk pairs within reach, at least one free
    chords: np.ndarray  # (P, 3) D = c_j - c_i of every pair, metres
    chord_lengths: np.ndarray  # (P,) |D|, metres
    margin: np.ndarray  # (P,) required separation, metres
    smoothness: float  # (smoothness length / spacing)^2
    crossing: float  # weight divided by the spacing


def make_problem(
    canal: Canal,
    radii: np.ndarray,
    reference: np.ndarray,
    start: np.ndarray,
    fixed: np.ndarray,
    config: SmoothingConfig,
    crossing_weight: float,
    extra_pairs: np.ndarray,
    candidates: np.ndarray | None = None,
) -> TangentProblem:
    """The optimisation of the tangents of the disks not in ``fixed`` (N,), from ``start``.

    The separated pairs are ``candidates`` (default :func:`_candidate_pairs`) and ``extra_pairs``
    (P, 2), less those of two fixed disks.
    """
    n = canal.n_disks
    free = np.flatnonzero(~fixed)
    column = np.full(n, -1)
    column[free] = 2 * np.arange(len(free))
    middle = np.arange(1, n - 1)
    triples = middle[~(fixed[middle - 1] & fixed[middle] & fixed[middle + 1])]
    pairs = _candidate_pairs(canal.s, radii) if candidates is None else candidates
    if len(extra_pairs):
        pairs = _unique_pairs(np.vstack([pairs, extra_pairs]), n)
    pairs = pairs[~(fixed[pairs[:, 0]] & fixed[pairs[:, 1]])]
    chords = canal.centers[pairs[:, 1]] - canal.centers[pairs[:, 0]]
    spacing = canal.spacing
    scale = config.smoothness_length * float(np.median(radii)) / spacing
    return TangentProblem(
        radii=radii,
        reference=reference,
        start=start,
        basis=_plane_basis(start[free]),
        free=free,
        column=column,
        triples=triples,
        pairs=pairs,
        chords=chords,
        chord_lengths=np.linalg.norm(chords, axis=1),
        margin=config.crossing_margin * (canal.s[pairs[:, 1]] - canal.s[pairs[:, 0]]),
        smoothness=scale * scale,
        crossing=crossing_weight / spacing,
    )


def _candidate_pairs(s: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """Pairs (P, 2) within reach (:func:`reach_pairs`) whose index offset is one of :data:`_OFFSETS`."""
    pairs = reach_pairs(s, radii)
    return pairs[np.isin(pairs[:, 1] - pairs[:, 0], _OFFSETS)]


def _unique_pairs(pairs: np.ndarray, n: int) -> np.ndarray:
    """The distinct rows of index pairs (P, 2) into ``n`` disks, sorted by ``i``, then ``j``."""
    keys = np.unique(pairs[:, 0].astype(np.int64) * n + pairs[:, 1])
    return np.column_stack([keys // n, keys % n])


def _plane_basis(normals: np.ndarray) -> np.ndarray:
    """Orthonormal bases (K, 3, 2) of the planes orthogonal to unit ``normals`` (K, 3)."""
    helper = np.where(np.abs(normals[:, :1]) < 0.9, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    first = normalize(helper - np.einsum("ij,ij->i", helper, normals)[:, None] * normals)
    return np.stack([first, np.cross(normals, first)], axis=2)


def evaluate(problem: TangentProblem, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, tuple]:
    """Tangents (N, 3) for unknowns ``x`` (2F,), ``dn/da`` (N, 3, 2) (zero if fixed), and their
    residuals and separation pieces ``(slope, dM/dn_i, dM/dn_j)`` (:func:`_residuals_kernel`)."""
    return _evaluate_kernel(
        x, problem.start, problem.basis, problem.free, problem.reference, problem.triples, problem.pairs,
        problem.chords, problem.chord_lengths, problem.radii, problem.margin, problem.smoothness, problem.crossing,
    )  # fmt: skip


@numba.njit(cache=True)
def _evaluate_kernel(x, start, basis, free, reference, triples, pairs, chords, lengths, radii, margin, smoothness, crossing):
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

    Disk j lies in front of the plane of disk i with a clearance ``G_a = a - r_j sin``, with
    ``a = D . n_i``, ``D = c_j - c_i`` and ``sin`` the sine of the angle between the disks
    (rounded off by :data:`_SINE_ROUNDING`, ``sqrt(1 - cos^2 + e^2)``, so that it stays smooth
    where the disks turn parallel); disk i lies behind the plane of j with a clearance
    ``G_b = b - r_i sin``, ``b = D . n_j``. Either being positive keeps the pair apart; the
    separation is a smooth maximum that never exceeds the larger,
    ``M = (G_a + G_b)/2 + sqrt(((G_a - G_b)/2)^2 + tau^2) - tau``, with ``tau`` half the pair's
    margin ``m`` (metres, ``crossing_margin`` times their distance along the canal). Its
    residual is ``crossing * h(m - M)``, ``h`` the soft hinge: zero below 0, ``t^2 / (2 m)``
    up to ``m``, then ``t - m / 2`` (C1, so pairs that meet the margin contribute nothing and the
    Gauss-Newton model stays good at the corner).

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
        sine = math.sqrt(max(1.0 - cos * cos, 0.0) + _SINE_ROUNDING * _SINE_ROUNDING)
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


def normal_equations(
    problem: TangentProblem, derivative: np.ndarray, residuals: np.ndarray, separation: tuple
) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Newton normal matrix ``J^T J`` (lower band, (2F, W + 1)) and gradient ``J^T r`` (2F,).

    ``J`` (R, 2F) is the Jacobian of :func:`_residuals_kernel` from ``dn/da`` (N, 3, 2). It is never
    formed: each residual depends on the unknowns of one (fidelity), three (smoothness) or two
    disks (separation), so ``J^T J`` is summed block by block, straight into row band storage
    (``band[r, W - r + c] = (J^T J)[r, c]`` for ``c <= r``; the diagonal is the last column).
    Separation rows with no slope are empty; the bandwidth ``W`` follows the farthest coupled
    disks, mostly a few neighbours.
    """
    slope, grad_i, grad_j = separation
    return _normal_kernel(
        derivative, residuals, slope, grad_i, grad_j, problem.free, problem.column, problem.triples,
        problem.pairs, problem.smoothness, problem.crossing,
    )  # fmt: skip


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
def _normal_kernel(derivative, residuals, slope, grad_i, grad_j, free, column, triples, pairs, smoothness, crossing):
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


def optimise_tangents(
    canal: Canal, radii: np.ndarray, reference: np.ndarray, fixed: np.ndarray, config: SmoothingConfig
) -> tuple[np.ndarray, int]:
    """Tangents (N, 3) without crossings where possible, and the residual evaluations used.

    A penalty continuation: the rounds use :data:`_WEIGHT_SCHEDULE` times the crossing weight,
    each starting where the previous one ended. From the configured weight on, a round that
    leaves crossings adds the crossing pairs to the separated ones (the optimiser separates
    pairs at :data:`_OFFSETS` only) before the next, heavier round.
    """
    tangents = reference.copy()
    evaluations = 0
    if fixed.all():
        return tangents, evaluations
    extra = np.empty((0, 2), dtype=int)
    candidates = _candidate_pairs(canal.s, radii)
    for factor in _WEIGHT_SCHEDULE:
        weight = factor * config.crossing_weight
        problem = make_problem(canal, radii, reference, tangents, fixed, config, weight, extra, candidates)
        tangents, used = _solve(problem, config.max_iterations)
        evaluations += used
        if factor >= 1.0:
            crossing = crossing_pairs_of(canal.s, canal.centers, tangents, radii)
            if len(crossing) == 0:
                break
            extra = _unique_pairs(np.vstack([extra, crossing]), canal.n_disks)
    return tangents, evaluations


def _solve(problem: TangentProblem, max_evaluations: int) -> tuple[np.ndarray, int]:
    """Tangents (N, 3) minimising the problem's residuals from its start, and the evaluations used."""

    def evaluate_at(x: np.ndarray) -> tuple[np.ndarray, tuple]:
        tangents, derivative, residuals, separation = evaluate(problem, x)
        return residuals, (tangents, derivative, separation)

    def linearise(residuals: np.ndarray, state: tuple) -> tuple[np.ndarray, np.ndarray]:
        return normal_equations(problem, state[1], residuals, state[2])

    _, state, evaluations = levenberg_marquardt(evaluate_at, linearise, np.zeros(2 * len(problem.free)), max_evaluations)
    return state[0], evaluations
