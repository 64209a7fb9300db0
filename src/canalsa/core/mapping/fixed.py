"""Fixed axes: the stick drives the disk's own correction axes."""

from __future__ import annotations

from typing import ClassVar

from numpy.typing import ArrayLike

from .checks import components, read_disk_axes
from .mapped_axes import MappedAxes
from .view_frame import ViewFrame, check_view

__all__ = ["FixedAxesMapping"]


class FixedAxesMapping:
    """Fixed axes: stick right along ``x_s``, stick forward along ``y_s``.

    The naive fixed assignment (:class:`~canalsa.core.mapping.GeoSACSAxesMapping` is the one the
    GeoSACS authors used in their study). It ignores the view frame, so the on-screen or physical direction of a stick push depends
    on how the canal's axes happen to turn. Stateless.
    """

    name: ClassVar[str] = "fixed"

    def map(
        self,
        center: ArrayLike,
        tangent: ArrayLike,
        x_axis: ArrayLike,
        y_axis: ArrayLike,
        view: ViewFrame | None = None,
    ) -> MappedAxes:
        """Map the stick onto the disk's own axes, ``d_x = d_y = +1``.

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
            With ``case == "fixed"``.

        Raises
        ------
        ConfigError
            If the disk vectors are not finite, unit and orthogonal.
        """
        where = f"{type(self).__name__}.map"
        components(center, "center", where)
        _, x, y = read_disk_axes(tangent, x_axis, y_axis, where)
        if view is not None:
            check_view(view, where)
        return self._assign(x, y)

    @staticmethod
    def _assign(x_s: tuple, y_s: tuple) -> MappedAxes:
        """The stick's axes from the disk's checked unit axes ``x_s`` and ``y_s``."""
        return MappedAxes._of_checked(x_s, 1.0, y_s, 1.0, "fixed")

    def reset(self) -> None:
        """Nothing to forget: the mapping has no state."""
