"""A profile's speed limits and how they cap the controller's speeds."""

from __future__ import annotations

from dataclasses import dataclass, replace

from ..control.controller_config import ControllerConfig

__all__ = ["MAX_SPEED_LIMIT", "SpeedLimits", "apply_speed_limits"]


#: Largest speed, m/s, a profile may ask for; the controller's own safety limits still apply.
MAX_SPEED_LIMIT = 0.5


@dataclass(frozen=True)
class SpeedLimits:
    """The user's maximum speeds, m/s.

    Parameters
    ----------
    max_progress_speed : float
        Cap on the speed along the canal (the robot moving by itself), m/s.
    correction_speed : float
        Speed of a correction per stick axis at full deflection, m/s
        (:attr:`~canalsa.control.controller_config.ControllerConfig.correction_speed`).
    """

    max_progress_speed: float = 0.10
    correction_speed: float = 0.033


def apply_speed_limits(config: ControllerConfig, speeds: SpeedLimits) -> ControllerConfig:
    """The controller settings with a user's speed limits applied.

    The cap ``speeds.max_progress_speed`` becomes the top speed level, replacing the levels at
    or above it (so a cap above the fastest level adds one); the correction speed becomes
    ``speeds.correction_speed``.

    Parameters
    ----------
    config : ControllerConfig
    speeds : SpeedLimits

    Returns
    -------
    ControllerConfig
    """
    cap = speeds.max_progress_speed
    levels = [level for level in config.speed_levels if level < cap] + [cap]
    initial = min(config.initial_speed_level, len(levels) - 1)
    return replace(config, speed_levels=tuple(levels), initial_speed_level=initial, correction_speed=speeds.correction_speed)
