"""Aligning chosen ends of a canal only, as the GeoSACS authors did by hand for the painting board."""

from __future__ import annotations

import dataclasses

import numpy as np

from ...errors import ConfigError
from ..canal import Canal
from .axis_snapping import snapped_axes
from .ends import classify_end, end_masks, reference_tangents, transition_weights
from .smoothing_config import SmoothingConfig

__all__ = ["align_ends"]

_END_NAMES = ("start", "far")


def align_ends(canal: Canal, ends: tuple[str, ...] = _END_NAMES, config: SmoothingConfig | None = None) -> Canal:
    """Align only the chosen ends of a canal, as one would by hand: no crossing removal.

    Steps 1 and 2 of :func:`~canalsa.core.smoothing.smooth_canal` (classify, align exactly,
    blend over the transition) on the ends named in ``ends``; the other end and the interior
    keep the canal's own tangents, radii are unchanged, and the correction axes are recomputed
    and snapped on the aligned ends. This reproduces a canal that GeoSACS built and whose end
    was then made vertical (or horizontal) by hand, as the paper did for the painting board.

    Parameters
    ----------
    canal : Canal
        The canal; not modified.
    ends : tuple of {"start", "far"}
        The ends to align, at least one.
    config : SmoothingConfig, optional
        Only the end settings (``end_fraction``, ``transition_fraction``, ``end_window``,
        ``vertical_threshold``, ``max_end_deviation``, ``max_transition_turn``) are used.

    Returns
    -------
    Canal
        Its provenance holds ``"hand_aligned_ends"``: the aligned ends and their kinds.

    Raises
    ------
    ConfigError
        For an empty or unknown end name.
    """
    config = config or SmoothingConfig()
    if not ends or any(end not in _END_NAMES for end in ends):
        raise ConfigError(f"ends = {ends!r}", "align_ends", f"Name one or both of {list(_END_NAMES)}")
    chosen = tuple(sorted({_END_NAMES.index(end) for end in ends}))
    window = min(config.end_window, canal.n_disks)
    kinds = (
        classify_end(canal.tangents[:window], canal.centers[:window], config.vertical_threshold),
        classify_end(canal.tangents[-window:], canal.centers[-window:], config.vertical_threshold),
    )
    reference, _, aligned, bands = reference_tangents(canal.tangents, canal.s, canal.spacing, kinds, config)
    tangents = np.array(canal.tangents, dtype=float, copy=True)
    masks = end_masks(canal.n_disks, aligned)
    for position, (mask, weight) in enumerate(zip(masks, transition_weights(canal.s, aligned, bands))):
        if position in chosen:
            touched = mask | (weight > 0.0)
            tangents[touched] = reference[touched]
    x_axes, y_axes, handedness = snapped_axes(canal, tangents, kinds, aligned, bands, chosen)
    record = {_END_NAMES[k]: kinds[k].kind for k in chosen}
    return dataclasses.replace(
        canal,
        tangents=tangents,
        x_axes=x_axes,
        y_axes=y_axes,
        handedness=handedness,
        provenance=dict(canal.provenance, hand_aligned_ends=record),
    )
