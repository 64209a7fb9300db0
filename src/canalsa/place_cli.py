"""``canalsa place``: move a canal into an arm's reach, found by IK along the canal."""

from __future__ import annotations

from pathlib import Path

import typer
from rich.console import Console

from .cli_vocabulary import force_option, output_option
from .errors import ConfigError

console = Console()

#: Robots with a kinematic model canalsa can search placements for.
PLACE_ROBOTS = ("sim",)


def place_command(
    canal_file: Path = typer.Argument(..., help="A canal saved by 'canalsa build'."),
    output: Path = output_option("Where to write the placed canal (.npz)."),
    robot: str = typer.Option("sim", help="The arm whose reach counts: sim (the simulated Panda)."),
    force: bool = force_option("Overwrite the output canal if it exists."),
) -> None:
    """Find a turn about the vertical and a shift that put the whole canal in the arm's reach.

    Prints the placement (reusable as 'canalsa build --place "x y z yaw"') and writes the placed
    canal; exits with status 1 if no placement makes every disk reachable.
    """
    from .core.canal import Canal
    from .core.placement import place_canal
    from .files import check_new_output

    if robot not in PLACE_ROBOTS:
        raise ConfigError(f"no kinematic model for robot {robot!r}", "--robot", "Use --robot sim")
    check_new_output(output, force, inputs=[canal_file])
    canal = Canal.load(canal_file)
    from .robots.sim.place import find_placement
    from .robots.sim.reach import ReachSolver

    console.print("searching placements (IK along the canal)…")
    placement, report = find_placement(canal, ReachSolver())
    console.print(f"placement: [bold]{placement.describe()}[/bold] (x y z metres, yaw)")
    console.print(f"reach: {report.describe()}")
    if not report.all_reachable:
        raise ConfigError(
            "no placement puts the whole canal in the arm's reach",
            str(canal_file),
            "Record the demonstrations closer together, or run with --allow-unreachable at your own risk",
        )
    place_canal(canal, placement).save(output)
    console.print(f"saved [bold]{output}[/bold]")
