"""What a mapping produces on one disk (:class:`MappedAxes`) and what every mapping offers
(:class:`InputMapping`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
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


@dataclass(frozen=True, eq=False)
class MappedAxes:
    """The world directions driven by the two stick axes on one disk.

    Full stick right moves the robot along ``d_x * a_x`` and full stick forward along
    ``d_y * a_y``. For the axis-based mappings (``case`` "fixed", "horizontal",
    "vertical-facing", "vertical-sideways") ``a_x`` and ``a_y`` are the disk's two correction
    axes, one each. For the "view-aligned" case they are the user's intended directions
    projected on the disk plane and normalised, with ``d_x = d_y = +1``; they are unit and
    lie in the disk plane but need not be orthogonal (they are at least
    :data:`VIEW_ALIGNED_MIN_ANGLE` apart).

    Parameters
    ----------
    a_x, a_y : array_like, shape (3,)
        Unit directions in world coordinates, stored as read-only arrays.
    d_x, d_y : float
        Signs, +1 or -1.
    case : str
        One of :data:`MAPPING_CASES`: the rule that produced the mapping.

    Raises
    ------
    ConfigError
        For a non-unit or non-finite direction, a sign other than +-1, or an unknown case.
    """

    a_x: np.ndarray
    d_x: float
    a_y: np.ndarray
    d_y: float
    case: str
    _right: Vector3 = field(init=False, repr=False)
    _forward: Vector3 = field(init=False, repr=False)

    def __post_init__(self) -> None:
        a_x = unit_components(self.a_x, "a_x", "MappedAxes")
        a_y = unit_components(self.a_y, "a_y", "MappedAxes")
        d_x = direction_sign(self.d_x, "d_x")
        d_y = direction_sign(self.d_y, "d_y")
        if self.case not in MAPPING_CASES:
            raise ConfigError(f"unknown case {self.case!r}", "MappedAxes", f"Use one of {list(MAPPING_CASES)}")
        self._store(a_x, d_x, a_y, d_y)

    @classmethod
    def _of_checked(cls, a_x: Vector3, d_x: float, a_y: Vector3, d_y: float, case: str) -> "MappedAxes":
        """A mapping whose values are checked already: not checked again (it runs every tick).

        For the mappings of this package: ``a_x`` and ``a_y`` are unit float triples (a disk's
        axes from :func:`~canalsa.core.mapping.checks.read_disk_axes`), ``d_x`` and ``d_y``
        are ``1.0`` or ``-1.0`` and ``case`` is one of :data:`MAPPING_CASES`.
        """
        axes = object.__new__(cls)
        object.__setattr__(axes, "case", case)
        axes._store(a_x, d_x, a_y, d_y)
        return axes

    def _store(self, a_x: Vector3, d_x: float, a_y: Vector3, d_y: float) -> None:
        """Set the fields from checked values (the frozen dataclass's way)."""
        set_field = object.__setattr__
        set_field(self, "a_x", read_only(a_x))
        set_field(self, "a_y", read_only(a_y))
        set_field(self, "d_x", d_x)
        set_field(self, "d_y", d_y)
        set_field(self, "_right", scale3(a_x, d_x))
        set_field(self, "_forward", scale3(a_y, d_y))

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
