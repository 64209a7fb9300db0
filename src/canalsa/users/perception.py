"""What a simulated participant sees: the tool, late, in their own view frame.

The participant watches the robot: :meth:`Perception.see` records every controller
:class:`~canalsa.control.Command` (the commanded pose, which the simulated arm tracks within a
millimetre), and the participant reacts to what they saw one reaction time ago
(:meth:`Perception.delayed`). Everything the participant reasons about is expressed in their
**view frame**: components along their right, their forward (away from them) and world up
(:meth:`Perception.to_view`). In that frame their expectation is the same on every task: stick
right moves the tool along ``(1, 0, 0)``, stick forward along ``(0, 1, 0)`` on a near-horizontal
disk and along ``(0, 0, 1)`` on a near-vertical one.

Objects (cubes, brushes, clothes) are seen through a :class:`SceneView`, e.g. the task episode.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ..core.canal import Canal
from ..control import Command, ControllerState
from ..core.mapping import ViewFrame
from ..core.disk_kinds import near_vertical

__all__ = ["Percept", "SceneView", "Perception", "disk_context", "HORIZONTAL", "VERTICAL"]

#: Context names: the kind of disk the tool is on, as the participant classifies it.
HORIZONTAL, VERTICAL = "horizontal", "vertical"

#: Seconds of percepts kept (reaction time plus the motion windows).
_HISTORY = 2.0


@dataclass(frozen=True, slots=True)
class Percept:
    """One look at the robot.

    Attributes
    ----------
    time : float
        Controller time of the command seen, s.
    position : ndarray, shape (3,)
        Tool position in the participant's view frame (right, forward, up), metres, relative
        to the participant's position.
    state : ControllerState
    s : float
        Arc length of the tool along the canal, m.
    direction : int
        +1 heading to the far end, -1 to the start.
    normal : ndarray, shape (3,)
        Unit normal of the disk the tool moves on (the canal's tangent at ``s``), view frame.
    gripper : float
        Commanded gripper, 0 open, 1 closed.
    """

    time: float
    position: np.ndarray
    state: ControllerState
    s: float
    direction: int
    normal: np.ndarray
    gripper: float

    @property
    def context(self) -> str:
        """:data:`HORIZONTAL` or :data:`VERTICAL`: the kind of disk the tool is on."""
        return disk_context(self.normal)


def disk_context(normal: np.ndarray) -> str:
    """:data:`VERTICAL` when the disk's normal is within the study's vertical band, else :data:`HORIZONTAL`.

    A disk is near-vertical when the angle between its normal (the canal tangent) and world up
    lies in :data:`canalsa.core.disk_kinds.VERTICAL_BAND`, the paper's classification.

    Parameters
    ----------
    normal : ndarray, shape (3,)
        Unit disk normal in the view frame (its last component is world up).
    """
    return VERTICAL if near_vertical(float(normal[2])) else HORIZONTAL


class SceneView(Protocol):
    """The objects of a task as the participant sees them."""

    def object_positions(self) -> np.ndarray:
        """Positions of the task's objects, shape (N, 3), metres, world frame."""
        ...

    def held_object(self) -> int | None:
        """Index of the object in the gripper, or None."""
        ...


class Perception:
    """The participant's eyes: a short history of what they saw, delayed by their reaction time.

    Parameters
    ----------
    canal : Canal
        The canal the robot follows (the participant sees where it goes).
    view : ViewFrame
        Where the participant sits and which way they face.
    reaction_time : float
        Delay of :meth:`delayed`, s.
    scene : SceneView, optional
        The task's objects; None for a task without objects.
    """

    def __init__(self, canal: Canal, view: ViewFrame, reaction_time: float, scene: SceneView | None = None):
        self.canal = canal
        self.view = view
        self.reaction_time = float(reaction_time)
        self.scene = scene
        self._basis = np.stack([view.right, view.forward, view.up])  # rows: right, forward, up
        self._origin = np.asarray(view.origin, dtype=float)
        self._normals = np.asarray(canal.tangents, dtype=float) @ self._basis.T
        self._times: list[float] = []
        self._percepts: list[Percept] = []

    # --- frames -------------------------------------------------------------------------------
    def to_view(self, world_point: np.ndarray) -> np.ndarray:
        """A world point (3,) in the view frame: (right, forward, up) from the participant, metres."""
        return self._basis @ (np.asarray(world_point, dtype=float) - self._origin)

    def direction_to_view(self, world_vector: np.ndarray) -> np.ndarray:
        """A world direction (3,) in view components (right, forward, up)."""
        return self._basis @ np.asarray(world_vector, dtype=float)

    def direction_to_world(self, view_vector: np.ndarray) -> np.ndarray:
        """View components (3,) back to a world direction."""
        return self._basis.T @ np.asarray(view_vector, dtype=float)

    # --- seeing -------------------------------------------------------------------------------
    def see(self, command: Command) -> Percept:
        """Record what the robot does on this tick; returns the new percept."""
        percept = Percept(
            time=command.time,
            position=self.to_view(command.position),
            state=command.state,
            s=command.s,
            direction=command.direction,
            normal=self._normals[command.disk_index],
            gripper=command.gripper,
        )
        if self._times and command.time < self._times[-1]:
            self._times.clear()
            self._percepts.clear()
        self._times.append(command.time)
        self._percepts.append(percept)
        if self._times[0] < command.time - 2 * _HISTORY:
            keep = bisect.bisect_left(self._times, command.time - _HISTORY)
            del self._times[:keep], self._percepts[:keep]
        return percept

    @property
    def now(self) -> float:
        """Time of the latest percept, s (0 before the first)."""
        return self._times[-1] if self._times else 0.0

    def latest(self) -> Percept | None:
        """The latest percept, undelayed (what is really happening now)."""
        return self._percepts[-1] if self._percepts else None

    def at(self, t: float) -> Percept | None:
        """The latest percept at or before time ``t``, or None if there is none that old."""
        index = bisect.bisect_right(self._times, t + 1e-9)
        return self._percepts[index - 1] if index > 0 else None

    def delayed(self) -> Percept | None:
        """What the participant reacts to now: the percept of one reaction time ago."""
        return self.at(self.now - self.reaction_time)

    # --- the canal and the objects ------------------------------------------------------------
    def remaining(self, percept: Percept) -> float:
        """Arc length from the tool to the end of the canal it is heading to, m."""
        return self.canal.length - percept.s if percept.direction > 0 else percept.s

    def object_position(self, index: int, percept: Percept) -> np.ndarray:
        """Where object ``index`` was seen at the percept's time, view frame, metres.

        Objects at rest are where they are now; the held object moves with the tool, so it is
        seen at its current offset from the tool, from the delayed tool position.
        """
        if self.scene is None:
            raise IndexError("this task has no objects")
        now = self.to_view(self.scene.object_positions()[index])
        if self.scene.held_object() != index:
            return now
        latest = self.latest()
        return now + (percept.position - latest.position) if latest is not None else now

    def held_object(self) -> int | None:
        """Index of the object in the gripper (the participant sees it), or None."""
        return None if self.scene is None else self.scene.held_object()
