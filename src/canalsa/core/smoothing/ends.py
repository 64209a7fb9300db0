"""End snapping: classify each end of a canal and build the reference tangents.

Each end becomes a horizontal disk (its tangent near vertical) or a vertical one; the disks within
``end_fraction`` of the end get the snapped tangent exactly, and a transition band turns the
reference back to the directrix's own tangents (``docs/smoothing.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from ..frames import initial_normal
from ..geometry import normalize
from ..rotations import quaternions_from_rotvecs, rotate_vectors
from .crossings import PARALLEL_SINE
from .smoothing_config import SmoothingConfig

__all__ = ["EndKind", "SnappedEnd", "classify_end", "end_masks", "transition_weights", "reference_tangents"]


EndKind = Literal["horizontal-disk", "vertical-disk"]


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


def end_masks(n: int, counts: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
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
        if sine >= PARALLEL_SINE:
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


def transition_weights(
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


def reference_tangents(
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
    masks = end_masks(len(s), counts)
    for end, turn, mask, weight in zip(ends, turns, masks, transition_weights(s, counts, bands)):
        blend = (weight > 0.0) & ~mask
        reference[blend] = rotate_vectors(quaternions_from_rotvecs(weight[blend, None] * turn), reference[blend])
        reference[mask] = np.array(end.tangent)
        fixed |= mask
    return reference, fixed, counts, bands
