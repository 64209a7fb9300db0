"""The GeoSACS authors' baseline mapping: stick right along ``-y_s``, forward along ``-x_s``."""

from __future__ import annotations

from typing import ClassVar

from .fixed import FixedAxesMapping
from .mapped_axes import MappedAxes

__all__ = ["GeoSACSAxesMapping"]


class GeoSACSAxesMapping(FixedAxesMapping):
    """The GeoSACS authors' baseline: stick right along ``-y_s``, stick forward along ``-x_s``.

    Their teleoperation node assigns, "for user convenience", the joystick's ``axes[0]``
    (positive to the left, ROS convention) to ``y_s`` with sign +1 and ``axes[1]`` (positive
    forward) to ``x_s`` with sign -1. In canalsa's stick convention (``jx`` positive right,
    ``jy`` positive forward) that is ``a_x = y_s, d_x = -1`` and ``a_y = x_s, d_y = -1``
    (``case == "fixed"``). Like :class:`~canalsa.core.mapping.FixedAxesMapping`, whose checks
    and call it shares, it ignores the view frame and is stateless.
    """

    name: ClassVar[str] = "geosacs-axes"

    @staticmethod
    def _assign(x_s: tuple, y_s: tuple) -> MappedAxes:
        return MappedAxes._of_checked(y_s, -1.0, x_s, -1.0, "fixed")
