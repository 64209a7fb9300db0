"""Mapping quality without users: does each stick axis move the robot where the user expects?

For a canal and a :class:`~canalsa.core.mapping.ViewFrame`, on every stored disk, in order:

* the **expectation**: stick right should move the robot to the view's right; stick forward
  should move it away from the user (the view's forward) on a near-horizontal disk and up on a
  near-vertical one. A disk is near-vertical when the angle between its tangent and world z is
  in :data:`~canalsa.core.disk_kinds.VERTICAL_BAND` = (pi/3, 2pi/3), the paper's classification (without hysteresis: it
  is the user's expectation, not a mapping).
* what each mapping **produces**: the world direction of full stick right and full stick
  forward, ``axes.displacement(1, 0)`` and ``axes.displacement(0, 1)``. Each mapping is reset,
  then run along the canal from the first disk to the last, as the controller meets the disks
  (:class:`~canalsa.core.mapping.DynamicMapping` keeps hysteresis state from disk to disk).

The robot can only move in the disk plane, so the main error is the angle between the produced
direction and the expectation **projected on the disk plane** (the best achievable direction);
the raw angle to the unprojected expectation is reported too. Where an expectation is within
5 degrees of the disk normal (:data:`~canalsa.core.disk_kinds.MIN_PROJECTION`), no in-plane direction serves it better
than another: the disk is flagged ``degenerate`` for that stick axis and the raw angle is used
as the projected one. ``docs/study.md`` explains the measures.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..core.canal import Canal
from ..core.disk_kinds import MIN_PROJECTION, near_vertical
from ..errors import ConfigError, type_error
from ..core.geometry import WORLD_Z, angle_between, normalize, project_onto_plane, read_only
from ..core.mapping import MAPPING_NAMES, InputMapping, ViewFrame, mapping_from_name

__all__ = [
    "WITHIN_ANGLE",
    "JUMP_ANGLE",
    "MEANING_MARGIN",
    "DEAD_NORM",
    "DUPLICATE_COSINE",
    "MEANINGS",
    "AngleSummary",
    "MappingAgreement",
    "AgreementReport",
    "expected_directions",
    "agreement_report",
]

#: A produced direction within this angle (radians) of the expectation counts as aligned.
WITHIN_ANGLE = math.pi / 4.0

#: A produced direction that turns by more than this (radians) from one disk to the next jumps.
JUMP_ANGLE = math.radians(60.0)

#: How much closer (radians) a produced direction must be to another of the user's six
#: directions than to its current one before its meaning changes (hysteresis).
MEANING_MARGIN = math.radians(20.0)

#: Displacements shorter than this (unit-free, per unit stick) are dead: the stick does nothing.
DEAD_NORM = 1e-6

#: ``|cos|`` above which stick right and stick forward drive the same line: duplicated.
DUPLICATE_COSINE = 0.99

#: Names of the user's six directions, in the order of :func:`_meaning_directions`.
MEANINGS = ("right", "left", "forward", "back", "up", "down")

#: Error assigned to a dead direction: it makes no progress, like a perpendicular one.
_DEAD_ERROR = math.pi / 2.0


@dataclass(frozen=True)
class AngleSummary:
    """Distribution of an angle error over the disks of a canal, radians.

    Attributes
    ----------
    mean, median, p90, max : float
        Mean, median, 90th percentile (linear interpolation) and largest error, radians.
    within_45 : float
        Share of disks, in [0, 1], whose error is at most :data:`WITHIN_ANGLE` (45 degrees).
    """

    mean: float
    median: float
    p90: float
    max: float
    within_45: float

    @classmethod
    def of(cls, errors: np.ndarray) -> AngleSummary:
        """Summarise ``errors`` (shape (N,), radians, N >= 1)."""
        errors = np.asarray(errors, dtype=float)
        return cls(
            mean=float(errors.mean()),
            median=float(np.median(errors)),
            p90=float(np.percentile(errors, 90.0)),
            max=float(errors.max()),
            within_45=float(np.mean(errors <= WITHIN_ANGLE + 1e-12)),
        )


@dataclass(frozen=True, eq=False)
class MappingAgreement:
    """How one mapping's stick directions compare with the user's expectation along a canal.

    Attributes
    ----------
    name : str
        The mapping's name (``mapping.name``).
    right, forward : ndarray, shape (N, 3)
        World direction of full stick right and full stick forward on each disk (unit, or
        zero where dead).
    cases : tuple of str
        ``MappedAxes.case`` on each disk.
    right_error, forward_error : ndarray, shape (N,)
        Angle, radians in [0, pi], between the produced direction and the expectation
        projected on the disk plane (the raw angle on degenerate disks, pi/2 where dead).
    right_raw_error, forward_raw_error : ndarray, shape (N,)
        Angle between the produced direction and the unprojected expectation.
    right_meaning, forward_meaning : tuple of str
        What the stick axis does in the user's terms on each disk: the nearest of
        :data:`MEANINGS`, changed only when another is :data:`MEANING_MARGIN` closer;
        ``"none"`` where dead.
    dead : ndarray of bool, shape (N,)
        Disks where a stick axis produces (almost) no motion.
    duplicated : ndarray of bool, shape (N,)
        Disks where stick right and stick forward drive the same line (``|cos| > 0.99``).
    jumps : ndarray of bool, shape (N,)
        Disks where the stick-right direction turned by more than :data:`JUMP_ANGLE` from the
        previous disk (False on the first disk).
    case_changes : ndarray of bool, shape (N,)
        Disks whose case differs from the previous disk's.
    """

    name: str
    right: np.ndarray
    forward: np.ndarray
    cases: tuple[str, ...]
    right_error: np.ndarray
    forward_error: np.ndarray
    right_raw_error: np.ndarray
    forward_raw_error: np.ndarray
    right_meaning: tuple[str, ...]
    forward_meaning: tuple[str, ...]
    dead: np.ndarray
    duplicated: np.ndarray
    jumps: np.ndarray
    case_changes: np.ndarray

    @property
    def right_summary(self) -> AngleSummary:
        """Distribution of :attr:`right_error` (projected expectation)."""
        return AngleSummary.of(self.right_error)

    @property
    def forward_summary(self) -> AngleSummary:
        """Distribution of :attr:`forward_error` (projected expectation)."""
        return AngleSummary.of(self.forward_error)

    @property
    def right_raw_summary(self) -> AngleSummary:
        """Distribution of :attr:`right_raw_error`."""
        return AngleSummary.of(self.right_raw_error)

    @property
    def forward_raw_summary(self) -> AngleSummary:
        """Distribution of :attr:`forward_raw_error`."""
        return AngleSummary.of(self.forward_raw_error)

    @property
    def both_within_45(self) -> float:
        """Share of disks where both stick axes are within 45 degrees of the projected expectation."""
        limit = WITHIN_ANGLE + 1e-12
        return float(np.mean((self.right_error <= limit) & (self.forward_error <= limit)))

    @property
    def mapping_changes(self) -> int:
        """Disks where what stick right does changes: a jump of its direction or a case change."""
        return int(np.count_nonzero(self.jumps | self.case_changes))

    @property
    def right_meaning_changes(self) -> int:
        """How often the meaning of stick right (in the user's terms) changes along the canal."""
        return _count_changes(self.right_meaning)

    @property
    def forward_meaning_changes(self) -> int:
        """How often the meaning of stick forward changes along the canal."""
        return _count_changes(self.forward_meaning)

    @property
    def n_dead(self) -> int:
        """Number of disks with a dead stick axis."""
        return int(np.count_nonzero(self.dead))

    @property
    def n_duplicated(self) -> int:
        """Number of disks where both stick axes drive the same line."""
        return int(np.count_nonzero(self.duplicated))


@dataclass(frozen=True, eq=False)
class AgreementReport:
    """Expectation and every mapping's stick directions on each disk of a canal.

    Attributes
    ----------
    view : ViewFrame
        The user's view frame.
    s : ndarray, shape (N,)
        Arc length of each disk, metres.
    vertical : ndarray of bool, shape (N,)
        Near-vertical disks (tangent at an angle in :data:`~canalsa.core.disk_kinds.VERTICAL_BAND` from world z).
    expected_right, expected_forward : ndarray, shape (N, 3)
        The user's expectation, unit: the view's right; the view's forward or world up.
    achievable_right, achievable_forward : ndarray, shape (N, 3)
        The expectation projected on the disk plane and normalised (the raw expectation on
        degenerate disks).
    right_degenerate, forward_degenerate : ndarray of bool, shape (N,)
        Disks whose expectation is within 5 degrees of the disk normal.
    mappings : tuple of MappingAgreement
        One per mapping, in the order asked.
    """

    view: ViewFrame
    s: np.ndarray
    vertical: np.ndarray
    expected_right: np.ndarray
    expected_forward: np.ndarray
    achievable_right: np.ndarray
    achievable_forward: np.ndarray
    right_degenerate: np.ndarray
    forward_degenerate: np.ndarray
    mappings: tuple[MappingAgreement, ...]

    def __getitem__(self, name: str) -> MappingAgreement:
        """The result of the mapping called ``name``."""
        for result in self.mappings:
            if result.name == name:
                return result
        raise KeyError(f"no mapping {name!r} in this report (it has {[m.name for m in self.mappings]})")

    @property
    def n_disks(self) -> int:
        """Number of disks N."""
        return len(self.s)

    def summary_rows(self) -> list[dict[str, float | int | str]]:
        """One plain row per mapping: angles in degrees, shares in [0, 1], counts.

        Keys: ``mapping``, ``right_mean``, ``right_median``, ``right_p90``, ``right_max``,
        ``right_within_45``, the same for ``forward``, ``right_raw_mean``,
        ``forward_raw_mean``, ``both_within_45``, ``mapping_changes``, ``right_meaning_changes``,
        ``forward_meaning_changes``, ``dead``, ``duplicated``.
        """
        rows = []
        for result in self.mappings:
            row: dict[str, float | int | str] = {"mapping": result.name}
            for axis, summary in (("right", result.right_summary), ("forward", result.forward_summary)):
                row[f"{axis}_mean"] = math.degrees(summary.mean)
                row[f"{axis}_median"] = math.degrees(summary.median)
                row[f"{axis}_p90"] = math.degrees(summary.p90)
                row[f"{axis}_max"] = math.degrees(summary.max)
                row[f"{axis}_within_45"] = summary.within_45
            row["right_raw_mean"] = math.degrees(result.right_raw_summary.mean)
            row["forward_raw_mean"] = math.degrees(result.forward_raw_summary.mean)
            row["both_within_45"] = result.both_within_45
            row["mapping_changes"] = result.mapping_changes
            row["right_meaning_changes"] = result.right_meaning_changes
            row["forward_meaning_changes"] = result.forward_meaning_changes
            row["dead"] = result.n_dead
            row["duplicated"] = result.n_duplicated
            rows.append(row)
        return rows


def expected_directions(canal: Canal, view: ViewFrame) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """What the user expects each stick axis to do on every disk of ``canal``.

    Parameters
    ----------
    canal : Canal
    view : ViewFrame

    Returns
    -------
    vertical : ndarray of bool, shape (N,)
        Near-vertical disks (tangent at an angle in :data:`~canalsa.core.disk_kinds.VERTICAL_BAND` from world z).
    right : ndarray, shape (N, 3)
        The view's right on every disk.
    forward : ndarray, shape (N, 3)
        World up on near-vertical disks, the view's forward on the others.
    """
    vertical = near_vertical(canal.tangents[:, 2])
    n = canal.n_disks
    right = np.tile(np.asarray(view.right, dtype=float), (n, 1))
    forward = np.where(vertical[:, None], WORLD_Z, np.asarray(view.forward, dtype=float))
    return vertical, right, forward


def agreement_report(
    canal: Canal,
    view: ViewFrame,
    mappings: Sequence[str | InputMapping] = MAPPING_NAMES,
) -> AgreementReport:
    """Compare each mapping's stick directions with the user's expectation on every disk.

    Parameters
    ----------
    canal : Canal
    view : ViewFrame
        Where the user is and which way they face.
    mappings : sequence of str or InputMapping
        Mapping names (see :func:`canalsa.core.mapping.mapping_from_name`) or mapping objects; each
        is reset and run along the canal in order. Default: fixed, dynamic, view-aligned.

    Returns
    -------
    AgreementReport

    Raises
    ------
    ConfigError
        For an unknown mapping name, a repeated mapping, an empty list, or a view that is not a
        :class:`ViewFrame`.
    """
    if not isinstance(view, ViewFrame):
        raise type_error(f"view is a {type(view).__name__}", "agreement_report", "Pass a ViewFrame")
    objects = [mapping_from_name(m) if isinstance(m, str) else m for m in mappings]
    names = [getattr(m, "name", type(m).__name__) for m in objects]
    if not objects or len(set(names)) != len(names):
        raise ConfigError(f"mappings {names} are empty or repeated", "agreement_report", "Name each mapping once")
    vertical, expected_right, expected_forward = expected_directions(canal, view)
    achievable_right, right_degenerate = _achievable(expected_right, canal.tangents)
    achievable_forward, forward_degenerate = _achievable(expected_forward, canal.tangents)
    results = []
    expectations = (expected_right, expected_forward, achievable_right, achievable_forward)
    for name, mapping in zip(names, objects):
        right, forward, cases = _run_mapping(mapping, canal, view)
        results.append(_assess(name, right, forward, cases, view, *expectations))
    return AgreementReport(
        view=view,
        s=read_only(canal.s),
        vertical=read_only(vertical, bool),
        expected_right=read_only(expected_right),
        expected_forward=read_only(expected_forward),
        achievable_right=read_only(achievable_right),
        achievable_forward=read_only(achievable_forward),
        right_degenerate=read_only(right_degenerate, bool),
        forward_degenerate=read_only(forward_degenerate, bool),
        mappings=tuple(results),
    )


def _achievable(expected: np.ndarray, tangents: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Expectation projected on each disk plane and normalised, and where that is degenerate."""
    projected = project_onto_plane(expected, tangents)
    degenerate = np.linalg.norm(projected, axis=1) < MIN_PROJECTION
    return np.where(degenerate[:, None], expected, normalize(projected)), degenerate


def _run_mapping(
    mapping: InputMapping, canal: Canal, view: ViewFrame
) -> tuple[np.ndarray, np.ndarray, tuple[str, ...]]:
    """Stick-right and stick-forward directions (N, 3) and cases of ``mapping`` along the canal."""
    mapping.reset()
    right, forward, cases = [], [], []
    for center, tangent, x_axis, y_axis in zip(canal.centers, canal.tangents, canal.x_axes, canal.y_axes):
        axes = mapping.map(center, tangent, x_axis, y_axis, view)
        right.append(axes.displacement(1.0, 0.0))
        forward.append(axes.displacement(0.0, 1.0))
        cases.append(str(axes.case))
    return np.array(right, dtype=float), np.array(forward, dtype=float), tuple(cases)


def _assess(
    name: str,
    right: np.ndarray,
    forward: np.ndarray,
    cases: tuple[str, ...],
    view: ViewFrame,
    expected_right: np.ndarray,
    expected_forward: np.ndarray,
    achievable_right: np.ndarray,
    achievable_forward: np.ndarray,
) -> MappingAgreement:
    right_norm = np.linalg.norm(right, axis=1)
    forward_norm = np.linalg.norm(forward, axis=1)
    right_dead, forward_dead = right_norm < DEAD_NORM, forward_norm < DEAD_NORM
    right, forward = normalize(right) * ~right_dead[:, None], normalize(forward) * ~forward_dead[:, None]
    cosine = np.abs(np.sum(right * forward, axis=1))
    turned = angle_between(right[1:], right[:-1]) > JUMP_ANGLE
    changed = np.array([a != b for a, b in zip(cases[1:], cases[:-1])], dtype=bool)
    return MappingAgreement(
        name=name,
        right=read_only(right),
        forward=read_only(forward),
        cases=cases,
        right_error=read_only(_errors(right, achievable_right, right_dead)),
        forward_error=read_only(_errors(forward, achievable_forward, forward_dead)),
        right_raw_error=read_only(_errors(right, expected_right, right_dead)),
        forward_raw_error=read_only(_errors(forward, expected_forward, forward_dead)),
        right_meaning=_meanings(right, right_dead, view),
        forward_meaning=_meanings(forward, forward_dead, view),
        dead=read_only(right_dead | forward_dead, bool),
        duplicated=read_only(cosine > DUPLICATE_COSINE, bool),
        jumps=read_only(np.concatenate(([False], turned)), bool),
        case_changes=read_only(np.concatenate(([False], changed)), bool),
    )


def _errors(produced: np.ndarray, expected: np.ndarray, dead: np.ndarray) -> np.ndarray:
    """Angles (N,) between unit produced and expected directions; :data:`_DEAD_ERROR` where dead."""
    return np.where(dead, _DEAD_ERROR, angle_between(produced, expected))


def _meaning_directions(view: ViewFrame) -> np.ndarray:
    """The user's six directions (6, 3), in the order of :data:`MEANINGS`."""
    right, forward = np.asarray(view.right, dtype=float), np.asarray(view.forward, dtype=float)
    return np.array([right, -right, forward, -forward, WORLD_Z, -WORLD_Z])


def _meanings(directions: np.ndarray, dead: np.ndarray, view: ViewFrame) -> tuple[str, ...]:
    """Name of the user direction each produced direction stands for, with hysteresis."""
    angles = angle_between(directions[:, None, :], _meaning_directions(view)[None, :, :])
    labels: list[str] = []
    current: int | None = None
    for row, is_dead in zip(angles, dead):
        if is_dead:
            labels.append("none")
            current = None
            continue
        best = int(np.argmin(row))
        if current is None or row[current] - row[best] > MEANING_MARGIN:
            current = best
        labels.append(MEANINGS[current])
    return tuple(labels)


def _count_changes(labels: tuple[str, ...]) -> int:
    return sum(a != b for a, b in zip(labels[1:], labels[:-1]))
