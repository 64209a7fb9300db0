"""Correction axes of the smoothed tangents, snapped to world directions on the ends."""

from __future__ import annotations

import math

import numpy as np

from ..axes import correction_axes
from ..canal import Canal
from ..geometry import WORLD_Z, normalize
from .ends import EndKind, SnappedEnd, end_masks, transition_weights

__all__ = ["snapped_axes"]


# --------------------------------------------------------------------------------- axes
def snapped_axes(
    canal: Canal,
    tangents: np.ndarray,
    ends: tuple[SnappedEnd, SnappedEnd],
    counts: tuple[int, int],
    bands: tuple[float, float],
    snapped: tuple[int, ...] = (0, 1),
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Correction axes of the new tangents, snapped on the aligned ends, faded in between.

    ``snapped`` selects the ends (0: start, 1: far end) whose axes are snapped.

    Each aligned end gets one frame, chosen next to the computed axes of its innermost disk:
    on a vertical disk the axis nearer to world z becomes exactly ``±z`` and the other the
    exact horizontal ``±(z x T)``; on a horizontal disk both lose their z component. The
    rotation about the tangent that the snap applies at the innermost disk fades to zero over
    the transition, so neighbouring axes stay continuous.
    """
    x_axes, y_axes, handedness = correction_axes(tangents, canal.config.axis_window)
    x_axes, y_axes = x_axes.copy(), y_axes.copy()
    handedness = handedness.copy()
    masks = end_masks(canal.n_disks, counts)
    weights = transition_weights(canal.s, counts, bands)
    for position, (end, mask, weight) in enumerate(zip(ends, masks, weights)):
        if position not in snapped:
            continue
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
