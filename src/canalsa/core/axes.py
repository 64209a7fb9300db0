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

import math

import numpy as np

from .canal_config import CanalConfig
from .frames import initial_normal

__all__ = ["correction_axes"]

# The axes are carried from disk to disk, one disk after the other: plain floats in Python, a few
# microseconds per disk (numpy's call overhead on 3-vectors would be larger than the arithmetic).
Vector = tuple[float, float, float]


def _dot(a: Vector, b: Vector) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _unit(v: Vector) -> Vector:
    norm = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    return (v[0] / norm, v[1] / norm, v[2] / norm)


def _minus_along(v: Vector, amount: float, direction: Vector) -> Vector:
    """``v - amount * direction``."""
    return (v[0] - amount * direction[0], v[1] - amount * direction[1], v[2] - amount * direction[2])


def _slerp(a: Vector, b: Vector, t: float) -> Vector:
    omega = math.acos(min(1.0, max(-1.0, _dot(a, b))))
    if omega < 1e-9:
        return a
    s = math.sin(omega)
    wa, wb = math.sin((1.0 - t) * omega) / s, math.sin(t * omega) / s
    return _unit((wa * a[0] + wb * b[0], wa * a[1] + wb * b[1], wa * a[2] + wb * b[2]))


def _carry(vector: Vector, t0: Vector, t1: Vector) -> Vector:
    """``vector`` (unit, orthogonal to ``t0``) turned by the smallest rotation taking t0 to t1.

    Two reflections, across the planes orthogonal to ``t0`` and to ``t0 + t1``, compose to the
    rotation about ``t0 x t1`` by the angle between the tangents: the disk normal turns, and
    nothing twists about it. It depends on the disks alone, so it stays right when smoothing
    tilts disks away from the directrix's chords.
    """
    c = (t0[0] + t1[0], t0[1] + t1[1], t0[2] + t1[2])
    c_sq = _dot(c, c)
    if c_sq < 1e-12:  # opposite tangents: no unique smallest rotation; keep the vector
        carried = vector
    else:
        reflected = _minus_along(vector, 2.0 * _dot(vector, t0), t0)
        carried = _minus_along(reflected, (2.0 / c_sq) * _dot(reflected, c), c)
    return _unit(_minus_along(carried, _dot(carried, t1), t1))


def _global_x_axes(tangents: list, x0: Vector) -> list:
    world_x = (1.0, 0.0, 0.0)
    x_axes = [x0]
    for i in range(1, len(tangents)):
        # The previous x_s carried onto this disk without twist (always unit and in the disk).
        carried = _carry(x_axes[i - 1], tangents[i - 1], tangents[i])
        t_i = tangents[i]
        projection = _minus_along(world_x, _dot(world_x, t_i), t_i)
        length = math.sqrt(_dot(projection, projection))
        if length < 1e-9:
            x_axes.append(carried)
            continue
        projection = (projection[0] / length, projection[1] / length, projection[2] / length)
        if _dot(projection, carried) < 0.0:
            projection = (-projection[0], -projection[1], -projection[2])
        weight = math.acos(min(1.0, length)) / (0.5 * math.pi)
        x = _slerp(projection, carried, weight)
        x_axes.append(_unit(_minus_along(x, _dot(x, t_i), t_i)))
    return x_axes


def _windowed_y_axes(tangents: list, x_axes: list, window: int) -> list:
    y_axes = []
    for i, (t, x) in enumerate(zip(tangents, x_axes)):
        y = _unit((t[1] * x[2] - t[2] * x[1], t[2] * x[0] - t[0] * x[2], t[0] * x[1] - t[1] * x[0]))
        if i > 0:
            m0 = m1 = m2 = 0.0
            for previous in y_axes[max(0, i - window) : i]:
                m0, m1, m2 = m0 + previous[0], m1 + previous[1], m2 + previous[2]
            if _dot(y, (m0, m1, m2)) < 0.0:
                y = (-y[0], -y[1], -y[2])
        y_axes.append(y)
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
    rows = [tuple(t) for t in tangents.tolist()]
    x_list = _global_x_axes(rows, tuple(initial_normal(tangents[0]).tolist()))
    x_axes = np.array(x_list, dtype=float).reshape(-1, 3)
    y_axes = np.array(_windowed_y_axes(rows, x_list, int(window)), dtype=float).reshape(-1, 3)
    handedness = np.sign(np.einsum("ij,ij->i", np.cross(x_axes, y_axes), tangents)).astype(np.int8)
    return x_axes, y_axes, handedness
