"""Static 3-D pictures of a canal (matplotlib, headless)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .core.canal import Canal  # noqa: E402

__all__ = ["plot_canal"]


def _disk_outline(canal: Canal, i: int, samples: int = 48) -> np.ndarray:
    angles = np.linspace(0.0, 2.0 * np.pi, samples)
    return (
        canal.centers[i]
        + canal.radii[i] * np.cos(angles)[:, None] * canal.x_axes[i]
        + canal.radii[i] * np.sin(angles)[:, None] * canal.y_axes[i]
    )


def plot_canal(canal: Canal, path: str | Path, disks: int = 20, title: str | None = None) -> Path:
    """Draw the demonstrations, the directrix, a subset of disks and their correction axes.

    Parameters
    ----------
    canal : Canal
    path : str or Path
        Output image (PNG, PDF or SVG by suffix).
    disks : int
        Number of disks drawn, evenly spread along the canal.
    title : str, optional

    Returns
    -------
    Path
        The written file.
    """
    path = Path(path)
    figure = plt.figure(figsize=(8, 7), dpi=110)
    axes = figure.add_subplot(projection="3d")
    if canal.demonstrations is not None:
        for k, demo in enumerate(canal.demonstrations):
            axes.plot(*demo.T, lw=1.0, color="0.55", label="demonstrations" if k == 0 else None)
    axes.plot(*canal.centers.T, lw=2.0, color="black", label="directrix")
    arrow = 0.6 * float(np.median(canal.radii))
    for n, i in enumerate(np.linspace(0, canal.n_disks - 1, max(disks, 2)).round().astype(int)):
        outline = _disk_outline(canal, i)
        axes.plot(*outline.T, lw=0.8, color="tab:blue", alpha=0.7)
        c = canal.centers[i]
        axes.quiver(*c, *(arrow * canal.x_axes[i]), color="tab:red", lw=1.2, label="x_s" if n == 0 else None)
        axes.quiver(*c, *(arrow * canal.y_axes[i]), color="tab:green", lw=1.2, label="y_s" if n == 0 else None)
    _equal_aspect(axes, np.vstack([canal.centers + canal.radii[:, None], canal.centers - canal.radii[:, None]]))
    axes.set_xlabel("x [m]")
    axes.set_ylabel("y [m]")
    axes.set_zlabel("z [m]")
    axes.set_title(title or f"canal: {canal.n_disks} disks, {canal.length:.2f} m")
    axes.legend(loc="upper left", fontsize=8)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, bbox_inches="tight")
    plt.close(figure)
    return path


def _equal_aspect(axes, points: np.ndarray) -> None:
    low, high = points.min(axis=0), points.max(axis=0)
    centre, half = 0.5 * (low + high), 0.5 * float((high - low).max())
    axes.set_xlim(centre[0] - half, centre[0] + half)
    axes.set_ylim(centre[1] - half, centre[1] + half)
    axes.set_zlim(centre[2] - half, centre[2] + half)
