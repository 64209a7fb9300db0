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

from ..errors import ConfigError
from ..vocabulary import CONDITION_NAMES, PAPER_CONDITIONS, PAPER_SEATS, PAPER_TIME_LIMIT, TASKS, USER_MODELS

__all__ = ["eval_command", "calibrate_command"]


def _names(text: str) -> tuple[str, ...]:
    return tuple(part.strip() for part in text.split(",") if part.strip())


def _seats(text: str) -> dict[str, str]:
    """``"painting=front,laundry=rear"`` -> ``{"painting": "front", "laundry": "rear"}``."""
    seats = {}
    for part in _names(text):
        task, equals, seat = part.partition("=")
        if not equals:
            raise ConfigError(f"seat {part!r} is not task=side", "--seats", "Write e.g. painting=front,laundry=rear")
        seats[task.strip()] = seat.strip()
    return seats


_PAPER_SEATS_TEXT = ",".join(f"{task}={seat}" for task, seat in PAPER_SEATS.items())


def eval_command(
    tasks: str = typer.Option(",".join(TASKS), help="Comma-separated tasks: relocation, painting, laundry."),
    conditions: str = typer.Option(
        ",".join(PAPER_CONDITIONS), help=f"Comma-separated conditions: {', '.join(CONDITION_NAMES)}."
    ),
    participants: int = typer.Option(20, help="Number of simulated participants."),
    seed: int = typer.Option(0, help="Study seed: participants, layouts and noise follow from it."),
    time_limit: float = typer.Option(PAPER_TIME_LIMIT, help="Limit per task, seconds (the paper: 480)."),
    jobs: int = typer.Option(1, help="Episodes run in parallel processes."),
    out: Path = typer.Option(
        Path("out/eval"), help="Folder for results.csv, report.md and the plots (OUT-2, ... if OUT is not empty)."
    ),
    user_model: str = typer.Option("adaptive", help=f"Participants' internal model: {', '.join(USER_MODELS)}."),
    seats: str = typer.Option(
        _PAPER_SEATS_TEXT, help="Where the participants sit per task (task=front|left|right|rear); the paper's by default."
    ),
    view: str = typer.Option("", help="One seat for every task (front, left, right or rear), overriding --seats."),
    population: str = typer.Option("default", help="Participants' parameter preset (e.g. paper-geosacs-fit)."),
    cluster: str = typer.Option("", help="Run the episodes on Ray: a cluster address, or 'local' to start one here."),
) -> None:
    """Run the simulated within-subjects study (by default the paper's: geosacs vs ours) and write its report."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    from ..files import fresh_folder
    from .report import write_report
    from .simulated_study import StudyConfig, run_study, study_design

    console = Console()
    config = StudyConfig(
        tasks=_names(tasks),
        conditions=_names(conditions),
        participants=participants,
        seed=seed,
        time_limit=time_limit,
        user_model=user_model,
        seats=_seats(seats),
        view=view or None,
        population=population,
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
            progress.update(bar, advance=1, description=f"{spec.participant_id} {spec.task} {spec.condition}")
            if not console.is_terminal:  # a log file: one line per episode instead of a live bar
                console.print(f"{spec.participant_id} {spec.task} {spec.condition}: {result.simulated_seconds:.0f} s "
                              f"simulated in {result.wall_seconds:.0f} s")  # fmt: skip

        results = run_study(specs, jobs=jobs, on_result=advance, cluster=cluster or None)
    wall = time.perf_counter() - started
    files = write_report(results, config, out, wall, jobs)
    simulated = sum(r.simulated_seconds for r in results)
    console.print(
        f"{len(results)} episodes, {simulated:.0f} s simulated in {wall:.0f} s: "
        f"{simulated / max(wall, 1e-9):.1f}x real time with {jobs} process{'es' if jobs > 1 else ''}"
    )
    console.print(f"wrote [bold]{files['report']}[/bold] and [bold]{files['results']}[/bold] (and plots in {out})")


def calibrate_command(
    participants: int = typer.Option(2, help="Simulated participants per loss evaluation (keep it small)."),
    tasks: str = typer.Option("relocation,laundry", help="Tasks of the fit (the paper's table has relocation, laundry)."),
    evaluations: int = typer.Option(8, help="Budget of loss evaluations (Nelder-Mead)."),
    seed: int = typer.Option(0, help="Study seed: participants, layouts and noise follow from it."),
    jobs: int = typer.Option(1, help="Episodes run in parallel processes."),
    user_model: str = typer.Option("adaptive", help=f"Participants' internal model: {', '.join(USER_MODELS)}."),
    out: Path = typer.Option(Path("out/calibration"), help="Folder for calibration.md and the results CSVs."),
    candidates: str = typer.Option(
        "", help="A grid instead of Nelder-Mead: populations as reaction/noise/trial_and_error/learning, "
        "comma-separated, e.g. '1/1/1/1,0.6/0.6/0.5/2'."
    ),
) -> None:
    """Fit the simulated participants on the paper's GeoSACS column, then predict its 'ours' column."""
    from .calibration import calibrate, predict
    from .calibration_report import write_calibration
    from .simulated_study import StudyConfig

    console = Console()
    config = StudyConfig(tasks=_names(tasks), participants=participants, seed=seed, user_model=user_model)
    started = time.perf_counter()

    def show(evaluation) -> None:
        knobs = ", ".join(f"{k} {v:.3g}" for k, v in evaluation.population.knobs().items())
        console.print(f"loss {evaluation.loss:8.3f}  ({knobs})  after {time.perf_counter() - started:.0f} s")

    grid = [_population_of(text, f"candidate {k}") for k, text in enumerate(_names(candidates.replace(";", ",")), 1)]
    fit = calibrate(config, evaluations=evaluations, jobs=jobs, name="calibrated", on_evaluation=show,
                    candidates=grid or None)  # fmt: skip
    prediction = predict(config, fit.population, jobs=jobs, fitted=fit.best.results)
    path = write_calibration(fit, prediction, out, time.perf_counter() - started)
    console.print(f"wrote [bold]{path}[/bold]")


def _population_of(text: str, name: str):
    """``"0.6/0.6/0.5/2"`` -> the population with those four knobs."""
    from ..users import Population
    from .calibration import KNOBS

    parts = text.split("/")
    try:
        values = [float(part) for part in parts]
    except ValueError:
        values = []
    if len(values) != len(KNOBS):
        raise ConfigError(f"candidate {text!r}", "--candidates", f"Give {'/'.join(KNOBS)}, e.g. 1/1/1/1")
    return Population(name, **dict(zip(KNOBS, values)))
