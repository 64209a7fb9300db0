"""What a mapping produces on one disk (:class:`MappedAxes`) and what every mapping offers
(:class:`InputMapping`).
"""

from __future__ import annotations

import math
from dataclasses import FrozenInstanceError
from typing import ClassVar, Protocol

import numpy as np
from numpy.typing import ArrayLike

from ...errors import ConfigError
from ..geometry import Vector3, read_only, scale3
from .checks import direction_sign, unit_components
from .view_frame import ViewFrame

__all__ = ["MAPPING_CASES", "VIEW_ALIGNED_MIN_ANGLE", "MappedAxes", "InputMapping"]


#: Values of :attr:`MappedAxes.case`: which rule produced the mapping.
MAPPING_CASES = ("fixed", "horizontal", "vertical-facing", "vertical-sideways", "view-aligned")

#: Smallest angle, radians, between the two directions of :class:`ViewAlignedMapping`. Closer
#: than this, one of them is replaced by the other rotated by 90 degrees in the disk plane.
VIEW_ALIGNED_MIN_ANGLE = math.radians(15.0)


class MappedAxes:
    """The world directions driven by the two stick axes on one disk.

    Full stick right moves the robot along ``d_x * a_x`` and full stick forward along
    ``d_y * a_y``. For the axis-based mappings (``case`` "fixed", "horizontal",
    "vertical-facing", "vertical-sideways") ``a_x`` and ``a_y`` are the disk's two correction
    axes, one each. For the "view-aligned" case they are the user's intended directions
    projected on the disk plane and normalised, with ``d_x = d_y = +1``; they are unit and
    lie in the disk plane but need not be orthogonal (they are at least
    :data:`VIEW_ALIGNED_MIN_ANGLE` apart).

    Immutable: setting an attribute raises :class:`dataclasses.FrozenInstanceError`.

    Parameters
    ----------
    a_x, a_y : array_like, shape (3,)
        Unit directions in world coordinates, read back as read-only arrays.
    d_x, d_y : float
        Signs, +1 or -1.
    case : str
        One of :data:`MAPPING_CASES`: the rule that produced the mapping.

    Raises
    ------
    ConfigError
        For a non-unit or non-finite direction, a sign other than +-1, or an unknown case.

    Notes
    -----
    The controller maps every tick and reads the arrays rarely (for display), so the
    directions are kept as float triples and :attr:`a_x`, :attr:`a_y` are built on first use.
    """

    __slots__ = ("case", "d_x", "d_y", "_x", "_y", "_right", "_forward", "_arrays")

    def __init__(self, a_x: ArrayLike, d_x: float, a_y: ArrayLike, d_y: float, case: str) -> None:
        x = unit_components(a_x, "a_x", "MappedAxes")
        y = unit_components(a_y, "a_y", "MappedAxes")
        d_x = direction_sign(d_x, "d_x")
        d_y = direction_sign(d_y, "d_y")
        if case not in MAPPING_CASES:
            raise ConfigError(f"unknown case {case!r}", "MappedAxes", f"Use one of {list(MAPPING_CASES)}")
        self._store(x, d_x, y, d_y, case)

    @classmethod
    def _of_checked(cls, a_x: Vector3, d_x: float, a_y: Vector3, d_y: float, case: str) -> "MappedAxes":
        """A mapping whose values are checked already: not checked again (it runs every tick).

        For the mappings of this package: ``a_x`` and ``a_y`` are unit float triples (a disk's
        axes from :func:`~canalsa.core.mapping.checks.read_disk_axes`), ``d_x`` and ``d_y``
        are ``1.0`` or ``-1.0`` and ``case`` is one of :data:`MAPPING_CASES`.
        """
        axes = object.__new__(cls)
        axes._store(a_x, d_x, a_y, d_y, case)
        return axes

    def _store(self, a_x: Vector3, d_x: float, a_y: Vector3, d_y: float, case: str) -> None:
        """Set the attributes from checked values (bypassing :meth:`__setattr__`)."""
        set_field = object.__setattr__
        set_field(self, "case", case)
        set_field(self, "d_x", d_x)
        set_field(self, "d_y", d_y)
        set_field(self, "_x", a_x)
        set_field(self, "_y", a_y)
        set_field(self, "_right", scale3(a_x, d_x))
        set_field(self, "_forward", scale3(a_y, d_y))
        set_field(self, "_arrays", None)

    def __setattr__(self, name: str, value: object) -> None:
        raise FrozenInstanceError(f"cannot assign to field {name!r}")

    def __delattr__(self, name: str) -> None:
        raise FrozenInstanceError(f"cannot delete field {name!r}")

    def __repr__(self) -> str:
        return f"MappedAxes(a_x={self.a_x!r}, d_x={self.d_x!r}, a_y={self.a_y!r}, d_y={self.d_y!r}, case={self.case!r})"

    def _read_only_arrays(self) -> tuple[np.ndarray, np.ndarray]:
        if self._arrays is None:
            object.__setattr__(self, "_arrays", (read_only(self._x), read_only(self._y)))
        return self._arrays

    @property
    def a_x(self) -> np.ndarray:
        """Direction driven by stick right (before the sign ``d_x``), read-only, shape (3,)."""
        return self._read_only_arrays()[0]

    @property
    def a_y(self) -> np.ndarray:
        """Direction driven by stick forward (before the sign ``d_y``), read-only, shape (3,)."""
        return self._read_only_arrays()[1]

    @property
    def right_components(self) -> Vector3:
        """:attr:`right_direction` as a float triple (no array is built)."""
        return self._right

    @property
    def forward_components(self) -> Vector3:
        """:attr:`forward_direction` as a float triple (no array is built)."""
        return self._forward

    @property
    def right_direction(self) -> np.ndarray:
        """World direction of full stick right, ``d_x * a_x``, shape (3,)."""
        return np.array(self._right)

    @property
    def forward_direction(self) -> np.ndarray:
        """World direction of full stick forward, ``d_y * a_y``, shape (3,)."""
        return np.array(self._forward)

    def displacement(self, jx: float, jy: float) -> np.ndarray:
        """Direction of motion for one stick position: ``jx d_x a_x + jy d_y a_y``.

        Parameters
        ----------
        jx, jy : float
            Stick right and stick forward, each in [-1, 1] (not clipped here).

        Returns
        -------
        ndarray, shape (3,)
            World vector, unit-free: the controller scales it by the correction speed.

        Raises
        ------
        ConfigError
            If ``jx`` or ``jy`` is not finite.
        """
        if not (math.isfinite(jx) and math.isfinite(jy)):
            raise ConfigError(f"stick value ({jx}, {jy}) is not finite", "MappedAxes.displacement")
        r, f = self._right, self._forward
        return np.array((jx * r[0] + jy * f[0], jx * r[1] + jy * f[1], jx * r[2] + jy * f[2]))

    def displacements(self, jx: ArrayLike, jy: ArrayLike) -> np.ndarray:
        """Vectorised :meth:`displacement` for many stick positions.

        Parameters
        ----------
        jx, jy : array_like, shape (...)
            Stick values, broadcastable against each other.

        Returns
        -------
        ndarray, shape (..., 3)
        """
        jx = np.asarray(jx, dtype=float)
        jy = np.asarray(jy, dtype=float)
        if not (np.isfinite(jx).all() and np.isfinite(jy).all()):
            raise ConfigError("stick values contain NaN or inf", "MappedAxes.displacements")
        return jx[..., None] * np.array(self._right) + jy[..., None] * np.array(self._forward)


# ------------------------------------------------------------------------------ mappings
class InputMapping(Protocol):
    """What every input mapping offers the controller."""

    name: ClassVar[str]

    def map(
        self, center: ArrayLike, tangent: ArrayLike, x_axis: ArrayLike, y_axis: ArrayLike, view: ViewFrame
    ) -> MappedAxes:
        """The stick-to-world mapping on the disk ``(center, tangent, x_axis, y_axis)``."""
        ...

    def reset(self) -> None:
        """Forget any state kept between calls (start of a new run)."""
        ...
