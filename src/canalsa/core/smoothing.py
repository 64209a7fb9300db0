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
   optimised (Levenberg-Marquardt with analytic, banded normal equations; numba kernels):
   stay close to the reference, keep the tangents smooth (second differences), and
   keep every pair of disks within reach of each other *separated*: one of the two lies
   entirely on its own side of the other's plane, by a clearance of ``crossing_margin`` times
   their distance along the canal. The aligned ends are held fixed, so no pass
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

import numba
import numpy as np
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
# The sine of the angle between two disks is rounded off by this much, sqrt(sin^2 + e^2), so the
# clearance stays smooth where the disks turn parallel (only pairs far from parallel ever meet
# their margin: a disk of radius r clears a neighbour d away until sin ~ d / r).
_SINE_ROUNDING = 1e-3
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
    max_radius_reduction : float
        Largest fraction by which a radius was lowered, ``max(1 - r_out / r_in)``, in [0, 1)
        (0 when none was); ``canalsa build`` prints it with ``radius_reduced``.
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
    max_radius_reduction: float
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
    vectors = [np.asarray(v, dtype=float) for v in (centers_a, normals_a, centers_b, normals_b)]
    radii = [np.asarray(v, dtype=float) for v in (radii_a, radii_b)]
    shape = np.broadcast_shapes(*(v.shape[:-1] for v in vectors), *(r.shape for r in radii))
    ca, na, cb, nb = (np.broadcast_to(v, shape + (3,)).reshape(-1, 3).copy() for v in vectors)
    ra, rb = (np.broadcast_to(r, shape).ravel().copy() for r in radii)
    count = len(ca)
    pairs = np.column_stack([np.arange(count), np.arange(count, 2 * count)])
    centers, normals, radii = np.vstack([ca, cb]), np.vstack([na, nb]), np.concatenate([ra, rb])
    return _pairs_intersect_kernel(pairs, centers, normals, radii).reshape(shape)


@numba.njit(cache=True, inline="always")
def _disk_pair_intersects(ca, na, ra, cb, nb, rb) -> bool:
    """:func:`disks_intersect` of one pair: centres and unit normals (3,), radii (floats)."""
    d0, d1, d2 = cb[0] - ca[0], cb[1] - ca[1], cb[2] - ca[2]
    u0 = na[1] * nb[2] - na[2] * nb[1]
    u1 = na[2] * nb[0] - na[0] * nb[2]
    u2 = na[0] * nb[1] - na[1] * nb[0]
    sine = math.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
    along_nb = d0 * nb[0] + d1 * nb[1] + d2 * nb[2]  # S * (distance of c_a to L, signed)
    along_na = d0 * na[0] + d1 * na[1] + d2 * na[2]
    if math.sqrt(d0 * d0 + d1 * d1 + d2 * d2) > ra + rb:
        return False
    if sine < _PARALLEL:
        return abs(along_na) <= _PARALLEL * max(ra, rb)
    reach_a = (ra * sine) ** 2 - along_nb * along_nb
    reach_b = (rb * sine) ** 2 - along_na * along_na
    if reach_a < 0.0 or reach_b < 0.0:
        return False
    return abs(d0 * u0 + d1 * u1 + d2 * u2) <= math.sqrt(reach_a) + math.sqrt(reach_b)


@numba.njit(cache=True)
def _pairs_intersect_kernel(pairs, centers, normals, radii):
    """:func:`disks_intersect` of index pairs (P, 2) of disks, without gathering them first."""
    hit = np.empty(pairs.shape[0], np.bool_)
    for p in range(pairs.shape[0]):
        i, j = pairs[p, 0], pairs[p, 1]
        hit[p] = _disk_pair_intersects(centers[i], normals[i], radii[i], centers[j], normals[j], radii[j])
    return hit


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
    arrays = (np.ascontiguousarray(v, dtype=float) for v in (centers, tangents, radii))
    return pairs[_pairs_intersect_kernel(pairs, *arrays)]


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
    candidates: np.ndarray | None = None,
) -> _Problem:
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


def _evaluate(problem: _Problem, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, tuple]:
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


def _normal_equations(
    problem: _Problem, derivative: np.ndarray, residuals: np.ndarray, separation: tuple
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


@numba.njit(cache=True)
def _solve_banded_cholesky(band, rhs):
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


def _levenberg_marquardt(problem: _Problem, max_evaluations: int) -> tuple[np.ndarray, int]:
    """Minimise the sum of squared residuals over the chart unknowns; tangents (N, 3), evaluations.

    Levenberg-Marquardt with Nielsen's damping update and a banded Cholesky solve of the normal
    equations: ``J^T J`` is banded (each disk is coupled only to disks within reach, and only
    pairs near their margin couple at all), so one factorisation per step is cheap, and unlike
    an iterative solver it is unaffected by the stiffness of the second differences.
    """
    x = np.zeros(2 * len(problem.free))
    n, derivative, residuals, separation = _evaluate(problem, x)
    cost = float(residuals @ residuals)
    normal, gradient = _normal_equations(problem, derivative, residuals, separation)
    evaluations, damping, growth = 1, None, 2.0
    history = [cost]
    while evaluations < max_evaluations:
        if np.abs(gradient).max() <= 1e-12 * max(cost, 1.0):
            break
        if damping is None:
            damping = 1e-3 * normal[:, -1].max()
        damped = normal.copy()
        damped[:, -1] += damping
        step, solved = _solve_banded_cholesky(damped, -gradient)
        if not solved:  # an overflowing damping: no step can be taken
            break
        trial_n, trial_derivative, trial_residuals, trial_separation = _evaluate(problem, x + step)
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
        normal, gradient = _normal_equations(problem, trial_derivative, residuals, trial_separation)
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
    candidates = _candidate_pairs(canal.s, radii)
    for factor in _WEIGHT_SCHEDULE:
        weight = factor * config.crossing_weight
        problem = _make_problem(canal, radii, reference, tangents, fixed, config, weight, extra, candidates)
        tangents, used = _levenberg_marquardt(problem, config.max_iterations)
        evaluations += used
        if factor >= 1.0:
            crossing = _crossing_pairs(canal.s, canal.centers, tangents, radii)
            if len(crossing) == 0:
                break
            extra = _unique_pairs(np.vstack([extra, crossing]), canal.n_disks)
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
    reduction = float(np.max(1.0 - radii / canal.radii))
    change = float(np.max(np.arccos(np.clip(np.einsum("ij,ij->i", tangents, canal.tangents), -1.0, 1.0))))
    record = {
        "end_kinds": [ends[0].kind, ends[1].kind],
        "aligned_tangents": [list(ends[0].tangent), list(ends[1].tangent)],
        "aligned_disks": list(aligned),
        "transition_lengths_m": list(bands),
        "radius_reduced_disks": reduced,
        "max_radius_reduction": reduction,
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
        max_radius_reduction=reduction,
        max_tangent_change=change,
        evaluations=evaluations,
    )
