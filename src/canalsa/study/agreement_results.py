"""The results of :func:`~canalsa.study.direction_agreement.agreement_report`: angles, meanings, changes.

:class:`AgreementReport` holds the user's expectation on every disk and one
:class:`MappingAgreement` per mapping (the directions it produced, their errors, what they mean
to the user, where they jump); :class:`AngleSummary` condenses one error series.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..core.mapping import ViewFrame

__all__ = [
    "WITHIN_ANGLE",
    "JUMP_ANGLE",
    "MEANING_MARGIN",
    "MEANINGS",
    "AngleSummary",
    "MappingAgreement",
    "AgreementReport",
]

#: A produced direction within this angle (radians) of the expectation counts as aligned.
WITHIN_ANGLE = math.pi / 4.0

#: A produced direction that turns by more than this (radians) from one disk to the next jumps.
JUMP_ANGLE = math.radians(60.0)

#: How much closer (radians) a produced direction must be to another of the user's six
#: directions than to its current one before its meaning changes (hysteresis).
MEANING_MARGIN = math.radians(20.0)

#: Names of the user's six directions: the view's right and left, its forward and back, world up and down.
MEANINGS = ("right", "left", "forward", "back", "up", "down")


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



def _count_changes(labels: tuple[str, ...]) -> int:
    """How often consecutive labels differ."""
    return sum(a != b for a, b in zip(labels[1:], labels[:-1]))
