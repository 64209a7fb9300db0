"""Pictures of study results (matplotlib, headless): alignment along a canal, box plots per measure."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..errors import ConfigError  # noqa: E402
from ..files import save_figure  # noqa: E402
from .direction_agreement import WITHIN_ANGLE, AgreementReport  # noqa: E402
from .results import StudyTable  # noqa: E402
from .statistics import TUKEY_K  # noqa: E402

__all__ = ["plot_agreement", "plot_boxplots"]


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """``(first, last)`` indices of each run of True in ``mask``."""
    edges = np.diff(np.concatenate(([0], mask.astype(int), [0])))
    return list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1))


def plot_agreement(report: AgreementReport, path: str | Path, title: str | None = None) -> Path:
    """Plot each mapping's angle error along the canal, stick right above, stick forward below.

    The error is the angle to the expectation projected on the disk plane, degrees, against
    arc length; near-vertical disks are shaded and the 45-degree line is dotted.

    Parameters
    ----------
    report : AgreementReport
    path : str or Path
        Output image (PNG, PDF or SVG by suffix); its folder is created.
    title : str, optional

    Returns
    -------
    Path
    """
    path = Path(path)
    figure, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    s = report.s
    for ax, axis in zip(axes, ("right", "forward")):
        for first, last in _runs(report.vertical):
            ax.axvspan(s[first], s[last], color="0.9", lw=0)
        for result in report.mappings:
            ax.plot(s, np.degrees(getattr(result, f"{axis}_error")), label=result.name, lw=1.5)
        degenerate = getattr(report, f"{axis}_degenerate")
        if degenerate.any():
            ax.plot(s[degenerate], np.full(degenerate.sum(), 178.0), "|", color="0.4", label="expectation normal to disk")
        ax.axhline(math.degrees(WITHIN_ANGLE), ls=":", color="0.3")
        ax.set_ylim(0.0, 182.0)
        ax.set_yticks([0, 45, 90, 135, 180])
        ax.set_ylabel(f"stick {axis} error (°)")
    axes[-1].set_xlabel("arc length s (m); shaded: near-vertical disks")
    axes[0].legend(loc="upper right", fontsize="small", ncol=4)
    axes[0].set_title(title or "What the stick does vs. what the user expects")
    figure.tight_layout()
    save_figure(figure, path, dpi=120)
    plt.close(figure)
    return path


def plot_boxplots(
    table: StudyTable,
    path: str | Path,
    task: str,
    measures: Sequence[str] | None = None,
    conditions: Sequence[str] | None = None,
) -> Path:
    """Box plots of each measure of one task, one box per condition, participants joined.

    Only participants with a value in every condition are drawn (with two conditions: exactly
    the pairs that were tested). Boxes span the quartiles; whiskers reach the furthest values
    within Tukey's fences (1.5 IQR), values beyond are drawn as outliers, as in the tables. Each
    participant's values are joined by a thin line.

    Parameters
    ----------
    table : StudyTable
    path : str or Path
        Output image; its folder is created.
    task : str
    measures, conditions : sequence of str, optional
        Default: all of the table's, in order.

    Returns
    -------
    Path

    Raises
    ------
    ConfigError
        For an unknown task or measure, or no measure to plot.
    """
    if task not in table.tasks:
        raise ConfigError(f"no task {task!r}", table.source or "plot_boxplots", f"Tasks: {list(table.tasks)}")
    measures = list(table.measures if measures is None else measures)
    conditions = list(table.conditions if conditions is None else conditions)
    unknown = [m for m in measures if m not in table.measures]
    if not measures or unknown:
        raise ConfigError(f"no measure to plot, or unknown {unknown}", table.source or "plot_boxplots",
                          f"Measures: {list(table.measures)}")  # fmt: skip
    path = Path(path)
    columns = min(3, len(measures))
    rows = math.ceil(len(measures) / columns)
    figure, axes = plt.subplots(rows, columns, figsize=(4.0 * columns, 3.4 * rows), squeeze=False)
    in_task = [r for r in table.rows if r.task == task]
    for ax, measure in zip(axes.flat, measures):
        by_condition = [
            {r.participant: r.values[measure] for r in in_task if r.condition == c and r.values[measure] is not None}
            for c in conditions
        ]
        complete = [p for p in dict.fromkeys(r.participant for r in in_task) if all(p in v for v in by_condition)]
        for participant in complete:
            ax.plot(range(1, len(conditions) + 1), [v[participant] for v in by_condition], color="0.75", lw=0.7)
        data = [[v[p] for p in complete] for v in by_condition]
        if complete:
            ax.boxplot(data, positions=range(1, len(conditions) + 1), whis=TUKEY_K, widths=0.5)
        ax.set_xticks(range(1, len(conditions) + 1), conditions)
        ax.set_title(f"{measure} (n = {len(complete)})", fontsize="medium")
    for ax in list(axes.flat)[len(measures) :]:
        ax.set_visible(False)
    figure.suptitle(task)
    figure.tight_layout()
    save_figure(figure, path, dpi=110)
    plt.close(figure)
    return path
