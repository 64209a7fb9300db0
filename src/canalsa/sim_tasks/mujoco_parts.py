"""The MuJoCo building blocks of the task scenes: collision classes (:class:`Contact`), boxes, cylinders.

Collision classes (MuJoCo ``contype`` / ``conaffinity`` bits) are explained in
:mod:`canalsa.sim_tasks.mujoco_scenes`. MuJoCo quaternions are scalar-first.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..robots.sim.model import HIDDEN_GEOM_GROUP  # first: chooses MUJOCO_GL before mujoco loads

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

__all__ = ["Contact", "FURNITURE", "CARRIED", "OBJECTS_ONLY", "DECORATION", "add_box", "add_cylinder"]


@dataclass(frozen=True)
class Contact:
    """MuJoCo collision bits of a geom: two geoms collide if either's ``contype`` shares a bit
    with the other's ``conaffinity``."""

    contype: int
    conaffinity: int


#: Tables, boards, basket, machine: touch the robot and the objects.
FURNITURE = Contact(1, 1)
#: Movable objects: touch furniture and each other, never the robot.
CARRIED = Contact(4, 5)
#: Small fixtures the fingers pass through (paint pots): touch movable objects only.
OBJECTS_ONLY = Contact(4, 4)
#: Marks and decorations: no contact.
DECORATION = Contact(0, 0)

_IDENTITY_WXYZ = (1.0, 0.0, 0.0, 0.0)


def add_box(
    body: mujoco.MjsBody,
    center,
    size,
    rgba,
    contact: Contact = FURNITURE,
    name: str = "",
    quat_wxyz=_IDENTITY_WXYZ,
    group: int = 0,
) -> mujoco.MjsGeom:
    """Add a box geom.

    Parameters
    ----------
    body : mujoco.MjsBody
        Where the geom goes (``spec.worldbody`` for fixed things).
    center : sequence of 3 float
        Centre in the body frame, metres.
    size : sequence of 3 float
        Full edge lengths, metres.
    rgba : sequence of 4 float
    contact : Contact
    name : str
        Geom name, or "" for none.
    quat_wxyz : sequence of 4 float
        Orientation in the body frame, scalar-first (MuJoCo's order).
    group : int
        Geom group: 0-2 are drawn by the cameras, :data:`HIDDEN_GEOM_GROUP` is not.

    Returns
    -------
    mujoco.MjsGeom
    """
    return body.add_geom(
        name=name,
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=(np.asarray(size, dtype=float) / 2).tolist(),
        pos=list(center),
        quat=list(quat_wxyz),
        rgba=list(rgba),
        contype=contact.contype,
        conaffinity=contact.conaffinity,
        group=group,
    )


def add_cylinder(body, center, diameter: float, height: float, rgba, contact: Contact = DECORATION, name: str = ""):
    """Add an upright cylinder geom (axis along the body z)."""
    return body.add_geom(
        name=name,
        type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[diameter / 2, height / 2, 0.0],
        pos=list(center),
        rgba=list(rgba),
        contype=contact.contype,
        conaffinity=contact.conaffinity,
    )
