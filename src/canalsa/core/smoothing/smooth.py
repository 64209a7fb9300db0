""":func:`smooth_canal`: end snapping, then crossing removal, and what it did."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..canal import Canal
from ...typed_config import config_to_dict
from .axis_snapping import snapped_axes
from .crossings import crossing_pairs_of, disk_intersections, reach_pairs
from .ends import EndKind, classify_end, reference_tangents
from .margin import MarginCheck, margin_check
from .radius_fallback import lower_radii
from .smoothing_config import SmoothingConfig
from .tangent_problem import optimise_tangents

__all__ = ["SmoothingResult", "smooth_canal"]

# The optimiser aims at this multiple of ``crossing_margin``: its penalty is soft, so pairs it
# presses end a little short of what it aims at; aiming above the margin leaves the last resort
# (lowering radii until every pair keeps the margin itself) little or nothing to do.
_OPTIMISER_MARGIN = 1.5


@dataclass(frozen=True)
class SmoothingResult:
    """What :func:`smooth_canal` did.

    Attributes
    ----------
    canal : Canal
        The smoothed canal; ``provenance["disk_intersections"] = [before, after]`` and
        ``provenance["smoothing"]`` records the rest.
    end_kinds : tuple of 2 str
        Kind of the start and of the end, each ``"horizontal-disk"`` or ``"vertical-disk"``.
    aligned_disks : tuple of 2 int
        Number of disks exactly aligned at the start and at the end (the first and the last
        ones); fewer than ``end_fraction`` covers where the directrix turns away inside it.
    intersections_before, intersections_after : int
        :func:`disk_intersections` of the input and of the output canal.
    radius_reduced : int
        Number of disks whose radius was lowered as a last resort, so that every pair within
        reach keeps the margin (0 on most canals).
    max_radius_reduction : float
        Largest fraction by which a radius was lowered, ``max(1 - r_out / r_in)``, in [0, 1)
        (0 when none was); ``canalsa build`` prints it with ``radius_reduced``.
    margin : MarginCheck
        How far apart the disks ended: every pair within reach (of the input radii) against
        ``crossing_margin``; honoured unless ``reduce_radius`` is off.
    max_tangent_change : float
        Largest angle between an input and an output tangent, radians.
    evaluations : int
        Residual evaluations of the optimiser, all rounds together.
    """

    canal: Canal
    end_kinds: tuple[EndKind, EndKind]
    aligned_disks: tuple[int, int]
    intersections_before: int
    intersections_after: int
    radius_reduced: int
    max_radius_reduction: float
    margin: MarginCheck
    max_tangent_change: float
    evaluations: int


# ------------------------------------------------------------------------------ public
def smooth_canal(canal: Canal, config: SmoothingConfig | None = None) -> SmoothingResult:
    """Align the ends of a canal with the horizontal and vertical and remove crossing disks.

    Parameters
    ----------
    canal : Canal
        The canal to smooth; it is not modified.
    config : SmoothingConfig, optional
        Smoothing settings; the defaults work.

    Returns
    -------
    SmoothingResult
        The smoothed canal (centres, orientations and gripper unchanged; tangents, correction
        axes and, as a last resort, radii changed) and what was done. The canal's provenance
        holds ``"disk_intersections": [before, after]`` and ``"smoothing"``.
    """
    config = config or SmoothingConfig()
    before = disk_intersections(canal)
    window = min(config.end_window, canal.n_disks)
    ends = (
        classify_end(canal.tangents[:window], canal.centers[:window], config.vertical_threshold),
        classify_end(canal.tangents[-window:], canal.centers[-window:], config.vertical_threshold),
    )
    reference, fixed, aligned, bands = reference_tangents(canal.tangents, canal.s, canal.spacing, ends, config)
    radii = np.array(canal.radii, dtype=float)
    aim = dataclasses.replace(config, crossing_margin=min(_OPTIMISER_MARGIN * config.crossing_margin, 0.49))
    tangents, evaluations = optimise_tangents(canal, radii, reference, fixed, aim)
    tangents[fixed] = reference[fixed]  # exact, whatever round-off the optimiser had
    if config.reduce_radius:
        radii = lower_radii(canal, tangents, radii, config.crossing_margin)
    check = margin_check(canal.s, canal.centers, tangents, radii, reach_pairs(canal.s, canal.radii),
                         config.crossing_margin)  # fmt: skip
    x_axes, y_axes, handedness = snapped_axes(canal, tangents, ends, aligned, bands)
    after = len(crossing_pairs_of(canal.s, canal.centers, tangents, radii))
    reduced = int(np.count_nonzero(radii < canal.radii))
    reduction = float(np.max(1.0 - radii / canal.radii))
    change = float(np.max(np.arccos(np.clip(np.einsum("ij,ij->i", tangents, canal.tangents), -1.0, 1.0))))
    record = {
        "end_kinds": [ends[0].kind, ends[1].kind],
        "aligned_tangents": [list(ends[0].tangent), list(ends[1].tangent)],
        "aligned_disks": list(aligned),
        "transition_lengths_m": list(bands),
        "radius_reduced_disks": reduced,
        "max_radius_reduction": reduction,
        "smallest_radius_ratio": float(np.min(radii / canal.radii)),
        "margin": check.as_record(),
        "max_tangent_change_rad": change,
        "optimiser_evaluations": evaluations,
        "config": config_to_dict(config),
    }
    smoothed = dataclasses.replace(
        canal,
        tangents=tangents,
        radii=radii,
        x_axes=x_axes,
        y_axes=y_axes,
        handedness=handedness,
        provenance=dict(canal.provenance, disk_intersections=[before, after], smoothing=record),
    )
    return SmoothingResult(
        canal=smoothed,
        end_kinds=(ends[0].kind, ends[1].kind),
        aligned_disks=aligned,
        intersections_before=before,
        intersections_after=after,
        radius_reduced=reduced,
        max_radius_reduction=reduction,
        margin=check,
        max_tangent_change=change,
        evaluations=evaluations,
    )
