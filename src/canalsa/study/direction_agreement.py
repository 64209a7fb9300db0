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
as the projected one. ``docs/study.md`` explains the measures. The results are the classes of
:mod:`~canalsa.study.agreement_results`, importable from here too.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..core.canal import Canal
from ..core.disk_kinds import MIN_PROJECTION, near_vertical
from ..errors import ConfigError, type_error
from ..core.geometry import WORLD_Z, angle_between, normalize, project_onto_plane, read_only
from ..core.mapping import MAPPING_NAMES, InputMapping, ViewFrame, mapping_from_name
from .agreement_results import (
    JUMP_ANGLE,
    MEANING_MARGIN,
    MEANINGS,
    WITHIN_ANGLE,
    AgreementReport,
    AngleSummary,
    MappingAgreement,
)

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

#: Displacements shorter than this (unit-free, per unit stick) are dead: the stick does nothing.
DEAD_NORM = 1e-6

#: ``|cos|`` above which stick right and stick forward drive the same line: duplicated.
DUPLICATE_COSINE = 0.99

#: Error assigned to a dead direction: it makes no progress, like a perpendicular one.
_DEAD_ERROR = math.pi / 2.0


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

