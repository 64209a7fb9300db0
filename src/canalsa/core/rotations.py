"""Rotations as arrays of unit quaternions, without scipy: the build's own small rotation toolkit.

``canalsa build`` has to answer in about a second, and ``import scipy.spatial.transform`` alone
costs 0.3 to 0.6 s, so the build path uses these few functions instead. Each does the arithmetic
of :class:`scipy.spatial.transform.Rotation` (scipy 1.17, its Cython backend) operation by
operation, so the results are the same to the last bit (``tests/test_rotations.py`` compares them
with hypothesis); the trigonometric functions are the C library's, through :mod:`math`, as
scipy's are.

Quaternions are scalar-last ``(x, y, z, w)``, arrays of shape (N, 4); rotation vectors (N, 3) are
axis times angle, radians.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "quaternions_from_rotvecs",
    "rotvecs_from_quaternions",
    "compose_quaternions",
    "invert_quaternions",
    "normalise_quaternions",
    "rotation_matrices",
    "rotate_vectors",
]

# Below this angle (radians) the conversions use their Taylor series, as scipy does.
_SMALL_ANGLE = 1e-3


def _each(function, values: np.ndarray) -> np.ndarray:
    """``function`` (a :mod:`math` function) of every element of a 1-D array."""
    return np.array([function(v) for v in values.tolist()], dtype=float)


def _norms3(vectors: np.ndarray) -> np.ndarray:
    """Euclidean norms (N,) of vectors (N, 3), summed x, y, z in that order."""
    return np.sqrt(vectors[:, 0] * vectors[:, 0] + vectors[:, 1] * vectors[:, 1] + vectors[:, 2] * vectors[:, 2])


def quaternions_from_rotvecs(rotvecs: np.ndarray) -> np.ndarray:
    """Unit quaternions (N, 4) of rotation vectors (N, 3), radians."""
    rotvecs = np.asarray(rotvecs, dtype=float).reshape(-1, 3)
    angles = _norms3(rotvecs)
    small = angles <= _SMALL_ANGLE
    squared = angles * angles
    halves = angles / 2
    scales = np.where(small, 0.5 - squared / 48 + squared * squared / 3840, 0.0)
    large = ~small
    scales[large] = _each(math.sin, halves[large]) / angles[large]
    quaternions = np.empty((len(rotvecs), 4))
    quaternions[:, :3] = scales[:, None] * rotvecs
    quaternions[:, 3] = _each(math.cos, halves)
    return quaternions


def _canonical(quaternions: np.ndarray) -> np.ndarray:
    """Quaternions (N, 4) with ``w >= 0`` (ties broken on x, then y, then z), as scipy's."""
    x, y, z, w = quaternions.T
    flip = (w < 0) | ((w == 0) & ((x < 0) | ((x == 0) & ((y < 0) | ((y == 0) & (z < 0))))))
    return np.where(flip[:, None], -quaternions, quaternions)


def rotvecs_from_quaternions(quaternions: np.ndarray) -> np.ndarray:
    """Rotation vectors (N, 3), radians, angle in [0, pi], of unit quaternions (N, 4)."""
    quaternions = _canonical(np.asarray(quaternions, dtype=float).reshape(-1, 4))
    sines = _norms3(quaternions[:, :3])
    angles = 2 * np.array([math.atan2(s, w) for s, w in zip(sines.tolist(), quaternions[:, 3].tolist())])
    small = angles <= _SMALL_ANGLE
    squared = angles * angles
    scales = np.where(small, 2 + squared / 12 + 7 * squared * squared / 2880, 0.0)
    large = ~small
    scales[large] = angles[large] / _each(math.sin, angles[large] / 2)
    return scales[:, None] * quaternions[:, :3]


def compose_quaternions(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Products ``p * q`` (N, 4) (rotation ``q`` first, then ``p``); either may have one row.

    Not normalised: scipy's ``Rotation.__mul__`` normalises the product
    (:func:`normalise_quaternions`).
    """
    p, q = np.broadcast_arrays(np.asarray(p, dtype=float).reshape(-1, 4), np.asarray(q, dtype=float).reshape(-1, 4))
    px, py, pz, pw = p.T
    qx, qy, qz, qw = q.T
    product = np.empty(p.shape)
    product[:, 0] = pw * qx + qw * px + (py * qz - pz * qy)
    product[:, 1] = pw * qy + qw * py + (pz * qx - px * qz)
    product[:, 2] = pw * qz + qw * pz + (px * qy - py * qx)
    product[:, 3] = pw * qw - px * qx - py * qy - pz * qz
    return product


def invert_quaternions(quaternions: np.ndarray) -> np.ndarray:
    """Inverse rotations (N, 4) of unit quaternions (N, 4): the conjugates."""
    inverse = np.array(quaternions, dtype=float).reshape(-1, 4)
    inverse[:, :3] *= -1
    return inverse


def normalise_quaternions(quaternions: np.ndarray) -> np.ndarray:
    """Quaternions (N, 4) divided by their norms (none may be zero)."""
    quaternions = np.asarray(quaternions, dtype=float).reshape(-1, 4)
    x, y, z, w = quaternions.T
    norms = np.sqrt((x * x + y * y + z * z) + w * w)
    return quaternions / norms[:, None]


def rotation_matrices(quaternions: np.ndarray) -> np.ndarray:
    """Rotation matrices (N, 3, 3) of unit quaternions (N, 4)."""
    x, y, z, w = np.asarray(quaternions, dtype=float).reshape(-1, 4).T
    x2, y2, z2, w2 = x * x, y * y, z * z, w * w
    xy, zw, xz, yw, yz, xw = x * y, z * w, x * z, y * w, y * z, x * w
    matrices = np.empty((len(x), 3, 3))
    matrices[:, 0, 0] = x2 - y2 - z2 + w2
    matrices[:, 1, 0] = 2 * (xy + zw)
    matrices[:, 2, 0] = 2 * (xz - yw)
    matrices[:, 0, 1] = 2 * (xy - zw)
    matrices[:, 1, 1] = -x2 + y2 - z2 + w2
    matrices[:, 2, 1] = 2 * (yz + xw)
    matrices[:, 0, 2] = 2 * (xz + yw)
    matrices[:, 1, 2] = 2 * (yz - xw)
    matrices[:, 2, 2] = -x2 - y2 + z2 + w2
    return matrices


def rotate_vectors(quaternions: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """Vectors (N, 3) turned by unit quaternions (N, 4), row by row, or all by one quaternion."""
    matrices = rotation_matrices(quaternions)
    vectors = np.asarray(vectors, dtype=float).reshape(-1, 3)
    if len(matrices) == 1:  # scipy's einsum reduces to this product for a single rotation
        return vectors @ matrices[0].T
    return np.einsum("ijk,ik->ij", matrices, vectors)
