"""Checks every robot applies to a command before it moves (the control loop never raises).

A robot that gets a bad command holds its last good target and reports the reason in
``RobotState.error``; these functions give that reason, in the same words for every robot.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["MAX_COMMAND_DT", "PoseTarget", "dt_problem", "checked_pose"]

#: Longest time step a robot accepts in one command, seconds.
MAX_COMMAND_DT = 10.0


@dataclass(frozen=True)
class PoseTarget:
    """A checked command: finite position (3,) m, unit scalar-last quaternion (4,), gripper in [0, 1]."""

    position: np.ndarray
    orientation: np.ndarray
    gripper: float


def _as_vector(values, size: int) -> tuple[np.ndarray, list[float]] | None:
    """``values`` as a new float array of shape (size,) and its components as floats.

    None if it is not ``size`` finite numbers.
    """
    if isinstance(values, np.ndarray) and values.dtype.kind in "biufc":  # without NumPy's generic conversion
        if values.dtype.kind == "c":
            return None
        array = values.astype(float)
    else:
        try:
            array = np.array(values, dtype=float)
        except (TypeError, ValueError, OverflowError):
            return None
    if array.shape != (size,):
        return None
    components = array.tolist()  # plain floats: cheaper to check than with NumPy on so few
    return (array, components) if all(map(math.isfinite, components)) else None


def _as_number(value) -> float:
    """``value`` as a float; NaN if it is not one number."""
    try:
        if isinstance(value, (float, int)):
            return float(value)
        return float(value) if np.ndim(value) == 0 else math.nan
    except (TypeError, ValueError, OverflowError):
        return math.nan


def dt_problem(dt, consequence: str) -> str:
    """Why ``dt`` is not a usable time step ("" when it is); ``consequence`` ends the message."""
    try:
        seconds = float(dt)
    except (TypeError, ValueError):
        seconds = float("nan")
    if math.isfinite(seconds) and 0.0 <= seconds <= MAX_COMMAND_DT:
        return ""
    return f"rejected dt={dt!r}: need 0 <= dt <= {MAX_COMMAND_DT} s; {consequence}"


def checked_pose(position, orientation, gripper) -> PoseTarget | str:
    """The command as a :class:`PoseTarget`, or the reason it is rejected.

    The quaternion is normalised and the gripper clipped to [0, 1].
    """
    target, turn = _as_vector(position, 3), _as_vector(orientation, 4)
    closure = _as_number(gripper)
    norm = 0.0
    if turn is not None:
        x, y, z, w = turn[1]
        norm = math.sqrt(x * x + y * y + z * z + w * w)
    if target is None or turn is None or not math.isfinite(closure) or norm < 1e-6:
        return (
            f"rejected command position={position!r} orientation={orientation!r} gripper={gripper!r}: "
            "need finite position (3,), non-zero finite quaternion (4,) and finite gripper; holding the last target"
        )
    return PoseTarget(target[0], turn[0] / norm, min(max(closure, 0.0), 1.0))
