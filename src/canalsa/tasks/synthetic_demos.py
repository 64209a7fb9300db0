"""Synthetic, human-like kinesthetic demonstrations of the study tasks.

Two demonstrations per task are generated from the scene's start and goal targets
(:mod:`canalsa.tasks.scenes`) and shipped as data (``canalsa/data/demos/<task>/demo*.csv``,
written by ``tools/make_task_demos.py``). Each demonstration is built in five steps:

1. **Route.** A straight stretch out of the start target (along ``-approach``, ``clearance``
   long), two cubic Hermite arcs through a mid-path waypoint, and a straight stretch into the goal
   target. The two demonstrations use mid-path waypoints several centimetres apart across the
   route (the canal's width) and end points about a centimetre apart (its narrow ends), except
   where the task's objects spread (painting's sheet, relocation's rows of cubes and zones,
   laundry's pile of garments): there they end as far apart as the objects, as two real
   demonstrations do.
2. **Timing.** Speed along the route is the sum of three overlapping minimum-jerk submovements
   (a slow lift-off creep, the bell-shaped transport, a slow approach creep), modulated by slow
   random irregularity, with a short still dwell at each end. Sampled at :data:`SAMPLE_RATE`.
3. **Tremor.** Band-limited Gaussian noise (:data:`TREMOR_BAND`) of 0.5 to 0.8 mm RMS per axis
   (peaks of 2 to 3 mm) is added to the positions, during the dwells too.
4. **Orientation.** The tool orientation turns smoothly from the start target's to the goal
   target's during the transport (slerp), plus a small per-demonstration tilt and a mid-path
   wobble of a few degrees.
5. **Gripper.** Open for the first 5 % of the samples, then closed; open again for the last
   5 % when the task releases its object at the goal.

Everything is drawn from ``numpy.random.default_rng([seed, task index])``: the same seed gives
bit-identical demonstrations.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from ..core.demos import Demonstration
from ..core.geometry import WORLD_Z, arc_length, normalize
from .scenes import TASKS, Scene, Target, scene

__all__ = ["SAMPLE_RATE", "TREMOR_BAND", "GRIPPER_SWITCH_FRACTION", "generate_demonstrations"]

#: Samples per second of the generated demonstrations.
SAMPLE_RATE = 100.0

#: Frequency band of the simulated physiological tremor, Hz.
TREMOR_BAND = (8.0, 12.0)

#: Fraction of the samples at the start (and, when releasing, at the end) with the gripper open.
GRIPPER_SWITCH_FRACTION = 0.05

_SAMPLES_PER_ARC = 800  # polyline resolution of each Hermite arc of the route
_SAMPLES_PER_STRETCH = 100  # ... and of each straight stretch
_CREEP_SHARE = 0.5  # share of each straight end stretch covered by a slow creep submovement


@dataclass(frozen=True)
class _Route:
    """How the demonstrator moves through a scene.

    via : nominal mid-path waypoint, metres.
    duration : nominal duration of a demonstration, seconds.
    releases : whether the gripper opens again at the goal (the painting brush stays held).
    goal_spread : how far apart the two demonstrations end, metres (smallest, largest). Painting
        ends spread over the sheet, so that the canal's end disk covers the area to paint on.
    start_spread : how far apart they start, metres (smallest, largest).
    start_axis, goal_axis : the horizontal directions along which the starts and the ends
        spread (unit, world); None: a random direction across the approach. Relocation's
        demonstrator picks a different cube of the row and places it on a different zone of the
        row each time (the row runs along x), so both ends of its canal cover the three cubes and
        the three zones, as a canal of two real demonstrations of the task does. Laundry's
        demonstrator (a caregiver) takes a garment from one part of the pile the first time and
        from the opposite part the second (along a diagonal of the square of rolls), so that the
        start disk covers the pile; both put the garment into the same drum.
    """

    via: tuple[float, float, float]
    duration: float
    releases: bool
    goal_spread: tuple[float, float] = (0.008, 0.016)
    start_spread: tuple[float, float] = (0.008, 0.014)
    start_axis: tuple[float, float, float] | None = None
    goal_axis: tuple[float, float, float] | None = None


_ROUTES = {
    "relocation": _Route(via=(0.40, 0.0, 0.68), duration=8.5, releases=True, start_spread=(0.09, 0.11),
                         goal_spread=(0.08, 0.10), start_axis=(1.0, 0.0, 0.0), goal_axis=(1.0, 0.0, 0.0)),
    "painting": _Route(via=(0.50, -0.17, 0.66), duration=7.0, releases=False, goal_spread=(0.08, 0.10)),
    "laundry": _Route(via=(0.50, -0.03, 0.52), duration=9.5, releases=True, start_spread=(0.12, 0.14),
                      start_axis=(math.sqrt(0.5), math.sqrt(0.5), 0.0)),
}


@dataclass(frozen=True)
class _Plan:
    """Everything drawn at random for one demonstration."""

    start: np.ndarray  # (3,) first position, metres
    via: np.ndarray  # (3,) mid-path waypoint, metres
    goal: np.ndarray  # (3,) last position, metres
    duration: float  # seconds
    dwell_start: float  # seconds still at the start
    dwell_end: float  # seconds still at the goal
    tremor_rms: float  # metres per axis
    tilt: np.ndarray  # (3,) constant orientation offset, rotation vector, radians
    wobble: np.ndarray  # (3,) mid-path orientation offset, rotation vector, radians


def generate_demonstrations(task: str, seed: int = 0) -> list[Demonstration]:
    """Generate the two synthetic demonstrations of a study task.

    Pure and deterministic: the same ``task`` and ``seed`` give identical arrays.

    Parameters
    ----------
    task : str
        One of :data:`canalsa.tasks.TASKS`.
    seed : int
        Seed of the random draws. The bundled demonstrations use 0.

    Returns
    -------
    list of Demonstration
        Two demonstrations with positions (T, 3) in metres, scalar-last orientations (T, 4),
        gripper (T,) in {0, 1} and times (T,) at :data:`SAMPLE_RATE`; T differs between them.

    Raises
    ------
    ConfigError
        If ``task`` is not one of :data:`canalsa.tasks.TASKS`.
    """
    task_scene = scene(task)
    route = _ROUTES[task]
    rng = np.random.default_rng([seed, TASKS.index(task)])
    plans = _draw_plans(task_scene, route, rng)
    return [
        _demonstrate(task_scene, route, plan, rng, f"synthetic {task} demonstration {index + 1} (seed {seed})")
        for index, plan in enumerate(plans)
    ]


def _draw_plans(task_scene: Scene, route: _Route, rng: np.random.Generator) -> list[_Plan]:
    """Draw the two demonstrations' plans together, so that their differences (end points,
    mid-path waypoint, tilt) are of controlled size."""
    start_offsets = _paired_offsets(rng, _spread(rng, route.start_axis, task_scene.start.approach), *route.start_spread)
    goal_offsets = _paired_offsets(rng, _spread(rng, route.goal_axis, task_scene.goal.approach), *route.goal_spread)
    via_offsets = _paired_offsets(rng, _spread_direction(rng, task_scene), 0.055, 0.075)
    tilts = _paired_offsets(rng, normalize(rng.normal(size=3)), np.radians(2.0), np.radians(5.0))
    plans = []
    for index in range(2):
        duration = route.duration * (0.92 + 0.16 * index) * rng.uniform(0.97, 1.03)
        plans.append(
            _Plan(
                start=np.asarray(task_scene.start.position) + start_offsets[index],
                via=np.asarray(route.via) + via_offsets[index] + rng.uniform(-0.01, 0.01, 3),
                goal=np.asarray(task_scene.goal.position) + goal_offsets[index],
                duration=duration,
                dwell_start=duration * rng.uniform(0.06, 0.08),
                dwell_end=duration * rng.uniform(0.07, 0.09),
                tremor_rms=rng.uniform(0.0005, 0.0008),
                tilt=tilts[index],
                wobble=np.radians(rng.uniform(3.0, 6.0)) * normalize(rng.normal(size=3)),
            )
        )
    return plans


def _spread_direction(rng: np.random.Generator, task_scene: Scene) -> np.ndarray:
    """Direction in which the two demonstrations separate at mid-path: horizontal across the
    route (``chord x z``), tilted up or down by at most about 27 degrees. Shape (3,)."""
    chord = task_scene.goal.entry - task_scene.start.entry
    across = normalize(np.cross(chord, WORLD_Z))
    return normalize(across + rng.uniform(-0.5, 0.5) * WORLD_Z)


def _spread(rng: np.random.Generator, axis: tuple[float, float, float] | None, approach) -> np.ndarray:
    """Direction in which the two demonstrations' ends separate: ``axis``, else a random
    direction across ``approach`` (drawn in both cases, so that the random stream, and with it
    every other draw, is the same either way). Shape (3,)."""
    across = _direction_across(rng, approach)
    return across if axis is None else np.asarray(axis, dtype=float)


def _direction_across(rng: np.random.Generator, normal) -> np.ndarray:
    """A random unit vector orthogonal to the unit vector ``normal``. Shape (3,)."""
    normal = np.asarray(normal, dtype=float)
    direction = rng.normal(size=3)
    return normalize(direction - np.dot(direction, normal) * normal)


def _paired_offsets(rng: np.random.Generator, direction: np.ndarray, low: float, high: float) -> np.ndarray:
    """Offsets of the two demonstrations from a nominal value along ``direction``: ``low`` to
    ``high`` apart (metres, or radians for rotation vectors), unevenly shared, one on each side.

    Returns
    -------
    ndarray, shape (2, 3)
    """
    separation = rng.uniform(low, high)
    share = rng.uniform(0.35, 0.65)
    return np.array([share * separation * direction, -(1.0 - share) * separation * direction])


def _demonstrate(
    task_scene: Scene, route: _Route, plan: _Plan, rng: np.random.Generator, source: str
) -> Demonstration:
    """Carry out one plan: route, timing, tremor, orientations and gripper."""
    start, goal = task_scene.start, task_scene.goal
    polyline = _route_polyline(plan, start, goal)
    lengths = arc_length(polyline)
    n_samples = int(round(plan.duration * SAMPLE_RATE)) + 1
    times = np.arange(n_samples) / SAMPLE_RATE
    progress = _progress(rng, times, plan, start.clearance, lengths[-1], goal.clearance)
    path = np.column_stack([np.interp(progress, lengths, polyline[:, axis]) for axis in range(3)])
    positions = path + _tremor(rng, n_samples, plan.tremor_rms)
    transport = np.clip((progress - start.clearance) / (lengths[-1] - start.clearance - goal.clearance), 0.0, 1.0)
    orientations = _orientations(start, goal, _smoothstep(transport), plan)
    return Demonstration(
        positions=positions,
        orientations=orientations,
        gripper=_gripper(n_samples, route.releases),
        times=times,
        source=source,
    )


def _route_polyline(plan: _Plan, start: Target, goal: Target) -> np.ndarray:
    """Dense polyline of the route: straight out of the start, two Hermite arcs through the
    waypoint, straight into the goal.

    Returns
    -------
    ndarray, shape (M, 3)
        Points in metres; the straight stretches are exactly along the targets' approach axes.
    """
    leave = -np.asarray(start.approach, dtype=float)
    arrive = np.asarray(goal.approach, dtype=float)
    lift = plan.start + start.clearance * leave
    entry = plan.goal - goal.clearance * arrive
    through = normalize(entry - lift)
    pieces = [
        _straight(plan.start, lift),
        _hermite(lift, leave, plan.via, through),
        _hermite(plan.via, through, entry, arrive),
        _straight(entry, plan.goal),
    ]
    return np.concatenate([pieces[0]] + [piece[1:] for piece in pieces[1:]])


def _straight(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Points from ``a`` to ``b`` on a line, shape (_SAMPLES_PER_STRETCH, 3)."""
    u = np.linspace(0.0, 1.0, _SAMPLES_PER_STRETCH)[:, None]
    return (1.0 - u) * a + u * b


def _hermite(p0: np.ndarray, d0: np.ndarray, p1: np.ndarray, d1: np.ndarray) -> np.ndarray:
    """Cubic Hermite arc from ``p0`` leaving along unit ``d0`` to ``p1`` arriving along unit
    ``d1``; both tangents scaled by the chord length. Returns shape (_SAMPLES_PER_ARC, 3)."""
    chord = float(np.linalg.norm(p1 - p0))
    u = np.linspace(0.0, 1.0, _SAMPLES_PER_ARC)[:, None]
    h00 = 2 * u**3 - 3 * u**2 + 1
    h10 = u**3 - 2 * u**2 + u
    h01 = -2 * u**3 + 3 * u**2
    h11 = u**3 - u**2
    return h00 * p0 + h10 * chord * d0 + h01 * p1 + h11 * chord * d1


def _progress(
    rng: np.random.Generator, times: np.ndarray, plan: _Plan, depart: float, length: float, approach: float
) -> np.ndarray:
    """Arc length reached at each time, metres.

    A dwell at each end; in between, a minimum-jerk transport bell overlapped by two slow
    minimum-jerk creeps over half of each straight stretch (``depart`` and ``approach`` metres
    long): a cautious lift-off and a slow final approach. Slow random irregularity modulates the
    speed.

    Returns
    -------
    ndarray, shape (T,)
        Non-decreasing, 0 during the first dwell and ``length`` during the last.
    """
    begin, end = plan.dwell_start, plan.duration - plan.dwell_end
    depart_creep, approach_creep = _CREEP_SHARE * depart, _CREEP_SHARE * approach
    depart_time = 1.0 + 4.0 * depart
    approach_time = 1.2 + 5.0 * approach
    transport_begin = begin + 0.5 * depart_time
    transport_time = end - 0.5 * approach_time - transport_begin
    speed = (
        _minimum_jerk_speed(times, begin, depart_time, depart_creep)
        + _minimum_jerk_speed(times, transport_begin, transport_time, length - depart_creep - approach_creep)
        + _minimum_jerk_speed(times, end - approach_time, approach_time, approach_creep)
    )
    irregularity = 1.0 + 0.12 * _band_noise(rng, times.shape, 0.0, 1.0)
    speed = speed * np.clip(irregularity, 0.3, None)
    reached = np.concatenate(([0.0], np.cumsum((speed[1:] + speed[:-1]) / 2 * np.diff(times))))
    return reached * (length / reached[-1])


def _minimum_jerk_speed(times: np.ndarray, begin: float, duration: float, distance: float) -> np.ndarray:
    """Speed of a minimum-jerk movement over ``distance`` metres starting at ``begin`` and lasting
    ``duration`` seconds; zero outside. Shape (T,), m/s."""
    u = np.clip((times - begin) / duration, 0.0, 1.0)
    return distance / duration * 30.0 * u**2 * (1.0 - u) ** 2


def _band_noise(rng: np.random.Generator, shape: tuple[int, ...], low: float, high: float) -> np.ndarray:
    """Zero-mean Gaussian noise with its spectrum cut to [low, high] Hz, unit standard deviation
    per column.

    Parameters
    ----------
    shape : tuple of int
        ``(n,)`` or ``(n, axes)``; samples along the first axis at :data:`SAMPLE_RATE`.

    Returns
    -------
    ndarray, shape ``shape``
    """
    spectrum = np.fft.rfft(rng.normal(size=shape), axis=0)
    frequencies = np.fft.rfftfreq(shape[0], d=1.0 / SAMPLE_RATE)
    outside = (frequencies == 0.0) | (frequencies < low) | (frequencies > high)
    spectrum[outside] = 0.0
    noise = np.fft.irfft(spectrum, n=shape[0], axis=0)
    return noise / noise.std(axis=0)


def _tremor(rng: np.random.Generator, n: int, rms: float) -> np.ndarray:
    """Physiological tremor: noise in :data:`TREMOR_BAND` with a slowly varying amplitude,
    ``rms`` metres per axis on average. Shape (n, 3)."""
    band = _band_noise(rng, (n, 3), *TREMOR_BAND)
    envelope = 1.0 + 0.25 * _band_noise(rng, (n,), 0.0, 0.5)
    return rms * band * np.clip(envelope, 0.5, 1.5)[:, None]


def _smoothstep(u: np.ndarray) -> np.ndarray:
    return u * u * (3.0 - 2.0 * u)


def _orientations(start: Target, goal: Target, weight: np.ndarray, plan: _Plan) -> np.ndarray:
    """Tool orientations: slerp from the start target's to the goal target's by ``weight``
    (shape (T,), 0 to 1), then a constant tilt and a wobble peaking mid-way, both world-frame.

    Returns
    -------
    ndarray, shape (T, 4)
        Scalar-last quaternions.
    """
    ends = Rotation.from_quat([start.orientation, goal.orientation])
    nominal = Slerp([0.0, 1.0], ends)(weight)
    offsets = plan.tilt + np.sin(np.pi * weight)[:, None] * plan.wobble
    return (Rotation.from_rotvec(offsets) * nominal).as_quat()


def _gripper(n: int, releases: bool) -> np.ndarray:
    """Gripper closure per sample: open (0) for the first :data:`GRIPPER_SWITCH_FRACTION` of the
    samples, closed (1) after, open again for the last fraction if ``releases``. Shape (n,)."""
    switch = int(round(GRIPPER_SWITCH_FRACTION * n))
    gripper = np.ones(n)
    gripper[:switch] = 0.0
    if releases:
        gripper[n - switch :] = 0.0
    return gripper
