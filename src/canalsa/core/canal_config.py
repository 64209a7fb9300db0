"""How a canal is built: :class:`CanalConfig`, the one place for the build's settings and defaults.

Every canal carries the configuration it was built with (:attr:`canalsa.core.canal.Canal.config`,
stored in the canal file), so that later steps (smoothing recomputes the correction axes with
``axis_window``) use the same values as the build.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from ..errors import ConfigError

__all__ = ["CanalConfig"]


@dataclass(frozen=True)
class CanalConfig:
    """How a canal is built; every default works for kinesthetic demonstrations of arm tasks.

    Attributes
    ----------
    spacing : float
        Distance between neighbouring disks along the directrix, metres.
    dtw_band : int or None
        Sakoe-Chiba band half-width of the DTW alignment in samples; None = no band.
    dtw_coarse_samples : int or None
        Without a band, demonstrations longer than this many samples are aligned coarse to
        fine (:func:`canalsa.core.align.dtw`), so the build's memory and time grow linearly with
        the recording rate; None aligns every pair of samples (memory ``T_1 * T_2`` bytes).
    step_fraction : float
        The step filter keeps every ``floor(step_fraction * n)``-th aligned sample.
    radius_method : {"index", "plane"}
        ``"index"``: radius from the demonstrations' samples at the same aligned index;
        ``"plane"``: from where each demonstration crosses the disk's plane, searched among
        neighbouring samples (TLGC's rule).
    radius_smoothing : float
        Length of the window (metres of arc length) of the radius smoothing, which never
        lowers the radius below the demonstrations' distance.
    radius_margin : float
        Margin added to every radius, as a fraction of the mean of the largest and the smallest
        radius (GeoSACS: 5 %).
    radius_floor : float
        Smallest radius, metres; identical demonstrations still give a usable canal.
    axis_window : int
        Number of previous disks that fix the sign of ``y_s``.
    still_radius : float
        Samples within this distance (metres) of a demonstration's first or last sample are the
        demonstrator holding still and are dropped (see :func:`canalsa.core.demos.trim_still_ends`);
        0 keeps every sample.
    """

    spacing: float = 0.005
    dtw_band: int | None = None
    dtw_coarse_samples: int | None = 2000
    step_fraction: float = 0.1
    radius_method: Literal["index", "plane"] = "index"
    radius_smoothing: float = 0.05
    radius_margin: float = 0.05
    radius_floor: float = 0.01
    axis_window: int = 10
    still_radius: float = 0.004

    def __post_init__(self) -> None:
        checks = [
            (0.0005 <= self.spacing <= 0.1, "spacing", "between 0.0005 and 0.1 m"),
            (self.dtw_band is None or self.dtw_band >= 0, "dtw_band", "None or >= 0 samples"),
            (
                self.dtw_coarse_samples is None or self.dtw_coarse_samples >= 2,
                "dtw_coarse_samples",
                "None or >= 2 samples",
            ),
            (0.0 < self.step_fraction <= 0.5, "step_fraction", "in (0, 0.5]"),
            (self.radius_method in ("index", "plane"), "radius_method", "'index' or 'plane'"),
            (self.radius_smoothing >= 0.0, "radius_smoothing", ">= 0 m"),
            (0.0 <= self.radius_margin <= 1.0, "radius_margin", "in [0, 1]"),
            (0.0 < self.radius_floor <= 0.5, "radius_floor", "in (0, 0.5] m"),
            (self.axis_window >= 1, "axis_window", ">= 1"),
            (0.0 <= self.still_radius <= 0.1, "still_radius", "in [0, 0.1] m"),
        ]
        for ok, name, allowed in checks:
            if not ok:
                raise ConfigError(f"{name} = {getattr(self, name)!r} is out of range", "CanalConfig", f"Use {allowed}")
