"""The last resort of smoothing: lower the radii of the disks that still cross or stand too close."""

from __future__ import annotations

import numpy as np

from ..canal import Canal
from .crossings import PARALLEL_SINE, reach_pairs
from .margin import pair_clearances

__all__ = ["lower_radii"]


# Lowered radii are kept this fraction below the radius at which the pair would touch.
_RADIUS_SAFETY = 0.98

# Largest slope (m/m) of a lowered radius profile, and its floor (fraction of the median radius).
_RADIUS_SLOPE = 0.5

_RADIUS_FLOOR = 1e-3

_RADIUS_ROUNDS = 20


# --------------------------------------------------------------------------- last resort
def _clearing_radii(
    canal: Canal, tangents: np.ndarray, radii: np.ndarray, pairs: np.ndarray, margin: float
) -> tuple[np.ndarray, np.ndarray]:
    """Per pair short of the margin (P, 2): the disk to shrink (P,) and a radius (P,) that clears it.

    Lowering ``r_j`` raises ``G_a = D . n_i - r_j S``, lowering ``r_i`` raises ``G_b``
    (:func:`~canalsa.core.smoothing.margin.pair_clearances`); the margin ``m`` is met once
    ``r_j <= (D . n_i - m) / S`` or ``r_i <= (D . n_j - m) / S``. Of the two disks, the one that
    loses the smaller fraction of its radius is chosen. Where neither bound is positive (the
    centres within the margin of each other's planes, which no radius changes), the disk is
    lowered only until the pair no longer crosses: ``|D . n_other| / S``, or for parallel
    coplanar disks until their radii sum to less than ``|D|``.
    """
    i, j = pairs[:, 0], pairs[:, 1]
    g_a, g_b, sine = pair_clearances(canal.centers, tangents, radii, pairs)
    required = margin * (canal.s[j] - canal.s[i])
    safe = np.maximum(sine, PARALLEL_SINE)
    bound_j = (g_a + radii[j] * sine - required) / safe  # D . n_i = g_a + r_j S
    bound_i = (g_b + radii[i] * sine - required) / safe
    shrink_i = bound_i / radii[i] >= bound_j / radii[j]
    disk = np.where(shrink_i, i, j)
    bound = np.where(shrink_i, bound_i, bound_j)
    stuck = (bound <= 0.0) | (sine < PARALLEL_SINE)
    if stuck.any():
        d = canal.centers[j] - canal.centers[i]
        h_i = np.abs(np.einsum("ij,ij->i", d, tangents[j])) / safe
        h_j = np.abs(np.einsum("ij,ij->i", d, tangents[i])) / safe
        crossing_i = h_i / radii[i] >= h_j / radii[j]
        ratio = np.linalg.norm(d, axis=1) / (radii[i] + radii[j])
        crossing_bound = np.where(crossing_i, h_i, h_j)
        crossing_bound = np.where(sine < PARALLEL_SINE, ratio * radii[np.where(crossing_i, i, j)], crossing_bound)
        disk = np.where(stuck, np.where(crossing_i, i, j), disk)
        bound = np.where(stuck, crossing_bound, bound)
    return disk, _RADIUS_SAFETY * bound


def lower_radii(canal: Canal, tangents: np.ndarray, radii: np.ndarray, margin: float) -> np.ndarray:
    """Radii (N,) lowered until every pair within reach clears by ``margin`` (a fraction of its
    distance along the canal), changing by at most :data:`_RADIUS_SLOPE` metres per metre of
    arc length where they were lowered.

    Each round lowers the disks of the pairs still short of the margin to where they meet it
    (:func:`_clearing_radii`), then takes the largest profile below those bounds with that
    slope (an exact lower envelope, computed in one forward and one backward sweep). Lowering a
    disk only raises the clearances of its pairs, so it never creates a crossing or a new
    shortfall; the pairs within reach are those of the radii before lowering.
    """
    floor = _RADIUS_FLOOR * float(np.median(canal.radii))
    pairs = reach_pairs(canal.s, radii)
    for _ in range(_RADIUS_ROUNDS):
        g_a, g_b, _ = pair_clearances(canal.centers, tangents, radii, pairs)
        short = pairs[np.maximum(g_a, g_b) < margin * (canal.s[pairs[:, 1]] - canal.s[pairs[:, 0]])]
        if len(short) == 0:
            break
        disk, bound = _clearing_radii(canal, tangents, radii, short, margin)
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
