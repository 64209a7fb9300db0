"""The user's view frame: where the user is and which way is right and forward for them."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from ...errors import ConfigError, brief, type_error
from ...typed_config import is_number
from ...vocabulary import VIEW_NAMES
from ..geometry import WORLD_Z, Vector3, dot3, read_only, scale3
from .checks import check_orthogonal, components, horizontal_unit

__all__ = ["VIEW_NAMES", "check_view", "ViewFrame"]



#: Unit vector from the robot base towards the user, for each named view.
_VIEW_SIDES = {
    "front": (1.0, 0.0, 0.0),
    "left": (0.0, 1.0, 0.0),
    "right": (0.0, -1.0, 0.0),
    "rear": (-1.0, 0.0, 0.0),
}


def check_view(view: object, where: str) -> None:
    if not isinstance(view, ViewFrame):
        raise type_error(
            f"view is a {type(view).__name__}, not a ViewFrame",
            where,
            "Pass a ViewFrame, e.g. ViewFrame.front()",
        )


# ------------------------------------------------------------------------------ values
@dataclass(frozen=True, eq=False)
class ViewFrame:
    """Where the user is and which way they face, in world (robot base) coordinates.

    Parameters
    ----------
    origin : array_like, shape (3,)
        The user's position (their eyes, or the chair), metres.
    right : array_like, shape (3,)
        The user's right, a horizontal direction. Normalised; it must equal ``forward x up``
        within :data:`UNIT_TOLERANCE`, and is then stored exactly as ``forward x up``.
    forward : array_like, shape (3,)
        The direction the user faces, horizontal. Normalised.

    Raises
    ------
    ConfigError
        If a vector is not finite, zero, not horizontal, or ``right`` is not orthogonal to
        ``forward`` or points to the user's left.

    Notes
    -----
    ``up`` is world z. The named views place the user around a robot that faces +x, at
    ``distance`` metres from its base and facing it:

    =======  =================  ========  ========
    name     origin             forward   right
    =======  =================  ========  ========
    front    ``(+d, 0, 0)``     -x        +y
    left     ``(0, +d, 0)``     -y        -x
    rear     ``(-d, 0, 0)``     +x        -y
    right    ``(0, -d, 0)``     +y        +x
    =======  =================  ========  ========
    """

    origin: np.ndarray
    right: np.ndarray
    forward: np.ndarray
    _origin: Vector3 = field(init=False, repr=False)
    _right_xy: tuple[float, float] = field(init=False, repr=False)
    _forward_xy: tuple[float, float] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        where = "ViewFrame"
        origin = components(self.origin, "origin", where)
        forward = horizontal_unit(self.forward, "forward", where)
        right = horizontal_unit(self.right, "right", where)
        check_orthogonal(right, forward, "right and forward", where)
        exact_right = (forward[1] + 0.0, -forward[0] + 0.0, 0.0)
        if dot3(right, exact_right) < 0.0:
            raise ConfigError(
                "right points to the user's left",
                where,
                "right must be forward x up (z up): facing -x, right is +y",
            )
        set_field = object.__setattr__
        set_field(self, "origin", read_only(origin))
        set_field(self, "right", read_only(exact_right))
        set_field(self, "forward", read_only(forward))
        set_field(self, "_origin", origin)
        set_field(self, "_right_xy", exact_right[:2])
        set_field(self, "_forward_xy", forward[:2])

    @property
    def up(self) -> np.ndarray:
        """World z, shape (3,)."""
        return WORLD_Z.copy()

    @classmethod
    def from_forward(cls, origin: ArrayLike, forward: ArrayLike) -> ViewFrame:
        """The view frame of a user at ``origin`` facing the horizontal direction ``forward``.

        ``right`` is computed as ``forward x up``.
        """
        f = horizontal_unit(forward, "forward", "ViewFrame.from_forward")
        return cls(origin, (f[1], -f[0], 0.0), f)

    @classmethod
    def from_name(cls, name: str, distance: float = 1.0) -> ViewFrame:
        """A user on one side of the robot, facing it.

        Parameters
        ----------
        name : {"front", "left", "right", "rear"}
            The user's side, as the robot (facing +x) sees it; case-insensitive.
        distance : float
            Distance of the user from the robot base, metres, > 0.

        Raises
        ------
        ConfigError
            For an unknown name or a distance that is not a positive finite number.
        """
        key = name.strip().lower() if isinstance(name, str) else None
        if key not in _VIEW_SIDES:
            raise ConfigError(f"unknown seat {name!r} for the user", fix=f"Use one of {', '.join(VIEW_NAMES)}")
        if not is_number(distance) or distance <= 0.0:
            raise ConfigError(
                f"the user's distance {brief(distance)} is not a positive number of metres", fix="Give e.g. 1.0"
            )
        side = _VIEW_SIDES[key]
        return cls.from_forward(scale3(side, float(distance)), scale3(side, -1.0))

    @classmethod
    def front(cls, distance: float = 1.0) -> ViewFrame:
        """The user in front of the robot, at ``(distance, 0, 0)``, facing -x."""
        return cls.from_name("front", distance)

    @classmethod
    def left(cls, distance: float = 1.0) -> ViewFrame:
        """The user on the robot's left, at ``(0, distance, 0)``, facing -y."""
        return cls.from_name("left", distance)

    @classmethod
    def right_side(cls, distance: float = 1.0) -> ViewFrame:
        """The user on the robot's right, at ``(0, -distance, 0)``, facing +y.

        Named ``right_side`` because ``right`` is the frame's right-hand direction.
        """
        return cls.from_name("right", distance)

    @classmethod
    def rear(cls, distance: float = 1.0) -> ViewFrame:
        """The user behind the robot, at ``(-distance, 0, 0)``, facing +x."""
        return cls.from_name("rear", distance)
