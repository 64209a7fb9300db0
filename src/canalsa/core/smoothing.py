"""Canal smoothing: ends aligned with tables and walls, and no crossing disks.

:func:`smooth_canal` does four things, in order:

1. **Classify each end.** The mean of the first (last) ``end_window`` tangents is compared with
   world z. A near-vertical mean tangent means the disk is horizontal (the robot comes down onto
   a table): ``"horizontal-disk"``. Otherwise the disk stands up (the robot approaches a wall, a
   board, a drum): ``"vertical-disk"``.
2. **Align the ends exactly.** Over the outer ``end_fraction`` of the arc length at each end the
   tangent becomes exactly ``±z`` (horizontal disks, the sign of the mean) or exactly the mean
   tangent's ground-plane direction (vertical disks). The aligned part stops earlier where the
   directrix turns away from the aligned tangent by more than ``max_end_deviation`` (outside
   the classification window): disks held there would stand edge-on to the directrix or face
   backwards, and no transition could join them to the interior without a jump. Inward, the
   *reference* tangent is the directrix's own, rotated by a smoothstep-faded part of the turn
   that takes the first free disk's tangent onto the aligned one, over ``transition_fraction``
   of the length or longer where that turn needs it (at most ``max_transition_turn`` per disk).
3. **Remove crossings by optimisation.** The tangents of every disk outside the aligned ends are
   optimised (Levenberg-Marquardt on a sparse least-squares problem with an analytic
   Jacobian): stay close to the reference, keep the tangents smooth (second differences), and
   keep every pair of disks within reach of each other *separated*: one of the two lies
   entirely on its own side of the other's plane. The aligned ends are held fixed, so no pass
   can undo them.
4. **Last resort.** Where crossings remain (a bend sharper than the canal is wide with no room
   to spread the turn, or an end whose classification window itself turns, so that disks held
   at the aligned tangent lie coplanar), the radii of the crossing disks are lowered just
   enough, with a bounded slope, and the result says so.

The correction axes are then recomputed (:func:`canalsa.core.axes.correction_axes`) and snapped on the
aligned ends: on vertical disks one axis is exactly world up and the other horizontal; on
horizontal disks both are horizontal. The snap is faded into the transition by rotating the axes
about the tangent, so they stay continuous. See ``docs/smoothing.md`` for the derivations.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.sparse
import scipy.sparse.linalg
from scipy.spatial.transform import Rotation

from .axes import correction_axes
from .canal import Canal
from ..typed_config import config_to_dict
from ..errors import ConfigError
from .frames import initial_normal
from .geometry import WORLD_Z, normalize

__all__ = [
    "EndKind",
    "SnappedEnd",
    "SmoothingConfig",
    "SmoothingResult",
    "classify_end",
    "disks_intersect",
    "reach_pairs",
    "crossing_pairs",
    "disk_intersections",
    "smooth_canal",
]

EndKind = Literal["horizontal-disk", "vertical-disk"]

# Smallest |n_i x n_j| treated as non-parallel; below it two disks are parallel.
_PARALLEL = 1e-12
# Index offsets j - i of the pairs the optimiser separates (about 8 per doubling of distance);
# the exact count checks every pair within reach, and crossing pairs left over are added.
_OFFSETS = np.unique(np.round(np.geomspace(1, 4096, 40)).astype(int))
# Crossing weight of the successive optimisation rounds, as multiples of the configured one.
_WEIGHT_SCHEDULE = (0.01, 0.1, 1.0, 10.0)
# An optimisation round stops when its last _STALL_STEPS accepted steps together lowered the
# cost by less than this fraction.
_RELATIVE_TOLERANCE = 1e-3
_STALL_STEPS = 5
# Lowered radii are kept this fraction below the radius at which the pair would touch.
_RADIUS_SAFETY = 0.98
# Largest slope (m/m) of a lowered radius profile, and its floor (fraction of the median radius).
_RADIUS_SLOPE = 0.5
_RADIUS_FLOOR = 1e-3
_RADIUS_ROUNDS = 20


@dataclass(frozen=True)
class SmoothingConfig:
    """How a canal is smoothed; the defaults work for arm tasks.

    Attributes
    ----------
    end_fraction : float
        Fraction of the arc length, at each end, whose tangents are exactly aligned (at most;
        see ``max_end_deviation``).
    transition_fraction : float
        Shortest fraction of the arc length, inward of each aligned end, over which the
        reference tangent turns back from the aligned direction to the directrix's own
        (smoothstep); longer where ``max_transition_turn`` asks for it.
    end_window : int
        Number of tangents at each end whose mean classifies the end; they are always aligned.
    vertical_threshold : float
        Radians. A mean end tangent within this angle of ``±z`` is vertical (horizontal disk).
    max_end_deviation : float
        Radians. The aligned part of an end stops before the first disk, counted from the end
        and beyond the ``end_window`` classified disks, whose directrix tangent is more than
        this from the aligned tangent.
    max_transition_turn : float
        Radians per disk spacing. Largest turn the transition adds to the directrix's own: the
        transition is lengthened until its smoothstep turns the reference by at most this much
        per disk, up to half the free interior.
    smoothness_length : float
        Length scale ``l`` of the smoothness term, in median disk radii: the optimiser trades
        ``|n - n_ref|^2`` against ``l^4 |n''|^2``, so bends of the tangents shorter than
        ``l`` are rounded off and a bend of radius R moves the tangent by about ``(l/R)^2``.
    crossing_weight : float
        Weight of the separation condition of disk pairs, per spacing of violation, relative
        to the unit weight of keeping the tangents at their reference.
    crossing_margin : float
        Required clearance of a disk in front of the plane of a disk behind it, as a fraction
        of their arc-length distance.
    max_iterations : int
        Largest number of residual evaluations of each optimisation round.
    reduce_radius : bool
        Lower the radius where crossings remain after the optimisation (last resort).
    """

    end_fraction: float = 0.2
    transition_fraction: float = 0.1
    end_window: int = 10
    vertical_threshold: float = math.pi / 4
    max_end_deviation: float = math.radians(60.0)
    max_transition_turn: float = math.radians(5.0)
    smoothness_length: float = 0.3
    crossing_weight: float = 30.0
    crossing_margin: float = 0.05
    max_iterations: int = 50
    reduce_radius: bool = True

    def __post_init__(self) -> None:
        checks = [
            (0.0 < self.end_fraction <= 0.45, "end_fraction", "a fraction in (0, 0.45]"),
            (0.0 <= self.transition_fraction < 0.5, "transition_fraction", "a fraction in [0, 0.5)"),
            (
                self.end_fraction + self.transition_fraction <= 0.5,
                "transition_fraction",
                "end_fraction + transition_fraction <= 0.5, so the two ends do not overlap",
            ),
            (self.end_window >= 1, "end_window", "at least 1 tangent"),
            (0.0 < self.vertical_threshold < math.pi / 2, "vertical_threshold", "an angle in (0, pi/2) rad"),
            (0.0 < self.max_end_deviation < math.pi / 2, "max_end_deviation", "an angle in (0, pi/2) rad"),
            (0.0 < self.max_transition_turn <= math.pi / 4, "max_transition_turn", "an angle in (0, pi/4] rad"),
            (0.0 <= self.smoothness_length <= 10.0, "smoothness_length", "0 to 10 median radii"),
            (self.crossing_weight > 0.0, "crossing_weight", "a weight > 0"),
            (0.0 < self.crossing_margin < 0.5, "crossing_margin", "a fraction in (0, 0.5)"),
            (self.max_iterations >= 1, "max_iterations", "at least 1"),
        ]
        for ok, name, allowed in checks:
            if not ok:
                raise ConfigError(
                    f"{name} = {getattr(self, name)!r} is out of range", "SmoothingConfig", f"Use {allowed}"
                )


@dataclass(frozen=True)
class SnappedEnd:
    """How one end of the canal is snapped onto a horizontal or vertical disk.

    Attributes
    ----------
    kind : {"horizontal-disk", "vertical-disk"}
        ``"horizontal-disk"`` when the mean end tangent is near vertical.
    tangent : tuple of 3 floats
        The snapped unit tangent: exactly ``(0, 0, ±1)``, or exactly horizontal.
    mean_tangent : tuple of 3 floats
        The normalised mean of the end's tangents that was classified.
    """

    kind: EndKind
    tangent: tuple[float, float, float]
    mean_tangent: tuple[float, float, float]


@dataclass(frozen=True)
class SmoothingResult:
    """What :func:`smooth_canal` did.

    Attributes
    ----------
    canal : Canal
        The smoothed canal; ``provenance["disk_intersections"] = [before, after]`` and
        ``provenance["smoothing"]`` records the rest.
    end_kinds : tuple of 2 str
        Kind of the start and of the end, each ``"horizontal-disk"`` or ``"vertical-disk"``.
    aligned_disks : tuple of 2 int
        Number of disks exactly aligned at the start and at the end (the first and the last
        ones); fewer than ``end_fraction`` covers where the directrix turns away inside it.
    intersections_before, intersections_after : int
        :func:`disk_intersections` of the input and of the output canal.
    radius_reduced : int
        Number of disks whose radius was lowered as a last resort (0 almost always).
    max_tangent_change : float
        Largest angle between an input and an output tangent, radians.
    evaluations : int
        Residual evaluations of the optimiser, all rounds together.
    """

    canal: Canal
    end_kinds: tuple[EndKind, EndKind]
    aligned_disks: tuple[int, int]
    intersections_before: int
    intersections_after: int
    radius_reduced: int
    max_tangent_change: float
    evaluations: int


# --------------------------------------------------------------------------- crossing test
def disks_intersect(
    centers_a: np.ndarray,
    normals_a: np.ndarray,
    radii_a: np.ndarray,
    centers_b: np.ndarray,
    normals_b: np.ndarray,
    radii_b: np.ndarray,
) -> np.ndarray:
    """Whether closed disks ``a`` and ``b`` share a point, exactly, pair by pair.

    With ``D = c_b - c_a``, ``u = n_a x n_b`` and ``S = |u|`` (sine of the angle between the
    planes), the planes meet in a line L. Disk ``a`` reaches L iff its centre is within
    ``r_a`` of it, ``|D . n_b| <= r_a S``, and then covers a chord of L of half-length
    ``sqrt(r_a^2 S^2 - (D . n_b)^2) / S`` centred at the abscissa of ``c_a`` along L; likewise
    ``b``. The disks intersect iff both reach L and the chords overlap:
    ``|D . u| <= sqrt(r_a^2 S^2 - (D . n_b)^2) + sqrt(r_b^2 S^2 - (D . n_a)^2)``.
    Parallel disks intersect iff coplanar and ``|D| <= r_a + r_b``.

    Parameters
    ----------
    centers_a, centers_b : ndarray, shape (P, 3)
        Disk centres, metres.
    normals_a, normals_b : ndarray, shape (P, 3)
        Unit disk normals.
    radii_a, radii_b : ndarray, shape (P,)
        Disk radii, metres.

    Returns
    -------
    ndarray of bool, shape (P,)
    """
    d = np.asarray(centers_b, dtype=float) - np.asarray(centers_a, dtype=float)
    na = np.asarray(normals_a, dtype=float)
    nb = np.asarray(normals_b, dtype=float)
    ra = np.asarray(radii_a, dtype=float)
    rb = np.asarray(radii_b, dtype=float)
    u = np.cross(na, nb)
    sine = np.linalg.norm(u, axis=-1)
    along_nb = np.einsum("...k,...k->...", d, nb)  # S * (distance of c_a to L, signed)
    along_na = np.einsum("...k,...k->...", d, na)
    reach_a = (ra * sine) ** 2 - along_nb**2
    reach_b = (rb * sine) ** 2 - along_na**2
    chords = np.sqrt(np.maximum(reach_a, 0.0)) + np.sqrt(np.maximum(reach_b, 0.0))
    crossing = (reach_a >= 0.0) & (reach_b >= 0.0) & (np.abs(np.einsum("...k,...k->...", d, u)) <= chords)
    parallel = sine < _PARALLEL
    coplanar = parallel & (np.abs(along_na) <= _PARALLEL * np.maximum(ra, rb))
    near = np.linalg.norm(d, axis=-1) <= ra + rb
    return np.where(parallel, coplanar & near, crossing & near)


def reach_pairs(s: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """Index pairs ``(i, j)``, ``i < j``, of disks near enough along the canal to touch.

    A pair is within reach when its arc-length distance is at most ``r_i + r_j``: the
    centres are then at most ``r_i + r_j`` apart whatever the directrix's shape. Disks further
    apart along the canal meet only where the directrix itself comes back close to itself,
    which no choice of tangents changes; they are not neighbours.

    Parameters
    ----------
    s : ndarray, shape (N,)
        Arc lengths of the disks, metres, increasing.
    radii : ndarray, shape (N,)
        Disk radii, metres.

    Returns
    -------
    ndarray of int, shape (P, 2)
        Sorted by ``i``, then by ``j``.
    """
    s = np.asarray(s, dtype=float)
    radii = np.asarray(radii, dtype=float)
    n = len(s)
    last = np.searchsorted(s, s + radii + radii.max(), side="right") - 1
    counts = np.maximum(last - np.arange(n), 0)
    i = np.repeat(np.arange(n), counts)
    starts = np.cumsum(counts) - counts
    j = i + 1 + np.arange(len(i)) - np.repeat(starts, counts)
    keep = s[j] - s[i] <= radii[i] + radii[j]
    return np.column_stack([i[keep], j[keep]])


def crossing_pairs(canal: Canal) -> np.ndarray:
    """Pairs of disks within reach (:func:`reach_pairs`) that intersect.

    Returns
    -------
    ndarray of int, shape (P, 2)
    """
    return _crossing_pairs(canal.s, canal.centers, canal.tangents, canal.radii)


def disk_intersections(canal: Canal) -> int:
    """Number of pairs of disks within reach of each other that intersect.

    Counted: every pair ``(i, j)`` whose arc-length distance is at most ``r_i + r_j`` (so
    non-adjacent disks too, which cross where the radius is many spacings) and whose closed
    disks share a point (:func:`disks_intersect`). Not counted: disks far apart along the
    canal that meet because the directrix comes back near itself.
    """
    return len(crossing_pairs(canal))


def _crossing_pairs(s, centers, tangents, radii) -> np.ndarray:
    pairs = reach_pairs(s, radii)
    i, j = pairs[:, 0], pairs[:, 1]
    hit = disks_intersect(centers[i], tangents[i], radii[i], centers[j], tangents[j], radii[j])
    return pairs[hit]


# ---------------------------------------------------------------------------- end alignment
def classify_end(tangents: np.ndarray, centers: np.ndarray, vertical_threshold: float = math.pi / 4) -> SnappedEnd:
    """Classify one end of a canal and give its aligned tangent.

    Parameters
    ----------
    tangents : ndarray, shape (W, 3)
        The end's unit tangents, pointing along the canal (increasing arc length).
    centers : ndarray, shape (W, 3)
        Their disk centres, metres; their chord classifies the end where the mean of the
        tangents vanishes (the directrix doubled back within the window).
    vertical_threshold : float
        Radians; a mean tangent within this angle of ``±z`` is vertical.

    Returns
    -------
    SnappedEnd
        ``"horizontal-disk"`` with tangent exactly ``(0, 0, ±1)`` (the sign of the mean's z), or
        ``"vertical-disk"`` with the mean's ground-plane direction, exactly horizontal.
    """
    mean = np.asarray(tangents, dtype=float).mean(axis=0)
    if np.linalg.norm(mean) < 1e-6:
        mean = np.asarray(centers[-1], dtype=float) - np.asarray(centers[0], dtype=float)
    if np.linalg.norm(mean) < 1e-12:
        mean = np.asarray(tangents[0], dtype=float)
    mean = normalize(mean)
    if abs(mean[2]) > math.cos(vertical_threshold):
        aligned = np.array([0.0, 0.0, 1.0 if mean[2] > 0.0 else -1.0])
        kind: EndKind = "horizontal-disk"
    else:
        aligned = normalize(np.array([mean[0], mean[1], 0.0]))
        kind = "vertical-disk"
    return SnappedEnd(kind, tuple(aligned.tolist()), tuple(mean.tolist()))


def _aligned_counts(
    tangents: np.ndarray, s: np.ndarray, ends: tuple[SnappedEnd, SnappedEnd], config: SmoothingConfig
) -> tuple[int, int]:
    """Number of aligned disks at the start and at the end.

    Each aligned part covers the disks within ``end_fraction`` of the length from its end, and
    stops before the first disk beyond the classification window whose tangent (N, 3) is more
    than ``max_end_deviation`` from the aligned one.
    """
    length = s[-1]
    from_each_end = (np.arange(len(s)), np.arange(len(s))[::-1])  # disk indices
    parts = (s <= config.end_fraction * length, s >= (1.0 - config.end_fraction) * length)
    counts = []
    for end, order, part in zip(ends, from_each_end, parts):
        facing = tangents[order] @ np.array(end.tangent) >= math.cos(config.max_end_deviation)
        turned = np.flatnonzero(~facing[config.end_window : np.count_nonzero(part)])
        counts.append(config.end_window + int(turned[0]) if len(turned) else int(np.count_nonzero(part)))
    return counts[0], counts[1]


def _end_masks(n: int, counts: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """Boolean masks (N,) of the aligned disks at the start and at the end."""
    index = np.arange(n)
    return index < counts[0], index >= n - counts[1]


def _inward_distances(s: np.ndarray, counts: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """Arc length (N,) of every disk inward of the innermost aligned disk, per end (m; <= 0 on
    the aligned part)."""
    return s - s[counts[0] - 1], s[len(s) - counts[1]] - s


def _boundary_turns(
    tangents: np.ndarray, ends: tuple[SnappedEnd, SnappedEnd], counts: tuple[int, int]
) -> np.ndarray:
    """Rotation vectors (2, 3), radians: per end, the smallest rotation taking the tangent (N, 3)
    of the first free disk inward of the aligned part onto the aligned tangent (zero if none)."""
    turns = np.zeros((2, 3))
    first, last = counts[0], len(tangents) - counts[1] - 1
    if first > last:
        return turns
    for k, (end, disk) in enumerate(zip(ends, (first, last))):
        aligned = np.array(end.tangent)
        axis = np.cross(tangents[disk], aligned)
        sine, cosine = float(np.linalg.norm(axis)), float(tangents[disk] @ aligned)
        if sine >= _PARALLEL:
            axis = axis / sine
        else:  # parallel: no turn; opposite: a half turn about any axis orthogonal to both
            axis = initial_normal(aligned) if cosine < 0.0 else np.zeros(3)
        turns[k] = math.atan2(sine, cosine) * axis
    return turns


def _transition_bands(
    s: np.ndarray, spacing: float, counts: tuple[int, int], turns: np.ndarray, config: SmoothingConfig
) -> tuple[float, float]:
    """Length (m) of the transition inward of each aligned part.

    Over a band ``B`` the smoothstep adds at most ``1.5 phi spacing / B`` radians per disk to the
    directrix's own turn, ``phi = |turn|`` (:func:`_boundary_turns`). The band is the shortest
    one, of at least ``transition_fraction`` of the length, that keeps this at most
    ``max_transition_turn``; it never exceeds half the free interior (the blend turns faster
    there on a canal too short for its turn).
    """
    half_gap = 0.5 * max(float(s[len(s) - counts[1]] - s[counts[0] - 1]), 0.0)
    shortest = config.transition_fraction * s[-1]
    needed = 1.5 * np.linalg.norm(turns, axis=1) * spacing / config.max_transition_turn
    bands = np.minimum(np.maximum(shortest, needed), half_gap)
    return float(bands[0]), float(bands[1])


def _transition_weights(
    s: np.ndarray, counts: tuple[int, int], bands: tuple[float, float]
) -> tuple[np.ndarray, np.ndarray]:
    """Weight (N,) of the aligned tangent in the reference, per end: 1 aligned, 0 untouched."""
    weights = []
    for inward, band in zip(_inward_distances(s, counts), bands):
        if band > 0.0:
            t = np.clip(inward / band, 0.0, 1.0)
        else:
            t = (inward > 0.0).astype(float)
        weights.append(1.0 - t * t * (3.0 - 2.0 * t))
    return weights[0], weights[1]


def _reference_tangents(
    tangents: np.ndarray,
    s: np.ndarray,
    spacing: float,
    ends: tuple[SnappedEnd, SnappedEnd],
    config: SmoothingConfig,
) -> tuple[np.ndarray, np.ndarray, tuple[int, int], tuple[float, float]]:
    """Reference tangents (N, 3), the mask (N,) of the aligned (fixed) disks, the numbers of
    aligned disks and the transition bands (m) (:func:`_aligned_counts`,
    :func:`_transition_bands`).

    The transition rotates the directrix's tangents (N, 3) by a fraction ``w`` (the weight) of
    the turn that takes the first free disk's tangent onto the aligned one: continuous whatever
    the directrix does inside the band (a slerp towards a tangent nearly opposite the aligned
    one would flip), turning into the aligned tangent as ``w`` reaches 1 at the aligned part
    and into the directrix's own as it reaches 0.
    """
    counts = _aligned_counts(tangents, s, ends, config)
    turns = _boundary_turns(tangents, ends, counts)
    bands = _transition_bands(s, spacing, counts, turns, config)
    reference = np.array(tangents, dtype=float, copy=True)
    fixed = np.zeros(len(s), dtype=bool)
    masks = _end_masks(len(s), counts)
    for end, turn, mask, weight in zip(ends, turns, masks, _transition_weights(s, counts, bands)):
        blend = (weight > 0.0) & ~mask
        reference[blend] = Rotation.from_rotvec(weight[blend, None] * turn).apply(reference[blend])
        reference[mask] = np.array(end.tangent)
        fixed |= mask
    return reference, fixed, counts, bands


# ------------------------------------------------------------------------------ optimiser
@dataclass(frozen=True)
class _Problem:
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


def _make_problem(
    canal: Canal,
    radii: np.ndarray,
    reference: np.ndarray,
    start: np.ndarray,
    fixed: np.ndarray,
    config: SmoothingConfig,
    crossing_weight: float,
    extra_pairs: np.ndarray,
) -> _Problem:
    """The optimisation of the tangents of the disks not in ``fixed`` (N,), from ``start``."""
    n = canal.n_disks
    free = np.flatnonzero(~fixed)
    column = np.full(n, -1)
    column[free] = 2 * np.arange(len(free))
    middle = np.arange(1, n - 1)
    triples = middle[~(fixed[middle - 1] & fixed[middle] & fixed[middle + 1])]
    pairs = reach_pairs(canal.s, radii)
    pairs = np.unique(np.vstack([pairs[np.isin(pairs[:, 1] - pairs[:, 0], _OFFSETS)], extra_pairs]), axis=0)
    pairs = pairs[~(fixed[pairs[:, 0]] & fixed[pairs[:, 1]])]
    chords = canal.centers[pairs[:, 1]] - canal.centers[pairs[:, 0]]
    spacing = canal.spacing
    scale = config.smoothness_length * float(np.median(radii)) / spacing
    return _Problem(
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
        margin=config.crossing_margin**2 * (canal.s[pairs[:, 1]] - canal.s[pairs[:, 0]]),
        smoothness=scale * scale,
        crossing=crossing_weight / spacing,
    )


def _plane_basis(normals: np.ndarray) -> np.ndarray:
    """Orthonormal bases (K, 3, 2) of the planes orthogonal to unit ``normals`` (K, 3)."""
    helper = np.where(np.abs(normals[:, :1]) < 0.9, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    first = normalize(helper - np.einsum("ij,ij->i", helper, normals)[:, None] * normals)
    return np.stack([first, np.cross(normals, first)], axis=2)


def _tangents_of(problem: _Problem, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """All tangents (N, 3) for unknowns ``x`` (2F,), and ``dn/da`` (N, 3, 2) (zero if fixed)."""
    w = problem.start[problem.free] + np.einsum("fkc,fc->fk", problem.basis, x.reshape(-1, 2))
    norms = np.linalg.norm(w, axis=1)
    n_free = w / norms[:, None]
    tangents = problem.start.copy()
    tangents[problem.free] = n_free
    derivative = np.zeros((len(tangents), 3, 2))
    projector = np.eye(3)[None] - n_free[:, :, None] * n_free[:, None, :]
    derivative[problem.free] = projector @ problem.basis / norms[:, None, None]
    return tangents, derivative


def _separation(problem: _Problem, n: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """How well every pair of disks is kept apart by one of their planes, and gradient pieces.

    Disk j lies entirely in front of the plane of disk i iff ``a = D . n_i >= r_j sin``, with
    ``D = c_j - c_i`` and ``sin`` the sine of the angle between the disks; disk i lies behind
    the plane of j iff ``b = D . n_j >= r_i sin``. Squared, these are smooth (no corner where
    the disks turn parallel) with the same sign:
    ``G_a = (a |a| - r_j^2 (1 - cos^2)) / |D|`` and ``G_b = (b |b| - r_i^2 (1 - cos^2)) / |D|``.
    Either being positive keeps the pair apart; the separation is a smooth maximum that never
    exceeds the larger, ``M = (G_a + G_b)/2 + sqrt(((G_a - G_b)/2)^2 + tau^2) - tau``, with
    ``tau`` half the pair's margin.

    Returns
    -------
    separation : ndarray, shape (P,)
        ``M``, metres.
    grad_i, grad_j : ndarray, shape (P, 3)
        ``dM / dn_i`` and ``dM / dn_j``.
    """
    i, j = problem.pairs[:, 0], problem.pairs[:, 1]
    d, length = problem.chords, problem.chord_lengths
    ni, nj = n[i], n[j]
    a = np.einsum("ij,ij->i", d, ni)
    b = np.einsum("ij,ij->i", d, nj)
    cos = np.einsum("ij,ij->i", ni, nj)
    sin2 = np.maximum(1.0 - cos * cos, 0.0)
    ri2, rj2 = problem.radii[i] ** 2, problem.radii[j] ** 2
    g_a = (a * np.abs(a) - rj2 * sin2) / length
    g_b = (b * np.abs(b) - ri2 * sin2) / length
    half = 0.5 * (g_a - g_b)
    tau = 0.5 * problem.margin
    root = np.sqrt(half * half + tau * tau)
    weight_a = 0.5 * (1.0 + half / root)
    weight_b = 1.0 - weight_a
    tilt = (2.0 * (weight_a * rj2 + weight_b * ri2) * cos / length)[:, None]
    grad_i = (2.0 * weight_a * np.abs(a) / length)[:, None] * d + tilt * nj
    grad_j = (2.0 * weight_b * np.abs(b) / length)[:, None] * d + tilt * ni
    return 0.5 * (g_a + g_b) + root - tau, grad_i, grad_j


def _soft_hinge(t: np.ndarray, width: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``max(t, 0)`` with its corner rounded over ``[0, width]`` (C1), and its derivative.

    Zero for ``t <= 0``, ``t^2 / (2 width)`` up to ``width``, then ``t - width / 2``: pairs that
    meet the margin contribute nothing, and the Gauss-Newton model stays good at the corner.
    """
    inside = np.clip(t / width, 0.0, 1.0)
    value = np.where(t >= width, t - 0.5 * width, 0.5 * width * inside * inside)
    return value, inside


def _residuals(problem: _Problem, n: np.ndarray) -> tuple[np.ndarray, tuple]:
    """Residuals: fidelity (3F), smoothness (3M), separation (P); and :func:`_separation`."""
    error = n - problem.reference
    k = problem.triples
    second = n[k - 1] - 2.0 * n[k] + n[k + 1]
    separation = _separation(problem, n)
    residuals = np.concatenate(
        [
            error[problem.free].ravel(),
            problem.smoothness * second.ravel(),
            problem.crossing * _soft_hinge(problem.margin - separation[0], problem.margin)[0],
        ]
    )
    return residuals, separation


def _jacobian(problem: _Problem, derivative: np.ndarray, separation: tuple) -> scipy.sparse.csr_matrix:
    """Sparse Jacobian (R, 2F) of :func:`_residuals` from ``dn/da`` and :func:`_separation`;
    separation rows with no slope are empty."""
    rows, cols, vals = [], [], []

    def add(first_row: np.ndarray, disks: np.ndarray, blocks: np.ndarray) -> None:
        """Rows ``first_row + (0..H-1)`` depend on the two unknowns of each disk: (K, H, 2)."""
        keep = problem.column[disks] >= 0
        first_row, disks, blocks = first_row[keep], disks[keep], blocks[keep]
        r = first_row[:, None, None] + np.arange(blocks.shape[1])[None, :, None]
        c = problem.column[disks][:, None, None] + np.arange(2)[None, None, :]
        rows.append(np.broadcast_to(r, blocks.shape).ravel())
        cols.append(np.broadcast_to(c, blocks.shape).ravel())
        vals.append(blocks.ravel())

    free = problem.free
    add(3 * np.arange(len(free)), free, derivative[free])
    row = 3 * len(free)
    k = problem.triples
    for offset, coefficient in ((-1, 1.0), (0, -2.0), (1, 1.0)):
        add(row + 3 * np.arange(len(k)), k + offset, (problem.smoothness * coefficient) * derivative[k + offset])
    row += 3 * len(k)
    separation, grad_i, grad_j = separation
    slope = _soft_hinge(problem.margin - separation, problem.margin)[1]
    active = np.flatnonzero(slope > 0.0)
    scale = (-problem.crossing * slope[active])[:, None]
    for disks, grad in ((problem.pairs[active, 0], grad_i[active]), (problem.pairs[active, 1], grad_j[active])):
        add(row + active, disks, np.einsum("pk,pkc->pc", scale * grad, derivative[disks])[:, None, :])
    row += len(problem.pairs)
    return scipy.sparse.csr_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(row, 2 * len(free))
    )


def _levenberg_marquardt(problem: _Problem, max_evaluations: int) -> tuple[np.ndarray, int]:
    """Minimise the sum of squared residuals over the chart unknowns; tangents (N, 3), evaluations.

    Levenberg-Marquardt with Nielsen's damping update and a sparse direct solve of the normal
    equations: ``J^T J`` is block-banded (each disk is coupled only to disks within reach), so
    one sparse factorisation per step is cheap, and unlike an iterative trust-region solver it
    is unaffected by the stiffness of the second differences.
    """
    x = np.zeros(2 * len(problem.free))
    n, derivative = _tangents_of(problem, x)
    residuals, separation = _residuals(problem, n)
    cost = float(residuals @ residuals)
    jacobian = _jacobian(problem, derivative, separation)
    evaluations, damping, growth = 1, None, 2.0
    history = [cost]
    while evaluations < max_evaluations:
        gradient = jacobian.T @ residuals
        if np.abs(gradient).max() <= 1e-12 * max(cost, 1.0):
            break
        normal = (jacobian.T @ jacobian).tocsc()
        diagonal = normal.diagonal()
        if damping is None:
            damping = 1e-3 * diagonal.max()
        normal.setdiag(diagonal + damping)
        step = scipy.sparse.linalg.spsolve(normal, -gradient)
        trial_n, trial_derivative = _tangents_of(problem, x + step)
        trial_residuals, trial_separation = _residuals(problem, trial_n)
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
        x, n, residuals, cost = x + step, trial_n, trial_residuals, trial_cost
        history.append(cost)
        window = history[-1 - _STALL_STEPS :]
        if len(window) > _STALL_STEPS and window[-1] >= (1.0 - _RELATIVE_TOLERANCE) * window[0]:
            break  # the last few steps together gained too little: a minimum, closely enough
        damping *= max(1.0 / 3.0, 1.0 - (2.0 * gain - 1.0) ** 3)
        growth = 2.0
        jacobian = _jacobian(problem, trial_derivative, trial_separation)
    return n, evaluations


def _optimise_tangents(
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
    for factor in _WEIGHT_SCHEDULE:
        weight = factor * config.crossing_weight
        problem = _make_problem(canal, radii, reference, tangents, fixed, config, weight, extra)
        tangents, used = _levenberg_marquardt(problem, config.max_iterations)
        evaluations += used
        if factor >= 1.0:
            crossing = _crossing_pairs(canal.s, canal.centers, tangents, radii)
            if len(crossing) == 0:
                break
            extra = np.unique(np.vstack([extra, crossing]), axis=0)
    return tangents, evaluations


# --------------------------------------------------------------------------- last resort
def _clearing_radii(
    canal: Canal, tangents: np.ndarray, radii: np.ndarray, pairs: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Per crossing pair (P, 2): the disk to shrink (P,) and a radius (P,) at which it clears.

    A disk no longer meets the other's plane once its radius is below the distance from its
    centre to the planes' common line, ``|D . n_other| / sin``; of the two disks, the one that
    loses the smaller fraction of its radius is chosen. Parallel coplanar disks clear once
    their radii sum to less than ``|D|``.
    """
    i, j = pairs[:, 0], pairs[:, 1]
    d = canal.centers[j] - canal.centers[i]
    sine = np.linalg.norm(np.cross(tangents[i], tangents[j]), axis=1)
    safe = np.maximum(sine, _PARALLEL)
    h_i = np.abs(np.einsum("ij,ij->i", d, tangents[j])) / safe
    h_j = np.abs(np.einsum("ij,ij->i", d, tangents[i])) / safe
    shrink_i = h_i / radii[i] >= h_j / radii[j]
    disk = np.where(shrink_i, i, j)
    bound = np.where(shrink_i, h_i, h_j)
    parallel = sine < _PARALLEL
    ratio = np.linalg.norm(d, axis=1) / (radii[i] + radii[j])
    bound = np.where(parallel, ratio * radii[disk], bound)
    return disk, _RADIUS_SAFETY * bound


def _lower_radii(canal: Canal, tangents: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """Radii (N,) lowered until no pair within reach crosses, changing by at most
    :data:`_RADIUS_SLOPE` metres per metre of arc length where they were lowered.

    Each round lowers the disks of the remaining crossing pairs to where they clear, then
    takes the largest profile below those bounds with that slope (an exact lower envelope,
    computed in one forward and one backward sweep). Lowering a disk never creates a crossing.
    """
    floor = _RADIUS_FLOOR * float(np.median(canal.radii))
    for _ in range(_RADIUS_ROUNDS):
        pairs = _crossing_pairs(canal.s, canal.centers, tangents, radii)
        if len(pairs) == 0:
            break
        disk, bound = _clearing_radii(canal, tangents, radii, pairs)
        bounds = np.full(len(radii), np.inf)
        np.minimum.at(bounds, disk, np.maximum(bound, floor))
        radii = np.minimum(radii, _slope_limited(bounds, canal.s, _RADIUS_SLOPE))
    return radii


def _slope_limited(bounds: np.ndarray, s: np.ndarray, slope: float) -> np.ndarray:
    """The largest profile (N,) below ``bounds`` (N,) whose slope in ``s`` is at most ``slope``.

    ``out_k = min_j (b_j + slope |s_k - s_j|)``, split into ``j <= k`` and ``j >= k``, each a
    running minimum.
    """
    behind = np.minimum.accumulate(bounds - slope * s) + slope * s
    ahead = np.minimum.accumulate((bounds + slope * s)[::-1])[::-1] - slope * s
    return np.minimum(behind, ahead)


# --------------------------------------------------------------------------------- axes
def _snapped_axes(
    canal: Canal,
    tangents: np.ndarray,
    ends: tuple[SnappedEnd, SnappedEnd],
    counts: tuple[int, int],
    bands: tuple[float, float],
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Correction axes of the new tangents, snapped on the aligned ends, faded in between.

    Each aligned end gets one frame, chosen next to the computed axes of its innermost disk:
    on a vertical disk the axis nearer to world z becomes exactly ``±z`` and the other the
    exact horizontal ``±(z x T)``; on a horizontal disk both lose their z component. The
    rotation about the tangent that the snap applies at the innermost disk fades to zero over
    the transition, so neighbouring axes stay continuous.
    """
    x_axes, y_axes, handedness = correction_axes(tangents, canal.config.axis_window)
    x_axes, y_axes = x_axes.copy(), y_axes.copy()
    handedness = handedness.copy()
    masks = _end_masks(canal.n_disks, counts)
    weights = _transition_weights(canal.s, counts, bands)
    for position, (end, mask, weight) in enumerate(zip(ends, masks, weights)):
        indices = np.flatnonzero(mask)
        inner = indices[-1] if position == 0 else indices[0]
        tangent = np.array(end.tangent)
        x_snap, y_snap = _snap_frame(x_axes[inner], y_axes[inner], tangent, end.kind)
        angle = math.atan2(float(np.cross(x_axes[inner], x_snap) @ tangent), float(x_axes[inner] @ x_snap))
        x_axes[mask], y_axes[mask] = x_snap, y_snap
        handedness[mask] = 1 if np.cross(x_snap, y_snap) @ tangent > 0.0 else -1
        fade = (weight > 0.0) & ~mask
        x_axes[fade] = _rotate_about(x_axes[fade], tangents[fade], angle * weight[fade])
        y_axes[fade] = _rotate_about(y_axes[fade], tangents[fade], angle * weight[fade])
    return x_axes, y_axes, handedness


def _snap_frame(x: np.ndarray, y: np.ndarray, tangent: np.ndarray, kind: EndKind) -> tuple[np.ndarray, np.ndarray]:
    """The snapped axes (3,), (3,) nearest to ``x``, ``y`` on a disk of aligned ``tangent``."""
    if kind == "horizontal-disk":
        x_snap = normalize(np.array([x[0], x[1], 0.0]))
        sign = 1.0 if np.cross(x, y) @ tangent > 0.0 else -1.0
        return x_snap, sign * np.cross(tangent, x_snap)
    up = WORLD_Z
    across = normalize(np.array([-tangent[1], tangent[0], 0.0]))  # z x T, exactly horizontal
    if abs(x @ up) >= abs(y @ up):
        return _signed(up, x), _signed(across, y)
    return _signed(across, x), _signed(up, y)


def _signed(axis: np.ndarray, like: np.ndarray) -> np.ndarray:
    return axis.copy() if axis @ like >= 0.0 else -axis


def _rotate_about(vectors: np.ndarray, axes: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """Rotate vectors (K, 3) orthogonal to unit axes (K, 3) by angles (K,) (right hand)."""
    cos, sin = np.cos(angles)[:, None], np.sin(angles)[:, None]
    return cos * vectors + sin * np.cross(axes, vectors)


# ------------------------------------------------------------------------------ public
def smooth_canal(canal: Canal, config: SmoothingConfig | None = None) -> SmoothingResult:
    """Align the ends of a canal with the horizontal and vertical and remove crossing disks.

    Parameters
    ----------
    canal : Canal
        The canal to smooth; it is not modified.
    config : SmoothingConfig, optional
        Smoothing settings; the defaults work.

    Returns
    -------
    SmoothingResult
        The smoothed canal (centres, orientations and gripper unchanged; tangents, correction
        axes and, as a last resort, radii changed) and what was done. The canal's provenance
        holds ``"disk_intersections": [before, after]`` and ``"smoothing"``.
    """
    config = config or SmoothingConfig()
    before = disk_intersections(canal)
    window = min(config.end_window, canal.n_disks)
    ends = (
        classify_end(canal.tangents[:window], canal.centers[:window], config.vertical_threshold),
        classify_end(canal.tangents[-window:], canal.centers[-window:], config.vertical_threshold),
    )
    reference, fixed, aligned, bands = _reference_tangents(canal.tangents, canal.s, canal.spacing, ends, config)
    radii = np.array(canal.radii, dtype=float)
    tangents, evaluations = _optimise_tangents(canal, radii, reference, fixed, config)
    tangents[fixed] = reference[fixed]  # exact, whatever round-off the optimiser had
    if config.reduce_radius:
        radii = _lower_radii(canal, tangents, radii)
    x_axes, y_axes, handedness = _snapped_axes(canal, tangents, ends, aligned, bands)
    after = len(_crossing_pairs(canal.s, canal.centers, tangents, radii))
    reduced = int(np.count_nonzero(radii < canal.radii))
    change = float(np.max(np.arccos(np.clip(np.einsum("ij,ij->i", tangents, canal.tangents), -1.0, 1.0))))
    record = {
        "end_kinds": [ends[0].kind, ends[1].kind],
        "aligned_tangents": [list(ends[0].tangent), list(ends[1].tangent)],
        "aligned_disks": list(aligned),
        "transition_lengths_m": list(bands),
        "radius_reduced_disks": reduced,
        "smallest_radius_ratio": float(np.min(radii / canal.radii)),
        "max_tangent_change_rad": change,
        "optimiser_evaluations": evaluations,
        "config": config_to_dict(config),
    }
    smoothed = dataclasses.replace(
        canal,
        tangents=tangents,
        radii=radii,
        x_axes=x_axes,
        y_axes=y_axes,
        handedness=handedness,
        provenance=dict(canal.provenance, disk_intersections=[before, after], smoothing=record),
    )
    return SmoothingResult(
        canal=smoothed,
        end_kinds=(ends[0].kind, ends[1].kind),
        aligned_disks=aligned,
        intersections_before=before,
        intersections_after=after,
        radius_reduced=reduced,
        max_tangent_change=change,
        evaluations=evaluations,
    )
