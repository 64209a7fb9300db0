"""The participant's thumb: noisy, limited pushes through the stick's deadzone.

:class:`Hand` turns what the participant means to push (a unit stick direction and a size in
[0, 1]) into what the device reports: the deflection lies between the edge of the deadzone and
the participant's maximum deflection, its direction and size wander with slow noise (an
Ornstein-Uhlenbeck process, as a thumb drifts), and the device applies its scaled radial
deadzone (:func:`canalsa.devices.profile.shape_stick`, linear response).
"""

from __future__ import annotations

import math

import numpy as np

from ..devices.stick import shape_stick
from .participant import Participant

__all__ = ["SMALLEST_PUSH", "Hand"]

#: The gentlest deliberate push, as a share of the range between the deadzone and the maximum.
SMALLEST_PUSH = 0.15


class Hand:
    """Noisy pushes of one participant.

    Parameters
    ----------
    participant : Participant
    rng : numpy.random.Generator
        The participant's noise stream.
    """

    def __init__(self, participant: Participant, rng: np.random.Generator):
        self.participant = participant
        self._rng = rng
        self._angle = 0.0
        self._scale = 0.0

    def push(self, direction: np.ndarray, size: float, dt: float) -> tuple[float, float]:
        """The stick the device reports for a push.

        Parameters
        ----------
        direction : ndarray, shape (2,)
            Unit stick direction meant (right, forward).
        size : float
            How hard, in [0, 1]: 0 the gentlest deliberate push, 1 the participant's maximum.
        dt : float
            Time since the previous push, s (advances the noise).

        Returns
        -------
        tuple of 2 float
            ``(jx, jy)`` after the deadzone, each in [-1, 1].
        """
        p = self.participant
        self._advance_noise(dt)
        size = SMALLEST_PUSH + (1.0 - SMALLEST_PUSH) * min(max(size, 0.0), 1.0)
        magnitude = (p.deadzone + (p.max_deflection - p.deadzone) * size) * (1.0 + self._scale)
        magnitude = min(max(magnitude, 0.0), 1.0)
        c, s = math.cos(self._angle), math.sin(self._angle)
        x, y = float(direction[0]), float(direction[1])
        return shape_stick(magnitude * (c * x - s * y), magnitude * (s * x + c * y), p.deadzone, 1.0)

    def _advance_noise(self, dt: float) -> None:
        p = self.participant
        decay = math.exp(-max(dt, 0.0) / p.noise_time)
        spread = math.sqrt(1.0 - decay * decay)
        self._angle = decay * self._angle + spread * p.direction_noise * self._rng.standard_normal()
        self._scale = decay * self._scale + spread * p.magnitude_noise * self._rng.standard_normal()
