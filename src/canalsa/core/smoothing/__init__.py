"""Canal smoothing: ends aligned with tables and walls, and no crossing disks.

:func:`smooth_canal` does four things, in order:

1. **Classify each end.** The mean of the first (last) ``end_window`` tangents is compared with
   world z. A near-vertical mean tangent means the disk is horizontal (the robot comes down onto
   a table): ``"horizontal-disk"``. Otherwise the disk stands up (the robot approaches a wall, a
   board, a drum): ``"vertical-disk"``.
2. **Align the ends exactly.** Over the outer ``end_fraction`` of the arc length at each end the
   tangent becomes exactly ``±z`` (horizontal disks, the sign of the mean) or exactly the mean
   tangent's ground-plane direction (vertical disks). The aligned part stops earlier where the
   directrix turns away from the aligned tangent by more than ``max_end_deviation`` (outside
   the classification window): disks held there would stand edge-on to the directrix or face
   backwards, and no transition could join them to the interior without a jump. Inward, the
   *reference* tangent is the directrix's own, rotated by a smoothstep-faded part of the turn
   that takes the first free disk's tangent onto the aligned one, over ``transition_fraction``
   of the length or longer where that turn needs it (at most ``max_transition_turn`` per disk).
3. **Remove crossings by optimisation.** The tangents of every disk outside the aligned ends are
   optimised (Levenberg-Marquardt with analytic, banded normal equations; numpy, or numba
   kernels with the same results where numba is loaded already):
   stay close to the reference, keep the tangents smooth (second differences), and
   keep every pair of disks within reach of each other *separated*: one of the two lies
   entirely on its own side of the other's plane, by a clearance of ``crossing_margin`` times
   their distance along the canal. The aligned ends are held fixed, so no pass
   can undo them.
4. **Last resort.** Where pairs remain closer than the margin (the optimiser's penalty is soft)
   or crossing (a bend sharper than the canal is wide with no room to spread the turn, or an
   end whose classification window itself turns, so that disks held at the aligned tangent
   lie coplanar), the radii of their disks are lowered just enough, with a bounded slope, and
   the result says how many and by how much, with the margin check (:mod:`.margin`).

The correction axes are then recomputed (:func:`canalsa.core.axes.correction_axes`) and snapped on the
aligned ends: on vertical disks one axis is exactly world up and the other horizontal; on
horizontal disks both are horizontal. The snap is faded into the transition by rotating the axes
about the tangent, so they stay continuous. See ``docs/smoothing.md`` for the derivations.

Modules, in the order of the steps: :mod:`.ends` (classify and snap the ends),
:mod:`.crossings` (which disks cross; :mod:`.crossing_kernel`, its numba twin),
:mod:`.tangent_problem` (the crossing removal as least squares; its residuals and normal
equations in :mod:`.tangent_arrays`, numpy, and :mod:`.tangent_kernels`, numba) solved by
:mod:`.least_squares` (a generic banded Levenberg-Marquardt) with :mod:`.banded_cholesky`
(:mod:`.cholesky_kernel`, numba),
:mod:`.margin` (how far apart the disks stay), :mod:`.radius_fallback` (the last resort), :mod:`.axis_snapping` (the new correction axes),
:mod:`.smooth` (:func:`smooth_canal`) and :mod:`.smoothing_config`.
"""

from __future__ import annotations

from .crossings import crossing_pairs, disk_intersections, disks_intersect, reach_pairs
from .ends import EndKind, SnappedEnd, classify_end
from .margin import MarginCheck, margin_check
from .hand_alignment import align_ends
from .smoothing_config import SmoothingConfig
from .smooth import SmoothingResult, smooth_canal

__all__ = [
    "EndKind",
    "MarginCheck",
    "margin_check",
    "SnappedEnd",
    "SmoothingConfig",
    "SmoothingResult",
    "classify_end",
    "disks_intersect",
    "reach_pairs",
    "crossing_pairs",
    "disk_intersections",
    "smooth_canal",
    "align_ends",
]
