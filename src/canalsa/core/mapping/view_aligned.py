"""The view-aligned mapping: the user's right and forward projected on the disk."""

from __future__ import annotations

import math
from typing import ClassVar

from numpy.typing import ArrayLike

from ..geometry import Vector3, any_perpendicular3, cross3, dot3, in_plane3, scale3, unit3
from .checks import components, read_disk_axes, sign_of
from .mapped_axes import MappedAxes, VIEW_ALIGNED_MIN_ANGLE
from .view_frame import ViewFrame, check_view

__all__ = ["in_plane_pair", "ViewAlignedMapping"]


_MIN_SINE = math.sin(VIEW_ALIGNED_MIN_ANGLE)

#: Shorter projections on a disk plane have no reliable direction (rounding is ~1e-16).
_MIN_PROJECTION = 1e-6

#: A unit intended direction whose projection on the disk is shorter than this (it makes more
#: than ~78 degrees with the disk) gives no usable direction of its own.
_SHORT_PROJECTION = 0.2


def in_plane_pair(
    u: Vector3, v: Vector3, normal: Vector3, previous_sign: float | None = None
) -> tuple[Vector3, Vector3, float]:
    """Two unit, non-parallel directions in the plane of unit ``normal``, close to ``u`` and ``v``.

    Normally ``u`` and ``v`` projected on the plane and normalised. When a projection vanishes,
    or the two are closer than :data:`VIEW_ALIGNED_MIN_ANGLE`, the longer projection is kept
    and the other direction becomes it rotated by 90 degrees in the plane, with the sign that
    agrees with its own projection (``+`` when that is zero). ``u`` and ``v`` are unit; a
    projection shorter than :data:`_SHORT_PROJECTION` is too short to give a direction (its
    direction would follow noise from disk to disk): then the rotated direction keeps
    ``previous_sign`` unless its own projection clearly decides.

    Returns
    -------
    a, b : tuple of 3 floats
        The directions for ``u`` and ``v``.
    sign : float
        The sign the rotated direction took (+1 when none was rotated).
    """
    pu, pv = in_plane3(u, normal), in_plane3(v, normal)
    lu, lv = math.sqrt(dot3(pu, pu)), math.sqrt(dot3(pv, pv))
    if lu > _SHORT_PROJECTION and lv > _SHORT_PROJECTION:
        a, b = scale3(pu, 1.0 / lu), scale3(pv, 1.0 / lv)
        cross = cross3(a, b)
        if dot3(cross, cross) >= _MIN_SINE * _MIN_SINE:
            return a, b, 1.0
    keep_u = lu >= lv
    longer, length, shorter = (pu, lu, pv) if keep_u else (pv, lv, pu)
    kept = scale3(longer, 1.0 / length) if length > _MIN_PROJECTION else any_perpendicular3(normal)
    turned = unit3(cross3(normal, kept))
    agreement = dot3(turned, shorter)
    undecided = abs(agreement) < _SHORT_PROJECTION
    sign = previous_sign if undecided and previous_sign is not None else sign_of(agreement)
    turned = scale3(turned, sign)
    return ((kept, turned) if keep_u else (turned, kept)) + (sign,)


class ViewAlignedMapping:
    """Continuous mapping: the stick drives the user's intended direction, projected on the disk.

    Stick right intends the view's right. Stick forward intends a blend of the view's forward
    and world up, weighted by the disk's attitude: with ``c = |e_T . z|``,
    ``forward_intended = c * forward + sqrt(1 - c^2) * up`` (forward on a horizontal disk, up
    on a vertical one, and exactly in the plane of a disk leaning away from the user). Both are
    projected on the disk plane and normalised, without snapping to the correction axes;
    when a projection vanishes or the two are closer than :data:`VIEW_ALIGNED_MIN_ANGLE`, the
    longer one is kept and the other becomes it rotated by 90 degrees in the plane. Where the
    view cannot decide that rotation's sign (disks facing sideways), the previous disk's sign
    is kept, so the direction does not flicker; :meth:`reset` forgets it. On a disk leaning
    towards the user, stick forward flips from away-and-down to back-and-up at 45 degrees of tilt, where
    the intended direction is the disk normal.
    """

    name: ClassVar[str] = "view-aligned"

    def __init__(self) -> None:
        self._turn_sign: float | None = None

    def map(
        self, center: ArrayLike, tangent: ArrayLike, x_axis: ArrayLike, y_axis: ArrayLike, view: ViewFrame
    ) -> MappedAxes:
        """Map the stick onto the disk plane of ``tangent`` for ``view``.

        Parameters
        ----------
        center : array_like, shape (3,)
            Disk centre, metres (checked, unused).
        tangent, x_axis, y_axis : array_like, shape (3,)
            Unit tangent and unit correction axes, mutually orthogonal (the axes are checked,
            the directions do not depend on them).
        view : ViewFrame
            The user's position and facing.

        Returns
        -------
        MappedAxes
            ``case == "view-aligned"``, ``d_x = d_y = +1``.

        Raises
        ------
        ConfigError
            If the disk vectors are not finite, unit and orthogonal, or ``view`` is not a
            :class:`ViewFrame`.
        """
        where = "ViewAlignedMapping.map"
        components(center, "center", where)
        t, _, _ = read_disk_axes(tangent, x_axis, y_axis, where)
        check_view(view, where)
        normal = unit3(t)
        lean = abs(normal[2])
        rise = math.sqrt(max(0.0, 1.0 - lean * lean))
        (rx, ry), (fx, fy) = view._right_xy, view._forward_xy
        a_x, a_y, self._turn_sign = in_plane_pair(
            (rx, ry, 0.0), (lean * fx, lean * fy, rise), normal, self._turn_sign
        )
        return MappedAxes(a_x, 1.0, a_y, 1.0, "view-aligned")

    def reset(self) -> None:
        """Forget the sign kept for directions that the view cannot decide."""
        self._turn_sign = None
