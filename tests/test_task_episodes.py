"""The simulated study tasks: MuJoCo scenes, seeded layouts, the simplified grasp and the scores.

The scripted runs drive the simulated Panda along the bundled canals (disk centres with the
demonstrated orientation), with corrections on the end disks where a task needs them, exactly
as the controller would command it.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

# First: importing canalsa.robots.sim chooses MUJOCO_GL before anything imports mujoco.
pytest.importorskip("canalsa.robots.sim", reason="the simulated tasks need mujoco and mink")
pytest.importorskip("pybullet_data", reason="the simulated Panda comes from pybullet_data")

import matplotlib.image  # noqa: E402
from scipy.spatial.transform import Rotation  # noqa: E402

from canalsa import build_canal  # noqa: E402
from canalsa.control import ControllerConfig  # noqa: E402
from canalsa.errors import ConfigError  # noqa: E402
from canalsa.tasks import TASKS, bundled_demonstrations  # noqa: E402
from canalsa.sim_tasks.episode import PaintingEpisode, TaskEpisode, make_episode  # noqa: E402
from canalsa.tasks.laundry import DRUM, GARMENTS, LaundryRules  # noqa: E402
from canalsa.tasks.movables import GRASP_REACH, Movable, Part  # noqa: E402
from canalsa.tasks.painting import PAINT_BAND, PAINT_COLOURS, SHEET, STROKE_WIDTH, PaintCanvas  # noqa: E402
from canalsa.tasks.relocation import TARGET_ZONES  # noqa: E402
from canalsa.tasks.rules import task_rules  # noqa: E402
from canalsa.tasks.scenes import Rectangle  # noqa: E402

DT = 0.01
SPEED = 0.15

#: How far beyond a disk's boundary a correction comfortably reaches: two thirds of the
#: controller's elastic overshoot (the target slows to a third of its speed there).
CORRECTION_ALLOWANCE = ControllerConfig().overshoot * 2 / 3


@pytest.fixture(scope="module")
def episodes():
    episodes = {task: TaskEpisode.simulated(task) for task in TASKS}
    yield episodes
    for episode in episodes.values():
        episode.robot.close()


@pytest.fixture(scope="module")
def canals():
    return {task: build_canal(bundled_demonstrations(task)) for task in TASKS}


# --- driving the robot ------------------------------------------------------------------------


class Drive:
    """Commands the episode's robot pose by pose and steps the episode; tracks the IK error."""

    def __init__(self, episode: TaskEpisode):
        self.episode = episode
        # The bare arm, not its motion envelope: these tests place the tool pose by pose, exactly
        # (the envelope's smoothing of their sudden starts is tested in test_envelope.py).
        self.robot = episode.robot.robot
        self.worst_error = 0.0

    def to(self, position, orientation, gripper: float, seconds: float = DT):
        for _ in range(max(1, int(round(seconds / DT)))):
            state = self.robot.command(np.asarray(position), np.asarray(orientation), gripper, DT)
            self.episode.step(state, gripper)
        self.worst_error = max(self.worst_error, state.position_error)
        return state

    def line(self, start, end, orientation, gripper: float):
        start, end = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
        steps = max(1, int(np.ceil(np.linalg.norm(end - start) / (SPEED * DT))))
        for t in np.arange(1, steps + 1) / steps:
            state = self.to(start + t * (end - start), orientation, gripper)
        return state

    def canal(self, canal, s0: float, s1: float, gripper: float, offset=(0.0, 0.0, 0.0)):
        steps = max(1, int(np.ceil(abs(s1 - s0) / (SPEED * DT))))
        for s in np.linspace(s0, s1, steps + 1)[1:]:
            disk = canal.disk_at(s)
            state = self.to(np.asarray(disk.center) + offset, disk.orientation, gripper)
        return state


def disk_offset(disk, direction, length: float) -> np.ndarray:
    """A displacement of ``length`` on the disk's plane towards ``direction`` (world)."""
    tangent = np.asarray(disk.tangent)
    in_plane = np.asarray(direction, dtype=float) - np.dot(direction, tangent) * tangent
    return length * in_plane / np.linalg.norm(in_plane)


# --- scenes and layouts -----------------------------------------------------------------------


@pytest.mark.parametrize("task", TASKS)
def test_each_scene_compiles_with_its_objects_at_rest_and_nothing_touching_the_robot(task, episodes):
    episode = episodes[task]
    model = episode.robot.model
    assert {m.name for m in episode.rules.movables} <= {model.body(i).name for i in range(model.nbody)}
    assert "task" in episode.robot.cameras.names
    episode.reset(0)
    assert not episode.robot.data.eq_active[episode._welds].any()
    before, _ = episode.body_poses()
    episode.robot.step(0.5)
    after, _ = episode.body_poses()
    assert np.abs(after - before).max() < 0.002  # the layout is at rest
    data = episode.robot.data
    robot_bodies = {i for i in range(model.nbody) if model.body(i).name.startswith("panda")}
    pairs = [{model.geom_bodyid[c.geom1], model.geom_bodyid[c.geom2]} for c in data.contact[: data.ncon]]
    assert not [pair for pair in pairs if pair & robot_bodies]
    assert episode.score().value == 0.0 and episode.held is None and not episode.done
    colours = {name: pose[3] for name, pose in episode.object_poses().items()}  # what the viewer draws
    assert colours == {m.name: tuple(m.parts[0].rgba[:3]) for m in episode.rules.movables}


def test_the_task_camera_shows_the_scene(episodes):
    image = episodes["laundry"].robot.render("task", 160, 120)
    assert image.shape == (120, 160, 3) and image.std() > 10.0


@pytest.mark.parametrize("task", TASKS)
def test_seeded_resets_are_reproducible_and_differ_across_seeds(task, episodes):
    episode = episodes[task]
    episode.reset(5)
    first = episode.body_poses()
    episode.reset(6)
    other = episode.body_poses()
    episode.reset(5)
    again = episode.body_poses()
    np.testing.assert_allclose(again[0], first[0], atol=1e-12)
    np.testing.assert_allclose(again[1], first[1], atol=1e-12)
    assert np.abs(other[0] - first[0]).max() > 0.001
    episode.robot.step(0.1)
    episode.robot.reset()  # a robot reset alone keeps the episode's layout
    np.testing.assert_allclose(episode.body_poses()[0], first[0], atol=1e-12)


def _inside_points(movable: Movable, position, orientation) -> np.ndarray:
    """A grid of points filling the object, world frame."""
    center, size = movable.bounding_box
    axes = [np.linspace(-0.45, 0.45, 5) * s for s in size]
    local = np.stack(np.meshgrid(*axes), axis=-1).reshape(-1, 3) + center
    local = local[np.min([part.distance(local) for part in movable.parts], axis=0) == 0.0]
    return Rotation.from_quat(orientation).apply(local) + position


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 10**6))
def test_start_layouts_do_not_overlap_and_lie_within_grasp_reach_of_the_start_disk(seed, canals):
    for k, task in enumerate(TASKS):
        rules = task_rules(task)
        positions, orientations = rules.start_poses(np.random.default_rng([seed, k]))
        for i, (a, pa, qa) in enumerate(zip(rules.movables, positions, orientations)):
            for b, pb, qb in list(zip(rules.movables, positions, orientations))[i + 1 :]:
                assert b.distance(_inside_points(a, pa, qa), pb, qb).min() > 0.0, (task, a.name, b.name)
        start = canals[task].disk_at(0.0)
        reach = start.radius + CORRECTION_ALLOWANCE
        radii, angles = np.meshgrid(np.linspace(0.0, reach, 9), np.linspace(0.0, 2 * np.pi, 24, endpoint=False))
        offsets = np.cos(angles.ravel())[:, None] * start.x_axis + np.sin(angles.ravel())[:, None] * start.y_axis
        disk = np.asarray(start.center) + radii.ravel()[:, None] * offsets
        for movable, position, orientation in zip(rules.movables, positions, orientations):
            nearest = movable.distance(disk, position, orientation).min()
            assert nearest <= GRASP_REACH, (task, movable.name, nearest)


# --- the simplified grasp ---------------------------------------------------------------------


def test_closing_away_from_objects_takes_nothing_and_opening_drops_what_is_held(episodes, canals):
    episode, canal = episodes["relocation"], canals["relocation"]
    home = episode.reset(1)
    drive = Drive(episode)
    drive.to(home.position, home.orientation, 1.0, seconds=0.5)
    assert episode.held is None  # closed at home, far from every cube
    drive.to(home.position, home.orientation, 0.0, seconds=0.3)
    episode.approach_start(canal)
    drive.to(canal.disk_at(0.0).center, canal.disk_at(0.0).orientation, 1.0, seconds=0.4)
    held = episode.held
    assert held is not None
    index = [m.name for m in episode.rules.movables].index(held)
    lifted = drive.canal(canal, 0.0, 0.05, 1.0)
    assert episode.body_poses()[0][index][2] > 0.46  # carried up with the hand
    drive.to(lifted.position, lifted.orientation, 0.0, seconds=0.6)
    assert episode.held is None
    assert episode.body_poses()[0][index][2] == pytest.approx(0.42, abs=0.003)  # fell back onto the table


@pytest.mark.parametrize("task", TASKS)
def test_the_rules_see_the_object_poses_on_every_tick_when_they_observe_them(task, episodes, monkeypatch):
    """Painting paints on every tick; the other tasks' rules do not observe, so the poses are not read."""
    episode = episodes[task]
    seen = []
    monkeypatch.setattr(episode.rules, "observe", lambda positions, _orientations, _held: seen.append(positions.copy()))
    state = episode.robot.state()
    for _ in range(3):
        episode.step(state, 0.0)
    assert episode.rules.observes == (task == "painting")
    assert len(seen) == (3 if episode.rules.observes else 0)
    for positions in seen:
        np.testing.assert_array_equal(positions, episode.body_poses()[0])


def test_a_robot_without_the_task_scene_is_refused(episodes):
    with pytest.raises(ConfigError, match="add_to_spec"):
        make_episode("painting").attach(episodes["relocation"].robot)
    with pytest.raises(ConfigError, match="no robot"):
        make_episode("laundry").reset()
    with pytest.raises(ConfigError, match="unknown task"):
        make_episode("juggling")
    assert isinstance(make_episode("painting"), PaintingEpisode)
    assert not hasattr(make_episode("relocation"), "save_png")


# --- relocation -------------------------------------------------------------------------------


def test_relocation_cubes_carried_to_the_target_zones_score(episodes, canals):
    episode, canal = episodes["relocation"], canals["relocation"]
    episode.reset(2)
    drive = Drive(episode)
    start, end = canal.disk_at(0.0), canal.disk_at(canal.length)
    episode.approach_start(canal)
    drive.to(start.center, start.orientation, 1.0, seconds=0.4)
    first = episode.held
    drive.canal(canal, 0.0, canal.length, 1.0)
    assert episode.score().value == 0.0  # a cube in the gripper does not count
    drive.to(end.center, end.orientation, 0.0, seconds=0.8)
    score = episode.score()
    assert score.value == 1.0 and score.details[first] == 1.0

    # Back to the start; a correction of 2 cm towards a side cube takes it.
    drive.canal(canal, canal.length, 0.0, 0.0)
    names = [m.name for m in episode.rules.movables]
    positions, _ = episode.body_poses()
    side = max((k for k, name in enumerate(names) if name != first), key=lambda k: positions[k][0])
    corrected = np.asarray(start.center) + disk_offset(start, positions[side] - start.center, 0.02)
    drive.line(start.center, corrected, start.orientation, 0.0)
    drive.to(corrected, start.orientation, 1.0, seconds=0.4)
    assert episode.held == names[side]
    state = episode.robot.state()
    in_hand = Rotation.from_quat(state.orientation).inv().apply(episode.body_poses()[0][side] - state.position)
    drive.line(corrected, start.center, start.orientation, 1.0)
    # Above the place point (before the last straight stretch down, where the other cube sits),
    # a correction moves the cube's centre over the centre of the +x target zone.
    above = canal.disk_at(canal.length - episode.rules.scene.goal.clearance)
    drive.canal(canal, 0.0, above.s, 1.0)
    zone = np.asarray(TARGET_ZONES[2].center)
    hanging = Rotation.from_quat(end.orientation).apply(in_hand)
    shift = np.r_[zone[:2] - np.asarray(end.center)[:2] - hanging[:2], 0.0]
    assert np.linalg.norm(shift) <= end.radius + CORRECTION_ALLOWANCE
    drive.line(above.center, np.asarray(above.center) + shift, above.orientation, 1.0)
    drive.canal(canal, above.s, canal.length, 1.0, offset=shift)
    placed = np.asarray(end.center) + shift
    drive.to(placed, end.orientation, 0.0, seconds=0.8)
    score = episode.score()
    assert score.value == 2.0 and score.details[names[side]] == 1.0
    assert drive.worst_error < 0.005


# --- painting ---------------------------------------------------------------------------------


def test_painting_brush_paints_where_its_tip_touches_and_the_png_shows_it(episodes, canals, tmp_path):
    episode, canal = episodes["painting"], canals["painting"]
    episode.reset(3)
    drive = Drive(episode)
    start, end = canal.disk_at(0.0), canal.disk_at(canal.length)
    episode.approach_start(canal)
    drive.to(start.center, start.orientation, 1.0, seconds=0.4)
    brush = episode.held
    assert brush is not None and episode.canvas.pixel_counts().sum() == 0
    colour = [m.name for m in episode.rules.movables].index(brush)
    drive.canal(canal, 0.0, canal.length, 1.0)
    drive.line(end.center, np.asarray(end.center) + 0.015 * np.asarray(end.x_axis), end.orientation, 1.0)
    tips = []
    for angle in np.linspace(0.0, 2 * np.pi, 150):
        offset = 0.015 * (np.cos(angle) * np.asarray(end.x_axis) + np.sin(angle) * np.asarray(end.y_axis))
        drive.to(np.asarray(end.center) + offset, end.orientation, 1.0)
        tips.append(episode.body_poses()[0][colour])
    tips = np.array(tips)
    assert np.abs(tips[:, 0] - SHEET.center[0]).max() <= PAINT_BAND
    counts = episode.canvas.pixel_counts()
    assert counts[colour] > 300 and counts.sum() == counts[colour]
    # Every tip position is painted on the canvas (columns run along -y, rows down z).
    canvas = episode.canvas
    half = np.asarray(SHEET.size)[1:] / 2
    columns = ((half[0] - (tips[:, 1] - SHEET.center[1])) / canvas.pixel_size).astype(int)
    rows = ((half[1] - (tips[:, 2] - SHEET.center[2])) / canvas.pixel_size).astype(int)
    assert (canvas.labels[rows, columns] == colour).all()
    score = episode.score()
    assert score.value == 1.0 and score.details[brush] == counts[colour]
    # Pulled straight back from the sheet, the brush paints only until its tip leaves the band.
    state = drive.canal(canal, canal.length, canal.length - 0.05, 1.0, offset=offset)
    away = episode.canvas.pixel_counts().sum()
    assert away - counts.sum() < 0.05 * counts.sum()
    drive.to(state.position, state.orientation, 1.0, seconds=0.3)
    assert SHEET.center[0] - episode.body_poses()[0][colour][0] > PAINT_BAND
    assert episode.canvas.pixel_counts().sum() == away
    counts = episode.canvas.pixel_counts()
    path = episode.save_png(tmp_path / "out" / "painting.png")
    image = matplotlib.image.imread(path)[..., :3]
    assert image.shape[:2] == canvas.labels.shape
    paint = np.asarray(list(PAINT_COLOURS.values())[colour])
    assert (np.abs(image - paint).max(axis=-1) < 0.01).sum() == counts[colour]
    assert drive.worst_error < 0.005


def test_canvas_paints_disks_joins_strokes_and_respects_the_band():
    canvas = PaintCanvas(SHEET, [(1.0, 0.0, 0.0), (0.0, 0.0, 1.0)])
    center = np.asarray(SHEET.center)
    assert not canvas.paint(center - [PAINT_BAND + 0.002, 0.0, 0.0], 0)  # too far in front
    assert canvas.pixel_counts().sum() == 0
    assert canvas.paint(center - [0.002, 0.0, 0.0], 0)
    disk = canvas.pixel_counts()[0]
    expected = np.pi * (STROKE_WIDTH / 2) ** 2 / canvas.pixel_size**2
    assert disk == pytest.approx(expected, rel=0.3)
    # A second touch 5 cm to the robot's left (+y) joins the first with a stroke.
    assert canvas.paint(center + [0.0, 0.05, 0.0], 0)
    stroke = canvas.pixel_counts()[0]
    assert stroke == pytest.approx(expected + 0.05 * STROKE_WIDTH / canvas.pixel_size**2, rel=0.2)
    # Seen from the painted side, +y is on the image's left and +z at the top.
    painted = np.argwhere(canvas.labels == 0)
    assert painted[:, 1].min() < canvas.labels.shape[1] / 2 - 50
    canvas.lift()
    canvas.paint(center + [0.0, -0.05, 0.1], 1)
    canvas.paint(center + [0.0, -0.10, 0.1], 1)
    top_right = np.argwhere(canvas.labels == 1)
    assert top_right[:, 0].max() < canvas.labels.shape[0] / 2 and top_right[:, 1].min() > canvas.labels.shape[1] / 2
    canvas.lift()
    canvas.paint(center + [0.0, 0.1, -0.1], 1)
    before = canvas.pixel_counts()[1]
    canvas.lift()
    canvas.paint(center + [0.0, 0.12, -0.1], 1)  # after a lift: a dab, no stroke between
    assert canvas.pixel_counts()[1] - before == pytest.approx(disk, rel=0.3)
    canvas.clear()
    assert canvas.pixel_counts().sum() == 0 and (canvas.image == 255).all()


@settings(max_examples=40, deadline=None)
@given(
    y=st.floats(-0.14, 0.14), z=st.floats(-0.14, 0.14), depth=st.floats(-0.99 * PAINT_BAND, 0.99 * PAINT_BAND),
)
def test_a_touch_anywhere_on_the_sheet_paints_the_pixel_under_the_tip(y, z, depth):
    sheet = Rectangle("sheet", center=(0.7, 0.0, 0.65), normal=(-1.0, 0.0, 0.0), size=(0.0, 0.3, 0.3))
    canvas = PaintCanvas(sheet, [(0.0, 1.0, 0.0)])
    assert canvas.paint(np.array([0.7 - depth, y, 0.65 + z]), 0)
    row = int((0.15 - z) / canvas.pixel_size)
    column = int((0.15 - y) / canvas.pixel_size)
    assert canvas.labels[row, column] == 0


# --- laundry ----------------------------------------------------------------------------------


def test_laundry_garment_released_in_the_drum_scores_two(episodes, canals):
    episode, canal = episodes["laundry"], canals["laundry"]
    episode.reset(4)
    drive = Drive(episode)
    start, end = canal.disk_at(0.0), canal.disk_at(canal.length)
    episode.approach_start(canal)
    drive.to(start.center, start.orientation, 1.0, seconds=0.4)
    garment = episode.held
    assert garment is not None
    drive.canal(canal, 0.0, canal.length, 1.0)
    assert episode.score().value == 0.0  # held in the drum: not yet placed
    drive.to(end.center, end.orientation, 0.0, seconds=1.0)
    drive.canal(canal, canal.length, canal.length - 0.15, 0.0)  # the hand leaves the drum
    score = episode.score()
    assert score.value == 2.0 and score.details[garment] == 2.0
    index = [m.name for m in episode.rules.movables].index(garment)
    positions, orientations = episode.body_poses()
    assert DRUM.cavity_contains(positions[index][None])[0]
    outline = GARMENTS[index].sample_points(positions[index], orientations[index])
    assert ((outline - DRUM.center) @ DRUM.normal < 0.0).all()  # wholly behind the door
    assert drive.worst_error < 0.005


def test_laundry_points_inside_hanging_at_the_door_and_outside():
    rules = LaundryRules()
    along_y = Rotation.from_euler("x", 90, degrees=True).as_quat()
    door = np.asarray(DRUM.center)
    inward = -np.asarray(DRUM.normal)
    floor = door + [0.0, 0.0, -DRUM.radius + 0.031]  # lying on the drum's floor
    assert rules.points(0, floor + 0.2 * inward, along_y) == 2
    assert rules.points(0, floor + 0.02 * inward, along_y) == 1  # sticks out of the door
    assert rules.points(0, floor - 0.2 * inward, along_y) == 0
    assert rules.points(0, door + [0.0, 0.0, 0.3] + 0.2 * inward, along_y) == 0  # above the drum
    upright = np.array([0.0, 0.0, 0.0, 1.0])
    positions = np.array([floor + 0.2 * inward, floor + 0.02 * inward, floor - 0.3 * inward, floor + 0.25 * inward,
                          door + 0.3 * inward])
    orientations = np.array([along_y, along_y, along_y, along_y, upright])
    score = rules.score(positions, orientations, held=3)
    assert score.value == 2 + 1 + 0 + 0 + 2 and score.maximum == 10.0
    assert score.details[GARMENTS[3].name] == 0.0  # held


# --- shapes -----------------------------------------------------------------------------------


@settings(max_examples=50, deadline=None)
@given(
    shape=st.sampled_from(["box", "cylinder"]),
    face=st.integers(0, 5),
    gap=st.floats(0.0, 0.1),
    angles=st.tuples(*[st.floats(-np.pi, np.pi)] * 3),
)
def test_distance_to_an_object_grows_with_the_gap_off_a_face_in_any_pose(shape, face, gap, angles):
    part = Part(shape, (0.04, 0.04, 0.10), offset=(0.01, 0.0, 0.02))
    movable = Movable("thing", (part,), mass=0.1)
    axis, sign = face // 2, 1.0 - 2.0 * (face % 2)
    local = np.asarray(part.offset) + sign * (part.half[axis] + gap) * np.eye(3)[axis]
    rotation = Rotation.from_euler("xyz", angles)
    position = np.array([0.3, -0.2, 0.5])
    point = position + rotation.apply(local)
    assert movable.distance(point, position, rotation.as_quat()) == pytest.approx(gap, abs=1e-9)
    inside = position + rotation.apply(part.offset)
    assert movable.distance(inside, position, rotation.as_quat()) == 0.0
