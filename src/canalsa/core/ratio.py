"""The ratio rule: carry a point from one disk to another keeping its canal coordinates.

After a correction the robot resumes from where the user left it. Its canal coordinates
``(rho, phi)`` (distance from the centre relative to the radius, angle in the disk's correction
axes) are kept while it advances, so a point one third of the way to the boundary on the user's
side stays one third of the way to the boundary on that side as the canal widens or narrows.
"""

from __future__ import annotations

import numpy as np

from .canal import Canal

__all__ = ["carry_point"]


def carry_point(canal: Canal, p: np.ndarray, s_from: float, s_to: float) -> np.ndarray:
    """Move point ``p`` from the disk at ``s_from`` to the disk at ``s_to`` by the ratio rule.

    Parameters
    ----------
    canal : Canal
    p : ndarray, shape (3,)
        A point on (or projected onto) the disk at ``s_from``, metres.
    s_from, s_to : float
        Arc lengths of the two disks, metres.

    Returns
    -------
    ndarray, shape (3,)
        The point with the same ``(rho, phi)`` on the disk at ``s_to``, metres.
    """
    rho, phi = canal.coordinates(p, s_from)
    return canal.point(s_to, rho, phi)
