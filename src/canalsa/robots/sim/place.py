"""Finding where to put a canal so an arm can reach all of it (``canalsa place``).

A canal recorded on one arm is in that arm's base frame; on another arm it may lie partly out
of reach. :func:`find_placement` searches turns about the vertical (every 45°) and
translations that put the canal's middle at points of a grid in front of the arm, ranks them
by a cheap test (every checked centre within the arm's reach shell and above the base plane)
and by how little they move the canal, then runs the full IK check
(:func:`~canalsa.robots.sim.reach.check_reach`) on the best few and returns the first whose
every pose is reachable — or the best one found, for the caller to refuse with its report.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from ...core.canal import Canal
from ...core.placement import Placement, place_canal
from .reach import ReachReport, ReachSolver, check_reach

__all__ = ["ReachShell", "PANDA_SHELL", "find_placement"]


@dataclass(frozen=True)
class ReachShell:
    """A coarse model of where an arm's tool can be: a spherical shell about its shoulder.

    Parameters
    ----------
    shoulder : tuple of 3 floats
        Centre of the shell, metres, base frame.
    inner, outer : float
        Radii of the shell, metres.
    floor : float
        Lowest allowed height, metres (the base plate / table).
    grid : tuple of three tuples of floats
        Candidate x, y and z of the canal's middle, metres.
    """

    shoulder: tuple[float, float, float]
    inner: float
    outer: float
    floor: float
    grid: tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...]]

    def contains(self, points: np.ndarray) -> np.ndarray:
        """Shape (N,) bool: inside the shell and above the floor (``points`` shape (N, 3))."""
        distance = np.linalg.norm(points - np.asarray(self.shoulder), axis=1)
        return (distance >= self.inner) & (distance <= self.outer) & (points[:, 2] >= self.floor)


#: The Franka Panda: 0.855 m reach from the shoulder joint at 0.333 m (a margin kept for wrist
#: orientations), and a grid over the region in front of it where the tool works best.
PANDA_SHELL = ReachShell(
    shoulder=(0.0, 0.0, 0.333),
    inner=0.25,
    outer=0.78,
    floor=0.02,
    grid=((0.35, 0.45, 0.55), (-0.2, 0.0, 0.2), (0.15, 0.3, 0.45)),
)


def _candidates(canal: Canal, shell: ReachShell) -> list[tuple[float, Placement]]:
    """Placements that pass the shell test, cheapest move first, as (cost, placement)."""
    checked = canal.centers[np.linspace(0, canal.n_disks - 1, min(canal.n_disks, 40)).astype(int)]
    middle = 0.5 * (canal.centers.min(axis=0) + canal.centers.max(axis=0))
    found = []
    for yaw in np.radians(np.arange(0.0, 360.0, 45.0)):
        turned = Placement((0.0, 0.0, 0.0), float(yaw))
        turned_middle = turned.apply(middle)
        targets = [tuple(middle)] + list(itertools.product(*shell.grid))
        for target in targets:
            placement = Placement(tuple(np.asarray(target) - turned_middle), float(yaw))
            if np.all(shell.contains(placement.apply(checked))):
                moved = float(np.linalg.norm(np.asarray(target) - middle))
                found.append((moved + 0.1 * min(yaw, 2 * math.pi - yaw), placement))
    found.sort(key=lambda pair: pair[0])
    return found


def find_placement(
    canal: Canal,
    solver: ReachSolver | None = None,
    shell: ReachShell = PANDA_SHELL,
    tries: int = 8,
) -> tuple[Placement, ReachReport]:
    """The placement that makes the whole canal reachable, moving it as little as possible.

    Parameters
    ----------
    canal : Canal
        In the frame it was recorded in.
    solver : ReachSolver, optional
        The arm (default: the simulated Panda).
    shell : ReachShell
        The arm's coarse reach, for the first cut.
    tries : int
        How many of the best candidates get the full IK check.

    Returns
    -------
    placement : Placement
        The first fully reachable candidate, or the one with the largest reachable share.
    report : ReachReport
        Its full reach check (``report.all_reachable`` says whether it succeeded).
    """
    solver = solver or ReachSolver()
    candidates = [placement for _, placement in _candidates(canal, shell)]
    if not candidates:
        candidates = [Placement()]
    best: tuple[Placement, ReachReport] | None = None
    for placement in candidates[:tries]:
        quick = check_reach(place_canal(canal, placement), solver, step=0.05, boundary_points=2)
        if best is None or quick.share > best[1].share:
            best = (placement, quick)
        if quick.all_reachable:
            full = check_reach(place_canal(canal, placement), solver)
            if full.all_reachable:
                return placement, full
            if full.share > best[1].share:
                best = (placement, full)
    placement = best[0]
    return placement, check_reach(place_canal(canal, placement), solver)
