"""How a canal is smoothed: :class:`SmoothingConfig`."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from ...errors import ConfigError
from ...typed_config import is_integer, is_number

__all__ = ["SmoothingConfig"]


@dataclass(frozen=True)
class SmoothingConfig:
    """How a canal is smoothed; the defaults work for arm tasks.

    Attributes
    ----------
    end_fraction : float
        Fraction of the arc length, at each end, whose tangents are exactly aligned (at most;
        see ``max_end_deviation``).
    transition_fraction : float
        Shortest fraction of the arc length, inward of each aligned end, over which the
        reference tangent turns back from the aligned direction to the directrix's own
        (smoothstep); longer where ``max_transition_turn`` asks for it.
    end_window : int
        Number of tangents at each end whose mean classifies the end; they are always aligned.
    vertical_threshold : float
        Radians. A mean end tangent within this angle of ``±z`` is vertical (horizontal disk).
    max_end_deviation : float
        Radians. The aligned part of an end stops before the first disk, counted from the end
        and beyond the ``end_window`` classified disks, whose directrix tangent is more than
        this from the aligned tangent.
    max_transition_turn : float
        Radians per disk spacing. Largest turn the transition adds to the directrix's own: the
        transition is lengthened until its smoothstep turns the reference by at most this much
        per disk, up to half the free interior.
    smoothness_length : float
        Length scale ``l`` of the smoothness term, in median disk radii: the optimiser trades
        ``|n - n_ref|^2`` against ``l^4 |n''|^2``, so bends of the tangents shorter than
        ``l`` are rounded off and a bend of radius R moves the tangent by about ``(l/R)^2``.
    crossing_weight : float
        Weight of the separation condition of disk pairs, per spacing of violation, relative
        to the unit weight of keeping the tangents at their reference.
    crossing_margin : float
        Required clearance of a disk in front of the plane of a disk behind it, as a fraction
        of their arc-length distance.
    max_iterations : int
        Largest number of residual evaluations of each optimisation round.
    reduce_radius : bool
        Lower the radius where crossings remain after the optimisation (last resort).
    """

    end_fraction: float = 0.2
    transition_fraction: float = 0.1
    end_window: int = 10
    vertical_threshold: float = math.pi / 4
    max_end_deviation: float = math.radians(60.0)
    max_transition_turn: float = math.radians(5.0)
    smoothness_length: float = 0.3
    crossing_weight: float = 30.0
    crossing_margin: float = 0.05
    max_iterations: int = 50
    reduce_radius: bool = True

    def __post_init__(self) -> None:
        self._check_types()
        checks = [
            (0.0 < self.end_fraction <= 0.45, "end_fraction", "a fraction in (0, 0.45]"),
            (0.0 <= self.transition_fraction < 0.5, "transition_fraction", "a fraction in [0, 0.5)"),
            (
                self.end_fraction + self.transition_fraction <= 0.5,
                "transition_fraction",
                "end_fraction + transition_fraction <= 0.5, so the two ends do not overlap",
            ),
            (self.end_window >= 1, "end_window", "at least 1 tangent"),
            (0.0 < self.vertical_threshold < math.pi / 2, "vertical_threshold", "an angle in (0, pi/2) rad"),
            (0.0 < self.max_end_deviation < math.pi / 2, "max_end_deviation", "an angle in (0, pi/2) rad"),
            (0.0 < self.max_transition_turn <= math.pi / 4, "max_transition_turn", "an angle in (0, pi/4] rad"),
            (0.0 <= self.smoothness_length <= 10.0, "smoothness_length", "0 to 10 median radii"),
            (self.crossing_weight > 0.0, "crossing_weight", "a weight > 0"),
            (0.0 < self.crossing_margin < 0.5, "crossing_margin", "a fraction in (0, 0.5)"),
            (self.max_iterations >= 1, "max_iterations", "at least 1"),
        ]
        for ok, name, allowed in checks:
            if not ok:
                raise ConfigError(
                    f"{name} = {getattr(self, name)!r} is out of range", "SmoothingConfig", f"Use {allowed}"
                )

    def _check_types(self) -> None:
        """Every field a finite number (an integer where one is counted, a bool for the switch)."""
        kinds = {"int": (is_integer, "an integer"), "bool": (_is_bool, "true or false")}
        for field in fields(self):
            check, kind = kinds.get(field.type, (is_number, "a finite number"))
            value = getattr(self, field.name)
            if not check(value):
                raise ConfigError(f"{field.name} = {value!r} is not {kind}", "SmoothingConfig", f"Use {kind}")


def _is_bool(value: object) -> bool:
    return isinstance(value, bool)
