"""How a correction keeps its mapping from one disk to the next (:func:`carry_mapping`)."""

from __future__ import annotations

from numpy.typing import ArrayLike

from ...errors import type_error
from ..geometry import dot3, unit3
from .checks import read_disk_axes
from .dynamic import pair_axes
from .mapped_axes import MappedAxes
from .view_aligned import in_plane_pair

__all__ = ["carry_mapping"]


def carry_mapping(latched: MappedAxes, x_axis: ArrayLike, y_axis: ArrayLike, tangent: ArrayLike) -> MappedAxes:
    """Re-express a mapping latched on one disk on another disk.

    The controller latches the mapping chosen when a correction starts and keeps it until the
    stick is released; as the robot moves, the disk under it changes. This keeps each stick
    axis driving as nearly as possible the same world direction.

    Parameters
    ----------
    latched : MappedAxes
        The mapping chosen at the start of the correction.
    x_axis, y_axis, tangent : array_like, shape (3,)
        The new disk's unit correction axes and unit tangent, mutually orthogonal.

    Returns
    -------
    MappedAxes
        With the latched ``case``. For axis-based cases, each stick axis gets the new correction
        axis closest (up to sign) to its latched world direction ``d * a``, the two stick axes
        always getting different axes (the pairing with the larger total alignment). For
        "view-aligned", the latched directions are projected on the new disk plane, with the
        same fallback as :class:`ViewAlignedMapping`. On an identical disk the world directions
        are unchanged.

    Raises
    ------
    ConfigError
        If ``latched`` is not a MappedAxes or the disk vectors are not finite, unit and orthogonal.
    """
    where = "carry_mapping"
    if not isinstance(latched, MappedAxes):
        raise type_error(f"latched is a {type(latched).__name__}", where, "Pass the MappedAxes to carry")
    t, x, y = read_disk_axes(tangent, x_axis, y_axis, where)
    right, forward = latched._right, latched._forward
    if latched.case == "view-aligned":
        a_x, a_y, _ = in_plane_pair(right, forward, unit3(t))
        return MappedAxes(a_x, 1.0, a_y, 1.0, "view-aligned")
    swapped, d_x, d_y = pair_axes(
        dot3(right, x), dot3(right, y), dot3(forward, x), dot3(forward, y), None, 1.0
    )
    if swapped:
        return MappedAxes._of_checked(y, d_x, x, d_y, latched.case)
    return MappedAxes._of_checked(x, d_x, y, d_y, latched.case)
