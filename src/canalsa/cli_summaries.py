"""The tables and lines the ``canalsa`` command prints about a canal and a finished run."""

from __future__ import annotations

from pathlib import Path

from rich.table import Table

__all__ = [
    "FORMAT_NAMES",
    "canal_run_summary",
    "canal_summary",
    "demonstration_agreement",
    "read_line",
    "smoothing_margin_summary",
    "smoothing_radius_summary",
]

#: Readable names of the demonstration formats.
FORMAT_NAMES = {
    "geosacs-npz": "GeoSACS .npz",
    "npz": "canalsa .npz",
    "csv": "canalsa CSV",
    "tlgc-mat": "TLGC .mat",
    "rosbag": "ROS bag",
}


def read_line(paths, forced: str | None, demonstrations) -> str:
    """``read 2 demonstrations: a.csv (canalsa CSV), b.csv (canalsa CSV)``: what was detected."""
    from .formats import detect_format

    described = []
    for path in paths:
        kind = forced or detect_format(path)
        described.append(f"{Path(path).name} ({FORMAT_NAMES.get(kind, kind)}{', forced' if forced else ''})")
    return f"read {len(demonstrations)} demonstrations: " + ", ".join(described)


def demonstration_agreement(canal) -> tuple[float, float] | None:
    """Mean and largest distance between the aligned demonstrations at the disks, metres.

    None when the canal keeps fewer than two demonstrations.
    """
    demos = canal.demonstrations
    if demos is None or len(demos) < 2:
        return None
    import numpy as np

    gaps = [np.linalg.norm(demos[i] - demos[j], axis=1) for i in range(len(demos)) for j in range(i + 1, len(demos))]
    gaps = np.concatenate(gaps)
    return float(gaps.mean()), float(gaps.max())


def _agreement_text(canal) -> str | None:
    agreement = demonstration_agreement(canal)
    if agreement is None:
        return None
    mean, largest = agreement
    text = f"{mean * 1000:.1f} mm apart on average, {largest * 1000:.1f} mm at most"
    if mean > 0.1:
        text += " (far apart: check that they show the same task, in the same units and frame)"
    elif mean < 0.002:
        text += " (almost identical: the canal will be narrow; demonstrate the room you want to allow)"
    return text


def canal_summary(canal, seconds: float | None = None) -> Table:
    """A one-screen table describing a canal."""
    table = Table(show_header=False, box=None, pad_edge=False)
    table.add_column(style="bold")
    table.add_column()
    provenance = canal.provenance
    for name, value in _provenance_rows(provenance, _source_rows):
        table.add_row(name, value)
    agreement = _agreement_text(canal)
    if agreement is not None:
        table.add_row("aligned" if provenance.get("sources") else "demonstrations", agreement)
    table.add_row("disks", f"{canal.n_disks} ({canal.spacing * 1000:.2f} mm apart)")
    table.add_row("length", f"{canal.length:.3f} m")
    table.add_row("radius", f"{canal.radii.min() * 1000:.1f} – {canal.radii.max() * 1000:.1f} mm")
    table.add_row("orientation spread", f"up to {canal.orientation_spread.max() * 57.29578:.1f}°")
    table.add_row("gripper", "from demonstrations" if canal.gripper is not None else "none demonstrated")
    for name, value in _provenance_rows(provenance, _build_rows):
        table.add_row(name, value)
    if seconds is not None:
        table.add_row("computed in", f"{seconds * 1000:.1f} ms (alignment, disks and smoothing; file reading excluded)")
    return table


def _source_rows(provenance: dict) -> list[tuple[str, str]]:
    if not provenance.get("sources"):
        return []
    return [("demonstrations", ", ".join(map(str, provenance["sources"]))),
            ("samples in", " + ".join(str(n) for n in provenance.get("samples", [])))]  # fmt: skip


def _build_rows(provenance: dict) -> list[tuple[str, str]]:
    rows = []
    if "placement" in provenance:
        from .core.placement import Placement

        placed = provenance["placement"]
        rows.append(("placed", Placement(tuple(placed["translation"]), placed["yaw"]).describe() + " (x y z m, yaw)"))
    if "disk_intersections" in provenance:
        before, after = provenance["disk_intersections"]
        rows.append(("disk crossings", f"{before} before smoothing, {after} after"))
    if "smoothing" in provenance:
        rows.append(("radius lowered", smoothing_radius_summary(provenance["smoothing"])))
        if "margin" in provenance["smoothing"]:
            rows.append(("disks apart", smoothing_margin_summary(provenance["smoothing"]["margin"])))
    return rows


def _provenance_rows(provenance: dict, rows) -> list[tuple[str, str]]:
    """``rows(provenance)``; a file with provenance in another layout says so instead of failing."""
    try:
        return rows(provenance)
    except (TypeError, ValueError, KeyError, IndexError, AttributeError):
        return [("provenance", "not in the layout 'canalsa build' writes (the canal itself is usable)")]


def smoothing_radius_summary(record: dict) -> str:
    """What smoothing did to the radii, from ``provenance["smoothing"]``, e.g. "3 disks, by up to 1.2 %"."""
    disks = int(record.get("radius_reduced_disks", 0))
    if disks == 0:
        return "no disk (smoothing kept every radius)"
    reduction = record.get("max_radius_reduction", 1.0 - record.get("smallest_radius_ratio", 1.0))
    return f"{disks} disk{'s' if disks != 1 else ''}, by up to {100.0 * reduction:.1f} % (to keep the disks apart)"


def smoothing_margin_summary(record: dict) -> str:
    """The margin check, from ``provenance["smoothing"]["margin"]``: does every nearby pair keep it?"""
    margin, short, smallest = float(record["margin"]), int(record["short"]), float(record["smallest_ratio"])
    if int(record["pairs"]) == 0:
        return "no two disks near enough to touch"
    closest = f"closest {100.0 * smallest:.1f} %"
    if short == 0:
        return f"margin kept: nearby disks at least {100.0 * margin:g} % of their distance apart ({closest})"
    return f"{short} nearby pair{'s' if short != 1 else ''} closer than the {100.0 * margin:g} % margin ({closest})"


def canal_run_summary(result) -> Table:
    """A short table describing a finished run."""
    table = Table(show_header=False, box=None, pad_edge=False)
    table.add_column(style="bold")
    table.add_column()
    table.add_row("final state", str(result.last_command.state))
    table.add_row("simulated", f"{result.simulated_seconds:.1f} s in {result.ticks} ticks")
    table.add_row("real-time factor", f"{result.real_time_factor:.1f}×")
    table.add_row("largest IK tracking error", f"{result.max_tracking_error * 1000:.1f} mm")
    if result.tracking_loss is not None:
        table.add_row("tracking", result.tracking_loss)
    if result.score is not None:
        table.add_row("task score", f"{result.score.value:g} of {result.score.maximum:g}")
    return table
