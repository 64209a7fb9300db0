"""Settings of the shared controller: speeds, corrections, the elastic boundary, slow zones, safety.

:class:`ControllerConfig` is a frozen dataclass with defaults that work; load it from a TOML table
with :meth:`ControllerConfig.from_toml`. ``docs/controller.md`` lists every value with its unit.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

from ..typed_config import config_from_mapping, config_from_toml, is_number, is_real
from ..errors import ConfigError, brief

__all__ = ["ControllerConfig"]

_WHERE = "ControllerConfig"


@dataclass(frozen=True)
class ControllerConfig:
    """Settings of :class:`~canalsa.control.controller.SharedController`.

    Parameters
    ----------
    speed_levels : sequence of float
        Speeds along the canal, m/s, strictly increasing and positive; ``speed_up`` and
        ``speed_down`` step through them. Stored as a tuple.
    initial_speed_level : int
        Index into ``speed_levels`` at the start of a run.
    correction_speed : float
        Speed of the target on the disk per stick axis at full deflection, m/s.
    latch_mapping : bool
        Keep the input mapping chosen when a correction starts until the stick is released,
        even if the view frame changes meanwhile.
    overshoot : float
        How far beyond the disk boundary a correction may push the target, m (0 = hard wall).
    shrink_back_disks : int
        After a correction that left the canal, the allowed radius shrinks back to the
        boundary over this many disk spacings of arc length travelled, >= 1.
    reach : float
        How far beyond the disk boundary the stick may push the target while *reach* is held,
        m, at least ``overshoot`` (equal: reach adds nothing but the slower speed).
    reach_speed_factor : float
        Speed of the stick while reach is held, as a fraction of ``correction_speed``, in
        [0.01, 1].
    rotation_rate : float
        Speed of ``rotate_cw`` / ``rotate_ccw`` about the tool's approach axis, rad/s.
    tilt_rate : float
        Turning speed of the tool in orientation mode at full stick deflection, rad/s (>= 0);
        ``rotation_rate + tilt_rate`` is at most ``max_angular_speed``.
    max_tilt : float
        Largest angle by which orientation mode may turn the tool away from the orientation
        learned from the demonstrations, rad, in [0, pi].
    end_zone_length : float
        Length at each end of the canal in which progress slows, m.
    end_zone_factor : float
        Speed factor in the end zones, in (0, 1].
    wide_quantile : float
        Disks whose radius is above this quantile of the canal's radii count as wide, in [0, 1).
    wide_zone_factor : float
        Speed factor where the canal is wide, in (0, 1].
    spread_threshold : float
        Orientation spread between the demonstrations above which progress slows, rad.
    spread_zone_factor : float
        Speed factor where the orientation spread is high, in (0, 1].
    zone_ramp : float
        Length over which the speed factor ramps at the edge of a zone, m (>= 0).
    stick_timeout : float
        A stick value older than this counts as released, s.
    max_dt : float
        Longest time step integrated at once; longer steps are clamped to it and counted, s.
    max_speed : float
        Limit on the commanded Cartesian speed, m/s (``inf`` disables it); at least the top
        speed level and ``sqrt(2) * correction_speed``, so that it only catches faults.
    max_acceleration : float
        Limit on the commanded Cartesian acceleration, m/s^2 (``inf`` disables it).
    max_angular_speed : float
        Limit on the commanded tool's angular speed, rad/s (``inf`` disables it); at least
        ``rotation_rate``. Applied by the motion envelope (:mod:`canalsa.control.envelope`).
    max_jump : float
        Largest distance between two consecutive commanded positions, m, whatever ``dt``.
    max_angular_jump : float
        Largest angle between two consecutive commanded orientations, rad, whatever ``dt``.
    tracking_position_limit : float
        The tracking watchdog trips when the measured position is farther than this from the
        command for longer than ``tracking_grace``, m (``inf`` disables it).
    tracking_orientation_limit : float
        The same for the angle between measured and commanded orientation, rad.
    tracking_grace : float
        How long the tracking error may stay above its limits before the watchdog trips, s.
    approach_speed : float
        Top tool speed of the approach to the canal's start, m/s, at most ``max_speed``.
    approach_angular_speed : float
        Top angular speed of the approach, rad/s, at most ``max_angular_speed``.
    approach_max_distance : float
        The approach refuses a start farther than this from the arm (unless asked for a far
        approach, ``--approach-far``), m.

    Raises
    ------
    ConfigError
        For a value out of range or of the wrong type.
    """

    speed_levels: Sequence[float] = (0.03, 0.045, 0.06, 0.08, 0.1)
    initial_speed_level: int = 2
    correction_speed: float = 0.033
    latch_mapping: bool = True
    overshoot: float = 0.03
    shrink_back_disks: int = 10
    reach: float = 0.15
    reach_speed_factor: float = 0.5
    rotation_rate: float = 0.5
    tilt_rate: float = 0.5
    max_tilt: float = math.radians(45.0)
    end_zone_length: float = 0.05
    end_zone_factor: float = 0.5
    wide_quantile: float = 0.8
    wide_zone_factor: float = 0.75
    spread_threshold: float = 0.35
    spread_zone_factor: float = 0.75
    zone_ramp: float = 0.03
    stick_timeout: float = 0.25
    max_dt: float = 0.1
    max_speed: float = 0.25
    max_acceleration: float = 2.0
    max_angular_speed: float = 1.5
    max_jump: float = 0.02
    max_angular_jump: float = 0.1
    tracking_position_limit: float = 0.03
    tracking_orientation_limit: float = 0.35
    tracking_grace: float = 0.2
    approach_speed: float = 0.15
    approach_angular_speed: float = 0.5
    approach_max_distance: float = 0.5

    def __post_init__(self) -> None:
        object.__setattr__(self, "speed_levels", _speed_levels(self.speed_levels))
        level = self.initial_speed_level
        if isinstance(level, bool) or not isinstance(level, int) or not 0 <= level < len(self.speed_levels):
            raise ConfigError(
                f"initial_speed_level = {level!r} is not an index into {len(self.speed_levels)} speed levels",
                _WHERE,
                f"Use an integer from 0 to {len(self.speed_levels) - 1}",
            )
        if not isinstance(self.latch_mapping, bool):
            raise ConfigError(f"latch_mapping = {self.latch_mapping!r} is not true or false", _WHERE)
        disks = self.shrink_back_disks
        if isinstance(disks, bool) or not isinstance(disks, int) or disks < 1:
            raise ConfigError(f"shrink_back_disks = {disks!r} is not an integer >= 1", _WHERE, "Use e.g. 10")
        _positive(self, "correction_speed")
        _at_least_zero(self, "overshoot")
        _at_least_zero(self, "reach")
        if self.reach < self.overshoot:
            raise ConfigError(
                f"reach = {self.reach} m is below overshoot = {self.overshoot} m",
                _WHERE,
                "Make reach at least the overshoot (reach is how far past the edge the reach button goes)",
            )
        _at_least_zero(self, "rotation_rate")
        _at_least_zero(self, "tilt_rate")
        if not _number(self, "max_tilt") <= math.pi:
            raise ConfigError(f"max_tilt = {self.max_tilt!r} rad is above pi", _WHERE, "Use e.g. 0.785 (45 degrees)")
        _at_least_zero(self, "max_tilt")
        _at_least_zero(self, "end_zone_length")
        _at_least_zero(self, "spread_threshold")
        _at_least_zero(self, "zone_ramp")
        _positive(self, "stick_timeout")
        _positive(self, "max_dt")
        _positive(self, "max_speed", allow_inf=True)
        _positive(self, "max_acceleration", allow_inf=True)
        for name in ("max_angular_speed", "max_jump", "max_angular_jump", "tracking_position_limit",
                     "tracking_orientation_limit"):
            _positive(self, name, allow_inf=True)
        for name in ("tracking_grace", "approach_speed", "approach_angular_speed", "approach_max_distance"):
            _positive(self, name)
        for name in ("end_zone_factor", "wide_zone_factor", "spread_zone_factor", "reach_speed_factor"):
            value = _number(self, name)
            if not 0.01 <= value <= 1.0:
                raise ConfigError(f"{name} = {value!r} is outside [0.01, 1]", _WHERE, "Use a speed factor like 0.5")
        fastest = max(self.speed_levels[-1], math.sqrt(2.0) * self.correction_speed)
        if fastest > self.max_speed:
            raise ConfigError(
                f"max_speed = {self.max_speed} m/s is below the fastest requested motion ({fastest:.4g} m/s: "
                "the top speed level, or a diagonal correction at sqrt(2) x correction_speed)",
                _WHERE,
                "Raise max_speed or lower the speed levels and correction_speed, so the limit only catches faults",
            )
        _at_most(self, "approach_speed", "max_speed")
        _at_most(self, "approach_angular_speed", "max_angular_speed")
        if self.rotation_rate + self.tilt_rate > self.max_angular_speed:
            raise ConfigError(
                f"rotation_rate + tilt_rate = {self.rotation_rate + self.tilt_rate} rad/s is above "
                f"max_angular_speed = {self.max_angular_speed} rad/s (both turns may act at once)",
                _WHERE,
                "Lower rotation_rate or tilt_rate, or raise max_angular_speed",
            )
        quantile = _number(self, "wide_quantile")
        if not 0.0 <= quantile < 1.0:
            raise ConfigError(f"wide_quantile = {quantile!r} is outside [0, 1)", _WHERE, "Use e.g. 0.8")

    @property
    def initial_speed(self) -> float:
        """Speed of the initial level, m/s."""
        return self.speed_levels[self.initial_speed_level]

    @classmethod
    def from_mapping(cls, mapping: Mapping[str, Any], where: str = "controller configuration") -> "ControllerConfig":
        """Build from a plain mapping (for example a parsed TOML table), checking keys and types."""
        return config_from_mapping(cls, mapping, where)

    @classmethod
    def from_toml(cls, path: str | Path, table: str | None = "controller") -> "ControllerConfig":
        """Read from the ``[controller]`` table (or another, or the whole file with ``None``) of a TOML file."""
        return config_from_toml(cls, path, table)


def _number(config: ControllerConfig, name: str, allow_inf: bool = False) -> float:
    value = getattr(config, name)
    if not is_real(value) or value != value:  # not a number, or NaN
        raise ConfigError(f"{name} = {brief(value)} is not a number", _WHERE)
    if not is_number(value) and not (allow_inf and value == math.inf):
        raise ConfigError(f"{name} = {brief(value)} is not finite", _WHERE, "Use a finite number")
    object.__setattr__(config, name, float(value))
    return float(value)


def _positive(config: ControllerConfig, name: str, allow_inf: bool = False) -> None:
    if not _number(config, name, allow_inf) > 0.0:
        raise ConfigError(f"{name} = {getattr(config, name)!r} must be positive", _WHERE)


def _at_most(config: ControllerConfig, name: str, limit: str) -> None:
    if getattr(config, name) > getattr(config, limit):
        raise ConfigError(
            f"{name} = {getattr(config, name)} is above {limit} = {getattr(config, limit)}",
            _WHERE,
            f"Lower {name} or raise {limit}",
        )


def _at_least_zero(config: ControllerConfig, name: str) -> None:
    if not _number(config, name) >= 0.0:
        raise ConfigError(f"{name} = {getattr(config, name)!r} must not be negative", _WHERE)


def _speed_levels(levels: object) -> tuple[float, ...]:
    if isinstance(levels, (str, bytes)) or not isinstance(levels, Sequence) or len(levels) == 0:
        raise ConfigError(f"speed_levels = {levels!r} is not a list of speeds", _WHERE, "Use e.g. [0.03, 0.06, 0.1]")
    values = []
    for value in levels:
        if not is_number(value) or value <= 0.0:
            raise ConfigError(f"speed level {brief(value)} is not a positive speed in m/s", _WHERE)
        values.append(float(value))
    if any(b <= a for a, b in zip(values, values[1:])):
        raise ConfigError(f"speed_levels = {values} do not increase strictly", _WHERE, "Sort them, slowest first")
    return tuple(values)
