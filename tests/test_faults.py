"""Faults, each a test: what the devices, the controller and the run loop do when things go wrong.

``docs/safety.md`` lists every case with its expected behaviour and the test that checks it. The
run loop is driven tick by tick with a perfect-tracking fake robot (no simulator needed); the
gamepad is a real :class:`Gamepad` reading an SDL virtual joystick.
"""

from __future__ import annotations

import dataclasses
import importlib.util
import io
import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from canalsa.control import ControllerState, Intent, SessionLog
from canalsa.devices import ScriptedInput, ScriptStep
from canalsa.robots import Robot, RobotState
from canalsa.runner import RunConfig, Runner

from conftest import REPO_ROOT, raw_intent
from test_controller import ARCH, PLAIN, make, plane_distance

DT = 0.01  # the run loop's control period, s (100 Hz)
OVERSHOOT = 0.03  # the default elastic overshoot, m



class FakeRobot:
    """A robot that tracks every command perfectly, and fails on request; it starts at ``position``.

    Attributes
    ----------
    commands : list of (position, orientation, gripper, dt)
        Every command received, as plain tuples.
    frozen : bool
        The measured state stops updating but still says ``ok`` (a stale pose nobody noticed).
    error : str
        Non-empty: the robot says ``ok=False`` with this reason and holds its last pose.
    """

    def __init__(self, position=ARCH.centers[0], orientation=ARCH.orientations[0]) -> None:
        self.commands: list[tuple] = []
        self.frozen = False
        self.error = ""
        # At the arch canal's start, where an approach would have brought it.
        self._state = RobotState(position, orientation, 0.0, np.zeros(7), 0.0)

    def reset(self) -> RobotState:
        return self.state()

    def command(self, position, orientation, gripper, dt) -> RobotState:
        self.commands.append((tuple(map(float, position)), tuple(map(float, orientation)), float(gripper), float(dt)))
        if not (self.frozen or self.error):
            old = self._state
            self._state = RobotState(position, orientation, gripper, old.joint_positions, old.time + dt)
        return self.state()

    def state(self) -> RobotState:
        return dataclasses.replace(self._state, ok=not self.error, error=self.error)


class Feed:
    """An input source playing ``intent_at(now)``."""

    def __init__(self, intent_at):
        self.intent_at = intent_at

    def poll(self, now: float) -> Intent:
        return self.intent_at(now)


def loop(inputs, robot: FakeRobot | None = None, **settings_) -> Runner:
    """A headless run loop at 100 Hz on the arch canal (fixed mapping) with ``settings_``."""
    return Runner(make(**settings_), robot or FakeRobot(), inputs, config=RunConfig(realtime=False), clock=lambda: 0.0)


def controller_log(runner: Runner) -> SessionLog:
    return runner.controller.log


def tick_for(runner: Runner, seconds: float) -> list:
    """Tick ``runner`` for ``seconds`` of its own time; returns the commands."""
    return [runner.tick(runner.ticks * runner.dt) for _ in range(round(seconds / runner.dt))]


def assert_safe(commands, canal=ARCH, overshoot=OVERSHOOT) -> None:
    """Every command is finite and within ``radius + overshoot`` of its disk centre."""
    for command in commands:
        numbers = (*command.position, *command.orientation, *command.target, command.s, command.rho, command.phi)
        assert all(math.isfinite(v) for v in numbers), command
        distance, disk = plane_distance(canal, command, command.position)
        assert distance <= (disk.radius + overshoot) * (1 + 1e-9)


def test_the_fake_robot_is_a_robot():
    assert isinstance(FakeRobot(), Robot)


# ------------------------------------------------------------------------------------ gamepad
def test_gamepad_unplugged_mid_correction_pauses_holds_and_resumes_only_on_start():
    sdl2 = pytest.importorskip("sdl2")
    from test_gamepad_sdl import FULL, XBOX, VirtualPad

    from canalsa.devices import Gamepad, load_profile
    from canalsa.devices.gamepad import start_sdl, stop_sdl

    start_sdl(sdl2)
    pads = [VirtualPad(*XBOX)]
    try:
        with Gamepad(load_profile("xbox")) as gamepad:
            robot = FakeRobot()
            runner = loop(gamepad, robot)
            pads[0].button("start", True)
            tick_for(runner, 0.05)
            pads[0].button("start", False)
            assert tick_for(runner, 0.5)[-1].state == "running"
            pads[0].axis("leftx", FULL)
            pushed = tick_for(runner, 0.3)[-1]
            assert pushed.state == "correcting" and pushed.rho > 0.0

            pads[0].unplug()  # mid-correction, stick still pushed
            held = tick_for(runner, 1.0)
            assert {c.state for c in held} == {ControllerState.PAUSED}
            assert {c.target for c in held} == {held[0].target}, "the target moved after the unplug"
            settled = [position for position, *_ in robot.commands[-90:]]
            assert set(settled) == {held[0].target}, "the command does not hold"
            assert max(math.dist(c.position, held[0].target) for c in held) < 1e-3  # braking only
            (pause,) = controller_log(runner).of_kind("pause")
            assert pause["reason"] == "disconnected"
            assert controller_log(runner).of_kind("correction")[-1]["end"] == pytest.approx(pause["t"])

            pads.append(VirtualPad(*XBOX))  # plugged in again, stick pushed: still paused
            pads[1].axis("leftx", FULL)
            replugged = tick_for(runner, 0.5)
            assert {c.state for c in replugged} == {ControllerState.PAUSED}
            assert {c.target for c in replugged} == {held[0].target}
            assert [e["event"] for e in controller_log(runner).events if e["event"].endswith("connected")] == [
                "disconnected", "reconnected",
            ]  # fmt: skip

            pads[1].axis("leftx", 0)
            pads[1].button("start", True)
            resumed = tick_for(runner, 0.5)
            pads[1].button("start", False)
            assert resumed[-1].state == "running" and resumed[-1].s > held[-1].s
            assert runner.controller.safety_counts().disconnections == 1
    finally:
        for pad in pads:
            if pad.attached:
                pad.unplug()
        stop_sdl(sdl2)


# -------------------------------------------------------------------- bursts, gaps, late input
@st.composite
def tick_lengths(draw, length: float, max_dt: float = 0.09) -> list[float]:
    """Tick lengths that add up to ``length``: random cuts, and bursts of microsecond ticks."""
    points = set(draw(st.lists(st.floats(0.0, length, exclude_min=True, exclude_max=True), max_size=25)))
    points |= {length * k / math.ceil(length / max_dt) for k in range(1, math.ceil(length / max_dt))}
    for at, count in draw(st.lists(st.tuples(st.floats(0.0, length), st.integers(1, 60)), max_size=3)):
        points |= {at + k * 1e-6 for k in range(count)}
    cuts = [0.0, *sorted(p for p in points if 0.0 < p < length), length]
    return [b - a for a, b in itertools.pairwise(cuts)]


TIMELINE = ((0.4, (0.0, 0.0)), (0.6, (0.6, -0.4)), (0.6, (0.0, 0.0)))  # (seconds, stick): run, push, run


def play(controller, ticks_per_segment) -> None:
    first = True
    for (_, stick), ticks in zip(TIMELINE, ticks_per_segment):
        for dt in ticks:
            controller.tick(dt, Intent(stick=stick, start=first))
            first = False


@settings(max_examples=40, deadline=None)
@given(st.data())
def test_bursts_and_uneven_ticks_move_the_robot_as_far_as_regular_ticks(data):
    """Many intents in one control period (microsecond ticks) or few long ones: same motion."""
    regular = make()
    play(regular, [[seconds / round(seconds / DT)] * round(seconds / DT) for seconds, _ in TIMELINE])
    bursty = make()
    play(bursty, [data.draw(tick_lengths(seconds)) for seconds, _ in TIMELINE])
    a, b = regular.tick(0.0), bursty.tick(0.0)
    assert bursty.time == pytest.approx(regular.time, abs=1e-12)
    assert (b.s, b.rho, b.phi) == pytest.approx((a.s, a.rho, a.phi), abs=1e-9)
    assert math.dist(a.target, b.target) < 1e-9
    assert b.state == a.state == "running"


def test_a_burst_of_presses_between_two_ticks_acts_once_per_action():
    """The device queued many presses and stick values in one control period."""
    burst = [ScriptStep(t=0.0, press=("start",))]
    burst += [
        ScriptStep(t=0.491 + k * 1e-4, press=("gripper_toggle", "speed_up"), stick=(0.1 * k - 0.5, 0.3))
        for k in range(12)
    ]
    burst += [ScriptStep(t=0.4925, stick=(0.8, 0.0)), ScriptStep(t=5.0)]  # all between the ticks at 0.49 and 0.5
    runner = loop(ScriptedInput(burst))
    before = tick_for(runner, 0.5)[-1]
    after = runner.tick(0.5)
    assert after.gripper == 1.0 - before.gripper, "twelve toggles in one tick toggle once"
    assert after.speed_level == before.speed_level + 1
    assert after.state == "correcting"
    offset = np.subtract(after.target, before.target)
    axes = after.mapped_axes
    expected = 0.8 * 0.033 * DT * np.asarray(axes.right_direction)  # the latest stick value only
    np.testing.assert_allclose(offset, expected, atol=1e-12)


class LaggyDevice:
    """A device reporting its stick only now and then, with the report's age (like a network pad).

    Parameters
    ----------
    reports : list of (t_from, t_to, stick)
        While ``t_from <= now < t_to`` a report of ``stick`` arrives ``latency`` s late on every poll.
    latency : float
    """

    def __init__(self, reports, latency: float = 0.0):
        self.reports, self.latency = reports, latency
        self.stick, self.reported = (0.0, 0.0), 0.0

    def poll(self, now: float) -> Intent:
        start = now < DT / 2
        for t_from, t_to, stick in self.reports:
            if t_from <= now < t_to:
                self.stick, self.reported = stick, now - self.latency
        return Intent(stick=self.stick, stick_age=now - self.reported, start=start)


def test_a_device_that_goes_silent_lets_go_after_the_stick_timeout():
    device = LaggyDevice([(0.0, 0.5, (0.0, 0.0)), (0.5, 1.0, (1.0, 0.0)), (2.0, 2.5, (1.0, 0.0))])
    runner = loop(device)
    commands = tick_for(runner, 2.5)
    states = [str(c.state) for c in commands]
    silent_from, timeout = 100, 25  # ticks: the last report at 1.0 s, stick_timeout 0.25 s
    assert set(states[50 : silent_from + timeout]) == {"correcting"}
    assert set(states[silent_from + timeout + 1 : 200]) == {"running"}, "a silent device must not keep pushing"
    assert set(states[201:]) == {"correcting"}, "fresh reports act again"
    rho_released = commands[silent_from + timeout + 1].rho
    assert commands[199].rho == pytest.approx(rho_released), "no correction while silent"
    counts = runner.controller.safety_counts()
    assert counts.stale_stick == 1 and counts.nonfinite_inputs == 0
    assert [e["what"] for e in controller_log(runner).of_kind("safety")] == ["stale_stick"]


def test_late_stick_values_never_move_the_robot():
    late = LaggyDevice([(0.0, 3.0, (1.0, 0.5))], latency=0.3)  # every report 0.3 s old
    on_time = loop(Feed(lambda now: Intent(start=now < DT / 2)))
    runner = loop(late)
    commands = tick_for(runner, 3.0)
    reference = tick_for(on_time, 3.0)
    assert {str(c.state) for c in commands} == {"running"}
    assert commands[-1].rho == 0.0 and commands[-1].target == reference[-1].target
    assert runner.controller.safety_counts().stale_stick == 1


# --------------------------------------------------------------------------- broken values
BROKEN_INTENTS = [
    raw_intent(stick=(math.nan, 0.5)),
    raw_intent(stick=(math.inf, -math.inf)),
    raw_intent(stick=(0.5, 0.5), stick_age=math.nan),
    raw_intent(stick=(0.5, 0.5), stick_age=math.inf),
    raw_intent(stick="left"),  # type: ignore[arg-type]
    raw_intent(stick=None),  # type: ignore[arg-type]
    raw_intent(stick=(1.0, 2.0, 3.0)),  # type: ignore[arg-type]
]


def alternating(broken: bool):
    """0.2 s of start, then 0.2 s of each broken intent (or a released stick) after 0.2 s of a push."""

    def intent_at(now: float) -> Intent:
        k = int(now / 0.2 + 1e-9)
        if k == 0:
            return Intent(start=True)
        if k % 2 == 0:
            return Intent(stick=(0.0, 1.0))
        return BROKEN_INTENTS[(k - 1) // 2 % len(BROKEN_INTENTS)] if broken else Intent()

    return Feed(intent_at)


def test_broken_device_values_are_rejected_counted_and_never_commanded():
    robot = FakeRobot()
    runner = loop(alternating(broken=True), robot)
    commands = tick_for(runner, 0.4 * len(BROKEN_INTENTS) + 0.2)
    assert_safe(commands)
    assert all(all(math.isfinite(v) for v in (*p, *q, g, dt)) for p, q, g, dt in robot.commands)
    released = tick_for(loop(alternating(broken=False)), 0.4 * len(BROKEN_INTENTS) + 0.2)
    assert [c.position for c in commands] == [c.position for c in released], "broken values act as a released stick"
    counts = runner.controller.safety_counts()
    assert counts.nonfinite_inputs == 20 * len(BROKEN_INTENTS)
    assert [e["what"] for e in controller_log(runner).of_kind("safety")] == ["nonfinite_stick"] * len(BROKEN_INTENTS)
    controller_log(runner).write_jsonl(io.StringIO())  # strict JSON: no NaN reached the log


def test_huge_stick_values_count_as_full_deflection():
    huge = loop(Feed(lambda now: raw_intent(start=now < DT / 2, stick=(1e308, -1e308) if now >= 0.2 else (0.0, 0.0))))
    full = loop(Feed(lambda now: Intent(start=now < DT / 2, stick=(1.0, -1.0) if now >= 0.2 else (0.0, 0.0))))
    a, b = tick_for(huge, 0.5), tick_for(full, 0.5)
    assert a[-1].target == b[-1].target
    assert_safe(a)


numbers = st.floats(allow_nan=True, allow_infinity=True) | st.sampled_from((0.0, -0.0, 1e308, -1e308, 5e-324))
rarely = st.integers(0, 24).map(lambda k: k == 0)
intents = st.builds(
    raw_intent,
    stick=st.tuples(numbers, numbers)
    | st.tuples(st.floats(-1.5, 1.5), st.floats(-1.5, 1.5))
    | st.sampled_from((None, "x", (1.0,))),
    stick_age=numbers | st.floats(0.0, 0.3),
    connected=st.integers(0, 9).map(lambda k: k != 0),
    start=st.booleans(),
    stop=rarely,
    pause_toggle=rarely,
    reverse=rarely,
    gripper_toggle=rarely,
    speed_up=rarely,
    speed_down=rarely,
    home=rarely,
    rotate_cw=st.booleans(),
    rotate_ccw=st.booleans(),
)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(numbers | st.floats(1e-4, 0.2), intents), min_size=1, max_size=80))
def test_any_input_and_any_dt_give_a_finite_command_within_the_limit(steps):
    controller = make(mapping="dynamic")
    commands = [controller.tick(dt, intent) for dt, intent in steps]
    assert_safe(commands)
    assert math.isfinite(controller.time)
    controller.log.write_jsonl(io.StringIO())


# ------------------------------------------------------------------------------- time steps
def test_zero_negative_and_five_second_steps_move_nothing_or_are_clamped():
    """A loop that measures dt with a clock that stalls, jumps back, or stops for 5 s."""
    controller = make(**PLAIN)
    controller.tick(DT, Intent(start=True))
    for _ in range(50):
        before = controller.tick(DT)
    for dt in (0.0, -0.005, -5.0):
        command = controller.tick(dt, Intent(stick=(1.0, 0.0)))
        assert (command.position, command.s, command.rho) == (before.position, before.s, before.rho), dt
        assert controller.time == before.time
    stalled = controller.tick(5.0)
    max_dt = controller.config.max_dt
    assert stalled.s == pytest.approx(before.s + controller.config.initial_speed * max_dt, rel=1e-9)
    assert math.dist(stalled.position, before.position) <= controller.config.max_speed * max_dt
    counts = controller.safety_counts()
    assert (counts.nonpositive_dt, counts.clamped_dt) == (3, 1)
    assert [e["what"] for e in controller.log.of_kind("safety")] == ["nonpositive_dt", "clamped_dt"]


def test_a_denormal_time_step_moves_nothing_and_commands_no_nan():
    """dt = 5e-324 s made 1 / dt overflow in the motion limiter: the command was NaN."""
    controller = make()
    controller.tick(DT, Intent(start=True))
    before = controller.tick(DT, Intent(stick=(0.0, 1.0)))
    for dt in (5e-324, 1e-310, 1e-300):
        command = controller.tick(dt, Intent(stick=(0.0, 1.0)))
        assert_safe([command])
        assert math.dist(command.position, before.position) < 1e-12
    assert_safe([controller.tick(DT, Intent(stick=(0.0, 1.0)))])


class StallingClock:
    """A wall clock that runs late on every read and jumps 5 s once (the machine stalled)."""

    def __init__(self, stall_at: int = 40):
        self.t, self.reads, self.stall_at = 1000.0, 0, stall_at

    def __call__(self) -> float:
        self.reads += 1
        self.t += 0.011 + (5.0 if self.reads == self.stall_at else 0.0)
        return self.t


def test_a_stalled_run_loop_neither_jumps_nor_catches_up():
    script = ScriptedInput([ScriptStep(0.0, press=("start",)), ScriptStep(0.1, stick=(0.0, 1.0)), ScriptStep(60.0)])
    robot = FakeRobot()
    runner = Runner(make(), robot, script, config=RunConfig(realtime=True), clock=StallingClock())
    result = runner.run(duration=1.0)
    assert result.ticks == 100 and runner.controller.time == pytest.approx(1.0)
    assert result.wall_seconds > 5.0  # the stall happened, and the loop never slept to wait
    assert {dt for *_, dt in robot.commands[:-1]} == {DT}, "the robot got the control period on every tick"
    steps = [math.dist(a[0], b[0]) for a, b in zip(robot.commands, robot.commands[1:])]
    assert max(steps) <= runner.controller.config.max_speed * DT * (1 + 1e-9)


# ---------------------------------------------------------------------------------- robot
def test_a_failing_robot_does_not_crash_the_loop_and_gets_no_hold_command():
    robot = FakeRobot()
    runner = loop(Feed(lambda now: Intent(start=now < DT / 2)), robot)
    tick_for(runner, 0.5)
    robot.error = "measured pose is 1.2 s old; check the robot"
    result = runner.run(duration=1.0)
    assert result.ticks == 100 and not result.robot_state.ok
    assert len(robot.commands) == 100, "no hold command is sent to a robot that is not ok"
    assert math.isfinite(result.max_tracking_error)


def test_a_robot_that_reports_not_ok_pauses_the_controller_until_start():
    robot = FakeRobot()
    starts = {0.0, 2.0}
    runner = loop(Feed(lambda now: Intent(start=round(now, 6) in starts)), robot)
    tick_for(runner, 0.5)
    robot.error = "measured pose is stale"
    failing = tick_for(runner, 0.5)
    assert failing[-1].state == "paused" and failing[-1].target == failing[1].target
    robot.error = ""
    recovered = tick_for(runner, 0.5)
    assert recovered[-1].state == "paused", "a recovered robot does not resume by itself"
    tick_for(runner, 0.5)
    assert runner.tick(2.0).state == "running"
    assert controller_log(runner).of_kind("pause")[0]["reason"] == "disconnected"


# --------------------------------------------------------------------------------- viewer
def open_page(port: int):
    """A viewer page reduced to its websocket: it connects and reports its camera, as a browser does."""
    import msgspec
    import viser
    import websockets.sync.client
    from viser._messages import ViewerCameraMessage

    page = websockets.sync.client.connect(
        f"ws://127.0.0.1:{port}", origin=f"http://127.0.0.1:{port}", subprotocols=[f"viser-v{viser.__version__}"]
    )  # the viewer accepts its own page only
    camera = ViewerCameraMessage(
        wxyz=(1.0, 0.0, 0.0, 0.0), position=(1.0, 0.0, 0.5), fov=1.0, near=0.01, far=100.0, image_height=480,
        image_width=640, look_at=(0.45, 0.0, 0.5), up_direction=(0.0, 0.0, 1.0),
    )  # fmt: skip
    page.send(msgspec.msgpack.encode(camera.as_serializable_dict()))  # viser's "the page is up"
    return page


def wait_until(condition, ticking, seconds: float = 60.0):
    """Run ``ticking()`` every 10 ms of wall time until ``condition()``; returns the commands.

    ``seconds`` only guards against a hang: the test waits for the state, however long a loaded
    machine takes to reach it.
    """
    import time

    commands, deadline = [], time.monotonic() + seconds
    while not condition():
        assert time.monotonic() < deadline, "timed out"
        commands.append(ticking())
        time.sleep(0.01)
    return commands


def test_a_viewer_page_that_drops_its_connection_pauses_a_web_driven_run():
    pytest.importorskip("viser", reason="the viewer needs viser (pip install canalsa[viewer])")
    import logging
    import socket

    from test_viewer import free_port

    from canalsa.viewer import Viewer

    logging.getLogger("websockets").setLevel(logging.CRITICAL)  # the dropped page's reader complains
    viewer = Viewer(ARCH, port=free_port(), show_robot=False).start()
    try:
        page = open_page(viewer.server.get_port())
        web = viewer.web_input
        wait_until(lambda: viewer.web_intent().connected, lambda: None)
        (page_id,) = viewer.server.get_clients()
        runner = Runner(make(), FakeRobot(), Feed(lambda now: Intent()), viewer=viewer,
                        config=RunConfig(realtime=False, web_only=True))  # fmt: skip
        web.press("start", client_id=page_id)

        def push():  # the page repeats its hold message while the pad button is down
            web.hold_direction("right", client_id=page_id)
            return runner.tick(runner.ticks * runner.dt)

        pushed = [push() for _ in range(30)]
        assert pushed[-1].state == "correcting"
        page.socket.shutdown(socket.SHUT_RDWR)  # the page vanishes mid-push, without a goodbye
        wait_until(lambda: not viewer.web_intent().connected, push)  # the server notices the closed page
        held = tick_for(runner, 0.5)  # the viewer keeps being updated with no page open
        assert {c.state for c in held} == {ControllerState.PAUSED}
        assert {c.target for c in held} == {held[0].target}
        assert controller_log(runner).of_kind("pause")[-1]["reason"] == "disconnected"

        again = open_page(viewer.server.get_port())  # a new page: still paused until start
        wait_until(lambda: viewer.web_intent().connected, lambda: runner.tick(runner.ticks * runner.dt))
        # The closed page's last holds count until they expire (see the next test): wait for that.
        wait_until(lambda: viewer.web_intent().stick == (0.0, 0.0), lambda: None)
        assert tick_for(runner, 0.2)[-1].state == "paused"
        (new_id,) = viewer.server.get_clients()
        web.press("start", client_id=new_id)
        assert tick_for(runner, 0.2)[-1].state == "running"
        again.close()
        page.close()
    finally:
        viewer.stop()


def test_the_held_buttons_of_a_closed_page_are_forgotten():
    pytest.importorskip("viser", reason="the viewer needs viser (pip install canalsa[viewer])")
    from canalsa.viewer import WebInput

    web = WebInput(clock=lambda: 10.0)
    web.page_opened(1)
    web.hold_direction("right", now=10.0, client_id=1)
    web.press("start", client_id=1)
    web.page_closed(1)  # the page dies mid-push
    web.page_opened(2)  # the user reloads it at once
    intent = web.intent(10.05)
    assert intent.stick == (0.0, 0.0) and not intent.start, "the dead page's push and click must not act"


# ----------------------------------------------------------------------------------- soak
def load_soak():
    path = REPO_ROOT / "benchmarks" / "bench_soak.py"
    spec = importlib.util.spec_from_file_location("bench_soak", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_two_simulated_minutes_of_random_input_stay_finite_inside_and_do_not_drift():
    result = load_soak().run(hours=2.0 / 60.0, robot_minutes=0.0, seed=3)
    assert result["simulated_seconds"] == pytest.approx(120.0, abs=0.1) and result["ticks"] > 1000
    assert result["nan_commands"] == 0
    assert result["max_excess_m"] <= 0.0
    assert result["max_drift_m"] <= 1e-9
    assert result["ratio_rule_exact"] and result["end_repeat_error_m"] == 0.0
    assert result["end_position_equals_target"]
    assert result["memory_growth_not_in_log_kb"] < 10_000
    user = result["user"]
    assert user["push"] > 10 and user["reverse"] > 0 and user["gripper_toggle"] > 0
    assert user["reach"] > 0 and user["mode_toggle"] > 0
