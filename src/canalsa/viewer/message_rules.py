"""What a viewer page may send: widget values (:class:`WidgetRule`), camera poses, a rate limit.

:class:`~canalsa.viewer.channel.ChannelGuard` applies these checks to every message a page sends;
a message that fails one raises :class:`Drop` and is dropped and counted.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

from ..errors import ConfigError

__all__ = ["MAX_TEXT_LENGTH", "OVER_LIMIT", "Drop", "TokenBucket", "WidgetRule", "check_camera"]

#: Longest text a page may type into a text field, characters.
MAX_TEXT_LENGTH = 256

class TokenBucket:
    """A rate limit: ``rate`` tokens a second, at most ``burst`` saved, one token per message.

    Parameters
    ----------
    rate : float
        Tokens added per second, Hz.
    burst : float
        Largest number of saved tokens.
    clock : callable() -> float
        Seconds (default :func:`time.monotonic`).
    """

    def __init__(self, rate: float, burst: float, clock: Callable[[], float] = time.monotonic):
        if not (rate > 0.0 and burst >= 1.0 and math.isfinite(rate) and math.isfinite(burst)):
            raise ConfigError(f"rate {rate!r} / burst {burst!r}", "TokenBucket", "Use a positive rate and a burst >= 1")
        self.rate, self.burst, self._clock = float(rate), float(burst), clock
        self._tokens, self._last = float(burst), clock()

    def take(self) -> bool:
        """Take a token; False (nothing taken) when the bucket is empty."""
        now = self._clock()
        self._tokens = min(self.burst, self._tokens + (now - self._last) * self.rate)
        self._last = now
        if self._tokens < 1.0:
            return False
        self._tokens -= 1.0
        return True


@dataclass(frozen=True)
class WidgetRule:
    """What a page may send about one widget.

    Attributes
    ----------
    kind : str
        ``"click"`` (a button: value ``True``), ``"hold"`` (a held button's repeats at
        ``frequency``, and its click), ``"number"`` (a finite value in [``low``, ``high``]) or ``"text"``
        (a string of at most :data:`MAX_TEXT_LENGTH` characters).
    owner : int or None
        The page whose own widget it is; None for a widget every page shows.
    controller_only : bool
        Only the page in control may use it (:attr:`ChannelGuard.may_control`).
    fast : callable(client_id) or None
        Called at once, in the filter, on a click (STOP), before the rate limit; the message
        is not passed on.
    frequency : float
        Hold repeat rate, Hz (``"hold"``).
    low, high : float
        Bounds of a ``"number"``.
    """

    kind: str
    owner: int | None = None
    controller_only: bool = False
    fast: Callable[[int], None] | None = None
    frequency: float = 0.0
    low: float = -math.inf
    high: float = math.inf

    def __post_init__(self):
        if self.kind not in ("click", "hold", "number", "text"):
            raise ConfigError(f"widget rule kind {self.kind!r}", "WidgetRule", "Use click, hold, number or text")

    def checked_value(self, value: object) -> object | None:
        """The value if a page may set it (cast to the widget's type), else None."""
        if self.kind in ("click", "hold"):  # a held button is also clicked when let go
            return True if value is True else None
        if self.kind == "number":
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                return None
            value = float(value)
            return value if math.isfinite(value) and self.low <= value <= self.high else None
        if self.kind == "text":
            return value if isinstance(value, str) and len(value) <= MAX_TEXT_LENGTH else None
        return None


OVER_LIMIT = "over the rate limit"


class Drop(Exception):
    """A message the filter does not pass on; ``reason`` says why (one short phrase)."""

    def __init__(self, reason: str):
        super().__init__(reason)
        self.reason = reason


_CAMERA_FIELDS = {
    "wxyz": 4,
    "position": 3,
    "look_at": 3,
    "up_direction": 3,
    "fov": 0,
    "near": 0,
    "far": 0,
    "image_height": -1,
    "image_width": -1,
}


def _finite(value: object) -> bool:
    return not isinstance(value, bool) and isinstance(value, (int, float)) and math.isfinite(value)


def check_camera(mapping: dict) -> None:
    if set(mapping) != set(_CAMERA_FIELDS):
        raise Drop("camera message with other fields")
    for name, size in _CAMERA_FIELDS.items():
        value = mapping[name]
        if size > 0:
            ok = isinstance(value, (list, tuple)) and len(value) == size and all(_finite(v) for v in value)
        elif size == 0:
            ok = _finite(value)
        else:
            ok = isinstance(value, int) and not isinstance(value, bool) and 0 <= value <= 1 << 16
        if not ok:
            raise Drop(f"camera field {name!r} malformed")
