"""Plug your own robot into canalsa: implement the Robot protocol and hand it to the Runner.

A robot needs three methods (see :class:`canalsa.robots.Robot`): ``reset()``, ``command(position,
orientation, gripper, dt)`` and ``state()``, each returning a :class:`~canalsa.robots.RobotState`.
The caller owns the clock: ``command`` pursues the pose for ``dt`` seconds. This one is a point
that moves toward the commanded position at a bounded speed, a stand-in for a driver that sends
poses to a real arm. The runner drives it through the motion envelope and the tracking watchdog
(:class:`~canalsa.robots.GuardedRobot`), like every robot. The :class:`~canalsa.runner.AutoPilot` plays the user: it starts the canal
and, at the far end, comes back::

    python examples/custom_robot.py
"""

from __future__ import annotations

import numpy as np

from canalsa import Robot, RobotState, SharedController, ViewFrame, build_canal, bundled_demonstrations, mapping_from_name
from canalsa.runner import AutoPilot, RunConfig, Runner


class PointRobot:
    """A tool point that moves toward the command at up to ``max_speed`` m/s; no joints."""

    def __init__(self, home: np.ndarray, max_speed: float = 0.3) -> None:
        self.home = np.asarray(home, dtype=float)
        self.max_speed = max_speed
        self.reset()

    def reset(self) -> RobotState:
        self._position = self.home.copy()
        self._orientation = np.array([0.0, 0.0, 0.0, 1.0])
        self._gripper = 0.0
        self._time = 0.0
        self._target = self._position.copy()
        return self.state()

    def command(self, position, orientation, gripper: float, dt: float) -> RobotState:
        target = np.asarray(position, dtype=float)
        if target.shape != (3,) or not np.isfinite(target).all() or not 0.0 <= dt <= 10.0:
            return self._rejected("non-finite position or bad dt; holding the last target")
        step = target - self._position
        distance = float(np.linalg.norm(step))
        reach = self.max_speed * dt
        self._position = target if distance <= reach else self._position + step * (reach / distance)
        self._orientation = np.asarray(orientation, dtype=float) / np.linalg.norm(orientation)
        self._gripper = float(np.clip(gripper, 0.0, 1.0))
        self._target = target
        self._time += dt
        return self.state()

    def state(self) -> RobotState:
        return RobotState(self._position, self._orientation, self._gripper, np.zeros(0), self._time,
                          position_error=float(np.linalg.norm(self._target - self._position)))

    def _rejected(self, why: str) -> RobotState:
        state = self.state()
        return RobotState(state.position, state.orientation, state.gripper, state.joint_positions, state.time,
                          state.position_error, ok=False, error=why)


def main() -> None:
    canal = build_canal(bundled_demonstrations("relocation"))
    robot = PointRobot(home=canal.centers[0])
    assert isinstance(robot, Robot)  # the protocol is runtime-checkable
    controller = SharedController(canal, mapping_from_name("dynamic"), ViewFrame.front())
    pilot = AutoPilot.for_canal(canal)
    runner = Runner(controller, robot, pilot, config=RunConfig(realtime=False))
    result = runner.run(duration=300.0, until=lambda: pilot.finished)
    print(f"there and back in {result.simulated_seconds:.1f} simulated s ({result.ticks} ticks): back at the start = "
          f"{pilot.finished}; the robot ends {1000 * np.linalg.norm(robot.state().position - canal.centers[0]):.1f} mm "
          f"from the canal's first centre, at most {1000 * result.max_tracking_error:.1f} mm behind its command")


if __name__ == "__main__":
    main()
