"""Free 3-D teleoperation of the simulated arm, to record demonstrations without a robot.

:class:`Teleop` moves an end-effector target with the stick in the user's view frame
(:class:`~canalsa.core.mapping.ViewFrame`), pure like the controller (the caller passes ``dt``):

* stick right/left: the user's right/left (horizontal);
* stick forward/back: away from / towards the user (horizontal);
* height mode: stick forward/back moves **up/down** instead; right/left is unchanged. It is on
  while ``rotate_cw`` is held (the profile's "rotate right" button), or from one ``reverse``
  press to the next (the profile's "change direction" button, R on the keyboard), for people
  who cannot hold a button while moving the stick, and for terminals, which repeat only the
  last key held;
* ``gripper_toggle``: close or open the gripper.

The orientation stays the one the arm started with. The target stays inside a workspace box and
never leads the measured position by more than ``max_lead``, so it cannot run away when the arm
cannot follow. A non-finite stick or ``dt`` moves nothing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..control.intent import Intent
from ..errors import ConfigError, brief
from ..typed_config import is_number
from ..core.mapping import ViewFrame

__all__ = ["TeleopConfig", "Teleop"]


@dataclass(frozen=True)
class TeleopConfig:
    """Speeds and limits of free teleoperation.

    Parameters
    ----------
    speed : float
        Target speed along each stick axis at full deflection, m/s.
    max_lead : float
        Largest distance between the target and the measured position, metres.
    workspace_min, workspace_max : tuple of 3 floats
        Corners of the box the target stays in, metres, robot base frame (the default suits a
        Franka Panda on a table, reaching forward).
    max_dt : float
        Longer time steps are shortened to this, seconds.
    """

    speed: float = 0.10
    max_lead: float = 0.05
    workspace_min: tuple[float, float, float] = (0.2, -0.6, 0.05)
    workspace_max: tuple[float, float, float] = (0.8, 0.6, 0.9)
    max_dt: float = 0.1

    def __post_init__(self) -> None:
        where = "TeleopConfig"
        for name in ("speed", "max_lead", "max_dt"):
            value = getattr(self, name)
            if not (is_number(value) and value > 0.0):
                raise ConfigError(f"{name} = {brief(value)} is not a positive number", where)
        if not all(low < high for low, high in zip(self.workspace_min, self.workspace_max)):
            raise ConfigError(f"workspace {self.workspace_min} .. {self.workspace_max} is empty", where)


class Teleop:
    """An end-effector target driven by a stick.

    Parameters
    ----------
    view : ViewFrame
        Where the user is: the stick's right and forward.
    position : array_like, shape (3,)
        Start target, metres (the arm's measured position); moved into the workspace.
    orientation : array_like, shape (4,)
        Orientation kept throughout, ``(x, y, z, w)``.
    config : TeleopConfig

    Attributes
    ----------
    height_mode : bool
        Whether ``reverse`` has latched the height mode.
    """

    def __init__(self, view: ViewFrame, position, orientation, config: TeleopConfig = TeleopConfig()):
        self.view = view
        self.config = config
        self._low = np.array(config.workspace_min)
        self._high = np.array(config.workspace_max)
        self.position = np.clip(np.array(position, dtype=float).reshape(3), self._low, self._high)
        self.orientation = np.array(orientation, dtype=float).reshape(4)
        self.gripper = 0.0
        self.height_mode = False

    def tick(self, dt: float, intent: Intent, measured_position) -> tuple[np.ndarray, np.ndarray, float]:
        """Move the target for ``dt`` seconds with ``intent``.

        Parameters
        ----------
        dt : float
            Seconds; non-finite or negative moves nothing, above ``max_dt`` is shortened.
        intent : Intent
        measured_position : array_like, shape (3,)
            Where the arm is, metres: the target stays within ``max_lead`` of it.

        Returns
        -------
        position : ndarray, shape (3,)
        orientation : ndarray, shape (4,)
        gripper : float
            0 open or 1 closed.
        """
        if intent.gripper_toggle:
            self.gripper = 1.0 - self.gripper
        if intent.reverse:
            self.height_mode = not self.height_mode
        jx, jy = (float(v) for v in intent.stick)
        if not (math.isfinite(dt) and dt > 0.0 and math.isfinite(jx) and math.isfinite(jy)):
            return self.position.copy(), self.orientation.copy(), self.gripper
        jx, jy = min(max(jx, -1.0), 1.0), min(max(jy, -1.0), 1.0)
        second_axis = self.view.up if self.height_mode or intent.rotate_cw else self.view.forward
        step = self.config.speed * min(dt, self.config.max_dt) * (jx * self.view.right + jy * second_axis)
        target = self.position + step
        measured = np.asarray(measured_position, dtype=float)
        lead = target - measured
        distance = float(np.linalg.norm(lead))
        if distance > self.config.max_lead and np.all(np.isfinite(measured)):
            target = measured + lead * (self.config.max_lead / distance)
        self.position = np.clip(target, self._low, self._high)
        return self.position.copy(), self.orientation.copy(), self.gripper
