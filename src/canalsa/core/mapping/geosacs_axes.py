"""The GeoSACS authors' baseline mapping: stick right along ``-y_s``, forward along ``-x_s``."""

from __future__ import annotations

from typing import ClassVar

from numpy.typing import ArrayLike

from .checks import components, read_disk_axes
from .mapped_axes import MappedAxes
from .view_frame import ViewFrame, check_view

__all__ = ["GeoSACSAxesMapping"]


class GeoSACSAxesMapping:
    """The GeoSACS authors' baseline: stick right along ``-y_s``, stick forward along ``-x_s``.

    Their teleoperation node assigns, "for user convenience", the joystick's ``axes[0]``
    (positive to the left, ROS convention) to ``y_s`` with sign +1 and ``axes[1]`` (positive
    forward) to ``x_s`` with sign -1. In canalsa's stick convention (``jx`` positive right,
    ``jy`` positive forward) that is ``a_x = y_s, d_x = -1`` and ``a_y = x_s, d_y = -1``. Like
    :class:`~canalsa.core.mapping.FixedAxesMapping` it ignores the view frame and is stateless.
    """

    name: ClassVar[str] = "geosacs-axes"

    def map(
        self,
        center: ArrayLike,
        tangent: ArrayLike,
        x_axis: ArrayLike,
        y_axis: ArrayLike,
        view: ViewFrame | None = None,
    ) -> MappedAxes:
        """Map stick right onto ``-y_s`` and stick forward onto ``-x_s``.

        Parameters
        ----------
        center : array_like, shape (3,)
            Disk centre, metres (checked, unused).
        tangent, x_axis, y_axis : array_like, shape (3,)
            Unit tangent and unit correction axes, mutually orthogonal.
        view : ViewFrame, optional
            Ignored; accepted so that every mapping has the same call.

        Returns
        -------
        MappedAxes
            With ``case == "fixed"``, ``a_x = y_s``, ``d_x = -1``, ``a_y = x_s``, ``d_y = -1``.

        Raises
        ------
        ConfigError
            If the disk vectors are not finite, unit and orthogonal.
        """
        where = "GeoSACSAxesMapping.map"
        components(center, "center", where)
        _, x, y = read_disk_axes(tangent, x_axis, y_axis, where)
        if view is not None:
            check_view(view, where)
        return MappedAxes(y, -1.0, x, -1.0, "fixed")

    def reset(self) -> None:
        """Nothing to forget: the mapping has no state."""
