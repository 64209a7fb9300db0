"""Crossing disks: when two disks of a canal intersect, and which pairs can.

Two disks cross when their closed circles share a point; only pairs near enough along the canal
can (:func:`reach_pairs`). :func:`disk_intersections` counts the crossing pairs of a canal
(``canalsa build`` prints it before and after smoothing).
"""

from __future__ import annotations

import numpy as np

from .. import compiled as _compiled
from ..canal import Canal

__all__ = [
    "PARALLEL_SINE",
    "disks_intersect",
    "reach_pairs",
    "crossing_pairs",
    "disk_intersections",
    "crossing_pairs_of",
]


# Smallest |n_i x n_j| treated as non-parallel; below it two disks are parallel.
PARALLEL_SINE = 1e-12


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
    return _pairs_intersect(pairs, centers, normals, radii).reshape(shape)


def _pairs_intersect(pairs: np.ndarray, centers: np.ndarray, normals: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """:func:`disks_intersect` of index pairs (P, 2) of disks: bool (P,).

    Vectorised over the pairs, every quantity computed as one pair's scalar test would
    (component by component, in the same order), so the verdicts equal those of the numba
    kernel (:mod:`.crossing_kernel`), which runs instead where numba is imported already.
    """
    if _compiled.numba_imported():
        from .crossing_kernel import pairs_intersect_kernel

        return pairs_intersect_kernel(pairs, centers, normals, radii)
    i, j = pairs[:, 0], pairs[:, 1]
    ca, na, ra = centers[i], normals[i], radii[i]
    cb, nb, rb = centers[j], normals[j], radii[j]
    d0, d1, d2 = cb[:, 0] - ca[:, 0], cb[:, 1] - ca[:, 1], cb[:, 2] - ca[:, 2]
    u0 = na[:, 1] * nb[:, 2] - na[:, 2] * nb[:, 1]
    u1 = na[:, 2] * nb[:, 0] - na[:, 0] * nb[:, 2]
    u2 = na[:, 0] * nb[:, 1] - na[:, 1] * nb[:, 0]
    sine = np.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
    along_nb = d0 * nb[:, 0] + d1 * nb[:, 1] + d2 * nb[:, 2]  # S * (distance of c_a to L, signed)
    along_na = d0 * na[:, 0] + d1 * na[:, 1] + d2 * na[:, 2]
    near = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2) <= ra + rb
    parallel = sine < PARALLEL_SINE
    coplanar = np.abs(along_na) <= PARALLEL_SINE * np.maximum(ra, rb)
    reach_a = (ra * sine) ** 2 - along_nb * along_nb
    reach_b = (rb * sine) ** 2 - along_na * along_na
    reaching = (reach_a >= 0.0) & (reach_b >= 0.0)
    with np.errstate(invalid="ignore"):  # the square roots of pairs that do not reach L are unused
        overlap = np.abs(d0 * u0 + d1 * u1 + d2 * u2) <= np.sqrt(reach_a) + np.sqrt(reach_b)
    return near & np.where(parallel, coplanar, reaching & overlap)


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
    return crossing_pairs_of(canal.s, canal.centers, canal.tangents, canal.radii)


def disk_intersections(canal: Canal) -> int:
    """Number of pairs of disks within reach of each other that intersect.

    Counted: every pair ``(i, j)`` whose arc-length distance is at most ``r_i + r_j`` (so
    non-adjacent disks too, which cross where the radius is many spacings) and whose closed
    disks share a point (:func:`disks_intersect`). Not counted: disks far apart along the
    canal that meet because the directrix comes back near itself.
    """
    return len(crossing_pairs(canal))


def crossing_pairs_of(s, centers, tangents, radii) -> np.ndarray:
    pairs = reach_pairs(s, radii)
    arrays = (np.ascontiguousarray(v, dtype=float) for v in (centers, tangents, radii))
    return pairs[_pairs_intersect(pairs, *arrays)]
