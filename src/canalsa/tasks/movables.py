"""Things the robot carries in the simulated tasks: cubes, brushes, clothes.

A :class:`Movable` is a rigid body made of a few :class:`Part` s (boxes and upright cylinders in
the body frame). It knows its own shape, not where it is: its pose is passed in (position,
metres; orientation, scalar-last quaternion), as the simulation reports it. From a pose it
answers the two questions the tasks ask: how far a point is from the object (the grasp rule) and
which points of the object to test against a target region (the scores).

Pure numpy; :mod:`canalsa.sim_tasks.mujoco_scenes` turns these shapes into MuJoCo bodies.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from scipy.spatial.transform import Rotation

from ..errors import ConfigError

__all__ = ["GRASP_REACH", "Part", "Movable", "nearest_within"]

Vector = tuple[float, float, float]
RGBA = tuple[float, float, float, float]

#: The simplified grasp takes the nearest object whose surface is at most this far from the
#: closed gripper's tool centre point, metres.
GRASP_REACH = 0.03

#: Points per end circle of a cylinder in :meth:`Movable.sample_points`.
_RIM_POINTS = 8


@dataclass(frozen=True)
class Part:
    """One solid piece of a movable object, axis-aligned in the object's body frame.

    Parameters
    ----------
    shape : {"box", "cylinder"}
        A box filling ``extent``, or the cylinder inscribed in it with its axis along the body z
        (then ``extent[0] == extent[1]`` is the diameter).
    extent : tuple of 3 float
        Full size of the part's bounding box along the body x, y and z axes, metres.
    offset : tuple of 3 float
        Centre of the part in the body frame, metres.
    rgba : tuple of 4 float
        Colour, each in [0, 1].
    """

    shape: Literal["box", "cylinder"]
    extent: Vector
    offset: Vector = (0.0, 0.0, 0.0)
    rgba: RGBA = (0.8, 0.8, 0.8, 1.0)

    def __post_init__(self) -> None:
        where = f"part {self.shape} {self.extent}"
        if self.shape not in ("box", "cylinder"):
            raise ConfigError(f"shape {self.shape!r} is not 'box' or 'cylinder'", where, "Use 'box' or 'cylinder'")
        if len(self.extent) != 3 or min(self.extent) <= 0.0:
            raise ConfigError(f"extent {self.extent} is not three positive lengths", where, "Give (x, y, z) in metres")
        if self.shape == "cylinder" and self.extent[0] != self.extent[1]:
            raise ConfigError(
                f"a cylinder needs equal x and y extents, got {self.extent}", where, "Give (diameter, diameter, length)"
            )

    @property
    def half(self) -> np.ndarray:
        """Half extents, shape (3,), metres."""
        return np.asarray(self.extent, dtype=float) / 2

    def distance(self, points: np.ndarray) -> np.ndarray:
        """Distance from points in the body frame to this part, 0 inside.

        Parameters
        ----------
        points : ndarray, shape (N, 3)
            Body-frame coordinates, metres.

        Returns
        -------
        ndarray, shape (N,)
            Metres.
        """
        local = np.asarray(points, dtype=float) - np.asarray(self.offset)
        half = self.half
        axial = np.maximum(np.abs(local[:, 2]) - half[2], 0.0)
        if self.shape == "cylinder":
            radial = np.maximum(np.hypot(local[:, 0], local[:, 1]) - half[0], 0.0)
            return np.hypot(radial, axial)
        lateral = np.maximum(np.abs(local[:, :2]) - half[:2], 0.0)
        return np.sqrt(np.sum(lateral**2, axis=1) + axial**2)

    def sample_points(self) -> np.ndarray:
        """Points on the part's outline in the body frame: box corners, cylinder rims.

        Returns
        -------
        ndarray, shape (8, 3) for a box, (2 * 8, 3) for a cylinder
            Metres.
        """
        half = self.half
        if self.shape == "box":
            signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float)
            return np.asarray(self.offset) + signs * half
        angles = np.linspace(0.0, 2 * np.pi, _RIM_POINTS, endpoint=False)
        rim = np.c_[half[0] * np.cos(angles), half[0] * np.sin(angles), np.zeros(_RIM_POINTS)]
        ends = [rim + [0.0, 0.0, z] for z in (-half[2], half[2])]
        return np.asarray(self.offset) + np.concatenate(ends)


@dataclass(frozen=True)
class Movable:
    """A rigid object the robot can pick up.

    Parameters
    ----------
    name : str
        Unique in its task; also the MuJoCo body name.
    parts : tuple of Part
        Its solid pieces (at least one).
    mass : float
        Kilograms.
    label : str
        What it is, for people: ``"red cube"``, ``"pink brush"``.
    """

    name: str
    parts: tuple[Part, ...]
    mass: float
    label: str = ""

    def __post_init__(self) -> None:
        if not self.parts or self.mass <= 0.0:
            raise ConfigError(
                f"needs at least one part and a positive mass (got {len(self.parts)} parts, {self.mass} kg)",
                f"movable {self.name!r}",
                "Fix its definition in canalsa/tasks",
            )

    @property
    def bounding_box(self) -> tuple[np.ndarray, np.ndarray]:
        """The box around all parts in the body frame.

        Returns
        -------
        center : ndarray, shape (3,)
            Metres, body frame.
        size : ndarray, shape (3,)
            Full edge lengths, metres.
        """
        low = np.min([np.asarray(part.offset) - part.half for part in self.parts], axis=0)
        high = np.max([np.asarray(part.offset) + part.half for part in self.parts], axis=0)
        return (low + high) / 2, high - low

    def distance(self, points: np.ndarray, position: np.ndarray, orientation: np.ndarray) -> np.ndarray:
        """Distance from world points to the object in the given pose, 0 inside it.

        Parameters
        ----------
        points : ndarray, shape (..., 3)
            World points, metres (e.g. the tool centre point).
        position : ndarray, shape (3,)
            Object origin, metres.
        orientation : ndarray, shape (4,)
            Object orientation, scalar-last quaternion.

        Returns
        -------
        ndarray, shape (...)
            Metres.
        """
        points = np.asarray(points, dtype=float)
        local = Rotation.from_quat(orientation).inv().apply(points.reshape(-1, 3) - np.asarray(position, dtype=float))
        nearest = np.min([part.distance(local) for part in self.parts], axis=0)
        return nearest.reshape(points.shape[:-1])

    def sample_points(self, position: np.ndarray, orientation: np.ndarray) -> np.ndarray:
        """Outline points of every part in the world, for tests against target regions.

        Parameters
        ----------
        position : ndarray, shape (3,)
            Object origin, metres.
        orientation : ndarray, shape (4,)
            Scalar-last quaternion.

        Returns
        -------
        ndarray, shape (K, 3)
            Metres.
        """
        local = np.concatenate([part.sample_points() for part in self.parts])
        return Rotation.from_quat(orientation).apply(local) + np.asarray(position, dtype=float)


def nearest_within(
    movables: tuple[Movable, ...],
    point: np.ndarray,
    positions: np.ndarray,
    orientations: np.ndarray,
    reach: float,
) -> int | None:
    """Index of the object nearest to a point, if it is within ``reach``.

    Parameters
    ----------
    movables : tuple of Movable
    point : ndarray, shape (3,)
        World point, metres.
    positions : ndarray, shape (N, 3)
        Object origins, metres, one per movable.
    orientations : ndarray, shape (N, 4)
        Scalar-last quaternions, one per movable.
    reach : float
        Largest distance that counts, metres.

    Returns
    -------
    int or None
        The nearest object's index (the lowest index among equally near ones); None if none
        is within ``reach``.
    """
    distances = [float(m.distance(point, p, q)) for m, p, q in zip(movables, positions, orientations)]
    if not distances:
        return None
    index = int(np.argmin(distances))
    return index if distances[index] <= reach else None
