"""The simulated scene: a robot arm model made ready for MuJoCo, plus floor, lights and cameras.

:func:`build_spec` turns a robot file (URDF or MJCF) and a :class:`RobotDescription` into a
``mujoco.MjSpec``:

1. load the file (:mod:`~canalsa.robots.sim.robot_files`); a URDF's mesh paths (``package://...``, relative) are rewritten to absolute
   paths and MuJoCo is told to keep the visual meshes and every link as its own body;
2. for a URDF: each visual OBJ mesh becomes one mesh per material, coloured by its ``.mtl``
   (:mod:`~canalsa.robots.sim.obj_meshes`); collision meshes are hidden (geom group 3) and never
   collide with each other (``contype=2, conaffinity=1``: they do collide with the default
   ``contype=conaffinity=1`` geoms of the floor and of anything a scene adds);
3. gravity compensation on every robot body (``gravcomp=1``), joint armature, stiff joint
   limits, one critically damped position actuator per arm joint (force limited, control range =
   joint range), one position actuator for the gripper with the other finger joints coupled to it
   by equality constraints;
4. an end-effector site, a wrist camera, a floor, lights and the front camera;
5. the optional ``scene(spec)`` hook adds tables, objects, boards before compiling.

The default robot is the Franka Panda of ``pybullet_data`` (shipped in the ``pybullet`` wheel),
described by :data:`PANDA` (:mod:`~canalsa.robots.sim.robot_description`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

import mujoco
import numpy as np

from ...errors import ConfigError
from ...core.geometry import quaternions_xyzw_to_wxyz
from .cameras import FRONT_VIEW, CameraView, look_at_orientation
from .robot_description import PANDA, RobotDescription, panda_urdf_path
from .robot_files import load_robot_spec
from .obj_meshes import read_obj_parts

__all__ = [
    "RobotDescription",
    "PANDA",
    "SceneHook",
    "panda_urdf_path",
    "load_robot_spec",
    "build_spec",
    "compile_model",
    "ROBOT_COLLISION_CONTYPE",
    "ROBOT_COLLISION_CONAFFINITY",
    "HIDDEN_GEOM_GROUP",
]

#: A function that adds scene content (tables, objects, boards) to the spec before compiling.
SceneHook = Callable[[mujoco.MjSpec], None]

#: Collision bits of a URDF robot's geoms: they touch geoms with ``conaffinity & 2`` or
#: ``contype & 1`` (MuJoCo's defaults), never each other.
ROBOT_COLLISION_CONTYPE = 2
ROBOT_COLLISION_CONAFFINITY = 1

#: Geom group of collision meshes; cameras show groups 0-2 only.
HIDDEN_GEOM_GROUP = 3

_OFFSCREEN_SIZE = (1280, 960)


def _robot_joint(spec: mujoco.MjSpec, name: str, description: RobotDescription) -> mujoco.MjsJoint:
    joint = spec.joint(name)
    if joint is None:
        raise ConfigError(
            f"the model has no joint named {name!r}",
            f"RobotDescription {description.name!r}",
            "Use the joint names of the model file",
        )
    return joint


def _add_part_meshes(spec: mujoco.MjSpec, mesh: mujoco.MjsMesh) -> list[tuple[str, tuple]]:
    """One mesh per material of an OBJ mesh asset; returns (mesh name, rgba) pairs."""
    meshes = []
    for k, part in enumerate(read_obj_parts(mesh.file)):
        name = f"{mesh.name}_part{k}"
        added = spec.add_mesh(name=name, scale=mesh.scale)
        added.uservert = part.vertices.ravel().tolist()
        added.userface = part.faces.ravel().tolist()
        if len(part.normals):
            added.usernormal = part.normals.ravel().tolist()
            added.userfacenormal = part.face_normals.ravel().tolist()
        meshes.append((name, part.rgba))
    return meshes


def _colour_visual_meshes(spec: mujoco.MjSpec) -> None:
    """Replace every visual OBJ mesh geom by one geom per material, coloured by its ``Kd``."""
    parts: dict[str, list[tuple[str, tuple]]] = {}
    for geom in list(spec.geoms):
        if geom.contype or geom.conaffinity or geom.type != mujoco.mjtGeom.mjGEOM_MESH:
            continue
        mesh = spec.mesh(geom.meshname)
        if not mesh.file.lower().endswith(".obj"):
            continue
        if mesh.name not in parts:
            parts[mesh.name] = _add_part_meshes(spec, mesh)
        for k, (name, rgba) in enumerate(parts[mesh.name]):
            part = geom if k == 0 else geom.parent.add_geom(type=geom.type, pos=geom.pos, quat=geom.quat)
            part.group = geom.group
            part.contype = part.conaffinity = 0
            part.meshname = name
            part.rgba = list(rgba)
    still_used = {geom.meshname for geom in spec.geoms}
    for name in parts.keys() - still_used:
        spec.delete(spec.mesh(name))


def _prepare_urdf_geoms(spec: mujoco.MjSpec) -> None:
    _colour_visual_meshes(spec)
    for geom in spec.geoms:
        if geom.contype or geom.conaffinity:
            geom.group = HIDDEN_GEOM_GROUP
            geom.contype = ROBOT_COLLISION_CONTYPE
            geom.conaffinity = ROBOT_COLLISION_CONAFFINITY


def _add_arm_actuators(spec: mujoco.MjSpec, description: RobotDescription) -> None:
    for name, stiffness, effort in zip(description.arm_joints, description.stiffness, description.effort_limits):
        joint = _robot_joint(spec, name, description)
        joint.armature = description.armature
        joint.solref_limit = [2 * spec.option.timestep, 1.0]
        actuator = spec.add_actuator(name=f"{name}_position", target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        actuator.set_to_position(kp=stiffness, dampratio=1.0, inheritrange=True)  # ctrlrange = joint range
        actuator.forcerange = [-effort, effort]
        actuator.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE


def _add_gripper(spec: mujoco.MjSpec, description: RobotDescription) -> None:
    if not description.finger_joints:
        return
    leader, *followers = description.finger_joints
    _robot_joint(spec, leader, description)
    coupled = {(eq.name1, eq.name2) for eq in spec.equalities if eq.type == mujoco.mjtEq.mjEQ_JOINT}
    for follower in followers:
        _robot_joint(spec, follower, description)
        if (follower, leader) not in coupled:  # follower = 0 + 1 * leader
            spec.add_equality(type=mujoco.mjtEq.mjEQ_JOINT, name1=follower, name2=leader, data=[0, 1] + [0] * 9)
    actuator = spec.add_actuator(name="gripper", target=leader, trntype=mujoco.mjtTrn.mjTRN_JOINT)
    actuator.set_to_position(kp=description.finger_stiffness, dampratio=1.0)
    low, high = sorted((description.finger_open, description.finger_closed))
    actuator.ctrlrange = [low, high]
    actuator.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
    actuator.forcerange = [-description.finger_force, description.finger_force]
    actuator.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE


def _body(spec: mujoco.MjSpec, name: str, description: RobotDescription) -> mujoco.MjsBody:
    body = spec.body(name)
    if body is None:
        raise ConfigError(
            f"the model has no body named {name!r}",
            f"RobotDescription {description.name!r}",
            "Use a body (URDF link) name of the model file",
        )
    return body


def _add_end_effector_site(spec: mujoco.MjSpec, description: RobotDescription) -> None:
    if spec.site(description.ee_site) is not None:
        return
    if description.ee_body is None:
        raise ConfigError(
            f"the model has no site named {description.ee_site!r}",
            f"RobotDescription {description.name!r}",
            "Name an existing site as ee_site, or give ee_body (and ee_offset) to add one",
        )
    body = _body(spec, description.ee_body, description)
    body.add_site(name=description.ee_site, pos=list(description.ee_offset), size=[0.005, 0, 0], rgba=[1, 0, 0, 0])


def _add_wrist_camera(spec: mujoco.MjSpec, description: RobotDescription) -> None:
    if description.wrist_camera_body is None:
        return
    body = _body(spec, description.wrist_camera_body, description)
    position = np.asarray(description.wrist_camera_offset, dtype=float)
    # Image up points from the body's z axis (the grasp axis) toward the camera: the fingers
    # appear at the bottom of the image, as with a camera clamped to the side of a real hand.
    up = np.array([position[0], position[1], 0.0])
    orientation = look_at_orientation(position, np.asarray(description.wrist_camera_target, dtype=float), up)
    body.add_camera(name="wrist", pos=list(position), quat=list(quaternions_xyzw_to_wxyz(orientation)), fovy=70.0)


def _add_world(spec: mujoco.MjSpec, front: CameraView) -> None:
    spec.add_texture(
        name="sky", type=mujoco.mjtTexture.mjTEXTURE_SKYBOX, builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
        rgb1=[0.75, 0.82, 0.90], rgb2=[0.25, 0.30, 0.38], width=256, height=256,
    )
    spec.add_texture(
        name="floor", type=mujoco.mjtTexture.mjTEXTURE_2D, builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
        rgb1=[0.42, 0.44, 0.47], rgb2=[0.34, 0.36, 0.39], width=300, height=300,
    )
    material = spec.add_material(name="floor", texrepeat=[6, 6])
    material.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "floor"
    spec.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[3, 3, 0.05], material="floor")
    directional = mujoco.mjtLightType.mjLIGHT_DIRECTIONAL
    spec.worldbody.add_light(name="top", pos=[0.3, 0, 2.5], dir=[0, 0, -1], type=directional, diffuse=[0.6] * 3)
    spec.worldbody.add_light(name="fill", pos=[2, 1, 2], dir=[-0.7, -0.35, -0.6], diffuse=[0.35] * 3, castshadow=False)
    orientation = quaternions_xyzw_to_wxyz(look_at_orientation(np.array(front.position), np.array(front.target)))
    spec.worldbody.add_camera(name="front", pos=list(front.position), quat=list(orientation), fovy=front.fovy)


def build_spec(
    description: RobotDescription = PANDA,
    model_path: str | Path | None = None,
    scene: SceneHook | None = None,
    timestep: float = 0.002,
    front_view: CameraView = FRONT_VIEW,
) -> mujoco.MjSpec:
    """The whole simulated scene as an uncompiled spec (see the module docstring for the steps).

    Parameters
    ----------
    description : RobotDescription
        Joint names, home, limits, gains, gripper, end-effector site, wrist camera.
    model_path : str or Path, optional
        URDF or MJCF of the robot; default: the Panda of ``pybullet_data``.
    scene : callable(spec) -> None, optional
        Adds scene content to ``spec.worldbody`` (and assets) before compiling. It may not
        remove robot parts; cameras ``"front"`` and ``"wrist"`` already exist.
    timestep : float
        Physics time step, seconds (0.002 = 500 Hz).
    front_view : CameraView
        Where the fixed ``"front"`` camera is and what it looks at.

    Returns
    -------
    mujoco.MjSpec
    """
    if not (np.isfinite(timestep) and 0 < timestep <= 0.002):
        raise ConfigError(f"physics timestep {timestep} s is outside (0, 0.002]", "build_spec", "Use 0.002 s (500 Hz)")
    spec, from_urdf = load_robot_spec(model_path if model_path is not None else panda_urdf_path())
    if from_urdf:
        _prepare_urdf_geoms(spec)
    spec.option.timestep = timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.enableflags |= mujoco.mjtEnableBit.mjENBL_SLEEP
    for body in spec.worldbody.find_all(mujoco.mjtObj.mjOBJ_BODY):
        body.gravcomp = 1.0
    _add_arm_actuators(spec, description)
    _add_gripper(spec, description)
    _add_end_effector_site(spec, description)
    _add_wrist_camera(spec, description)
    _add_world(spec, front_view)
    spec.visual.global_.offwidth, spec.visual.global_.offheight = _OFFSCREEN_SIZE
    spec.visual.quality.shadowsize = 1024
    if scene is not None:
        scene(spec)
    return spec


def compile_model(spec: mujoco.MjSpec, where: str = "simulated scene") -> mujoco.MjModel:
    """Compile a spec, turning MuJoCo's errors into :class:`ConfigError`."""
    try:
        return spec.compile()
    except ValueError as exc:
        raise ConfigError(f"MuJoCo cannot compile the scene ({exc})", where, "Check the scene hook and model") from None
