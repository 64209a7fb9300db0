"""The simulated robot's fast paths: the compiled IK step, batched physics steps, command checks, sleep.

Each fast path is checked against what it replaced (a NumPy reference of the same least squares,
stepping one physics step at a time) or against the behaviour it must keep (IK accuracy on
reachable poses, grasping an object that had fallen asleep).
"""

from __future__ import annotations

import math

import canalsa.robots.sim as sim  # first: it chooses MUJOCO_GL before mujoco is imported
import mujoco
import numpy as np
import pytest

from canalsa.robots.command_checks import PoseTarget, checked_pose
from canalsa.robots.sim import SimRobot
from canalsa.robots.sim.dls import NOT_FINITE, STEP_OK, dls_step, largest_gap
from canalsa.robots.sim.ik import DifferentialIK, IKFailure, IKSettings

DT = 0.01


@pytest.fixture(scope="module")
def panda() -> SimRobot:
    robot = SimRobot()
    yield robot
    robot.close()


def _reference_step(ik: DifferentialIK) -> np.ndarray:
    """The damped least squares of ik.py's docstring in plain NumPy (the solver before compilation)."""
    model, data, settings = ik._model, ik.configuration.data, ik.settings
    jac_p, jac_r = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    mujoco.mj_jacSite(model, data, jac_p, jac_r, ik._site)
    current, inverse, error_quat, rotation = np.zeros(4), np.zeros(4), np.zeros(4), np.zeros(3)
    mujoco.mju_mat2Quat(current, data.site_xmat[ik._site])
    mujoco.mju_negQuat(inverse, current)
    mujoco.mju_mulQuat(error_quat, ik._target_wxyz, inverse)
    mujoco.mju_quat2Vel(rotation, error_quat, 1.0)
    weights = np.r_[[settings.position_cost] * 3, [settings.orientation_cost] * 3]
    error = np.r_[ik._target_position - data.site_xpos[ik._site], rotation] * weights
    jacobian = np.vstack((jac_p, jac_r))[:, ik.arm_dofs] * weights[:, None]
    q = data.qpos[ik.arm_qpos]
    posture = settings.posture_cost**2
    hessian = jacobian.T @ jacobian + (posture + settings.damping + error @ error) * np.eye(len(q))
    step = np.linalg.solve(hessian, jacobian.T @ error + posture * (ik._home_arm - q))
    ratio = np.max(np.abs(step) / ik._step_limits)
    step = step / ratio if ratio > 1.0 else step
    return np.clip(step, ik._low_gain - 0.95 * q, ik._high_gain - 0.95 * q)


def _ik(robot: SimRobot) -> DifferentialIK:
    return DifferentialIK(robot.model, robot.description, robot.description.ee_site, IKSettings())


def _pose_at(robot: SimRobot, arm: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The end-effector pose (position (3,), scalar-last quaternion (4,)) at arm joints ``arm``."""
    data = mujoco.MjData(robot.model)
    data.qpos[robot._arm_qpos] = arm
    mujoco.mj_kinematics(robot.model, data)
    wxyz = np.zeros(4)
    mujoco.mju_mat2Quat(wxyz, data.site_xmat[robot._site])
    return data.site_xpos[robot._site].copy(), wxyz[[1, 2, 3, 0]]


# --- the compiled damped least squares ---------------------------------------------------------


def test_compiled_step_equals_the_numpy_least_squares(panda: SimRobot):
    """Near, far (the velocity limit acts) and turned targets: the same step as the NumPy solve."""
    ik = _ik(panda)
    home = np.asarray(panda.description.home)
    rng = np.random.default_rng(3)
    for k in range(30):
        arm = home + rng.uniform(-0.6, 0.6, size=home.shape)
        ik.reset(arm)
        position, orientation = _pose_at(panda, home + rng.uniform(-0.8, 0.8, size=home.shape))
        ik.set_target(position, orientation)
        expected = _reference_step(ik)
        before = ik.configuration.data.qpos[ik.arm_qpos].copy()
        positions, velocities = ik.solve(before)
        np.testing.assert_allclose(positions - before, expected, atol=1e-12)
        np.testing.assert_allclose(velocities, expected / ik.settings.period, atol=1e-9)


def test_ik_reaches_reachable_poses_to_half_a_millimetre(panda: SimRobot):
    """Poses of random arm configurations around home are reached (position and orientation).

    Not exactly: the small posture cost, pulling the elbow home, leaves a residual of a few tenths
    of a millimetre where the pose error and the posture balance.
    """
    ik = _ik(panda)
    home = np.asarray(panda.description.home)
    rng = np.random.default_rng(7)
    for k in range(10):
        position, orientation = _pose_at(panda, home + rng.uniform(-0.4, 0.4, size=home.shape))
        ik.reset(home)
        ik.set_target(position, orientation)
        arm = home
        for _ in range(300):  # 3 s of solves at 100 Hz, within the joint velocity limits
            arm, _ = ik.solve(arm)
        reached, turned = _pose_at(panda, arm)
        assert np.linalg.norm(reached - position) < 5e-4
        assert 2 * math.acos(min(1.0, abs(float(turned @ orientation)))) < 5e-3


def test_a_non_finite_target_is_refused_and_leaves_the_configuration_alone(panda: SimRobot):
    ik = _ik(panda)
    before = ik.configuration.data.qpos.copy()
    position, orientation = _pose_at(panda, np.asarray(panda.description.home))
    ik.set_target(position + [np.nan, 0.0, 0.0], orientation)
    with pytest.raises(IKFailure, match="non-finite"):
        ik.solve(before[ik.arm_qpos])
    np.testing.assert_array_equal(ik.configuration.data.qpos, before)


def test_kernel_status_and_largest_gap():
    qpos = np.array([0.1, -0.2, 0.3])
    arm = np.array([0, 2])
    assert largest_gap(qpos, arm, np.array([0.15, 0.0])) == pytest.approx(0.3)
    assert largest_gap(qpos, arm, np.array([np.nan, 0.3])) == math.inf
    jac = np.eye(3)[:, :2].T.copy()  # 2 x 3: rows for x, y; the kernel reads 3 rows
    jac_p, jac_r = np.vstack([jac, np.zeros((1, 3))]), np.zeros((3, 3))
    jac_p[2, 0] = 1.0
    args = dict(
        arm_qpos=arm, arm_dofs=np.array([0, 1]), jac_position=jac_p, jac_rotation=jac_r,
        site_position=np.zeros(3), site_wxyz=np.array([1.0, 0, 0, 0]), target_wxyz=np.array([1.0, 0, 0, 0]),
        weights=np.ones(6), posture_cost=1e-2, damping=1e-3, home_arm=np.zeros(2),
        step_limits=np.full(2, 10.0), low_gain=np.full(2, -9.5), high_gain=np.full(2, 9.5), limit_gain=0.95,
    )  # fmt: skip
    step = np.zeros(2)
    assert dls_step(qpos.copy(), target_position=np.array([0.01, 0.0, 0.0]), step=step, **args) == STEP_OK
    assert step[0] > 0.0
    inf_target = np.array([np.inf, 0.0, 0.0])
    untouched = qpos.copy()
    assert dls_step(untouched, target_position=inf_target, step=step, **args) == NOT_FINITE
    np.testing.assert_array_equal(untouched, qpos)


# --- physics steps between IK solves ----------------------------------------------------------


@pytest.mark.parametrize("dt", [0.01, 0.003, 0.0071, 0.02, 0.0])
def test_batched_steps_advance_exactly_like_one_step_at_a_time(dt):
    """The number of physics steps and IK solves per command is the one-step-at-a-time rule's."""
    robot = SimRobot(ik=IKSettings(rate=125.0))
    home = robot.state()
    timestep, period = robot.model.opt.timestep, robot._ik.settings.period
    time, end, next_ik, solves = 0.0, 0.0, 0.0, 0
    counted = []
    original = robot._control_tick

    def counting_tick():
        counted.append(robot.data.time)
        original()

    robot._control_tick = counting_tick
    for k in range(40):
        end += dt
        while time < end - 0.5 * timestep:  # the reference: the loop before batching
            if time >= next_ik - 0.5 * timestep:
                solves += 1
                next_ik += period
            time += timestep
        state = robot.command(home.position + [0.0, 0.001 * k, 0.0], home.orientation, 0.0, dt)
        assert state.time == pytest.approx(time, abs=1e-12)
    assert len(counted) == solves
    robot.close()


# --- command checks ------------------------------------------------------------------------------


def test_checked_pose_copies_normalises_and_clips():
    position, orientation = np.array([0.4, 0.0, 0.3]), np.array([0.0, 0.0, 0.0, 2.0])
    target = checked_pose(position, orientation, 1.7)
    assert isinstance(target, PoseTarget)
    position[0] = 9.0  # the caller's array may change later: the target keeps its own copy
    np.testing.assert_array_equal(target.position, [0.4, 0.0, 0.3])
    np.testing.assert_array_equal(target.orientation, [0.0, 0.0, 0.0, 1.0])
    assert target.gripper == 1.0
    assert checked_pose((0.4, 0, 0.3), [0, 0, 0, 1], np.float64(0.25)).gripper == 0.25
    assert checked_pose(np.array([1, 2, 3]), np.array([0, 0, 0, 1]), 0).position.dtype == float


@pytest.mark.parametrize(
    "position, orientation, gripper",
    [
        (np.array([[0.4, 0.0, 0.3]]), [0, 0, 0, 1], 0.0),  # shape (1, 3)
        (np.array(["a", "b", "c"]), [0, 0, 0, 1], 0.0),
        ([0.4, 0.0, 1e400], [0, 0, 0, 1], 0.0),
        ([0.4, 0.0, 0.3], np.array([0, 0, 0, 1j]), 0.0),
        ([0.4, 0.0, 0.3], [0, 0, 0, 1], np.array([0.5])),
        ([0.4, 0.0, 0.3], [0, 0, 0, 1], "open"),
        ([0.4, 0.0, 0.3], [0, 0, 0, 1], 10**400),
        ([0.4, 0.0, 0.3], [0, 0, 0, 1e-9], 0.0),
    ],
)
def test_checked_pose_rejects_what_is_not_a_finite_pose(position, orientation, gripper):
    assert "rejected command" in checked_pose(position, orientation, gripper)


# --- sleeping objects --------------------------------------------------------------------------


def test_resting_objects_sleep_and_a_grasp_wakes_and_carries_them():
    from canalsa.sim_tasks.episode import TaskEpisode

    episode = TaskEpisode.simulated("relocation", seed=0)
    arm = episode.robot.robot
    model, data = arm.model, arm.data
    arm.step(1.0)
    cubes = [model.body_treeid[b] for b in episode._bodies]
    assert all(data.tree_asleep[t] >= 0 for t in cubes)  # asleep: the table holds them still
    positions = episode.body_poses()[0].copy()
    arm.step(0.5)
    np.testing.assert_array_equal(episode.body_poses()[0], positions)
    # put the closed gripper on the first cube (the welds of the simplified grasp), then lift it
    top = positions[0] + [0.0, 0.0, 0.025]
    state = arm.state()
    for k in range(1, 301):
        state = arm.command(state.position + (top - state.position) * min(1.0, 0.02 * k), state.orientation, 0.0, DT)
        episode.step(state, 0.0)
    for _ in range(60):
        episode.step(arm.command(top, state.orientation, 1.0, DT), 1.0)
    assert episode.held == episode.rules.movables[0].name
    for k in range(100):
        state = arm.command(top + [0.0, 0.0, 0.001 * k], state.orientation, 1.0, DT)
        episode.step(state, 1.0)
    assert episode.body_poses()[0][0][2] > positions[0][2] + 0.08  # lifted with the hand
    for _ in range(150):
        episode.step(arm.command(state.position, state.orientation, 0.0, DT), 0.0)
    assert episode.held is None
    assert episode.body_poses()[0][0][2] == pytest.approx(positions[0][2], abs=0.003)  # fell back down
    episode.robot.close()


# --- determinism -------------------------------------------------------------------------------


@pytest.mark.parametrize("task, condition, seconds", [("laundry", "ours", 40.0), ("relocation", "geosacs", 30.0)])
def test_an_episode_run_twice_gives_the_same_session_log_byte_for_byte(tmp_path, task, condition, seconds):
    """Sleeping islands, batched steps, the compiled IK and the run loop's shortcuts keep a seeded
    episode reproducible: the same measures and the same session log, to the byte."""
    from canalsa.evaluation import StudyConfig, run_episode, study_design

    config = StudyConfig(tasks=(task,), participants=1, time_limit=seconds)
    spec = next(s for s in study_design(config) if s.condition == condition)
    first = run_episode(spec, session_log=str(tmp_path / "first.jsonl"))
    second = run_episode(spec, session_log=str(tmp_path / "second.jsonl"))
    assert first.simulated_seconds == second.simulated_seconds == pytest.approx(seconds, abs=0.02)
    assert first.measures == second.measures
    assert first.reach_outcomes == second.reach_outcomes
    log = (tmp_path / "first.jsonl").read_bytes()
    assert log == (tmp_path / "second.jsonl").read_bytes()
    assert log.count(b'"event": "path"') > 100  # the commanded trajectory is in it, not just a header
    if task == "laundry":
        assert first.measures.task_score > 0.0  # a garment was grasped, carried and dropped in the drum
