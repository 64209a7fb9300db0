"""Static 3-D pictures of a canal (matplotlib, headless)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .core.canal import Canal  # noqa: E402
from .errors import ConfigError  # noqa: E402
from .files import save_figure  # noqa: E402

__all__ = ["MAX_PLOT_DISKS", "plot_canal", "plot_comparison", "canal_change", "fit_box", "view_facing", "DEMONSTRATION_COLOURS"]

#: Most disks :func:`plot_canal` draws (more are unreadable, and slow to draw).
MAX_PLOT_DISKS = 500

#: Line colours of the demonstrations (distinct from the directrix, the disks and the axes).
DEMONSTRATION_COLOURS = ("tab:orange", "tab:purple", "tab:brown", "tab:pink", "tab:olive", "tab:cyan")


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
        Number of disks drawn, evenly spread along the canal: 1 to :data:`MAX_PLOT_DISKS`.
    title : str, optional

    Returns
    -------
    Path
        The written file.

    Raises
    ------
    ConfigError
        When ``disks`` is out of range.
    OutputError
        When the image cannot be written (an unsupported suffix, a folder, a full disk).
    """
    if not 1 <= disks <= MAX_PLOT_DISKS:
        raise ConfigError(f"cannot draw {disks} disks", "--disks", f"Give 1 to {MAX_PLOT_DISKS}")
    path = Path(path)
    figure = plt.figure(figsize=(8, 7), dpi=110)
    # Draw in the order given (matplotlib's depth sorting would bury the axes under the line).
    axes = figure.add_subplot(projection="3d", computed_zorder=False)
    axes.plot(*canal.centers.T, lw=1.0, color="black", label="directrix", zorder=1)
    for n, i in enumerate(np.linspace(0, canal.n_disks - 1, max(disks, 2)).round().astype(int)):
        outline = _disk_outline(canal, i)
        axes.plot(*outline.T, lw=0.7, color="tab:blue", alpha=0.45, label="disks" if n == 0 else None, zorder=2)
    if canal.demonstrations is not None:
        for k, demo in enumerate(canal.demonstrations):
            colour = DEMONSTRATION_COLOURS[k % len(DEMONSTRATION_COLOURS)]
            axes.plot(*demo.T, lw=1.4, color=colour, alpha=0.9, label=f"demonstration {k + 1}", zorder=3)
    for n, i in enumerate(np.linspace(0, canal.n_disks - 1, max(disks, 2)).round().astype(int)):
        c, arrow = canal.centers[i], float(canal.radii[i])
        for vector, colour, name in ((canal.x_axes[i], "tab:red", "x_s"), (canal.y_axes[i], "tab:green", "y_s")):
            axes.quiver(*c, *(arrow * vector), color=colour, lw=1.6, arrow_length_ratio=0.25,
                        label=name if n == 0 else None, zorder=4)  # fmt: skip
    fit_box(axes, np.vstack([canal.centers + canal.radii[:, None], canal.centers - canal.radii[:, None]]))
    axes.view_init(*view_facing(canal.centers))
    axes.set_xlabel("x [m]")
    axes.set_ylabel("y [m]")
    axes.set_zlabel("z [m]")
    axes.set_title(title or f"canal: {canal.n_disks} disks, {canal.length:.2f} m")
    axes.legend(loc="upper left", fontsize=8)
    save_figure(figure, path, bbox_inches="tight")
    plt.close(figure)
    return path


def canal_change(old: Canal, new: Canal) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """How ``new`` differs from ``old`` at ``old``'s disks.

    Disk ``i`` of ``old`` is matched with the point of ``new`` at the same fraction of its length
    (the same disk when both have as many, as after ``canalsa refine``).

    Returns
    -------
    centres : ndarray, shape (N, 3)
        ``new``'s centres at ``old``'s disks, metres.
    shift : ndarray, shape (N,)
        Distance between matched centres, metres.
    radius_change : ndarray, shape (N,)
        ``new``'s radius minus ``old``'s, metres.
    """
    if new.n_disks == old.n_disks:
        centres, radii = np.asarray(new.centers), np.asarray(new.radii)
    else:
        fraction = old.s / old.length
        at = new.s / new.length
        centres = np.stack([np.interp(fraction, at, new.centers[:, k]) for k in range(3)], axis=1)
        radii = np.interp(fraction, at, new.radii)
    return centres, np.linalg.norm(centres - old.centers, axis=1), radii - old.radii


def plot_comparison(old: Canal, new: Canal, path: str | Path, disks: int = 20, title: str | None = None) -> Path:
    """Draw how a canal changed: both directrices and disks in 3-D, shift and radius along it.

    Left: the old directrix and disks in grey, the new ones in colour; the new directrix is
    coloured by how far it moved and the largest shift is marked. Right: the centre shift and the
    radius change (mm) against the old canal's arc length.

    Parameters
    ----------
    old, new : Canal
        E.g. a canal and its refinement (:mod:`canalsa.core.refine`).
    path : str or Path
        Output image (PNG, PDF or SVG by suffix).
    disks : int
        Disks drawn per canal, 1 to :data:`MAX_PLOT_DISKS`.
    title : str, optional

    Returns
    -------
    Path

    Raises
    ------
    ConfigError
        When ``disks`` is out of range.
    OutputError
        When the image cannot be written.
    """
    if not 1 <= disks <= MAX_PLOT_DISKS:
        raise ConfigError(f"cannot draw {disks} disks", "--disks", f"Give 1 to {MAX_PLOT_DISKS}")
    path = Path(path)
    centres, shift, radius_change = canal_change(old, new)
    figure = plt.figure(figsize=(13, 6), dpi=110)
    axes = figure.add_subplot(1, 2, 1, projection="3d", computed_zorder=False)
    axes.plot(*old.centers.T, lw=1.0, color="0.45", ls="--", label="old directrix", zorder=1)
    picks = {canal: np.linspace(0, canal.n_disks - 1, max(disks, 2)).round().astype(int) for canal in (old, new)}
    for canal, colour, name in ((old, "0.6", "old disks"), (new, "tab:blue", "new disks")):
        for n, i in enumerate(picks[canal]):
            axes.plot(*_disk_outline(canal, i).T, lw=0.7, color=colour, alpha=0.5, label=name if n == 0 else None, zorder=2)
    scale = max(float(shift.max()), 1e-6)
    drawn = axes.scatter(*centres.T, c=shift * 1000, cmap="magma_r", vmin=0.0, vmax=scale * 1000, s=6, zorder=3,
                         label="new directrix")  # fmt: skip
    figure.colorbar(drawn, ax=axes, shrink=0.6, pad=0.08, label="centre shift [mm]")
    k = int(np.argmax(shift))
    axes.plot(*np.stack([old.centers[k], centres[k]]).T, color="tab:red", lw=2.0, zorder=4,
              label=f"largest shift {shift[k] * 1000:.1f} mm at s = {old.s[k]:.2f} m")  # fmt: skip
    box = np.vstack([c.centers + sign * c.radii[:, None] for c in (old, new) for sign in (1, -1)])
    fit_box(axes, box)
    axes.view_init(*view_facing(old.centers))
    axes.set_xlabel("x [m]")
    axes.set_ylabel("y [m]")
    axes.set_zlabel("z [m]")
    axes.legend(loc="upper left", fontsize=8)
    along = figure.add_subplot(1, 2, 2)
    along.plot(old.s, shift * 1000, color="tab:red", label="centre shift")
    along.plot(old.s, radius_change * 1000, color="tab:blue", label="radius change")
    along.axhline(0.0, color="0.6", lw=0.8)
    along.axhspan(-1.0, 1.0, color="0.9", zorder=0, label="within 1 mm")
    along.set_xlabel("arc length along the old canal [m]")
    along.set_ylabel("[mm]")
    along.legend(fontsize=8)
    figure.suptitle(title or f"canal change: largest shift {shift[k] * 1000:.1f} mm, "
                    f"radius {radius_change.min() * 1000:+.1f} to {radius_change.max() * 1000:+.1f} mm")  # fmt: skip
    save_figure(figure, path, bbox_inches="tight")
    plt.close(figure)
    return path


def fit_box(axes, points: np.ndarray, margin: float = 0.05) -> None:
    """Limits hugging ``points`` (shape (N, 3)) with true proportions: the canal fills its box.

    A flat canal gets a flat box (each side at least 30 % of the longest, so nothing collapses
    and the tick labels of a short side stay readable).
    """
    from matplotlib.ticker import MaxNLocator

    low, high = points.min(axis=0), points.max(axis=0)
    span = np.maximum(high - low, 0.3 * float((high - low).max()) + 1e-9) * (1.0 + 2.0 * margin)
    centre = 0.5 * (low + high)
    axes.set_xlim(centre[0] - span[0] / 2, centre[0] + span[0] / 2)
    axes.set_ylim(centre[1] - span[1] / 2, centre[1] + span[1] / 2)
    axes.set_zlim(centre[2] - span[2] / 2, centre[2] + span[2] / 2)
    axes.set_box_aspect(tuple(span / span.max()), zoom=0.95)
    for axis, side in zip((axes.xaxis, axes.yaxis, axes.zaxis), span / span.max()):
        axis.set_major_locator(MaxNLocator(max(2, int(6 * side))))


def view_facing(points: np.ndarray) -> tuple[float, float]:
    """Elevation and azimuth (degrees) looking at the canal's best-fit plane, turned a little.

    Seen square-on the canal's shape is clearest; 25° of azimuth and 20° of elevation off the
    plane's normal keep the third dimension readable.
    """
    centred = points - points.mean(axis=0)
    normal = np.linalg.svd(centred, full_matrices=False)[2][-1]
    if normal[2] < 0 or (abs(normal[2]) < 1e-9 and normal[0] < 0):
        normal = -normal
    elevation = float(np.clip(np.degrees(np.arcsin(np.clip(normal[2], -1.0, 1.0))) + 20.0, 10.0, 60.0))
    azimuth = float(np.degrees(np.arctan2(normal[1], normal[0]))) + 25.0
    return elevation, azimuth
