"""How the stick feels: deadzone, response curve and inversion (:class:`StickSettings`, :func:`shape_stick`)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

__all__ = ["CURVES", "StickSettings", "shape_stick"]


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


def shape_stick(x: float, y: float, deadzone: float, exponent: float) -> tuple[float, float]:
    """Scaled radial deadzone followed by a power response curve, keeping the direction.

    With ``m = min(|(x, y)|, 1)``: ``m < deadzone`` gives ``(0, 0)``; otherwise the output
    magnitude is ``((m - deadzone) / (1 - deadzone)) ** exponent`` along ``(x, y) / |(x, y)|``.
    The output is continuous in the input and never longer than 1.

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
    """
    magnitude = math.hypot(x, y)
    if not math.isfinite(magnitude) or magnitude <= deadzone or magnitude == 0.0:
        return (0.0, 0.0)
    scaled = (min(magnitude, 1.0) - deadzone) / (1.0 - deadzone)
    gain = scaled**exponent / magnitude
    return (x * gain, y * gain)
