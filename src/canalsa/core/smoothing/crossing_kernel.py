"""The crossing test of disk pairs as a numba kernel (the same verdicts as :mod:`.crossings`' numpy).

:func:`~canalsa.core.smoothing.crossings.crossing_pairs_of` uses it where numba is imported
already: for the tens of thousands of pairs within reach of a canal with wide disks it is about
ten times faster than numpy.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from .crossings import PARALLEL_SINE

__all__ = ["pairs_intersect_kernel"]


@numba.njit(cache=True, inline="always")
def _disk_pair_intersects(ca, na, ra, cb, nb, rb) -> bool:
    """:func:`~canalsa.core.smoothing.crossings.disks_intersect` of one pair: centres and unit normals (3,), radii (floats)."""
    d0, d1, d2 = cb[0] - ca[0], cb[1] - ca[1], cb[2] - ca[2]
    u0 = na[1] * nb[2] - na[2] * nb[1]
    u1 = na[2] * nb[0] - na[0] * nb[2]
    u2 = na[0] * nb[1] - na[1] * nb[0]
    sine = math.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
    along_nb = d0 * nb[0] + d1 * nb[1] + d2 * nb[2]  # S * (distance of c_a to L, signed)
    along_na = d0 * na[0] + d1 * na[1] + d2 * na[2]
    if math.sqrt(d0 * d0 + d1 * d1 + d2 * d2) > ra + rb:
        return False
    if sine < PARALLEL_SINE:
        return abs(along_na) <= PARALLEL_SINE * max(ra, rb)
    reach_a = (ra * sine) ** 2 - along_nb * along_nb
    reach_b = (rb * sine) ** 2 - along_na * along_na
    if reach_a < 0.0 or reach_b < 0.0:
        return False
    return abs(d0 * u0 + d1 * u1 + d2 * u2) <= math.sqrt(reach_a) + math.sqrt(reach_b)


@numba.njit(cache=True)
def pairs_intersect_kernel(pairs, centers, normals, radii):
    """:func:`~canalsa.core.smoothing.crossings.disks_intersect` of index pairs (P, 2) of disks, without gathering them first."""
    hit = np.empty(pairs.shape[0], np.bool_)
    for p in range(pairs.shape[0]):
        i, j = pairs[p, 0], pairs[p, 1]
        hit[p] = _disk_pair_intersects(centers[i], normals[i], radii[i], centers[j], normals[j], radii[j])
    return hit
