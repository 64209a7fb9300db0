"""From demonstrations to a canal: :func:`build_canal` (settings: :class:`~canalsa.core.canal_config.CanalConfig`).

Pipeline (one direction)::

    demonstrations -> DTW alignment -> step filter + cubic splines -> arc-length resampling
      -> directrix (mean) + radii -> tangents + correction axes -> orientations, gripper -> Canal
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

from .._version import __version__
from .align import (
    Alignment,
    align_demonstrations,
    chord_length_parameters,
    default_step,
    resample_by_arc_length,
    step_filter_rotations,
    step_filter_spline,
)
from .axes import correction_axes
from .canal import Canal
from .canal_config import CanalConfig
from .demos import IDENTITY_ORIENTATION, Demonstration, check_demonstration_set, trim_still_ends
from ..errors import DemonstrationError
from .geometry import arc_length, make_quaternions_continuous, normalize
from .radius import demonstration_radii

__all__ = ["build_canal", "canal_from_directrix", "directrix_tangents", "radius_envelope"]


def build_canal(demos: Sequence[Demonstration], config: CanalConfig | None = None) -> Canal:
    """Build the canal surface of a task from two or more demonstrations.

    Parameters
    ----------
    demos : sequence of Demonstration
        At least two demonstrations of the same task, positions in metres.
    config : CanalConfig, optional
        Build settings; the defaults work. The canal keeps them in :attr:`Canal.config`.

    Returns
    -------
    Canal
        Disks uniformly spaced in arc length, ``config.spacing`` apart.

    Raises
    ------
    DemonstrationError
        When the demonstrations cannot make a canal (see :func:`check_demonstration_set`).
    """
    config = config or CanalConfig()
    sources = check_demonstration_set(demos)
    demos = [trim_still_ends(d, config.still_radius) for d in sources]
    alignment = align_demonstrations(
        [d.positions for d in demos], band=config.dtw_band, coarse_samples=config.dtw_coarse_samples
    )

    step = default_step(alignment.length, config.step_fraction)
    aligned_positions = [alignment.apply(d.positions, k) for k, d in enumerate(demos)]
    parameters = chord_length_parameters(np.mean(aligned_positions, axis=0), step)
    position_splines = [step_filter_spline(p, step, parameters) for p in aligned_positions]

    def directrix(u: np.ndarray) -> np.ndarray:
        return np.mean([spline(u) for spline in position_splines], axis=0)

    u, s = resample_by_arc_length(directrix, config.spacing)
    if len(u) < 3:
        raise DemonstrationError(
            f"the demonstrations' mean path is only {s[-1] * 1000:.1f} mm long",
            ", ".join(d.source for d in demos),
            f"Use a smaller spacing than {config.spacing} m or check the units",
        )
    resampled = np.stack([spline(u) for spline in position_splines])
    centers = resampled.mean(axis=0)
    tangents = directrix_tangents(centers, s)
    radii = demonstration_radii(centers, tangents, resampled, config.radius_method)
    radii = _smoothed_radii(radii, config)
    x_axes, y_axes, handedness = correction_axes(tangents, config.axis_window)
    orientations, spread = _mean_orientations(demos, alignment, u, step, parameters)

    return Canal(
        s=s,
        centers=centers,
        tangents=tangents,
        radii=radii,
        x_axes=x_axes,
        y_axes=y_axes,
        handedness=handedness,
        orientations=orientations,
        orientation_spread=spread,
        gripper=_mean_gripper(demos, alignment, u, parameters),
        demonstrations=resampled,
        config=config,
        provenance={
            "canalsa_version": __version__,
            "sources": [d.source for d in demos],
            "samples": [d.n_samples for d in sources],
            "samples_used": [d.n_samples for d in demos],
            "orientation_given": [d.orientation_given for d in demos],
            "reference_demonstration": alignment.reference,
            "dtw_costs": [float(c) for c in alignment.costs],
            "aligned_samples": int(alignment.length),
        },
    )


def canal_from_directrix(
    centers: np.ndarray,
    radii: np.ndarray | float,
    orientations: np.ndarray | None = None,
    axis_window: int = CanalConfig.axis_window,
    provenance: dict | None = None,
) -> Canal:
    """A canal around a given directrix, without demonstrations (for scenes, tests, tools).

    Parameters
    ----------
    centers : ndarray, shape (N, 3)
        Directrix points, metres, ideally close to uniform in arc length.
    radii : float or ndarray, shape (N,)
        Disk radii, metres.
    orientations : ndarray, shape (N, 4), optional
        Tool orientations, scalar-last; identity when omitted.
    axis_window : int
        Window of the ``y_s`` sign rule; stored in the canal's :attr:`~canalsa.core.canal.Canal.config`
        (whose other settings keep their defaults: they describe a build from demonstrations).
    provenance : dict, optional

    Returns
    -------
    Canal
    """
    centers = np.asarray(centers, dtype=float)
    s = arc_length(centers)
    tangents = directrix_tangents(centers, s)
    x_axes, y_axes, handedness = correction_axes(tangents, axis_window)
    n = len(centers)
    if orientations is None:
        orientations = np.tile([0.0, 0.0, 0.0, 1.0], (n, 1))
    return Canal(
        s=s,
        centers=centers,
        tangents=tangents,
        radii=np.broadcast_to(np.asarray(radii, dtype=float), (n,)),
        x_axes=x_axes,
        y_axes=y_axes,
        handedness=handedness,
        orientations=orientations,
        orientation_spread=np.zeros(n),
        config=CanalConfig(axis_window=axis_window),
        provenance=dict(provenance or {"canalsa_version": __version__, "sources": []}),
    )


def directrix_tangents(centers: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Unit tangents (N, 3) of the directrix by second-order differences in arc length."""
    derivative = np.gradient(centers, s, axis=0, edge_order=2)
    tangents = normalize(derivative)
    degenerate = np.linalg.norm(derivative, axis=1) < 1e-6
    if degenerate.any():
        # Chord directions never vanish: the points are spaced uniformly in arc length.
        chords = normalize(np.diff(centers, axis=0))
        fallback = np.vstack([chords, chords[-1:]])
        tangents[degenerate] = fallback[degenerate]
    return tangents


def _running(values: np.ndarray, width: int, reduce) -> np.ndarray:
    """``reduce`` (np.max, np.mean) of ``values`` (N,) over centred windows of odd ``width``.

    Beyond the ends the first and last values repeat (scipy.ndimage's ``mode="nearest"``).
    """
    padded = np.pad(values, width // 2, mode="edge")
    return reduce(sliding_window_view(padded, width), axis=1)


def radius_envelope(radii: np.ndarray, config: CanalConfig) -> np.ndarray:
    """Radii (N,), metres, smoothed without lowering them (``config.radius_smoothing`` wide).

    A running maximum followed by a running mean of the same width is an upper envelope: the
    mean at disk i averages maxima over windows that all contain disk i.
    """
    half_width = min(0.5 * config.radius_smoothing / config.spacing, len(radii))  # at most the whole canal
    width = 2 * int(round(half_width)) + 1
    if width > 1:
        radii = _running(_running(radii, width, np.max), width, np.mean)
    return radii


def _smoothed_radii(radii: np.ndarray, config: CanalConfig) -> np.ndarray:
    """The :func:`radius_envelope` of radii (N,), plus the margin, at least the floor."""
    radii = radius_envelope(radii, config)
    margin = config.radius_margin * 0.5 * (radii.max() + radii.min())
    return np.maximum(radii + margin, config.radius_floor)


def _mean_orientations(
    demos: Sequence[Demonstration], alignment: Alignment, u: np.ndarray, step: int, parameters: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Mean orientation (N, 4) per disk and the largest deviation (N,) of a demo from it, rad."""
    if not any(d.orientation_given for d in demos):
        return np.tile(IDENTITY_ORIENTATION, (len(u), 1)), np.zeros(len(u))
    per_demo = np.stack(
        [
            step_filter_rotations(_aligned_quaternions(alignment, d.orientations, k), step, parameters)(u)
            for k, d in enumerate(demos)
        ]
    )
    # Put every demonstration in the hemisphere of the first, disk by disk, then average.
    signs = np.where(np.sum(per_demo * per_demo[:1], axis=2) < 0.0, -1.0, 1.0)
    per_demo = per_demo * signs[..., None]
    mean = make_quaternions_continuous(normalize(per_demo.sum(axis=0)))
    cos_half = np.clip(np.abs(np.sum(per_demo * mean[None], axis=2)), 0.0, 1.0)
    spread = (2.0 * np.arccos(cos_half)).max(axis=0)
    return mean, spread


def _aligned_quaternions(alignment: Alignment, quaternions: np.ndarray, k: int) -> np.ndarray:
    """Quaternions (L, 4) of demonstration k on the common axis (interpolated, renormalised)."""
    return normalize(alignment.apply(quaternions, k))


def _mean_gripper(
    demos: Sequence[Demonstration], alignment: Alignment, u: np.ndarray, parameters: np.ndarray
) -> np.ndarray | None:
    """Mean gripper closure (N,) per disk, or None unless every demonstration has one."""
    if any(d.gripper is None for d in demos):
        return None
    samples = []
    for k, d in enumerate(demos):
        aligned = alignment.apply(d.gripper[:, None], k)[:, 0]
        samples.append(np.interp(u, parameters, aligned))
    return np.clip(np.mean(samples, axis=0), 0.0, 1.0)


