"""Rotation-minimising frames along a curve (double reflection).

The frame is transported from disk to disk without twisting about the tangent, so it has no
flips at inflections or along straight segments, unlike the Frenet frame. Method: W. Wang,
B. Jüttler, D. Zheng, Y. Liu, "Computation of rotation minimizing frames", ACM TOG 27(1), 2008.
"""

from __future__ import annotations

import numba
import numpy as np

from .geometry import WORLD_X, WORLD_Y, normalize, project_onto_plane

__all__ = ["rotation_minimising_frame", "transport_by_double_reflection", "initial_normal"]


@numba.njit(cache=True)
def _reflect(vector, axis, axis_sq):
    return vector - (2.0 / axis_sq) * (axis[0] * vector[0] + axis[1] * vector[1] + axis[2] * vector[2]) * axis


@numba.njit(cache=True)
def transport_by_double_reflection(points, tangents, vectors0):
    """Transport vectors along a curve with the double-reflection rule.

    Parameters
    ----------
    points : ndarray, shape (N, 3)
        Curve points, metres.
    tangents : ndarray, shape (N, 3)
        Unit tangents at the points.
    vectors0 : ndarray, shape (3,)
        Unit vector orthogonal to ``tangents[0]``.

    Returns
    -------
    ndarray, shape (N, 3)
        ``out[i]`` is unit, orthogonal to ``tangents[i]``, and obtained from ``out[i-1]`` by
        the rotation-minimising transport between the two points.
    """
    n = points.shape[0]
    out = np.empty((n, 3))
    out[0] = vectors0
    for i in range(n - 1):
        v1 = points[i + 1] - points[i]
        c1 = v1[0] * v1[0] + v1[1] * v1[1] + v1[2] * v1[2]
        if c1 < 1e-24:
            reflected_r = out[i].copy()
            reflected_t = tangents[i].copy()
        else:
            reflected_r = _reflect(out[i], v1, c1)
            reflected_t = _reflect(tangents[i], v1, c1)
        v2 = tangents[i + 1] - reflected_t
        c2 = v2[0] * v2[0] + v2[1] * v2[1] + v2[2] * v2[2]
        r = reflected_r if c2 < 1e-24 else _reflect(reflected_r, v2, c2)
        # Remove round-off drift so the frame stays orthonormal to 1e-12.
        t = tangents[i + 1]
        r = r - (r[0] * t[0] + r[1] * t[1] + r[2] * t[2]) * t
        r = r / np.sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2])
        out[i + 1] = r
    return out


def initial_normal(tangent: np.ndarray) -> np.ndarray:
    """A unit vector orthogonal to ``tangent`` (3,): world x projected on the disk, or world y."""
    for axis in (WORLD_X, WORLD_Y):
        candidate = project_onto_plane(axis, tangent)
        if np.linalg.norm(candidate) > 0.3:
            return normalize(candidate)
    raise AssertionError("world x and y cannot both be nearly parallel to a unit tangent")


def rotation_minimising_frame(points: np.ndarray, tangents: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Right-handed rotation-minimising frame ``(normal, binormal, tangent)`` along a curve.

    Parameters
    ----------
    points : ndarray, shape (N, 3)
        Curve points, metres.
    tangents : ndarray, shape (N, 3)
        Unit tangents.

    Returns
    -------
    normals, binormals : ndarray, shape (N, 3)
        Unit vectors with ``normals x binormals = tangents``; orthonormal to round-off.
    """
    points = np.ascontiguousarray(points, dtype=float)
    tangents = np.ascontiguousarray(tangents, dtype=float)
    normals = transport_by_double_reflection(points, tangents, initial_normal(tangents[0]))
    binormals = np.cross(tangents, normals)
    return normals, binormals
