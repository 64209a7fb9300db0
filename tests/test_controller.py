"""The shared controller: states, progress, corrections, the elastic boundary, rotation, gripper."""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation, Slerp

from canalsa.core.build import canal_from_directrix
from canalsa.control import Command, ControllerConfig, ControllerState, Intent, SharedController
from canalsa.errors import ConfigError
from canalsa.core.mapping import MAPPING_NAMES, ViewFrame, mapping_from_name
from canalsa.study.session_measures import summarize_session

from conftest import arch_points, raw_intent

#: No slow zones and no motion limits: progress and corrections are exactly proportional to time.
PLAIN = dict(end_zone_factor=1.0, wide_zone_factor=1.0, spread_zone_factor=1.0)
RATES = (10, 100, 1000)

ARCH = canal_from_directrix(arch_points(), 0.03)
WIDENING = canal_from_directrix(arch_points(), np.linspace(0.02, 0.06, 200))
# A straight canal along world x at table height: its disks stand up (near-vertical).
ALONG_X = canal_from_directrix(np.c_[np.linspace(0.3, 0.7, 81), np.zeros(81), np.full(81, 0.4)], 0.05)


def make(canal=ARCH, mapping="fixed", view=None, **settings_):
    """A controller on ``canal`` with ``settings_`` of ControllerConfig."""
    return SharedController(canal, mapping_from_name(mapping), view or ViewFrame.front(), ControllerConfig(**settings_))


def run(controller, seconds, hz, intent=Intent()):
    """Tick ``controller`` at ``hz`` for ``seconds`` with ``intent``; returns the last command."""
    command = None
    for _ in range(int(round(seconds * hz))):
        command = controller.tick(1.0 / hz, intent)
    return command


def in_disk_offset(canal, command, point=None):
    """Offset of ``point`` (default the target) from the disk centre at ``command.s``, in (x_s, y_s)."""
    disk = canal.disk_at(command.s)
    d = np.asarray(command.target if point is None else point) - np.asarray(disk.center)
    return np.array([d @ np.asarray(disk.x_axis), d @ np.asarray(disk.y_axis)]), disk


def plane_distance(canal, command, point):
    """Distance of ``point`` from the disk centre at ``command.s``, in the disk plane, metres."""
    disk = canal.disk_at(command.s)
    d = np.asarray(point) - np.asarray(disk.center)
    t = np.asarray(disk.tangent)
    return float(np.linalg.norm(d - (d @ t) * t)), disk


# ------------------------------------------------------------------------------- states
def test_new_controller_is_idle_at_the_start_and_ignores_the_stick():
    controller = make()
    command = run(controller, 1.0, 100, Intent(stick=(1.0, 0.5)))
    assert isinstance(command, Command)
    assert command.state == ControllerState.IDLE == "idle"
    assert command.s == 0.0 and command.rho == 0.0
    np.testing.assert_allclose(command.position, ARCH.centers[0], atol=1e-12)
    assert command.speed == 0.0 and controller.time == pytest.approx(1.0)


def test_controller_rejects_arguments_of_the_wrong_type():
    with pytest.raises(TypeError, match="SharedController: canal is a ndarray. Pass a Canal"):
        SharedController(ARCH.centers, mapping_from_name("fixed"), ViewFrame.front())
    with pytest.raises(TypeError, match="mapping is a str"):
        SharedController(ARCH, "dynamic", ViewFrame.front())
    with pytest.raises(TypeError, match="view is a tuple"):
        SharedController(ARCH, mapping_from_name("fixed"), (1.0, 0.0, 0.0))
    with pytest.raises(TypeError, match="config is a dict"):
        SharedController(ARCH, mapping_from_name("fixed"), ViewFrame.front(), {"overshoot": 0.01})


@pytest.mark.parametrize("hz", RATES)
def test_progress_is_time_based_at_every_rate(hz):
    controller = make(**PLAIN)
    command = controller.tick(1.0 / hz, Intent(start=True))
    assert command.state == "running"
    command = run(controller, 2.0, hz)
    elapsed = controller.time
    assert elapsed == pytest.approx(2.0 + 1.0 / hz, rel=1e-12)
    assert command.s == pytest.approx(0.06 * elapsed, rel=1e-9)
    assert command.speed == pytest.approx(0.06, rel=1e-12)
    assert command.direction == 1 and command.speed_level == 2


def test_speed_levels_step_and_saturate():
    controller = make(**PLAIN)
    controller.tick(0.01, Intent(start=True))
    speeds = []
    for _ in range(4):
        speeds.append(controller.tick(0.01, Intent(speed_up=True)).speed)
    assert speeds == pytest.approx([0.08, 0.1, 0.1, 0.1])
    for _ in range(6):
        command = controller.tick(0.01, Intent(speed_down=True))
    assert command.speed_level == 0 and command.speed == pytest.approx(0.03)
    levels = [e["level"] for e in controller.log.of_kind("speed")]
    assert levels == [3, 4, 3, 2, 1, 0]


def test_reverse_changes_direction_anywhere():
    controller = make(**PLAIN)
    controller.tick(0.01, Intent(start=True))
    s_forward = run(controller, 3.0, 100).s
    command = controller.tick(0.01, Intent(reverse=True))
    assert command.direction == -1
    command = run(controller, 1.0, 100)
    assert command.s == pytest.approx(s_forward - 0.06 * 1.01, rel=1e-9)
    # While paused: the direction flips, the robot holds, resuming goes the new way.
    controller.tick(0.01, Intent(pause_toggle=True))
    paused = controller.tick(0.01, Intent(reverse=True))
    assert paused.state == "paused" and paused.direction == 1 and paused.s == command.s
    controller.tick(0.01, Intent(pause_toggle=True))
    assert run(controller, 1.0, 100).s > command.s
    assert [e["direction"] for e in controller.log.of_kind("reverse")] == [-1, 1]


def test_running_to_the_far_end_holds_there_and_reverse_runs_back():
    controller = make(speed_levels=(0.5,), initial_speed_level=0, max_speed=math.inf, **PLAIN)
    controller.tick(0.01, Intent(start=True))
    command = run(controller, ARCH.length / 0.5 + 0.2, 100)
    assert command.state == "at_end" and command.s == ARCH.length and command.speed == 0.0
    assert run(controller, 1.0, 100).s == ARCH.length
    command = controller.tick(0.01, Intent(reverse=True))
    assert command.state == "running" and command.s < ARCH.length
    command = run(controller, ARCH.length / 0.5 + 0.2, 100)
    assert command.state == "at_end" and command.s == 0.0
    assert [e["end"] for e in controller.log.of_kind("at_end")] == ["far", "start"]


def test_corrections_act_on_the_end_disk_and_return_to_at_end():
    controller = make(speed_levels=(0.5,), initial_speed_level=0, max_speed=math.inf, **PLAIN)
    controller.tick(0.01, Intent(start=True))
    run(controller, ARCH.length / 0.5 + 0.2, 100)
    command = run(controller, 0.5, 100, Intent(stick=(0.0, 1.0)))
    assert command.state == "correcting" and command.s == ARCH.length
    offset, _ = in_disk_offset(ARCH, command)
    np.testing.assert_allclose(offset, [0.0, 0.033 * 0.5], atol=1e-12)
    command = controller.tick(0.01)
    assert command.state == "at_end" and command.s == ARCH.length
    assert len(controller.log.of_kind("at_end")) == 1


@pytest.mark.parametrize("hz", RATES)
def test_pause_holds_the_robot_and_resume_continues(hz):
    controller = make()
    controller.tick(1.0 / hz, Intent(start=True))
    run(controller, 2.0, hz)
    held = controller.tick(1.0 / hz, Intent(pause_toggle=True))
    assert held.state == "paused"
    settled = run(controller, 0.2, hz)  # the command brakes within max_acceleration, then holds
    later = run(controller, 1.0, hz, Intent(stick=(1.0, 1.0), rotate_cw=True))
    assert later.position == settled.position == held.target == later.target
    assert later.orientation == held.orientation and later.state == "paused"
    resumed = controller.tick(1.0 / hz, Intent(start=True))  # start resumes a paused run, as pause_toggle does
    assert resumed.state == "running" and resumed.s > held.s


def test_stop_latches_until_reset_and_reset_resumes_without_a_jump():
    controller = make()
    controller.tick(0.01, Intent(start=True))
    run(controller, 1.0, 100)
    stopped = controller.tick(0.01, Intent(stop=True, start=True, stick=(1.0, 0.0)))
    assert stopped.state == "stopped"
    for intent in (Intent(start=True), Intent(pause_toggle=True), Intent(reverse=True), Intent(home=True),
                   Intent(stick=(1.0, -1.0)), Intent(gripper_toggle=True), Intent(rotate_ccw=True)):
        command = run(controller, 0.2, 100, intent)
        assert command.state == "stopped"
        assert command.position == stopped.position and command.orientation == stopped.orientation
        assert command.s == stopped.s and command.gripper == stopped.gripper
    controller.reset()
    assert controller.tick(0.01).state == "idle"
    previous = controller.tick(0.01, Intent(start=True)).position
    for _ in range(100):
        position = controller.tick(0.01).position
        assert np.linalg.norm(np.subtract(position, previous)) <= 0.25 * 0.01 * (1 + 1e-9)
        previous = position
    assert controller.tick(0.01).s > stopped.s
    assert [e["event"] for e in controller.log.events if e["event"] in ("stop", "reset")] == ["stop", "reset"]


def test_home_drives_back_to_the_start_and_waits_for_start():
    controller = make(**PLAIN)
    controller.tick(0.01, Intent(start=True))
    run(controller, 2.0, 100)
    controller.tick(0.01, Intent(stick=(0.5, 0.0)))
    command = controller.tick(0.01, Intent(home=True))
    assert command.state == "running" and command.direction == -1
    command = run(controller, 3.0, 100)
    assert command.state == "idle" and command.s == 0.0 and command.direction == 1
    assert command.rho > 0.0  # the correction's offset is kept by the ratio rule
    assert controller.log.of_kind("homed")
    assert run(controller, 0.5, 100, Intent(stick=(1.0, 0.0))).state == "idle"
    controller.tick(0.01, Intent(start=True))
    assert run(controller, 0.5, 100).s > 0.0


def test_intent_from_action_names():
    intent = Intent.from_actions((0.5, 0.0), pressed=("start", "gripper_toggle"), held=frozenset({"rotate_cw"}))
    assert intent == Intent(stick=(0.5, 0.0), start=True, gripper_toggle=True, rotate_cw=True)
    assert Intent.from_actions() == Intent()
    with pytest.raises(ConfigError, match="unknown action 'jump'"):
        Intent.from_actions(pressed=("jump",))
    with pytest.raises(ConfigError, match="unknown action 'start'"):
        Intent.from_actions(held=("start",))


# --------------------------------------------------------------------------- corrections
@pytest.mark.parametrize("mapping", MAPPING_NAMES)
def test_correction_distance_per_second_is_the_same_at_every_rate(mapping):
    finals = []
    for hz in RATES:
        controller = make(WIDENING, mapping, max_speed=math.inf, max_acceleration=math.inf, **PLAIN)
        controller.tick(1.0 / hz, Intent(start=True))
        before = run(controller, 1.0 - 1.0 / hz, hz)
        command = run(controller, 0.5, hz, Intent(stick=(0.6, -0.8)))
        assert command.state == "correcting" and command.s == before.s
        shift = np.subtract(command.target, before.target)
        axes = command.mapped_axes
        expected = 0.033 * 0.5 * (0.6 * axes.right_direction - 0.8 * axes.forward_direction)
        np.testing.assert_allclose(shift, expected, atol=1e-12)
        if axes.case != "view-aligned":  # orthogonal axes: 0.033 m/s per axis, |(0.6, -0.8)| = 1
            assert np.linalg.norm(shift) == pytest.approx(0.033 * 0.5, rel=1e-9)
        assert command.position == command.target
        assert summarize_session(controller.log).corrections == 0  # not released yet
        controller.tick(1.0 / hz)
        (record,) = controller.log.of_kind("correction")
        assert record["distance"] == pytest.approx(np.linalg.norm(expected), rel=1e-9)
        assert record["duration"] == pytest.approx(0.5, rel=1e-9)
        finals.append(command.target)
    np.testing.assert_allclose(finals[0], finals[1], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(finals[0], finals[2], rtol=1e-9, atol=1e-12)


def test_resume_keeps_rho_and_phi_on_later_disks():
    controller = make(WIDENING, **PLAIN)
    controller.tick(0.01, Intent(start=True))
    run(controller, 1.0, 100)
    corrected = run(controller, 0.5, 100, Intent(stick=(-0.7, 0.4)))
    rho, phi = corrected.rho, corrected.phi
    assert 0.0 < rho < 1.0
    for _ in range(5):
        command = run(controller, 1.0, 100)
        assert command.state == "running" and command.s > corrected.s
        assert (command.rho, command.phi) == (rho, phi)
        rho2, phi2 = WIDENING.coordinates(np.asarray(command.target), command.s)
        assert rho2 == pytest.approx(rho, abs=1e-9) and phi2 == pytest.approx(phi, abs=1e-9)
    # The widening canal scales the offset with the radius.
    first, _ = in_disk_offset(WIDENING, corrected)
    last, disk = in_disk_offset(WIDENING, command)
    assert np.linalg.norm(last) / np.linalg.norm(first) == pytest.approx(
        disk.radius / WIDENING.disk_at(corrected.s).radius, rel=1e-9
    )


@pytest.mark.parametrize("hz", RATES)
def test_elastic_overshoot_diminishes_and_is_never_exceeded(hz):
    controller = make(**PLAIN)
    controller.tick(1.0 / hz, Intent(start=True))
    run(controller, 1.0, hz)
    radius, limit = 0.03, 0.03 + 0.03
    distances = []
    for _ in range(int(6 * hz)):
        command = controller.tick(1.0 / hz, Intent(stick=(1.0, 0.0)))
        distances.append(plane_distance(ARCH, command, command.target)[0])
        assert plane_distance(ARCH, command, command.position)[0] <= limit * (1 + 1e-9)
    distances = np.array(distances)
    assert (np.diff(distances) >= -1e-15).all() and distances.max() < limit
    assert distances[-1] > radius + 0.98 * 0.03  # 6 s of pushing: almost at the limit
    assert command.out_of_canal and command.rho == pytest.approx(distances[-1] / radius)
    # Beyond the boundary the outward speed is scaled by 1 - excess / overshoot.
    outside = np.nonzero(distances > radius + 0.005)[0][:20]
    speeds = np.diff(distances)[outside] * hz
    factors = 1.0 - (distances[outside] - radius) / 0.03
    np.testing.assert_allclose(speeds, 0.033 * factors, rtol=0.06)
    assert len(controller.log.of_kind("excursion_start")) == 1


def test_elastic_push_lands_on_the_same_point_at_every_rate():
    finals = []
    for hz in RATES:
        controller = make(max_speed=math.inf, max_acceleration=math.inf, **PLAIN)
        controller.tick(1.0 / hz, Intent(start=True))
        run(controller, 1.0 - 1.0 / hz, hz)
        finals.append(run(controller, 1.5, hz, Intent(stick=(0.8, 0.6))).target)
    np.testing.assert_allclose(finals[1], finals[0], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(finals[2], finals[0], rtol=1e-9, atol=1e-12)


def test_zero_overshoot_is_a_wall_the_target_slides_along():
    controller = make(overshoot=0.0, **PLAIN)
    controller.tick(0.01, Intent(start=True))
    run(controller, 1.0, 100)
    command = run(controller, 2.0, 100, Intent(stick=(1.0, 0.0)))
    assert command.rho == pytest.approx(1.0, abs=1e-12) and not command.out_of_canal
    phi = command.phi
    command = run(controller, 0.5, 100, Intent(stick=(0.0, 1.0)))
    assert command.rho == pytest.approx(1.0, abs=1e-12) and command.phi > phi + 0.3
    assert not controller.log.of_kind("excursion_start")


@pytest.mark.parametrize("disks", [3, 10])
def test_shrink_back_returns_to_the_boundary_within_the_window(disks):
    controller = make(WIDENING, shrink_back_disks=disks, **PLAIN)
    controller.tick(0.01, Intent(start=True))
    run(controller, 1.0, 100)
    released = run(controller, 3.0, 100, Intent(stick=(0.0, -1.0)))
    excess0 = (released.rho - 1.0) * WIDENING.disk_at(released.s).radius
    assert excess0 > 0.02
    window = disks * WIDENING.spacing
    excesses, travelled = [], []
    for _ in range(5000):
        command = controller.tick(0.001)
        excesses.append((command.rho - 1.0) * WIDENING.disk_at(command.s).radius)
        travelled.append(command.s - released.s)
        if command.rho == 1.0:
            break
    excesses, travelled = np.array(excesses), np.array(travelled)
    assert (np.diff(excesses) <= 1e-15).all()
    np.testing.assert_allclose(excesses[:-1], excess0 * (1.0 - travelled[:-1] / window), atol=1e-12)
    assert not command.out_of_canal
    assert window - 1e-9 <= travelled[-1] < window + 0.06 * 0.001 * 1.01
    (end,) = controller.log.of_kind("excursion_end")
    assert end["largest_excess"] == pytest.approx(excess0)
    assert run(controller, 1.0, 100).rho == 1.0  # the ratio rule keeps it on the boundary


@pytest.mark.parametrize("latch", [True, False])
def test_latched_mapping_survives_a_view_change_during_a_correction(latch):
    controller = make(ALONG_X, "dynamic", ViewFrame.front(), latch_mapping=latch, **PLAIN)
    controller.tick(0.01, Intent(start=True))
    run(controller, 1.0, 100)
    first = run(controller, 0.2, 100, Intent(stick=(1.0, 0.0)))
    assert first.mapping_case == "vertical-facing"
    np.testing.assert_allclose(first.mapped_axes.right_direction, [0.0, 1.0, 0.0], atol=1e-9)
    controller.set_view(ViewFrame.rear())
    second = run(controller, 0.2, 100, Intent(stick=(1.0, 0.0)))
    step = np.subtract(second.target, first.target)
    expected_y = 0.033 * 0.2 if latch else -0.033 * 0.2
    np.testing.assert_allclose(step, [0.0, expected_y, 0.0], atol=1e-12)
    released = controller.tick(0.01)
    np.testing.assert_allclose(released.mapped_axes.right_direction, [0.0, -1.0, 0.0], atol=1e-9)
    assert controller.log.of_kind("view")


# ------------------------------------------------------------------ orientation, gripper
def turning_canal():
    """ARCH with the tool orientation turning 1 rad about world y along the canal."""
    key = Rotation.from_euler("xy", [[np.pi, 0.0], [np.pi, 1.0]])
    orientations = Slerp([0.0, 1.0], key)(np.linspace(0.0, 1.0, 200)).as_quat()
    return canal_from_directrix(arch_points(), 0.03, orientations)


def test_orientation_follows_the_canal_and_keeps_the_rotation_offset():
    canal = turning_canal()
    controller = make(canal, rotation_rate=0.5, **PLAIN)
    controller.tick(0.01, Intent(start=True))
    command = run(controller, 2.0, 100)
    np.testing.assert_allclose(command.orientation, canal.disk_at(command.s).orientation, atol=1e-12)
    command = run(controller, 1.0, 100, Intent(rotate_cw=True))
    assert command.rotation_offset == pytest.approx(0.5)
    for _ in range(3):
        command = run(controller, 1.0, 100)
        expected = Rotation.from_quat(canal.disk_at(command.s).orientation) * Rotation.from_rotvec([0, 0, 0.5])
        assert (Rotation.from_quat(command.orientation) * expected.inv()).magnitude() < 1e-9
        assert abs(np.linalg.norm(command.orientation) - 1.0) < 1e-12
    command = run(controller, 0.4, 100, Intent(rotate_ccw=True))
    assert command.rotation_offset == pytest.approx(0.3)
    controller.tick(0.01)  # released: the rotation is logged
    assert [e["angle"] for e in controller.log.of_kind("rotation")] == pytest.approx([0.5, -0.2])


def test_rotation_turns_about_the_tools_approach_axis():
    canal = turning_canal()
    controller = make(canal, rotation_rate=0.5, **PLAIN)
    controller.tick(0.01, Intent(start=True))
    after = run(controller, 1.0, 100, Intent(rotate_cw=True, rotate_ccw=False))
    tool = Rotation.from_quat(after.orientation).as_matrix()
    demonstrated = Rotation.from_quat(canal.disk_at(after.s).orientation).as_matrix()
    np.testing.assert_allclose(tool[:, 2], demonstrated[:, 2], atol=1e-12)  # the approach axis holds
    assert tool[:, 0] @ demonstrated[:, 0] == pytest.approx(math.cos(0.5), abs=1e-12)
    assert tool[:, 0] @ demonstrated[:, 1] == pytest.approx(math.sin(0.5), abs=1e-12)
    assert run(controller, 1.0, 100, Intent(rotate_cw=True, rotate_ccw=True)).rotation_offset == pytest.approx(0.5)


def test_gripper_starts_as_demonstrated_and_toggles():
    closing = np.r_[np.zeros(100), np.ones(100)]
    controller = make(dataclasses.replace(ARCH, gripper=np.r_[np.ones(5) * 0.8, closing[5:]]))
    command = controller.tick(0.01)
    assert command.gripper == 1.0 and command.demonstrated_gripper == 1.0
    command = controller.tick(0.01, Intent(gripper_toggle=True))
    assert command.gripper == 0.0
    assert controller.tick(0.01, Intent(gripper_toggle=True)).gripper == 1.0
    assert [e["value"] for e in controller.log.of_kind("gripper")] == [0.0, 1.0]
    plain = make().tick(0.01)
    assert plain.gripper == 0.0 and plain.demonstrated_gripper is None


# -------------------------------------------------------------------- property tests
ALLOWED = {
    "idle": {"idle", "running", "correcting", "at_end", "stopped"},  # at_end: start + reverse at s = 0
    "running": {"running", "correcting", "paused", "at_end", "idle", "stopped"},
    "correcting": {"correcting", "running", "at_end", "paused", "idle", "stopped"},
    "at_end": {"at_end", "running", "correcting", "paused", "idle", "stopped"},
    "paused": {"paused", "running", "at_end", "correcting", "idle", "stopped"},
    "stopped": {"stopped"},
}

rare = st.integers(0, 14).map(lambda k: k == 0)
stick_value = st.one_of(st.just(0.0), st.floats(-1.5, 1.5), st.sampled_from([math.nan, math.inf]))
sticks = st.one_of(st.just((0.0, 0.0)), st.tuples(stick_value, stick_value))
intents = st.builds(
    raw_intent,  # the controller's own checks, behind the Intent's
    stick=sticks,
    stick_age=st.sampled_from([0.0, 0.0, 0.0, 0.1, 0.3, math.nan]),
    connected=st.integers(0, 30).map(lambda k: k != 0),
    start=st.integers(0, 4).map(lambda k: k == 0),
    stop=st.integers(0, 400).map(lambda k: k == 0),
    pause_toggle=rare,
    reverse=rare,
    gripper_toggle=rare,
    speed_up=rare,
    speed_down=rare,
    home=st.integers(0, 40).map(lambda k: k == 0),
    rotate_cw=rare,
    rotate_ccw=rare,
)
# Each intent is held for a few ticks; dt is mostly the rate's period, sometimes broken.
steps = st.lists(st.tuples(intents, st.integers(1, 60)), min_size=5, max_size=40)
broken_dt = st.sampled_from([0.0, -0.01, math.nan, math.inf, 3.0])


@settings(max_examples=40, deadline=None)
@given(
    steps=steps,
    hz=st.sampled_from([10, 30, 100, 250, 1000]),
    mapping=st.sampled_from(MAPPING_NAMES),
    dts=st.lists(st.one_of(st.none(), broken_dt), min_size=1, max_size=8),
    overshoot=st.sampled_from([0.0, 0.03]),
)
def test_random_sessions_keep_every_invariant(steps, hz, mapping, dts, overshoot):
    controller = make(WIDENING, mapping, overshoot=overshoot, speed_levels=(0.06, 0.2), initial_speed_level=0)
    previous = controller.tick(1.0 / hz)
    tick = 0
    visited = set()
    for intent, repeat in steps:
        for _ in range(repeat):
            dt = dts[tick % len(dts)]
            dt = 1.0 / hz if dt is None else dt
            tick += 1
            command = controller.tick(dt, intent)
            visited.add(str(command.state))
            values = (*command.position, *command.target, *command.orientation, command.s, command.rho, command.phi)
            assert all(math.isfinite(v) for v in values)
            assert abs(math.fsum(q * q for q in command.orientation) - 1.0) < 1e-9
            assert 0.0 <= command.s <= WIDENING.length and command.rho >= 0.0
            limit = plane_distance(WIDENING, command, command.position)[1].radius + overshoot
            assert plane_distance(WIDENING, command, command.position)[0] <= limit * (1 + 1e-9)
            assert plane_distance(WIDENING, command, command.target)[0] <= limit * (1 + 1e-9)
            before, after = previous.state, command.state
            assert after in ALLOWED[before], (before, after)
            if after == "stopped" and before != "stopped":
                assert intent.stop
            if after == "paused" and before != "paused":
                assert intent.pause_toggle or not intent.connected
            if before == "idle" and after != "idle":
                assert intent.stop or intent.start or intent.home
            if after == "at_end":
                assert command.s == (WIDENING.length if command.direction > 0 else 0.0)
            if after in ("correcting", "paused", "stopped") or before == after == "idle":
                assert command.s == previous.s
            if after in ("paused", "idle", "stopped") and before == after:
                assert (command.rho, command.phi, command.rotation_offset) == (
                    previous.rho, previous.phi, previous.rotation_offset
                )
            previous = command
    event(f"states reached: {sorted(visited)}")
