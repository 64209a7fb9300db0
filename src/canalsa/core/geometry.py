"""Small vector and rotation helpers used across canalsa: the one place for them.

* **Arrays**: vectorised over leading axes; vectors are ``(..., 3)``, quaternions ``(..., 4)`` in
  scalar-last order ``(x, y, z, w)`` like :mod:`scipy.spatial.transform`.
* **Plain floats** (names ending in ``3``, and :func:`slerp_quaternion`): one vector as a tuple of
  floats, for the code that runs every control tick (the controller, the input mappings,
  :meth:`~canalsa.core.canal.Canal.disk_at`): on a single 3-vector numpy's call overhead is larger
  than the arithmetic.
* :func:`read_only`: the read-only array copy that frozen values (canals, demonstrations,
  robot states) store.

The disk-by-disk loops of :mod:`canalsa.core.axes` and :mod:`canalsa.core.frames` keep their own
inline arithmetic on tuples, in the order of operations their results are tested against.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = [
    "WORLD_X",
    "WORLD_Y",
    "WORLD_Z",
    "normalize",
    "project_onto_plane",
    "angle_between",
    "slerp_unit_vectors",
    "quaternions_wxyz_to_xyzw",
    "quaternions_xyzw_to_wxyz",
    "make_quaternions_continuous",
    "arc_length",
    "any_perpendicular",
    "read_only",
    "Vector3",
    "dot3",
    "cross3",
    "scale3",
    "unit3",
    "in_plane3",
    "any_perpendicular3",
    "slerp3",
    "slerp_quaternion",
]

WORLD_X = np.array([1.0, 0.0, 0.0])
WORLD_Y = np.array([0.0, 1.0, 0.0])
WORLD_Z = np.array([0.0, 0.0, 1.0])

_TINY = 1e-12


def normalize(vectors: np.ndarray) -> np.ndarray:
    """Scale vectors to unit length along the last axis.

    Parameters
    ----------
    vectors : ndarray, shape (..., D)

    Returns
    -------
    ndarray, shape (..., D)
        Unit vectors; a zero vector stays zero (callers check norms where that matters).
    """
    vectors = np.asarray(vectors, dtype=float)
    norms = np.linalg.norm(vectors, axis=-1, keepdims=True)
    return np.divide(vectors, norms, out=np.zeros_like(vectors), where=norms > _TINY)


def project_onto_plane(vectors: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """Remove the component of ``vectors`` along unit ``normals``.

    Parameters
    ----------
    vectors : ndarray, shape (..., 3)
    normals : ndarray, shape (..., 3)
        Unit plane normals, broadcastable against ``vectors``.

    Returns
    -------
    ndarray, shape (..., 3)
        ``v - (v . n) n`` (not normalised).
    """
    vectors = np.asarray(vectors, dtype=float)
    normals = np.asarray(normals, dtype=float)
    return vectors - np.sum(vectors * normals, axis=-1, keepdims=True) * normals


def angle_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Angle in radians, in [0, pi], between vectors ``a`` and ``b`` (shape (..., 3)).

    Uses ``atan2(|a x b|, a . b)``, which stays accurate for nearly parallel vectors.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    return np.arctan2(np.linalg.norm(np.cross(a, b), axis=-1), np.sum(a * b, axis=-1))


def any_perpendicular(vectors: np.ndarray) -> np.ndarray:
    """Unit vectors (..., 3) orthogonal to unit ``vectors``: each crossed with its least aligned world axis."""
    axes = np.eye(3)[np.argmin(np.abs(vectors), axis=-1)]
    return normalize(np.cross(vectors, axes))


def slerp_unit_vectors(a: np.ndarray, b: np.ndarray, t: np.ndarray | float) -> np.ndarray:
    """Spherical linear interpolation between unit vectors.

    Parameters
    ----------
    a, b : ndarray, shape (..., 3)
        Unit vectors.
    t : float or ndarray, shape (...)
        Interpolation weight; 0 gives ``a``, 1 gives ``b``.

    Returns
    -------
    ndarray, shape (..., 3)
        Unit vectors on the great circle from ``a`` to ``b``. For antipodal inputs, whose great
        circle is not unique, one through a direction perpendicular to ``a`` is used.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    t = np.asarray(t, dtype=float)[..., None]
    omega = angle_between(a, b)[..., None]
    sin_omega = np.sin(omega)
    safe = sin_omega > 1e-9
    denominator = np.where(safe, sin_omega, 1.0)
    wa = np.where(safe, np.sin((1.0 - t) * omega) / denominator, 1.0 - t)
    wb = np.where(safe, np.sin(t * omega) / denominator, t)
    result = normalize(wa * a + wb * b)
    antipodal = ~safe & (np.sum(a * b, axis=-1, keepdims=True) < 0.0)
    if antipodal.any():
        half_turn = np.cos(np.pi * t) * a + np.sin(np.pi * t) * any_perpendicular(a)
        result = np.where(antipodal, half_turn, result)
    return result


def quaternions_wxyz_to_xyzw(quaternions: np.ndarray) -> np.ndarray:
    """Reorder scalar-first ``(w, x, y, z)`` quaternions (GeoSACS, MuJoCo) to scalar-last."""
    return np.roll(np.asarray(quaternions, dtype=float), -1, axis=-1)


def quaternions_xyzw_to_wxyz(quaternions: np.ndarray) -> np.ndarray:
    """Reorder scalar-last quaternions to scalar-first ``(w, x, y, z)``."""
    return np.roll(np.asarray(quaternions, dtype=float), 1, axis=-1)


def make_quaternions_continuous(quaternions: np.ndarray) -> np.ndarray:
    """Flip signs so that consecutive quaternions lie in the same hemisphere.

    ``q`` and ``-q`` are the same rotation; interpolation and averaging need the sign of
    each sample chosen so that ``q[i] . q[i-1] >= 0``.

    Parameters
    ----------
    quaternions : ndarray, shape (T, 4)

    Returns
    -------
    ndarray, shape (T, 4)
    """
    q = np.array(quaternions, dtype=float, copy=True)
    if len(q) < 2:
        return q
    dots = np.sum(q[1:] * q[:-1], axis=1)
    flips = np.cumprod(np.where(dots < 0.0, -1.0, 1.0))
    q[1:] *= flips[:, None]
    return q


def arc_length(points: np.ndarray) -> np.ndarray:
    """Cumulative arc length along a polyline.

    Parameters
    ----------
    points : ndarray, shape (N, 3)

    Returns
    -------
    ndarray, shape (N,)
        ``s[0] = 0`` and ``s[i]`` the length of the polyline up to point ``i``, in metres.
    """
    points = np.asarray(points, dtype=float)
    steps = np.linalg.norm(np.diff(points, axis=0), axis=1)
    return np.concatenate(([0.0], np.cumsum(steps)))


def read_only(values: Any, dtype: Any = float, shape: tuple[int, ...] | None = None) -> np.ndarray:
    """A read-only copy of ``values`` as an array of ``dtype``.

    Raises
    ------
    ValueError
        If ``shape`` is given and the array has another shape.
    """
    array = np.array(values, dtype=dtype, copy=True)
    if shape is not None and array.shape != shape:
        raise ValueError(f"expected an array of shape {shape}, got {array.shape}")
    array.setflags(write=False)
    return array


# ----------------------------------------------------------------------- plain floats
#: One 3-vector as plain floats.
Vector3 = tuple[float, float, float]


def dot3(a: Vector3, b: Vector3) -> float:
    """``a . b``."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross3(a: Vector3, b: Vector3) -> Vector3:
    """``a x b``."""
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def scale3(v: Vector3, factor: float) -> Vector3:
    """``factor v``."""
    return (v[0] * factor, v[1] * factor, v[2] * factor)


def unit3(v: Vector3) -> Vector3:
    """``v`` scaled to unit length; the caller guarantees ``|v| > 0``."""
    return scale3(v, 1.0 / math.sqrt(dot3(v, v)))


def in_plane3(v: Vector3, normal: Vector3) -> Vector3:
    """``v`` minus its component along the unit ``normal`` (not normalised)."""
    d = dot3(v, normal)
    return (v[0] - d * normal[0], v[1] - d * normal[1], v[2] - d * normal[2])


def any_perpendicular3(normal: Vector3) -> Vector3:
    """A unit vector orthogonal to the unit ``normal``, by the rule of :func:`any_perpendicular`."""
    return tuple(any_perpendicular(np.array(normal, dtype=float)).tolist())


def slerp3(a: Vector3, b: Vector3, t: float) -> Vector3:
    """Spherical linear interpolation between unit 3-vectors (``a`` itself when they coincide)."""
    omega = math.acos(max(-1.0, min(1.0, dot3(a, b))))
    if omega < 1e-9:
        return a
    sin_omega = math.sin(omega)
    wa = math.sin((1.0 - t) * omega) / sin_omega
    wb = math.sin(t * omega) / sin_omega
    x, y, z = wa * a[0] + wb * b[0], wa * a[1] + wb * b[1], wa * a[2] + wb * b[2]
    norm = math.sqrt(x * x + y * y + z * z)
    return (x / norm, y / norm, z / norm)


def slerp_quaternion(a: tuple[float, ...], b: tuple[float, ...], t: float) -> tuple[float, float, float, float]:
    """Slerp of unit quaternions ``(x, y, z, w)`` in the same hemisphere, in plain floats."""
    dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]
    omega = math.acos(max(-1.0, min(1.0, dot)))
    if omega < 1e-9:
        return a
    sin_omega = math.sin(omega)
    wa = math.sin((1.0 - t) * omega) / sin_omega
    wb = math.sin(t * omega) / sin_omega
    q = (wa * a[0] + wb * b[0], wa * a[1] + wb * b[1], wa * a[2] + wb * b[2], wa * a[3] + wb * b[3])
    norm = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    return (q[0] / norm, q[1] / norm, q[2] / norm, q[3] / norm)
