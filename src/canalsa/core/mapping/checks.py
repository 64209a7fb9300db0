"""Checks of the vectors the mappings receive: finite, unit, orthogonal, in plain floats."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from ...errors import ConfigError
from ..geometry import Vector3, dot3

__all__ = [
    "UNIT_TOLERANCE",
    "TINY",
    "sign_of",
    "components",
    "unit_components",
    "check_orthogonal",
    "read_disk_axes",
    "horizontal_unit",
    "direction_sign",
]


#: Tolerance on unit length (``|v.v - 1|``), orthogonality (``|a.b|``) and horizontality
#: (``|v_z|`` of a unit vector) of the vectors given to this module.
UNIT_TOLERANCE = 1e-4

TINY = 1e-9


def sign_of(value: float) -> float:
    """Sign of ``value`` with ``sign(0) = +1``, so that no stick axis is ever dead."""
    return -1.0 if value < 0.0 else 1.0


# ------------------------------------------------------------------------ input checks
def components(vector: ArrayLike, name: str, where: str) -> Vector3:
    """The three finite components of a 3-vector given as a tuple, a list or an array."""
    kind = type(vector)
    if kind is tuple and len(vector) == 3:
        x, y, z = vector
    elif kind is np.ndarray and vector.shape == (3,):
        x, y, z = vector.tolist()
    else:
        try:
            array = np.asarray(vector, dtype=float)
        except (TypeError, ValueError):
            raise ConfigError(f"{name} is not a vector of numbers", where, "Pass 3 numbers") from None
        if array.shape != (3,):
            raise ConfigError(f"{name} has shape {array.shape}", where, "Pass a vector of shape (3,)")
        x, y, z = array.tolist()
    try:
        finite = math.isfinite(x) and math.isfinite(y) and math.isfinite(z)
    except TypeError:
        raise ConfigError(f"{name} = {vector!r} is not a vector of numbers", where, "Pass 3 numbers") from None
    if not finite:
        raise ConfigError(f"{name} = ({x}, {y}, {z}) is not finite", where, "Pass finite numbers")
    return (x, y, z)


def unit_components(vector: ArrayLike, name: str, where: str) -> Vector3:
    v = components(vector, name, where)
    squared = dot3(v, v)
    if not abs(squared - 1.0) <= UNIT_TOLERANCE:
        raise ConfigError(
            f"{name} has length {math.sqrt(squared):.6g}, not 1",
            where,
            "Pass a unit vector (normalise it first)",
        )
    return v


def check_orthogonal(a: Vector3, b: Vector3, names: str, where: str) -> None:
    if not abs(dot3(a, b)) <= UNIT_TOLERANCE:
        angle = math.degrees(math.acos(max(-1.0, min(1.0, dot3(a, b)))))
        raise ConfigError(
            f"{names} are not orthogonal (angle {angle:.3f} deg)",
            where,
            "A disk needs a unit tangent and two unit correction axes orthogonal to it and to each other",
        )


def read_disk_axes(
    tangent: ArrayLike, x_axis: ArrayLike, y_axis: ArrayLike, where: str
) -> tuple[Vector3, Vector3, Vector3]:
    """Checked tangent and correction axes of a disk, as float triples."""
    t = unit_components(tangent, "tangent", where)
    x = unit_components(x_axis, "x_axis", where)
    y = unit_components(y_axis, "y_axis", where)
    check_orthogonal(t, x, "tangent and x_axis", where)
    check_orthogonal(t, y, "tangent and y_axis", where)
    check_orthogonal(x, y, "x_axis and y_axis", where)
    return t, x, y


def horizontal_unit(vector: ArrayLike, name: str, where: str) -> Vector3:
    """A horizontal direction normalised, with its (tolerated) vertical component removed."""
    x, y, z = components(vector, name, where)
    norm = math.sqrt(x * x + y * y + z * z)
    if norm <= TINY:
        raise ConfigError(f"{name} is the zero vector", where, "Pass a horizontal direction")
    if abs(z / norm) > UNIT_TOLERANCE:
        elevation = math.degrees(math.asin(max(-1.0, min(1.0, z / norm))))
        raise ConfigError(
            f"{name} = ({x:.6g}, {y:.6g}, {z:.6g}) is not horizontal ({elevation:.3f} deg from the ground)",
            where,
            "View directions lie in the ground plane (world z is up): set their z component to 0",
        )
    flat = math.hypot(x, y)
    return (x / flat + 0.0, y / flat + 0.0, 0.0)  # + 0.0 turns -0.0 into 0.0


def direction_sign(value: float, name: str) -> float:
    if isinstance(value, bool) or value not in (1.0, -1.0):
        raise ConfigError(f"{name} = {value!r} is not +1 or -1", "MappedAxes", "Pass +1.0 or -1.0")
    return float(value)
