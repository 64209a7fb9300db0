"""Kinesthetic demonstrations: the input of every canal.

A :class:`Demonstration` is an immutable, validated record of one demonstrated motion of the
end effector: positions in metres, scalar-last unit quaternions, and optionally the gripper
opening and time stamps. :func:`check_demonstration_set` validates a whole set before a canal
is built from it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from ..errors import DemonstrationError, type_error
from .geometry import make_quaternions_continuous, read_only

__all__ = [
    "Demonstration",
    "IDENTITY_ORIENTATION",
    "MIN_SAMPLES",
    "MAX_DISTANCE_FROM_BASE",
    "MAX_PATH_LENGTH",
    "PATH_LENGTH_SAMPLES",
    "check_demonstration_set",
    "check_finite_rows",
    "check_plausible_scale",
    "trim_still_ends",
]

#: Scalar-last identity quaternion, given to position-only demonstrations.
IDENTITY_ORIENTATION = np.array([0.0, 0.0, 0.0, 1.0])

#: Fewest samples a demonstration may have: the step filter and the splines need a handful.
MIN_SAMPLES = 8

#: Largest coordinate, metres: anything farther from the robot base is not a position in metres
#: (and squaring it could overflow).
MAX_COORDINATE = 1e6

#: A demonstration whose positions span less than this (metres) is "not moving".
MIN_EXTENT = 1e-3

#: Farthest an arm's demonstrated position may be from the robot base, metres: beyond this the
#: positions are not metres (millimetres, centimetres) and building from them would take minutes
#: and gigabytes. Every arm canalsa drives reaches far less.
MAX_DISTANCE_FROM_BASE = 3.0

#: Longest demonstrated path, metres (a demonstration of an arm task is a few metres at most).
MAX_PATH_LENGTH = 20.0

#: The path length is measured on at most this many samples (evenly spread), so that sensor noise
#: of a fast recording (1 kHz) does not add up to a long path.
PATH_LENGTH_SAMPLES = 1000

#: Typical distance of an arm's tool from its base and typical path length of a demonstration,
#: metres: the unit that brings an implausible demonstration nearest to them is suggested.
_TYPICAL_DISTANCE = 0.6
_TYPICAL_PATH_LENGTH = 1.5

#: Units a wrong file may be in, with the factor that converts them to metres.
_UNIT_GUESSES = (("millimetres", 1000.0), ("centimetres", 100.0))

#: Extents of two demonstrations of one task may differ by at most this factor (mm vs m = 1000).
MAX_EXTENT_RATIO = 20.0


def _first_bad_row(values: np.ndarray) -> int:
    bad = ~np.isfinite(values)
    if bad.ndim > 1:
        bad = bad.any(axis=tuple(range(1, bad.ndim)))
    return int(np.flatnonzero(bad)[0])


def check_finite_rows(values: np.ndarray, label: str, fix: str = "Remove or interpolate the broken samples") -> None:
    """Refuse samples that hold NaN or an infinity, naming the first one.

    Parameters
    ----------
    values : ndarray, shape (N, ...)
        One row per sample.
    label : str
        What the rows are, for the message (``"aligned values"``, ``"demonstration 1"``).
    fix : str
        What to do about it.

    Raises
    ------
    DemonstrationError
        At ``"label, sample i"`` for the first row ``i`` with a value that is not finite.
    """
    if not np.isfinite(values).all():
        raise DemonstrationError("value is NaN or infinite", f"{label}, sample {_first_bad_row(values)}", fix)


@dataclass(frozen=True, eq=False)
class Demonstration:
    """One demonstrated motion of the end effector.

    Parameters
    ----------
    positions : ndarray, shape (T, 3)
        End-effector positions in the robot base frame, metres.
    orientations : ndarray, shape (T, 4), optional
        Scalar-last quaternions ``(x, y, z, w)``. Normalised on construction, signs made
        continuous. When omitted, every sample gets :data:`IDENTITY_ORIENTATION` and
        ``orientation_given`` is False.
    gripper : ndarray, shape (T,), optional
        Gripper closure in [0, 1], 0 open and 1 closed.
    times : ndarray, shape (T,), optional
        Time stamps in seconds, strictly increasing.
    source : str
        Where the demonstration came from (file path and index), used in error messages.

    Raises
    ------
    DemonstrationError
        On wrong shapes, too few samples, NaN or inf, zero-norm quaternions, gripper values
        outside [0, 1], non-increasing times, or positions that do not move.
    """

    positions: np.ndarray
    orientations: np.ndarray | None = None
    gripper: np.ndarray | None = None
    times: np.ndarray | None = None
    source: str = "<memory>"
    orientation_given: bool = field(init=False)

    def __post_init__(self) -> None:
        positions = self._checked_positions()
        set_ = object.__setattr__
        set_(self, "positions", read_only(positions))
        set_(self, "orientation_given", self.orientations is not None)
        set_(self, "orientations", read_only(self._checked_orientations(len(positions))))
        if self.gripper is not None:
            set_(self, "gripper", read_only(self._checked_gripper(len(positions))))
        if self.times is not None:
            set_(self, "times", read_only(self._checked_times(len(positions))))

    @property
    def n_samples(self) -> int:
        """Number of samples T."""
        return len(self.positions)

    @property
    def extent(self) -> float:
        """Diagonal of the positions' bounding box, metres."""
        return float(np.linalg.norm(np.ptp(self.positions, axis=0)))

    @property
    def path_length(self) -> float:
        """Length of the polyline through the positions, metres."""
        return float(np.linalg.norm(np.diff(self.positions, axis=0), axis=1).sum())

    def _fail(self, what: str, fix: str, index: int | None = None) -> DemonstrationError:
        where = self.source if index is None else f"{self.source}, sample {index}"
        return DemonstrationError(what, where, fix)

    def _checked_positions(self) -> np.ndarray:
        try:
            positions = np.asarray(self.positions, dtype=float)
        except (TypeError, ValueError) as exc:
            raise self._fail(f"positions are not numbers ({exc})", "Give an (T, 3) array of metres") from None
        if positions.ndim != 2 or positions.shape[1] != 3:
            raise self._fail(
                f"positions have shape {positions.shape}, expected (T, 3)",
                "Give one row per sample with x, y, z in metres",
            )
        if len(positions) < MIN_SAMPLES:
            raise self._fail(
                f"only {len(positions)} samples, at least {MIN_SAMPLES} are needed",
                "Record a longer demonstration or check that the file was read completely",
            )
        if not np.isfinite(positions).all():
            raise self._fail(
                "position is NaN or infinite",
                "Remove or interpolate the broken samples before building a canal",
                _first_bad_row(positions),
            )
        far = np.abs(positions).max(axis=1) > MAX_COORDINATE
        if far.any():
            raise self._fail(
                f"position is more than {MAX_COORDINATE:g} m from the robot base",
                "Positions must be metres in the robot base frame; check the file's units",
                int(np.flatnonzero(far)[0]),
            )
        extent = float(np.linalg.norm(np.ptp(positions, axis=0)))
        if extent < MIN_EXTENT:
            raise self._fail(
                f"the demonstration does not move (it spans {extent * 1000:.3f} mm)",
                "Check that the right topic or columns were recorded",
            )
        return positions

    def _checked_orientations(self, n: int) -> np.ndarray:
        if self.orientations is None:
            return np.tile(IDENTITY_ORIENTATION, (n, 1))
        try:
            quaternions = np.asarray(self.orientations, dtype=float)
        except (TypeError, ValueError) as exc:
            raise self._fail(f"orientations are not numbers ({exc})", "Give an (T, 4) array") from None
        if quaternions.shape != (n, 4):
            raise self._fail(
                f"orientations have shape {quaternions.shape}, expected ({n}, 4)",
                "Give one scalar-last quaternion (x, y, z, w) per position sample",
            )
        if not np.isfinite(quaternions).all():
            raise self._fail(
                "orientation is NaN or infinite",
                "Remove or interpolate the broken samples",
                _first_bad_row(quaternions),
            )
        with np.errstate(over="ignore"):
            norms = np.linalg.norm(quaternions, axis=1)
        if not np.isfinite(norms).all():
            raise self._fail(
                "orientation quaternion is too large to normalise", "Store unit quaternions", _first_bad_row(norms)
            )
        if (norms < 1e-6).any():
            raise self._fail(
                "orientation quaternion has zero norm",
                "A quaternion must describe a rotation; check the column order (x, y, z, w)",
                int(np.flatnonzero(norms < 1e-6)[0]),
            )
        # Leave quaternions that are unit to round-off untouched, so files round-trip exactly.
        already_unit = np.abs(norms - 1.0) <= 4.0 * np.finfo(float).eps
        return make_quaternions_continuous(np.where(already_unit[:, None], quaternions, quaternions / norms[:, None]))

    def _checked_gripper(self, n: int) -> np.ndarray:
        try:
            gripper = np.asarray(self.gripper, dtype=float)
        except (TypeError, ValueError) as exc:
            raise self._fail(f"gripper values are not numbers ({exc})", "Give a (T,) array in [0, 1]") from None
        if gripper.shape != (n,):
            raise self._fail(f"gripper has shape {gripper.shape}, expected ({n},)", "Give one value per sample")
        outside = ~np.isfinite(gripper) | (gripper < 0.0) | (gripper > 1.0)
        if outside.any():
            index = int(np.flatnonzero(outside)[0])
            raise self._fail(
                f"gripper value {gripper[index]!r} is outside [0, 1]",
                "Use 0 for open and 1 for closed",
                index,
            )
        return gripper

    def _checked_times(self, n: int) -> np.ndarray:
        try:
            times = np.asarray(self.times, dtype=float)
        except (TypeError, ValueError) as exc:
            raise self._fail(f"time stamps are not numbers ({exc})", "Give a (T,) array of seconds") from None
        if times.shape != (n,):
            raise self._fail(f"times have shape {times.shape}, expected ({n},)", "Give one time stamp per sample")
        if not np.isfinite(times).all():
            raise self._fail("time stamp is NaN or infinite", "Fix the time column", _first_bad_row(times))
        steps = np.diff(times)
        if (steps <= 0.0).any():
            index = int(np.flatnonzero(steps <= 0.0)[0]) + 1
            raise self._fail(
                "time stamps do not increase",
                "Sort the samples by time and drop duplicates",
                index,
            )
        return times


def check_demonstration_set(demos: Sequence[Demonstration]) -> list[Demonstration]:
    """Check that a set of demonstrations can make one canal.

    Parameters
    ----------
    demos : sequence of Demonstration

    Returns
    -------
    list of Demonstration
        The same demonstrations, as a list.

    Raises
    ------
    DemonstrationError
        With fewer than two demonstrations, one whose scale is implausible for an arm in metres
        (:func:`check_plausible_scale`), or when their extents differ by more than a factor of 20
        (probably one is in millimetres and the other in metres).
    """
    demos = list(demos)
    if len(demos) < 2:
        raise DemonstrationError(
            f"{len(demos)} demonstration(s) given, a canal needs at least 2",
            ", ".join(d.source for d in demos) or None,
            "Record a second demonstration of the same task (the canal's width comes from their spread)",
        )
    for demo in demos:
        if not isinstance(demo, Demonstration):
            raise type_error(
                f"expected Demonstration, got {type(demo).__name__}",
                "check_demonstration_set",
                "Load files with canalsa.load_demonstrations()",
            )
    for demo in demos:
        check_plausible_scale(demo)
    extents = np.array([d.extent for d in demos])
    ratio = extents.max() / extents.min()
    if ratio > MAX_EXTENT_RATIO:
        small, large = demos[int(extents.argmin())], demos[int(extents.argmax())]
        raise DemonstrationError(
            f"demonstrations differ in size by a factor of {ratio:.0f} "
            f"({small.source} spans {extents.min():.4g} m, {large.source} spans {extents.max():.4g} m)",
            fix="Probably one is in millimetres and the other in metres: convert both to metres",
        )
    return demos


def check_plausible_scale(demo: Demonstration) -> None:
    """Refuse a demonstration that cannot be an arm's motion in metres, naming the likely unit.

    A position farther than :data:`MAX_DISTANCE_FROM_BASE` from the robot base, or a path longer
    than :data:`MAX_PATH_LENGTH` (measured through at most :data:`PATH_LENGTH_SAMPLES` samples),
    means the file is not in metres. The check costs one pass over the samples and allocates
    nothing larger than the positions, so a wrong unit is refused at once instead of growing a
    canal of millions of disks.

    Parameters
    ----------
    demo : Demonstration

    Raises
    ------
    DemonstrationError
        One line saying what is implausible and, where millimetres or centimetres fit, which
        factor converts the file to metres (e.g. ``"looks like millimetres: divide by 1000"``).
    """
    distances = np.linalg.norm(demo.positions, axis=1)
    farthest = int(np.argmax(distances))
    if distances[farthest] > MAX_DISTANCE_FROM_BASE:
        raise DemonstrationError(
            f"a position is {distances[farthest]:.4g} m from the robot base, more than an arm "
            f"reaches ({MAX_DISTANCE_FROM_BASE:g} m)",
            f"{demo.source}, sample {farthest}",
            _unit_hint(distances[farthest], MAX_DISTANCE_FROM_BASE, _TYPICAL_DISTANCE),
        )
    step = -(-demo.n_samples // PATH_LENGTH_SAMPLES)  # ceil
    coarse = np.vstack([demo.positions[::step], demo.positions[-1:]])
    length = float(np.linalg.norm(np.diff(coarse, axis=0), axis=1).sum())
    if length > MAX_PATH_LENGTH:
        raise DemonstrationError(
            f"the path is {length:.4g} m long, more than a demonstration of an arm task "
            f"({MAX_PATH_LENGTH:g} m)",
            demo.source,
            _unit_hint(length, MAX_PATH_LENGTH, _TYPICAL_PATH_LENGTH),
        )


def _unit_hint(value: float, limit: float, typical: float) -> str:
    """How to fix a scale: the unit (of :data:`_UNIT_GUESSES`) that brings ``value`` (metres as
    read) within ``limit`` and nearest to ``typical`` (log scale), or a general hint."""
    fitting = [(abs(np.log(value / factor / typical)), unit, factor)
               for unit, factor in _UNIT_GUESSES if value / factor <= limit]  # fmt: skip
    if not fitting:
        return "Positions must be metres in the robot base frame; check the file's units and frame"
    _, unit, factor = min(fitting)
    return f"The positions look like {unit}: divide them by {factor:g} to get metres"


def trim_still_ends(demo: Demonstration, radius: float) -> Demonstration:
    """Drop the samples where the demonstrator holds still at the start and at the end.

    Kinesthetic demonstrations begin and end with a dwell in which only tremor moves the tool.
    Those samples carry no direction, and splines through them curl. The start keeps the last
    sample within ``radius`` of the first one, the end the first sample within ``radius`` of the
    last one.

    Parameters
    ----------
    demo : Demonstration
    radius : float
        Radius of the still zone, metres (a few times the tremor amplitude); 0 keeps everything.

    Returns
    -------
    Demonstration
        The same demonstration, or a shorter one (never fewer than :data:`MIN_SAMPLES` samples).
    """
    positions = demo.positions
    if radius <= 0.0:
        return demo
    moved_from_start = np.linalg.norm(positions - positions[0], axis=1) > radius
    moved_from_end = np.linalg.norm(positions - positions[-1], axis=1) > radius
    if not moved_from_start.any() or not moved_from_end.any():
        return demo
    start = max(int(np.argmax(moved_from_start)) - 1, 0)
    stop = len(positions) - max(int(np.argmax(moved_from_end[::-1])) - 1, 0)
    if stop - start < MIN_SAMPLES:
        return demo
    if start == 0 and stop == len(positions):
        return demo
    return Demonstration(
        positions[start:stop],
        demo.orientations[start:stop] if demo.orientation_given else None,
        None if demo.gripper is None else demo.gripper[start:stop],
        None if demo.times is None else demo.times[start:stop],
        source=demo.source,
    )
