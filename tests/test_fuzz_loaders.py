"""Bad files: every loader answers garbage with a CanalsaError or a valid result (hypothesis).

Loaders fuzzed: demonstration files (canalsa ``.csv`` and ``.npz``, GeoSACS ``.npz``, TLGC
``.mat``, ROS 1 bags), canal files (:meth:`Canal.load`), controller profiles
(:func:`load_profile`, :func:`parse_profile`) and TOML configuration (:func:`config_from_toml` for
:class:`CanalConfig` and :class:`ControllerConfig`). Inputs are random bytes and mutations of small
valid files written here: truncation, flipped bits, inserted garbage, numbers changed to NaN, huge
or negative values, dropped columns, arrays of the wrong shape or type.

Every call runs under a time limit (a hang fails the test) with RuntimeWarnings turned into errors
(an overflow that silently yields ``inf`` is a bug). A valid result is checked for what the rest of
canalsa relies on: finite numbers, unit quaternions, a canal whose disks can be queried, a
configuration the controller runs with. ``docs/safety.md`` lists the cases.
"""

from __future__ import annotations

import contextlib
import math
import signal
import struct
import warnings
from importlib import resources
from pathlib import Path

import numpy as np
import pytest
import scipy.io
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from canalsa.core.build import build_canal
from canalsa.core.canal_config import CanalConfig
from canalsa.core.canal import Canal
from canalsa.typed_config import config_from_toml, config_to_dict
from canalsa.control import ControllerConfig, Intent, SharedController
from canalsa.core.demos import MIN_SAMPLES, Demonstration
from canalsa.devices import Profile, load_profile, parse_profile
from canalsa.errors import CanalsaError, ConfigError, DemonstrationError
from canalsa.formats import load_demonstrations, save_demonstration
from canalsa.core.mapping import ViewFrame, mapping_from_name
from canalsa.tasks import bundled_demonstrations

from test_controller import ARCH

FUZZ = settings(
    max_examples=50,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
#: Seconds per call before a loader counts as hung. Loaders answer small files in milliseconds;
#: the limit is generous because a first call may compile numba kernels on a busy machine.
TIME_LIMIT = 60.0

SPECIAL_NUMBERS = (math.nan, math.inf, -math.inf, 1e300, -1e300, 1e308, -1.0, 0.0, -0.0)
SPECIAL_CELLS = ("nan", "inf", "-inf", "1e999", "-1e308", "1e300", "", " ", "0x10", "1_0", "--1", "١", "∞")
SPECIAL_TOML = (
    "nan", "inf", "-inf", "-1", "0", "-0.0", "1e300", "-1e300", str(10**30), str(10**400), '"text"', "[]",
    "{}", "true", "[1, 2, 3]", "1979-05-27T07:32:00Z", '"\\u0000"', "[nan, 1.0]", "{ action = 5 }",
)  # fmt: skip
GARBAGE_LINES = ("x,y,z", ",,,", "garbage", "1,2", "\x00\x01", "[stick]", "foo = 1", "[buttons", "= 1", "[[x]]")


class LoaderHang(Exception):
    """A loader did not answer within :data:`TIME_LIMIT`."""


@contextlib.contextmanager
def time_limit(seconds: float = TIME_LIMIT):
    """Raise :class:`LoaderHang` in the main thread if the body runs longer than ``seconds``."""

    def expire(signum, frame):
        raise LoaderHang(f"no answer within {seconds} s")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, previous)


@contextlib.contextmanager
def guarded():
    """A time limit, and RuntimeWarnings (overflow, invalid value, lost imaginary part) as errors."""
    with time_limit(), warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        yield


def answer(load, where: str | None = None):
    """Call ``load()`` on bad input: its result, or None after a clear CanalsaError.

    Any other exception, a RuntimeWarning or a hang propagates and fails the test. A CanalsaError
    must have a message, and name ``where`` (the file) when given.
    """
    with guarded():
        try:
            return load()
        except CanalsaError as exc:
            message = str(exc)
            assert message.strip(), f"{type(exc).__name__} without a message"
            if where is not None:
                assert where in message, f"the message does not name {where}: {message}"
            return None


# ----------------------------------------------------------------------------- valid results
def assert_valid_demonstrations(demos) -> None:
    assert isinstance(demos, list) and demos
    for demo in demos:
        assert isinstance(demo, Demonstration)
        n = demo.n_samples
        assert n >= MIN_SAMPLES and demo.positions.shape == (n, 3) and np.isfinite(demo.positions).all()
        assert demo.orientations.shape == (n, 4) and np.isfinite(demo.orientations).all()
        np.testing.assert_allclose(np.linalg.norm(demo.orientations, axis=1), 1.0, atol=1e-9)
        assert math.isfinite(demo.extent) and math.isfinite(demo.path_length)
        if demo.gripper is not None:
            assert ((demo.gripper >= 0.0) & (demo.gripper <= 1.0)).all()
        if demo.times is not None:
            assert np.isfinite(demo.times).all() and (np.diff(demo.times) > 0).all()


def assert_valid_canal(canal) -> None:
    """Disks can be queried anywhere, and the controller runs on the canal."""
    assert isinstance(canal, Canal) and math.isfinite(canal.length) and canal.length > 0.0
    for s in np.linspace(0.0, canal.length, 7):
        disk = canal.disk_at(float(s))
        values = (*disk.center, *disk.tangent, *disk.x_axis, *disk.y_axis, *disk.orientation, disk.radius)
        assert all(math.isfinite(v) for v in values) and disk.radius > 0.0
        assert np.isfinite(canal.point(float(s), 1.0, 0.5)).all()
    assert_controller_runs(ControllerConfig(), canal)


def assert_valid_profile(profile) -> None:
    assert isinstance(profile, Profile)
    assert {"start", "stop"} <= {binding.action for binding in profile.buttons}
    for x, y in ((0.0, 0.0), (1.0, 0.0), (-0.7, 0.7), (0.3, -1.0)):
        jx, jy = profile.shape(x, y)
        assert math.isfinite(jx) and math.isfinite(jy) and abs(jx) <= 1.0 and abs(jy) <= 1.0


def assert_controller_runs(config, canal: Canal) -> None:
    """The controller built with ``config`` gives finite commands within the canal's limit."""
    assert isinstance(config, ControllerConfig)
    controller = SharedController(canal, mapping_from_name("dynamic"), ViewFrame.front(), config)
    controller.tick(0.01, Intent(start=True))
    for k in range(60):
        command = controller.tick(0.01, Intent(stick=(1.0, -0.5) if k < 30 else (0.0, 0.0), rotate_cw=k % 2 == 0))
        assert all(math.isfinite(v) for v in (*command.position, *command.orientation, *command.target))
        disk = canal.disk_at(command.s)
        offset = np.subtract(command.position, disk.center)
        in_plane = offset - np.dot(offset, disk.tangent) * np.asarray(disk.tangent)
        assert np.linalg.norm(in_plane) <= (disk.radius + config.overshoot) * (1 + 1e-6)


# ------------------------------------------------------------------------------------- seeds
def small_demos() -> list[Demonstration]:
    """Two demonstrations of 39 and 47 samples from the bundled relocation task (with times, gripper)."""
    return [
        Demonstration(d.positions[::20], d.orientations[::20], d.gripper[::20], d.times[::20], source=f"demo{i}")
        for i, d in enumerate(bundled_demonstrations("relocation"))
    ]


def toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    return repr(value)


def config_toml() -> str:
    """Every setting of ControllerConfig and CanalConfig, in their tables."""
    lines = []
    for table, config in (("controller", ControllerConfig()), ("canal", CanalConfig(dtw_band=40))):
        lines.append(f"[{table}]")
        lines += [f"{key} = {toml_value(value)}" for key, value in config_to_dict(config).items()]
    return "\n".join(lines) + "\n"


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("fuzz")


@pytest.fixture(scope="module")
def seeds(folder) -> dict[str, Path]:
    """Small valid files of every kind, each read back once to prove it is valid."""
    demos = small_demos()
    demo = demos[0]
    paths = {"csv": folder / "seed.csv", "npz": folder / "seed.npz", "geosacs": folder / "seed_geosacs.npz"}
    save_demonstration(demo, paths["csv"])
    save_demonstration(demo, paths["npz"])
    np.savez(paths["geosacs"], position=demo.positions, orientation=demo.orientations[:, [3, 0, 1, 2]])
    paths["mat"] = folder / "seed.mat"
    cells = np.empty((1, 2), dtype=object)
    cells[0, 0], cells[0, 1] = demos[0].positions, demos[1].positions.T  # TLGC files hold both layouts
    scipy.io.savemat(paths["mat"], {"smoothData": cells})
    paths["canal"] = build_canal(demos).save(folder / "seed_canal.npz")
    paths["config"] = folder / "seed_config.toml"
    paths["config"].write_text(config_toml())
    paths["profile"] = folder / "seed_profile.toml"
    paths["profile"].write_text(resources.files("canalsa").joinpath("data", "profiles", "ps5_access.toml").read_text())
    for kind in ("csv", "npz", "geosacs", "mat"):
        assert_valid_demonstrations(load_demonstrations(paths[kind]))
    assert_valid_canal(Canal.load(paths["canal"]))
    assert_valid_profile(load_profile(paths["profile"]))
    config_from_toml(ControllerConfig, paths["config"], "controller")
    config_from_toml(CanalConfig, paths["config"], "canal")
    return paths


@pytest.fixture(scope="module")
def bag_seed(folder) -> Path:
    pytest.importorskip("rosbags", reason="rosbags is the optional extra canalsa[bags]")
    from test_formats_rosbag import POSE, write_bag

    path = write_bag(folder / "seed.bag", 1, {"/pose": POSE})
    assert_valid_demonstrations(load_demonstrations(path))
    return path


# --------------------------------------------------------------------------------- mutations
@st.composite
def byte_mutations(draw, data: bytes) -> bytes:
    """``data`` truncated, with flipped bits, inserted or deleted garbage, or overwritten doubles."""
    data = bytearray(data)
    for _ in range(draw(st.integers(1, 4))):
        op = draw(st.sampled_from(("truncate", "flip", "insert", "delete", "double")))
        i = draw(st.integers(0, len(data)))
        if op == "truncate":
            del data[i:]
        elif op == "flip" and i < len(data):
            data[i] ^= 1 << draw(st.integers(0, 7))
        elif op == "insert":
            data[i:i] = draw(st.binary(min_size=1, max_size=32))
        elif op == "delete":
            del data[i : i + draw(st.integers(1, 64))]
        elif op == "double":
            data[i : i + 8] = struct.pack("<d", draw(st.sampled_from(SPECIAL_NUMBERS)))
    return bytes(data)


@st.composite
def mutated_array(draw, array: np.ndarray) -> np.ndarray:
    """``array`` with a special value, a wrong shape, a wrong type, or scaled absurdly."""
    numeric = array.dtype.kind in "biuf"
    op = draw(st.sampled_from(("value", "fill", "rows", "columns", "dtype", "scalar", "reshape", "scale")))
    if op in ("value", "fill", "scale", "dtype") and not (numeric and array.size):
        op = "scalar"
    if op == "value":
        array = array.astype(float)
        array.flat[draw(st.integers(0, array.size - 1))] = draw(st.sampled_from(SPECIAL_NUMBERS))
    elif op == "fill":
        array = np.full(array.shape, draw(st.sampled_from(SPECIAL_NUMBERS)))
    elif op == "scale":
        with np.errstate(over="ignore"):
            array = -array.astype(float) * draw(st.sampled_from((1.0, 1e200, 1e-200, 1e5)))
    elif op == "dtype":
        kind = draw(st.sampled_from((np.complex128, np.int8, np.bool_, np.float16, np.uint64, str)))
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore")
            array = array.astype(kind)
    elif op == "rows" and array.ndim >= 1:
        array = array[: draw(st.integers(0, array.shape[0]))]
    elif op == "columns" and array.ndim >= 2 and array.shape[-1] > 0:
        array = array[..., : draw(st.integers(0, array.shape[-1] - 1))]
    elif op == "reshape":
        array = array.reshape(-1) if array.ndim > 1 else array.reshape(1, -1)
    else:
        array = np.array(draw(st.sampled_from((0, 1.5, True, "x", -3, "canalsa-canal", 2**40))))
    return array


@st.composite
def mutated_archive(draw, arrays: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """An ``.npz`` archive's arrays with one to three keys mutated, dropped or added."""
    arrays = dict(arrays)
    for _ in range(draw(st.integers(1, 3))):
        if not arrays:
            break
        key = draw(st.sampled_from(sorted(arrays)))
        op = draw(st.sampled_from(("mutate", "mutate", "mutate", "drop", "add")))
        if op == "drop":
            del arrays[key]
        elif op == "add":
            arrays["unexpected"] = np.zeros(3)
        elif key == "meta_json":
            text = ("{", "[]", "null", '{"config": 5}', '{"provenance": []}', "1e999", '{"config": {"a": NaN}}')
            arrays[key] = np.array(draw(st.sampled_from(text)))
        else:
            arrays[key] = draw(mutated_array(arrays[key]))
    return arrays


@st.composite
def mutated_csv(draw, text: str) -> str:
    """The CSV with a cell replaced, a column dropped, lines cut or added, signs or columns changed."""
    lines = text.splitlines()
    header = 1  # line 0 is the comment
    columns = len(lines[header].split(","))
    op = draw(st.sampled_from(("cell", "drop_column", "truncate", "insert", "negate", "column_value")))
    if op == "cell":
        i = draw(st.integers(header, len(lines) - 1))
        cells = lines[i].split(",")
        cells[draw(st.integers(0, len(cells) - 1))] = draw(st.sampled_from(SPECIAL_CELLS))
        lines[i] = ",".join(cells)
    elif op == "drop_column":
        j = draw(st.integers(0, columns - 1))
        lines = lines[:header] + [
            ",".join(c for k, c in enumerate(line.split(",")) if k != j) for line in lines[header:]
        ]
    elif op == "truncate":
        lines = lines[: draw(st.integers(0, len(lines)))]
    elif op == "insert":
        lines.insert(draw(st.integers(0, len(lines))), draw(st.sampled_from(GARBAGE_LINES)))
    elif op == "negate":
        lines = lines[: header + 1] + [line.replace("0.", "-0.", 1) for line in lines[header + 1 :]]
    else:
        j = draw(st.integers(0, columns - 1))
        value = draw(st.sampled_from(("nan", "1e300", "-5", "0", "1e20", "0.5")))
        body = [",".join(value if k == j else c for k, c in enumerate(line.split(","))) for line in lines[header + 1 :]]
        lines = lines[: header + 1] + body
    return "\n".join(lines) + "\n"


@st.composite
def mutated_toml(draw, text: str) -> str:
    """The TOML with a value replaced, a line dropped or added, a character changed, or cut short."""
    lines = text.splitlines()
    op = draw(st.sampled_from(("value", "value", "drop", "insert", "character", "truncate", "duplicate")))
    settings_lines = [i for i, line in enumerate(lines) if "=" in line and not line.lstrip().startswith("#")]
    if op == "value":
        i = draw(st.sampled_from(settings_lines))
        lines[i] = lines[i].split("=")[0] + "= " + draw(st.sampled_from(SPECIAL_TOML))
    elif op == "drop":
        del lines[draw(st.integers(0, len(lines) - 1))]
    elif op == "insert":
        lines.insert(draw(st.integers(0, len(lines))), draw(st.sampled_from(GARBAGE_LINES)))
    elif op == "duplicate":
        i = draw(st.sampled_from(settings_lines))
        lines.insert(i, lines[i])
    else:
        joined = "\n".join(lines)
        i = draw(st.integers(0, len(joined) - 1))
        if op == "truncate":
            return joined[:i]
        return joined[:i] + draw(st.characters(exclude_categories=("Cs",))) + joined[i + 1 :]
    return "\n".join(lines) + "\n"


def read_archive(path: Path) -> dict[str, np.ndarray]:
    with np.load(path, allow_pickle=False) as archive:
        return {key: archive[key] for key in archive.files}


# ------------------------------------------------------------------------------------ loaders
def load_demos_checked(path: Path) -> None:
    demos = answer(lambda: load_demonstrations(path), str(path))
    if demos is not None:
        assert_valid_demonstrations(demos)


def load_canal_checked(path: Path) -> None:
    canal = answer(lambda: Canal.load(path), str(path))
    if canal is not None:
        assert_valid_canal(canal)


def load_profile_checked(path: Path) -> None:
    profile = answer(lambda: load_profile(path), str(path))
    if profile is not None:
        assert_valid_profile(profile)


FILE_LOADERS = {
    "csv": (".csv", load_demos_checked),
    "npz": (".npz", load_demos_checked),
    "mat": (".mat", load_demos_checked),
    "bag": (".bag", load_demos_checked),
    "canal": (".npz", load_canal_checked),
    "profile": (".toml", load_profile_checked),
}


# ------------------------------------------------------------------------------------- tests
@pytest.mark.parametrize("kind", sorted(FILE_LOADERS))
@FUZZ
@given(data=st.binary(max_size=400), bag_header=st.booleans())
def test_random_bytes_never_crash_a_loader(folder, kind, data, bag_header):
    suffix, load = FILE_LOADERS[kind]
    if kind == "bag" and bag_header:
        data = b"#ROSBAG V2.0\n" + data  # a bag's magic, then garbage
    path = folder / f"random_{kind}{suffix}"
    path.write_bytes(data)
    load(path)


@FUZZ
@given(data=st.binary(max_size=400))
def test_random_bytes_never_crash_the_config_reader(folder, data):
    path = folder / "random_config.toml"
    path.write_bytes(data)
    for cls, table in ((ControllerConfig, "controller"), (CanalConfig, "canal"), (ControllerConfig, None)):
        result = answer(lambda cls=cls, table=table: config_from_toml(cls, path, table), str(path))
        assert result is None or isinstance(result, cls)


@pytest.mark.parametrize("kind", ["csv", "npz", "geosacs", "mat", "canal", "profile"])
@FUZZ
@given(st.data())
def test_byte_mutations_of_valid_files(seeds, folder, kind, data):
    seed = seeds[kind]
    mutated = data.draw(byte_mutations(seed.read_bytes()))
    path = folder / f"bytes_{seed.name}"
    path.write_bytes(mutated)
    (load_canal_checked if kind == "canal" else load_profile_checked if kind == "profile" else load_demos_checked)(path)


@FUZZ
@given(st.data())
def test_byte_mutations_of_a_ros_bag(bag_seed, folder, data):
    path = folder / "bytes_seed.bag"
    path.write_bytes(data.draw(byte_mutations(bag_seed.read_bytes())))
    load_demos_checked(path)


@pytest.mark.parametrize("kind", ["npz", "geosacs", "canal"])
@settings(FUZZ, max_examples=80)
@given(st.data())
def test_array_mutations_of_npz_files(seeds, folder, kind, data):
    arrays = data.draw(mutated_archive(read_archive(seeds[kind])))
    path = folder / f"arrays_{seeds[kind].name}"
    with open(path, "wb") as file:
        np.savez(file, **arrays)
    (load_canal_checked if kind == "canal" else load_demos_checked)(path)


@settings(FUZZ, max_examples=80)
@given(st.data())
def test_text_mutations_of_a_csv_demonstration(seeds, folder, data):
    path = folder / "text_seed.csv"
    path.write_text(data.draw(mutated_csv(seeds["csv"].read_text())), encoding="utf-8")
    load_demos_checked(path)


CELLS = {
    "transposed": lambda p: p.T,
    "nan": lambda p: np.where(np.arange(p.size).reshape(p.shape) == 7, np.nan, p),
    "huge": lambda p: p * 1e300,
    "two_columns": lambda p: p[:, :2],
    "text": lambda p: np.array("text"),
    "complex": lambda p: p.astype(np.complex128),
    "empty": lambda p: np.empty((0, 3)),
    "cube": lambda p: np.zeros((3, 3, 3)),
    "integers": lambda p: (p * 1000).astype(np.int16),
    "short": lambda p: p[:3],
    "still": lambda p: np.zeros_like(p),
}


@FUZZ
@given(changes=st.lists(st.sampled_from(sorted(CELLS)), max_size=3))
def test_cell_mutations_of_a_tlgc_file(folder, changes):
    positions = small_demos()[0].positions
    cells = np.empty((1, len(changes)), dtype=object)
    for k, change in enumerate(changes):
        cells[0, k] = CELLS[change](positions)
    path = folder / "cells.mat"
    scipy.io.savemat(path, {"smoothData": cells})
    load_demos_checked(path)


@settings(FUZZ, max_examples=80)
@given(st.data())
def test_text_mutations_of_a_profile(seeds, folder, data):
    text = data.draw(mutated_toml(seeds["profile"].read_text()))
    profile = answer(lambda: parse_profile(text, "fuzzed.toml"), "fuzzed.toml")
    if profile is not None:
        assert_valid_profile(profile)
    path = folder / "text_profile.toml"
    path.write_text(text, encoding="utf-8")
    load_profile_checked(path)


@settings(FUZZ, max_examples=80)
@given(st.data())
def test_text_mutations_of_a_configuration(seeds, folder, data):
    path = folder / "text_config.toml"
    path.write_text(data.draw(mutated_toml(seeds["config"].read_text())), encoding="utf-8")
    controller = answer(lambda: config_from_toml(ControllerConfig, path, "controller"), str(path))
    if controller is not None:
        with guarded():
            assert_controller_runs(controller, ARCH)
    canal = answer(lambda: config_from_toml(CanalConfig, path, "canal"), str(path))
    assert canal is None or isinstance(canal, CanalConfig)


@settings(FUZZ, max_examples=30)
@given(st.data())
def test_canals_from_mutated_demonstrations_build_or_fail_clearly(seeds, folder, data):
    paths = []
    for k in range(2):
        path = folder / f"pair{k}.csv"
        path.write_text(data.draw(mutated_csv(seeds["csv"].read_text())), encoding="utf-8")
        paths.append(path)
    demos = answer(lambda: load_demonstrations(paths))
    if demos is not None:
        canal = answer(lambda: build_canal(demos))
        if canal is not None:
            assert_valid_canal(canal)


# ------------------------------------------- the cases the fuzzing found, kept as plain tests
def test_a_damaged_compressed_canal_is_a_canal_file_error(seeds, folder):
    """Garbage inside a deflate stream raised zlib.error, not CanalFileError."""
    data = bytearray(seeds["canal"].read_bytes())
    start = data.find(b"centers.npy") + 200  # inside the compressed member
    for offset in range(start, start + 64):
        data[offset] ^= 0x55
    path = folder / "damaged_canal.npz"
    path.write_bytes(bytes(data))
    with guarded(), pytest.raises(CanalsaError, match="damaged_canal.npz"):
        Canal.load(path)


CORRUPT_CANAL_FIELDS = {
    "schema version of two values": ("schema_version", lambda n: np.array([1, 1]), "schema version"),
    "schema version as text": ("schema_version", lambda n: np.array("x"), "schema version"),
    "infinite schema version": ("schema_version", lambda n: np.array(np.inf), "schema version"),
    "complex centres": ("centers", lambda n: np.ones((n, 3), dtype=np.complex128), "real numbers"),
    "huge handedness": ("handedness", lambda n: np.full(n, 1e300), "handedness"),
    "zero tangents": ("tangents", lambda n: np.zeros((n, 3)), "orthonormal"),  # divided by zero in disk_at
    "NaN gripper": ("gripper", lambda n: np.full(n, np.nan), "gripper"),
    "centres at 1e308 m": ("centers", lambda n: np.full((n, 3), 1e308), "beyond"),  # points overflowed to inf
}


@pytest.mark.parametrize("case", sorted(CORRUPT_CANAL_FIELDS))
def test_corrupt_canal_fields_are_canal_file_errors(seeds, folder, case):
    key, value, message = CORRUPT_CANAL_FIELDS[case]
    arrays = read_archive(seeds["canal"])
    arrays[key] = value(len(arrays["s"]))
    path = folder / "corrupt_canal.npz"
    np.savez(path, **arrays)
    with guarded(), pytest.raises(CanalsaError, match=message):
        Canal.load(path)


def test_huge_coordinates_and_quaternions_are_demonstration_errors():
    demo = small_demos()[0]
    far = demo.positions.copy()
    far[5] = (1e300, 0.0, 0.0)
    with guarded(), pytest.raises(DemonstrationError, match="far.csv, sample 5"):
        Demonstration(far, source="far.csv")
    wild = demo.orientations.copy()
    wild[3] = (1e200, 1e200, 0.0, 1.0)
    with guarded(), pytest.raises(DemonstrationError, match="wild.csv, sample 3"):
        Demonstration(demo.positions, wild, source="wild.csv")


def test_complex_arrays_in_demonstration_files_are_format_errors(tmp_path):
    demo = small_demos()[0]
    path = tmp_path / "complex.npz"
    np.savez(path, position=demo.positions.astype(np.complex128), orientation=demo.orientations)
    with guarded(), pytest.raises(CanalsaError, match="complex128"):
        load_demonstrations(path)


def test_non_utf8_and_out_of_range_toml_are_config_errors(tmp_path):
    binary = tmp_path / "binary.toml"
    binary.write_bytes(b"\xfa\xb4(\xf7")
    with pytest.raises(ConfigError, match="UTF-8"):
        load_profile(binary)
    with pytest.raises(ConfigError, match="UTF-8"):
        config_from_toml(ControllerConfig, binary, "controller")
    huge = str(10**400)
    with pytest.raises(ConfigError, match="outside"):
        parse_profile(f"[stick]\ndeadzone = {huge}\n[buttons]\nstart = 'start'\nb = 'stop'\n")
    path = tmp_path / "huge.toml"
    for cls, table, setting, match in (
        (ControllerConfig, "controller", f"max_speed = {huge}", "too large"),
        (ControllerConfig, "controller", f"speed_levels = [0.03, {huge}]", "too large"),
        (ControllerConfig, "controller", f"shrink_back_disks = {huge}", "64-bit"),
        (CanalConfig, "canal", f"spacing = {huge}", "too large"),
    ):
        path.write_text(f"[{table}]\n{setting}\n")
        with pytest.raises(ConfigError, match=match):
            config_from_toml(cls, path, table)


def test_a_zone_ramp_longer_than_the_canal_is_the_whole_canal():
    """zone_ramp = 1e300 m made numpy's pad width overflow."""
    with guarded():
        config = ControllerConfig(zone_ramp=1e300, end_zone_length=0.1)
        factors = SharedController(ARCH, mapping_from_name("dynamic"), ViewFrame.front(), config).profile.factors
        assert np.isfinite(factors).all() and np.ptp(factors) < 1e-12
        assert_controller_runs(config, ARCH)


def test_a_radius_smoothing_window_longer_than_the_canal_builds():
    with guarded():
        assert_valid_canal(build_canal(small_demos(), CanalConfig(radius_smoothing=1e300)))


def test_a_tiny_zone_factor_is_rejected_or_runs():
    config = answer(lambda: ControllerConfig(end_zone_factor=1e-300))
    if config is not None:
        with guarded():
            assert_controller_runs(config, ARCH)
