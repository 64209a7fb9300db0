"""The ``canalsa eval`` command: the simulated comparative study.

:func:`eval_command` is a plain typer command function; the main application mounts it with
``app.command("eval")(eval_command)``. Mistakes raise :class:`~canalsa.errors.ConfigError`, which
the main entry point prints on one line.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Optional

import typer
from rich.console import Console

from ..cli_vocabulary import checked_choice, folder_option, force_option, names_of, seed_option, task_option, user_option
from ..errors import ConfigError
from ..vocabulary import (
    CONDITION_NAMES, PAPER_CONDITIONS, PAPER_POPULATION, PAPER_SEATS, PAPER_TIME_LIMIT, TASKS, USER_MODELS, VIEW_NAMES,
)

__all__ = ["eval_command", "calibrate_command"]


def _checked(names: tuple[str, ...], choices: tuple[str, ...], option: str, what: str) -> tuple[str, ...]:
    return tuple(checked_choice(name, choices, option, what) for name in names)


def _seats(values: list[str] | None) -> dict[str, str]:
    """``--user`` values -> the seat of each task.

    A bare seat (``rear``) puts the participants there in every task; ``TASK=SEAT`` pairs
    (``painting=front``) then set single tasks. Unnamed tasks keep the paper's seats.
    """
    names = names_of(values)
    everywhere = {part for part in names if "=" not in part}
    if len(everywhere) > 1:
        raise ConfigError(f"several seats for every task: {', '.join(sorted(everywhere))}", "--user",
                          "Give one seat, or TASK=SEAT pairs, e.g. --user painting=front,laundry=rear")  # fmt: skip
    seats = {task: checked_choice(next(iter(everywhere), seat), VIEW_NAMES, "--user", "seat")
             for task, seat in PAPER_SEATS.items()}  # fmt: skip
    for part in names:
        task, equals, seat = part.partition("=")
        if equals:
            seats[checked_choice(task, TASKS, "--user", "task")] = checked_choice(seat, VIEW_NAMES, "--user", "seat")
    return seats


_PAPER_SEATS_TEXT = ",".join(f"{task}={seat}" for task, seat in PAPER_SEATS.items())


def eval_command(
    tasks: Optional[list[str]] = task_option(
        None, "Tasks of the study (repeat, or comma-separated): relocation, painting, laundry. Default: all three."
    ),
    conditions: Optional[list[str]] = typer.Option(
        None, "--condition", metavar="CONDITION",
        help=f"Conditions (repeat, or comma-separated): {', '.join(CONDITION_NAMES)}. "
        f"Default: the paper's, {','.join(PAPER_CONDITIONS)}.",
    ),  # fmt: skip
    participants: int = typer.Option(20, min=1, help="Number of simulated participants."),
    seed: int = seed_option("Study seed: participants, layouts and noise follow from it."),
    time_limit: float = typer.Option(PAPER_TIME_LIMIT, help="Limit per task, seconds (the paper: 480)."),
    jobs: int = typer.Option(1, min=1, help="Episodes run in parallel processes."),
    out: Path = folder_option(
        Path("out/eval"), "Folder for results.csv, report.md and the plots; if it is not empty, "
        "a new OUTPUT-2, OUTPUT-3, ... unless --force."
    ),
    force: bool = force_option("Write into --output even if it holds files, replacing them (instead of a new OUTPUT-2)."),
    user_model: str = typer.Option("adaptive", help=f"Participants' internal model: {', '.join(USER_MODELS)}."),
    seats: Optional[list[str]] = user_option(
        None, "Where the participants sit: one seat (front, left, right, rear) for every task, or TASK=SEAT "
        f"pairs (repeat, or comma-separated). Default: the paper's, {_PAPER_SEATS_TEXT}."
    ),
    population: str = typer.Option(
        PAPER_POPULATION, help="Participants' parameter preset: the one calibrated on the paper, or 'default' (quicker, "
        "firmer participants)."
    ),
    cluster: str = typer.Option("", help="Run the episodes on Ray: a cluster address, or 'local' to start one here."),
) -> None:
    """Run the simulated within-subjects study (by default the paper's: geosacs vs ours) and write its report."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    from ..files import check_writable_folder, fresh_folder
    from .report import write_report
    from .simulated_study import StudyConfig, run_study, study_design

    console = Console()
    user_model = checked_choice(user_model, USER_MODELS, "--user-model", "user model")
    config = StudyConfig(
        tasks=_checked(names_of(tasks, TASKS), TASKS, "--task", "task"),
        conditions=_checked(names_of(conditions, PAPER_CONDITIONS), CONDITION_NAMES, "--condition", "condition"),
        participants=participants,
        seed=seed,
        time_limit=time_limit,
        user_model=user_model,
        seats=_seats(seats),
        population=population,
    )
    specs = study_design(config)
    out = check_writable_folder(out) if force else fresh_folder(out)  # a full disk fails now, not in an hour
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
    participants: int = typer.Option(2, min=1, help="Simulated participants per loss evaluation (keep it small)."),
    tasks: Optional[list[str]] = task_option(
        None, "Tasks of the fit (repeat, or comma-separated). Default: relocation,laundry (the paper's table)."
    ),
    evaluations: int = typer.Option(10, min=1, help="Budget of loss evaluations of the search."),
    method: str = typer.Option("surrogate", help="Search: surrogate (Latin hypercube + linear surrogate) or nelder-mead."),
    seed: int = seed_option("Study seed: participants, layouts and noise follow from it."),
    jobs: int = typer.Option(1, min=1, help="Episodes run in parallel processes."),
    user_model: str = typer.Option("adaptive", help=f"Participants' internal model: {', '.join(USER_MODELS)}."),
    out: Path = folder_option(
        Path("out/calibration"), "Folder for calibration.md and the results CSVs; if it is not empty, "
        "a new OUTPUT-2, OUTPUT-3, ... unless --force."
    ),
    force: bool = force_option("Write into --output even if it holds files, replacing them (instead of a new OUTPUT-2)."),
    candidates: str = typer.Option(
        "", help="A grid instead of a search: populations as reaction/noise/trial_and_error/learning/pause/spread/care, "
        "comma-separated, e.g. '1/1/1/1/1/1/1,0.6/0.6/0.5/2/3/1.5/2'."
    ),
    start: str = typer.Option(
        "", help="Start the search at a preset (e.g. paper-geosacs-fit) or at knobs as in --candidates; "
        "default: all knobs 1."
    ),
) -> None:
    """Fit the simulated participants on the paper's GeoSACS column, then predict its 'ours' column."""
    from .calibration import calibrate, predict
    from ..files import check_writable_folder, fresh_folder
    from .calibration_report import write_calibration
    from .simulated_study import StudyConfig

    console = Console()
    user_model = checked_choice(user_model, USER_MODELS, "--user-model", "user model")
    out = check_writable_folder(out) if force else fresh_folder(out)
    console.print(f"output folder: {out}")
    config = StudyConfig(tasks=_checked(names_of(tasks, ("relocation", "laundry")), TASKS, "--task", "task"), participants=participants, seed=seed, user_model=user_model)
    started = time.perf_counter()

    def show(evaluation) -> None:
        knobs = ", ".join(f"{k} {v:.3g}" for k, v in evaluation.population.knobs().items())
        console.print(f"loss {evaluation.loss:8.3f}  ({knobs})  after {time.perf_counter() - started:.0f} s")

    grid = [_population_of(text, f"candidate {k}") for k, text in enumerate(names_of([candidates.replace(";", ",")]), 1)]
    first = _start_of(start) if start else None
    fit = calibrate(config, evaluations=evaluations, jobs=jobs, name="calibrated", on_evaluation=show,
                    candidates=grid or None, method=method, start=first)  # fmt: skip
    prediction = predict(config, fit.population, jobs=jobs, fitted=fit.best.results)
    path = write_calibration(fit, prediction, out, time.perf_counter() - started)
    console.print(f"wrote [bold]{path}[/bold]")


def _start_of(text: str):
    """``--start``: a preset's name (:data:`~canalsa.users.POPULATIONS`), else knobs as ``--candidates``."""
    from ..users import POPULATIONS

    return POPULATIONS[text] if text in POPULATIONS else _population_of(text, "--start")


def _population_of(text: str, name: str):
    """``"0.6/0.6/0.5/2/3/1.5/2"`` -> the population with those knobs (:data:`~canalsa.users.KNOB_NAMES`)."""
    from ..users import Population
    from .calibration import KNOBS

    parts = text.split("/")
    try:
        values = [float(part) for part in parts]
    except ValueError:
        values = []
    if len(values) != len(KNOBS):
        raise ConfigError(f"candidate {text!r}", name, f"Give {'/'.join(KNOBS)}, e.g. 1/1/1/1/1/1/1")
    return Population(name, **dict(zip(KNOBS, values)))
