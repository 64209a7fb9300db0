"""What canalsa needs to know about a simulated arm: :class:`RobotDescription`, and :data:`PANDA`."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ...control.envelope import PANDA_WORKSPACE, Workspace
from ...errors import ConfigError, MissingDependencyError

__all__ = ["PANDA", "RobotDescription", "panda_urdf_path"]


@dataclass(frozen=True)
class RobotDescription:
    """What the simulation must know about a robot arm beyond its model file.

    Parameters
    ----------
    name : str
        Human-readable name, used in messages.
    arm_joints : tuple of str
        The joints the IK moves, base to tip.
    home : tuple of float
        Home configuration of ``arm_joints``, radians.
    velocity_limits : tuple of float
        Maximum joint speeds for the IK, rad/s, one per arm joint.
    effort_limits : tuple of float
        Maximum actuator torques, N m, one per arm joint.
    stiffness : tuple of float
        Position-actuator gains, N m / rad, one per arm joint; damping is critical.
    ee_site : str
        Name of the end-effector site (the tool centre point tracked by the IK).
    ee_body : str or None
        Body on which to add ``ee_site`` when the model has no site of that name (a URDF has
        none); None requires the site to exist.
    ee_offset : tuple of 3 floats
        Position of the added site in ``ee_body``'s frame, metres.
    finger_joints : tuple of str
        Gripper finger joints; the first is actuated, the others follow it (URDF ``mimic`` or an
        equality added here). Empty for an arm without gripper.
    finger_open, finger_closed : float
        First finger joint's position when the gripper is open / closed, metres.
    finger_stiffness : float
        Gripper actuator gain, N/m.
    finger_force : float
        Gripper actuator force limit, N.
    wrist_camera_body : str or None
        Body carrying the wrist camera, whose z axis is the grasp (approach) axis.
    wrist_camera_offset : tuple of 3 floats
        Wrist camera position in ``wrist_camera_body``'s frame, metres, off the z axis.
    wrist_camera_target : tuple of 3 floats
        Point the wrist camera looks at, in ``wrist_camera_body``'s frame, metres.
    armature : float
        Rotor inertia added to each arm joint, kg m^2 (steadies the stiff position servos).
    workspace : Workspace or None
        Where the tool may be commanded (:class:`~canalsa.control.envelope.Workspace`); None
        for the generic default (1.5 m around the base).
    """

    name: str
    arm_joints: tuple[str, ...]
    home: tuple[float, ...]
    velocity_limits: tuple[float, ...]
    effort_limits: tuple[float, ...]
    stiffness: tuple[float, ...]
    ee_site: str = "ee"
    ee_body: str | None = None
    ee_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    finger_joints: tuple[str, ...] = ()
    finger_open: float = 0.0
    finger_closed: float = 0.0
    finger_stiffness: float = 0.0
    finger_force: float = 0.0
    wrist_camera_body: str | None = None
    wrist_camera_offset: tuple[float, float, float] = (0.07, 0.0, 0.03)
    wrist_camera_target: tuple[float, float, float] = (0.0, 0.0, 0.3)
    armature: float = 0.1
    workspace: Workspace | None = None

    def __post_init__(self) -> None:
        n = len(self.arm_joints)
        for field_name in ("home", "velocity_limits", "effort_limits", "stiffness"):
            values = getattr(self, field_name)
            if len(values) != n:
                raise ConfigError(
                    f"{field_name} has {len(values)} values for {n} arm joints",
                    f"RobotDescription {self.name!r}",
                    f"Give one value of {field_name} per entry of arm_joints",
                )
        positive = np.r_[self.velocity_limits, self.effort_limits, self.stiffness]
        if not np.all(np.isfinite(positive) & (positive > 0)):
            raise ConfigError(
                "velocity_limits, effort_limits and stiffness must be finite and positive",
                f"RobotDescription {self.name!r}",
                "Take them from the robot's data sheet",
            )
        gripper = (self.finger_stiffness, self.finger_force, abs(self.finger_open - self.finger_closed))
        if self.finger_joints and not all(np.isfinite(v) and v > 0 for v in gripper):
            raise ConfigError(
                "a gripper needs finger_open != finger_closed and positive finger_stiffness and finger_force",
                f"RobotDescription {self.name!r}",
                "Give the finger travel (m), gain (N/m) and force limit (N), or no finger_joints",
            )


#: The Franka Emika Panda of ``pybullet_data/franka_panda/panda.urdf``. Limits from Franka's data
#: sheet (also in the URDF); gains as in MuJoCo Menagerie's Panda. The home posture puts the tool
#: centre point (``ee``, 10.5 cm beyond the hand flange, between the fingertips) at about
#: (0.45, 0, 0.45) m pointing straight down.
PANDA = RobotDescription(
    name="Franka Panda",
    arm_joints=tuple(f"panda_joint{i}" for i in range(1, 8)),
    home=(0.0, -0.3496, 0.0, -2.1222, 0.0, 1.7726, 0.7854),
    velocity_limits=(2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61),
    effort_limits=(87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0),
    stiffness=(4500.0, 4500.0, 3500.0, 3500.0, 2000.0, 2000.0, 2000.0),
    ee_site="ee",
    ee_body="panda_hand",
    ee_offset=(0.0, 0.0, 0.105),
    finger_joints=("panda_finger_joint1", "panda_finger_joint2"),
    finger_open=0.04,
    finger_closed=0.0,
    finger_stiffness=500.0,
    finger_force=20.0,
    wrist_camera_body="panda_hand",
    wrist_camera_offset=(0.07, 0.0, 0.03),
    wrist_camera_target=(0.0, 0.0, 0.3),
    workspace=PANDA_WORKSPACE,
)


def panda_urdf_path() -> Path:
    """Path of the Franka Panda URDF shipped in the ``pybullet`` wheel's ``pybullet_data``.

    Raises
    ------
    MissingDependencyError
        If ``pybullet`` is not installed.
    """
    try:
        import pybullet_data
    except ImportError:
        raise MissingDependencyError(
            "the default robot model needs pybullet_data, which is not installed",
            "canalsa.robots.sim",
            "pip install pybullet (its wheel ships franka_panda/panda.urdf), or pass model_path=",
        ) from None
    return Path(pybullet_data.getDataPath()) / "franka_panda" / "panda.urdf"
