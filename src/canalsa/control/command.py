"""What the controller asks of the robot on one tick, and the controller's states."""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

from ..core.mapping import MappedAxes

__all__ = ["ControllerState", "ControlMode", "Command"]


class ControlMode(StrEnum):
    """What the stick does (the ``mode_toggle`` action switches)."""

    POSITION = "position"
    """The stick moves the robot on the disk (corrections)."""
    ORIENTATION = "orientation"
    """The stick tilts the tool about axes of the user's view; the position is held."""


class ControllerState(StrEnum):
    """States of the shared controller (``docs/controller.md`` draws the transitions).

    Members compare equal to their string values (``ControllerState.RUNNING == "running"``).
    """

    IDLE = "idle"
    """Waiting for ``start``; the robot holds."""
    RUNNING = "running"
    """Advancing along the canal by itself."""
    CORRECTING = "correcting"
    """The stick moves the robot on the current disk; no progress."""
    ORIENTING = "orienting"
    """Orientation mode: the stick tilts the tool; no progress, the position is held."""
    PAUSED = "paused"
    """Held by ``pause_toggle`` or a disconnected device; the robot holds."""
    AT_END = "at_end"
    """Holding at the end of the canal it was heading to; corrections still act."""
    STOPPED = "stopped"
    """Latched by ``stop``; only :meth:`SharedController.reset` leaves it."""


@dataclass(frozen=True, slots=True)
class Command:
    """The controller's output on one tick.

    Attributes
    ----------
    position : tuple of 3 floats
        Commanded tool position, metres, world frame, after the safety limits (speed,
        acceleration, distance from the directrix). A tuple of plain floats; use
        ``np.asarray(command.position)`` for an array of shape (3,).
    orientation : tuple of 4 floats
        Commanded tool orientation, unit quaternion, scalar-last ``(x, y, z, w)``: the canal's
        orientation at ``s`` turned by ``rotation_offset`` about the tool's z (approach) axis,
        then by ``tilt_offset`` in the world frame.
    gripper : float
        Commanded gripper, 0.0 open or 1.0 closed.
    state : ControllerState
    s : float
        Arc length of the target along the directrix, metres.
    disk_index : int
        Index of the stored disk nearest to ``s``.
    rho, phi : float
        Canal coordinates of the target: distance from the disk centre over the radius
        (1 on the boundary, above 1 outside) and angle from ``x_s`` towards ``y_s``, radians.
    out_of_canal : bool
        Whether the target is beyond the disk boundary (``rho > 1``).
    mapping_case : str
        Which input-mapping rule applies on this disk (see :data:`canalsa.core.mapping.MAPPING_CASES`).
    mapped_axes : MappedAxes
        World directions of stick right and stick forward on this disk (for display).
    speed_level : int
        Index into ``ControllerConfig.speed_levels``.
    speed : float
        Speed along the canal on this tick, m/s: the level's speed times the slow-zone factor
        at ``s`` while running, 0 otherwise.
    direction : int
        +1 towards the far end, -1 towards the start.
    target : tuple of 3 floats
        Where the canal state puts the tool (``s, rho, phi``), metres, before the safety
        limits; ``position`` follows it within the speed and acceleration limits.
    rotation_offset : float
        Rotation added by the user about the tool's approach axis, radians.
    demonstrated_gripper : float or None
        The demonstrations' gripper state at ``s`` rounded to 0.0 or 1.0, or None when the
        canal has none: the state offered as default, e.g. on a cheat sheet at the ends.
    time : float
        Controller time, seconds: the sum of the integrated ``dt``.
    mode : ControlMode
        What the stick does: move the robot (``position``) or tilt the tool (``orientation``).
    tilt_offset : tuple of 4 floats
        The world-frame rotation added in orientation mode, unit quaternion ``(x, y, z, w)``.
    tilt : float
        Rotation angle of ``tilt_offset``, radians: how far the tool is tilted away from the
        orientation learned from the demonstrations (at most ``ControllerConfig.max_tilt``).
    reaching : bool
        Whether reach is held: the stick may push the target up to ``radius + reach`` beyond
        the edge, at the reduced reach speed.
    """

    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float]
    gripper: float
    state: ControllerState
    s: float
    disk_index: int
    rho: float
    phi: float
    out_of_canal: bool
    mapping_case: str
    mapped_axes: MappedAxes
    speed_level: int
    speed: float
    direction: int
    target: tuple[float, float, float]
    rotation_offset: float
    demonstrated_gripper: float | None
    time: float
    mode: ControlMode = ControlMode.POSITION
    tilt_offset: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)
    tilt: float = 0.0
    reaching: bool = False
