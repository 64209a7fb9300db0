"""Orientation mode: the mode button, the tilt about the user's axes, its rate and bound, the log."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from canalsa.core.build import canal_from_directrix
from canalsa.control import ControlMode, ControllerConfig, ControllerState, Intent, SharedController
from canalsa.control.tool_tilt import approach_axis
from canalsa.core.mapping import ViewFrame, mapping_from_name
from canalsa.errors import ConfigError

from conftest import arch_points

DT = 0.01
DOWN = (1.0, 0.0, 0.0, 0.0)  # half a turn about x: the tool points down
# The arch over the table with the tool pointing down, as in the relocation task.
ARCH_DOWN = canal_from_directrix(arch_points(), 0.03, np.tile(DOWN, (200, 1)))
# A straight canal along x: its disks stand up and face a user in front. The tool points along
# -x, away from that user (a brush on a wall in front of them).
AWAY = Rotation.from_euler("y", -90, degrees=True).as_quat()
WALL = canal_from_directrix(
    np.c_[np.linspace(0.7, 0.3, 81), np.zeros(81), np.full(81, 0.4)], 0.05, np.tile(AWAY, (81, 1))
)
RIGHT, FORWARD = Intent(stick=(1.0, 0.0)), Intent(stick=(0.0, 1.0))
TOGGLE = Intent(mode_toggle=True)


def make(canal=ARCH_DOWN, view=None, **settings_):
    return SharedController(canal, mapping_from_name("dynamic"), view or ViewFrame.front(), ControllerConfig(**settings_))


def ticks(controller, seconds, intent=Intent()):
    """Commands of ``seconds`` of ticks at 100 Hz with ``intent``."""
    return [controller.tick(DT, intent) for _ in range(int(round(seconds / DT)))]


def started_in_orientation_mode(canal=ARCH_DOWN, view=None, **settings_):
    controller = make(canal, view, **settings_)
    controller.tick(DT, Intent(start=True))
    ticks(controller, 0.3)
    command = controller.tick(DT, TOGGLE)
    assert command.mode is ControlMode.ORIENTATION == "orientation"
    return controller, command


def tip(command) -> np.ndarray:
    return np.array(approach_axis(command.orientation))


def offset_rotation_vector(command) -> np.ndarray:
    return Rotation.from_quat(command.tilt_offset).as_rotvec()


# ------------------------------------------------------------------------- the user's axes
@pytest.mark.parametrize("seat", ["front", "left", "rear", "right"])
def test_stick_right_turns_the_tip_to_the_users_right_about_their_forward_axis(seat):
    view = ViewFrame.from_name(seat)
    controller, before = started_in_orientation_mode(view=view)
    after = ticks(controller, 0.6, RIGHT)[-1]
    assert after.state is ControllerState.ORIENTING
    moved = tip(after) - tip(before)
    assert moved @ view.right > 0.25 and abs(moved @ view.forward) < 1e-3
    axis = offset_rotation_vector(after)
    assert after.tilt == pytest.approx(0.5 * 0.6, rel=1e-6)  # tilt_rate x time
    assert axis / np.linalg.norm(axis) @ -view.forward > 1 - 1e-6  # about the user's forward axis


@pytest.mark.parametrize("seat", ["front", "left", "rear", "right"])
def test_stick_forward_turns_the_tip_away_from_the_user_about_their_right_axis(seat):
    view = ViewFrame.from_name(seat)
    controller, before = started_in_orientation_mode(view=view)
    after = ticks(controller, 0.6, FORWARD)[-1]
    moved = tip(after) - tip(before)
    assert moved @ view.forward > 0.25 and abs(moved @ view.right) < 1e-3
    axis = offset_rotation_vector(after)
    assert axis / np.linalg.norm(axis) @ view.right > 1 - 1e-6


def test_on_a_standing_disk_seen_from_the_front_forward_lifts_the_tip_and_right_swings_it_right():
    view = ViewFrame.front()
    assert tip(make(WALL).current_command()) @ view.forward == pytest.approx(1.0)  # the tool points away
    controller, before = started_in_orientation_mode(WALL, view)
    lifted = ticks(controller, 0.6, FORWARD)[-1]
    assert (tip(lifted) - tip(before))[2] > 0.25  # up, as stick forward moves the robot up there
    controller, before = started_in_orientation_mode(WALL, view)
    swung = ticks(controller, 0.6, RIGHT)[-1]
    moved = tip(swung) - tip(before)
    assert moved @ view.right > 0.25 and abs(moved[2]) < 1e-3  # about the vertical, not a spin


# ------------------------------------------------------------------------ position is held
def test_tilting_never_moves_the_target_and_the_command_settles_within_the_braking():
    controller, toggled = started_in_orientation_mode()
    tilting = ticks(controller, 1.0, Intent(stick=(0.6, -0.8)))
    assert all(c.state is ControllerState.ORIENTING and c.target == toggled.target for c in tilting)
    assert all(c.s == toggled.s and c.rho == toggled.rho and c.speed == 0.0 for c in tilting)
    held = tilting[5].position  # progress stopped: the command brakes for at most 50 ms
    assert np.linalg.norm(np.subtract(held, toggled.position)) < 1e-3
    assert all(c.position == held for c in tilting[5:])
    ticks(controller, 0.05)  # released: progress goes on...
    controller.tick(DT, TOGGLE)
    controller.tick(DT, TOGGLE)
    pushed = ticks(controller, 0.5, FORWARD)  # ...and a new tilt starts with the command braking again
    assert all(c.position == pushed[5].position for c in pushed[5:])


def test_a_second_tilt_from_a_held_command_leaves_the_position_identical():
    controller, _ = started_in_orientation_mode()
    ticks(controller, 0.3, RIGHT)
    held = ticks(controller, 0.2, Intent(stick=(0.0, -0.4)))[-1]  # settled, still orienting
    again = ticks(controller, 0.5, Intent(stick=(-1.0, 0.3)))
    assert all(c.position == held.position and c.target == held.target for c in again)


def test_release_keeps_the_world_frame_offset_along_the_canal():
    controller, _ = started_in_orientation_mode()
    tilted = ticks(controller, 0.8, RIGHT)[-1]
    later = ticks(controller, 3.0)[-1]  # released: running on along the canal
    assert later.state is ControllerState.RUNNING and later.s > tilted.s + 0.05
    assert later.tilt_offset == tilted.tilt_offset
    learned = Rotation.from_quat(controller.canal.disk_at(later.s).orientation)
    expected = Rotation.from_quat(later.tilt_offset) * learned
    assert (expected.inv() * Rotation.from_quat(later.orientation)).magnitude() < 1e-9


# ------------------------------------------------------------------------- rate and bound
def test_the_tilt_stops_at_max_tilt_and_slides_along_the_bound():
    controller, _ = started_in_orientation_mode(max_tilt=math.radians(30))
    pushed = ticks(controller, 2.0, RIGHT)
    assert max(c.tilt for c in pushed) == pytest.approx(math.radians(30), abs=1e-12)
    slid = ticks(controller, 1.0, FORWARD)[-1]  # along the bound, towards away-from-the-user
    assert slid.tilt == pytest.approx(math.radians(30), abs=1e-12)
    assert tip(slid) @ ViewFrame.front().forward > tip(pushed[-1]) @ ViewFrame.front().forward + 0.2
    back = ticks(controller, 0.5, Intent(stick=(-1.0, 0.0)))[-1]  # inwards again
    assert back.tilt < math.radians(30) - 0.1


def test_without_tilt_the_stick_does_nothing_in_orientation_mode_but_rotation_still_turns():
    controller, before = started_in_orientation_mode(max_tilt=0.0)
    after = ticks(controller, 0.5, Intent(stick=(1.0, 1.0), rotate_cw=True))[-1]
    assert after.state is ControllerState.ORIENTING and after.tilt == 0.0
    assert after.rotation_offset == pytest.approx(0.25)  # about the approach axis, as in position mode
    np.testing.assert_allclose(tip(after), tip(before), atol=1e-12)


def _angle(q1, q2) -> float:
    return (Rotation.from_quat(q1).inv() * Rotation.from_quat(q2)).magnitude()


@settings(max_examples=60, deadline=None)
@given(
    steps=st.lists(
        st.tuples(
            st.floats(-1.0, 1.0),
            st.floats(-1.0, 1.0),
            st.sampled_from([0.0, 1e-6, 0.004, 0.01, 0.05, 0.1, 0.3]),
            st.integers(0, 9),
        ),
        min_size=1,
        max_size=120,
    ),
    max_tilt=st.sampled_from([0.0, 0.2, math.radians(45), 1.5, math.pi]),
    seat=st.sampled_from(["front", "left", "rear", "right"]),
    canal=st.sampled_from([ARCH_DOWN, WALL]),
)
def test_any_tilting_stays_unit_finite_bounded_rate_limited_and_in_place(steps, max_tilt, seat, canal):
    config = dict(max_tilt=max_tilt, tilt_rate=0.7, rotation_rate=0.5)
    controller, previous = started_in_orientation_mode(canal, ViewFrame.from_name(seat), **config)
    for jx, jy, dt, extra in steps:
        intent = Intent(
            stick=(jx, jy), mode_toggle=extra == 0, rotate_cw=extra == 1, pause_toggle=extra == 2, reverse=extra == 3
        )
        command = controller.tick(dt, intent)
        q = np.array(command.orientation)
        assert np.all(np.isfinite(q)) and abs(np.linalg.norm(q) - 1.0) < 1e-9
        assert abs(np.linalg.norm(command.tilt_offset) - 1.0) < 1e-12 and command.tilt_offset[3] >= 0.0
        assert command.tilt <= max_tilt + 1e-9
        assert _angle(previous.tilt_offset, command.tilt_offset) <= 0.7 * min(dt, 0.1) * (1 + 1e-9) + 1e-12
        if command.state is ControllerState.ORIENTING:
            assert command.target == previous.target and command.mode is ControlMode.ORIENTATION
        elif command.tilt_offset != previous.tilt_offset:
            assert previous.state is ControllerState.ORIENTING  # only the stick in orientation mode tilts
        previous = command
    controller.log.write_jsonl(__import__("io").StringIO())  # strict JSON: no NaN in the events


# ------------------------------------------------------------------------ the mode button
def test_the_mode_button_toggles_and_a_second_press_moves_the_robot_again():
    controller, _ = started_in_orientation_mode()
    ticks(controller, 0.3, RIGHT)
    command = controller.tick(DT, Intent(stick=(1.0, 0.0), mode_toggle=True))
    assert command.mode is ControlMode.POSITION and command.state is ControllerState.CORRECTING
    corrected = ticks(controller, 0.3, RIGHT)[-1]
    assert corrected.rho > 0.0 and corrected.tilt == command.tilt  # the tilt is kept, the robot moves
    assert [e["mode"] for e in controller.log.of_kind("mode")] == ["orientation", "position"]
    tilt = controller.log.of_kind("tilt")
    assert len(tilt) == 1 and tilt[0]["duration"] == pytest.approx(0.3, abs=0.011)
    assert tilt[0]["angle"] == pytest.approx(tilt[0]["tilt"]) == pytest.approx(command.tilt)
    assert len(tilt[0]["offset"]) == 4


def test_pressing_mode_during_a_correction_ends_it_and_tilts_on_the_same_tick():
    controller = make()
    controller.tick(DT, Intent(start=True))
    ticks(controller, 0.3, RIGHT)
    command = controller.tick(DT, Intent(stick=(1.0, 0.0), mode_toggle=True))
    assert command.state is ControllerState.ORIENTING and command.tilt > 0.0
    assert len(controller.log.of_kind("correction")) == 1


@pytest.mark.parametrize("end", ["pause", "stop"])
def test_the_mode_and_the_tilt_survive_pause_stop_and_reset(end):
    controller, _ = started_in_orientation_mode()
    tilted = ticks(controller, 0.4, RIGHT)[-1]
    command = controller.tick(DT, Intent(stick=(1.0, 0.0), **{"pause_toggle" if end == "pause" else "stop": True}))
    assert command.state in (ControllerState.PAUSED, ControllerState.STOPPED)
    assert controller.log.of_kind("tilt")[-1]["tilt"] == pytest.approx(tilted.tilt, abs=0.01)
    held = ticks(controller, 0.3, Intent(stick=(1.0, 0.0), mode_toggle=end == "stop"))  # ignored while stopped
    assert all(c.tilt_offset == command.tilt_offset and c.mode is ControlMode.ORIENTATION for c in held)
    if end == "stop":
        controller.reset()
    assert controller.mode is ControlMode.ORIENTATION
    controller.tick(DT, Intent(start=True))
    resumed = ticks(controller, 0.2, FORWARD)[-1]
    assert resumed.state is ControllerState.ORIENTING and resumed.tilt != command.tilt


def test_the_stick_is_ignored_in_orientation_mode_before_start():
    controller = make()
    command = controller.tick(DT, TOGGLE)
    assert command.mode is ControlMode.ORIENTATION and command.state is ControllerState.IDLE
    assert ticks(controller, 0.5, RIGHT)[-1].tilt == 0.0


def test_a_disconnected_device_ends_the_tilt_and_pauses():
    controller, _ = started_in_orientation_mode()
    ticks(controller, 0.2, RIGHT)
    command = controller.tick(DT, Intent(stick=(1.0, 0.0), connected=False))
    assert command.state is ControllerState.PAUSED and len(controller.log.of_kind("tilt")) == 1


# ------------------------------------------------------------------------- configuration
@pytest.mark.parametrize(
    ("settings_", "message"),
    [
        (dict(max_tilt=4.0), "max_tilt = 4.0 rad is above pi"),
        (dict(max_tilt=-0.1), "max_tilt = -0.1 must not be negative"),
        (dict(tilt_rate=-1.0), "tilt_rate = -1.0 must not be negative"),
        (dict(tilt_rate=1.2), r"rotation_rate \+ tilt_rate = 1.7 rad/s is above max_angular_speed = 1.5"),
    ],
)
def test_bad_tilt_settings_are_refused_with_the_fix(settings_, message):
    with pytest.raises(ConfigError, match=message):
        ControllerConfig(**settings_)


# ------------------------------------------------------------------------ the simulated arm
def test_the_simulated_panda_follows_a_tilt_within_the_watchdogs_tolerance():
    pytest.importorskip("mujoco")
    from canalsa.robots import GuardedRobot
    from canalsa.robots.sim import SimRobot

    config = ControllerConfig()
    robot = GuardedRobot(SimRobot(), config)
    try:
        home = robot.reset()
        start = np.asarray(home.position)
        line = start + np.c_[np.zeros(60), np.linspace(0.0, 0.15, 60), np.zeros(60)]  # to the arm's left
        canal = canal_from_directrix(line, 0.03, np.tile(home.orientation, (60, 1)))
        controller = SharedController(canal, mapping_from_name("dynamic"), ViewFrame.front(), config)
        sequence = [Intent(start=True)] + [Intent()] * 30 + [TOGGLE]
        sequence += [RIGHT] * 170 + [FORWARD] * 60 + [Intent(stick=(-0.7, -0.7))] * 60 + [Intent()] * 50
        worst, farthest, tilted = 0.0, 0.0, None
        for intent in sequence:
            command = controller.tick(DT, intent)
            state = robot.command(np.asarray(command.position), np.asarray(command.orientation), command.gripper, DT)
            assert state.ok, state.error
            worst = max(worst, state.orientation_error)
            farthest = max(farthest, state.position_error)
            if command.state is ControllerState.ORIENTING:
                tilted = max(tilted or 0.0, command.tilt)
        assert robot.tracking_losses == 0
        assert tilted == pytest.approx(config.max_tilt, abs=1e-9)  # it went all the way to the bound
        assert worst < 0.5 * config.tracking_orientation_limit  # measured: 1.0 degree (limit 20)
        assert farthest < 0.5 * config.tracking_position_limit
        measured_tip = Rotation.from_quat(state.orientation).apply([0.0, 0.0, 1.0])
        np.testing.assert_allclose(measured_tip, tip(command), atol=0.02)  # settled on the tilted command
    finally:
        robot.close()


# ----------------------------------------------------------------- devices and the viewer
@pytest.mark.parametrize("name", ["xbox", "dualsense", "ps5_access", "generic"])
def test_every_bundled_profile_binds_the_mode_button_to_a_button_of_its_own(name):
    from canalsa.devices import load_profile

    profile = load_profile(name)
    bound = [b for b in profile.buttons if b.action == "mode_toggle"]
    assert len(bound) == 1 and bound[0].mode == "press"
    assert sum(b.button == bound[0].button for b in profile.buttons) == 1


def test_the_m_key_toggles_the_mode_once_however_long_it_is_held():
    from canalsa.devices.keyboard import KeyboardInput, keyboard_help

    keyboard = KeyboardInput()
    keyboard.press("m", 0.0)
    keyboard.press("m", 0.3)  # the terminal's repeat of a held key
    assert keyboard.poll(0.35).mode_toggle and not keyboard.poll(0.4).mode_toggle
    keyboard.press("m", 1.5)
    assert keyboard.poll(1.5).mode_toggle
    assert ("M", "position / orientation mode") in keyboard_help()


def test_the_viewer_shows_the_mode_in_the_status_under_the_joystick_and_hides_the_stick_arrows():
    pytest.importorskip("viser")
    import socket

    from canalsa.viewer import Viewer
    from canalsa.viewer.panel import STATUS_LINES, status_markdown
    from canalsa.viewer.web_input import MODE_TEXT

    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    controller, toggled = started_in_orientation_mode()
    tilting = ticks(controller, 0.4, RIGHT)[-1]
    text = status_markdown(tilting, ARCH_DOWN.length)
    assert "tilting the tool" in text and "**tilts the tool**" in text and "**tilted:** 11°" in text
    assert len(text.split("  \n")) == STATUS_LINES
    assert "moves the robot" in status_markdown(make().current_command(), ARCH_DOWN.length)
    viewer = Viewer(ARCH_DOWN, port=port, show_robot=False, profile="xbox", clock=lambda: 100.0)
    viewer.start()
    try:
        assert viewer.controls.mode.content == MODE_TEXT[ControlMode.POSITION]
        viewer.update(tilting)
        assert viewer.controls.mode.content == MODE_TEXT[ControlMode.ORIENTATION]
        assert not viewer.drawing.handles["/mapping/arrows"].visible
        viewer.controls.buttons["mode_toggle"].value = True  # a click on the on-screen button
        assert viewer.web_intent(100.0).mode_toggle
    finally:
        viewer.stop()


def test_switching_the_mode_is_an_event_to_say_and_show_once_per_press():
    from canalsa.feedback import DEFAULT_PHRASES, FeedbackEvents

    controller = make()
    feedback = FeedbackEvents()
    seen = [feedback.observe(controller.tick(DT, Intent(start=True)))]
    for intent in [Intent()] * 10 + [TOGGLE] + [RIGHT] * 60 + [Intent()] * 10 + [TOGGLE] + [Intent()] * 10:
        seen.append(feedback.observe(controller.tick(DT, intent)))
    modes = [e for events in seen for e in events if e.endswith("_mode")]
    assert modes == ["orientation_mode", "position_mode"]
    assert "correcting" not in [e for events in seen for e in events]  # a tilt is not a correction
    assert DEFAULT_PHRASES["orientation_mode"] == "Orientation mode: the stick tilts the tool."


def test_the_motion_envelope_passes_a_tilt_unchanged_and_its_turn_limit_still_holds_downstream():
    from canalsa.control.envelope import PANDA_WORKSPACE, MotionEnvelope

    controller, start = started_in_orientation_mode()
    commands = ticks(controller, 1.0, Intent(stick=(1.0, 1.0), rotate_cw=True))  # tilt and rotation at once
    same = MotionEnvelope(controller.config, PANDA_WORKSPACE, start.position, start.orientation)
    slower_arm = ControllerConfig(tilt_rate=0.0, rotation_rate=0.2, max_angular_speed=0.3, approach_angular_speed=0.3)
    slow = MotionEnvelope(slower_arm, PANDA_WORKSPACE, start.position, start.orientation)
    previous = start.orientation
    for command in commands:
        _, passed = same.limit(command.position, command.orientation, DT)
        assert _angle(passed, command.orientation) < 1e-9
        _, limited = slow.limit(command.position, command.orientation, DT)
        assert _angle(previous, limited) <= 0.3 * DT * (1 + 1e-6) + 1e-12
        previous = limited
    assert same.counts().turn_limited == 0 and slow.counts().turn_limited > 50
