"""Removing disk crossings as a least-squares problem over the canal's tangents.

The unknowns are two chart coordinates per free disk (its tangent in the plane orthogonal to
its start); the residuals keep the tangents close to the reference and smooth, and push pairs
of disks apart with a soft hinge on their separation. The snapped end disks are held fixed.
:func:`optimise_tangents` solves it by a penalty continuation with
:func:`~canalsa.core.smoothing.least_squares.levenberg_marquardt`.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from .. import compiled as _compiled
from ..canal import Canal
from ..geometry import normalize
from .banded_cholesky import solve_banded_cholesky
from .crossings import crossing_pairs_of, reach_pairs
from .least_squares import levenberg_marquardt
from .smoothing_config import SmoothingConfig
from .tangent_arrays import SINE_ROUNDING, NormalLayout, normal_matrix, tangents_and_residuals

__all__ = ["TangentProblem", "make_problem", "evaluate", "normal_equations", "optimise_tangents"]


# Index offsets j - i of the pairs the optimiser separates (about 8 per doubling of distance);
# the exact count checks every pair within reach, and crossing pairs left over are added.
_OFFSETS = np.unique(np.round(np.geomspace(1, 4096, 40)).astype(int))

# The sine of the angle between two disks is rounded off by this much, sqrt(sin^2 + e^2), so the
# clearance stays smooth where the disks turn parallel (only pairs far from parallel ever meet
# their margin: a disk of radius r clears a neighbour d away until sin ~ d / r).
_SINE_ROUNDING = SINE_ROUNDING

#: Residual evaluations of one smoothing computed with numpy (:mod:`.tangent_arrays`); a longer
#: optimisation (a canal with many crossings) continues with the numba kernels
#: (:mod:`.tangent_kernels`), which give the same results, several times faster per evaluation,
#: once their import is paid (about 0.5 s in a fresh process: more than ``canalsa build`` of
#: the bundled demonstrations takes in all). Where numba is already imported, they run from the
#: start.
NUMPY_EVALUATIONS = 40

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

    @functools.cached_property
    def layout(self) -> NormalLayout:
        """The fixed part of the structure of ``J^T J`` (numpy's normal equations only)."""
        return NormalLayout(self.free, self.column, self.triples)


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


def evaluate(
    problem: TangentProblem, x: np.ndarray, compiled: bool = False
) -> tuple[np.ndarray, np.ndarray, np.ndarray, tuple]:
    """Tangents, their derivatives and the residuals at unknowns ``x`` (2F,).

    The residuals are fidelity (3F: ``n - reference`` of every free disk), smoothness (3M: the
    second differences of the tangents, times ``smoothness``) and separation (P, one per pair).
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

    Parameters
    ----------
    problem : TangentProblem
    x : ndarray, shape (2F,)
    compiled : bool
        Compute with the numba kernels (:mod:`.tangent_kernels`) instead of numpy
        (:mod:`.tangent_arrays`); the results are identical.

    Returns
    -------
    tangents : ndarray, shape (N, 3)
    derivative : ndarray, shape (N, 3, 2)
        ``dn/da``, zero for the fixed disks.
    residuals : ndarray, shape (3F + 3M + P,)
    separation : tuple
        The hinge's slope ``h'`` (P,), ``dM / dn_i`` and ``dM / dn_j`` (P, 3).
    """
    arguments = (
        x, problem.start, problem.basis, problem.free, problem.reference, problem.triples, problem.pairs,
        problem.chords, problem.chord_lengths, problem.radii, problem.margin, problem.smoothness, problem.crossing,
    )  # fmt: skip
    if compiled:
        from .tangent_kernels import evaluate_kernel

        return evaluate_kernel(*arguments)
    return tangents_and_residuals(*arguments)


def normal_equations(
    problem: TangentProblem, derivative: np.ndarray, residuals: np.ndarray, separation: tuple, compiled: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Newton normal matrix ``J^T J`` (lower band, (2F, W + 1)) and gradient ``J^T r`` (2F,).

    ``J`` (R, 2F) is the Jacobian of the residuals of :func:`evaluate` from ``dn/da`` (N, 3, 2).
    It is never formed: each residual depends on the unknowns of one (fidelity), three
    (smoothness) or two disks (separation), so ``J^T J`` is summed block by block, straight into
    row band storage (``band[r, W - r + c] = (J^T J)[r, c]`` for ``c <= r``; the diagonal is the
    last column). Separation rows with no slope are empty; the bandwidth ``W`` follows the
    farthest coupled disks, mostly a few neighbours. ``compiled`` as in :func:`evaluate`.
    """
    slope, grad_i, grad_j = separation
    arguments = (
        derivative, residuals, slope, grad_i, grad_j, problem.free, problem.column, problem.triples,
        problem.pairs, problem.smoothness, problem.crossing,
    )  # fmt: skip
    if compiled:
        from .tangent_kernels import normal_kernel

        return normal_kernel(*arguments)
    return normal_matrix(problem.layout, *arguments)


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
    if fixed.all():
        return tangents, 0
    extra = np.empty((0, 2), dtype=int)
    candidates = _candidate_pairs(canal.s, radii)
    counter = _Evaluations()
    for factor in _WEIGHT_SCHEDULE:
        weight = factor * config.crossing_weight
        problem = make_problem(canal, radii, reference, tangents, fixed, config, weight, extra, candidates)
        tangents = _solve(problem, config.max_iterations, counter)
        if factor >= 1.0:
            crossing = crossing_pairs_of(canal.s, canal.centers, tangents, radii)
            if len(crossing) == 0:
                break
            extra = _unique_pairs(np.vstack([extra, crossing]), canal.n_disks)
    return tangents, counter.total


class _Evaluations:
    """The residual evaluations of one smoothing so far, and whether to use the numba kernels."""

    def __init__(self):
        self.total = 0

    @property
    def compiled(self) -> bool:
        return self.total >= NUMPY_EVALUATIONS or _compiled.numba_imported()


def _solve(problem: TangentProblem, max_evaluations: int, counter: _Evaluations) -> np.ndarray:
    """Tangents (N, 3) minimising the problem's residuals from its start; ``counter`` counts the
    evaluations."""

    def evaluate_at(x: np.ndarray) -> tuple[np.ndarray, tuple]:
        tangents, derivative, residuals, separation = evaluate(problem, x, counter.compiled)
        counter.total += 1
        return residuals, (tangents, derivative, separation)

    def linearise(residuals: np.ndarray, state: tuple) -> tuple[np.ndarray, np.ndarray]:
        return normal_equations(problem, state[1], residuals, state[2], counter.compiled)

    def solve(band: np.ndarray, rhs: np.ndarray) -> tuple[np.ndarray, bool]:
        return solve_banded_cholesky(band, rhs, counter.compiled)

    _, state, _ = levenberg_marquardt(evaluate_at, linearise, np.zeros(2 * len(problem.free)), max_evaluations, solve)
    return state[0]
