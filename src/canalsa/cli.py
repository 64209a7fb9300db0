"""The ``canalsa`` command.

User mistakes (a missing file, a bad demonstration, a wrong option) print one clear line and
exit with status 1; they never show a traceback.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Optional

import typer
from rich.console import Console
from rich.table import Table

from .errors import CanalsaError

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    help="canalsa: shared-autonomy control of assistive robot arms with canal surfaces.",
)
console = Console()
errors = Console(stderr=True)


def canal_summary(canal, seconds: float | None = None) -> Table:
    """A one-screen table describing a canal."""
    table = Table(show_header=False, box=None, pad_edge=False)
    table.add_column(style="bold")
    table.add_column()
    provenance = canal.provenance
    if provenance.get("sources"):
        table.add_row("demonstrations", ", ".join(provenance["sources"]))
        table.add_row("samples in", " + ".join(str(n) for n in provenance.get("samples", [])))
    if provenance.get("dtw_costs"):
        costs = [c for i, c in enumerate(provenance["dtw_costs"]) if i != provenance.get("reference_demonstration")]
        table.add_row("DTW cost", ", ".join(f"{c:.3f} m" for c in costs) + f" (reference: demo {provenance['reference_demonstration']})")
    table.add_row("disks", f"{canal.n_disks} ({canal.spacing * 1000:.2f} mm apart)")
    table.add_row("length", f"{canal.length:.3f} m")
    table.add_row("radius", f"{canal.radii.min() * 1000:.1f} – {canal.radii.max() * 1000:.1f} mm")
    table.add_row("orientation spread", f"up to {canal.orientation_spread.max() * 57.29578:.1f}°")
    table.add_row("gripper", "from demonstrations" if canal.gripper is not None else "none demonstrated")
    if "disk_intersections" in provenance:
        before, after = provenance["disk_intersections"]
        table.add_row("disk crossings", f"{before} before smoothing, {after} after")
    if seconds is not None:
        table.add_row("time taken", f"{seconds * 1000:.1f} ms")
    return table


@app.command()
def build(
    demos: list[Path] = typer.Argument(..., help="Demonstration files (GeoSACS/canalsa .npz, .csv, TLGC .mat, ROS bags)."),
    output: Path = typer.Option(..., "-o", "--output", help="Where to write the canal (.npz)."),
    spacing: float = typer.Option(0.005, help="Distance between disks along the canal, metres."),
    format: Optional[str] = typer.Option(None, "--format", help="Force the file format instead of detecting it."),
    topic: Optional[str] = typer.Option(None, help="ROS bag topic with geometry_msgs/PoseStamped."),
) -> None:
    """Build a canal from two or more demonstrations and save it."""
    from .build import CanalConfig, build_canal
    from .formats import load_demonstrations

    demonstrations = load_demonstrations(demos, format=format, topic=topic)
    started = time.perf_counter()
    canal = build_canal(demonstrations, CanalConfig(spacing=spacing))
    seconds = time.perf_counter() - started
    canal.save(output)
    console.print(canal_summary(canal, seconds))
    console.print(f"saved [bold]{output}[/bold]")


@app.command()
def info(canal_file: Path = typer.Argument(..., help="A canal saved by 'canalsa build'.")) -> None:
    """Print the summary of a saved canal."""
    from .canal import Canal

    console.print(canal_summary(Canal.load(canal_file)))


@app.command()
def plot(
    canal_file: Path = typer.Argument(..., help="A canal saved by 'canalsa build'."),
    output: Path = typer.Option(..., "-o", "--output", help="Image file to write (.png, .pdf, .svg)."),
    disks: int = typer.Option(20, help="Number of disks to draw."),
) -> None:
    """Draw a canal in 3-D: demonstrations, directrix, disks and correction axes."""
    from .canal import Canal
    from .plotting import plot_canal

    plot_canal(Canal.load(canal_file), output, disks=disks, title=canal_file.name)
    console.print(f"wrote [bold]{output}[/bold]")


@app.command()
def controls(
    profile: str = typer.Option("xbox", help="A bundled profile name (xbox, dualsense, ps5_access, generic) or a .toml file."),
    output: Path = typer.Option(..., "-o", "--output", help="Image to write (.png, .pdf, .svg)."),
) -> None:
    """Render a printable cheat sheet of a controller profile's buttons."""
    from .devices import load_profile, render_cheat_sheet

    render_cheat_sheet(load_profile(profile), output)
    console.print(f"wrote [bold]{output}[/bold]")


@app.command()
def demo(out: Path = typer.Option(Path("out"), help="Folder for canals and plots.")) -> None:
    """Build the canals of the three bundled study tasks, summarise them and plot them."""
    from .build import build_canal
    from .plotting import plot_canal
    from .tasks import TASKS, bundled_demonstrations

    for task in TASKS:
        started = time.perf_counter()
        canal = build_canal(bundled_demonstrations(task))
        seconds = time.perf_counter() - started
        canal_path = canal.save(out / f"{task}.npz")
        plot_path = plot_canal(canal, out / f"{task}.png", title=f"{task} canal")
        console.rule(f"[bold]{task}")
        console.print(canal_summary(canal, seconds))
        console.print(f"wrote {canal_path} and {plot_path}")


def main(argv: list[str] | None = None) -> int:
    """Entry point of the console script; returns the exit status.

    Usage errors are reported by typer (status 2); canalsa's own errors print one line
    (status 1).
    """
    try:
        app(args=argv, prog_name="canalsa")
    except SystemExit as exc:
        return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    except CanalsaError as exc:
        errors.print(f"[bold red]error:[/bold red] {exc}", highlight=False, soft_wrap=True)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
