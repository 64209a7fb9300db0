"""The simulated robot: model loading, IK tracking, limits, gripper, bad commands, cameras."""

from __future__ import annotations

import dataclasses

import canalsa.robots.sim as sim  # first: it chooses MUJOCO_GL before mujoco is imported
import matplotlib.image as mpimg
import mujoco
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from canalsa.errors import ConfigError, FormatError
from canalsa.core.geometry import quaternions_wxyz_to_xyzw
from canalsa.robots import Robot, RobotState
from canalsa.robots.sim import PANDA, RobotDescription, SimRobot, build_spec, compile_model
from canalsa.robots.sim.gl_backend import choose_gl_backend
from canalsa.robots.sim.model import load_robot_spec
from canalsa.robots.sim.obj_meshes import read_obj_parts

DT = 0.01  # controller period of the tests, seconds (100 Hz)
DOWN = np.array([1.0, 0.0, 0.0, 0.0])  # x, y, z, w: half a turn about x, the tool points down


@pytest.fixture(scope="module")
def panda() -> SimRobot:
    robot = SimRobot()
    yield robot
    robot.close()


@pytest.fixture
def robot(panda: SimRobot) -> SimRobot:
    panda.reset()
    return panda


def hold(robot: SimRobot, position, orientation, seconds: float, gripper: float = 0.0) -> RobotState:
    for _ in range(int(round(seconds / DT))):
        state = robot.command(position, orientation, gripper, DT)
    return state


# --- model -------------------------------------------------------------------------------------


def test_panda_model_has_arm_gripper_site_and_cameras(panda: SimRobot):
    model = panda.model
    assert model.opt.timestep <= 0.002
    actuators = [model.actuator(i).name for i in range(model.nu)]
    assert actuators == [f"{joint}_position" for joint in PANDA.arm_joints] + ["gripper"]
    assert model.site("ee").id >= 0
    assert set(panda.cameras.names) == {"front", "wrist"}
    assert model.neq == 1 and model.eq_type[0] == mujoco.mjtEq.mjEQ_JOINT  # URDF mimic: finger 2 follows finger 1
    visual = [g for g in range(model.ngeom) if model.geom_group[g] == 1]
    hidden = [g for g in range(model.ngeom) if model.geom_group[g] == sim.model.HIDDEN_GEOM_GROUP]
    assert len(visual) > 20 and len(hidden) == 11  # multi-material visual meshes split; 11 collision meshes
    assert all(model.geom_contype[g] == 0 for g in visual)
    # every visual mesh keeps all its triangles (MuJoCo alone reads only the first OBJ object)
    hand = model.body("panda_hand").id
    hand_faces = sum(model.mesh_facenum[model.geom_dataid[g]] for g in visual if model.geom_bodyid[g] == hand)
    assert hand_faces > 7000


def test_reset_puts_the_tool_in_front_pointing_down(robot: SimRobot):
    state = robot.reset()
    assert isinstance(robot, Robot)
    np.testing.assert_allclose(state.position, [0.45, 0.0, 0.45], atol=2e-3)
    np.testing.assert_allclose(Rotation.from_quat(state.orientation).apply([0, 0, 1]), [0, 0, -1], atol=1e-3)
    np.testing.assert_allclose(state.joint_positions, PANDA.home)
    assert state.time == 0.0 and state.gripper == 0.0 and state.ok and state.error == ""
    with pytest.raises(dataclasses.FrozenInstanceError):
        state.time = 1.0
    with pytest.raises(ValueError):
        state.position[0] = 1.0


def test_quaternion_convention_round_trip(robot: SimRobot):
    state = robot.state()
    site_matrix = robot.data.site_xmat[robot.model.site("ee").id].reshape(3, 3)
    np.testing.assert_allclose(Rotation.from_quat(state.orientation).as_matrix(), site_matrix, atol=1e-9)
    wxyz = np.empty(4)
    mujoco.mju_mat2Quat(wxyz, site_matrix.ravel())
    np.testing.assert_allclose(quaternions_wxyz_to_xyzw(wxyz), state.orientation, atol=1e-9)
    # commanding the measured pose back does not move the robot
    after = hold(robot, state.position, state.orientation, 0.3)
    assert np.linalg.norm(after.position - state.position) < 2e-4
    assert after.orientation_error < 1e-3


# --- tracking ----------------------------------------------------------------------------------


@pytest.mark.parametrize("direction", [(0.0, 1.0, 0.0), (0.0, 0.0, 1.0), (-1.0, 0.0, 0.0)])
def test_tracks_a_20_cm_line_at_6_cm_per_second(robot: SimRobot, direction):
    start = np.array([0.45, -0.05, 0.40])
    end = start + 0.20 * np.asarray(direction)
    hold(robot, start, DOWN, 1.0)
    n = int(round(0.20 / 0.06 / DT))
    errors = [robot.command(start + (end - start) * k / n, DOWN, 0.0, DT).position_error for k in range(n + 1)]
    assert max(errors) < 0.01
    held = hold(robot, end, DOWN, 0.5)
    assert held.position_error < 0.005 and held.orientation_error < 0.01
    np.testing.assert_allclose(held.time, 1.0 + (n + 1) * DT + 0.5, atol=1e-9)


@pytest.mark.parametrize(("axis", "angle"), [("z", 1.0), ("y", 0.45), ("x", -0.45)])
def test_tracks_orientation(robot: SimRobot, axis, angle):
    home = robot.state()
    errors = []
    for k in range(101):  # the rotation over 1 s
        target = (Rotation.from_euler(axis, angle * k / 100) * Rotation.from_quat(home.orientation)).as_quat()
        state = robot.command(home.position, target, 0.0, DT)
        errors.append((state.orientation_error, state.position_error))
    assert np.max(errors, axis=0)[0] < 0.06 and np.max(errors, axis=0)[1] < 0.01
    held = hold(robot, home.position, target, 0.5)
    assert held.orientation_error < 0.005 and held.position_error < 0.005


def test_unreachable_targets_respect_joint_and_velocity_limits(robot: SimRobot):
    limits = robot.joint_limits
    speed = np.asarray(PANDA.velocity_limits)
    home = robot.state()
    for target in ([1.5, 0.0, 0.5], [-0.5, 0.0, 0.4], [0.4, 0.0, -0.3], [0.2, 0.0, 0.1]):
        previous, measured = robot.joint_targets, robot.reset().joint_positions
        for _ in range(200):
            state = robot.command(np.array(target), home.orientation, 0.0, DT)
            targets = robot.joint_targets
            assert np.all(targets >= limits[:, 0] - 1e-6) and np.all(targets <= limits[:, 1] + 1e-6)
            if np.max(np.abs(previous - measured)) <= sim.IKSettings().resync_threshold:  # no re-seed this tick
                assert np.all(np.abs(targets - previous) <= speed * DT * (1 + 1e-6))
            previous, measured = targets, state.joint_positions
            q = state.joint_positions
            assert np.all(q >= limits[:, 0] - 5e-3) and np.all(q <= limits[:, 1] + 5e-3)  # soft physical stops
            assert state.ok and np.all(np.isfinite(q))
    assert state.position[2] > -0.01  # the floor stopped the hand


def test_gripper_closes_and_opens_both_fingers(robot: SimRobot):
    home = robot.state()
    fingers = [robot.model.joint(name).qposadr[0] for name in PANDA.finger_joints]
    for closure, width in ((1.0, 0.0), (0.0, 0.04), (0.5, 0.02)):
        state = hold(robot, home.position, home.orientation, 0.5, gripper=closure)
        assert state.gripper == pytest.approx(closure, abs=0.01)
        np.testing.assert_allclose(robot.data.qpos[fingers], width, atol=5e-4)
    assert hold(robot, home.position, home.orientation, 0.1, gripper=7.0).gripper > 0.5  # clipped to 1


# --- bad input never crashes the loop -----------------------------------------------------------


@settings(max_examples=25, deadline=None)
@given(
    position=st.sampled_from([[np.nan, 0, 0.4], [0.4, np.inf, 0.4], [0.4, 0.0], "abc", None]),
    orientation=st.sampled_from([DOWN, [np.nan, 0, 0, 1], [0, 0, 0, 0], [1, 0, 0]]),
    gripper=st.sampled_from([0.0, np.nan, None]),
)
def test_rejected_command_holds_the_robot(panda: SimRobot, position, orientation, gripper):
    home = panda.reset()
    state = panda.command(position, orientation, gripper, 0.2)
    assert not state.ok and "rejected" in state.error
    assert state.time == pytest.approx(0.2)
    assert np.linalg.norm(state.position - home.position) < 1e-3
    assert panda.command(home.position, home.orientation, 0.0, DT).ok  # the next good command clears it


def test_ik_failure_holds_the_targets_and_is_reported(robot: SimRobot, monkeypatch):
    def no_solution(*args, **kwargs):
        raise sim.ik.mink.NoSolutionFound("daqp")

    home = robot.state()
    targets = robot.joint_targets
    monkeypatch.setattr(sim.ik.mink, "solve_ik", no_solution)
    state = robot.command(home.position + [0, 0.1, 0], home.orientation, 0.0, 0.1)
    assert not state.ok and "IK found no solution" in state.error
    np.testing.assert_array_equal(robot.joint_targets, targets)
    assert np.linalg.norm(state.position - home.position) < 1e-3
    monkeypatch.undo()
    assert robot.command(home.position, home.orientation, 0.0, DT).ok


@pytest.mark.parametrize("dt", [-0.01, np.nan, np.inf, 11.0, "soon"])
def test_rejected_dt_does_not_advance(robot: SimRobot, dt):
    home = robot.state()
    state = robot.command(home.position, home.orientation, 0.0, dt)
    assert not state.ok and "dt" in state.error and state.time == 0.0
    assert not robot.step(dt).ok


# --- cameras -----------------------------------------------------------------------------------


def test_cameras_render_the_robot(robot: SimRobot, tmp_path):
    front = robot.render("front", 640, 480)
    wrist = robot.render("wrist", 320, 240)
    assert front.shape == (480, 640, 3) and front.dtype == np.uint8 and wrist.shape == (240, 320, 3)
    for name, image in (("front", front), ("wrist", wrist)):
        path = tmp_path / f"{name}.png"
        mpimg.imsave(path, image)
        saved = mpimg.imread(path)[..., :3]
        assert saved.std() > 0.04, f"{name} image is blank"
    hold(robot, np.array([0.45, 0.25, 0.45]), DOWN, 1.0)  # the arm swings to the user's right
    moved = robot.render("front", 640, 480)
    changed = np.abs(moved.astype(int) - front.astype(int)).max(axis=2) > 30
    assert changed.mean() > 0.02
    columns = np.flatnonzero(changed.any(axis=0))
    assert columns.max() > 400  # world +y is the image's right, as the user sees it


def test_camera_errors_are_clear(panda: SimRobot):
    with pytest.raises(ConfigError, match="no camera named 'top'"):
        panda.render("top")
    with pytest.raises(ConfigError, match="image size"):
        panda.render("front", 4000, 3000)


def test_front_camera_looks_at_its_target(panda: SimRobot):
    camera = panda.data.camera("front")
    axis = -camera.xmat.reshape(3, 3)[:, 2]
    expected = np.subtract(sim.FRONT_VIEW.target, sim.FRONT_VIEW.position)
    np.testing.assert_allclose(axis, expected / np.linalg.norm(expected), atol=1e-9)
    np.testing.assert_allclose(camera.xpos, sim.FRONT_VIEW.position)


def test_gl_backend_respects_the_users_choice(monkeypatch):
    monkeypatch.setenv("MUJOCO_GL", "osmesa")
    assert choose_gl_backend() == "osmesa"


# --- pluggable models and scenes ----------------------------------------------------------------


def test_scene_hook_adds_objects_that_fall_and_are_ignored_by_the_ik(tmp_path):
    def add_cube(spec: mujoco.MjSpec) -> None:
        body = spec.worldbody.add_body(name="cube", pos=[0.5, -0.4, 0.3])
        body.add_freejoint()
        body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.025] * 3, rgba=[0.9, 0.3, 0.2, 1])

    robot = SimRobot(scene=add_cube)
    home = robot.state()
    state = hold(robot, home.position + [0, 0.05, 0], home.orientation, 1.0)
    assert state.position_error < 0.005
    np.testing.assert_allclose(robot.data.body("cube").xpos, [0.5, -0.4, 0.025], atol=2e-3)  # on the floor


SIX_DOF_ARM = """
<mujoco model="six">
  <compiler angle="radian"/>
  <worldbody>
    <geom type="cylinder" size="0.06 0.05" pos="0 0 0.05"/>
    <body name="l1" pos="0 0 0.1">
      <joint name="j1" axis="0 0 1" range="-3 3"/>
      <geom type="capsule" fromto="0 0 0.05 0 0 0.2" size="0.04"/>
      <body name="l2" pos="0 0 0.2">
        <joint name="j2" axis="0 1 0" range="-2 2"/>
        <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.035"/>
        <body name="l3" pos="0.3 0 0">
          <joint name="j3" axis="0 1 0" range="-2.5 2.5"/>
          <geom type="capsule" fromto="0 0 0 0.2 0 0" size="0.03"/>
          <body name="l4" pos="0.25 0 0">
            <joint name="j4" axis="1 0 0" range="-3 3"/>
            <geom type="capsule" fromto="0 0 0 0.05 0 0" size="0.025"/>
            <body name="l5" pos="0.05 0 0">
              <joint name="j5" axis="0 1 0" range="-2 2"/>
              <geom type="capsule" fromto="0 0 0 0.05 0 0" size="0.025"/>
              <body name="l6" pos="0.05 0 0">
                <joint name="j6" axis="1 0 0" range="-3 3"/>
                <geom type="box" size="0.02 0.03 0.03" pos="0.02 0 0"/>
                <site name="tool" pos="0.06 0 0"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
"""


def test_another_arm_plugs_in_from_an_mjcf_file(tmp_path):
    path = tmp_path / "six.xml"
    path.write_text(SIX_DOF_ARM)
    description = RobotDescription(
        name="six",
        arm_joints=("j1", "j2", "j3", "j4", "j5", "j6"),
        home=(0.0, -0.6, 1.2, 0.0, 0.6, 0.0),
        velocity_limits=(2.0,) * 6,
        effort_limits=(80.0,) * 6,
        stiffness=(2000.0,) * 6,
    )
    degrees = tmp_path / "six_degrees.xml"  # MJCF's default angle unit: the ranges become +-3 degrees
    degrees.write_text(SIX_DOF_ARM.replace('<compiler angle="radian"/>', ""))
    with pytest.raises(ConfigError, match="home position -0.6 rad of joint 'j2' is outside its range"):
        SimRobot(model_path=degrees, description=description, ee_site="tool")
    robot = SimRobot(model_path=path, description=description, ee_site="tool")
    assert robot.cameras.names == ("front",) and robot.model.nu == 6
    home = robot.state()
    assert home.gripper == 0.0
    state = hold(robot, home.position + [0.0, 0.04, -0.03], home.orientation, 1.5)
    assert state.position_error < 0.005 and state.orientation_error < 0.01


def test_description_and_model_errors_say_what_to_fix(tmp_path):
    with pytest.raises(ConfigError, match="home has 2 values for 7 arm joints"):
        dataclasses.replace(PANDA, home=(0.0, 0.0))
    with pytest.raises(ConfigError, match="no joint named 'elbow'"):
        SimRobot(description=dataclasses.replace(PANDA, arm_joints=("elbow",) + PANDA.arm_joints[1:]))
    with pytest.raises(ConfigError, match="no site named 'tcp'"):
        build_spec(dataclasses.replace(PANDA, ee_site="tcp", ee_body=None))
    with pytest.raises(FormatError, match="not found"):
        SimRobot(model_path=tmp_path / "missing.urdf")
    with pytest.raises(ConfigError, match="timestep"):
        build_spec(timestep=0.01)


def test_urdf_mesh_paths_are_resolved_and_obj_materials_split(tmp_path):
    meshes = tmp_path / "my_robot" / "meshes"
    meshes.mkdir(parents=True)
    (meshes / "box.mtl").write_text("newmtl red\nKd 1 0 0\nnewmtl grey\nKd 0.25 0.25 0.25\nd 0.5\n")
    vertices = "".join(f"v {x} {y} {z}\n" for x in (0, 0.1) for y in (0, 0.1) for z in (0, 0.1))
    faces = {"red": "1 2 4 3|5 7 8 6", "grey": "1 5 6 2|3 4 8 7|-8 -6 -2 -4|2 6 8 4"}  # -8 is vertex 1
    lines = []
    for name, quads in faces.items():
        lines += [f"o {name}_part", f"usemtl {name}"]
        lines += ["f " + " ".join(f"{v}/1/1" for v in quad.split()) for quad in quads.split("|")]
    objects = "\n".join(lines) + "\n"
    (meshes / "box.obj").write_text("mtllib box.mtl\n" + vertices + "vt 0 0\nvn 0 0 1\n" + objects)
    urdf = tmp_path / "my_robot" / "urdf" / "robot.urdf"
    urdf.parent.mkdir()
    urdf.write_text(
        '<robot name="r"><link name="base"/>'
        '<link name="arm"><inertial><mass value="1"/>'
        '<inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>'
        '<visual><geometry><mesh filename="package://my_robot/meshes/box.obj"/></geometry></visual>'
        '<collision><geometry><mesh filename="../meshes/box.obj"/></geometry></collision></link>'
        '<joint name="j" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>'
        '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>'
    )
    parts = read_obj_parts(meshes / "box.obj")
    assert [p.material for p in parts] == ["red", "grey"]
    assert [len(p.faces) for p in parts] == [4, 8] and len(parts[0].vertices) == 8
    np.testing.assert_array_equal(parts[1].faces[4], [0, 2, 6])  # negative (relative) indices resolved
    assert parts[0].normals.shape == (1, 3) and parts[0].face_normals.shape == (4, 3)
    assert parts[1].rgba == (0.25, 0.25, 0.25, 0.5)
    spec, from_urdf = load_robot_spec(urdf)
    assert from_urdf
    assert compile_model(spec).mesh_facenum.tolist() == [4]  # MuJoCo alone reads the first OBJ object only
    description = RobotDescription("one", ("j",), (0.0,), (1.0,), (1.0,), (10.0,), ee_body="arm")
    model = compile_model(build_spec(description, urdf))
    visual = [g for g in range(model.ngeom) if model.geom_group[g] == 1]
    assert sum(model.mesh_facenum[model.geom_dataid[g]] for g in visual) == 12
    colours = model.geom_rgba[visual]
    np.testing.assert_allclose(colours, [[1, 0, 0, 1], [0.25, 0.25, 0.25, 0.5]])
    with pytest.raises(FormatError, match="mesh file 'package://my_robot/meshes/gone.obj' not found"):
        urdf.write_text(urdf.read_text().replace("box.obj\"/></geometry></visual>", "gone.obj\"/></geometry></visual>"))
        load_robot_spec(urdf)
