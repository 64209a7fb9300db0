"""The bundled study tasks: scene geometry, synthetic demonstrations and the shipped files."""

from __future__ import annotations

import runpy
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.signal import butter, sosfiltfilt, welch
from scipy.spatial.transform import Rotation

from canalsa.errors import ConfigError
from canalsa.core.geometry import angle_between, arc_length
from canalsa.core.build import build_canal
from canalsa.tasks import (
    BUNDLED_FILE_NAMES,
    BUNDLED_SEED,
    TASKS,
    Box,
    Opening,
    Target,
    bundled_demonstration_paths,
    bundled_demonstrations,
    generate_demonstrations,
    scene,
)
from canalsa.tasks.scenes import SHOULDER_POSITION
from canalsa.tasks.synthetic_demos import GRIPPER_SWITCH_FRACTION, SAMPLE_RATE

SCRIPT = Path(__file__).resolve().parents[1] / "tools" / "make_task_demos.py"

#: Whether each task opens the gripper again at its goal.
RELEASES = {"relocation": True, "painting": False, "laundry": True}


#: Seeds whose demonstrations must all look as documented (the bundled seed first).
SEEDS = (BUNDLED_SEED, 1, 2, 3)


@pytest.fixture(scope="module", params=SEEDS, ids=lambda seed: f"seed{seed}")
def generated(request):
    return {task: generate_demonstrations(task, seed=request.param) for task in TASKS}


@pytest.fixture(scope="module")
def bundled_seed():
    return {task: generate_demonstrations(task, seed=BUNDLED_SEED) for task in TASKS}


def low_pass(positions: np.ndarray, cutoff: float = 3.0) -> np.ndarray:
    return sosfiltfilt(butter(4, cutoff, fs=SAMPLE_RATE, output="sos"), positions, axis=0)


def speeds(positions: np.ndarray) -> np.ndarray:
    return np.linalg.norm(np.diff(positions, axis=0), axis=1) * SAMPLE_RATE


def point_at_arc_fraction(positions: np.ndarray, fraction: float) -> np.ndarray:
    s = arc_length(positions)
    return positions[np.searchsorted(s, fraction * s[-1])]


def tool_z_axes(orientations: np.ndarray) -> np.ndarray:
    return Rotation.from_quat(orientations).as_matrix()[:, :, 2]


# --- task names --------------------------------------------------------------------------------


@pytest.mark.parametrize("function", [scene, generate_demonstrations, bundled_demonstration_paths])
def test_unknown_task_is_a_config_error_listing_the_tasks(function):
    with pytest.raises(ConfigError) as error:
        function("cooking")
    message = str(error.value)
    assert "cooking" in message
    assert all(task in message for task in TASKS)


def test_every_task_has_a_scene_named_after_it():
    assert TASKS == ("relocation", "painting", "laundry")
    assert [scene(task).task for task in TASKS] == list(TASKS)


def test_unknown_scene_part_is_a_config_error_listing_the_names():
    with pytest.raises(ConfigError, match="left_table") as error:
        scene("relocation").box("chair")
    assert "chair" in str(error.value) and "right_table" in str(error.value)
    with pytest.raises(ConfigError, match="drum_door"):
        scene("laundry").surface("lid")


# --- scene geometry ----------------------------------------------------------------------------


def test_relocation_targets_sit_above_the_tables_on_either_side():
    relocation = scene("relocation")
    right, left = relocation.box("right_table"), relocation.box("left_table")
    assert right.center[1] < 0.0 < left.center[1]
    for target, table in ((relocation.start, right), (relocation.goal, left)):
        position = np.asarray(target.position)
        assert np.all(position[:2] > table.lower[:2]) and np.all(position[:2] < table.upper[:2])
        assert 0.0 < position[2] - table.top < 0.05
        assert target.approach == (0.0, 0.0, -1.0)


def test_painting_goal_is_just_in_front_of_the_board_face():
    painting = scene("painting")
    face = painting.surface("board_face")
    goal = np.asarray(painting.goal.position)
    assert face.center[0] == 0.70 and face.normal == (-1.0, 0.0, 0.0)
    assert face.contains(np.array([[0.70, -0.3, 0.5], [0.70, 0.3, 1.0]])).all()
    assert 0.0 < face.center[0] - goal[0] < 0.05
    assert face.contains((goal + [face.center[0] - goal[0], 0.0, 0.0])[None])[0]
    assert painting.goal.approach == (1.0, 0.0, 0.0)


def test_laundry_starts_inside_the_basket_and_ends_inside_the_drum():
    laundry = scene("laundry")
    basket, door = laundry.box("basket"), laundry.surface("drum_door")
    start, goal = np.asarray(laundry.start.position), np.asarray(laundry.goal.position)
    assert basket.top == pytest.approx(0.30) and basket.lower[2] == pytest.approx(0.0)
    assert not basket.occupies(start[None])[0] and start[2] < basket.top
    assert laundry.start.entry[2] > basket.top
    assert door.cavity_contains(goal[None])[0]
    assert laundry.box("washing_machine").occupies(goal[None])[0]
    assert not laundry.collides(goal[None])[0]
    assert laundry.goal.approach == tuple(-np.asarray(door.normal))


def test_container_walls_are_material_and_its_cavity_is_free():
    basket = Box("basket", center=(0.0, 0.0, 0.15), size=(0.4, 0.3, 0.3), wall_thickness=0.01)
    points = np.array(
        [
            [0.0, 0.0, 0.15],  # cavity
            [0.0, 0.0, 0.29],  # cavity, just below the rim
            [0.195, 0.0, 0.15],  # side wall
            [0.0, 0.0, 0.005],  # floor
            [0.0, 0.0, 0.35],  # above the rim
        ]
    )
    assert basket.occupies(points).tolist() == [False, False, True, True, False]
    solid = Box("table", center=(0.0, 0.0, 0.15), size=(0.4, 0.3, 0.3))
    assert solid.occupies(points).tolist() == [True, True, True, True, False]


def test_opening_cavity_is_a_cylinder_behind_the_opening():
    drum = Opening("drum", center=(0.0, 0.0, 0.0), normal=(0.0, -1.0, 0.0), radius=0.15, depth=0.4)
    points = np.array([[0.0, 0.1, 0.0], [0.14, 0.1, 0.0], [0.16, 0.1, 0.0], [0.0, -0.01, 0.0], [0.0, 0.41, 0.0]])
    assert drum.cavity_contains(points).tolist() == [True, True, False, False, False]


def unit_vectors():
    return st.tuples(*[st.floats(-1.0, 1.0)] * 3).map(np.array).filter(lambda v: np.linalg.norm(v) > 0.1)


@settings(max_examples=50, deadline=None)
@given(unit_vectors(), unit_vectors())
def test_target_orientation_points_the_tool_along_the_approach(a, b):
    approach = a / np.linalg.norm(a)
    across = b - np.dot(b, approach) * approach
    assume(np.linalg.norm(across) > 0.1)
    tool_x = across / np.linalg.norm(across)
    target = Target("t", (0.0, 0.0, 0.0), tuple(approach), tuple(tool_x), clearance=0.05)
    matrix = Rotation.from_quat(target.orientation).as_matrix()
    np.testing.assert_allclose(matrix[:, 2], approach, atol=1e-9)
    np.testing.assert_allclose(matrix[:, 0], tool_x, atol=1e-9)
    np.testing.assert_allclose(target.entry, -0.05 * approach, atol=1e-12)


@pytest.mark.parametrize(
    "approach, tool_x",
    [((0.0, 0.0, -2.0), (1.0, 0.0, 0.0)), ((0.0, 0.0, -1.0), (0.6, 0.0, 0.8))],
    ids=["approach not unit", "tool_x not orthogonal"],
)
def test_target_rejects_inconsistent_axes(approach, tool_x):
    with pytest.raises(ConfigError, match="target 'bad'"):
        Target("bad", (0.0, 0.0, 0.5), approach, tool_x, clearance=0.05)


# --- generator and shipped files ---------------------------------------------------------------


def test_generator_is_deterministic_per_seed():
    first, again = generate_demonstrations("painting", seed=3), generate_demonstrations("painting", seed=3)
    for a, b in zip(first, again, strict=True):
        for name in ("positions", "orientations", "gripper", "times"):
            np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    other = generate_demonstrations("painting", seed=4)
    assert not np.array_equal(first[0].positions[:100], other[0].positions[:100])


@pytest.mark.parametrize("task", TASKS)
def test_shipped_files_equal_the_generator_output(task, bundled_seed):
    paths = bundled_demonstration_paths(task)
    assert [path.name for path in paths] == list(BUNDLED_FILE_NAMES)
    shipped = bundled_demonstrations(task)
    assert len(shipped) == 2
    for loaded, made, path in zip(shipped, bundled_seed[task], paths, strict=True):
        assert loaded.source == str(path) and loaded.orientation_given
        for name in ("positions", "orientations", "gripper", "times"):
            np.testing.assert_allclose(getattr(loaded, name), getattr(made, name), rtol=0.0, atol=1e-9)


#: How closely a regenerated value must match the shipped one: numpy/scipy builds differ in the
#: last digit or two of a float (a few 1e-16 relative), a stale file differs by far more.
REGENERATED_RTOL = 1e-9
REGENERATED_ATOL = 1e-12


def read_demonstration_csv(path: Path) -> tuple[list[str], list[str], np.ndarray]:
    """The comment lines, the column names and the values, shape (N, columns), of a CSV file."""
    lines = path.read_text().splitlines()
    comments = [line for line in lines if line.startswith("#")]
    rows = [line for line in lines if line and not line.startswith("#")]
    header = rows[0].split(",")
    values = np.array([[float(field) for field in row.split(",")] for row in rows[1:]])
    return comments, header, values


def test_script_writes_the_shipped_files(tmp_path):
    main = runpy.run_path(str(SCRIPT))["main"]
    main(["--output", str(tmp_path)])
    for task in TASKS:
        for shipped in bundled_demonstration_paths(task):
            stale = f"{shipped} is stale: run tools/make_task_demos.py"
            comments, header, values = read_demonstration_csv(tmp_path / task / shipped.name)
            shipped_comments, shipped_header, shipped_values = read_demonstration_csv(shipped)
            assert comments == shipped_comments, stale
            assert header == shipped_header, stale
            assert values.shape == shipped_values.shape, stale
            np.testing.assert_allclose(
                values, shipped_values, rtol=REGENERATED_RTOL, atol=REGENERATED_ATOL, err_msg=stale
            )


def test_regenerated_files_are_compared_value_by_value(tmp_path):
    """A last-digit difference passes; a changed sample, column or row count does not."""
    shipped = bundled_demonstration_paths(TASKS[0])[0]
    _, header, values = read_demonstration_csv(shipped)
    last_digit = values * (1.0 + 4e-16)
    np.testing.assert_allclose(last_digit, values, rtol=REGENERATED_RTOL, atol=REGENERATED_ATOL)
    moved = values.copy()
    moved[len(moved) // 2, 1] += 1e-6  # a micrometre on one sample is a real change
    with pytest.raises(AssertionError):
        np.testing.assert_allclose(moved, values, rtol=REGENERATED_RTOL, atol=REGENERATED_ATOL)
    assert len(header) == values.shape[1]


# --- what the demonstrations look like ---------------------------------------------------------


@pytest.mark.parametrize("task", TASKS)
def test_demonstrations_start_and_end_at_the_targets(task, generated):
    task_scene = scene(task)
    # Painting ends spread over the sheet; relocation's over the row of cubes and the row of zones;
    # laundry starts over a diagonal of the pile (its corners are 7 cm from the middle garment).
    goal_tolerance = {"painting": 0.065, "relocation": 0.075}.get(task, 0.02)
    start_tolerance = {"relocation": 0.075, "laundry": 0.095}.get(task, 0.02)
    for demo in generated[task]:
        assert np.linalg.norm(demo.positions[0] - task_scene.start.position) < start_tolerance
        assert np.linalg.norm(demo.positions[-1] - task_scene.goal.position) < goal_tolerance


@pytest.mark.parametrize("task", TASKS)
def test_sampled_at_100_hz_for_different_durations(task, generated):
    durations = []
    for demo in generated[task]:
        assert 600 <= demo.n_samples <= 1200
        np.testing.assert_allclose(np.diff(demo.times), 1.0 / SAMPLE_RATE, atol=1e-12)
        assert demo.times[0] == 0.0
        durations.append(demo.times[-1])
    assert abs(durations[0] - durations[1]) > 0.5


@pytest.mark.parametrize("task", TASKS)
def test_speed_is_bell_shaped_with_still_ends(task, generated):
    for demo in generated[task]:
        raw, smooth = speeds(demo.positions), speeds(low_pass(demo.positions))
        assert raw.max() < 1.0
        assert smooth.max() > 0.15
        peak_time = demo.times[np.argmax(smooth)] / demo.times[-1]
        assert 0.2 < peak_time < 0.8
        # A dwell of at least 0.3 s at each end: the hand stays put but for its tremor.
        still = int(0.3 * SAMPLE_RATE)
        for dwell in (demo.positions[:still], demo.positions[-still:]):
            assert np.linalg.norm(dwell - dwell.mean(axis=0), axis=1).max() < 0.006
        # The last 5 cm are approached slowly: well below the peak speed.
        s = arc_length(low_pass(demo.positions))
        approach = s > s[-1] - 0.05
        assert smooth[approach[1:]].max() < 0.6 * smooth.max()


@pytest.mark.parametrize("task", TASKS)
def test_tremor_is_small_and_between_8_and_12_hz(task, generated):
    for demo in generated[task]:
        residual = demo.positions - low_pass(demo.positions, cutoff=5.0)
        rms = np.sqrt(np.mean(np.sum(residual**2, axis=1)))
        assert 0.0005 < rms < 0.005
        frequencies, power = welch(residual, fs=SAMPLE_RATE, nperseg=256, axis=0)
        total = power.sum(axis=1)
        in_band = (frequencies >= 7.0) & (frequencies <= 13.0)
        assert total[in_band].sum() > 0.7 * total.sum()


@pytest.mark.parametrize("task", TASKS)
def test_two_demonstrations_spread_mid_path_and_agree_at_the_ends(task, generated):
    first, second = (low_pass(demo.positions) for demo in generated[task])
    middle = point_at_arc_fraction(first, 0.5)
    spread = np.linalg.norm(second - middle, axis=1).min()
    assert 0.02 < spread < 0.15
    start_gap = np.linalg.norm(first[0] - second[0])
    # Painting ends spread over the sheet (the end disk is the area to paint on); relocation's
    # demonstrator picked and placed a different cube of the row each time; laundry's took
    # garments from opposite parts of the pile, along a diagonal.
    low, high = {"relocation": (0.08, 0.12), "laundry": (0.11, 0.15)}.get(task, (0.0, 0.03))
    assert low < start_gap < high
    goal_gap = np.linalg.norm(first[-1] - second[-1])
    assert 0.07 < goal_gap < 0.11 if task in ("painting", "relocation") else goal_gap < 0.03


def test_relocation_canal_covers_every_cube_and_every_target_zone():
    # Two real demonstrations of placing three cubes spread over the rows: every cube is within
    # the grasp reach of the start disk and the middle of every zone within the far end disk.
    from canalsa.tasks import relocation
    from canalsa.tasks.movables import GRASP_REACH

    canal = build_canal(bundled_demonstrations("relocation"))
    for cube in relocation.CUBE_SLOTS:
        assert np.linalg.norm((cube - canal.centers[0])[:2]) < canal.radii[0] + GRASP_REACH
    for zone in relocation.TARGET_ZONES:
        # a cube within the zone's half width of its centre counts
        gap = np.linalg.norm((np.asarray(zone.center) - canal.centers[-1])[:2]) - relocation.ZONE_SIZE / 2
        assert gap < canal.radii[-1]


def test_laundry_canal_covers_the_pile_and_the_hand_fits_in_the_basket():
    # A caregiver's two demonstrations take garments from opposite parts of the pile: every
    # garment is within the grasp reach of the start disk, even for the clamped GeoSACS canal.
    # The hand (20 cm along the fingers' opening, the grasp's y axis) lies along the basket's
    # long side, so that coming down anywhere on the start disk it clears the walls.
    from scipy.spatial.transform import Rotation

    from canalsa.tasks import laundry
    from canalsa.tasks.movables import GRASP_REACH

    canal = build_canal(bundled_demonstrations("laundry"))
    for roll in laundry.GARMENT_SLOTS:
        assert np.linalg.norm((roll - canal.centers[0])[:2]) < canal.radii[0] + GRASP_REACH
    assert canal.radii[0] > 0.05  # the pile's spread, not the 1 cm floor
    basket = scene("laundry").box("basket")
    opening = Rotation.from_quat(scene("laundry").start.orientation).as_matrix()[:, 1]
    assert abs(opening[0]) == pytest.approx(1.0)  # along x, the basket's 40 cm
    inner = np.asarray(basket.size[:2]) / 2 - basket.wall_thickness
    offset = np.abs(canal.centers[0, :2] - np.asarray(basket.center[:2])) + canal.radii[0]
    assert offset[0] + 0.10 < inner[0] and offset[1] + 0.03 < inner[1]


@pytest.mark.parametrize("task", TASKS)
def test_ends_are_approached_along_the_documented_axes(task, generated):
    task_scene = scene(task)
    for demo in generated[task]:
        path = low_pass(demo.positions)
        s = arc_length(path)
        leaving = path[np.searchsorted(s, 0.04)] - path[0]
        arriving = path[-1] - path[np.searchsorted(s, s[-1] - 0.04)]
        assert np.degrees(angle_between(leaving, -np.asarray(task_scene.start.approach))) < 10.0
        assert np.degrees(angle_between(arriving, task_scene.goal.approach)) < 10.0
        tool_z = tool_z_axes(demo.orientations)
        assert np.degrees(angle_between(tool_z[0], task_scene.start.approach)) < 5.0
        assert np.degrees(angle_between(tool_z[-1], task_scene.goal.approach)) < 5.0


@pytest.mark.parametrize("task", TASKS)
def test_demonstrations_stay_in_reach_above_the_floor_and_out_of_the_furniture(task, generated):
    task_scene = scene(task)
    for demo in generated[task]:
        assert np.linalg.norm(demo.positions - SHOULDER_POSITION, axis=1).max() < 0.80
        assert np.linalg.norm(demo.positions[:, :2], axis=1).max() < 0.85
        assert demo.positions[:, 2].min() > 0.02
        assert not task_scene.collides(demo.positions).any()


@pytest.mark.parametrize("task", TASKS)
def test_orientation_turns_smoothly_and_differs_a_little_between_demonstrations(task, generated):
    first, second = generated[task]
    for demo in (first, second):
        rotations = Rotation.from_quat(demo.orientations)
        angular_speed = (rotations[1:] * rotations[:-1].inv()).magnitude() * SAMPLE_RATE
        assert angular_speed.max() < 2.0
    for index in (0, -1):
        a, b = Rotation.from_quat(first.orientations[index]), Rotation.from_quat(second.orientations[index])
        assert 0.5 < np.degrees((a * b.inv()).magnitude()) < 8.0


@pytest.mark.parametrize("task", TASKS)
def test_gripper_closes_after_the_start_and_opens_at_the_goal_when_releasing(task, generated):
    for demo in generated[task]:
        n, switch = demo.n_samples, int(round(GRIPPER_SWITCH_FRACTION * demo.n_samples))
        gripper = demo.gripper
        assert set(np.unique(gripper)) <= {0.0, 1.0}
        assert not gripper[:switch].any() and gripper[switch : n - switch].all()
        end = gripper[n - switch :]
        assert (not end.any()) if RELEASES[task] else end.all()
        # The gripper switches while the hand is still (in the dwell at each end).
        smooth = speeds(low_pass(demo.positions))
        for change in np.flatnonzero(np.diff(gripper)):
            assert smooth[change] < 0.03
