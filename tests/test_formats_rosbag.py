"""Reading demonstrations from ROS 1 and ROS 2 bags written here with the rosbags writers."""

from __future__ import annotations

import re
import sys

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from canalsa.errors import DemonstrationError, FormatError, MissingDependencyError
from canalsa.formats import detect_format, load_demonstrations

pytest.importorskip("rosbags", reason="rosbags is the optional extra canalsa[bags]")
from rosbags.rosbag1 import Writer as Writer1  # noqa: E402
from rosbags.rosbag2 import StoragePlugin, Writer as Writer2  # noqa: E402
from rosbags.typesys import Stores, get_typestore  # noqa: E402

POSE = "geometry_msgs/msg/PoseStamped"
POSE_COVARIANCE = "geometry_msgs/msg/PoseWithCovarianceStamped"
TRANSFORM = "geometry_msgs/msg/TransformStamped"
STRING = "std_msgs/msg/String"

N = 12
POSITIONS = np.column_stack([np.linspace(0.3, 0.5, N), np.linspace(-0.1, 0.1, N), np.full(N, 0.25)])
ROLL = np.linspace(0.0, 0.5, N)
QUATERNIONS = Rotation.from_euler("xyz", np.column_stack([ROLL, np.full(N, 0.2), np.zeros(N)])).as_quat()
# Header stamps out of order (the reader sorts them), 0.1 s apart once sorted, crossing a second.
ORDER = np.array([3, 0, 1, 2, 5, 4, 6, 8, 7, 9, 11, 10])
STAMPS_NS = 1_700_000_000 * 10**9 + 900_000_000 + 100_000_000 * ORDER


def message(store, msgtype: str, index: int, stamp_ns: int):
    """A pose-like message carrying sample ``index`` of POSITIONS / QUATERNIONS."""
    types = store.types
    header_fields = {"stamp": types["builtin_interfaces/msg/Time"](sec=stamp_ns // 10**9, nanosec=stamp_ns % 10**9)}
    header_fields["frame_id"] = "base"
    if "seq" in types["std_msgs/msg/Header"].__dataclass_fields__:
        header_fields["seq"] = index
    header = types["std_msgs/msg/Header"](**header_fields)
    x, y, z = POSITIONS[index]
    qx, qy, qz, qw = QUATERNIONS[index]
    quaternion = types["geometry_msgs/msg/Quaternion"](x=qx, y=qy, z=qz, w=qw)
    if msgtype == TRANSFORM:
        transform = types["geometry_msgs/msg/Transform"](
            translation=types["geometry_msgs/msg/Vector3"](x=x, y=y, z=z), rotation=quaternion
        )
        return types[TRANSFORM](header=header, child_frame_id="tool", transform=transform)
    point = types["geometry_msgs/msg/Point"](x=x, y=y, z=z)
    pose = types["geometry_msgs/msg/Pose"](position=point, orientation=quaternion)
    if msgtype == POSE_COVARIANCE:
        covariant = types["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=np.zeros(36))
        return types[POSE_COVARIANCE](header=header, pose=covariant)
    return types[POSE](header=header, pose=pose)


def write_bag(path, ros: int, topics: dict[str, str], stamps_ns=STAMPS_NS, storage=StoragePlugin.SQLITE3):
    """Write a bag with one message per sample on each of ``topics`` (name -> message type)."""
    store = get_typestore(Stores.ROS1_NOETIC if ros == 1 else Stores.ROS2_HUMBLE)
    serialize = store.serialize_ros1 if ros == 1 else store.serialize_cdr
    writer = Writer1(path) if ros == 1 else Writer2(path, version=9, storage_plugin=storage)
    with writer:
        connections = {name: writer.add_connection(name, msgtype, typestore=store) for name, msgtype in topics.items()}
        for index, stamp in enumerate(stamps_ns):
            for name, msgtype in topics.items():
                if msgtype == STRING:
                    data = store.types[STRING](data=f"sample {index}")
                else:
                    data = message(store, msgtype, index, int(stamp))
                writer.write(connections[name], 10**9 * (index + 1), serialize(data, msgtype))
    return path


def assert_sorted_samples(demo):
    np.testing.assert_array_equal(demo.positions, POSITIONS[np.argsort(ORDER)])
    np.testing.assert_allclose(demo.orientations, QUATERNIONS[np.argsort(ORDER)], atol=1e-15)
    np.testing.assert_allclose(demo.times, 0.1 * np.arange(N), atol=1e-12)
    assert demo.orientation_given


def test_ros1_bag_pose_stamped(tmp_path):
    path = write_bag(tmp_path / "demo.bag", 1, {"/ee_pose": POSE})
    assert detect_format(path) == "rosbag"
    [demo] = load_demonstrations(path)
    assert demo.source == str(path)
    assert_sorted_samples(demo)


@pytest.mark.parametrize("storage", [StoragePlugin.SQLITE3, StoragePlugin.MCAP])
def test_ros2_bag_directory_and_storage_file(tmp_path, storage):
    directory = write_bag(tmp_path / "demo", 2, {"/ee_pose": POSE}, storage=storage)
    [storage_file] = [p for p in directory.iterdir() if p.suffix in (".db3", ".mcap")]
    for path in (directory, storage_file):
        assert detect_format(path) == "rosbag"
        [demo] = load_demonstrations(path, topic="/ee_pose")
        assert demo.source == str(path)
        assert_sorted_samples(demo)


def test_quaternion_order_is_kept_from_ros(tmp_path):
    path = write_bag(tmp_path / "demo.bag", 1, {"/ee_pose": POSE})
    [demo] = load_demonstrations(path)
    # The latest-stamped sample was written as roll(k), pitch 0.2 about fixed x, y: compare rotations.
    k = int(np.argsort(ORDER)[-1])
    expected = Rotation.from_euler("xyz", [ROLL[k], 0.2, 0.0])
    assert Rotation.from_quat(demo.orientations[-1]).approx_equal(expected, atol=1e-12)


@pytest.mark.parametrize("msgtype", [POSE_COVARIANCE, TRANSFORM])
@pytest.mark.parametrize("ros", [1, 2])
def test_other_pose_message_types(tmp_path, ros, msgtype):
    path = write_bag(tmp_path / ("demo.bag" if ros == 1 else "demo"), ros, {"/pose": msgtype})
    [demo] = load_demonstrations(path)
    assert_sorted_samples(demo)


def test_single_pose_topic_is_chosen_among_other_topics(tmp_path):
    path = write_bag(tmp_path / "demo", 2, {"/ee_pose": POSE, "/status": STRING})
    [demo] = load_demonstrations(path)
    assert_sorted_samples(demo)


def test_topic_must_be_named_when_several_pose_topics(tmp_path):
    path = write_bag(tmp_path / "demo.bag", 1, {"/ee_pose": POSE, "/target": POSE, "/status": STRING})
    listing = "several pose topics (pose topics in the bag: ['/ee_pose', '/target']"
    with pytest.raises(FormatError, match=re.escape(listing)):
        load_demonstrations(path)
    [demo] = load_demonstrations(path, topic="/target")
    assert_sorted_samples(demo)


def test_no_pose_topic(tmp_path):
    path = write_bag(tmp_path / "demo", 2, {"/status": STRING})
    listing = "no pose topics (pose topics in the bag: none; all topics: ['/status']"
    with pytest.raises(FormatError, match=re.escape(listing)):
        load_demonstrations(path)


def test_wrong_topic_lists_topics(tmp_path):
    path = write_bag(tmp_path / "demo.bag", 1, {"/ee_pose": POSE, "/status": STRING})
    with pytest.raises(FormatError, match=re.escape("no topic '/pose' (pose topics in the bag: ['/ee_pose']")) as error:
        load_demonstrations(path, topic="/pose")
    assert str(path) in str(error.value)
    with pytest.raises(FormatError, match=re.escape(f"topic '/status' carries {STRING}, not a pose")):
        load_demonstrations(path, topic="/status")


def test_equal_header_stamps(tmp_path):
    path = write_bag(tmp_path / "demo.bag", 1, {"/ee_pose": POSE}, stamps_ns=np.zeros(N, dtype=np.int64))
    with pytest.raises(FormatError, match="all 12 messages on /ee_pose have the same header stamp"):
        load_demonstrations(path)


def test_too_few_poses_is_a_demonstration_error_naming_the_bag(tmp_path):
    path = write_bag(tmp_path / "demo.bag", 1, {"/ee_pose": POSE}, stamps_ns=STAMPS_NS[:4])
    with pytest.raises(DemonstrationError, match=re.escape(f"{path}: only 4 samples")):
        load_demonstrations(path)


@pytest.mark.parametrize("fraction", [0.0, 0.3, 0.9])
def test_truncated_ros1_bag(tmp_path, fraction):
    path = write_bag(tmp_path / "demo.bag", 1, {"/ee_pose": POSE})
    data = path.read_bytes()
    path.write_bytes(data[: int(len(data) * fraction)])
    with pytest.raises(FormatError, match=re.escape(f"{path}: cannot read the ROS bag")):
        load_demonstrations(path)


def test_damaged_ros2_database(tmp_path):
    directory = write_bag(tmp_path / "demo", 2, {"/ee_pose": POSE})
    database = next(directory.glob("*.db3"))
    database.write_bytes(database.read_bytes()[:2000])
    with pytest.raises(FormatError, match="cannot read the ROS bag"):
        load_demonstrations(directory)


def test_damaged_ros2_metadata(tmp_path):
    directory = write_bag(tmp_path / "demo", 2, {"/ee_pose": POSE})
    (directory / "metadata.yaml").write_text("rosbag2_bagfile_information: [unclosed")
    with pytest.raises(FormatError, match="cannot read the ROS bag"):
        load_demonstrations(directory)


def test_storage_file_without_metadata(tmp_path):
    directory = write_bag(tmp_path / "demo", 2, {"/ee_pose": POSE})
    (directory / "metadata.yaml").unlink()
    database = next(directory.glob("*.db3"))
    with pytest.raises(FormatError, match="ROS 2 storage file without metadata.yaml"):
        load_demonstrations(database)


def test_rosbag_override_on_a_non_bag(tmp_path):
    path = tmp_path / "demo.csv"
    path.write_text("x,y,z\n")
    with pytest.raises(FormatError, match="suffix '.csv' is not a ROS bag's"):
        load_demonstrations(path, format="rosbag")


def test_missing_rosbags_package_says_how_to_install(tmp_path, monkeypatch):
    path = write_bag(tmp_path / "demo.bag", 1, {"/ee_pose": POSE})
    monkeypatch.setitem(sys.modules, "rosbags.highlevel", None)  # makes the import fail
    with pytest.raises(MissingDependencyError, match=re.escape("pip install 'canalsa[bags]'")):
        load_demonstrations(path)
