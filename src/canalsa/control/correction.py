"""Moving the target on a disk: the elastic boundary and the shrink-back after an excursion.

Corrections move the target in the disk's own coordinates ``(a, b)`` (metres along ``x_s`` and
``y_s`` from the centre). Inside the disk (distance ``r <= R``) a push moves it one for one.
Beyond the boundary the response is **elastic**: the target moves as if the push happened in a
*raw* space in which the excess ``e = r - R`` is stretched,

    e = overshoot * (1 - exp(-e_raw / overshoot)),

so the outward speed is scaled by ``1 - e / overshoot`` (full at the boundary, vanishing at the
limit), tangential motion along the boundary is not slowed, pulling back is immediate, and the
target never reaches ``R + overshoot``. A step is taken in raw space, so a straight push of
``T`` seconds lands on the same point at any tick rate. GeoSACS v2 scales each tick's step by an
elastic factor of 0.9 beyond the boundary instead, which depends on the tick rate.

After the user releases the stick outside the canal, the excess shrinks linearly with the arc
length travelled, to 0 after a *shrink-back window* (``shrink_back_disks`` disk spacings), so the
robot glides back to the canal's edge instead of jumping.
"""

from __future__ import annotations

import math

__all__ = ["elastic_excess", "raw_excess", "elastic_step", "shrink_back_excess"]

#: Largest excess, as a fraction of the overshoot, that raw_excess inverts (it diverges at 1).
_EXCESS_CEILING = 1.0 - 1e-12


def elastic_excess(raw: float, overshoot: float) -> float:
    """Excess beyond the boundary, metres, of a raw excess ``raw >= 0`` (metres)."""
    if overshoot <= 0.0:
        return 0.0
    return -overshoot * math.expm1(-raw / overshoot)


def raw_excess(excess: float, overshoot: float) -> float:
    """Inverse of :func:`elastic_excess` for ``0 <= excess < overshoot``, metres."""
    if overshoot <= 0.0:
        return 0.0
    return -overshoot * math.log1p(-min(excess / overshoot, _EXCESS_CEILING))


def elastic_step(
    a: float, b: float, da: float, db: float, radius: float, overshoot: float
) -> tuple[float, float, float]:
    """Move the in-disk point ``(a, b)`` by the push ``(da, db)`` with the elastic boundary.

    Parameters
    ----------
    a, b : float
        Offset of the target from the disk centre along ``x_s`` and ``y_s``, metres.
    da, db : float
        Requested displacement in the same axes, metres.
    radius : float
        Disk radius ``R``, metres.
    overshoot : float
        Largest excess beyond ``R``, metres (0 = a hard wall the target slides along).

    Returns
    -------
    tuple of 3 floats
        The new offset ``(a, b)`` and its distance from the centre, at most
        ``radius + overshoot`` (given exactly, e.g. ``radius`` on a hard wall, free of the
        rounding of ``hypot(a, b)``).
    """
    r = math.hypot(a, b)
    if r > radius:
        stretched = (radius + raw_excess(r - radius, overshoot)) / r
        a, b = a * stretched, b * stretched
    a, b = a + da, b + db
    r = math.hypot(a, b)
    if r > radius:
        distance = radius + elastic_excess(r - radius, overshoot)
        return a * distance / r, b * distance / r, distance
    return a, b, r


def shrink_back_excess(excess: float, travelled: float, window: float) -> float:
    """Excess allowed after travelling ``travelled`` metres of arc length since release.

    Parameters
    ----------
    excess : float
        Excess beyond the boundary when the stick was released, metres.
    travelled : float
        Arc length travelled since then (either direction), metres.
    window : float
        Shrink-back window, metres, > 0.

    Returns
    -------
    float
        ``excess * (1 - travelled / window)``, and 0 once ``travelled >= window``.
    """
    if travelled >= window:
        return 0.0
    return excess * (1.0 - travelled / window)
