"""Placing a canal in another robot's base frame: a translation and a turn about the vertical.

Demonstrations are recorded in the base frame of the arm that was taught. To run the task on
another arm (or the same arm bolted elsewhere) the canal is moved rigidly:
``p' = R_z(yaw) p + t``. Vertical stays vertical, so the end snapping of smoothing and the
dynamic mapping's horizontal/vertical classification are unchanged; disk frames, tangents and
tool orientations turn with the canal.

Text form (``canalsa build --place``, ``[placement]`` tables): ``"x y z yaw"`` with the
translation in metres and the yaw in radians, or in degrees with a ``deg`` suffix
(``"0.1 -0.2 0 90deg"``).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from .canal import Canal
from .rotations import compose_quaternions, normalise_quaternions, quaternions_from_rotvecs, rotate_vectors, rotation_matrices
from ..errors import ConfigError
from ..typed_config import is_number

__all__ = ["Placement", "place_canal"]


@dataclass(frozen=True)
class Placement:
    """A rigid move of a canal: turn by ``yaw`` about the base's z axis, then translate.

    Parameters
    ----------
    translation : tuple of 3 floats
        Metres, in the target robot's base frame.
    yaw : float
        Radians, counter-clockwise seen from above, about the base's z axis (through its origin).
    """

    translation: tuple[float, float, float] = (0.0, 0.0, 0.0)
    yaw: float = 0.0

    def __post_init__(self) -> None:
        values = (*self.translation, self.yaw)
        if len(self.translation) != 3 or not all(is_number(v) for v in values):
            raise ConfigError(f"placement {values} is not three finite metres and a finite yaw", "placement")
        if max(abs(float(v)) for v in self.translation) > 10.0:
            raise ConfigError(
                f"placement translation {self.translation} is beyond 10 m",
                "placement",
                "Give metres (not millimetres)",
            )
        object.__setattr__(self, "translation", tuple(float(v) for v in self.translation))
        object.__setattr__(self, "yaw", float(self.yaw))

    @classmethod
    def parse(cls, text: str) -> "Placement":
        """Read ``"x y z yaw"`` (metres; yaw in radians, or degrees with a ``deg`` suffix).

        Raises
        ------
        ConfigError
            For anything but four numbers.
        """
        fix = 'Write four numbers "x y z yaw": metres, and radians (or degrees as 90deg)'
        parts = str(text).replace(",", " ").split()
        if len(parts) != 4:
            raise ConfigError(f"placement {text!r} has {len(parts)} values, not 4", "--place", fix)
        try:
            x, y, z = (float(p) for p in parts[:3])
            yaw_text = parts[3].lower()
            yaw = math.radians(float(yaw_text.removesuffix("deg"))) if yaw_text.endswith("deg") else float(yaw_text)
        except ValueError:
            raise ConfigError(f"placement {text!r} is not four numbers", "--place", fix) from None
        return cls((x, y, z), yaw)

    @property
    def quaternion(self) -> np.ndarray:
        """The turn about z, a unit scalar-last quaternion (4,)."""
        return quaternions_from_rotvecs(np.array([0.0, 0.0, self.yaw]))[0]

    @property
    def matrix(self) -> np.ndarray:
        """The turn about z, a rotation matrix (3, 3)."""
        return rotation_matrices(self.quaternion)[0]

    def apply(self, points: np.ndarray) -> np.ndarray:
        """Placed points, shape like ``points`` (..., 3), metres."""
        points = np.asarray(points, dtype=float)
        return points @ self.matrix.T + np.asarray(self.translation)

    def then(self, other: "Placement") -> "Placement":
        """This placement followed by ``other``."""
        translation = rotate_vectors(other.quaternion, np.asarray(self.translation))[0] + np.asarray(other.translation)
        return Placement(tuple(translation), self.yaw + other.yaw)

    def describe(self) -> str:
        """``"x y z yaw"`` as :meth:`parse` reads it, yaw in degrees."""
        x, y, z = self.translation
        return f"{x:.4f} {y:.4f} {z:.4f} {math.degrees(self.yaw):.2f}deg"


def place_canal(canal: Canal, placement: Placement) -> Canal:
    """The canal moved by ``placement``: centres, frames, tool orientations and demonstrations.

    The provenance records the placement (composed with any earlier one).

    Parameters
    ----------
    canal : Canal
    placement : Placement

    Returns
    -------
    Canal
        Same radii, arc lengths, handedness, gripper and orientation spread.
    """
    matrix = placement.matrix
    orientations = normalise_quaternions(compose_quaternions(placement.quaternion, normalise_quaternions(canal.orientations)))
    orientations = _sign_continuous(orientations)
    earlier = canal.provenance.get("placement")
    total = placement if earlier is None else Placement(tuple(earlier["translation"]), earlier["yaw"]).then(placement)
    provenance = {**canal.provenance, "placement": {"translation": list(total.translation), "yaw": total.yaw}}
    return dataclasses.replace(
        canal,
        centers=placement.apply(canal.centers),
        tangents=canal.tangents @ matrix.T,
        x_axes=canal.x_axes @ matrix.T,
        y_axes=canal.y_axes @ matrix.T,
        orientations=orientations,
        demonstrations=None if canal.demonstrations is None else placement.apply(canal.demonstrations),
        provenance=provenance,
    )


def _sign_continuous(quaternions: np.ndarray) -> np.ndarray:
    """Flip signs so consecutive quaternions have a non-negative dot product (shape (N, 4))."""
    result = quaternions.copy()
    for k in range(1, len(result)):
        if np.dot(result[k], result[k - 1]) < 0:
            result[k] = -result[k]
    return result
