"""Reaching past the edge: the held reach action, its bound, its speed, the glide back, the log."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from canalsa.control import ControllerConfig, Intent
from canalsa.control.disk_target import HANDOVER
from canalsa.control.envelope import Workspace
from canalsa.errors import ConfigError
from canalsa.robots import GuardedRobot
from canalsa.runner import RunConfig, Runner
from canalsa.study.session_measures import summarize_session

from test_controller import ARCH, PLAIN, WIDENING, make, plane_distance, run
from test_faults import FakeRobot, Feed

HZ = 100
DT = 1.0 / HZ
REACH = 0.15
OVERSHOOT = 0.03
RIGHT = Intent(stick=(1.0, 0.0))
REACH_RIGHT = Intent(stick=(1.0, 0.0), reach=True)


def excess(canal, command, point=None) -> float:
    """How far ``point`` (default the target) is beyond the edge of the disk at ``command.s``, m."""
    distance, disk = plane_distance(canal, command, command.target if point is None else point)
    return distance - disk.radius


def started(canal=ARCH, **settings_):
    """A controller on ``canal`` that has run for a second."""
    controller = make(canal, **PLAIN, **settings_)
    controller.tick(DT, Intent(start=True))
    run(controller, 1.0, HZ)
    return controller


def ticks(controller, seconds, intent=Intent()):
    """The commands of ``seconds`` of ticks at :data:`HZ` with ``intent``."""
    return [controller.tick(DT, intent) for _ in range(round(seconds * HZ))]


def largest_step(commands) -> float:
    """Largest distance between consecutive commanded positions, m."""
    positions = np.array([c.position for c in commands])
    return float(np.linalg.norm(np.diff(positions, axis=0), axis=1).max())


# ------------------------------------------------------------------------------ the bound
def test_reach_pushes_past_the_elastic_limit_up_to_its_bound_and_never_beyond():
    controller = started()
    commands = ticks(controller, 12.0, REACH_RIGHT)
    excesses = np.array([excess(ARCH, c) for c in commands])
    commanded = np.array([excess(ARCH, c, c.position) for c in commands])
    assert excesses.max() == pytest.approx(REACH, abs=1e-12)  # reached the bound ...
    assert excesses.max() <= REACH + 1e-12 and commanded.max() <= REACH + 1e-9  # ... never beyond
    assert (np.diff(excesses) >= -1e-15).all()
    assert commands[-1].reaching and commands[-1].state == "correcting" and commands[-1].out_of_canal
    assert controller.safety_counts().distance_clamped == 0
    # Pushing along the bound slides along it.
    along = ticks(controller, 1.0, Intent(stick=(0.0, 1.0), reach=True))
    assert excess(ARCH, along[-1]) == pytest.approx(REACH, abs=1e-12)
    assert abs(along[-1].phi - commands[-1].phi) > 0.05


def test_reach_moves_at_the_reduced_speed_everywhere_on_the_disk():
    controller = started(reach_speed_factor=0.4)
    commands = ticks(controller, 4.0, REACH_RIGHT)
    distances = np.array([plane_distance(ARCH, c, c.target)[0] for c in commands])
    speeds = np.diff(distances) * HZ
    np.testing.assert_allclose(speeds[(distances[1:] < REACH)], 0.4 * 0.033, rtol=1e-9)
    # Without reach, the same push is the full correction speed (inside the canal).
    plain = started(reach_speed_factor=0.4)
    inside = np.array([plane_distance(ARCH, c, c.target)[0] for c in ticks(plain, 0.5, RIGHT)])
    np.testing.assert_allclose(np.diff(inside) * HZ, 0.033, rtol=1e-9)


def test_reach_follows_the_dynamic_mapping_as_corrections_do():
    plain = started(mapping="dynamic")
    reaching = started(mapping="dynamic", reach_speed_factor=0.5)
    push = ticks(plain, 0.4, Intent(stick=(0.6, 0.8)))[-1]
    reach = ticks(reaching, 0.8, Intent(stick=(0.6, 0.8), reach=True))[-1]
    start = np.asarray(ARCH.disk_at(push.s).center)
    np.testing.assert_allclose(np.asarray(reach.target) - start, np.asarray(push.target) - start, atol=1e-12)
    assert reach.mapping_case == push.mapping_case


def test_holding_reach_holds_the_robot_where_it_is():
    controller = started()
    ticks(controller, 6.0, REACH_RIGHT)
    held = ticks(controller, 2.0, Intent(reach=True))
    assert {c.state for c in held} == {"correcting"} and held[0].s == held[-1].s
    assert held[-1].target == held[0].target and held[-1].reaching


def test_a_reach_smaller_than_the_overshoot_is_refused():
    with pytest.raises(ConfigError, match="reach = 0.01 m is below overshoot = 0.03 m"):
        ControllerConfig(reach=0.01)
    with pytest.raises(ConfigError, match="reach_speed_factor"):
        ControllerConfig(reach_speed_factor=0.0)


# ------------------------------------------------------------------------- the glide back
@pytest.mark.parametrize("reach", [0.08, 0.15])
def test_after_release_the_robot_glides_back_inside_within_the_shrink_back_window(reach):
    controller = started(WIDENING, reach=reach)
    released = ticks(controller, 20.0, Intent(stick=(0.0, -1.0), reach=True))[-1]
    excess0 = excess(WIDENING, released)
    assert excess0 == pytest.approx(reach, abs=1e-12)
    window = controller.config.shrink_back_disks * WIDENING.spacing * reach / OVERSHOOT
    commands = []
    for _ in range(100_000):
        commands.append(controller.tick(0.001))
        if commands[-1].rho <= 1.0:
            break
    excesses = np.array([excess(WIDENING, c) for c in commands])
    travelled = np.array([c.s - released.s for c in commands])
    assert (np.diff(excesses) <= 1e-12).all()
    np.testing.assert_allclose(excesses[:-1], excess0 * (1.0 - travelled[:-1] / window), atol=1e-9)
    assert not commands[-1].out_of_canal and commands[-1].rho == 1.0
    assert window - 1e-9 <= travelled[-1] < window + 0.06 * 0.001 * 1.01
    # The glide is no steeper than from the largest elastic excess: overshoot per window of disks.
    assert excess0 / window == pytest.approx(OVERSHOOT / (controller.config.shrink_back_disks * WIDENING.spacing))
    assert largest_step(commands) <= controller.config.max_speed * 0.001 * (1 + 1e-9)
    assert controller.safety_counts().distance_clamped == 0


def test_releasing_reach_while_pushing_goes_back_to_the_elastic_boundary_without_a_jump():
    controller = started()
    reached = ticks(controller, 12.0, REACH_RIGHT)
    pushing = ticks(controller, 3.0, RIGHT)  # still pushing out: the target stays, it does not jump in
    assert excess(ARCH, pushing[-1]) == pytest.approx(REACH, abs=1e-12) and not pushing[-1].reaching
    inwards = ticks(controller, 6.0, Intent(stick=(-1.0, 0.0)))  # pulling in: full correction speed
    distances = np.array([plane_distance(ARCH, c, c.target)[0] for c in inwards])
    beyond = distances > ARCH.disk_at(0).radius + HANDOVER * OVERSHOOT
    np.testing.assert_allclose(np.diff(distances)[beyond[1:]] * HZ, -0.033, rtol=1e-9)
    again = ticks(controller, 3.0, RIGHT)  # elastic again: pushing out stays below the overshoot
    assert 0.0 < max(excess(ARCH, c) for c in again) < OVERSHOOT
    commands = reached[-10:] + pushing + inwards + again  # (the first ticks turn from progress into the push)
    targets = np.array([c.target for c in commands])
    assert np.linalg.norm(np.diff(targets, axis=0), axis=1).max() <= 0.033 * DT * (1 + 1e-9)  # no jump
    assert largest_step(commands) <= controller.config.max_speed * DT
    assert controller.safety_counts().distance_clamped == 0


@pytest.mark.parametrize("interruption", ["stop", "pause", "release", "reach_off", "disconnect"])
def test_the_command_is_continuous_across_press_release_stop_and_pause(interruption):
    controller = started()
    commands = ticks(controller, 0.5, RIGHT) + ticks(controller, 8.0, REACH_RIGHT)
    then = {
        "stop": [Intent(stop=True)],
        "pause": [Intent(pause_toggle=True, stick=(1.0, 0.0), reach=True)],
        "release": [Intent()],
        "reach_off": [RIGHT],
        "disconnect": [Intent(connected=False, stick=(1.0, 0.0), reach=True)],
    }[interruption]
    commands += [controller.tick(DT, then[0])] + ticks(controller, 2.0, then[0] if interruption != "stop" else Intent())
    if interruption == "stop":
        controller.reset()
        commands += [controller.tick(DT, Intent(start=True))] + ticks(controller, 3.0)
    elif interruption in ("pause", "disconnect"):
        commands += [controller.tick(DT, Intent(start=True))] + ticks(controller, 3.0, REACH_RIGHT)
    commands += ticks(controller, 10.0)
    config = controller.config
    assert largest_step(commands) <= config.max_speed * DT * (1 + 1e-9)
    for c in commands:
        assert excess(ARCH, c, c.position) <= REACH + 1e-9
    assert controller.safety_counts().distance_clamped == 0
    assert not commands[-1].reaching


def test_a_reach_toward_a_workspace_bound_stops_at_the_bound():
    # Where does a reach to the right go from here? Run it without a robot first.
    probe = started()
    disk_center = np.asarray(ARCH.disk_at(probe.tick(DT).s).center)
    direction = np.asarray(ticks(probe, 12.0, REACH_RIGHT)[-1].target) - disk_center
    axis = int(np.argmax(np.abs(direction)))
    sign = float(np.sign(direction[axis]))
    bound = disk_center[axis] + sign * 0.1  # beyond the elastic limit (6 cm), before the reach (18 cm)
    box_min, box_max = [-1.5] * 3, [1.5] * 3
    (box_max if sign > 0 else box_min)[axis] = bound
    robot = GuardedRobot(FakeRobot(), workspace=Workspace(tuple(box_min), tuple(box_max), reach=math.inf))

    def intent_at(now):
        if now < DT / 2:
            return Intent(start=True)
        return REACH_RIGHT if now >= 1.0 else Intent()

    runner = Runner(make(**PLAIN), robot, Feed(intent_at), config=RunConfig(realtime=False), clock=lambda: 0.0)
    for _ in range(round(13.0 / DT)):
        command = runner.tick(runner.ticks * DT)
    sent = np.array([c[0][axis] for c in robot.robot.commands])
    assert excess(ARCH, command) == pytest.approx(REACH, abs=1e-9)  # the controller's target went on ...
    assert (sign * (sent - bound) <= 1e-12).all()  # ... the arm stopped at the workspace bound
    assert sent[-1] == pytest.approx(bound, abs=1e-9)
    assert runner.tracking_loss is None


# ------------------------------------------------------------------------------- the log
def test_reaches_are_logged_with_their_largest_excess_and_counted_in_the_summary():
    controller = started()
    ticks(controller, 12.0, REACH_RIGHT)
    ticks(controller, 1.0, Intent(stick=(-1.0, 0.0), reach=True))
    ticks(controller, 5.0)
    ticks(controller, 1.0, Intent(reach=True))  # a second reach without a push
    ticks(controller, 1.0)
    starts, ends = controller.log.of_kind("reach_start"), controller.log.of_kind("reach_end")
    assert len(starts) == len(ends) == 2
    assert ends[0]["largest_excess"] == pytest.approx(REACH, abs=1e-12)
    assert ends[0]["excess"] == pytest.approx(REACH - 0.5 * 0.033, abs=1e-9)
    assert ends[0]["duration"] == pytest.approx(13.0, abs=DT) and ends[0]["start"] == starts[0]["t"]
    assert ends[1]["largest_excess"] == 0.0
    summary = summarize_session(controller.log)
    assert summary.reaches == 2 and summary.largest_reach == pytest.approx(REACH, abs=1e-12)
    assert summary.excursions == 1


# --------------------------------------------------------------------------- random input
moves = st.tuples(
    st.floats(-1.0, 1.0),
    st.floats(-1.0, 1.0),
    st.booleans(),  # reach
    st.integers(0, 14).map(lambda k: {0: "stop", 1: "pause_toggle", 2: "start", 3: "reverse", 4: "mode_toggle"}.get(k)),
    st.integers(1, 200),  # ticks
)


@settings(max_examples=40, deadline=None)
@given(
    steps=st.lists(moves, min_size=3, max_size=30),
    hz=st.sampled_from([10, 100, 1000]),
    reach=st.sampled_from([0.03, 0.1, 0.15]),
    overshoot=st.sampled_from([0.0, 0.03]),
    mapping=st.sampled_from(["fixed", "dynamic"]),
)
def test_random_sticks_and_reaches_stay_finite_within_radius_plus_reach(steps, hz, reach, overshoot, mapping):
    controller = make(WIDENING, mapping, reach=reach, overshoot=overshoot, **PLAIN)
    controller.tick(1.0 / hz, Intent(start=True))
    previous = controller.tick(1.0 / hz)
    for jx, jy, held, action, repeat in steps:
        stick = (jx, jy) if math.hypot(jx, jy) > 0.05 else (0.0, 0.0)
        press = {action: True} if action else {}
        for k in range(repeat):
            if action == "stop" and k == 1:
                controller.reset()
            command = controller.tick(1.0 / hz, Intent(stick=stick, reach=held, **(press if k == 0 else {})))
            values = (*command.position, *command.target, command.s, command.rho, command.phi)
            assert all(math.isfinite(v) for v in values)
            limit = plane_distance(WIDENING, command, command.position)[1].radius + reach
            assert plane_distance(WIDENING, command, command.target)[0] <= limit * (1 + 1e-9)
            assert plane_distance(WIDENING, command, command.position)[0] <= limit * (1 + 1e-9)
            step = math.dist(command.position, previous.position)
            assert step <= controller.config.max_speed / hz * (1 + 1e-9)
            assert command.reaching == (held and command.state == "correcting")
            previous = command
    if overshoot > 0.0:  # (a hard wall, overshoot 0, may clamp the lag of a push along it, reach or not)
        assert controller.safety_counts().distance_clamped == 0


# ------------------------------------------------------------------------ devices and pages
def test_the_bundled_profiles_bind_reach_to_a_button_of_its_own():
    from canalsa.devices import load_profile

    expected = {"xbox": ("righttrigger", "hold"), "dualsense": ("righttrigger", "hold"),
                "generic": ("righttrigger", "hold"), "ps5_access": ("righttrigger", "toggle")}  # fmt: skip
    for name, (button, mode) in expected.items():
        profile = load_profile(name)
        assert profile.buttons_for("reach") == (button,), name
        assert profile.binding(button).mode == mode
        assert [b.action for b in profile.buttons].count("reach") == 1


def test_the_reach_key_and_the_reach_button_hold_reach():
    from canalsa.devices.keyboard import KeyboardInput, keyboard_help
    from canalsa.viewer.web_input import ACTION_BUTTON_LABELS, WebInput

    keys = KeyboardInput()
    keys.press("f", 0.0)
    assert keys.poll(0.1).reach and not keys.poll(0.5).reach  # a terminal key holds for hold_time
    keys.press("f", 1.0)
    keys.release("f")
    assert not keys.poll(1.1).reach
    assert ("F", "reach past the edge") in keyboard_help()
    web = WebInput(clock=lambda: 0.0)
    web.page_opened(1)
    web.hold_action("reach", now=10.0, client_id=1)
    assert web.intent(10.1).reach and not web.intent(10.5).reach
    assert ACTION_BUTTON_LABELS["reach"] == "⤢ Reach past the edge"


def test_the_cheat_sheet_and_the_status_show_reach():
    from canalsa.devices import load_profile
    from canalsa.viewer.panel import STATUS_LINES, cheat_sheet_markdown, status_markdown

    sheet = cheat_sheet_markdown(load_profile("xbox"))
    assert "| RT | reach past the edge (hold) |" in sheet and "| F | reach past the edge |" in sheet
    assert "| R2 | reach past the edge (press on / off) |" in cheat_sheet_markdown(load_profile("ps5_access"))
    controller = started()
    status = status_markdown(ticks(controller, 8.0, REACH_RIGHT)[-1], ARCH.length)
    assert "REACHING" in status and len(status.split("  \n")) == STATUS_LINES
    status = status_markdown(ticks(controller, 0.1)[-1], ARCH.length)
    assert "REACHING" not in status and "OUTSIDE" in status


def test_reach_moves_the_robot_in_orientation_mode_too_and_letting_go_tilts_again():
    controller = started()
    controller.tick(DT, Intent(mode_toggle=True))
    tilting = ticks(controller, 0.5, RIGHT)
    assert tilting[-1].state == "orienting" and tilting[-1].tilt > 0.0
    reached = ticks(controller, 10.0, REACH_RIGHT)
    assert reached[-1].state == "correcting" and reached[-1].reaching
    assert excess(ARCH, reached[-1]) > 0.1 and reached[-1].tilt == tilting[-1].tilt
    again = ticks(controller, 0.5, RIGHT)  # reach let go, stick held: it tilts, the target stays
    assert again[-1].state == "orienting" and not again[-1].reaching
    assert again[-1].target == reached[-1].target and again[-1].tilt > reached[-1].tilt
    kinds = [e["event"] for e in controller.log.events if e["event"] in ("correction", "tilt", "reach_end")]
    assert kinds == ["tilt", "reach_end", "correction"]
    commands = tilting + reached + again + ticks(controller, 10.0)
    targets = np.array([c.target for c in commands])
    assert np.linalg.norm(np.diff(targets, axis=0), axis=1).max() < controller.config.max_speed * DT
    assert controller.safety_counts().distance_clamped == 0
