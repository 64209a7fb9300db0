"""The motion envelope and the tracking watchdog: limits, the approach, stuck and lagging arms.

The run loop is driven tick by tick with fake robots (no simulator), so every test waits on the
states the loop reaches, not on wall-clock time.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from canalsa.core.build import canal_from_directrix
from canalsa.control import ControllerConfig, Intent
from canalsa.control.approach import approach_poses, check_approach, motion_profile
from canalsa.control.envelope import PANDA_WORKSPACE, MotionEnvelope, Workspace
from canalsa.errors import ConfigError, SafetyError
from canalsa.robots import GuardedRobot, Robot, RobotState
from canalsa.runner import RunConfig, Runner
from canalsa.study.session_measures import summarize_session

from conftest import arch_points
from test_controller import ARCH, make
from test_faults import DT, FakeRobot, Feed

CONFIG = ControllerConfig()
START = ARCH.centers[0]


def angle(a, b) -> float:
    """Angle between two orientations, rad (atan2: accurate for tiny angles too)."""
    relative = (Rotation.from_quat(a).inv() * Rotation.from_quat(b)).as_quat()
    return 2.0 * math.atan2(float(np.linalg.norm(relative[:3])), abs(float(relative[3])))


def runner_on(robot, intent_at=lambda now: Intent(start=now < DT / 2), **settings_) -> Runner:
    """A headless run loop at 100 Hz on the arch canal, the fixed mapping, with ``settings_``."""
    return Runner(make(**settings_), robot, Feed(intent_at), config=RunConfig(realtime=False), clock=lambda: 0.0)


def tick_until(runner: Runner, condition, seconds: float = 30.0) -> float:
    """Tick until ``condition()``; returns the controller time then (fails after ``seconds``)."""
    for _ in range(round(seconds / runner.dt)):
        runner.tick(runner.ticks * runner.dt)
        if condition():
            return runner.controller.time
    pytest.fail(f"not reached within {seconds} s of controller time")


# ------------------------------------------------------------------------------- the limiter
poses = st.tuples(
    st.lists(st.floats(allow_nan=True, allow_infinity=True, width=64), min_size=3, max_size=3),
    st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4),
    st.one_of(st.floats(0.0, 0.5), st.sampled_from([math.nan, -0.01, math.inf, 5.0, 1e-300])),
)
finite_targets = st.lists(st.floats(-3.0, 3.0), min_size=3, max_size=3)


@settings(max_examples=80, deadline=None)
@given(steps=st.lists(st.tuples(st.one_of(finite_targets, poses.map(lambda p: p[0])), poses.map(lambda p: p[1]),
                                poses.map(lambda p: p[2]), st.integers(1, 40)), min_size=1, max_size=10))  # fmt: skip
def test_the_envelope_never_exceeds_its_limits_leaves_the_workspace_or_commands_nan(steps):
    envelope = MotionEnvelope(CONFIG, PANDA_WORKSPACE, (0.45, 0.0, 0.45), (1.0, 0.0, 0.0, 0.0))
    position, orientation = np.array(envelope.position), np.array(envelope.orientation)
    velocity = np.zeros(3)
    for target, quaternion, dt, ticks in steps:
        for _ in range(ticks):
            clamped = envelope.counts().workspace_clamped
            p, q = envelope.limit(target, quaternion, dt)
            p, q = np.array(p), np.array(q)
            assert np.all(np.isfinite(p)) and np.all(np.isfinite(q))
            assert abs(np.linalg.norm(q) - 1.0) < 1e-9
            assert not PANDA_WORKSPACE.problem(p)
            step = float(np.linalg.norm(p - position))
            turn = angle(orientation, q)
            if not (isinstance(dt, float) and 1e-300 < dt < math.inf):
                assert step == 0.0 and turn == 0.0, "a broken (or too short) dt moves nothing"
                continue
            assert step <= min(CONFIG.max_speed * dt, CONFIG.max_jump) * (1 + 1e-9) + 1e-15
            assert turn <= min(CONFIG.max_angular_speed * dt, CONFIG.max_angular_jump) * (1 + 1e-6) + 1e-12
            new_velocity = (p - position) / dt
            if envelope.counts().workspace_clamped == clamped and dt > 1e-200:
                change = float(np.linalg.norm(new_velocity - velocity))
                assert change <= CONFIG.max_acceleration * dt * (1 + 1e-9) + 1e-15 / dt  # rounding of p
            position, orientation, velocity = p, q, new_velocity


def test_a_held_target_is_reached_exactly_and_a_fast_one_only_at_the_limits():
    envelope = MotionEnvelope(CONFIG, PANDA_WORKSPACE, (0.45, 0.0, 0.45), (1.0, 0.0, 0.0, 0.0))
    goal = (0.45, 0.3, 0.45)
    for _ in range(400):
        envelope.limit(goal, (1.0, 0.0, 0.0, 0.0), 0.01)
    assert envelope.position == goal
    assert envelope.counts().speed_limited > 0
    envelope.limit((math.nan, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0), 0.01)
    envelope.limit(goal, (0.0, 0.0, 0.0, 0.0), 0.01)
    assert envelope.counts().rejected == 2 and envelope.position == goal, "the last good target is kept"


def test_the_jump_bound_holds_whatever_the_time_step():
    envelope = MotionEnvelope(CONFIG, Workspace(), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))
    envelope.limit((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0), 0.01)  # caught up: full speed from here
    p, q = envelope.limit((1.0, 0.0, 0.0), Rotation.from_rotvec([0, 0, 1.0]).as_quat(), 5.0)
    assert math.dist(p, (0.0, 0.0, 0.0)) == pytest.approx(CONFIG.max_jump)
    assert angle((0.0, 0.0, 0.0, 1.0), q) == pytest.approx(CONFIG.max_angular_jump)


def test_workspace_clamps_into_the_box_and_the_reach_sphere_and_says_why():
    workspace = Workspace(box_min=(-1, -1, 0), box_max=(1, 1, 1), reach_center=(0, 0, 0.3), reach=0.8, name="arm")
    assert workspace.clamp((0.1, 0.2, 0.3)) == ((0.1, 0.2, 0.3), False)
    (x, y, z), moved = workspace.clamp((5.0, 0.0, -1.0))
    assert moved and z >= 0.0 and math.dist((x, y, z), (0, 0, 0.3)) == pytest.approx(0.8)
    assert "0.9 m from the arm's shoulder, beyond its reach of 0.8 m" in workspace.problem((0.9, 0.0, 0.3))
    assert "z = -0.5 m is outside the arm's box" in workspace.problem((0.0, 0.0, -0.5))
    with pytest.raises(ConfigError, match="is empty"):
        Workspace(box_min=(0, 0, 0), box_max=(1, -1, 1))
    with pytest.raises(ConfigError, match="reach"):
        Workspace(reach=-1.0)


def test_the_rosbridge_configuration_reads_a_workspace_table(tmp_path):
    from canalsa.robots.rosbridge import load_rosbridge_config

    path = tmp_path / "robot.toml"
    path.write_text("[workspace]\nbox_min = [-0.2, -0.8, 0.0]\nbox_max = [0.9, 0.8, 1.2]\nreach = 0.9\n")
    workspace = load_rosbridge_config(path).workspace
    assert workspace.box_max == (0.9, 0.8, 1.2) and workspace.reach == 0.9
    path.write_text("[workspace]\nreach = 'far'\n")
    with pytest.raises(ConfigError, match="workspace"):
        load_rosbridge_config(path)


# ------------------------------------------------------------------------------ the approach
def test_motion_profile_starts_and_ends_at_rest_and_respects_the_rate():
    dt, rate = 0.01, 0.2
    u = motion_profile(rate, dt)
    assert u[-1] == 1.0 and np.all(np.diff(u) >= 0)
    speeds = np.diff(np.r_[0.0, u]) / dt
    assert speeds.max() <= rate * (1 + 1e-9) and speeds[0] < 0.05 * rate and speeds[-1] < 0.05 * rate
    assert len(u) * dt == pytest.approx(1.0 / rate + 0.5, abs=dt)
    short = motion_profile(100.0, dt)  # too short to reach the rate: a triangle
    assert short[-1] == 1.0 and len(short) * dt == pytest.approx(2.0 * math.sqrt(0.5 / 100.0), abs=dt)


def test_an_approach_from_one_metre_is_refused_then_driven_within_the_speed_limit():
    far = START + np.array([0.0, 1.0, 0.0])
    robot = FakeRobot(position=far, orientation=Rotation.from_rotvec([0.0, 0.5, 0.0]).as_quat())
    runner = runner_on(robot)
    with pytest.raises(SafetyError, match=r"1\.000 m from the arm, farther than approach_max_distance = 0\.5 m"):
        runner.approach()
    assert robot.commands == [], "nothing moves before the checks"
    state = runner.approach(allow_far=True)
    np.testing.assert_allclose(state.position, START, atol=1e-12)
    positions = np.array([c[0] for c in robot.commands])
    speeds = np.linalg.norm(np.diff(positions, axis=0), axis=1) / DT
    assert speeds.max() <= CONFIG.approach_speed * (1 + 1e-9) and CONFIG.approach_speed <= CONFIG.max_speed
    turns = [angle(a[1], b[1]) / DT for a, b in zip(robot.commands, robot.commands[1:])]
    assert max(turns) <= CONFIG.approach_angular_speed * (1 + 1e-6)
    # The duration follows from the distance: 1 m at 0.15 m/s, ramps of 0.5 s, then 0.5 s settle.
    assert len(robot.commands) * DT == pytest.approx(1.0 / 0.15 + 0.5 + 0.5, abs=0.02)


def test_a_canal_beyond_reach_is_refused_before_anything_moves():
    shifted = canal_from_directrix(arch_points() + [5e5, 0.0, 0.0], 0.03)
    robot = GuardedRobot(FakeRobot(position=(0.45, 0.0, 0.45)), workspace=PANDA_WORKSPACE)
    runner = Runner(make(shifted), robot, Feed(lambda now: Intent()), config=RunConfig(realtime=False))
    with pytest.raises(SafetyError, match="leaves the robot's workspace at disk 0.*x = 5e\\+05 m is outside"):
        runner.approach(allow_far=True)
    assert robot.robot.commands == []
    reach = canal_from_directrix(arch_points() * [1.0, 2.2, 1.0], 0.03)  # 0.88 m to each side: in the box
    with pytest.raises(SafetyError, match="beyond its reach of 0.96 m"):
        check_approach(reach, (0.45, 0.0, 0.45), PANDA_WORKSPACE, CONFIG, allow_far=True)


def test_the_approach_joins_the_canal_at_its_entry_and_goes_down_the_canal():
    start = (np.array([0.45, 0.0, 0.6]), np.array([1.0, 0.0, 0.0, 0.0]))
    goal = ARCH.disk_at(0.0)
    poses = approach_poses(ARCH, start, (np.asarray(goal.center), np.asarray(goal.orientation)), CONFIG, DT, 0.1)
    entry = np.asarray(ARCH.disk_at(0.1).center)
    nearest = min(range(len(poses)), key=lambda k: np.linalg.norm(poses[k][0] - entry))
    assert np.linalg.norm(poses[nearest][0] - entry) < 1e-9, "the approach passes through the entry disk"
    for position, _ in poses[nearest:]:  # then along the directrix all the way down
        assert min(np.linalg.norm(ARCH.centers - position, axis=1)) < ARCH.spacing
    np.testing.assert_allclose(poses[-1][0], goal.center)


def test_a_clean_run_logs_no_safety_event():
    robot = FakeRobot()
    runner = runner_on(robot)
    runner.approach()
    result = runner.run(duration=2.0)
    summary = summarize_session(runner.controller.log)
    assert summary.safety_events == 0, runner.controller.log.of_kind("safety")
    assert result.tracking_loss is None and summary.tracking_losses == 0


# ------------------------------------------------------------------------------ the watchdog
class LaggingRobot(FakeRobot):
    """Follows its commands with a first-order lag of time constant ``tau`` (seconds)."""

    def __init__(self, tau: float, **kwargs):
        super().__init__(**kwargs)
        self.tau = tau

    def command(self, position, orientation, gripper, dt):
        self.commands.append((tuple(map(float, position)), tuple(map(float, orientation)), float(gripper), float(dt)))
        old = self._state
        alpha = 1.0 - math.exp(-dt / self.tau) if dt > 0 else 0.0
        moved = old.position + alpha * (np.asarray(position) - old.position)
        self._state = RobotState(moved, orientation, gripper, old.joint_positions, old.time + dt)
        return self.state()


def test_a_stuck_arm_pauses_the_run_within_the_grace_time_and_start_resumes():
    robot = FakeRobot()
    presses = {0.0}
    runner = runner_on(robot, lambda now: Intent(start=round(now, 6) in presses))
    tick_until(runner, lambda: runner.controller.time >= 0.5)
    robot.frozen = True  # the arm is blocked: its measured pose stops moving, it still says ok
    stuck = runner.robot_state.position.copy()
    parted = tick_until(runner, lambda: runner.robot.envelope.watchdog.largest_error > 0.03 and
                        math.dist(runner.command.position, stuck) > 0.03)  # fmt: skip
    paused = tick_until(runner, lambda: runner.controller.state == "paused", seconds=1.0)
    assert paused - parted <= CONFIG.tracking_grace + 2 * DT
    log = runner.controller.log
    (lost,) = log.of_kind("tracking_lost")
    assert lost["position_error"] > 0.03 and "tracking lost" in lost["reason"]
    assert log.of_kind("pause")[-1]["reason"] == "tracking_lost"
    assert not runner.robot_state.ok and "press start to resume" in runner.robot_state.error
    held = len(robot.commands)
    for _ in range(50):
        runner.tick(runner.ticks * DT)
    assert runner.controller.state == "paused", "it waits for the user"
    assert {c[0] for c in robot.commands[held - 1 :]} == {tuple(stuck)}, "the arm is held where it is"
    summary = summarize_session(log)
    assert not summary.completed and summary.incomplete_reason.startswith("tracking lost")

    robot.frozen = False  # freed; the user presses start
    presses.add(round(runner.ticks * DT, 6))
    runner.tick(runner.ticks * DT)
    assert runner.controller.state == "running" and runner.robot_state.ok
    assert log.of_kind("tracking_resumed")
    for _ in range(100):
        runner.tick(runner.ticks * DT)
    steps = [math.dist(a[0], b[0]) / DT for a, b in zip(robot.commands[held:], robot.commands[held + 1 :])]
    assert max(steps) <= CONFIG.approach_speed * (1 + 1e-9), "it glides back to the command at the approach speed"
    assert runner.robot.tracking_losses == 1


def test_normal_lag_does_not_trip_the_watchdog_but_an_arm_that_cannot_follow_does():
    quick = LaggingRobot(tau=0.05)  # 6 cm/s x 0.05 s: 3 mm behind, like the simulated Panda
    runner = runner_on(quick, speed_levels=(0.03, 0.06, 0.1), initial_speed_level=2)
    runner.run(duration=8.0)
    assert runner.robot.tracking_losses == 0 and runner.controller.state != "paused"
    slow = LaggingRobot(tau=1.0)  # 10 cm behind at 10 cm/s
    runner = runner_on(slow, speed_levels=(0.03, 0.06, 0.1), initial_speed_level=2)
    tick_until(runner, lambda: runner.controller.state == "paused")
    assert runner.robot.tracking_losses == 1
    assert runner.controller.log.of_kind("pause")[-1]["reason"] == "tracking_lost"


def test_an_arm_that_stops_during_the_approach_ends_it_with_a_clear_error():
    robot = FakeRobot(position=START + np.array([0.0, 0.3, 0.0]))
    robot.frozen = True
    runner = runner_on(robot)
    with pytest.raises(SafetyError, match="tracking lost.*during the approach"):
        runner.approach()
    assert runner.robot.tracking_loss is not None


def test_a_guarded_robot_is_a_robot_and_is_not_wrapped_twice():
    from canalsa.robots import guarded

    robot = GuardedRobot(FakeRobot())
    assert isinstance(robot, Robot) and guarded(robot) is robot
    assert runner_on(robot).robot is robot
    assert robot.frozen is False, "anything else is the wrapped robot's"


def test_the_viewer_status_shows_the_tracking_loss():
    pytest.importorskip("viser")
    from canalsa.viewer.panel import STATUS_LINES, status_markdown

    command = make().current_command()
    text = status_markdown(command, 1.0, alert="tracking lost: the arm stayed 4.0 cm from the command")
    assert "⚠ **tracking lost: the arm stayed 4.0 cm" in text and len(text.split("  \n")) == STATUS_LINES


def test_a_start_farther_than_the_limit_is_accepted_with_approach_far_on_the_command_line(tmp_path):
    pytest.importorskip("mujoco")
    from canalsa.cli import main

    from canalsa.core.build import build_canal
    from canalsa.tasks import bundled_demonstrations

    canal = build_canal(bundled_demonstrations("laundry"))
    path = canal.save(tmp_path / "laundry.npz")  # its start, in the basket, is 0.55 m from the Panda's home pose
    args = ["run", str(path), "--headless", "--input", "autopilot", "--duration", "0.5", "--output", str(tmp_path / "o")]
    assert main(args) == 1
    assert main(args + ["--approach-far"]) == 0
    shifted = canal_from_directrix(arch_points() + [0.0, 0.0, 5e5], 0.03)
    assert main(["run", str(shifted.save(tmp_path / "far.npz")), *args[2:], "--approach-far"]) == 1
