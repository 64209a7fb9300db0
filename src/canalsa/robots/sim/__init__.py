"""Simulated robot: a MuJoCo arm (default: Franka Panda from ``pybullet_data``) with mink IK.

Importing this package chooses MuJoCo's headless OpenGL backend first
(:func:`~canalsa.robots.sim.gl_backend.choose_gl_backend`: ``MUJOCO_GL`` is respected if set,
else ``egl`` or ``osmesa``), so import it before anything else imports ``mujoco``.

Example::

    from canalsa.robots.sim import SimRobot

    robot = SimRobot()
    home = robot.reset()
    state = robot.command(home.position + [0.0, 0.01, 0.0], home.orientation, gripper=0.0, dt=0.01)
    image = robot.render("front", 640, 480)

See ``docs/robots.md``.
"""

from __future__ import annotations

from .gl_backend import choose_gl_backend

GL_BACKEND = choose_gl_backend()

from .cameras import FRONT_VIEW, CameraView, Cameras, look_at_orientation  # noqa: E402
from .ik import DifferentialIK, IKSettings  # noqa: E402
from .model import PANDA, RobotDescription, SceneHook, build_spec, compile_model, panda_urdf_path  # noqa: E402
from .robot import MAX_COMMAND_DT, SimRobot  # noqa: E402

__all__ = [
    "GL_BACKEND",
    "FRONT_VIEW",
    "MAX_COMMAND_DT",
    "PANDA",
    "CameraView",
    "Cameras",
    "DifferentialIK",
    "IKSettings",
    "RobotDescription",
    "SceneHook",
    "SimRobot",
    "build_spec",
    "compile_model",
    "look_at_orientation",
    "panda_urdf_path",
]
