"""Views of the ``mujoco.MjData`` arrays the simulated robot and its IK use on every tick."""

from __future__ import annotations

import mujoco

__all__ = ["DataViews"]


class DataViews:
    """The arrays of a ``mujoco.MjData`` read and written every tick, looked up once.

    Each attribute of ``MjData`` builds a new NumPy view of its buffer on every access; these
    are the same views kept (the buffers live as long as the ``MjData``; ``mj_resetData``
    overwrites them in place).

    Parameters
    ----------
    data : mujoco.MjData
    site : int
        The end-effector site's id.

    Attributes
    ----------
    data : mujoco.MjData
    qpos : ndarray, shape (nq,)
    ctrl : ndarray, shape (nu,)
    site_xpos : ndarray, shape (3,)
        The end-effector site's position, m.
    site_xmat : ndarray, shape (9,)
        Its rotation matrix, row-major.
    """

    def __init__(self, data: mujoco.MjData, site: int) -> None:
        self.data = data
        self.qpos = data.qpos
        self.ctrl = data.ctrl
        self.site_xpos = data.site_xpos[site]
        self.site_xmat = data.site_xmat[site]
