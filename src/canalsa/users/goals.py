"""What a simulated participant wants: goals for the tool or the held object, and task plans.

The robot follows the canal's directrix by itself; a participant corrects it because what they
want differs from the directrix: the object to pick lies a few centimetres beside the
demonstrated grasp point, a free target zone is beside the demonstrated place point, a stroke
of their drawing is somewhere on the sheet. A :class:`Goal` says which point (the tool, or the
object in the gripper) should reach which target (a fixed point, or where an object is now).

A :class:`TaskPlan` is the participant's intention for a whole task: a sequence of **cycles**,
each a sequence of steps:

* :class:`Press` -- decide and press buttons (``start``, ``reverse``, ``gripper_toggle``);
* :class:`Travel` -- let the robot run to an end of the canal, lining the tool up with the next
  goal over the last centimetres (:attr:`Participant.prepare_distance`);
* :class:`Reach` -- correct until a goal is reached (one of several options: the nearest unused);
* :class:`Grasp` -- reach an object, close the gripper, check it is held (retry, or give up the
  cycle);
* :class:`Release` -- reach a place, open the gripper;
* :class:`Wait` -- watch for a while (objects settle).

Plans are derived from the task's scene and the episode's randomised start layout
(:func:`task_plan`). The painting participant also has an **intended drawing**
(:func:`intended_drawing`): one short stroke per brush, on the sheet within reach of the
canal's end; :func:`intended_labels` rasterises it the way the paint canvas paints.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..core.canal import Canal
from ..errors import ConfigError
from ..core.geometry import WORLD_Y, WORLD_Z
from ..tasks import laundry, painting, relocation
from ..tasks.scenes import check_task
from .participant import Participant

__all__ = [
    "Goal",
    "Press",
    "Travel",
    "Reach",
    "Grasp",
    "Release",
    "Wait",
    "Step",
    "Stroke",
    "TaskPlan",
    "SETTLE_TIME",
    "DRUM_SLACK",
    "reach_plan",
    "relocation_plan",
    "painting_plan",
    "laundry_plan",
    "intended_drawing",
    "intended_labels",
    "task_plan",
]

#: Time the participant watches after the last release, so that the object comes to rest, s.
SETTLE_TIME = 1.0

#: Extra tolerance of the drum goal, m: a garment anywhere this close to the drum's axis is well in.
DRUM_SLACK = 0.03


@dataclass(frozen=True)
class Goal:
    """Where the participant wants a point to be.

    Attributes
    ----------
    name : str
        For people and logs: ``"red_cube"``, ``"target_1"``, ``"stroke 0 end"``.
    target : tuple of 3 float, optional
        A fixed world point, metres.
    target_object : int, optional
        Or: the current position of this object (index into the task's objects).
    carried : bool
        True: the object in the gripper should reach the target (the tool, if nothing is held);
        False: the tool should.
    slack : float
        Distance from the target that is good enough beyond the participant's own tolerance, m.
    """

    name: str
    target: tuple[float, float, float] | None = None
    target_object: int | None = None
    carried: bool = False
    slack: float = 0.0

    def __post_init__(self) -> None:
        if (self.target is None) == (self.target_object is None):
            raise ConfigError(f"goal {self.name!r} needs exactly one of target and target_object", "Goal")
        if self.target is not None:
            target = tuple(float(v) for v in self.target)
            if len(target) != 3 or not np.all(np.isfinite(target)):
                raise ConfigError(f"goal {self.name!r}: target {self.target!r} is not a finite 3-D point", "Goal")
            object.__setattr__(self, "target", target)
        if not self.slack >= 0.0:
            raise ConfigError(f"goal {self.name!r}: slack {self.slack!r} is negative", "Goal")


@dataclass(frozen=True)
class Press:
    """Decide (the participant's decision time), then press these actions together for one tick."""

    actions: tuple[str, ...]


@dataclass(frozen=True)
class Travel:
    """Let the robot run to the ``"far"`` end or the ``"start"`` of the canal.

    With ``prepare``, the participant lines up with the goal of the next reach of the plan (on the way back, the
    next cycle's first: the next object to grasp) when
    the tool is within their ``prepare_distance`` of the end. If the robot heads the wrong way,
    the participant presses ``reverse``.
    """

    end: str
    prepare: bool = True

    def __post_init__(self) -> None:
        if self.end not in ("far", "start"):
            raise ConfigError(f"travel end {self.end!r} is not 'far' or 'start'", "Travel")


@dataclass(frozen=True, eq=False)
class Reach:
    """Correct until one goal is reached: the nearest of ``options`` not yet used in ``pool``.

    Options of a pool are used once in a plan (a cube is picked once, a zone is filled once);
    without a pool every option stays available.
    """

    options: tuple[Goal, ...]
    pool: str | None = None

    def __post_init__(self) -> None:
        if not self.options:
            raise ConfigError("a reach step needs at least one goal", "Reach")


@dataclass(frozen=True, eq=False)
class Grasp:
    """Reach an object, close the gripper, check that the intended object is held.

    On a failed grasp the participant opens the gripper and tries again, more precisely, up to
    ``attempts`` times; then they give up the rest of the cycle.
    """

    reach: Reach
    attempts: int = 3


@dataclass(frozen=True, eq=False)
class Release:
    """Reach a place with the held object and open the gripper."""

    reach: Reach


@dataclass(frozen=True)
class Wait:
    """Watch for ``seconds`` without touching anything."""

    seconds: float


Step = Press | Travel | Reach | Grasp | Release | Wait


@dataclass(frozen=True)
class Stroke:
    """One stroke of an intended drawing: a straight line on the sheet in one colour.

    Attributes
    ----------
    colour : int
        Index of the brush (and of its paint colour).
    start, end : tuple of 3 float
        End points on the sheet's plane, world frame, metres.
    """

    colour: int
    start: tuple[float, float, float]
    end: tuple[float, float, float]


@dataclass(frozen=True)
class TaskPlan:
    """A participant's intention for a whole task.

    Attributes
    ----------
    task : str
        The task's name (or ``"reach"`` for a plain sequence of targets).
    cycles : tuple of tuple of Step
        Done in order; a failed :class:`Grasp` skips the rest of its cycle.
    drawing : tuple of Stroke
        The intended drawing (painting only).
    """

    task: str
    cycles: tuple[tuple[Step, ...], ...]
    drawing: tuple[Stroke, ...] = field(default=())


#: Press start and reverse together: from idle at the start, the robot holds at the start end,
#: where corrections act (in idle the stick is ignored; released, a running robot advances).
_HOLD_AT_START = Press(("start", "reverse"))


def reach_plan(targets: np.ndarray, slack: float = 0.0) -> TaskPlan:
    """Hold at the start of the canal and bring the tool to each target in turn.

    Parameters
    ----------
    targets : ndarray, shape (K, 3)
        World points, metres; only their component in the start disk's plane can be reached.
    slack : float
        Extra tolerance of every target, m.
    """
    points = np.atleast_2d(np.asarray(targets, dtype=float))
    steps = tuple(Reach((Goal(f"target {k}", target=tuple(p), slack=slack),)) for k, p in enumerate(points))
    return TaskPlan("reach", ((_HOLD_AT_START,), steps))


def _pick_and_place(task: str, objects: int, pick: Reach, place: Reach) -> TaskPlan:
    """One cycle per object: grasp at the start, travel, release at the far end, travel back."""
    transport = (Grasp(pick), Press(("reverse",)), Travel("far"), Release(place))
    back = (Press(("reverse",)), Travel("start"))
    cycles = [transport + back for _ in range(objects - 1)] + [transport + (Wait(SETTLE_TIME),)]
    return TaskPlan(task, ((_HOLD_AT_START,), *cycles))


def relocation_plan(object_positions: np.ndarray) -> TaskPlan:
    """Pick each cube (the nearest left first) and put it on the nearest free target zone.

    Parameters
    ----------
    object_positions : ndarray, shape (N, 3)
        The cubes' start positions (the episode's layout), metres.
    """
    count = len(object_positions)
    pick = Reach(tuple(Goal(relocation.CUBES[j].name, target_object=j) for j in range(count)), pool="objects")
    lift = relocation.CUBE_EDGE / 2
    zones = tuple(
        Goal(zone.name, target=(zone.center[0], zone.center[1], zone.center[2] + lift), carried=True)
        for zone in relocation.TARGET_ZONES
    )
    return _pick_and_place("relocation", count, pick, Reach(zones, pool="zones"))


def laundry_plan(object_positions: np.ndarray) -> TaskPlan:
    """Pick each garment (the nearest left first) and put it into the drum, near its axis.

    Parameters
    ----------
    object_positions : ndarray, shape (N, 3)
        The garments' start positions, metres.
    """
    count = len(object_positions)
    pick = Reach(tuple(Goal(laundry.GARMENTS[j].name, target_object=j) for j in range(count)), pool="objects")
    drum = laundry.DRUM
    inside = np.asarray(drum.center) - 0.5 * drum.depth * np.asarray(drum.normal)
    place = Reach((Goal("drum", target=tuple(inside), carried=True, slack=DRUM_SLACK),))
    return _pick_and_place("laundry", count, pick, place)


def intended_drawing(rng: np.random.Generator, center: np.ndarray, strokes: int = 3) -> tuple[Stroke, ...]:
    """A participant's intended drawing: parallel strokes, one per colour, around ``center``.

    The strokes are stacked across their direction, ``spacing`` apart, the whole drawing turned
    by a random angle; all of it lies within about 2 cm of ``center``, which is within reach of
    the canal's end disk.

    Parameters
    ----------
    rng : numpy.random.Generator
        The participant's generator.
    center : ndarray, shape (3,)
        Centre of the drawing on the sheet's plane, metres.
    strokes : int
        Number of strokes (colours 0 .. strokes - 1, top to bottom).

    Returns
    -------
    tuple of Stroke
    """
    angle = rng.uniform(-np.pi / 6, np.pi / 6)
    spacing = rng.uniform(0.010, 0.013)
    along = np.cos(angle) * WORLD_Y + np.sin(angle) * WORLD_Z
    across = -np.sin(angle) * WORLD_Y + np.cos(angle) * WORLD_Z
    drawing = []
    for k in range(strokes):
        length = rng.uniform(0.016, 0.024)
        middle = np.asarray(center, dtype=float) + ((strokes - 1) / 2 - k) * spacing * across
        middle = middle + rng.uniform(-0.002, 0.002) * along
        drawing.append(Stroke(k, tuple(middle - 0.5 * length * along), tuple(middle + 0.5 * length * along)))
    return tuple(drawing)


def intended_labels(drawing: tuple[Stroke, ...]) -> np.ndarray:
    """The intended drawing rasterised like the painting: colour index per pixel, -1 blank.

    Returns
    -------
    ndarray of int8, shape (H, W)
        The same raster as :attr:`canalsa.tasks.painting.PaintCanvas.labels` of the task's sheet.
    """
    canvas = painting.PaintCanvas(painting.SHEET, list(painting.PAINT_COLOURS.values()))
    for stroke in drawing:
        canvas.lift()
        canvas.paint(np.asarray(stroke.start), stroke.colour)
        canvas.paint(np.asarray(stroke.end), stroke.colour)
    canvas.lift()
    return canvas.labels.copy()


def painting_plan(object_positions: np.ndarray, canal: Canal, rng: np.random.Generator) -> TaskPlan:
    """Paint one stroke of the intended drawing with each brush, nearest brush first.

    Each cycle: grasp the brush, travel to the board, bring the tip to the stroke's start and
    draw to its end, travel back and put the brush back into its pot.

    Parameters
    ----------
    object_positions : ndarray, shape (3, 3)
        The brushes' start positions (their tips, in the pots), metres.
    canal : Canal
        The painting canal; the drawing is centred where its end meets the sheet.
    rng : numpy.random.Generator
        The participant's generator (the drawing).
    """
    positions = np.asarray(object_positions, dtype=float)
    sheet_x = painting.SHEET.center[0]
    end = canal.centers[-1]
    drawing = intended_drawing(rng, np.array([sheet_x, end[1], end[2]]), strokes=len(positions))
    order = np.argsort(np.linalg.norm(positions[:, :2] - canal.centers[0][:2], axis=1), kind="stable")
    cycles = [(_HOLD_AT_START,)]
    for n, j in enumerate(order):
        brush = painting.BRUSHES[j].name
        stroke = drawing[j]
        cycle = [
            Grasp(Reach((Goal(brush, target_object=int(j)),))),
            Press(("reverse",)),
            Travel("far"),
            Reach((Goal(f"stroke {j} start", target=stroke.start, carried=True),)),
            Reach((Goal(f"stroke {j} end", target=stroke.end, carried=True),)),
        ]
        if n < len(order) - 1:
            pot = Goal(f"pot of {brush}", target=tuple(positions[j]), carried=True)
            cycle += [Press(("reverse",)), Travel("start"), Release(Reach((pot,)))]
        cycles.append(tuple(cycle))
    return TaskPlan("painting", tuple(cycles), drawing)


def task_plan(task: str, canal: Canal, object_positions: np.ndarray, participant: Participant) -> TaskPlan:
    """The plan of a study task for one participant and one start layout.

    Parameters
    ----------
    task : str
        One of :data:`canalsa.tasks.TASKS`.
    canal : Canal
        The task's canal.
    object_positions : ndarray, shape (N, 3)
        The objects' start positions (after the episode's reset), metres.
    participant : Participant
        Whose plan it is (the painting's intended drawing is theirs).

    Raises
    ------
    ConfigError
        For an unknown task.
    """
    task = check_task(task)
    if task == "relocation":
        return relocation_plan(object_positions)
    if task == "laundry":
        return laundry_plan(object_positions)
    return painting_plan(object_positions, canal, participant.rng(1))
