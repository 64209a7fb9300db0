"""The native ROS 2 robot against a real ROS 2 graph: a fake arm node in its own process.

Each test gets its own ROS domain (per xdist worker and test) and discovery limited to this
machine, so tests never see each other's nodes. Waits are on states (a pose arrived, the robot
became unhealthy), with generous guards only against hanging.
"""

from __future__ import annotations

import itertools
import json
import os
import queue
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

rclpy = pytest.importorskip("rclpy", reason="the ROS 2 tests need the ros2 extra (pip install 'canalsa[ros2]')")

from canalsa.errors import ConfigError, FormatError, MissingDependencyError, RobotConnectionError  # noqa: E402
from canalsa.devices.robot_health import RobotHealthInput  # noqa: E402
from canalsa.robots.rosbridge import load_rosbridge_config  # noqa: E402
from canalsa.robots.ros2 import Ros2Client, Ros2Config, Ros2Options, Ros2Robot, load_ros2_config, twist_toward  # noqa: E402
from canalsa.robots.ros2.messages import message_from_dict, message_to_dict  # noqa: E402
from canalsa.robots.rosbridge.config import RosbridgeConfig  # noqa: E402

ARM = Path(__file__).with_name("ros2_arm.py")
START = (0.45, 0.0, 0.35)
GUARD = 120.0  # seconds: only against a hang, never a timing claim (CI runs browsers beside it)
_DOMAINS = itertools.count()


@pytest.fixture(autouse=True)
def _localhost_only(monkeypatch):
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")


@pytest.fixture
def domain() -> int:
    worker = os.environ.get("PYTEST_XDIST_WORKER", "gw0").removeprefix("gw")
    return 100 + 20 * (int(worker) % 6) + next(_DOMAINS) % 20


def wait_until(condition, what: str, guard: float = GUARD):
    deadline = time.monotonic() + guard
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"gave up waiting for {what}")
        time.sleep(0.01)


class FakeArm:
    """The ``ros2_arm.py`` node in a subprocess, with its output lines in a queue."""

    def __init__(self, domain: int, *extra: str, start=START):
        command = [sys.executable, str(ARM), "--domain", str(domain), "--start", *map(str, start), *extra]
        env = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
        self.process = subprocess.Popen(
            command, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=env, bufsize=1
        )
        self.lines: queue.Queue[str] = queue.Queue()
        threading.Thread(target=self._read, daemon=True).start()
        self.expect("ready")

    def _read(self) -> None:
        for line in self.process.stdout:
            self.lines.put(line.strip())

    def expect(self, prefix: str) -> str:
        deadline = time.monotonic() + GUARD
        while True:
            try:
                line = self.lines.get(timeout=max(0.0, deadline - time.monotonic()))
            except queue.Empty:
                raise AssertionError(f"the fake arm never printed {prefix!r}") from None
            if line.startswith(prefix):
                return line

    def send(self, command: str) -> None:
        self.process.stdin.write(command + "\n")
        self.process.stdin.flush()
        self.expect(f"mode {command}")

    def kill(self) -> None:
        if self.process.poll() is None:
            self.process.kill()
        self.process.wait(timeout=GUARD)

    def close(self) -> None:
        if self.process.poll() is None:
            try:
                self.process.stdin.write("exit\n")
                self.process.stdin.flush()
                self.process.wait(timeout=5.0)
            except (BrokenPipeError, subprocess.TimeoutExpired):
                pass
        self.kill()


@pytest.fixture
def arms():
    started: list[FakeArm] = []

    def start(domain: int, *extra: str, start=START) -> FakeArm:
        arm = FakeArm(domain, *extra, start=start)
        started.append(arm)
        return arm

    yield start
    for arm in started:
        arm.close()


def ros2_config(domain: int, **options) -> Ros2Config:
    topics = RosbridgeConfig(ros_version=2, connect_timeout=GUARD, stale_after=0.5, gripper_type="none")
    return Ros2Config(topics, Ros2Options(domain_id=domain, **options))


@pytest.fixture
def robots():
    opened: list[Ros2Robot] = []

    def open_(config: Ros2Config) -> Ros2Robot:
        robot = Ros2Robot(config)
        opened.append(robot)
        return robot

    yield open_
    for robot in opened:
        robot.close()


# --- messages and configuration -----------------------------------------------------------------


def test_messages_round_trip_through_rclpy_objects():
    values = {
        "header": {"stamp": {"sec": 12, "nanosec": 5}, "frame_id": "base"},
        "pose": {"position": {"x": 0.1, "y": -0.2, "z": 0.3}, "orientation": {"x": 0.0, "y": 1.0, "z": 0.0, "w": 0.0}},
    }
    message = message_from_dict("geometry_msgs/PoseStamped", values)
    assert message.pose.position.y == -0.2 and message.header.frame_id == "base"
    assert message_to_dict(message) == values
    image = message_to_dict(message_from_dict("sensor_msgs/CompressedImage", {"format": "jpeg", "data": b"\x01\x02"}))
    assert image["data"] == b"\x01\x02"


@pytest.mark.parametrize(
    "msg_type, values, problem",
    [
        ("geometry_msgs/PoseStamped", {"pose": {"positon": {}}}, "no field 'positon'"),
        ("std_msgs/Float64", {"data": "half"}, "does not fit"),
    ],
)
def test_messages_that_do_not_fit_their_type_are_refused(msg_type, values, problem):
    with pytest.raises(FormatError, match=problem):
        message_from_dict(msg_type, values)


def test_unknown_message_types_say_what_to_install():
    with pytest.raises(MissingDependencyError, match="pip install ros-jazzy-moveit-msgs"):
        message_from_dict("moveit_msgs/ServoCommandType", {})


def test_one_file_configures_both_transports(tmp_path):
    path = tmp_path / "robot.toml"
    path.write_text(
        '[rosbridge]\nurl = "ws://arm:9090"\n\n'
        '[ros2]\ndomain_id = 7\nframe_id = "base_link"\npose_topic = "/arm/pose"\noutput = "twist"\n\n'
        "[joy]\nleft_stick_axes = [2, 3]\n\n"
        "[workspace]\nreach = 0.9\n"
    )
    ros2 = load_ros2_config(path)
    assert ros2.options.domain_id == 7 and ros2.options.output == "twist"
    assert ros2.topics.pose_topic == "/arm/pose" and ros2.topics.frame_id == "base_link"
    assert ros2.topics.ros_version == 2 and ros2.topics.joy.left_stick_axes == (2, 3)
    assert ros2.topics.workspace.reach == 0.9  # the motion envelope's bounds hold for ROS 2 too
    assert load_rosbridge_config(path).url == "ws://arm:9090"
    assert load_rosbridge_config(path).workspace == ros2.topics.workspace
    assert load_ros2_config(path, domain_id=3).options.domain_id == 3


@pytest.mark.parametrize(
    "text, message",
    [
        ('[ros2]\nurl = "ws://a:1"\n', "do not apply to ROS 2"),
        ('[ros2]\noutput = "torque"\n', "output"),
        ("[ros2]\ndomain_id = 300\n", "domain_id"),
        ('[ros2]\ncommand_reliability = "sometimes"\n', "command_reliability"),
        ("[ros2]\npose_topik = '/a'\n", "unknown setting"),
        ("[ros3]\n", "unknown table"),
    ],
)
def test_bad_ros2_tables_name_the_problem(tmp_path, text, message):
    path = tmp_path / "robot.toml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=message):
        load_ros2_config(path)


def test_twist_is_proportional_and_capped():
    q = np.array([0.0, 1.0, 0.0, 0.0])
    linear, angular = twist_toward(np.zeros(3), q, np.array([0.01, 0.0, 0.0]), q, 4.0, 0.25, 1.0)
    assert np.allclose(linear, [0.04, 0.0, 0.0]) and np.allclose(angular, 0.0)
    linear, _ = twist_toward(np.zeros(3), q, np.array([0.0, 3.0, 4.0]), q, 4.0, 0.25, 1.0)
    assert np.isclose(np.linalg.norm(linear), 0.25) and np.allclose(linear / 0.25, [0.0, 0.6, 0.8])
    turned = np.array([0.0, np.sin(0.75), 0.0, np.cos(0.75)])  # 1.5 rad about y from identity
    _, angular = twist_toward(np.zeros(3), [0, 0, 0, 1], np.zeros(3), turned, 4.0, 0.25, 1.0)
    assert np.isclose(np.linalg.norm(angular), 1.0) and np.allclose(angular / 1.0, [0.0, 1.0, 0.0])


# --- against the fake arm ------------------------------------------------------------------------


def drive(robot: Ros2Robot, target, until, guard_ticks: int = 3000):
    """Command ``target`` at 50 Hz until ``until(state)``; the last state."""
    orientation = robot.state().orientation
    for _ in range(guard_ticks):
        state = robot.command(np.asarray(target, float), orientation, 0.0, 0.02)
        if until(state):
            return state
    raise AssertionError(f"after {guard_ticks} commands: {state}")


def test_robot_follows_commands_on_a_real_ros2_graph(domain, arms, robots):
    arm = arms(domain)
    robot = robots(ros2_config(domain))
    assert np.allclose(robot.state().position, START)
    target = np.array(START) + [0.05, -0.03, 0.02]
    state = drive(robot, target, lambda s: s.ok and s.position_error < 0.002)
    arm.expect("commanded")
    assert np.linalg.norm(state.position - target) < 0.01  # tracking within 1 cm at steady state
    assert robot.published > 0 and robot.healthy


def test_a_dead_arm_pauses_and_a_restarted_one_needs_an_explicit_resume(domain, arms, robots):
    from canalsa.control import ControllerState, Intent, SharedController
    from canalsa.core.build import canal_from_directrix
    from canalsa.core.mapping import DynamicMapping, ViewFrame

    arm = arms(domain)
    robot = robots(ros2_config(domain))
    health = RobotHealthInput(robot)
    assert health.poll(0.0).connected
    arm.kill()
    wait_until(lambda: not robot.healthy, "the robot to notice the dead arm")
    assert "old" in robot.state().error and not health.poll(1.0).connected
    assert health.outages == 1
    arms(domain)
    wait_until(lambda: robot.healthy, "the restarted arm's pose")
    assert health.poll(2.0).connected
    # The controller paused by the outage stays paused until the user presses start.
    line = np.array(START) + np.linspace([0, -0.1, 0], [0, 0.1, 0], 50)
    controller = SharedController(canal_from_directrix(line, 0.03), DynamicMapping(), ViewFrame.from_name("front"))
    controller.tick(0.01, Intent(start=True))
    controller.tick(0.01, Intent(connected=False))
    assert controller.state is ControllerState.PAUSED
    controller.tick(0.01, Intent())
    assert controller.state is ControllerState.PAUSED
    controller.tick(0.01, Intent(start=True))
    assert controller.state is not ControllerState.PAUSED


def test_a_frozen_arm_makes_the_robot_unhealthy_and_holds_the_target(domain, arms, robots):
    arm = arms(domain)
    robot = robots(ros2_config(domain))
    arm.send("freeze")
    wait_until(lambda: not robot.healthy, "staleness")
    held = robot.state()
    state = robot.command(np.array(START) + [0.2, 0.0, 0.0], held.orientation, 0.0, 0.02)
    assert not state.ok and "old" in state.error
    arm.send("go")
    wait_until(lambda: robot.healthy, "the pose to flow again")


def test_a_qos_mismatch_is_named_with_its_fix(domain, arms, robots):
    arms(domain, "--reliable-commands")
    robot = robots(ros2_config(domain))  # best-effort commands: a reliable subscriber cannot match
    wait_until(lambda: robot.client.qos_problems, "the incompatible-QoS event")
    problem = robot.health_problem()
    assert "/commanded_pose" in problem and 'command_reliability = "reliable"' in problem
    assert not robot.state().ok
    robot.close()
    fixed = robots(ros2_config(domain, command_reliability="reliable"))
    target = np.array(START) + [0.02, 0.0, 0.0]
    drive(fixed, target, lambda s: s.ok and s.position_error < 0.002)
    assert not fixed.client.qos_problems


def test_twist_output_streams_velocities_toward_the_target_and_zero_when_stale(domain, arms, robots):
    arm = arms(domain)
    robot = robots(ros2_config(domain, output="twist"))
    received: list[dict] = []
    listener = Ros2Client(domain_id=domain).connect()
    try:
        listener.subscribe("/servo_node/delta_twist_cmds", "geometry_msgs/TwistStamped", received.append)
        target = np.array(START) + [0.0, 0.1, 0.0]
        drive(robot, target, lambda s: len(received) > 5)
        linear = received[-1]["twist"]["linear"]
        assert linear["y"] > 0.0 and abs(linear["x"]) < 1e-6 and abs(linear["z"]) < 1e-6
        arm.send("freeze")
        wait_until(lambda: not robot.healthy, "staleness")
        count = len(received)
        drive(robot, target, lambda s: len(received) > count + 3)
        assert all(m["twist"]["linear"] == {"x": 0.0, "y": 0.0, "z": 0.0} for m in received[count + 1 :])
    finally:
        listener.close()


def test_no_pose_gives_a_clear_error(domain):
    config = ros2_config(domain)
    config = Ros2Config(
        RosbridgeConfig(ros_version=2, connect_timeout=0.3, pose_topic="/nobody"), config.options
    )
    with pytest.raises(RobotConnectionError, match="no geometry_msgs/PoseStamped arrived on /nobody"):
        Ros2Robot(config)


# --- the command line ----------------------------------------------------------------------------


def _robot_file(tmp_path: Path, domain: int) -> Path:
    path = tmp_path / "robot.toml"
    path.write_text(f'[ros2]\ndomain_id = {domain}\ngripper_type = "none"\nconnect_timeout = 60.0\n')
    return path


def test_canalsa_run_drives_a_ros2_arm(domain, arms, tmp_path, arch_canal):
    from canalsa.cli import main

    canal_path = arch_canal.save(tmp_path / "arch.npz")
    arm = arms(domain, start=tuple(arch_canal.centers[0]))
    script = tmp_path / "script.jsonl"
    steps = ({"t": 0.0, "press": ["start"]}, {"t": 0.5, "stick": [0.5, 0.0]}, {"t": 1.0, "stick": [0.0, 0.0]}, {"t": 1.5})
    script.write_text("".join(json.dumps(step) + "\n" for step in steps))
    out = tmp_path / "out"
    status = main(["run", str(canal_path), "--robot", "ros2", "--config", str(_robot_file(tmp_path, domain)),
                   "--headless", "--input", f"script:{script}", "--output", str(out)])  # fmt: skip
    assert status == 0
    arm.expect("commanded")
    logs = list(out.rglob("session.jsonl"))
    assert len(logs) == 1
    events = [json.loads(line)["event"] for line in logs[0].read_text().splitlines()]
    assert "start" in events and any(e.startswith("correction") for e in events)


def test_canalsa_record_from_a_ros2_arm_gives_demonstrations_that_build(domain, arms, tmp_path):
    from canalsa.cli import main

    arm = arms(domain)
    config = _robot_file(tmp_path, domain)
    recorded = []
    for k, offset in enumerate((0.0, 0.02)):
        script = tmp_path / f"record{k}.jsonl"
        # The arm is taught for 3 s of its own time; the stop comes after that.
        steps = ({"t": 0.0, "press": ["start"]}, {"t": 4.0, "press": ["stop"]})
        script.write_text("".join(json.dumps(step) + "\n" for step in steps))
        output = tmp_path / f"demo{k}.csv"
        teaching = threading.Thread(target=arm.send, args=(f"teach {offset}",))
        recorder = threading.Thread(
            target=lambda: recorded.append(
                main(["record", "--robot", "ros2", "--config", str(config), "-o", str(output),
                      "--input", f"script:{script}"])  # fmt: skip
            )
        )
        recorder.start()
        teaching.start()
        teaching.join()
        recorder.join(GUARD * 2)
        assert recorded[-1] == 0 and output.is_file()
    assert main(["build", str(tmp_path / "demo0.csv"), str(tmp_path / "demo1.csv"), "-o", str(tmp_path / "c.npz")]) == 0


def test_joy_and_camera_topics_reach_the_input_and_the_viewer(domain, arms, robots):
    import io

    from PIL import Image

    from canalsa.devices import load_profile
    from canalsa.devices.ros_joy import JoyInput

    arms(domain)
    topics = RosbridgeConfig(ros_version=2, connect_timeout=GUARD, gripper_type="none", camera_topic="/camera")
    robot = robots(Ros2Config(topics, Ros2Options(domain_id=domain)))
    joy = JoyInput.subscribed(robot.client, load_profile("xbox"), topics.joy, topics.joy_topic)
    publisher = Ros2Client(domain_id=domain).connect()
    try:
        publisher.advertise("/joy", "sensor_msgs/Joy")
        publisher.advertise("/camera", "sensor_msgs/CompressedImage")
        buffer = io.BytesIO()
        Image.new("RGB", (8, 6), (255, 0, 0)).save(buffer, format="PNG")
        pressed = {"axes": [0.0] * 8, "buttons": [0] * 7 + [1] + [0] * 3}  # start
        seen = []

        def start_arrived() -> bool:
            publisher.publish("/joy", pressed)
            seen.append(joy.poll(time.monotonic()))
            return any(intent.start for intent in seen)

        wait_until(start_arrived, "the start button over /joy")

        def image_arrived() -> bool:
            publisher.publish("/camera", {"format": "png", "data": buffer.getvalue()})
            return robot.render(width=4, height=3) is not None

        wait_until(image_arrived, "a camera image")
        image = robot.render(width=4, height=3)
        assert image.shape == (3, 4, 3) and tuple(image[0, 0]) == (255, 0, 0)
    finally:
        publisher.close()
