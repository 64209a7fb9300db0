"""Canals that learn from corrections: executed paths become demonstrations (:func:`refine_canal`).

A run's session log holds the commanded trajectory in canal coordinates
(:mod:`canalsa.control.trajectory_log`); :mod:`canalsa.control.executed_paths` cuts it into
complete trips from one end of the canal to the other, each an :class:`ExecutedPath`.

**What a trip teaches.** The controller keeps the target's *scaled offset*
``q = rho (cos phi, sin phi)`` (the disk's ``x_s, y_s`` coordinates over its radius) constant
while it runs: that is the ratio rule. ``q`` changes only where the user corrected (and, after a
correction out of the canal, in the shrink-back). A correction at ``s_c`` that changed ``q`` by
``dq`` says "here I want to be ``dq`` further"; the ratio rule then carries the new offset along
the rest of the trip, but carrying it is the controller's doing, not the user's. So a trip's
demonstration is its corrections kept *where they were made*: at disk ``i``

    Q(s_i) = sum over the trip's correction steps of dq * K(s_i - s_c),
    K(d) = (1 + cos(pi d / W)) / 2 for |d| < W, else 0,

and the demonstration's point is ``c_i + r_i (Q_x x_i + Q_y y_i)`` (the canal's centre, radius and
correction axes at the disk). ``W`` (:data:`DEFAULT_WINDOW`) is how far along the canal a
correction reaches, on both sides (the robot should lead into the corrected point, not jump there).
Corrections that undo each other sum to nothing; far from every correction a trip lies on the
centre line.

**Rebuilding at the disks.** The trips are already on the canal's disks (the log gives each
record's arc length ``s``, so no DTW has to guess the correspondence): the canal's ``K`` stored
demonstrations (:attr:`Canal.demonstrations`, aligned and resampled at the disks by the build) and
the ``M`` trips are stacked, ``K + M`` demonstrations of equal weight. The new centre is their mean
(the old centre plus the trips' mean displacement times ``M / (K + M)``).

**The radius follows where the users went, not the displacements.** A trip's demonstration is a
*change* of offset: after the ratio rule carried the target to one side of an end, a reach to a
goal on the other side is a displacement of up to two radii, though the user never left the
canal. So the trips do not enter the radius as demonstrations. The new radius is

* the old radius plus the change of the build's radius envelope (largest distance of a
  demonstration from the centre, :func:`canalsa.core.build.radius_envelope`) of the *stored*
  demonstrations from the old centre to the new one: where the centre moved, they stay inside;
* plus the envelope of how far the points the users drove the target to
  (:meth:`ExecutedPath.corrected_points`), with a margin (``radius_margin`` times the middle of
  the old radii's range, as the build's), lie beyond that radius:
  where a run left the canal, the canal grows to hold it, tapering to nothing over about the
  envelope's width (``radius_smoothing``, 5 cm) on each side, and no farther.

Where no trip corrected, centre and radius are exactly as they were; the radius never grows
beyond what the stored demonstrations and the reached points need, and never shrinks. Tangents
and correction axes are recomputed from the new centres; orientations, gripper and orientation
spread are kept disk by disk. A canal that was smoothed is smoothed again
(:func:`canalsa.core.smoothing.smooth_canal`). ``docs/refine.md`` explains the choices.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import CanalFileError, ConfigError
from .._version import __version__
from .axes import correction_axes
from .build import directrix_tangents, radius_envelope
from .canal import Canal
from .geometry import arc_length, read_only
from .radius import demonstration_radii

__all__ = ["DEFAULT_WINDOW", "ExecutedPath", "RefinedCanal", "correction_kernel", "trip_offsets", "refine_canal"]

#: How far along the canal a correction reaches on each side, m (``canalsa refine --window``).
DEFAULT_WINDOW = 0.1


@dataclass(frozen=True)
class ExecutedPath:
    """One complete trip of a run from one end of the canal to the other, in canal coordinates.

    Attributes
    ----------
    source : str
        Where it comes from, for people: ``"run/session.jsonl, trip 2 (far end to start)"``.
    s : ndarray, shape (T,)
        Arc length of the target at each record, metres, in the order driven.
    q : ndarray, shape (T, 2)
        Scaled offset ``rho (cos phi, sin phi)`` of the target at each record.
    correcting : ndarray of bool, shape (T,)
        Whether the controller was correcting (the stick held) at each record.
    direction : int
        +1 for a trip from the start to the far end, -1 for the way back.
    """

    source: str
    s: np.ndarray
    q: np.ndarray
    correcting: np.ndarray
    direction: int

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "s", read_only(self.s, float))
        set_(self, "q", read_only(self.q, float))
        set_(self, "correcting", read_only(self.correcting, bool))
        n = len(self.s)
        if self.s.shape != (n,) or self.q.shape != (n, 2) or self.correcting.shape != (n,) or n < 2:
            raise ConfigError(
                f"trip has shapes s {self.s.shape}, q {self.q.shape}, correcting {self.correcting.shape}",
                self.source,
                "Give s (T,), q (T, 2) and correcting (T,) with T >= 2",
            )
        if not (np.isfinite(self.s).all() and np.isfinite(self.q).all()):
            raise ConfigError("trip has NaN or infinite values", self.source, "Pass finite arc lengths and offsets")
        if self.direction not in (1, -1):
            raise ConfigError(f"trip direction {self.direction!r}", self.source, "Use +1 or -1")

    def correction_steps(self) -> tuple[np.ndarray, np.ndarray]:
        """Where the user changed the offset, and by how much.

        A step is the change of ``q`` from one record to the next when either was correcting
        (so the shrink-back after an excursion, done by the controller, is not one).

        Returns
        -------
        s : ndarray, shape (C,)
            Arc length of each step, metres (the later record's).
        dq : ndarray, shape (C, 2)
            Change of the scaled offset.
        """
        by_user = self._by_user()
        dq = np.diff(self.q, axis=0)[by_user]
        moved = np.abs(dq).max(axis=1) > 0.0 if len(dq) else np.zeros(0, dtype=bool)
        return self.s[1:][by_user][moved], dq[moved]

    def corrected_points(self) -> tuple[np.ndarray, np.ndarray]:
        """Where the user drove the target: every record that ends a step of a correction.

        Returns
        -------
        s : ndarray, shape (P,)
            Arc length of each point, metres.
        q : ndarray, shape (P, 2)
            Scaled offset there (``rho`` above 1: outside the canal).
        """
        by_user = self._by_user()
        return self.s[1:][by_user], self.q[1:][by_user]

    def _by_user(self) -> np.ndarray:
        """(T - 1,) bool: the step from each record to the next was the user's (either was correcting)."""
        return self.correcting[1:] | self.correcting[:-1]

    @property
    def peak_rho(self) -> float:
        """Largest ``rho`` of the trip (above 1: it left the canal)."""
        return float(np.linalg.norm(self.q, axis=1).max())


@dataclass(frozen=True)
class RefinedCanal:
    """What :func:`refine_canal` made.

    Attributes
    ----------
    canal : Canal
        The refined canal (same number of disks; its demonstrations are the old ones and the trips).
    shift : ndarray, shape (N,)
        Distance each disk's centre moved, metres.
    radius_change : ndarray, shape (N,)
        New minus old radius at each disk, metres.
    paths : tuple of ExecutedPath
        The trips used.
    original : Canal
        The canal before refining.
    """

    canal: Canal
    shift: np.ndarray
    radius_change: np.ndarray
    paths: tuple[ExecutedPath, ...]
    original: Canal

    @property
    def largest_shift(self) -> tuple[float, float]:
        """Largest centre shift (m) and the original canal's arc length where it is (m)."""
        i = int(np.argmax(self.shift))
        return float(self.shift[i]), float(self.original.s[i])


def correction_kernel(distance: np.ndarray, window: float) -> np.ndarray:
    """Weight of a correction ``distance`` metres away along the canal: a raised cosine.

    1 at the correction, 0 from ``window`` metres on, smooth in between; shape of ``distance``.
    """
    d = np.abs(np.asarray(distance, dtype=float)) / window
    return np.where(d < 1.0, 0.5 * (1.0 + np.cos(np.pi * np.minimum(d, 1.0))), 0.0)


def trip_offsets(path: ExecutedPath, s: np.ndarray, window: float = DEFAULT_WINDOW) -> np.ndarray:
    """A trip's scaled offsets ``Q`` at the disks: its corrections kept where they were made.

    Parameters
    ----------
    path : ExecutedPath
    s : ndarray, shape (N,)
        Arc lengths of the disks, metres.
    window : float
        Reach of a correction along the canal on each side, metres.

    Returns
    -------
    ndarray, shape (N, 2)
    """
    steps_s, steps_dq = path.correction_steps()
    weights = correction_kernel(np.asarray(s)[:, None] - steps_s[None, :], window)  # (N, C)
    return weights @ steps_dq


def refine_canal(
    canal: Canal, paths, window: float = DEFAULT_WINDOW, smooth: bool | None = None, where: str = "the canal"
) -> RefinedCanal:
    """Rebuild ``canal`` with its stored demonstrations and the trips ``paths`` (module docstring).

    Parameters
    ----------
    canal : Canal
        A canal built from demonstrations (it keeps them, :attr:`Canal.demonstrations`).
    paths : sequence of ExecutedPath
        At least one complete trip on this canal.
    window : float
        How far a correction reaches along the canal on each side, metres (> 0).
    smooth : bool, optional
        Smooth the refined canal; by default when ``canal`` was smoothed.
    where : str
        The canal's name in error messages (its file).

    Returns
    -------
    RefinedCanal

    Raises
    ------
    CanalFileError
        If the canal keeps no demonstrations.
    ConfigError
        For no trip or a window that is not a positive length.
    """
    paths = tuple(paths)
    if canal.demonstrations is None or len(canal.demonstrations) == 0:
        raise CanalFileError(
            "the canal keeps no demonstrations to rebuild it from",
            where,
            "Refine a canal made by 'canalsa build' (it stores its aligned demonstrations)",
        )
    if not paths:
        raise ConfigError("no complete trip to learn from", "refine", "Give session logs with at least one whole trip")
    if not (isinstance(window, (int, float)) and 0.0 < window < float("inf")):
        raise ConfigError(f"window = {window!r} m", "refine", "Use a positive length, e.g. 0.1")
    stored = np.asarray(canal.demonstrations)
    trips = np.stack([_trip_points(canal, p, window) for p in paths])
    k, m = len(stored), len(trips)
    centers = canal.centers + (trips - canal.centers[None]).sum(axis=0) / (k + m)
    demonstrations = np.concatenate([stored, trips])
    s = arc_length(centers)
    tangents = directrix_tangents(centers, s)
    radii = _refined_radii(canal, centers, tangents, paths)
    x_axes, y_axes, handedness = correction_axes(tangents, canal.config.axis_window)
    refined = Canal(
        s=s,
        centers=centers,
        tangents=tangents,
        radii=radii,
        x_axes=x_axes,
        y_axes=y_axes,
        handedness=handedness,
        orientations=canal.orientations,
        orientation_spread=canal.orientation_spread,
        gripper=canal.gripper,
        demonstrations=demonstrations,
        config=canal.config,
        provenance=_provenance(canal, paths, window),
    )
    if smooth if smooth is not None else "smoothing" in canal.provenance:
        from .smoothing import smooth_canal

        refined = smooth_canal(refined).canal
    shift = np.linalg.norm(refined.centers - canal.centers, axis=1)
    return RefinedCanal(refined, read_only(shift), read_only(refined.radii - canal.radii), paths, canal)


def _trip_points(canal: Canal, path: ExecutedPath, window: float) -> np.ndarray:
    """The demonstration (N, 3) a trip gives: the centre line displaced by its corrections, m."""
    offsets = trip_offsets(path, canal.s, window) * canal.radii[:, None]
    return canal.centers + offsets[:, :1] * canal.x_axes + offsets[:, 1:] * canal.y_axes


def _refined_radii(canal: Canal, centers: np.ndarray, tangents: np.ndarray, paths: tuple[ExecutedPath, ...]) -> np.ndarray:
    """The refined radii (N,), m: room for the stored demonstrations and for where the users went.

    The old radius plus the change of the stored demonstrations' envelope from the old centres
    to the new ones, plus the envelope of what the reached points (and the canal's margin) need
    beyond that; at least the radius floor (module docstring).
    """
    config = canal.config
    stored = np.asarray(canal.demonstrations)
    before = radius_envelope(demonstration_radii(canal.centers, canal.tangents, stored, config.radius_method), config)
    after = radius_envelope(demonstration_radii(centers, tangents, stored, config.radius_method), config)
    radii = np.maximum(canal.radii + (after - before), config.radius_floor)
    margin = config.radius_margin * 0.5 * (canal.radii.max() + canal.radii.min())
    reached = _reached_distances(canal, centers, paths)
    beyond = np.where(reached > 0.0, np.maximum(reached + margin - radii, 0.0), 0.0)
    return radii + radius_envelope(beyond, config)


def _reached_distances(canal: Canal, centers: np.ndarray, paths: tuple[ExecutedPath, ...]) -> np.ndarray:
    """Largest distance (N,) of a point the users drove the target to from each new centre, m (0: none)."""
    distances = np.zeros(canal.n_disks)
    for path in paths:
        s, q = path.corrected_points()
        if len(s) == 0:
            continue
        disks = np.abs(canal.s[None, :] - s[:, None]).argmin(axis=1)  # the nearest disk of each point
        offsets = q * canal.radii[disks, None]
        points = canal.centers[disks] + offsets[:, :1] * canal.x_axes[disks] + offsets[:, 1:] * canal.y_axes[disks]
        np.maximum.at(distances, disks, np.linalg.norm(points - centers[disks], axis=1))
    return distances


def _provenance(canal: Canal, paths: tuple[ExecutedPath, ...], window: float) -> dict:
    provenance = {key: value for key, value in canal.provenance.items() if key not in ("smoothing", "disk_intersections")}
    previous = provenance.pop("refined", None)
    provenance["canalsa_version"] = __version__
    provenance["refined"] = {
        "trips": [*(previous["trips"] if previous else []), *(p.source for p in paths)],
        "window_m": float(window),
        "demonstrations_before": int(len(canal.demonstrations)),
        "times": 1 + (previous["times"] if previous else 0),
    }
    return provenance
