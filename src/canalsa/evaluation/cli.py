"""The ``canalsa eval`` command: the simulated comparative study.

:func:`eval_command` is a plain typer command function; the main application mounts it with
``app.command("eval")(eval_command)``. Mistakes raise :class:`~canalsa.errors.ConfigError`, which
the main entry point prints on one line.
"""

from __future__ import annotations

import time
from pathlib import Path

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

from ..core.mapping import MAPPING_NAMES
from ..files import fresh_folder
from ..tasks.scenes import TASKS
from .simulated_study import PAPER_TIME_LIMIT, USER_MODELS, StudyConfig, run_study, study_design

__all__ = ["eval_command"]


def _names(text: str) -> tuple[str, ...]:
    return tuple(part.strip() for part in text.split(",") if part.strip())


def eval_command(
    tasks: str = typer.Option(",".join(TASKS), help="Comma-separated tasks: relocation, painting, laundry."),
    mappings: str = typer.Option(",".join(MAPPING_NAMES), help="Comma-separated mappings (the conditions)."),
    participants: int = typer.Option(20, help="Number of simulated participants."),
    seed: int = typer.Option(0, help="Study seed: participants, layouts and noise follow from it."),
    time_limit: float = typer.Option(PAPER_TIME_LIMIT, help="Limit per task, seconds (the paper: 480)."),
    jobs: int = typer.Option(1, help="Episodes run in parallel processes."),
    out: Path = typer.Option(
        Path("out/eval"), help="Folder for results.csv, report.md and the plots (OUT-2, ... if OUT is not empty)."
    ),
    user_model: str = typer.Option("adaptive", help=f"Participants' internal model: {', '.join(USER_MODELS)}."),
    view: str = typer.Option("front", help="Where the participants sit: front, left, right or rear."),
) -> None:
    """Run the simulated within-subjects study of the input mappings and write its report."""
    from .report import write_report

    console = Console()
    config = StudyConfig(
        tasks=_names(tasks),
        mappings=_names(mappings),
        participants=participants,
        seed=seed,
        time_limit=time_limit,
        user_model=user_model,
        view=view,
    )
    specs = study_design(config)
    out = fresh_folder(out)  # before the study: a read-only or full folder fails now, not in an hour
    console.print(f"output folder: {out}")
    started = time.perf_counter()
    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
               TimeRemainingColumn())  # fmt: skip
    with Progress(*columns, console=console, transient=False) as progress:
        bar = progress.add_task("episodes", total=len(specs))

        def advance(result) -> None:
            spec = result.spec
            progress.update(bar, advance=1, description=f"{spec.participant_id} {spec.task} {spec.mapping}")
            if not console.is_terminal:  # a log file: one line per episode instead of a live bar
                console.print(f"{spec.participant_id} {spec.task} {spec.mapping}: {result.simulated_seconds:.0f} s "
                              f"simulated in {result.wall_seconds:.0f} s")  # fmt: skip

        results = run_study(specs, jobs=jobs, on_result=advance)
    wall = time.perf_counter() - started
    files = write_report(results, config, out, wall, jobs)
    simulated = sum(r.simulated_seconds for r in results)
    console.print(
        f"{len(results)} episodes, {simulated:.0f} s simulated in {wall:.0f} s: "
        f"{simulated / max(wall, 1e-9):.1f}x real time with {jobs} process{'es' if jobs > 1 else ''}"
    )
    console.print(f"wrote [bold]{files['report']}[/bold] and [bold]{files['results']}[/bold] (and plots in {out})")
