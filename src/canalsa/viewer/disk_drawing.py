"""The canal's disks as the viewer draws them: rings as line segments, filled disks as triangle fans."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from ..core.geometry import quaternions_xyzw_to_wxyz

__all__ = ["UNIT_CIRCLE", "disk_fans", "disk_wxyz", "ring_segments"]

_CIRCLE_POINTS = 48

#: The unit circle in the x-y plane, closed: shape (49, 3).
UNIT_CIRCLE = np.c_[
    np.cos(np.linspace(0.0, 2.0 * np.pi, _CIRCLE_POINTS + 1)),
    np.sin(np.linspace(0.0, 2.0 * np.pi, _CIRCLE_POINTS + 1)),
    np.zeros(_CIRCLE_POINTS + 1),
]


def ring_segments(centers: np.ndarray, x_axes: np.ndarray, y_axes: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """Line segments of circles, one per disk.

    Parameters
    ----------
    centers, x_axes, y_axes : ndarray, shape (K, 3)
        Centres (metres) and two orthonormal in-plane axes of each circle.
    radii : ndarray, shape (K,)
        Radii, metres.

    Returns
    -------
    ndarray, shape (K * 48, 2, 3)
        Start and end point of every segment, metres.
    """
    cos, sin = UNIT_CIRCLE[:, 0], UNIT_CIRCLE[:, 1]
    points = (
        centers[:, None, :]
        + radii[:, None, None] * (cos[None, :, None] * x_axes[:, None, :] + sin[None, :, None] * y_axes[:, None, :])
    )
    return np.stack([points[:, :-1], points[:, 1:]], axis=2).reshape(-1, 2, 3)


def disk_fans(centers: np.ndarray, x_axes: np.ndarray, y_axes: np.ndarray, radii: np.ndarray):
    """Vertices (K * 49, 3) and triangle faces (K * 48, 3) of filled disks (triangle fans)."""
    n = _CIRCLE_POINTS
    rim = ring_segments(centers, x_axes, y_axes, radii)[:, 0].reshape(len(centers), n, 3)
    vertices = np.concatenate([centers[:, None, :], rim], axis=1).reshape(-1, 3)
    first = np.arange(len(centers))[:, None] * (n + 1)
    i = np.arange(n)[None, :]
    faces = np.stack([first + 0 * i, first + 1 + i, first + 1 + (i + 1) % n], axis=-1).reshape(-1, 3)
    return vertices, faces


def disk_wxyz(x_axis, y_axis) -> np.ndarray:
    """Scalar-first quaternion of the frame (x_axis, y_axis, x_axis x y_axis)."""
    x, y = np.asarray(x_axis, dtype=float), np.asarray(y_axis, dtype=float)
    matrix = np.column_stack([x, y, np.cross(x, y)])
    return quaternions_xyzw_to_wxyz(Rotation.from_matrix(matrix).as_quat())
