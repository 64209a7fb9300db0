"""Time-based progress along the canal, slowed in zones where interaction or uncertainty is high.

The robot advances at the speed of the selected level times a *speed factor* ``f(s)`` in (0, 1]:
1 in the open, lower near the ends (where the user grasps and places), where the canal is wide and
where the demonstrations' orientations disagree. ``f`` is piecewise linear between the disks and
ramps smoothly at the edges of the zones.

Progress is integrated exactly, whatever the tick rate: with the *nominal arc length*
``u(s) = integral from 0 to s of ds' / f(s')`` (metres), moving at level speed ``v`` for ``dt``
seconds adds exactly ``v dt`` to ``u``. On each interval ``f = f_i + k (s - s_i)`` so
``u - u_i = log(1 + k (s - s_i) / f_i) / k`` and back ``s - s_i = f_i expm1(k (u - u_i)) / k``.
"""

from __future__ import annotations

import bisect
import math

import numpy as np

from ..core.canal import Canal
from ..core.geometry import read_only
from .controller_config import ControllerConfig

__all__ = ["zone_factors", "ProgressProfile"]


def zone_factors(canal: Canal, config: ControllerConfig) -> np.ndarray:
    """Speed factor of every disk, in (0, 1].

    The end zones, the wide disks (radius above ``wide_quantile`` of the radii) and the disks
    with high orientation spread each get their factor; where zones overlap the smallest wins.
    A moving average over ``zone_ramp`` then turns each edge into a linear ramp centred on it.

    Parameters
    ----------
    canal : Canal
    config : ControllerConfig

    Returns
    -------
    ndarray, shape (N,)
    """
    s = canal.s
    factors = np.ones(canal.n_disks)
    near_end = (s <= config.end_zone_length) | (s >= canal.length - config.end_zone_length)
    factors[near_end] = np.minimum(factors[near_end], config.end_zone_factor)
    wide_radius = float(np.quantile(canal.radii, config.wide_quantile))
    wide = canal.radii > wide_radius * (1.0 + 1e-9)
    factors[wide] = np.minimum(factors[wide], config.wide_zone_factor)
    uncertain = canal.orientation_spread > config.spread_threshold
    factors[uncertain] = np.minimum(factors[uncertain], config.spread_zone_factor)
    half = min(int(round(config.zone_ramp / (2.0 * canal.spacing))), canal.n_disks)  # a ramp longer than the canal
    if half > 0:
        padded = np.pad(factors, half, mode="edge")
        factors = np.convolve(padded, np.ones(2 * half + 1), mode="valid") / (2 * half + 1)
    return factors


class ProgressProfile:
    """The speed factor along a canal and the exact map between arc length and nominal arc length.

    Parameters
    ----------
    canal : Canal
    config : ControllerConfig
    """

    def __init__(self, canal: Canal, config: ControllerConfig) -> None:
        self.factors = read_only(zone_factors(canal, config))
        """ndarray, shape (N,), read-only: speed factor at each disk."""
        self._s = canal.s.tolist()
        self._f = self.factors.tolist()
        self._k = [
            (f1 - f0) / (s1 - s0) for s0, s1, f0, f1 in zip(self._s, self._s[1:], self._f, self._f[1:])
        ]
        u = [0.0]
        for i, k in enumerate(self._k):
            u.append(u[-1] + _nominal_step(self._s[i + 1] - self._s[i], self._f[i], k))
        self._u = u
        self._length = self._s[-1]

    @property
    def nominal_length(self) -> float:
        """Nominal arc length of the whole canal, metres: its length at speed factor 1."""
        return self._u[-1]

    def factor_at(self, s: float) -> float:
        """Speed factor at arc length ``s`` (clipped to the canal)."""
        s = min(max(s, 0.0), self._length)
        i = _interval(self._s, s)
        return self._f[i] + self._k[i] * (s - self._s[i])

    def nominal_at(self, s: float) -> float:
        """Nominal arc length ``u(s)``, metres."""
        s = min(max(s, 0.0), self._length)
        i = _interval(self._s, s)
        return self._u[i] + _nominal_step(s - self._s[i], self._f[i], self._k[i])

    def arc_length_at(self, u: float) -> float:
        """Arc length ``s`` of nominal arc length ``u`` (clipped to the canal), metres."""
        if u <= 0.0:
            return 0.0
        if u >= self._u[-1]:
            return self._length
        i = _interval(self._u, u)
        k, f = self._k[i], self._f[i]
        du = u - self._u[i]
        ds = f * du if k == 0.0 else f * math.expm1(k * du) / k
        return min(self._s[i] + ds, self._s[i + 1])


def _interval(values: list[float], x: float) -> int:
    """Index ``i`` in ``[0, len(values) - 2]`` of the interval of sorted ``values`` holding ``x``."""
    return min(max(bisect.bisect_right(values, x) - 1, 0), len(values) - 2)


def _nominal_step(ds: float, f: float, k: float) -> float:
    """``integral from 0 to ds of dx / (f + k x)``, metres."""
    if k == 0.0:
        return ds / f
    return math.log1p(k * ds / f) / k
