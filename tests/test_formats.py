"""Reading and writing demonstration files: canalsa's .npz and .csv, GeoSACS .npz, detection."""

from __future__ import annotations

import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.spatial.transform import Rotation

from canalsa.core.demos import Demonstration
from canalsa.errors import DemonstrationError, FormatError, OutputError
from canalsa.formats import FORMATS, detect_format, load_demonstrations, save_demonstration


def helix_demo(n: int = 30, *, orientations: bool = True, gripper: bool = True, times: bool = True) -> Demonstration:
    """A helix in metres, rotating about z, closing the gripper, sampled at 50 Hz."""
    s = np.linspace(0.0, 1.0, n)
    positions = np.column_stack([0.3 + 0.1 * np.cos(3 * s), 0.1 * np.sin(3 * s), 0.2 + 0.2 * s])
    return Demonstration(
        positions,
        Rotation.from_euler("zx", np.column_stack([2.0 * s, 0.3 * s])).as_quat() if orientations else None,
        s if gripper else None,
        0.02 * np.arange(n) + 1.5 if times else None,
        source="helix",
    )


def assert_same_demo(loaded: Demonstration, saved: Demonstration) -> None:
    np.testing.assert_array_equal(loaded.positions, saved.positions)
    # Loading normalises quaternions again, which may move the last bit.
    np.testing.assert_array_max_ulp(loaded.orientations, saved.orientations, maxulp=2)
    assert loaded.orientation_given == saved.orientation_given
    for name in ("gripper", "times"):
        expected, actual = getattr(saved, name), getattr(loaded, name)
        assert (actual is None) == (expected is None)
        if expected is not None:
            np.testing.assert_array_equal(actual, expected)


def write_csv(tmp_path, text: str, name: str = "demo.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


def csv_rows(n: int = 10) -> list[str]:
    return [f"{0.01 * i},{0.1 * i},0.5,{0.2 - 0.01 * i}" for i in range(n)]


# --- canalsa's own files -------------------------------------------------------------------------


@pytest.mark.parametrize("suffix", [".npz", ".csv"])
@pytest.mark.parametrize(
    "parts",
    [
        dict(orientations=True, gripper=True, times=True),
        dict(orientations=False, gripper=False, times=False),
        dict(orientations=True, gripper=False, times=True),
        dict(orientations=False, gripper=True, times=False),
    ],
)
def test_own_formats_round_trip(tmp_path, suffix, parts):
    demo = helix_demo(**parts)
    path = tmp_path / f"demo{suffix}"
    save_demonstration(demo, path)
    [loaded] = load_demonstrations(path)
    assert loaded.source == str(path)
    assert_same_demo(loaded, demo)


def test_npz_file_holds_marker_version_and_exact_arrays(tmp_path):
    demo = helix_demo()
    path = tmp_path / "demo.npz"
    save_demonstration(demo, path)
    with np.load(path) as archive:
        assert str(archive["canalsa_format"]) == "canalsa-demonstration"
        assert int(archive["schema_version"]) == 1
        for name in ("positions", "orientations", "gripper", "times"):
            np.testing.assert_array_equal(archive[name], getattr(demo, name))
    assert detect_format(path) == "npz"


def test_position_only_npz_has_no_orientations_key(tmp_path):
    path = tmp_path / "demo.npz"
    save_demonstration(helix_demo(orientations=False), path)
    with np.load(path) as archive:
        assert "orientations" not in archive.files
    [loaded] = load_demonstrations(path)
    assert not loaded.orientation_given
    np.testing.assert_array_equal(loaded.orientations, np.tile([0.0, 0.0, 0.0, 1.0], (loaded.n_samples, 1)))


def test_csv_file_has_header_in_canonical_order(tmp_path):
    path = tmp_path / "demo.csv"
    save_demonstration(helix_demo(), path)
    lines = path.read_text().splitlines()
    assert lines[0].startswith("#")
    assert lines[1] == "t,x,y,z,qx,qy,qz,qw,gripper"
    assert len(lines) == 2 + 30


def test_csv_without_time_and_gripper_columns(tmp_path):
    path = write_csv(tmp_path, "x,y,z\n" + "\n".join(row.split(",", 1)[1] for row in csv_rows()))
    [demo] = load_demonstrations(path)
    assert demo.times is None and demo.gripper is None and not demo.orientation_given
    np.testing.assert_allclose(demo.positions[3], [0.3, 0.5, 0.17])


def test_csv_columns_in_any_order_with_comments_and_blank_lines(tmp_path):
    text = "# recorded by hand\n\n gripper , qw,z,qx,y,t,qy,x,qz\n"
    text += "".join(f"{i / 10},1,{i / 20},0,0.5,{i},0,{i / 10},0\n# pause\n\n" for i in range(10))
    [demo] = load_demonstrations(write_csv(tmp_path, text))
    np.testing.assert_array_equal(demo.times, np.arange(10.0))
    np.testing.assert_allclose(demo.positions[4], [0.4, 0.5, 0.2])
    np.testing.assert_allclose(demo.gripper[4], 0.4)
    assert demo.orientation_given
    np.testing.assert_array_equal(demo.orientations, np.tile([0.0, 0.0, 0.0, 1.0], (10, 1)))


def test_csv_row_with_wrong_count_names_its_line(tmp_path):
    rows = csv_rows()
    rows[3] = "0.03,0.3,0.5"
    path = write_csv(tmp_path, "# comment\nt,x,y,z\n" + "\n".join(rows))
    with pytest.raises(FormatError, match=r"line 6: 3 values, but the header has 4 columns") as error:
        load_demonstrations(path)
    assert str(path) in str(error.value)


def test_csv_non_numeric_cell_names_line_and_column(tmp_path):
    rows = csv_rows()
    rows[5] = "0.05,0.5,abc,0.15"
    path = write_csv(tmp_path, "t,x,y,z\n" + "\n".join(rows))
    with pytest.raises(FormatError, match=r"line 7: value 'abc' in column 'y' is not a number"):
        load_demonstrations(path)


@pytest.mark.parametrize(
    ("header", "message"),
    [
        ("t,x,y,z,speed", r"unknown columns \['speed'\]"),
        ("t,x,y,z,x", r"columns \['x'\] appear more than once"),
        ("t,x,y,w", r"unknown columns \['w'\]"),
        ("t,x,y,q", r"unknown columns"),
        ("t,x,z,qx", r"position columns \['y'\] are missing"),
        ("t,x,y,z,qx,qy,qz", r"only quaternion columns \['qx', 'qy', 'qz'\]"),
    ],
)
def test_csv_bad_header(tmp_path, header, message):
    path = write_csv(tmp_path, f"{header}\n1,2,3,4\n")
    with pytest.raises(FormatError, match=message) as error:
        load_demonstrations(path)
    assert f"{path}, line 1" in str(error.value)


def test_csv_without_header(tmp_path):
    with pytest.raises(FormatError, match="has no header row"):
        load_demonstrations(write_csv(tmp_path, "# only a comment\n\n"))


def test_csv_that_is_not_text(tmp_path):
    path = tmp_path / "demo.csv"
    path.write_bytes(b"x,y,z\n\xff\xfe\x00\x01")
    with pytest.raises(FormatError, match="is not UTF-8 text"):
        load_demonstrations(path)


def test_csv_content_problems_come_from_demonstration_with_source(tmp_path):
    rows = csv_rows()
    rows[4] = "0.04,nan,0.5,0.16"
    path = write_csv(tmp_path, "t,x,y,z\n" + "\n".join(rows))
    with pytest.raises(DemonstrationError, match=re.escape(f"{path}, sample 4: position is NaN")):
        load_demonstrations(path)
    empty = write_csv(tmp_path, "t,x,y,z\n", "empty.csv")
    with pytest.raises(DemonstrationError, match=re.escape(f"{empty}: only 0 samples")):
        load_demonstrations(empty)


def test_native_npz_without_marker_is_refused(tmp_path):
    path = tmp_path / "demo.npz"
    np.savez(path, positions=helix_demo().positions)
    with pytest.raises(FormatError, match="neither a GeoSACS file"):
        load_demonstrations(path)
    with pytest.raises(FormatError, match=r"missing keys \['canalsa_format', 'schema_version'\]"):
        load_demonstrations(path, format="npz")


@pytest.mark.parametrize(
    ("marker", "version", "message"),
    [
        ("canalsa-canal", 1, "canalsa_format is"),
        ("canalsa-demonstration", 2, "schema version 2 is not supported"),
        ("canalsa-demonstration", 1.5, "schema_version is .* expected an integer"),
    ],
)
def test_native_npz_with_wrong_header(tmp_path, marker, version, message):
    path = tmp_path / "demo.npz"
    np.savez(path, canalsa_format=marker, schema_version=version, positions=helix_demo().positions)
    with pytest.raises(FormatError, match=message):
        load_demonstrations(path)


@pytest.mark.parametrize(
    ("arrays", "message"),
    [
        (dict(positions=np.zeros((30, 2))), r"positions has shape \(30, 2\), expected \(T, 3\)"),
        (dict(positions=np.array(["a", "b"])), "positions holds <U1 values, not numbers"),
        (dict(orientations=np.zeros((29, 4))), r"orientations has shape \(29, 4\), expected \(30, 4\)"),
        (dict(gripper=np.zeros((30, 1))), r"gripper has shape \(30, 1\), expected \(30,\)"),
        (dict(times=np.arange(31.0)), r"times has shape \(31,\), expected \(30,\)"),
    ],
)
def test_native_npz_with_wrong_shapes(tmp_path, arrays, message):
    demo = helix_demo()
    content = dict(canalsa_format="canalsa-demonstration", schema_version=1, positions=demo.positions)
    path = tmp_path / "demo.npz"
    np.savez(path, **{**content, **arrays})
    with pytest.raises(FormatError, match=message):
        load_demonstrations(path)


# --- GeoSACS ------------------------------------------------------------------------------------


def test_geosacs_quaternions_are_converted_from_w_first(tmp_path):
    n = 20
    half = np.pi / 4  # half of a quarter turn about z
    orientation_wxyz = np.tile([np.cos(half), 0.0, 0.0, np.sin(half)], (n, 1))
    path = tmp_path / "geosacs.npz"
    extras = dict(gripper_events=np.array([{"t": 1.0}], dtype=object), note=np.array("ignored"))
    np.savez(path, position=helix_demo(n).positions, orientation=orientation_wxyz, **extras)
    assert detect_format(path) == "geosacs-npz"
    [demo] = load_demonstrations(path)
    assert demo.source == str(path) and demo.orientation_given
    np.testing.assert_allclose(demo.orientations[0], [0.0, 0.0, np.sin(half), np.cos(half)])
    np.testing.assert_allclose(Rotation.from_quat(demo.orientations[0]).apply([1.0, 0.0, 0.0]), [0, 1, 0], atol=1e-12)


def test_geosacs_with_wrong_shape(tmp_path):
    path = tmp_path / "geosacs.npz"
    np.savez(path, position=helix_demo(20).positions, orientation=np.ones((20, 3)))
    with pytest.raises(FormatError, match=r"orientation has shape \(20, 3\), expected \(20, 4\)"):
        load_demonstrations(path)


def test_geosacs_override_on_file_without_its_keys(tmp_path):
    path = tmp_path / "demo.npz"
    save_demonstration(helix_demo(), path)
    with pytest.raises(FormatError, match=r"missing keys \['position', 'orientation'\]"):
        load_demonstrations(path, format="geosacs-npz")


# --- detection, override, damaged files ---------------------------------------------------------


def test_content_decides_over_a_foreign_suffix(tmp_path):
    demo = helix_demo()
    path = tmp_path / "demo.npz"
    save_demonstration(demo, path)
    renamed = path.rename(tmp_path / "demo.dat")
    assert detect_format(renamed) == "npz"
    assert_same_demo(load_demonstrations(renamed)[0], demo)


def test_format_override_reads_csv_under_another_suffix(tmp_path):
    path = write_csv(tmp_path, "t,x,y,z\n" + "\n".join(csv_rows()), "demo.txt")
    with pytest.raises(FormatError, match=r"cannot tell the format .*--format \(format= in Python\): one of geosacs-npz, npz, csv"):
        load_demonstrations(path)
    [demo] = load_demonstrations(path, format="csv")
    assert demo.n_samples == 10


def test_format_override_to_a_wrong_format(tmp_path):
    path = write_csv(tmp_path, "t,x,y,z\n" + "\n".join(csv_rows()))
    with pytest.raises(FormatError, match="cannot read as a MATLAB file"):
        load_demonstrations(path, format="tlgc-mat")
    with pytest.raises(FormatError, match="cannot read as .npz"):
        load_demonstrations(path, format="npz")


def test_unknown_format_name_lists_the_known_ones():
    with pytest.raises(FormatError, match="unknown format 'json'. Use one of " + ", ".join(FORMATS)):
        load_demonstrations([], format="json")


def test_missing_file(tmp_path):
    with pytest.raises(FormatError, match=re.escape(f"{tmp_path / 'nope.csv'}: file not found")):
        load_demonstrations(tmp_path / "nope.csv")


def test_directory_that_is_not_a_bag(tmp_path):
    with pytest.raises(FormatError, match="directory without metadata.yaml"):
        load_demonstrations(tmp_path)


def test_npy_array_saved_as_npz(tmp_path):
    path = tmp_path / "demo.npz"
    with open(path, "wb") as file:
        np.save(file, np.zeros((10, 3)))
    with pytest.raises(FormatError, match="single .npy array"):
        load_demonstrations(path)


@pytest.mark.parametrize("fraction", [0.0, 0.1, 0.5, 0.9, 0.999])
def test_truncated_npz(tmp_path, fraction):
    path = tmp_path / "demo.npz"
    save_demonstration(helix_demo(), path)
    data = path.read_bytes()
    path.write_bytes(data[: int(len(data) * fraction)])
    with pytest.raises(FormatError, match=re.escape(f"{path}: cannot read as .npz")):
        load_demonstrations(path)


def test_damaged_npz_member(tmp_path):
    path = tmp_path / "demo.npz"
    save_demonstration(helix_demo(), path)
    data = bytearray(path.read_bytes())
    start = data.index(b"\x93NUMPY", data.index(b"positions"))
    data[start : start + 6] = b"broken"  # the member's .npy header, not the zip structure
    path.write_bytes(bytes(data))
    with pytest.raises(FormatError, match="cannot read array 'positions'"):
        load_demonstrations(path)


def test_several_paths_keep_their_order(tmp_path):
    first, second = tmp_path / "a.csv", tmp_path / "b.npz"
    save_demonstration(helix_demo(12), first)
    save_demonstration(helix_demo(20), second)
    demos = load_demonstrations([second, str(first)])
    assert [d.source for d in demos] == [str(second), str(first)]
    assert [d.n_samples for d in demos] == [20, 12]


def test_save_with_unknown_suffix_or_a_file_in_place_of_the_folder(tmp_path):
    with pytest.raises(FormatError, match=r"suffix '.json'. Use a path ending in .npz or .csv"):
        save_demonstration(helix_demo(), tmp_path / "demo.json")
    (tmp_path / "blocker").write_text("not a folder")
    for suffix in (".npz", ".csv"):
        save_demonstration(helix_demo(), tmp_path / "new" / f"demo{suffix}")  # a missing folder is created
        with pytest.raises(OutputError, match="blocker: is a file, not a folder"):
            save_demonstration(helix_demo(), tmp_path / "blocker" / f"demo{suffix}")


# --- property: save then load gives the same demonstration ---------------------------------------


@st.composite
def demonstrations(draw) -> Demonstration:
    n = draw(st.integers(8, 40))
    coordinates = st.floats(-2.0, 2.0, allow_subnormal=False)
    positions = draw(arrays(float, (n, 3), elements=coordinates))
    positions[:, 0] += np.linspace(0.0, 0.05, n)  # make sure it moves
    orientations = None
    if draw(st.booleans()):
        orientations = draw(arrays(float, (n, 4), elements=st.floats(-1.0, 1.0, allow_subnormal=False)))
        orientations[:, 3] += np.where(orientations[:, 3] >= 0.0, 0.1, -0.1)  # keep the norm away from 0
    gripper = draw(st.none() | arrays(float, n, elements=st.floats(0.0, 1.0, allow_subnormal=False)))
    times = None
    if draw(st.booleans()):
        steps = draw(arrays(float, n, elements=st.floats(1e-3, 10.0)))
        times = draw(st.floats(-1e3, 1e3)) + np.cumsum(steps)
    return Demonstration(positions, orientations, gripper, times)


@settings(max_examples=40, deadline=None)
@given(demo=demonstrations(), suffix=st.sampled_from([".npz", ".csv"]))
def test_save_then_load_round_trips(tmp_path_factory, demo, suffix):
    path = tmp_path_factory.mktemp("round_trip") / f"demo{suffix}"
    save_demonstration(demo, path)
    [loaded] = load_demonstrations(path)
    assert_same_demo(loaded, demo)
