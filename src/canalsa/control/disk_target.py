"""The target's place on the current disk, and what moves it there: corrections and shrink-back.

The controller keeps the target in canal coordinates ``(s, rho, phi)``: ``s`` is progress along the
canal (the controller's business); ``(rho, phi)`` is the place on the disk at ``s``, polar in the
disk's ``(x_s, y_s)`` plane with ``rho`` a fraction of the disk's radius (1 = on the edge, above 1 =
outside the canal). :class:`DiskTarget` owns ``(rho, phi)``: a correction moves them with the stick
through the elastic boundary of :mod:`canalsa.control.correction`, and after a release outside the
canal the excess shrinks back over the following disks. While the user holds *reach*, the stick
moves the target at a reduced speed up to a hard bound ``radius + reach`` instead; an excess
beyond the elastic region that a reach left behind is *carried* (the target may stay there and
move inwards or along it, not farther out) until it has shrunk to half the overshoot, where the
elastic boundary takes over without a jump. It writes the ``correction``, ``excursion_start``,
``excursion_end``, ``reach_start`` and ``reach_end`` events to the session log.
"""

from __future__ import annotations

import math

from ..core.canal import Disk
from ..core.geometry import dot3
from ..core.mapping import MappedAxes
from .correction import elastic_step, shrink_back_excess
from .session_log import SessionLog

__all__ = ["DiskTarget", "HANDOVER"]

#: A carried excess (left by a reach) hands over to the elastic boundary once it is at most this
#: fraction of the overshoot: there the elastic law is far from its limit, so pushes in both
#: directions respond at half speed or more (at the limit they would not respond at all).
HANDOVER = 0.5


def _plane_matrix(axes: MappedAxes, disk: Disk) -> tuple[float, float, float, float]:
    """How the stick moves the target in the disk's ``(x_s, y_s)`` coordinates.

    Returns ``(m_ax, m_ay, m_bx, m_by)``: a full push ``(jx, jy)`` moves the target by
    ``(m_ax jx + m_ay jy, m_bx jx + m_by jy)`` times the correction speed, the mapped world
    directions projected on the disk.
    """
    right, forward = axes.right_components, axes.forward_components
    x, y = disk.x_axis, disk.y_axis
    return dot3(right, x), dot3(forward, x), dot3(right, y), dot3(forward, y)


class _Correction:
    """Bookkeeping of the correction in progress (for the session log)."""

    __slots__ = ("start", "s", "rho", "phi", "distance", "case")

    def __init__(self, start: float, s: float, rho: float, phi: float, case: str) -> None:
        self.start, self.s, self.rho, self.phi, self.case = start, s, rho, phi, case
        self.distance = 0.0


class _Excursion:
    """Bookkeeping of a stay outside the canal (for the session log)."""

    __slots__ = ("start", "s", "largest")

    def __init__(self, start: float, s: float, excess: float) -> None:
        self.start, self.s, self.largest = start, s, excess


class _Reach:
    """Bookkeeping of a reach (for the session log)."""

    __slots__ = ("start", "s", "largest")

    def __init__(self, start: float, s: float, excess: float) -> None:
        self.start, self.s, self.largest = start, s, excess


class DiskTarget:
    """Where the target is on the current disk, ``(rho, phi)``, and the corrections that move it.

    Parameters
    ----------
    log : SessionLog
        Where the correction and excursion events go.
    correction_speed : float
        Speed of a full push, m/s.
    overshoot : float
        Largest excess beyond a disk's edge, m (0: a hard wall).
    shrink_back_window : float
        Arc length over which an excess of up to the overshoot shrinks back to the edge after a
        release, m, > 0. A larger excess (a reach) takes proportionally longer, so the robot
        glides back no more steeply than from the largest elastic excess.
    reach : float
        Largest excess beyond a disk's edge while reach is held, m, at least ``overshoot``.
    reach_speed_factor : float
        Speed of the stick while reach is held, as a fraction of ``correction_speed``, (0, 1].
    """

    def __init__(
        self,
        log: SessionLog,
        correction_speed: float,
        overshoot: float,
        shrink_back_window: float,
        reach: float = 0.0,
        reach_speed_factor: float = 1.0,
    ) -> None:
        self._log = log
        self._correction_speed = correction_speed
        self._overshoot = overshoot
        self._window = shrink_back_window
        #: The excess that shrinks back over exactly one window (larger ones take longer), m.
        self._glide = overshoot if overshoot > 0.0 else max(reach, 0.0)
        self._shrink_window = shrink_back_window
        self._reach_bound = max(reach, overshoot)
        self._reach_speed = correction_speed * reach_speed_factor
        self._reach: _Reach | None = None
        #: Excess beyond the elastic region a reach left behind, m (0: the elastic law applies).
        self._carried = 0.0
        #: Whether reach is held (the stick may push up to ``radius + reach``).
        self.reaching = False
        #: How far beyond the edge the target may be now, m: ``reach`` while reaching or while
        #: an excess a reach left behind is carried, else ``overshoot``.
        self.excess_limit = overshoot
        #: Distance from the centre as a fraction of the disk radius (above 1: outside the canal).
        self.rho = 0.0
        #: Angle in the disk plane from ``x_s`` towards ``y_s``, rad.
        self.phi = 0.0
        self._correction: _Correction | None = None
        self._excursion: _Excursion | None = None
        self._matrix_axes: MappedAxes | None = None
        self._matrix = (1.0, 0.0, 0.0, 1.0)
        self._shrink_excess = 0.0
        self._shrink_travel = 0.0
        self._shrinking = False

    @property
    def correcting(self) -> bool:
        """Whether a correction is in progress."""
        return self._correction is not None

    def shrink_back_window(self, excess: float) -> float:
        """Arc length over which ``excess`` (m beyond the edge) shrinks back after a release, m."""
        if self._glide <= 0.0 or excess <= self._glide:
            return self._window
        return self._window * excess / self._glide

    def start_reach(self, t: float, s: float) -> None:
        """Reach is pressed at time ``t`` (s) on the disk at arc length ``s`` (m)."""
        if self._reach is None:
            self._reach = _Reach(t, s, 0.0)
            self._carried = 0.0  # the reach's bound takes over
            self.reaching = True
            self.excess_limit = self._reach_bound
            self._log.record("reach_start", t, s=s, rho=self.rho, phi=self.phi)

    def end_reach(self, t: float, disk: Disk, s: float) -> None:
        """Reach is let go at time ``t`` (s): an excess beyond the elastic region is carried."""
        reach = self._reach
        if reach is None:
            return
        self._reach = None
        self.reaching = False
        excess = max(self.rho - 1.0, 0.0) * disk.radius
        self._carried = excess
        self._settle_carried(excess)
        self._log.record(
            "reach_end", t, start=reach.start, duration=t - reach.start, largest_excess=reach.largest,
            excess=excess, s_start=reach.s, s=s,
        )  # fmt: skip

    def _settle_carried(self, excess: float) -> None:
        """The carried excess follows the target inwards and ends at the hand-over."""
        self._carried = min(self._carried, excess)
        if self._carried <= HANDOVER * self._overshoot:
            self._carried = 0.0
            if self._reach is None:
                self.excess_limit = self._overshoot

    def point(self, disk: Disk) -> tuple[float, float, float]:
        """The target on ``disk``, world coordinates, m."""
        r = self.rho * disk.radius
        a, b = r * math.cos(self.phi), r * math.sin(self.phi)
        c, x, y = disk.center, disk.x_axis, disk.y_axis
        return (c[0] + a * x[0] + b * y[0], c[1] + a * x[1] + b * y[1], c[2] + a * x[2] + b * y[2])

    def begin(self, t: float, s: float, case: str) -> None:
        """A correction starts at time ``t`` (s) on the disk at arc length ``s`` (m)."""
        self._shrinking = False
        self._correction = _Correction(t, s, self.rho, self.phi, case)

    def push(self, jx: float, jy: float, dt: float, t: float, axes: MappedAxes, disk: Disk, s: float) -> None:
        """Move the target on ``disk`` with the stick ``(jx, jy)`` held for ``dt`` seconds."""
        if axes is not self._matrix_axes:
            self._matrix = _plane_matrix(axes, disk)
            self._matrix_axes = axes
        m_ax, m_ay, m_bx, m_by = self._matrix
        step = (self._correction_speed if self._reach is None else self._reach_speed) * dt
        radius = disk.radius
        r = self.rho * radius
        a, b = r * math.cos(self.phi), r * math.sin(self.phi)
        da, db = (m_ax * jx + m_ay * jy) * step, (m_bx * jx + m_by * jy) * step
        if self._reach is not None:  # a hard bound at radius + reach
            a2, b2, r2 = elastic_step(a, b, da, db, radius + self._reach_bound, 0.0)
        elif self._carried > 0.0:  # a hard bound at the carried excess, which follows inwards
            a2, b2, r2 = elastic_step(a, b, da, db, radius + self._carried, 0.0)
        else:
            a2, b2, r2 = elastic_step(a, b, da, db, radius, self._overshoot)
        self._correction.distance += math.hypot(a2 - a, b2 - b)
        self.rho = r2 / radius
        if r2 > 0.0:
            self.phi = math.atan2(b2, a2)
        excess = r2 - radius
        if self._carried > 0.0:
            self._settle_carried(max(excess, 0.0))
        elif self._reach is not None and excess > self._reach.largest:
            self._reach.largest = excess
        if excess > 0.0:
            if self._excursion is None:
                self._excursion = _Excursion(t, s, excess)
                self._log.record("excursion_start", t, s=s, phi=self.phi)
            elif excess > self._excursion.largest:
                self._excursion.largest = excess
        elif self._excursion is not None:
            self._end_excursion(t, s)

    def finish(self, t: float, disk: Disk) -> None:
        """The correction ends at time ``t`` (s): log it; outside the canal, start the shrink-back."""
        c = self._correction
        self._log.record(
            "correction",
            t,
            start=c.start,
            end=t,
            duration=t - c.start,
            distance=c.distance,
            s=c.s,
            rho_start=c.rho,
            phi_start=c.phi,
            rho_end=self.rho,
            phi_end=self.phi,
            mapping_case=c.case,
        )
        self._correction = None
        if self.rho > 1.0:
            self._shrink_excess = (self.rho - 1.0) * disk.radius
            self._shrink_window = self.shrink_back_window(self._shrink_excess)
            self._shrink_travel = 0.0
            self._shrinking = True

    def progressed(self, travelled: float, disk: Disk, t: float, s: float) -> None:
        """Progress moved ``travelled`` metres to the disk at ``s``: shrink any excess back."""
        if not self._shrinking:
            return
        self._shrink_travel += travelled
        excess = shrink_back_excess(self._shrink_excess, self._shrink_travel, self._shrink_window)
        radius = disk.radius
        self.rho = (radius + excess) / radius
        if self._carried > 0.0:
            self._settle_carried(excess)
        if excess <= 0.0:
            self.rho = 1.0
            self._shrinking = False
            self._end_excursion(t, s)

    def _end_excursion(self, t: float, s: float) -> None:
        e = self._excursion
        self._log.record(
            "excursion_end", t, start=e.start, duration=t - e.start, largest_excess=e.largest, s_start=e.s, s=s
        )
        self._excursion = None
