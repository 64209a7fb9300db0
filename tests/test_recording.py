"""Recording demonstrations: the pure recorder, free teleoperation, and ``canalsa record`` end to end."""

from __future__ import annotations

import json
import math
import threading

import numpy as np
import pytest
import typer
from hypothesis import given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from canalsa.core.canal import Canal
from canalsa.cli import main
from canalsa.control import Intent
from canalsa.errors import ConfigError, DemonstrationError, OutputError, RobotConnectionError
from canalsa.formats import load_demonstrations
from canalsa.core.mapping import ViewFrame
from canalsa.recording import DemonstrationRecorder, RecorderState, Teleop, TeleopConfig
from canalsa.recording.cli import check_output, record_command

from conftest import raw_intent
from rosbridge_server import FakeRosbridge, PoseFeeder, wait_until

Q = (0.0, 0.0, 0.0, 1.0)


def line(k: int) -> tuple[float, float, float]:
    """The k-th sample of a straight 1 mm-per-sample demonstration along +y."""
    return (0.4, 0.001 * k, 0.3)


def recording(n: int = 20, with_gripper: bool = False) -> DemonstrationRecorder:
    recorder = DemonstrationRecorder("demo.csv", with_gripper=with_gripper)
    recorder.start()
    for k in range(n):
        recorder.add(10.0 + 0.01 * k, line(k), Q, float(k >= n // 2) if with_gripper else None)
    return recorder


# --- the recorder ----------------------------------------------------------------------------------


def test_recorder_keeps_only_what_comes_between_start_and_stop():
    recorder = DemonstrationRecorder()
    assert not recorder.add(1.0, line(0), Q) and recorder.state is RecorderState.WAITING
    assert not recorder.handle(Intent(stop=True))  # stop before start does nothing
    assert recorder.handle(Intent(start=True)) and recorder.state is RecorderState.RECORDING
    for k in range(10):
        assert recorder.add(2.0 + 0.1 * k, line(k), Q)
    assert recorder.handle(Intent(start=True)) and recorder.state is RecorderState.STOPPED
    assert not recorder.add(5.0, line(99), Q)
    assert not recorder.handle(Intent(start=True))  # a stopped recording does not restart
    demo = recorder.demonstration()
    assert demo.n_samples == 10 and demo.gripper is None
    np.testing.assert_allclose(demo.times, 0.1 * np.arange(10), atol=1e-12)
    np.testing.assert_allclose(demo.positions, [line(k) for k in range(10)])
    assert recorder.positions.shape == (10, 3) and recorder.duration == pytest.approx(0.9)


def test_stop_action_ends_a_recording():
    recorder = DemonstrationRecorder()
    recorder.handle(Intent(start=True))
    assert recorder.handle(Intent(stop=True)) and recorder.state is RecorderState.STOPPED


def test_recorder_rejects_bad_samples():
    recorder = recording(10, with_gripper=True)
    t = 10.2
    for sample in (
        (math.nan, line(0), Q, 0.0),
        (t, (math.inf, 0, 0), Q, 0.0),
        (t, line(0), (0, 0, 0, 0), 0.0),
        (t, line(0), Q, 1.5),
        (t, (1, 2), Q, 0.0),
        (10.09, line(0), Q, 0.0),  # the last sample's stamp again: a repeated message
    ):
        assert not recorder.add(*sample)
    assert recorder.rejected == 6 and recorder.n_samples == 10 and not recorder.has_gaps
    assert recorder.add(t, line(10), (0, 0, 0, 2), 1.0)
    np.testing.assert_array_equal(recorder.demonstration().orientations[-1], Q)
    with pytest.raises(ConfigError, match="gripper"):
        recorder.add(21.0, line(11), Q)


def test_too_short_a_recording_says_so():
    with pytest.raises(DemonstrationError, match="only 3 samples"):
        recording(3).demonstration()


def test_a_pose_stamped_far_in_the_future_is_skipped_and_the_recording_goes_on():
    recorder = recording(10)  # 10.00 ... 10.09 s
    assert not recorder.add(4e9, line(10), Q)  # a stamp in the year 2096
    for k in range(11, 30):
        assert recorder.add(10.0 + 0.01 * k, line(k), Q)  # not silently dropped after the stray one
    assert recorder.skipped == 1 and recorder.clock_jumps == 0 and recorder.n_samples == 29
    assert recorder.gap_report() == "1 sample skipped (first at 0.09 s)"
    with pytest.raises(DemonstrationError, match=r"gaps: 1 sample skipped .*--allow-gaps"):
        recorder.demonstration()
    demo = recorder.demonstration(allow_gaps=True)
    assert demo.n_samples == 29 and np.all(np.diff(demo.times) > 0)


def test_a_clock_that_steps_back_is_followed_counted_and_refused_unless_allowed():
    recorder = recording(20)  # 10.00 ... 10.19 s
    for k in range(20, 60):
        recorder.add(3.0 + 0.01 * k, line(k), Q)  # the clock stepped back 7.2 s
    assert recorder.n_samples == 60 and recorder.skipped == 0 and recorder.clock_jumps == 1
    assert "1 clock jump (first at 0.19 s)" in recorder.gap_report()
    demo = recorder.demonstration(allow_gaps=True)
    np.testing.assert_allclose(np.diff(demo.times), 0.01, atol=1e-9)  # the timeline carries on evenly
    np.testing.assert_array_equal(demo.positions, [line(k) for k in range(60)])
    with pytest.raises(DemonstrationError, match="1 clock jump"):
        recorder.demonstration()


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.floats(-1e10, 1e10, allow_nan=False), min_size=1, max_size=40),
    st.floats(-1e10, 1e10, allow_nan=False),
)
def test_recorded_times_always_increase_and_any_stamps_never_stop_the_recording(stamps, restart):
    recorder = DemonstrationRecorder()
    recorder.start()
    for k, stamp in enumerate(stamps):
        recorder.add(stamp, line(k % 50), Q)
    held = len(recorder._pending)
    assert recorder.rejected + recorder.skipped + held + recorder.n_samples == len(stamps)
    before = recorder.n_samples
    for k in range(2 * recorder.resync_samples):  # then a regular feed from any clock value
        recorder.add(restart + 0.01 * k * max(1.0, abs(restart) * 1e-12), line(k), Q)
    assert recorder.n_samples >= before + recorder.resync_samples
    times = np.array(recorder._times)
    assert np.all(np.diff(times) > 0) and np.all(np.isfinite(times))


# --- teleoperation -----------------------------------------------------------------------------------


def test_teleop_moves_in_the_users_view_and_up_while_rotate_is_held():
    start = np.array([0.45, 0.0, 0.45])
    teleop = Teleop(ViewFrame.front(), start, Q, TeleopConfig(speed=0.1))
    position, orientation, gripper = teleop.tick(0.1, Intent(stick=(1.0, 0.0)), start)
    np.testing.assert_allclose(position - start, [0.0, 0.01, 0.0])  # the front user's right is +y
    position, _, _ = teleop.tick(0.1, Intent(stick=(0.0, 1.0)), position)
    np.testing.assert_allclose(position - start, [-0.01, 0.01, 0.0])  # forward: away from the user
    position, _, _ = teleop.tick(0.1, Intent(stick=(0.0, 1.0), rotate_cw=True), position)
    np.testing.assert_allclose(position - start, [-0.01, 0.01, 0.01])  # up
    np.testing.assert_array_equal(orientation, Q)
    assert gripper == 0.0 and teleop.tick(0.0, Intent(gripper_toggle=True), position)[2] == 1.0
    teleop.tick(0.0, Intent(reverse=True), position)  # latches the height mode
    latched, _, _ = teleop.tick(0.1, Intent(stick=(0.0, -1.0)), position)
    np.testing.assert_allclose(latched - position, [0.0, 0.0, -0.01])
    teleop.tick(0.0, Intent(reverse=True), position)
    np.testing.assert_allclose(teleop.tick(0.1, Intent(stick=(0.0, -1.0)), latched)[0] - latched, [0.01, 0.0, 0.0])
    left_user = Teleop(ViewFrame.left(), start, Q, TeleopConfig(speed=0.1))
    np.testing.assert_allclose(left_user.tick(0.1, Intent(stick=(1.0, 0.0)), start)[0] - start, [-0.01, 0.0, 0.0])


def test_teleop_target_stays_near_the_arm_and_in_the_workspace():
    config = TeleopConfig(speed=1.0, max_lead=0.05, workspace_max=(0.8, 0.6, 0.5))
    start = np.array([0.45, 0.0, 0.45])
    teleop = Teleop(ViewFrame.front(), start, Q, config)
    for _ in range(20):
        position, _, _ = teleop.tick(0.1, Intent(stick=(1.0, 0.0)), start)  # the arm does not follow
    assert np.linalg.norm(position - start) == pytest.approx(0.05)
    arm = start.copy()
    for _ in range(50):
        arm, _, _ = teleop.tick(0.1, Intent(stick=(0.0, 1.0), rotate_cw=True), arm)  # the arm follows
    assert arm[2] == pytest.approx(0.5)
    before = teleop.position.copy()
    for stick, dt in (((math.nan, 0.0), 0.1), ((1.0, 0.0), math.nan), ((1.0, 0.0), -1.0)):
        np.testing.assert_array_equal(teleop.tick(dt, raw_intent(stick=stick), arm)[0], before)


# --- the command -------------------------------------------------------------------------------------


def record_app() -> typer.Typer:
    app = typer.Typer()
    app.command()(record_command)
    return app


def write_script(path, steps) -> str:
    path.write_text("".join(json.dumps(step) + "\n" for step in steps))
    return f"script:{path}"


def test_output_checks(tmp_path):
    existing = tmp_path / "demo.csv"
    existing.write_text("x")
    with pytest.raises(OutputError, match="exists already.*--force"):
        check_output(existing, force=False)
    check_output(existing, force=True)
    with pytest.raises(ConfigError, match=".csv or .npz"):
        check_output(tmp_path / "demo.txt", force=False)
    with pytest.raises(ConfigError, match="does not exist"):
        check_output(tmp_path / "missing" / "demo.csv", force=False)


def test_record_refuses_to_overwrite_and_bad_options(tmp_path):
    existing = tmp_path / "demo.csv"
    existing.write_text("keep me")
    result = CliRunner().invoke(record_app(), ["-o", str(existing), "--robot", "sim", "--input", "script:x"])
    assert isinstance(result.exception, OutputError) and "exists already" in str(result.exception)
    assert existing.read_text() == "keep me"
    new = tmp_path / "new.csv"
    for args, message in (
        (["--robot", "ur5"], "unknown robot"),
        (["--robot", "sim", "--url", "ws://a:9090"], "for a real robot"),
        (["--robot", "sim", "--input", "joy"], "rosbridge"),
        (["--robot", "sim", "--input", "web"], "unknown input"),
    ):
        result = CliRunner().invoke(record_app(), ["-o", str(new), *args])
        assert isinstance(result.exception, ConfigError) and message in str(result.exception), args
    assert not new.exists()


def press_joy_start(server) -> None:
    """Press and release the Xbox layout's start button on ``/joy`` (start, or stop when recording)."""
    for buttons in ([7], []):
        server.publish("/joy", {"axes": [0.0] * 8, "buttons": [1 if i in buttons else 0 for i in range(11)]})


def test_record_from_rosbridge_with_header_stamps_and_gripper(tmp_path):
    output = tmp_path / "demo1.csv"
    with FakeRosbridge() as server, PoseFeeder(server, position=line, stamp_step=0.004) as feeder:

        def start_toggle_stop():  # each step waits for poses, however slowly a busy machine sends them
            wait_until(lambda: server.subscribed("/joy") and server.subscribed("/gripper_state"), what="topics")
            for step in (lambda: press_joy_start(server),
                         lambda: server.publish("/gripper_state", {"data": "toggle_gripper"}),
                         lambda: press_joy_start(server)):  # fmt: skip
                mark = feeder.sent
                wait_until(lambda mark=mark: feeder.sent >= mark + 20, what="more poses")
                step()

        driver = threading.Thread(target=start_toggle_stop)
        driver.start()
        args = ["-o", str(output), "--robot", "rosbridge", "--url", server.url, "--topic", "/lio_1c/pose",
                "--gripper-topic", "/gripper_state", "--input", "joy"]  # fmt: skip
        result = CliRunner().invoke(record_app(), args)
        driver.join(60.0)
    assert result.exit_code == 0, (result.output, result.exception)
    assert "wrote" in result.output and "stopped after" in result.output
    assert not server.published()  # recording publishes nothing
    (demo,) = load_demonstrations(output)
    assert demo.n_samples >= 30  # 40 poses were sent between start and stop; a few may be in flight
    np.testing.assert_allclose(np.diff(demo.times), 0.004, atol=1e-6)  # header stamps, not arrival times
    steps = np.diff(demo.positions[:, 1])
    np.testing.assert_allclose(steps, 0.001, atol=1e-12)  # consecutive messages, none lost or repeated
    assert demo.gripper[0] == 0.0 and demo.gripper[-1] == 1.0 and set(demo.gripper) == {0.0, 1.0}


def test_record_from_rosbridge_without_poses_fails_clearly(tmp_path):
    config = tmp_path / "robot.toml"
    config.write_text("[rosbridge]\nconnect_timeout = 2.0\n")  # long enough to connect on a busy machine
    script = write_script(tmp_path / "s.jsonl", [{"t": 0.0, "press": ["start"]}])
    with FakeRosbridge() as server:
        result = CliRunner().invoke(
            record_app(),
            [
                "-o",
                str(tmp_path / "d.csv"),
                "--robot",
                "rosbridge",
                "--url",
                server.url,
                "--config",
                str(config),
                "--topic",
                "/nobody/pose",
                "--input",
                script,
            ],
        )
    assert isinstance(result.exception, RobotConnectionError) and "/nobody/pose" in str(result.exception)
    assert not (tmp_path / "d.csv").exists()


def test_record_sim_demonstrations_that_canalsa_build_accepts(tmp_path):
    up_by_holding = [{"t": 1.1, "stick": [0.0, 1.0], "hold": ["rotate_cw"]}, {"t": 1.6, "hold": []}]
    up_by_toggling = [{"t": 1.1, "stick": [0.0, 1.0], "press": ["reverse"]}, {"t": 1.6, "press": ["reverse"]}]
    outputs = []
    for k, (lateral, up) in enumerate(((0.0, up_by_holding), (0.3, up_by_toggling))):
        script = write_script(
            tmp_path / f"teleop{k}.jsonl",
            [
                {"t": 0.05, "press": ["start"]},
                {"t": 0.1, "stick": [1.0, lateral]},
                *up,
                {"t": 1.6, "stick": [1.0, 0.0], "press": ["gripper_toggle"]},
                {"t": 2.5, "stick": [0.0, 0.0]},
                {"t": 2.7, "press": ["stop"]},
            ],
        )
        outputs.append(tmp_path / f"demo{k + 1}.csv")
        result = CliRunner().invoke(record_app(), ["-o", str(outputs[-1]), "--robot", "sim", "--input", script])
        assert result.exit_code == 0, (result.output, result.exception)
    demos = load_demonstrations(outputs)
    for demo in demos:
        assert demo.times[-1] == pytest.approx(2.65, abs=0.02)
        moved = demo.positions[-1] - demo.positions[0]
        assert moved[1] > 0.12 and moved[2] > 0.03  # right (+y for a front user), then up
        assert demo.gripper[0] == 0.0 and demo.gripper[-1] == 1.0
    canal_path = tmp_path / "canal.npz"
    assert main(["build", *map(str, outputs), "-o", str(canal_path)]) == 0
    assert Canal.load(canal_path).length > 0.15


def test_a_script_that_never_starts_is_an_error(tmp_path):
    script = write_script(tmp_path / "idle.jsonl", [{"t": 0.1, "stick": [1.0, 0.0]}])
    result = CliRunner().invoke(record_app(), ["-o", str(tmp_path / "d.csv"), "--robot", "sim", "--input", script])
    assert isinstance(result.exception, ConfigError) and "before the recording started" in str(result.exception)


def test_record_from_rosbridge_started_and_stopped_by_a_ros_joystick(tmp_path):
    output = tmp_path / "demo.npz"
    with FakeRosbridge() as server, PoseFeeder(server, position=line) as feeder:

        def press_start_twice():
            wait_until(lambda: server.subscribed("/joy") and feeder.sent > 5, what="/joy and poses")
            for buttons in ([7], [], [7]):  # start pressed, released, pressed again: stop
                mark = feeder.sent
                wait_until(lambda mark=mark: feeder.sent >= mark + 10, what="more poses")
                presses.append(feeder.sent)
                server.publish("/joy", {"axes": [0.0] * 8, "buttons": [1 if i in buttons else 0 for i in range(11)]})

        presses: list[int] = []
        presser = threading.Thread(target=press_start_twice)
        presser.start()
        result = CliRunner().invoke(
            record_app(), ["-o", str(output), "--robot", "rosbridge", "--url", server.url, "--input", "joy"]
        )
        presser.join(60.0)
    assert result.exit_code == 0, (result.output, result.exception)
    (demo,) = load_demonstrations(output)
    first, last = np.rint(demo.positions[[0, -1], 1] / 0.001)  # indices of the first and last pose kept
    assert presses[0] <= first and last >= presses[2] - 1 and demo.n_samples >= 15
    assert demo.gripper is None


# --- gaps and partial recordings --------------------------------------------------------------------


@pytest.mark.parametrize("allow", [False, True])
def test_record_from_rosbridge_with_a_clock_that_steps_back_reports_the_gap(tmp_path, allow):
    output = tmp_path / "demo.csv"
    script = write_script(tmp_path / "start_stop.jsonl", [{"t": 0.2, "press": ["start"]}, {"t": 1.0, "press": ["stop"]}])
    partial = tmp_path / "demo.partial.csv"
    jumped = threading.Event()

    def stamp(k: int) -> float:
        if not jumped.is_set() and partial.exists() and len(partial.read_text().splitlines()) > 12:
            jumped.set()  # ten samples recorded: now the robot's clock steps back 5 s
        return 1000.0 + 0.01 * k - (5.0 if jumped.is_set() else 0.0)

    with FakeRosbridge() as server, PoseFeeder(server, position=line, stamp=stamp):
        args = ["-o", str(output), "--robot", "rosbridge", "--url", server.url, "--input", script]
        result = CliRunner().invoke(record_app(), args + (["--allow-gaps"] if allow else []))
    assert "clock jump" in result.output  # said when the recording stopped
    if allow:
        assert result.exit_code == 0, (result.output, result.exception)
        (demo,) = load_demonstrations(output)
        assert np.all(np.diff(demo.times) > 0) and np.diff(demo.times).max() < 0.05
        assert not partial.exists()
    else:
        assert isinstance(result.exception, DemonstrationError)
        message = str(result.exception)
        assert "the recording has gaps: " in message and "1 clock jump" in message and "--allow-gaps" in message
        assert f"kept in {partial}" in message and not output.exists()
        (kept,) = load_demonstrations(partial)
        assert kept.n_samples > 20


def test_the_partial_recording_is_a_valid_demonstration_after_every_line(tmp_path):
    from canalsa.recording.partial import PartialRecording

    (tmp_path / "demo.partial.csv").write_text("someone else's file")
    partial = PartialRecording(tmp_path / "demo.npz", with_gripper=True)
    assert partial.path == tmp_path / "demo.partial-2.csv"
    recorder = DemonstrationRecorder("demo.npz", with_gripper=True, sink=partial.write)
    recorder.start()
    for k in range(12):
        recorder.add(5.0 + 0.01 * k, line(k), Q, float(k > 5))
        if k >= 7:  # readable at any moment (with enough samples for a demonstration), without closing
            (demo,) = load_demonstrations(partial.path)
            assert demo.n_samples == k + 1
    partial.close()
    np.testing.assert_array_equal(demo.positions, recorder.demonstration().positions)
    np.testing.assert_allclose(demo.times, recorder.demonstration().times, atol=1e-12)
    assert (tmp_path / "demo.partial.csv").read_text() == "someone else's file"
    partial.discard()
    assert not partial.path.exists()
