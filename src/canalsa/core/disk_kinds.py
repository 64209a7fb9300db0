"""How a user sees a disk: the paper's angle bands, shared by the mapping, the users and the study.

With ``theta`` the angle between a disk's tangent (its normal) and world z, a disk is
**near-vertical** (it stands up, like a wall) when ``theta`` lies in :data:`VERTICAL_BAND`, and
**near-horizontal** otherwise. A near-vertical disk **faces the user** when the angle between the
user's forward and the ground projection of its horizontal-ish axis lies in :data:`FACING_BAND`.

:class:`~canalsa.core.mapping.DynamicMapping` takes these bands as its defaults (and adds
hysteresis); the simulated users (:mod:`canalsa.users`) and the direction-agreement measure
(:mod:`canalsa.study.direction_agreement`) classify disks with them, without hysteresis.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["VERTICAL_BAND", "FACING_BAND", "MIN_PROJECTION", "near_vertical"]

#: Angles (radians) between the tangent and world z inside which a disk is near-vertical.
VERTICAL_BAND = (math.pi / 3.0, 2.0 * math.pi / 3.0)

#: Angles (radians) between the user's forward and a near-vertical disk's horizontal axis inside
#: which the disk faces the user.
FACING_BAND = (math.pi / 6.0, 5.0 * math.pi / 6.0)

#: Shortest projection of a unit direction the user expects on the disk plane that still gives a
#: usable direction (``sin 5 deg``: the expectation is more than 5 degrees from the disk normal).
MIN_PROJECTION = math.sin(math.radians(5.0))


def near_vertical(tangent_z: np.ndarray | float) -> np.ndarray:
    """Whether disks are near-vertical, from the z components of their unit tangents.

    Parameters
    ----------
    tangent_z : float or ndarray, shape (N,)
        World-z component of each unit tangent (``cos theta``).

    Returns
    -------
    ndarray of bool, shape () or (N,)
        True where ``theta`` lies strictly inside :data:`VERTICAL_BAND`.
    """
    theta = np.arccos(np.clip(np.asarray(tangent_z, dtype=float), -1.0, 1.0))
    return (theta > VERTICAL_BAND[0]) & (theta < VERTICAL_BAND[1])
