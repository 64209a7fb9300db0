"""The canal surface: an immutable value with geometry queries.

A :class:`Canal` holds N disks sampled uniformly in arc length along the directrix. Between
disks, positions and radii are interpolated linearly and unit vectors (tangents, correction axes)
and orientations by slerp, so every query is defined at any arc length ``s`` in ``[0, length]``.

Canal coordinates of a point ``p`` on the disk at ``s`` are ``(rho, phi)``: ``rho`` is the
distance from the centre divided by the radius ``r(s)`` (1 on the boundary) and ``phi`` the
angle from ``x_s`` towards ``y_s`` (:mod:`canalsa.core.disk`). The ratio rule
(:mod:`canalsa.core.ratio`) keeps them while the robot advances.

:meth:`Canal.save` and :meth:`Canal.load` write and read the canal file
(:mod:`canalsa.core.canal_file`: schema, deterministic bytes, old schemas).
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import CanalFileError, type_error
from .canal_config import CanalConfig
from .canal_file import CANAL_ARRAYS, CANAL_SCHEMA_VERSION, READABLE_SCHEMA_VERSIONS, read_canal, write_canal
from .demos import MAX_COORDINATE
from .disk import Disk, coordinates_on_disk, point_on_disk
from .geometry import (
    cross3,
    dot3,
    in_plane3,
    quaternion_dot,
    read_only,
    slerp3_on_arc,
    slerp_arc,
    slerp_quaternion_on_arc,
    unit3,
)

__all__ = ["Canal", "Disk", "CANAL_SCHEMA_VERSION", "READABLE_SCHEMA_VERSIONS"]


@dataclass(frozen=True, eq=False)
class Canal:
    """A canal surface learned from demonstrations.

    Attributes
    ----------
    s : ndarray, shape (N,)
        Arc length of each disk along the directrix, metres, from 0, strictly increasing.
    centers : ndarray, shape (N, 3)
        Disk centres (the directrix), metres.
    tangents : ndarray, shape (N, 3)
        Unit tangents of the directrix (disk normals).
    radii : ndarray, shape (N,)
        Disk radii, metres.
    x_axes, y_axes : ndarray, shape (N, 3)
        Unit correction axes, orthogonal to the tangent and to each other.
    handedness : ndarray, shape (N,)
        +1 where ``x_axes x y_axes = tangents``, -1 where it is the opposite.
    orientations : ndarray, shape (N, 4)
        Mean demonstrated tool orientation per disk, scalar-last, sign-continuous.
    orientation_spread : ndarray, shape (N,)
        Largest angle between a demonstration's orientation and the mean, radians.
    gripper : ndarray, shape (N,) or None
        Mean demonstrated gripper closure in [0, 1], where every demonstration had one.
    demonstrations : ndarray, shape (K, N, 3)
        The aligned demonstrations resampled at the disks, metres (for plots and checks).
    config : CanalConfig
        The settings the canal was built with (defaults for a canal not built from
        demonstrations, except its ``axis_window``).
    provenance : dict
        Where the canal came from: source files, canalsa version, DTW costs, smoothing record.
        Plain JSON values, and no clock readings, so that a canal file depends on its input alone.
    """

    s: np.ndarray
    centers: np.ndarray
    tangents: np.ndarray
    radii: np.ndarray
    x_axes: np.ndarray
    y_axes: np.ndarray
    handedness: np.ndarray
    orientations: np.ndarray
    orientation_spread: np.ndarray
    gripper: np.ndarray | None = None
    demonstrations: np.ndarray | None = None
    config: CanalConfig = field(default_factory=CanalConfig)
    provenance: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        for name in CANAL_ARRAYS:
            set_(self, name, read_only(getattr(self, name), np.int8 if name == "handedness" else float))
        for name in ("gripper", "demonstrations"):
            if getattr(self, name) is not None:
                set_(self, name, read_only(getattr(self, name)))
        if not isinstance(self.config, CanalConfig):
            raise type_error(f"config is a {type(self.config).__name__}", "Canal", "Pass a CanalConfig")
        self._check_shapes()
        # Plain-Python copies for the controller's per-tick queries (numpy is slow on 3-vectors).
        set_(self, "_s_list", self.s.tolist())
        set_(self, "_rows", self._row_tuples())
        set_(self, "_arcs", self._interval_arcs())

    # ----------------------------------------------------------------- construction checks
    def _check_shapes(self) -> None:
        n = len(self.s)
        expected = {
            "centers": (n, 3),
            "tangents": (n, 3),
            "radii": (n,),
            "x_axes": (n, 3),
            "y_axes": (n, 3),
            "handedness": (n,),
            "orientations": (n, 4),
            "orientation_spread": (n,),
        }
        if n < 2:
            raise CanalFileError(f"a canal needs at least 2 disks, got {n}")
        for name, shape in expected.items():
            if getattr(self, name).shape != shape:
                raise CanalFileError(f"field {name!r} has shape {getattr(self, name).shape}, expected {shape}")
        if self.gripper is not None and self.gripper.shape != (n,):
            raise CanalFileError(f"field 'gripper' has shape {self.gripper.shape}, expected ({n},)")
        if self.demonstrations is not None and (
            self.demonstrations.ndim != 3 or self.demonstrations.shape[1:] != (n, 3)
        ):
            raise CanalFileError(f"field 'demonstrations' has shape {self.demonstrations.shape}, expected (K, {n}, 3)")
        for name in CANAL_ARRAYS:
            if not np.isfinite(getattr(self, name)).all():
                raise CanalFileError(f"field {name!r} contains NaN or infinite values")
        if (np.diff(self.s) <= 0).any() or self.s[0] != 0.0:
            raise CanalFileError("arc lengths 's' must start at 0 and increase strictly")
        if (self.radii <= 0).any():
            raise CanalFileError("radii must be positive")
        lengths = {"s": self.s, "centers": self.centers, "radii": self.radii, "demonstrations": self.demonstrations}
        far = [name for name, v in lengths.items() if v is not None and not (np.abs(v) <= MAX_COORDINATE).all()]
        if far:
            raise CanalFileError(f"fields {far} hold values beyond {MAX_COORDINATE:g} m (or NaN)")
        if self.gripper is not None and not ((self.gripper >= 0.0) & (self.gripper <= 1.0)).all():
            raise CanalFileError("field 'gripper' has values outside [0, 1] (or NaN)")
        with np.errstate(over="ignore", invalid="ignore"):  # huge values just fail the checks
            frames = (self.tangents, self.x_axes, self.y_axes, self.orientations)
            unit = all(np.allclose(np.linalg.norm(v, axis=1), 1.0, atol=1e-6) for v in frames)
            pairs = ((self.tangents, self.x_axes), (self.tangents, self.y_axes), (self.x_axes, self.y_axes))
            orthogonal = all(np.allclose(np.einsum("ij,ij->i", a, b), 0.0, atol=1e-6) for a, b in pairs)
        if not (unit and orthogonal):
            raise CanalFileError("tangents, correction axes or orientations are not orthonormal unit vectors")

    def _row_tuples(self) -> list[tuple]:
        return [
            (tuple(c), tuple(t), tuple(x), tuple(y), float(r), tuple(q))
            for c, t, x, y, r, q in zip(
                self.centers.tolist(),
                self.tangents.tolist(),
                self.x_axes.tolist(),
                self.y_axes.tolist(),
                self.radii.tolist(),
                self.orientations.tolist(),
            )
        ]

    def _interval_arcs(self) -> list[tuple[tuple[float, float], ...]]:
        """Per interval, the slerp arcs of its tangents, x axes and orientations (fixed by the disks)."""
        rows = self._rows
        return [
            (slerp_arc(dot3(t0, t1)), slerp_arc(dot3(x0, x1)), slerp_arc(quaternion_dot(q0, q1)))
            for (_, t0, x0, _, _, q0), (_, t1, x1, _, _, q1) in zip(rows[:-1], rows[1:])
        ]

    # ----------------------------------------------------------------------- basic facts
    @property
    def n_disks(self) -> int:
        """Number of stored disks N."""
        return len(self.s)

    @property
    def length(self) -> float:
        """Arc length of the directrix, metres."""
        return float(self.s[-1])

    @property
    def spacing(self) -> float:
        """Mean distance between neighbouring disks along the directrix, metres."""
        return self.length / (self.n_disks - 1)

    def clip_s(self, s: float) -> float:
        """``s`` limited to ``[0, length]``; NaN maps to 0."""
        if not s == s:  # NaN
            return 0.0
        return min(max(float(s), 0.0), self._s_list[-1])

    def _locate(self, s: float) -> tuple[int, float]:
        """Interval index ``i`` in ``[0, N-2]`` and weight ``t`` in [0, 1] of ``s`` (:meth:`clip_s` applied)."""
        s_list = self._s_list
        i = bisect.bisect_right(s_list, s) - 1
        i = min(max(i, 0), len(s_list) - 2)
        s0, s1 = s_list[i], s_list[i + 1]
        return i, (s - s0) / (s1 - s0)

    def index_at(self, s: float) -> int:
        """Index of the stored disk nearest to arc length ``s`` (clipped to the canal)."""
        i, t = self._locate(self.clip_s(s))
        return i + 1 if t > 0.5 else i

    # ------------------------------------------------------------------- interpolation
    def disk_at(self, s: float) -> Disk:
        """The disk at any arc length ``s`` (clipped to ``[0, length]``), interpolated.

        Centre and radius are linear between stored disks; tangent, correction axes and
        orientation are slerped, then the axes are re-orthogonalised against the tangent.
        """
        s = self.clip_s(s)
        i, t = self._locate(s)
        c0, t0, x0, y0, r0, q0 = self._rows[i]
        c1, t1, x1, y1, r1, q1 = self._rows[i + 1]
        tangent_arc, x_arc, orientation_arc = self._arcs[i]
        u = 1.0 - t
        center = (u * c0[0] + t * c1[0], u * c0[1] + t * c1[1], u * c0[2] + t * c1[2])
        tangent = slerp3_on_arc(t0, t1, t, tangent_arc)
        x_axis = unit3(in_plane3(slerp3_on_arc(x0, x1, t, x_arc), tangent))
        y_axis = cross3(tangent, x_axis)
        if y_axis[0] * y0[0] + y_axis[1] * y0[1] + y_axis[2] * y0[2] < 0.0:
            y_axis = (-y_axis[0], -y_axis[1], -y_axis[2])
        return Disk(
            s=s,
            index=i + 1 if t > 0.5 else i,
            center=center,
            tangent=tangent,
            x_axis=x_axis,
            y_axis=y_axis,
            radius=u * r0 + t * r1,
            orientation=slerp_quaternion_on_arc(q0, q1, t, orientation_arc),
        )

    def point(self, s: float, rho: float, phi: float) -> np.ndarray:
        """The point with canal coordinates ``(rho, phi)`` on the disk at ``s``.

        Parameters
        ----------
        s : float
            Arc length, metres.
        rho : float
            Distance from the centre in units of the disk radius (1 = boundary).
        phi : float
            Angle from ``x_s`` towards ``y_s``, radians.

        Returns
        -------
        ndarray, shape (3,)
            World position, metres.
        """
        disk = self.disk_at(s)
        return np.array(point_on_disk(disk, rho, phi))

    def coordinates(self, p: np.ndarray, s: float) -> tuple[float, float]:
        """Canal coordinates ``(rho, phi)`` of point ``p`` (3,) on the disk at ``s``.

        The point is projected on the disk's plane first. ``rho`` = distance / radius,
        ``phi`` in ``(-pi, pi]``; a point at the centre has ``phi = 0``.
        """
        disk = self.disk_at(s)
        return coordinates_on_disk(disk, (float(p[0]), float(p[1]), float(p[2])))

    # ------------------------------------------------------------------------- file I/O
    def save(self, path: str | Path) -> Path:
        """Write the canal to an ``.npz`` file with a schema version, atomically; returns the path.

        The same canal always gives the same bytes (:func:`~canalsa.core.canal_file.write_canal`).

        Raises
        ------
        OutputError
            When the file cannot be written (the previous file, if any, is unchanged).
        """
        return write_canal(self, path)

    @classmethod
    def load(cls, path: str | Path) -> "Canal":
        """Read a canal written by :meth:`save` (:func:`~canalsa.core.canal_file.read_canal`).

        Raises
        ------
        CanalFileError
            When the file is missing, not an ``.npz``, not a canalsa canal, of another schema
            version, or has inconsistent fields.
        """
        return read_canal(path, cls)
