"""The robot behind the motion envelope: every pose it receives is limited and watched.

:class:`GuardedRobot` wraps any :class:`~canalsa.robots.Robot`. Its :meth:`~GuardedRobot.command`
sends the pose through :class:`~canalsa.control.envelope.MotionEnvelope` (speed, acceleration,
jump, turn and workspace limits), then compares the measured pose with what was sent (the
tracking watchdog). When the watchdog trips, the robot is held where the arm is: every later
command is replaced by that pose, and :meth:`~GuardedRobot.state` says ``ok=False`` with the
reason, until :meth:`~GuardedRobot.resume`.

:func:`guarded` wraps a robot unless it already is guarded; :func:`canalsa.robots.factory.make_robot`,
the run loop and the recorders use it, so no code path sends a pose to a robot any other way.
Anything else (the simulator's model, the camera, the rosbridge client) is the wrapped robot's.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..control.controller_config import ControllerConfig
from ..control.envelope import MotionEnvelope, TrackingLoss, Workspace
from . import Robot, RobotState

__all__ = ["GuardedRobot", "guarded"]

_RESUME = "press start to resume"


class GuardedRobot:
    """A robot whose commands pass through the motion envelope and the tracking watchdog.

    Parameters
    ----------
    robot : Robot
        The robot to drive (simulated or real).
    config : ControllerConfig, optional
        The limits; the defaults when omitted.
    workspace : Workspace, optional
        Where the tool may go; default ``robot.workspace`` if it has one, else
        :class:`Workspace` ``()`` (1.5 m around the base).

    Attributes
    ----------
    robot : Robot
        The wrapped robot.
    envelope : MotionEnvelope
    tracking_loss : TrackingLoss or None
        Set while the robot is held after the watchdog tripped.
    tracking_losses : int
        How often the watchdog tripped.
    """

    def __init__(self, robot: Robot, config: ControllerConfig | None = None, workspace: Workspace | None = None):
        self.robot = robot
        self.limits = config if config is not None else ControllerConfig()
        self.workspace = workspace if workspace is not None else getattr(robot, "workspace", None) or Workspace()
        state = robot.state()
        self.envelope = MotionEnvelope(self.limits, self.workspace, state.position, state.orientation)
        self.tracking_loss: TrackingLoss | None = None
        self.tracking_losses = 0
        self._held: tuple[np.ndarray, np.ndarray, float] | None = None

    def __getattr__(self, name: str):
        # Everything but the pose commands is the wrapped robot's (model, camera, health, ...).
        if name == "robot":
            raise AttributeError(name)
        return getattr(self.robot, name)

    # --- the Robot protocol -----------------------------------------------------------------

    def reset(self) -> RobotState:
        """Reset the robot (the simulator goes home); the envelope starts again where it is."""
        state = self.robot.reset()
        self.tracking_loss = None
        self._held = None
        self._restart(state)
        return state

    def command(self, position, orientation, gripper: float, dt: float) -> RobotState:
        """Send a pose through the envelope for ``dt`` seconds; while held, the hold pose instead.

        Returns
        -------
        RobotState
            The wrapped robot's, with ``ok=False`` and the reason while tracking is lost.
        """
        if self._held is not None:
            held_position, held_orientation, held_gripper = self._held
            return self._with_loss(self.robot.command(held_position, held_orientation, held_gripper, dt))
        p, q = self.envelope.limit(position, orientation, dt)
        state = self.robot.command(np.array(p), np.array(q), gripper, dt)
        if not state.ok:
            self.envelope.watchdog.restart()  # the robot holds its own last target meanwhile
            return state
        loss = self.envelope.watch(state.position.tolist(), state.orientation.tolist(), dt)  # floats: cheaper
        if loss is not None:
            state = self._trip(loss, state, gripper)
        return self._with_loss(state)

    def state(self) -> RobotState:
        """The wrapped robot's state, with ``ok=False`` and the reason while tracking is lost."""
        return self._with_loss(self.robot.state())

    # --- holding ----------------------------------------------------------------------------

    def hold(self) -> RobotState:
        """Command the arm to stay where it is measured now (at the end of a run).

        The only command that may differ from the previous one by more than the limits: it
        asks for no motion. Nothing is sent to a robot that is not ok.
        """
        state = self.robot.state()
        if state.ok:
            state = self.robot.command(state.position, state.orientation, state.gripper, 0.0)
            self._restart(state)
        return self._with_loss(state)

    def resume(self) -> RobotState:
        """Leave the hold after a tracking loss (the user pressed start); commands act again.

        The envelope starts from where the arm is, so the next commands glide there from it.
        """
        self.tracking_loss = None
        self._held = None
        state = self.robot.state()
        self._restart(state)
        return state

    def _trip(self, loss: TrackingLoss, state: RobotState, gripper: float) -> RobotState:
        self.tracking_loss = loss
        self.tracking_losses += 1
        self._held = (state.position.copy(), state.orientation.copy(), float(gripper))
        state = self.robot.command(state.position, state.orientation, gripper, 0.0)
        self._restart(state)
        return state

    def _restart(self, state: RobotState) -> None:
        self.envelope.restart(state.position, state.orientation)

    def _with_loss(self, state: RobotState) -> RobotState:
        if self.tracking_loss is None:
            return state
        error = "; ".join(text for text in (f"{self.tracking_loss.reason} ({_RESUME})", state.error) if text)
        return dataclasses.replace(state, ok=False, error=error)


def guarded(robot: Robot, config: ControllerConfig | None = None) -> GuardedRobot:
    """``robot`` behind the motion envelope (itself if it is a :class:`GuardedRobot` already)."""
    return robot if isinstance(robot, GuardedRobot) else GuardedRobot(robot, config)
