"""How the stick feels: deadzone, response curve and inversion (:class:`StickSettings`, :func:`shape_stick`)."""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from typing import Literal

from ..errors import ConfigError
from ..typed_config import is_number

__all__ = ["CURVES", "MAX_DEADZONE", "MIN_EXPONENT", "MAX_EXPONENT", "StickSettings", "shape_stick"]

#: Largest stick deadzone of a profile, fraction of full deflection.
MAX_DEADZONE = 0.9

#: Range of a profile's response curve exponent.
MIN_EXPONENT, MAX_EXPONENT = 0.2, 5.0

#: Smallest normal float: shorter deflections and outputs are zero (see :func:`shape_stick`).
_SMALLEST_NORMAL = sys.float_info.min

#: Named response curves and their exponents.
CURVES = {"linear": 1.0, "quadratic": 2.0, "cubic": 3.0}


@dataclass(frozen=True)
class StickSettings:
    """How the stick is read.

    Parameters
    ----------
    side : {"left", "right"}
        Which stick drives the corrections.
    deadzone : float
        Scaled radial deadzone, fraction of full deflection in [0, 0.9]: a smaller deflection gives
        zero, a larger one is rescaled from [deadzone, 1] to [0, 1] keeping its direction.
    exponent : float
        Response curve: the rescaled magnitude is raised to this power (1 linear, 2 quadratic,
        3 cubic), between 0.2 and 5. Above 1, small deflections give finer movements.
    invert_x, invert_y : bool
        Flip stick right/left or forward/back.
    """

    side: Literal["left", "right"] = "left"
    deadzone: float = 0.15
    exponent: float = 1.0
    invert_x: bool = False
    invert_y: bool = False

    def __post_init__(self) -> None:
        if self.side not in ("left", "right"):
            raise ConfigError(f"side = {self.side!r} is not a stick", "StickSettings", 'Use "left" or "right"')
        if not is_number(self.deadzone) or not 0.0 <= self.deadzone <= MAX_DEADZONE:
            raise ConfigError(
                f"deadzone = {self.deadzone!r} is out of range", "StickSettings",
                f"Use a fraction of full deflection from 0 to {MAX_DEADZONE} (e.g. 0.15)",
            )  # fmt: skip
        if not is_number(self.exponent) or not MIN_EXPONENT <= self.exponent <= MAX_EXPONENT:
            raise ConfigError(
                f"exponent = {self.exponent!r} is out of range", "StickSettings",
                f"Use a response curve exponent from {MIN_EXPONENT} to {MAX_EXPONENT} (1 is linear)",
            )  # fmt: skip
        for name in ("invert_x", "invert_y"):
            if not isinstance(getattr(self, name), bool):
                raise ConfigError(f"{name} = {getattr(self, name)!r} is not true or false", "StickSettings")



def shape_stick(x: float, y: float, deadzone: float, exponent: float) -> tuple[float, float]:
    """Scaled radial deadzone followed by a power response curve, keeping the direction.

    With ``m = min(|(x, y)|, 1)``: ``m < deadzone`` gives ``(0, 0)``; otherwise the output
    magnitude is ``((m - deadzone) / (1 - deadzone)) ** exponent`` along ``(x, y) / |(x, y)|``.
    The output is continuous in the input and never longer than 1.

    A deflection or an output shorter than the smallest normal float (about 2.2e-308) gives
    ``(0, 0)``: subnormal numbers have too few digits to carry a direction (a reading of
    (3e-66, 3e-66) shaped with exponent 4.9 would otherwise come out at 45.005 degrees).

    Parameters
    ----------
    x, y : float
        Raw deflection, each in [-1, 1] (square pads may reach a magnitude of sqrt(2)).
    deadzone : float
        In [0, 1).
    exponent : float
        Positive.

    Returns
    -------
    tuple of float

    Raises
    ------
    ConfigError
        If ``deadzone`` or ``exponent`` is outside its range.
    """
    if not 0.0 <= deadzone < 1.0 or not exponent > 0.0:
        raise ConfigError(
            f"deadzone = {deadzone!r}, exponent = {exponent!r} cannot shape a stick", "shape_stick",
            "Use a deadzone in [0, 1) and a positive exponent",
        )  # fmt: skip
    magnitude = math.hypot(x, y)
    if not math.isfinite(magnitude) or magnitude <= deadzone or magnitude < _SMALLEST_NORMAL:
        return (0.0, 0.0)
    out = ((min(magnitude, 1.0) - deadzone) / (1.0 - deadzone)) ** exponent
    if out < _SMALLEST_NORMAL:
        return (0.0, 0.0)
    return (x / magnitude * out, y / magnitude * out)
