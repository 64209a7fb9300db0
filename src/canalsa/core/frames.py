"""Rotation-minimising frames along a curve (double reflection).

The frame is transported from disk to disk without twisting about the tangent, so it has no
flips at inflections or along straight segments, unlike the Frenet frame. Method: W. Wang,
B. Jüttler, D. Zheng, Y. Liu, "Computation of rotation minimizing frames", ACM TOG 27(1), 2008.
"""

from __future__ import annotations

import math

import numpy as np

from .geometry import WORLD_X, WORLD_Y, normalize, project_onto_plane

__all__ = ["rotation_minimising_frame", "transport_by_double_reflection", "initial_normal"]


def _reflect(vector: tuple, axis: tuple, axis_sq: float) -> tuple:
    """``vector`` reflected across the plane orthogonal to ``axis`` (``axis_sq = |axis|^2``)."""
    amount = (2.0 / axis_sq) * (axis[0] * vector[0] + axis[1] * vector[1] + axis[2] * vector[2])
    return (vector[0] - amount * axis[0], vector[1] - amount * axis[1], vector[2] - amount * axis[2])


def transport_by_double_reflection(points: np.ndarray, tangents: np.ndarray, vectors0: np.ndarray) -> np.ndarray:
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
    points, tangents = np.asarray(points, dtype=float).tolist(), np.asarray(tangents, dtype=float).tolist()
    out = [tuple(float(v) for v in vectors0)]
    for i in range(len(points) - 1):
        v1 = (points[i + 1][0] - points[i][0], points[i + 1][1] - points[i][1], points[i + 1][2] - points[i][2])
        c1 = v1[0] * v1[0] + v1[1] * v1[1] + v1[2] * v1[2]
        if c1 < 1e-24:
            reflected_r, reflected_t = out[i], tuple(tangents[i])
        else:
            reflected_r, reflected_t = _reflect(out[i], v1, c1), _reflect(tuple(tangents[i]), v1, c1)
        t = tangents[i + 1]
        v2 = (t[0] - reflected_t[0], t[1] - reflected_t[1], t[2] - reflected_t[2])
        c2 = v2[0] * v2[0] + v2[1] * v2[1] + v2[2] * v2[2]
        r = reflected_r if c2 < 1e-24 else _reflect(reflected_r, v2, c2)
        # Remove round-off drift so the frame stays orthonormal to 1e-12.
        along = r[0] * t[0] + r[1] * t[1] + r[2] * t[2]
        r = (r[0] - along * t[0], r[1] - along * t[1], r[2] - along * t[2])
        norm = math.sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2])
        out.append((r[0] / norm, r[1] / norm, r[2] / norm))
    return np.array(out, dtype=float).reshape(-1, 3)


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
