"""Raw disk radii: how far the demonstrations stray from the directrix at each disk.

Two rules:

``"index"`` (GeoSACS)
    The distance from disk i's centre to each demonstration's sample i (the demonstrations are
    aligned and resampled at the disks), the largest over demonstrations.
``"plane"`` (TLGC)
    The distance from disk i's centre to the point where each demonstration's polyline crosses
    the disk's plane, searched among the segments near sample i; falls back to the same-index
    sample when a demonstration does not cross the plane there.
"""

from __future__ import annotations

import numpy as np

__all__ = ["demonstration_radii", "PLANE_SEARCH_WINDOW"]

#: Number of neighbouring segments on each side searched by the ``"plane"`` rule.
PLANE_SEARCH_WINDOW = 10


def demonstration_radii(
    centers: np.ndarray, tangents: np.ndarray, demonstrations: np.ndarray, method: str = "index"
) -> np.ndarray:
    """Largest distance from each disk centre to the demonstrations.

    Parameters
    ----------
    centers, tangents : ndarray, shape (N, 3)
        Disk centres (metres) and unit normals.
    demonstrations : ndarray, shape (K, N, 3)
        Aligned demonstrations resampled at the disks, metres.
    method : {"index", "plane"}

    Returns
    -------
    ndarray, shape (N,)
        Radii in metres (no margin, no smoothing).
    """
    same_index = np.linalg.norm(demonstrations - centers[None], axis=2)
    if method == "index":
        return same_index.max(axis=0)
    return np.stack([_plane_distances(centers, tangents, demo, same_index[k]) for k, demo in enumerate(demonstrations)]).max(axis=0)


def _plane_distances(centers: np.ndarray, tangents: np.ndarray, demo: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    """Distance (N,) from each centre to the nearest crossing of ``demo`` (N, 3) with the disk plane."""
    n = len(centers)
    offsets = np.arange(-PLANE_SEARCH_WINDOW, PLANE_SEARCH_WINDOW)
    starts = np.clip(np.arange(n)[:, None] + offsets[None], 0, n - 2)  # (N, W) segment starts
    a, b = demo[starts], demo[starts + 1]  # (N, W, 3)
    da = np.einsum("nwk,nk->nw", a - centers[:, None], tangents)
    db = np.einsum("nwk,nk->nw", b - centers[:, None], tangents)
    crosses = (da <= 0.0) & (db >= 0.0) | (da >= 0.0) & (db <= 0.0)
    denominator = np.where(np.abs(da - db) > 1e-15, da - db, 1.0)
    t = np.clip(da / denominator, 0.0, 1.0)
    hits = a + t[..., None] * (b - a)
    distance = np.linalg.norm(hits - centers[:, None], axis=2)
    distance = np.where(crosses, distance, np.inf)
    nearest = distance.min(axis=1)
    return np.where(np.isfinite(nearest), nearest, fallback)
