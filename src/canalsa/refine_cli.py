"""``canalsa refine CANAL SESSION_LOG... -o NEW``: a canal rebuilt with the trips of its runs.

The pure part is :mod:`canalsa.core.refine`; the logs are read by
:mod:`canalsa.control.executed_paths`. Nothing is written unless every log reads and matches the
canal; ``-o`` may never be an input, and replaces an existing file only with ``--force``.
"""

from __future__ import annotations

from pathlib import Path

import typer

from .cli_vocabulary import force_option, output_option
from .errors import OutputError

__all__ = ["refine_command", "refine_report"]


def refine_command(
    canal_file: Path = typer.Argument(..., help="The canal the runs used (.npz from 'canalsa build')."),
    logs: list[Path] = typer.Argument(..., help="Session logs of runs on it (out/<run>/session.jsonl)."),
    output: Path = output_option("Where to write the refined canal (.npz)."),
    window: float = typer.Option(0.1, help="How far along the canal a correction reaches on each side, metres."),
    force: bool = force_option("Overwrite the output canal if it exists."),
) -> None:
    """Rebuild a canal with the paths its users drove: it moves where they corrected."""
    from .cli import console
    from .control import SessionLog
    from .control.executed_paths import executed_paths
    from .core.canal import Canal
    from .core.refine import refine_canal
    from .files import check_new_output

    if output.suffix.lower() != ".npz":
        raise OutputError(f"a canal is saved as .npz, not {output.suffix or 'without suffix'!r}", str(output),
                          "Give -o a name ending in .npz, e.g. refined.npz")  # fmt: skip
    check_new_output(output, force, inputs=[canal_file, *logs])
    canal = Canal.load(canal_file)
    readings = [executed_paths(SessionLog.read_jsonl(log), canal, str(log)) for log in logs]
    paths = [path for reading in readings for path in reading.paths]
    if not paths:
        from .errors import FormatError

        left_out = "; ".join(line for reading in readings for line in reading.partial) or "none"
        raise FormatError(
            f"no complete trip from one end of the canal to the other (partial trips: {left_out})",
            ", ".join(map(str, logs)),
            "Refine from runs that reached the far end (or came back to the start)",
        )
    result = refine_canal(canal, paths, window=window, where=str(canal_file))
    result.canal.save(output)
    for line in refine_report(result, readings):
        console.print(line)
    console.print(f"saved [bold]{output}[/bold]")


def refine_report(result, readings) -> list[str]:
    """Short lines for people: trips used and left out, the largest shift and where, radius changes."""
    partial = [line for reading in readings for line in reading.partial]
    forward = sum(p.direction > 0 for p in result.paths)
    lines = [
        f"used {len(result.paths)} complete trips from {len(readings)} logs "
        f"({forward} start to far end, {len(result.paths) - forward} back to the start), "
        f"with the canal's {result.canal.provenance['refined']['demonstrations_before']} stored demonstrations"
    ]
    if partial:
        lines.append(f"left out {len(partial)} partial trips: " + "; ".join(partial))
    shift, where = result.largest_shift
    moved = int((result.shift > 0.001).sum())
    if shift < 5e-5:
        lines.append("no centre moved (the trips made no corrections, or they cancel)")
    else:
        lines.append(
            f"largest centre shift {shift * 1000:.1f} mm at s = {where:.3f} m of {result.original.length:.3f} m "
            f"({moved} of {result.canal.n_disks} disks moved more than 1 mm)"
        )
    low, high = (round(float(v) * 1000, 1) + 0.0 for v in (result.radius_change.min(), result.radius_change.max()))
    lines.append(f"radius change {low:+.1f} to {high:+.1f} mm")
    return lines
