"""The paper's dynamic mapping: horizontal, vertical-facing and vertical-sideways disks."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, Literal, NamedTuple

from numpy.typing import ArrayLike

from ...errors import ConfigError, brief, type_error
from ...typed_config import is_number
from ..disk_kinds import FACING_BAND, VERTICAL_BAND
from ..geometry import Vector3
from .checks import components, read_disk_axes, sign_of
from .mapped_axes import MappedAxes
from .view_frame import ViewFrame, check_view

__all__ = ["pair_axes", "DynamicMappingConfig", "DynamicMapping"]


def _band_margin(previously_inside: bool | None, margin: float) -> float:
    """How much to narrow a band: widened when last inside, narrowed when last outside."""
    if previously_inside is None:
        return 0.0
    return -margin if previously_inside else margin


def _inside_band(angle: float, band: tuple[float, float], margin: float) -> bool:
    return band[0] + margin < angle < band[1] - margin


def _choose_swapped(straight: float, swapped: float, previously_swapped: bool | None, ratio: float) -> bool:
    """Whether to pair the stick with the axes swapped (stick x on ``y_s``, stick y on ``x_s``).

    ``straight`` and ``swapped`` are the alignment scores of the two pairings. Without a
    previous pairing the larger wins (a tie keeps the axes straight); with one, the other
    pairing must score ``ratio`` times more to take over.
    """
    if previously_swapped is None:
        return swapped > straight
    if previously_swapped:
        return not straight > ratio * swapped
    return swapped > ratio * straight


def pair_axes(
    right_x: float,
    right_y: float,
    forward_x: float,
    forward_y: float,
    previously_swapped: bool | None,
    ratio: float,
) -> tuple[bool, float, float]:
    """Give each stick axis its own correction axis, by total alignment.

    ``right_x`` is the alignment of the stick-right direction with ``x_s`` (a dot product),
    ``forward_y`` that of stick-forward with ``y_s``, and so on. Returns ``(swapped, d_x, d_y)``.
    """
    swapped = _choose_swapped(
        abs(right_x) + abs(forward_y), abs(right_y) + abs(forward_x), previously_swapped, ratio
    )
    if swapped:
        return True, sign_of(right_y), sign_of(forward_x)
    return False, sign_of(right_x), sign_of(forward_y)


@dataclass(frozen=True)
class DynamicMappingConfig:
    """Settings of :class:`DynamicMapping`.

    Parameters
    ----------
    vertical_band : tuple of 2 floats
        Angles (radians) between the tangent and world z inside which the disk is near-vertical
        (the tangent is near horizontal, so the disk stands up). Default ``(pi/3, 2pi/3)``.
    facing_band : tuple of 2 floats
        Angles (radians) between the user's forward and the ground projection of the disk's
        horizontal-ish axis inside which a near-vertical disk faces the user. Default
        ``(pi/6, 5pi/6)``.
    angle_hysteresis : float
        Margin, radians, in [0, pi/4): a case changes only once the angle is this far past the
        threshold. It also applies to the 45-degree choice of which correction axis each stick
        axis drives. Default 5 degrees.
    side_hysteresis : float
        Margin, metres, >= 0, on the side (left or right of the user) of a sideways disk.
        Default 0.02 m.
    reference : {"base", "user"}
        Point from which a sideways disk's side is judged: the robot base (world origin, as in
        the paper) or the view frame's origin.

    Raises
    ------
    ConfigError
        For values out of range: each band must satisfy
        ``0 < low - margin``, ``low + margin < high - margin`` and ``high + margin < pi``.
    """

    vertical_band: tuple[float, float] = VERTICAL_BAND
    facing_band: tuple[float, float] = FACING_BAND
    angle_hysteresis: float = math.radians(5.0)
    side_hysteresis: float = 0.02
    reference: Literal["base", "user"] = "base"

    def __post_init__(self) -> None:
        where = "DynamicMappingConfig"
        margin = self._number(self.angle_hysteresis, "angle_hysteresis")
        if not 0.0 <= margin < math.pi / 4.0:
            raise ConfigError(
                f"angle_hysteresis = {math.degrees(margin):.3g} deg is outside [0, 45) deg", where, "Use e.g. 5 deg"
            )
        side = self._number(self.side_hysteresis, "side_hysteresis")
        if side < 0.0:
            raise ConfigError(f"side_hysteresis = {side} m is negative", where, "Use e.g. 0.02 m")
        if self.reference not in ("base", "user"):
            raise ConfigError(f"reference = {self.reference!r}", where, "Use 'base' or 'user'")
        object.__setattr__(self, "angle_hysteresis", margin)
        object.__setattr__(self, "side_hysteresis", side)
        object.__setattr__(self, "vertical_band", self._band(self.vertical_band, "vertical_band", margin))
        object.__setattr__(self, "facing_band", self._band(self.facing_band, "facing_band", margin))

    @staticmethod
    def _number(value: object, name: str) -> float:
        if not is_number(value):
            raise ConfigError(f"{name} = {brief(value)} is not a finite number", "DynamicMappingConfig")
        return float(value)

    @classmethod
    def _band(cls, value: object, name: str, margin: float) -> tuple[float, float]:
        where = "DynamicMappingConfig"
        if not isinstance(value, (tuple, list)) or len(value) != 2:
            raise ConfigError(f"{name} = {value!r} is not a pair of angles", where, "Pass (low, high) in radians")
        low, high = cls._number(value[0], name), cls._number(value[1], name)
        if not (0.0 < low - margin and low + margin < high - margin and high + margin < math.pi):
            raise ConfigError(
                f"{name} = ({math.degrees(low):.3g}, {math.degrees(high):.3g}) deg does not fit in "
                f"(0, 180) deg with a hysteresis of {math.degrees(margin):.3g} deg on both ends",
                where,
                "Use 0 < low < high < pi radians, further apart than twice angle_hysteresis",
            )
        return (low, high)


class _Decision(NamedTuple):
    """What :class:`DynamicMapping` chose on the last disk, for hysteresis."""

    case: str
    swapped: bool
    left: bool | None


class DynamicMapping:
    """The paper's Dynamic Input Mapping (Algorithm 1), made stable.

    With ``theta`` the angle between the tangent and world z:

    * **near-horizontal disk** (``theta`` outside ``vertical_band``): the correction axes are
      projected on the ground; stick right and stick forward (the view's right and forward)
      each get the axis whose projection they are more aligned with, as a pair (the pairing
      with the larger total alignment wins, so both stick axes never share one axis), and
      the sign of that alignment.
    * **near-vertical disk**: stick forward gets the axis more aligned with world z, signed to
      go up. Stick right gets the other axis, ``A_x``. If the angle between the user's forward
      and ``A_x``'s ground projection is inside ``facing_band`` the disk **faces the user**
      and stick right goes to the user's right. Otherwise the disk **faces sideways**: on the
      user's left, stick right goes forward (away from the user); on the right, back.

    The case, the pairing and the side are remembered: near a threshold the previous choice is
    kept until the angle (or the side distance) is a margin past it. Call :meth:`reset` at the
    start of a new run.

    Parameters
    ----------
    config : DynamicMappingConfig, optional
        Thresholds, margins and the reference point of the side test.
    """

    name: ClassVar[str] = "dynamic"

    def __init__(self, config: DynamicMappingConfig | None = None) -> None:
        if config is None:
            config = DynamicMappingConfig()
        if not isinstance(config, DynamicMappingConfig):
            raise type_error(
                f"config is a {type(config).__name__}", "DynamicMapping", "Pass a DynamicMappingConfig"
            )
        self._config = config
        self._pairing_ratio = math.tan(math.pi / 4.0 + config.angle_hysteresis)
        self._previous: _Decision | None = None

    @property
    def config(self) -> DynamicMappingConfig:
        """The settings this mapping was built with."""
        return self._config

    def reset(self) -> None:
        """Forget the previous case, pairing and side: the next disk is classified afresh."""
        self._previous = None

    def map(
        self, center: ArrayLike, tangent: ArrayLike, x_axis: ArrayLike, y_axis: ArrayLike, view: ViewFrame
    ) -> MappedAxes:
        """Map the stick onto the disk ``(center, tangent, x_axis, y_axis)`` for ``view``.

        Parameters
        ----------
        center : array_like, shape (3,)
            Disk centre, metres.
        tangent, x_axis, y_axis : array_like, shape (3,)
            Unit tangent and unit correction axes, mutually orthogonal.
        view : ViewFrame
            The user's position and facing.

        Returns
        -------
        MappedAxes
            ``a_x``, ``a_y`` are the two correction axes (one each); ``case`` is "horizontal",
            "vertical-facing" or "vertical-sideways".

        Raises
        ------
        ConfigError
            If the disk vectors are not finite, unit and orthogonal, or ``view`` is not a
            :class:`ViewFrame`.
        """
        where = "DynamicMapping.map"
        c = components(center, "center", where)
        t, x, y = read_disk_axes(tangent, x_axis, y_axis, where)
        check_view(view, where)
        previous = self._previous
        if self._is_vertical(t[2], previous):
            decision, d_x, d_y = self._vertical(c, x, y, view, previous)
        else:
            decision, d_x, d_y = self._horizontal(x, y, view, previous)
        self._previous = decision
        if decision.swapped:
            return MappedAxes._of_checked(y, d_x, x, d_y, decision.case)
        return MappedAxes._of_checked(x, d_x, y, d_y, decision.case)

    def _is_vertical(self, tangent_z: float, previous: _Decision | None) -> bool:
        theta = math.acos(max(-1.0, min(1.0, tangent_z)))
        was_vertical = None if previous is None else previous.case != "horizontal"
        margin = _band_margin(was_vertical, self._config.angle_hysteresis)
        return _inside_band(theta, self._config.vertical_band, margin)

    def _horizontal(
        self, x: Vector3, y: Vector3, view: ViewFrame, previous: _Decision | None
    ) -> tuple[_Decision, float, float]:
        (rx, ry), (fx, fy) = view._right_xy, view._forward_xy
        was_swapped = previous.swapped if previous is not None and previous.case == "horizontal" else None
        swapped, d_x, d_y = pair_axes(
            rx * x[0] + ry * x[1],
            rx * y[0] + ry * y[1],
            fx * x[0] + fy * x[1],
            fx * y[0] + fy * y[1],
            was_swapped,
            self._pairing_ratio,
        )
        return _Decision("horizontal", swapped, None), d_x, d_y

    def _vertical(
        self, c: Vector3, x: Vector3, y: Vector3, view: ViewFrame, previous: _Decision | None
    ) -> tuple[_Decision, float, float]:
        config = self._config
        was_vertical = previous is not None and previous.case != "horizontal"
        swapped = _choose_swapped(
            abs(y[2]), abs(x[2]), previous.swapped if was_vertical else None, self._pairing_ratio
        )
        a_x, a_y = (y, x) if swapped else (x, y)
        d_y = sign_of(a_y[2])
        (rx, ry), (fx, fy) = view._right_xy, view._forward_xy
        # Ground projection of a_x in the view's (right, forward) basis.
        along_right = rx * a_x[0] + ry * a_x[1]
        along_forward = fx * a_x[0] + fy * a_x[1]
        angle_to_forward = math.atan2(abs(along_right), along_forward)
        was_facing = previous.case == "vertical-facing" if was_vertical else None
        facing_margin = _band_margin(was_facing, config.angle_hysteresis)
        if _inside_band(angle_to_forward, config.facing_band, facing_margin):
            return _Decision("vertical-facing", swapped, None), sign_of(along_right), d_y
        ox, oy = (0.0, 0.0) if config.reference == "base" else view._origin[:2]
        side = rx * (c[0] - ox) + ry * (c[1] - oy)
        was_left = previous.left if previous is not None and previous.case == "vertical-sideways" else None
        left = self._is_left(side, was_left)
        d_x = sign_of(along_forward) if left else -sign_of(along_forward)
        return _Decision("vertical-sideways", swapped, left), d_x, d_y

    def _is_left(self, side: float, was_left: bool | None) -> bool:
        """Whether a disk at signed distance ``side`` (metres, along the user's right) is on the left."""
        if was_left is None:
            return side < 0.0
        margin = self._config.side_hysteresis
        return side < margin if was_left else side < -margin
