"""The last resort of smoothing: lower the radii of the disks that still cross."""

from __future__ import annotations

import numpy as np

from ..canal import Canal
from .crossings import PARALLEL_SINE, crossing_pairs_of

__all__ = ["lower_radii"]


# Lowered radii are kept this fraction below the radius at which the pair would touch.
_RADIUS_SAFETY = 0.98

# Largest slope (m/m) of a lowered radius profile, and its floor (fraction of the median radius).
_RADIUS_SLOPE = 0.5

_RADIUS_FLOOR = 1e-3

_RADIUS_ROUNDS = 20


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
    safe = np.maximum(sine, PARALLEL_SINE)
    h_i = np.abs(np.einsum("ij,ij->i", d, tangents[j])) / safe
    h_j = np.abs(np.einsum("ij,ij->i", d, tangents[i])) / safe
    shrink_i = h_i / radii[i] >= h_j / radii[j]
    disk = np.where(shrink_i, i, j)
    bound = np.where(shrink_i, h_i, h_j)
    parallel = sine < PARALLEL_SINE
    ratio = np.linalg.norm(d, axis=1) / (radii[i] + radii[j])
    bound = np.where(parallel, ratio * radii[disk], bound)
    return disk, _RADIUS_SAFETY * bound


def lower_radii(canal: Canal, tangents: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """Radii (N,) lowered until no pair within reach crosses, changing by at most
    :data:`_RADIUS_SLOPE` metres per metre of arc length where they were lowered.

    Each round lowers the disks of the remaining crossing pairs to where they clear, then
    takes the largest profile below those bounds with that slope (an exact lower envelope,
    computed in one forward and one backward sweep). Lowering a disk never creates a crossing.
    """
    floor = _RADIUS_FLOOR * float(np.median(canal.radii))
    for _ in range(_RADIUS_ROUNDS):
        pairs = crossing_pairs_of(canal.s, canal.centers, tangents, radii)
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
