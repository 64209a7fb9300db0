"""The washing machine of the laundry task in MuJoCo: a box with a drum behind a round door."""

from __future__ import annotations

from .mujoco_parts import DECORATION, FURNITURE, add_box  # first: chooses MUJOCO_GL before mujoco loads

import mujoco  # noqa: E402
import numpy as np  # noqa: E402
from scipy.spatial.transform import Rotation  # noqa: E402

from ..core.geometry import WORLD_Z, quaternions_xyzw_to_wxyz  # noqa: E402
from ..errors import ConfigError  # noqa: E402
from ..tasks.scenes import Box, Opening  # noqa: E402

__all__ = ["add_drum_machine"]

_STEEL = (0.62, 0.65, 0.68, 1.0)
_PANEL = (0.25, 0.27, 0.30, 1.0)

# Drum lining and door details, metres.
_SLATS = 20
_SLAT_THICKNESS = 0.01
_CORNER_PLATE_DEPTH = 0.02


def _quat_wxyz(rotation: Rotation) -> list[float]:
    return quaternions_xyzw_to_wxyz(rotation.as_quat()).tolist()


def _opening_frame(opening: Opening) -> np.ndarray:
    """Columns (u, v, n): ``n`` the opening's normal, ``v`` world up, ``u = v x n``."""
    n = np.asarray(opening.normal, dtype=float)
    if np.count_nonzero(np.abs(n) > 1e-9) != 1 or abs(n[2]) > 0.5:
        raise ConfigError(
            f"opening normal {opening.normal} is not a horizontal world axis",
            f"opening {opening.name!r}",
            "Face the drum door along +-x or +-y",
        )
    v = WORLD_Z
    return np.column_stack([np.cross(v, n), v, n])


def add_drum_machine(spec: mujoco.MjSpec, box: Box, opening: Opening, rgba) -> None:
    """Add a box with a cylindrical drum behind a circular opening in one face.

    The body is five solid blocks around a square tunnel as wide as the drum; the drum is lined
    with :data:`_SLATS` flat slats whose inner faces lie on the cavity's cylinder; four plates
    in the front corners of the tunnel close the gaps between the round door and the square.

    Parameters
    ----------
    spec : mujoco.MjSpec
    box : Box
        The machine's body; one face lies in the opening's plane.
    opening : Opening
        The door (centre on that face, normal out of it), radius and depth of the drum.
    rgba : sequence of 4 float
        Colour of the machine's body.

    Raises
    ------
    ConfigError
        If the opening is not on a vertical face of the box or the drum does not fit inside.
    """
    frame = _opening_frame(opening)
    origin = np.asarray(opening.center, dtype=float)
    corners = np.array([box.lower, box.upper]) - origin
    ranges = np.sort(corners @ frame, axis=0)  # rows: min, max along u, v, n
    radius, depth = opening.radius, opening.depth
    half = radius + _SLAT_THICKNESS
    fits = (ranges[0, :2] < -half).all() and (ranges[1, :2] > half).all() and ranges[0, 2] < -depth
    if not fits or abs(ranges[1, 2]) > 1e-9:
        raise ConfigError(
            f"the drum (radius {radius}, depth {depth}) does not fit behind a face of the box",
            f"opening {opening.name!r} in box {box.name!r}",
            "Put the opening's centre on a face of the box, with the drum inside it",
        )

    def local_box(low, high, colour, contact=FURNITURE, name=""):
        low, high = np.asarray(low, dtype=float), np.asarray(high, dtype=float)
        center = origin + frame @ ((low + high) / 2)
        size = np.abs(frame) @ (high - low)
        add_box(spec.worldbody, center, size, colour, contact, name=name)

    (u0, v0, n0), (u1, v1, _) = ranges
    local_box((u0, v0, n0), (-half, v1, 0.0), rgba, name=f"{box.name}_side_a")
    local_box((half, v0, n0), (u1, v1, 0.0), rgba, name=f"{box.name}_side_b")
    local_box((-half, v0, n0), (half, -half, 0.0), rgba, name=f"{box.name}_below")
    local_box((-half, half, n0), (half, v1, 0.0), rgba, name=f"{box.name}_above")
    local_box((-half, -half, n0), (half, half, -depth), _STEEL, name=f"{box.name}_drum_back")
    _add_drum_slats(spec, origin, frame, radius, depth, box.name)
    _add_corner_plates(spec, origin, frame, radius, half, rgba, box.name)
    # A control panel above the door, for looks.
    local_box((-0.8 * half, v1 - 0.10, 0.0), (0.8 * half, v1 - 0.03, 0.005), _PANEL, DECORATION)


def _add_drum_slats(spec, origin, frame, radius, depth, name) -> None:
    width = 2 * (radius + _SLAT_THICKNESS) * np.tan(np.pi / _SLATS) * 1.05
    angles = [2 * np.pi * k / _SLATS for k in range(_SLATS)]
    _add_box_ring(spec, origin, frame, angles, radius + _SLAT_THICKNESS / 2, (_SLAT_THICKNESS, width, depth), _STEEL,
                  f"{name}_slat")  # fmt: skip


def _add_corner_plates(spec, origin, frame, radius, half, rgba, name) -> None:
    reach = half * np.sqrt(2) - radius + 0.01
    length = 2 * np.sqrt(2) * half - 2 * radius + 0.02
    angles = [np.pi / 4 + k * np.pi / 2 for k in range(4)]
    _add_box_ring(spec, origin, frame, angles, radius + reach / 2, (reach, length, _CORNER_PLATE_DEPTH), rgba,
                  f"{name}_corner")  # fmt: skip


def _add_box_ring(spec, origin, frame, angles, distance, size, rgba, prefix) -> None:
    """Boxes ``size`` (radial, tangential, depth; metres) around the axis ``frame[:, 2]``.

    Box k sits at ``angles[k]`` (radians, in the frame's x-y plane), its centre ``distance``
    metres from the axis and half its depth behind ``origin``; it is named ``prefix`` + k.
    """
    for k, angle in enumerate(angles):
        radial = frame @ np.array([np.cos(angle), np.sin(angle), 0.0])
        tangential = frame @ np.array([-np.sin(angle), np.cos(angle), 0.0])
        center = origin + distance * radial - size[2] / 2 * frame[:, 2]
        rotation = Rotation.from_matrix(np.column_stack([radial, tangential, frame[:, 2]]))
        add_box(spec.worldbody, center, size, rgba, name=f"{prefix}{k}", quat_wxyz=_quat_wxyz(rotation))
