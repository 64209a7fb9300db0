"""Input mappings: which world direction each stick axis drives on the current disk.

While the user pushes the 2-D stick, the controller moves the robot on the disk of the canal at
the current arc length. A disk is given by its centre ``d_s``, unit tangent ``e_T`` and two unit
correction axes ``x_s``, ``y_s`` orthogonal to ``e_T`` and to each other. A mapping turns the disk
and the user's :class:`ViewFrame` into :class:`MappedAxes`: the world direction of "stick right"
(``jx``) and of "stick forward" (``jy``).

* :class:`FixedAxesMapping`: the GeoSACS baseline, stick x along ``x_s`` and stick y along ``y_s``.
* :class:`DynamicMapping`: Algorithm 1 (*Dynamic Input Mapping*) of the paper, with the
  near-vertical labelling taken from the paper's text, the two stick axes always given two distinct
  correction axes, and hysteresis so that neighbouring disks do not flip the mapping.
* :class:`ViewAlignedMapping`: continuous, the user's right and forward-or-up projected on the disk
  plane, without snapping to the correction axes.

:func:`carry_mapping` re-expresses a mapping latched at the start of a correction on another disk.
``docs/mapping.md`` explains the rules and the fixes made to the paper's pseudo-code.

The hot path works on plain floats: numpy calls on (3,) arrays cost about a microsecond each and
the whole controller tick has a 50 microsecond budget. Disks may be given as numpy arrays or as
tuples of floats (as :class:`canalsa.core.canal.Disk` holds them).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar, Literal, NamedTuple, Protocol

import numpy as np
from numpy.typing import ArrayLike

from ..typed_config import config_from_mapping
from ..errors import ConfigError, type_error
from .disk_kinds import FACING_BAND, VERTICAL_BAND
from .geometry import WORLD_Z, Vector3, any_perpendicular3, cross3, dot3, in_plane3, read_only, scale3, unit3

__all__ = [
    "MAPPING_NAMES",
    "MAPPING_CASES",
    "VIEW_NAMES",
    "UNIT_TOLERANCE",
    "VIEW_ALIGNED_MIN_ANGLE",
    "ViewFrame",
    "MappedAxes",
    "InputMapping",
    "FixedAxesMapping",
    "DynamicMappingConfig",
    "DynamicMapping",
    "ViewAlignedMapping",
    "carry_mapping",
    "mapping_from_name",
]

#: Names accepted by :func:`mapping_from_name`.
MAPPING_NAMES = ("fixed", "dynamic", "view-aligned")

#: Values of :attr:`MappedAxes.case`: which rule produced the mapping.
MAPPING_CASES = ("fixed", "horizontal", "vertical-facing", "vertical-sideways", "view-aligned")

#: Names accepted by :meth:`ViewFrame.from_name`: where the user sits around the robot.
VIEW_NAMES = ("front", "left", "right", "rear")

#: Tolerance on unit length (``|v.v - 1|``), orthogonality (``|a.b|``) and horizontality
#: (``|v_z|`` of a unit vector) of the vectors given to this module.
UNIT_TOLERANCE = 1e-4

#: Smallest angle, radians, between the two directions of :class:`ViewAlignedMapping`. Closer
#: than this, one of them is replaced by the other rotated by 90 degrees in the disk plane.
VIEW_ALIGNED_MIN_ANGLE = math.radians(15.0)

_MIN_SINE = math.sin(VIEW_ALIGNED_MIN_ANGLE)
_TINY = 1e-9
#: Shorter projections on a disk plane have no reliable direction (rounding is ~1e-16).
_MIN_PROJECTION = 1e-6

#: A unit intended direction whose projection on the disk is shorter than this (it makes more
#: than ~78 degrees with the disk) gives no usable direction of its own.
_SHORT_PROJECTION = 0.2

#: Unit vector from the robot base towards the user, for each named view.
_VIEW_SIDES = {
    "front": (1.0, 0.0, 0.0),
    "left": (0.0, 1.0, 0.0),
    "right": (0.0, -1.0, 0.0),
    "rear": (-1.0, 0.0, 0.0),
}


def _sign(value: float) -> float:
    """Sign of ``value`` with ``sign(0) = +1``, so that no stick axis is ever dead."""
    return -1.0 if value < 0.0 else 1.0


# ------------------------------------------------------------------------ input checks
def _components(vector: ArrayLike, name: str, where: str) -> Vector3:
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


def _unit_components(vector: ArrayLike, name: str, where: str) -> Vector3:
    v = _components(vector, name, where)
    squared = dot3(v, v)
    if not abs(squared - 1.0) <= UNIT_TOLERANCE:
        raise ConfigError(
            f"{name} has length {math.sqrt(squared):.6g}, not 1",
            where,
            "Pass a unit vector (normalise it first)",
        )
    return v


def _check_orthogonal(a: Vector3, b: Vector3, names: str, where: str) -> None:
    if not abs(dot3(a, b)) <= UNIT_TOLERANCE:
        angle = math.degrees(math.acos(max(-1.0, min(1.0, dot3(a, b)))))
        raise ConfigError(
            f"{names} are not orthogonal (angle {angle:.3f} deg)",
            where,
            "A disk needs a unit tangent and two unit correction axes orthogonal to it and to each other",
        )


def _read_disk_axes(
    tangent: ArrayLike, x_axis: ArrayLike, y_axis: ArrayLike, where: str
) -> tuple[Vector3, Vector3, Vector3]:
    """Checked tangent and correction axes of a disk, as float triples."""
    t = _unit_components(tangent, "tangent", where)
    x = _unit_components(x_axis, "x_axis", where)
    y = _unit_components(y_axis, "y_axis", where)
    _check_orthogonal(t, x, "tangent and x_axis", where)
    _check_orthogonal(t, y, "tangent and y_axis", where)
    _check_orthogonal(x, y, "x_axis and y_axis", where)
    return t, x, y


def _check_view(view: object, where: str) -> None:
    if not isinstance(view, ViewFrame):
        raise type_error(
            f"view is a {type(view).__name__}, not a ViewFrame",
            where,
            "Pass a ViewFrame, e.g. ViewFrame.front()",
        )


def _horizontal_unit(vector: ArrayLike, name: str, where: str) -> Vector3:
    """A horizontal direction normalised, with its (tolerated) vertical component removed."""
    x, y, z = _components(vector, name, where)
    norm = math.sqrt(x * x + y * y + z * z)
    if norm <= _TINY:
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
        origin = _components(self.origin, "origin", where)
        forward = _horizontal_unit(self.forward, "forward", where)
        right = _horizontal_unit(self.right, "right", where)
        _check_orthogonal(right, forward, "right and forward", where)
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
        f = _horizontal_unit(forward, "forward", "ViewFrame.from_forward")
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
            raise ConfigError(f"unknown view {name!r}", "ViewFrame.from_name", f"Use one of {list(VIEW_NAMES)}")
        if isinstance(distance, bool) or not isinstance(distance, (int, float)) or not 0.0 < distance < math.inf:
            raise ConfigError(
                f"distance {distance!r} is not a positive number of metres", "ViewFrame.from_name", "Pass e.g. 1.0"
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


def _direction_sign(value: float, name: str) -> float:
    if isinstance(value, bool) or value not in (1.0, -1.0):
        raise ConfigError(f"{name} = {value!r} is not +1 or -1", "MappedAxes", "Pass +1.0 or -1.0")
    return float(value)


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
        a_x = _unit_components(self.a_x, "a_x", "MappedAxes")
        a_y = _unit_components(self.a_y, "a_y", "MappedAxes")
        d_x = _direction_sign(self.d_x, "d_x")
        d_y = _direction_sign(self.d_y, "d_y")
        if self.case not in MAPPING_CASES:
            raise ConfigError(f"unknown case {self.case!r}", "MappedAxes", f"Use one of {list(MAPPING_CASES)}")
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


class FixedAxesMapping:
    """The GeoSACS baseline: stick right along ``x_s``, stick forward along ``y_s``.

    It ignores the view frame, so the on-screen or physical direction of a stick push depends
    on how the canal's axes happen to turn. Stateless.
    """

    name: ClassVar[str] = "fixed"

    def map(
        self,
        center: ArrayLike,
        tangent: ArrayLike,
        x_axis: ArrayLike,
        y_axis: ArrayLike,
        view: ViewFrame | None = None,
    ) -> MappedAxes:
        """Map the stick onto the disk's own axes, ``d_x = d_y = +1``.

        Parameters
        ----------
        center : array_like, shape (3,)
            Disk centre, metres (checked, unused).
        tangent, x_axis, y_axis : array_like, shape (3,)
            Unit tangent and unit correction axes, mutually orthogonal.
        view : ViewFrame, optional
            Ignored; accepted so that every mapping has the same call.

        Returns
        -------
        MappedAxes
            With ``case == "fixed"``.

        Raises
        ------
        ConfigError
            If the disk vectors are not finite, unit and orthogonal.
        """
        where = "FixedAxesMapping.map"
        _components(center, "center", where)
        _, x, y = _read_disk_axes(tangent, x_axis, y_axis, where)
        if view is not None:
            _check_view(view, where)
        return MappedAxes(x, 1.0, y, 1.0, "fixed")

    def reset(self) -> None:
        """Nothing to forget: the fixed mapping has no state."""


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


def _pair_by_alignment(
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
        return True, _sign(right_y), _sign(forward_x)
    return False, _sign(right_x), _sign(forward_y)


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
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ConfigError(f"{name} = {value!r} is not a finite number", "DynamicMappingConfig")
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
        c = _components(center, "center", where)
        t, x, y = _read_disk_axes(tangent, x_axis, y_axis, where)
        _check_view(view, where)
        previous = self._previous
        if self._is_vertical(t[2], previous):
            decision, d_x, d_y = self._vertical(c, x, y, view, previous)
        else:
            decision, d_x, d_y = self._horizontal(x, y, view, previous)
        self._previous = decision
        if decision.swapped:
            return MappedAxes(y, d_x, x, d_y, decision.case)
        return MappedAxes(x, d_x, y, d_y, decision.case)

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
        swapped, d_x, d_y = _pair_by_alignment(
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
        d_y = _sign(a_y[2])
        (rx, ry), (fx, fy) = view._right_xy, view._forward_xy
        # Ground projection of a_x in the view's (right, forward) basis.
        along_right = rx * a_x[0] + ry * a_x[1]
        along_forward = fx * a_x[0] + fy * a_x[1]
        angle_to_forward = math.atan2(abs(along_right), along_forward)
        was_facing = previous.case == "vertical-facing" if was_vertical else None
        facing_margin = _band_margin(was_facing, config.angle_hysteresis)
        if _inside_band(angle_to_forward, config.facing_band, facing_margin):
            return _Decision("vertical-facing", swapped, None), _sign(along_right), d_y
        ox, oy = (0.0, 0.0) if config.reference == "base" else view._origin[:2]
        side = rx * (c[0] - ox) + ry * (c[1] - oy)
        was_left = previous.left if previous is not None and previous.case == "vertical-sideways" else None
        left = self._is_left(side, was_left)
        d_x = _sign(along_forward) if left else -_sign(along_forward)
        return _Decision("vertical-sideways", swapped, left), d_x, d_y

    def _is_left(self, side: float, was_left: bool | None) -> bool:
        """Whether a disk at signed distance ``side`` (metres, along the user's right) is on the left."""
        if was_left is None:
            return side < 0.0
        margin = self._config.side_hysteresis
        return side < margin if was_left else side < -margin


def _in_plane_pair(
    u: Vector3, v: Vector3, normal: Vector3, previous_sign: float | None = None
) -> tuple[Vector3, Vector3, float]:
    """Two unit, non-parallel directions in the plane of unit ``normal``, close to ``u`` and ``v``.

    Normally ``u`` and ``v`` projected on the plane and normalised. When a projection vanishes,
    or the two are closer than :data:`VIEW_ALIGNED_MIN_ANGLE`, the longer projection is kept
    and the other direction becomes it rotated by 90 degrees in the plane, with the sign that
    agrees with its own projection (``+`` when that is zero). ``u`` and ``v`` are unit; a
    projection shorter than :data:`_SHORT_PROJECTION` is too short to give a direction (its
    direction would follow noise from disk to disk): then the rotated direction keeps
    ``previous_sign`` unless its own projection clearly decides.

    Returns
    -------
    a, b : tuple of 3 floats
        The directions for ``u`` and ``v``.
    sign : float
        The sign the rotated direction took (+1 when none was rotated).
    """
    pu, pv = in_plane3(u, normal), in_plane3(v, normal)
    lu, lv = math.sqrt(dot3(pu, pu)), math.sqrt(dot3(pv, pv))
    if lu > _SHORT_PROJECTION and lv > _SHORT_PROJECTION:
        a, b = scale3(pu, 1.0 / lu), scale3(pv, 1.0 / lv)
        cross = cross3(a, b)
        if dot3(cross, cross) >= _MIN_SINE * _MIN_SINE:
            return a, b, 1.0
    keep_u = lu >= lv
    longer, length, shorter = (pu, lu, pv) if keep_u else (pv, lv, pu)
    kept = scale3(longer, 1.0 / length) if length > _MIN_PROJECTION else any_perpendicular3(normal)
    turned = unit3(cross3(normal, kept))
    agreement = dot3(turned, shorter)
    undecided = abs(agreement) < _SHORT_PROJECTION
    sign = previous_sign if undecided and previous_sign is not None else _sign(agreement)
    turned = scale3(turned, sign)
    return ((kept, turned) if keep_u else (turned, kept)) + (sign,)


class ViewAlignedMapping:
    """Continuous mapping: the stick drives the user's intended direction, projected on the disk.

    Stick right intends the view's right. Stick forward intends a blend of the view's forward
    and world up, weighted by the disk's attitude: with ``c = |e_T . z|``,
    ``forward_intended = c * forward + sqrt(1 - c^2) * up`` (forward on a horizontal disk, up
    on a vertical one, and exactly in the plane of a disk leaning away from the user). Both are
    projected on the disk plane and normalised, without snapping to the correction axes;
    when a projection vanishes or the two are closer than :data:`VIEW_ALIGNED_MIN_ANGLE`, the
    longer one is kept and the other becomes it rotated by 90 degrees in the plane. Where the
    view cannot decide that rotation's sign (disks facing sideways), the previous disk's sign
    is kept, so the direction does not flicker; :meth:`reset` forgets it. On a disk leaning
    towards the user, stick forward flips from away-and-down to back-and-up at 45 degrees of tilt, where
    the intended direction is the disk normal.
    """

    name: ClassVar[str] = "view-aligned"

    def __init__(self) -> None:
        self._turn_sign: float | None = None

    def map(
        self, center: ArrayLike, tangent: ArrayLike, x_axis: ArrayLike, y_axis: ArrayLike, view: ViewFrame
    ) -> MappedAxes:
        """Map the stick onto the disk plane of ``tangent`` for ``view``.

        Parameters
        ----------
        center : array_like, shape (3,)
            Disk centre, metres (checked, unused).
        tangent, x_axis, y_axis : array_like, shape (3,)
            Unit tangent and unit correction axes, mutually orthogonal (the axes are checked,
            the directions do not depend on them).
        view : ViewFrame
            The user's position and facing.

        Returns
        -------
        MappedAxes
            ``case == "view-aligned"``, ``d_x = d_y = +1``.

        Raises
        ------
        ConfigError
            If the disk vectors are not finite, unit and orthogonal, or ``view`` is not a
            :class:`ViewFrame`.
        """
        where = "ViewAlignedMapping.map"
        _components(center, "center", where)
        t, _, _ = _read_disk_axes(tangent, x_axis, y_axis, where)
        _check_view(view, where)
        normal = unit3(t)
        lean = abs(normal[2])
        rise = math.sqrt(max(0.0, 1.0 - lean * lean))
        (rx, ry), (fx, fy) = view._right_xy, view._forward_xy
        a_x, a_y, self._turn_sign = _in_plane_pair(
            (rx, ry, 0.0), (lean * fx, lean * fy, rise), normal, self._turn_sign
        )
        return MappedAxes(a_x, 1.0, a_y, 1.0, "view-aligned")

    def reset(self) -> None:
        """Forget the sign kept for directions that the view cannot decide."""
        self._turn_sign = None


def carry_mapping(latched: MappedAxes, x_axis: ArrayLike, y_axis: ArrayLike, tangent: ArrayLike) -> MappedAxes:
    """Re-express a mapping latched on one disk on another disk.

    The controller latches the mapping chosen when a correction starts and keeps it until the
    stick is released; as the robot moves, the disk under it changes. This keeps each stick
    axis driving as nearly as possible the same world direction.

    Parameters
    ----------
    latched : MappedAxes
        The mapping chosen at the start of the correction.
    x_axis, y_axis, tangent : array_like, shape (3,)
        The new disk's unit correction axes and unit tangent, mutually orthogonal.

    Returns
    -------
    MappedAxes
        With the latched ``case``. For axis-based cases, each stick axis gets the new correction
        axis closest (up to sign) to its latched world direction ``d * a``, the two stick axes
        always getting different axes (the pairing with the larger total alignment). For
        "view-aligned", the latched directions are projected on the new disk plane, with the
        same fallback as :class:`ViewAlignedMapping`. On an identical disk the world directions
        are unchanged.

    Raises
    ------
    ConfigError
        If ``latched`` is not a MappedAxes or the disk vectors are not finite, unit and orthogonal.
    """
    where = "carry_mapping"
    if not isinstance(latched, MappedAxes):
        raise type_error(f"latched is a {type(latched).__name__}", where, "Pass the MappedAxes to carry")
    t, x, y = _read_disk_axes(tangent, x_axis, y_axis, where)
    right, forward = latched._right, latched._forward
    if latched.case == "view-aligned":
        a_x, a_y, _ = _in_plane_pair(right, forward, unit3(t))
        return MappedAxes(a_x, 1.0, a_y, 1.0, "view-aligned")
    swapped, d_x, d_y = _pair_by_alignment(
        dot3(right, x), dot3(right, y), dot3(forward, x), dot3(forward, y), None, 1.0
    )
    if swapped:
        return MappedAxes(y, d_x, x, d_y, latched.case)
    return MappedAxes(x, d_x, y, d_y, latched.case)


def mapping_from_name(name: str, **config: object) -> InputMapping:
    """Build a mapping from its name, as the CLI and configuration files give it.

    Parameters
    ----------
    name : {"fixed", "dynamic", "view-aligned"}
        Case-insensitive; underscores are accepted for hyphens.
    **config
        Settings of :class:`DynamicMappingConfig` for "dynamic" (lists are accepted for the
        bands, as TOML gives them); the other mappings take none.

    Raises
    ------
    ConfigError
        For an unknown name, unknown or ill-typed settings, or settings given to a mapping
        that takes none.
    """
    key = name.strip().lower().replace("_", "-") if isinstance(name, str) else None
    where = f"mapping {name!r}"
    if key == "dynamic":
        return DynamicMapping(config_from_mapping(DynamicMappingConfig, config, where))
    if key not in MAPPING_NAMES:
        raise ConfigError(f"unknown input mapping {name!r}", "mapping_from_name", f"Use one of {list(MAPPING_NAMES)}")
    if config:
        raise ConfigError(
            f"settings {sorted(config)} given to a mapping that takes none",
            where,
            "Only the 'dynamic' mapping has settings",
        )
    return FixedAxesMapping() if key == "fixed" else ViewAlignedMapping()
