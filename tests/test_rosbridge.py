"""The rosbridge robot against an in-test rosbridge server: commands, gripper, poses, health, Joy."""

from __future__ import annotations

import base64
import io
import math
import threading

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from canalsa.control import ControllerState, Intent, SharedController
from canalsa.devices import load_profile
from canalsa.errors import ConfigError, FormatError, RobotConnectionError
from canalsa.core.mapping import ViewFrame, mapping_from_name
from canalsa.robots import GuardedRobot, Robot
from canalsa.robots.factory import make_robot
from canalsa.devices.robot_health import RobotHealthInput
from canalsa.devices.ros_joy import JoyInput
from canalsa.robots.rosbridge import (
    JoyLayout,
    RosbridgeClient,
    RosbridgeConfig,
    RosbridgeRobot,
    load_rosbridge_config,
    parse_url,
)
from canalsa.robots.rosbridge.messages import (
    gripper_message,
    header,
    pose_stamped_message,
    read_compressed_image,
    read_gripper,
    read_joy,
    read_pose,
    stamp_seconds,
)
from canalsa.runner import MergedInput, RunConfig, Runner
from canalsa.study.session_measures import summarize_session

from rosbridge_server import FakeRosbridge, pose_stamped, ros_stamp, wait_until

POSE_TOPIC = "/lio_1c/pose"
HOME = (0.4, -0.1, 0.3)
HOME_Q = (0.0, 1.0, 0.0, 0.0)


class FakeClock:
    """A monotonic clock that advances only when slept on."""

    def __init__(self, now: float = 100.0):
        self.now = now

    def __call__(self) -> float:
        return self.now

    def sleep(self, seconds: float) -> None:
        self.now += seconds


@pytest.fixture
def server():
    with FakeRosbridge() as running:
        yield running


@pytest.fixture
def clock():
    return FakeClock()


def publish_pose(server, position=HOME, orientation=HOME_Q, topic=POSE_TOPIC):
    wait_until(lambda: server.subscribed(topic), what=f"a subscription to {topic}")
    assert server.publish(topic, pose_stamped(position, orientation)) == 1


def flush(robot: RosbridgeRobot, server: FakeRosbridge) -> None:
    """Wait until everything the robot sent so far has reached the server (frames keep their order)."""
    robot.client.advertise("/flush", "std_msgs/Empty")
    count = len(server.published("/flush"))
    assert robot.client.publish("/flush", {})
    wait_until(lambda: len(server.published("/flush")) > count, what="the flush marker")


def connect_robot(server, clock, **settings_) -> RosbridgeRobot:
    """A robot on ``server`` with a fake clock, its first pose already published."""
    config = RosbridgeConfig(url=server.url, connect_timeout=30.0, reconnect_max_delay=0.2, **settings_)
    made: list = []
    thread = threading.Thread(
        target=lambda: made.append(RosbridgeRobot(config, clock=clock, sleep=clock.sleep, wall_time=lambda: 1234.5))
    )
    thread.start()
    publish_pose(server, topic=config.pose_topic)
    thread.join(60.0)  # a guard only: the robot returns as soon as the pose arrives
    assert made, "the robot did not connect"
    return made[0]


@pytest.fixture
def robot(server, clock):
    robot = connect_robot(server, clock)
    yield robot
    robot.close()


# --- configuration -----------------------------------------------------------------------------


def test_defaults_are_geosacs_compatible():
    config = RosbridgeConfig()
    assert (config.command_topic, config.frame_id, config.pose_topic) == (
        "/commanded_pose",
        "LIO_base_link",
        POSE_TOPIC,
    )
    assert (config.gripper_topic, config.gripper_type, config.gripper_toggle_text) == (
        "/gripper_state",
        "std_msgs/String",
        "toggle_gripper",
    )
    assert config.ros_version == 1 and config.joy_topic == "/joy" and config.camera_topic == ""


def test_config_file_sets_every_table_and_the_url_overrides(tmp_path):
    path = tmp_path / "robot.toml"
    path.write_text(
        '[rosbridge]\nurl = "ws://lio:9091"\nros_version = 2\nframe_id = "base_link"\ncommand_rate = 20\n'
        'gripper_type = "std_msgs/Float64"\ngripper_open_value = 0.08\ngripper_closed_value = 0.0\n'
        "[joy]\nleft_stick_axes = [1, 2]\nbuttons = { a = 3, start = 9 }\nrepeats = true\n"
    )
    config = load_rosbridge_config(path)
    assert (config.url, config.ros_version, config.frame_id, config.command_rate) == (
        "ws://lio:9091",
        2,
        "base_link",
        20.0,
    )
    assert config.joy == JoyLayout(left_stick_axes=(1, 2), buttons={"a": 3, "start": 9}, repeats=True)
    assert load_rosbridge_config(path, url="ws://other:9090").url == "ws://other:9090"
    assert load_rosbridge_config(None, url="ws://x:1").url == "ws://x:1"


@pytest.mark.parametrize(
    "text, message",
    [
        ("[rosbrige]\nurl = 'ws://a:1'\n", "unknown table"),
        ("[rosbridge]\npose_topik = '/a'\n", "unknown setting"),
        ("[rosbridge]\ncommand_rate = 0\n", "command_rate"),
        ("[rosbridge]\nros_version = 3\n", "ros_version"),
        ("[rosbridge]\npose_topic = 'no_slash'\n", "pose_topic"),
        ("[rosbridge]\ngripper_type = 'std_msgs/Bool'\n", "gripper_type"),
        ("[rosbridge]\ngripper_open_value = 1.0\n", "gripper_open_value"),
        ("[rosbridge]\nurl = 'http://a:9090'\n", "ws://"),
        ("[joy]\nbuttons = { trigger = 2 }\n", "unknown button"),
        ("[joy]\nx_sign = 2.0\n", "x_sign"),
        ("[rosbridge\n", "not valid TOML"),
    ],
)
def test_bad_config_files_name_the_problem(tmp_path, text, message):
    path = tmp_path / "robot.toml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=message):
        load_rosbridge_config(path)


def test_parse_url():
    assert parse_url("ws://robot.local:9091") == ("robot.local", 9091)
    assert parse_url("wss://10.0.0.2") == ("10.0.0.2", 9090)
    for bad in ("robot:9090", "ws://:9090", "ws://a:port"):
        with pytest.raises(ConfigError):
            parse_url(bad)


# --- messages ----------------------------------------------------------------------------------


def test_headers_follow_the_ros_version():
    assert header("f", 12.25, 1) == {"seq": 0, "stamp": {"secs": 12, "nsecs": 250_000_000}, "frame_id": "f"}
    assert header("f", 12.25, 2) == {"stamp": {"sec": 12, "nanosec": 250_000_000}, "frame_id": "f"}
    assert stamp_seconds({"header": header("f", 12.25, 1)}) == 12.25
    assert stamp_seconds({"header": header("f", 12.25, 2)}) == 12.25
    assert stamp_seconds({"header": {"stamp": ros_stamp(0.0)}}) is None
    assert stamp_seconds({}) is None


@pytest.mark.parametrize(
    "msg_type, wrap",
    [
        ("geometry_msgs/PoseStamped", lambda p, q: {"pose": {"position": p, "orientation": q}}),
        ("geometry_msgs/PoseWithCovarianceStamped", lambda p, q: {"pose": {"pose": {"position": p, "orientation": q}}}),
        ("geometry_msgs/TransformStamped", lambda p, q: {"transform": {"translation": p, "rotation": q}}),
    ],
)
def test_read_pose_of_every_type_normalises_the_quaternion(msg_type, wrap):
    message = wrap({"x": 1, "y": 2, "z": 3}, {"x": 0, "y": 0, "z": 0, "w": 2})
    message["header"] = header("base", 5.5, 1)
    position, orientation, stamp = read_pose(message, msg_type)
    np.testing.assert_array_equal(position, [1, 2, 3])
    np.testing.assert_array_equal(orientation, [0, 0, 0, 1])
    assert stamp == 5.5


@pytest.mark.parametrize(
    "message",
    [
        {},
        {"pose": {"position": {"x": 1, "y": 2}, "orientation": {"x": 0, "y": 0, "z": 0, "w": 1}}},
        {"pose": {"position": {"x": "a", "y": 0, "z": 0}, "orientation": {"x": 0, "y": 0, "z": 0, "w": 1}}},
        {"pose": {"position": {"x": math.nan, "y": 0, "z": 0}, "orientation": {"x": 0, "y": 0, "z": 0, "w": 1}}},
        {"pose": {"position": {"x": 0, "y": 0, "z": 0}, "orientation": {"x": 0, "y": 0, "z": 0, "w": 0}}},
    ],
)
def test_read_pose_rejects_unusable_messages(message):
    with pytest.raises(FormatError):
        read_pose(message, "geometry_msgs/PoseStamped")


def test_pose_stamped_message_is_xyzw():
    message = pose_stamped_message(np.array([1.0, 2, 3]), np.array([0.1, 0.2, 0.3, 0.9]), "LIO_base_link", 7.0, 1)
    assert message["header"]["frame_id"] == "LIO_base_link"
    assert message["pose"]["orientation"] == {"x": 0.1, "y": 0.2, "z": 0.3, "w": 0.9}


@settings(max_examples=50)
@given(closure=st.floats(0.0, 1.0), open_value=st.floats(-1.0, 1.0), span=st.floats(0.01, 1.0))
def test_float_gripper_messages_read_back(closure, open_value, span):
    config = RosbridgeConfig(
        gripper_type="std_msgs/Float64", gripper_open_value=open_value, gripper_closed_value=open_value + span
    )
    assert read_gripper(gripper_message(closure, config), config, 0.0) == pytest.approx(closure, abs=1e-9)


def test_string_gripper_messages_toggle():
    config = RosbridgeConfig()
    assert gripper_message(1.0, config) == {"data": "toggle_gripper"}
    assert read_gripper({"data": "toggle_gripper"}, config, 0.0) == 1.0
    assert read_gripper({"data": "toggle_gripper"}, config, 1.0) == 0.0
    assert read_gripper({"data": "something else"}, config, 1.0) == 1.0
    with pytest.raises(FormatError):
        read_gripper({"data": 3}, config, 0.0)


def test_compressed_image_and_joy_readers():
    assert read_compressed_image({"format": "jpeg", "data": base64.b64encode(b"\xff\xd8").decode()}) == (
        "jpeg",
        b"\xff\xd8",
    )
    assert read_compressed_image({"format": "png", "data": [1, 2]}) == ("png", b"\x01\x02")
    with pytest.raises(FormatError):
        read_compressed_image({"data": "not base64!"})
    assert read_joy({"axes": [0.5, -1], "buttons": [0, 1]}) == ((0.5, -1.0), (0, 1))
    for bad in ({"axes": [math.nan], "buttons": []}, {"axes": [0.0]}, {"axes": "x", "buttons": []}):
        with pytest.raises(FormatError):
            read_joy(bad)


# --- the robot -----------------------------------------------------------------------------------


def test_robot_implements_the_protocol_and_starts_where_the_robot_is(robot):
    assert isinstance(robot, Robot)
    state = robot.state()
    assert state.ok and state.error == ""
    np.testing.assert_allclose(state.position, HOME)
    np.testing.assert_allclose(state.orientation, HOME_Q)
    assert state.gripper == 0.0 and state.joint_positions.shape == (0,)


@pytest.fixture
def patient_robot(server, clock):
    """A robot that tolerates a minute without a measured pose (the fake clock runs ahead)."""
    robot = connect_robot(server, clock, stale_after=60.0)
    yield robot
    robot.close()


def test_commands_arrive_as_pose_stamped_with_frame_values_and_rate(server, patient_robot, clock):
    target = np.array([0.45, 0.05, 0.35])
    quaternion = np.array([0.0, 0.0, 0.6, 0.8])
    started = clock.now
    for _ in range(100):
        state = patient_robot.command(target, 2 * quaternion, 0.0, 0.01)
    assert clock.now - started == pytest.approx(1.0)  # each call took its dt
    assert state.ok and state.position_error == pytest.approx(np.linalg.norm(target - HOME))
    flush(patient_robot, server)
    assert len(server.published("/commanded_pose")) == 50
    assert server.advertised["/commanded_pose"] == "geometry_msgs/PoseStamped"
    message = server.published("/commanded_pose")[-1].msg
    assert message["header"] == {"seq": 0, "stamp": {"secs": 1234, "nsecs": 500_000_000}, "frame_id": "LIO_base_link"}
    assert message["pose"]["position"] == dict(zip("xyz", target.tolist()))
    assert message["pose"]["orientation"] == dict(zip("xyzw", quaternion.tolist()))
    assert patient_robot.published == 50


@pytest.mark.parametrize("rate, control_rate, expected", [(50.0, 100.0, 50), (20.0, 100.0, 20), (50.0, 25.0, 25)])
def test_command_rate_thins_out_fast_control(server, clock, rate, control_rate, expected):
    robot = connect_robot(server, clock, command_rate=rate, stale_after=60.0)
    try:
        for _ in range(int(control_rate)):
            robot.command(HOME, HOME_Q, 0.0, 1.0 / control_rate)
        flush(robot, server)
        assert len(server.published("/commanded_pose")) == expected == robot.published
    finally:
        robot.close()


def test_gripper_toggles_when_the_commanded_state_changes(server, robot):
    for closure in (0.0, 0.2, 0.7, 1.0, 1.0, 0.3, 0.0, 1.0):
        state = robot.command(HOME, HOME_Q, closure, 0.0)
    flush(robot, server)
    assert [p.msg for p in server.published("/gripper_state")] == [{"data": "toggle_gripper"}] * 3
    assert server.advertised["/gripper_state"] == "std_msgs/String"
    assert state.gripper == 1.0


def test_float_gripper_sends_the_mapped_opening(server, clock):
    robot = connect_robot(
        server, clock, gripper_type="std_msgs/Float64", gripper_open_value=0.08, gripper_closed_value=0.0, ros_version=2
    )
    try:
        for closure in (0.0, 0.5, 0.5, 1.0):
            robot.command(HOME, HOME_Q, closure, 0.0)
        flush(robot, server)
        assert [p.msg["data"] for p in server.published("/gripper_state")] == pytest.approx([0.04, 0.0])
        assert server.published("/commanded_pose")[0].msg["header"]["stamp"] == {"sec": 1234, "nanosec": 500_000_000}
    finally:
        robot.close()


def test_measured_pose_flows_into_the_state(server, robot):
    publish_pose(server, (0.5, 0.2, 0.1), (0.0, 0.0, 1.0, 0.0))
    wait_until(lambda: robot.state().position[0] == 0.5, what="the new pose")
    state = robot.state()
    np.testing.assert_allclose(state.position, (0.5, 0.2, 0.1))
    np.testing.assert_allclose(state.orientation, (0.0, 0.0, 1.0, 0.0))
    assert state.orientation_error == pytest.approx(math.pi)  # target still HOME_Q: 180 degrees about z


def test_bad_commands_are_rejected_and_the_last_target_streams_on(server, robot):
    good = robot.command([0.41, 0.0, 0.3], HOME_Q, 0.0, 0.02)
    for bad in ([math.nan, 0, 0], [1, 2]):
        state = robot.command(bad, HOME_Q, 0.0, 0.02)
        assert not state.ok and "rejected command" in state.error
    assert not robot.command(HOME, [0, 0, 0, 0], 0.0, 0.02).ok
    assert not robot.command(HOME, HOME_Q, 0.0, -1.0).ok and "dt" in robot.state().error
    assert good.ok
    flush(robot, server)
    assert len(server.published("/commanded_pose")) == 4  # 4 calls of 0.02 s at 50 Hz; a bad dt sends nothing
    assert {p.msg["pose"]["position"]["x"] for p in server.published("/commanded_pose")} == {0.41}


def test_stale_pose_makes_the_robot_unhealthy_until_a_fresh_one(server, robot, clock):
    health = RobotHealthInput(robot)
    assert health.poll(0.0).connected
    for _ in range(6):
        state = robot.command([0.42, 0.0, 0.3], HOME_Q, 1.0, 0.1)  # 0.6 s without a pose
    assert not state.ok and "0.60 s old" in state.error and POSE_TOPIC in state.error
    assert not robot.healthy and health.poll(0.0) == Intent(connected=False) and health.outages == 1
    held = robot.command([0.9, 0.9, 0.9], HOME_Q, 0.0, 0.0)
    kept = np.linalg.norm(np.subtract([0.42, 0.0, 0.3], HOME))
    assert held.position_error == pytest.approx(kept)  # the target stayed the last one accepted
    publish_pose(server)
    wait_until(lambda: robot.healthy, what="a fresh pose")
    assert robot.state().ok and health.poll(0.0).connected


def test_unusable_pose_messages_are_counted_and_named_when_stale(server, robot, clock):
    wait_until(lambda: server.subscribed(POSE_TOPIC))
    bad = pose_stamped(HOME)
    bad["pose"]["orientation"] = {"x": 0, "y": 0, "z": 0, "w": 0}
    server.publish(POSE_TOPIC, bad)
    wait_until(lambda: robot.bad_messages == 1, what="the bad message")
    clock.sleep(1.0)
    assert "zero quaternion" in robot.state().error


def test_dropped_connection_pauses_and_reconnects_without_replaying_commands(server, robot, clock):
    health = RobotHealthInput(robot)
    server.drop_connections(refuse=True)
    wait_until(lambda: not robot.connected, what="the drop")
    state = robot.command([0.43, 0.0, 0.3], HOME_Q, 1.0, 0.02)
    assert not state.ok and "connection" in state.error and "lost" in state.error
    assert health.poll(0.0) == Intent(connected=False)
    before = len(server.published("/commanded_pose"))
    for _ in range(10):
        robot.command([0.43, 0.0, 0.3], HOME_Q, 1.0, 0.02)
    assert robot.client.dropped >= 10 and robot.client.disconnections == 1
    wait_until(lambda: server.connections_refused >= 3, what="several refused reconnection attempts")
    server.accept()
    wait_until(lambda: robot.connected, what="the reconnection")
    wait_until(lambda: server.subscribed(POSE_TOPIC), what="the new subscription")
    assert len(server.published("/commanded_pose")) == before  # nothing queued was replayed
    clock.sleep(1.0)
    assert not robot.healthy and "old" in robot.state().error  # connected, but no fresh pose yet
    publish_pose(server)
    wait_until(lambda: robot.healthy, what="health")
    assert health.poll(0.0).connected and health.outages == 1
    robot.command(HOME, HOME_Q, 0.0, 0.02)
    flush(robot, server)
    assert len(server.published("/commanded_pose")) == before + 1  # only the new command
    ops = [(op["op"], op.get("topic")) for op in server.ops]
    assert ops.count(("subscribe", POSE_TOPIC)) == 2  # once per connection, however many attempts failed
    assert ops.count(("advertise", "/commanded_pose")) == 2


class Presses:
    """An input source that presses ``start`` on the next poll after :meth:`start`."""

    def __init__(self):
        self.pending = False

    def start(self):
        self.pending = True

    def poll(self, now):
        pressed, self.pending = self.pending, False
        return Intent(start=pressed)


def test_unhealthy_robot_pauses_the_controller_until_start(server, robot, clock, arch_canal):
    controller = SharedController(arch_canal, mapping_from_name("dynamic"), ViewFrame.front())
    user = Presses()
    at_start = tuple(arch_canal.centers[0])  # the arm is where the approach brought it
    publish_pose(server, position=at_start, orientation=(0.0, 0.0, 0.0, 1.0))
    wait_until(lambda: np.allclose(robot.state().position, at_start), what="the pose at the canal's start")
    runner = Runner(controller, robot, MergedInput([user, RobotHealthInput(robot)]), config=RunConfig(realtime=False))
    user.start()
    for k in range(10):
        if k % 3 == 0:
            publish_pose(server, position=at_start, orientation=(0.0, 0.0, 0.0, 1.0))
        runner.tick(clock.now)
    assert controller.state is ControllerState.RUNNING
    # Let every pose in flight arrive first: a late one would be stamped inside the silence.
    last = np.asarray(at_start) + 0.001
    publish_pose(server, position=last, orientation=(0.0, 0.0, 0.0, 1.0))
    wait_until(lambda: np.allclose(robot.state().position, last), what="the last pose before the silence")
    for _ in range(60):  # 0.6 s of silence on the pose topic
        runner.tick(clock.now)
    assert controller.state is ControllerState.PAUSED and not runner.robot_state.ok
    assert controller.log.of_kind("pause")[0]["reason"] == "disconnected", "the stale pose paused it"
    publish_pose(server, position=last, orientation=(0.0, 0.0, 0.0, 1.0))
    wait_until(lambda: robot.healthy)
    runner.tick(clock.now)
    assert controller.state is ControllerState.PAUSED  # back, but waiting for the user
    user.start()
    runner.tick(clock.now)
    assert controller.state is ControllerState.RUNNING


def test_no_pose_or_no_server_gives_a_clear_error(server):
    config = RosbridgeConfig(url=server.url, connect_timeout=2.0)  # long enough to connect on a busy machine
    with pytest.raises(RobotConnectionError, match="no geometry_msgs/PoseStamped arrived on /lio_1c/pose"):
        RosbridgeRobot(config)
    wait_until(lambda: server.client_count == 0, what="the client to close")
    with pytest.raises(RobotConnectionError, match="no rosbridge server answered"):
        RosbridgeClient("ws://127.0.0.1:9", connect_timeout=0.3).connect()


def test_camera_images_are_decoded_for_the_viewer(server, clock):
    from PIL import Image

    robot = connect_robot(server, clock, camera_topic="/camera/compressed")
    try:
        assert robot.render() is None
        buffer = io.BytesIO()
        Image.new("RGB", (64, 48), (200, 30, 10)).save(buffer, "JPEG")
        wait_until(lambda: server.subscribed("/camera/compressed"))
        server.publish("/camera/compressed", {"format": "jpeg", "data": base64.b64encode(buffer.getvalue()).decode()})
        wait_until(lambda: robot.camera_jpeg is not None, what="the image")
        image = robot.render("front", 32, 24)
        assert image.shape == (24, 32, 3) and image.dtype == np.uint8
        np.testing.assert_allclose(image.reshape(-1, 3).mean(axis=0), (200, 30, 10), atol=8)
        server.publish("/camera/compressed", {"format": "jpeg", "data": base64.b64encode(b"junk").decode()})
        wait_until(lambda: robot.camera_jpeg == b"junk")
        assert robot.render() is None and robot.bad_messages == 1
    finally:
        robot.close()


def test_make_robot(server, tmp_path):
    with pytest.raises(ConfigError, match="unknown robot"):
        make_robot("lio")
    with pytest.raises(ConfigError, match="--robot rosbridge"):
        make_robot("sim", url="ws://a:9090")
    path = tmp_path / "robot.toml"
    path.write_text('[rosbridge]\npose_topic = "/arm/pose"\nconnect_timeout = 3.0\n')
    made: list = []
    thread = threading.Thread(target=lambda: made.append(make_robot("rosbridge", url=server.url, config_path=path)))
    thread.start()
    publish_pose(server, topic="/arm/pose")
    thread.join(60.0)  # a guard only: the robot returns as soon as the pose arrives
    try:
        assert isinstance(made[0], GuardedRobot) and isinstance(made[0].robot, RosbridgeRobot)
        assert made[0].config.url == server.url
    finally:
        made[0].close()


# --- Joy -----------------------------------------------------------------------------------------


def joy(axes=(0.0,) * 8, pressed=()):
    buttons = [0] * 11
    for index in pressed:
        buttons[index] = 1
    return {"header": header("", 1.0, 1), "axes": list(axes), "buttons": buttons}


def test_joy_buttons_fire_on_press_and_hold_while_down():
    profile = load_profile("xbox")
    source = JoyInput(profile)
    start = JoyLayout().buttons[profile.buttons_for("start")[0]]
    rotate = JoyLayout().buttons[profile.buttons_for("rotate_cw")[0]]
    source.handle_message(joy(pressed=[start]))
    source.handle_message(joy(pressed=[start]))  # still down: no second press
    assert source.poll(0.0).start
    assert not source.poll(0.0).start
    source.handle_message(joy())
    source.handle_message(joy(pressed=[start, rotate]))
    intent = source.poll(0.0)
    assert intent.start and intent.rotate_cw
    assert source.poll(0.0).rotate_cw  # held without new messages
    source.handle_message(joy())
    assert not source.poll(0.0).rotate_cw


def test_joy_stick_follows_the_layout_signs_and_the_profile():
    profile = load_profile("xbox")
    source = JoyInput(profile)
    source.handle_message(joy(axes=(-1.0, 1.0, 0, 0, 0, 0, 0, 0)))  # ROS joy: right is negative, up positive
    jx, jy = source.poll(0.0).stick
    assert jx > 0.0 and jy > 0.0 and jx == pytest.approx(jy)
    source.handle_message(joy(axes=(0.05, 0.0, 0, 0, 0, 0, 0, 0)))  # inside the deadzone
    assert source.poll(0.0).stick == (0.0, 0.0)
    source.handle_message({"axes": [math.nan], "buttons": []})
    assert source.bad_messages == 1 and source.poll(0.0).stick == (0.0, 0.0)
    source.handle_message({"axes": [10**400, 0.0], "buttons": []})  # JSON can carry any integer
    source.handle_message({"axes": [0.0], "buttons": [math.inf]})
    assert source.bad_messages == 3 and source.poll(0.0).stick == (0.0, 0.0)
    source.handle_message(joy(axes=(-1e300, 1e300, 0, 0, 0, 0, 0, 0)))  # far beyond full deflection
    jx, jy = source.poll(0.0).stick  # clipped at the edge into a valid Intent
    assert jx == pytest.approx(jy) and math.hypot(jx, jy) == pytest.approx(1.0)
    short = JoyInput(profile)
    short.handle_message({"axes": [], "buttons": []})
    assert short.poll(0.0).stick == (0.0, 0.0)


def test_joy_lists_bindings_it_cannot_place_and_ages_repeated_sticks():
    profile = load_profile("xbox")
    triggers = {b.button for b in profile.buttons if "trigger" in b.button or b.button.startswith("dp")}
    assert set(JoyInput(profile).unmapped) == triggers
    clock = FakeClock()
    source = JoyInput(profile, JoyLayout(repeats=True), clock=clock)
    source.handle_message(joy(axes=(-1.0, 0, 0, 0, 0, 0, 0, 0)))
    clock.sleep(0.4)
    assert source.poll(0.0).stick_age == pytest.approx(0.4)


def test_joy_through_rosbridge_and_its_disconnection(server, robot):
    source = JoyInput.subscribed(robot.client, load_profile("xbox"), robot.config.joy, robot.config.joy_topic)
    wait_until(lambda: server.subscribed("/joy"), what="the /joy subscription")
    server.publish("/joy", joy(axes=(0.0, 1.0, 0, 0, 0, 0, 0, 0), pressed=[7]))
    wait_until(lambda: source.poll(0.0).start, what="start from /joy")
    assert source.poll(0.0).stick[1] > 0.9
    server.drop_connections(refuse=True)
    wait_until(lambda: not robot.connected)
    intent = source.poll(0.0)
    assert not intent.connected and intent.stick == (0.0, 0.0)
    server.accept()


def test_canalsa_run_drives_a_rosbridge_robot_like_the_simulator(server, tmp_path, arch_canal):
    """The same ``canalsa run`` as with the simulator, headless with a script, over rosbridge."""
    import json

    from canalsa.cli import main
    from conftest import only_run_folder
    from rosbridge_server import PoseFeeder

    canal_path = arch_canal.save(tmp_path / "arch.npz")
    script = tmp_path / "script.jsonl"
    steps = ({"t": 0.0, "press": ["start"]}, {"t": 0.5, "stick": [0.5, 0.0]}, {"t": 1.0, "stick": [0.0, 0.0]}, {"t": 1.5})
    script.write_text("".join(json.dumps(step) + "\n" for step in steps))
    first = tuple(arch_canal.centers[0])
    # A busy machine may delay the feeder's poses: this test is not about stale poses (above).
    config = tmp_path / "robot.toml"
    config.write_text("[rosbridge]\nstale_after = 60.0\nconnect_timeout = 30.0\n")

    def follow(k):  # the arm follows its commands, like a real one
        sent = server.published("/commanded_pose")
        return tuple(sent[-1].msg["pose"]["position"][a] for a in "xyz") if sent else first

    with PoseFeeder(server, POSE_TOPIC, position=follow):
        status = main(["run", str(canal_path), "--robot", "rosbridge", "--url", server.url, "--config", str(config),
                       "--headless", "--input", f"script:{script}", "--output", str(tmp_path / "out")])  # fmt: skip
    assert status == 0
    poses = server.published("/commanded_pose")
    assert len(poses) > 20
    assert all(p.msg["header"]["frame_id"] == RosbridgeConfig().frame_id for p in poses)
    log = only_run_folder(tmp_path / "out") / "session.jsonl"
    events = [json.loads(line)["event"] for line in log.read_text().splitlines()]
    assert "start" in events and any(e.startswith("correction") for e in events)
    assert "tracking_lost" not in events and "safety" not in events


def test_a_frozen_measured_pose_over_rosbridge_pauses_the_run_and_holds_the_arm(server, robot, clock, arch_canal):
    """The driver keeps publishing, but the pose no longer moves (the arm is blocked)."""
    controller = SharedController(arch_canal, mapping_from_name("dynamic"), ViewFrame.front())
    frozen = tuple(arch_canal.centers[0])
    publish_pose(server, position=frozen, orientation=(0.0, 0.0, 0.0, 1.0))
    wait_until(lambda: np.allclose(robot.state().position, frozen), what="the frozen pose")
    user = Presses()
    runner = Runner(controller, robot, MergedInput([user, RobotHealthInput(robot)]), config=RunConfig(realtime=False))
    user.start()
    for _ in range(300):
        publish_pose(server, position=frozen, orientation=(0.0, 0.0, 0.0, 1.0))  # fresh, never stale
        runner.tick(clock.now)
        if controller.state is ControllerState.PAUSED:
            break
    assert controller.state is ControllerState.PAUSED
    assert controller.log.of_kind("pause")[-1]["reason"] == "tracking_lost" and controller.log.of_kind("tracking_lost")
    assert robot.healthy, "the robot itself is fine: only the watchdog saw it"
    for _ in range(10):
        runner.tick(clock.now)
    flush(robot, server)
    held = server.published("/commanded_pose")[-1].msg["pose"]["position"]
    assert np.allclose([held[a] for a in "xyz"], frozen), "the arm is held where it is"
    assert not summarize_session(controller.log).completed
