"""Correction axes of every disk: the two directions the user moves the robot along.

``x_s`` follows GeoSACS's *global alignment*: world x projected on the disk, slerped towards the
previous disk's ``x_s`` (carried by the smallest rotation between the two disks' normals) as
that projection degrades (weight ``t = angle(world x, projection) /
90°``). ``y_s`` follows its *local alignment*: ``y_s = T x x_s``, its sign kept consistent with
the mean of the previous disks' ``y_s`` in a window.

Two defects of GeoSACS are fixed: every disk's axes, the first included, are unit and
orthogonal to the tangent; and ``x_s`` never jumps. Where the tangent has turned through world x,
the projection points against the previous ``x_s``; its sign is then flipped so the axes stay
continuous, since the ratio rule carries ``(rho, phi)`` in these axes from disk to disk.
"""

from __future__ import annotations

import numba
import numpy as np

from .canal_config import CanalConfig
from .frames import initial_normal

__all__ = ["correction_axes"]


@numba.njit(cache=True)
def _unit(v):
    return v / np.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])


@numba.njit(cache=True)
def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@numba.njit(cache=True)
def _cross(a, b):
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


@numba.njit(cache=True)
def _slerp(a, b, t):
    cos_omega = min(1.0, max(-1.0, _dot(a, b)))
    omega = np.arccos(cos_omega)
    if omega < 1e-9:
        return a.copy()
    s = np.sin(omega)
    return _unit((np.sin((1.0 - t) * omega) / s) * a + (np.sin(t * omega) / s) * b)


@numba.njit(cache=True)
def _carry(vector, t0, t1):
    """``vector`` (unit, orthogonal to ``t0``) turned by the smallest rotation taking t0 to t1.

    Two reflections, across the planes orthogonal to ``t0`` and to ``t0 + t1``, compose to the
    rotation about ``t0 x t1`` by the angle between the tangents: the disk normal turns, and
    nothing twists about it. It depends on the disks alone, so it stays right when smoothing
    tilts disks away from the directrix's chords.
    """
    c = t0 + t1
    c_sq = _dot(c, c)
    if c_sq < 1e-12:  # opposite tangents: no unique smallest rotation; keep the vector
        carried = vector.copy()
    else:
        reflected = vector - 2.0 * _dot(vector, t0) * t0
        carried = reflected - (2.0 / c_sq) * _dot(reflected, c) * c
    carried = carried - _dot(carried, t1) * t1
    return _unit(carried)


@numba.njit(cache=True)
def _global_x_axes(tangents, x0):
    n = tangents.shape[0]
    x_axes = np.empty((n, 3))
    x_axes[0] = x0
    world_x = np.array([1.0, 0.0, 0.0])
    for i in range(1, n):
        # The previous x_s carried onto this disk without twist (always unit and in the disk).
        carried = _carry(x_axes[i - 1], tangents[i - 1], tangents[i])
        t_i = tangents[i]
        projection = world_x - _dot(world_x, t_i) * t_i
        length = np.sqrt(_dot(projection, projection))
        if length < 1e-9:
            x_axes[i] = carried
            continue
        projection = projection / length
        if _dot(projection, carried) < 0.0:
            projection = -projection
        weight = np.arccos(min(1.0, length)) / (0.5 * np.pi)
        x = _slerp(projection, carried, weight)
        x = x - _dot(x, t_i) * t_i
        x_axes[i] = _unit(x)
    return x_axes


@numba.njit(cache=True)
def _windowed_y_axes(tangents, x_axes, window):
    n = tangents.shape[0]
    y_axes = np.empty((n, 3))
    for i in range(n):
        y = _cross(tangents[i], x_axes[i])
        y = _unit(y)
        if i > 0:
            start = max(0, i - window)
            mean = np.zeros(3)
            for j in range(start, i):
                mean += y_axes[j]
            if _dot(y, mean) < 0.0:
                y = -y
        y_axes[i] = y
    return y_axes


def correction_axes(tangents: np.ndarray, window: int = CanalConfig.axis_window) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Correction axes ``x_s``, ``y_s`` of every disk.

    Parameters
    ----------
    tangents : ndarray, shape (N, 3)
        Unit disk normals (the directrix's tangents, or the smoothed ones), in order along the
        canal.
    window : int
        Number of previous disks whose mean ``y_s`` fixes the sign of the next one.

    Returns
    -------
    x_axes, y_axes : ndarray, shape (N, 3)
        Unit vectors orthogonal to the tangent and to each other.
    handedness : ndarray, shape (N,)
        ``+1`` where ``(x_s, y_s, T)`` is right-handed (``x_s x y_s = T``), ``-1`` where the
        window flipped ``y_s``.
    """
    tangents = np.ascontiguousarray(tangents, dtype=float)
    x0 = initial_normal(tangents[0])
    x_axes = _global_x_axes(tangents, x0)
    y_axes = _windowed_y_axes(tangents, x_axes, int(window))
    handedness = np.sign(np.einsum("ij,ij->i", np.cross(x_axes, y_axes), tangents)).astype(np.int8)
    return x_axes, y_axes, handedness
