"""The ``canalsa study`` commands: paired comparisons, questionnaires, session logs, alignment.

``study_app`` is a typer sub-application; the main command mounts it with
``app.add_typer(study_app, name="study")``. Errors are :class:`~canalsa.errors.CanalsaError`
subclasses, which the main command prints as one line.
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer
from rich.console import Console
from rich.table import Table

from ..errors import ConfigError
from ..files import write_text
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # only annotations here; the commands import what they run (scipy.stats is slow)
    from .results import StudyTable
    from .statistics import StudyComparison

__all__ = ["study_app", "compare", "tlx", "use", "import_log", "alignment"]

study_app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    help="Statistics for user studies: paired comparisons, NASA-TLX and USE scores, session logs, mapping alignment.",
)
console = Console()
errors = Console(stderr=True)

_CONDITIONS_HELP = "Conditions to compare, comma-separated, in order (default: all, in file order)."
_TEST_HELP = "Test: auto (Shapiro-Wilk chooses), t (paired t-test) or wilcoxon (signed-rank)."
_OUT_HELP = "Folder for the tables and plots."


def _split(text: str | None) -> list[str] | None:
    if text is None:
        return None
    items = [item.strip() for item in text.split(",") if item.strip()]
    if not items:
        raise ConfigError(f"{text!r} names nothing", "option", "Give comma-separated names")
    return items


def _comparison_table(study: StudyComparison, task: str) -> Table:
    from .tables import comparison_rows

    header, rows = comparison_rows(study, task)
    table = Table(*header, title=f"[bold]{task}", title_justify="left")
    for row in rows:
        table.add_row(*row)
    return table


def _report(study: StudyComparison, table: StudyTable, out: Path, stem: str, title: str) -> None:
    """Print the comparison, warn about dropped pairs, and write Markdown, CSV and box plots."""
    from .plots import plot_boxplots
    from .tables import comparison_markdown, write_comparison_csv

    if study.pairwise:
        console.print(
            f"{len(study.conditions)} conditions: each pair compared"
            + (", Holm-corrected within each task and measure" if study.correction else " (no correction; see --holm)")
        )
    for task in study.tasks:
        console.print(_comparison_table(study, task))
    for c in study.comparisons:
        if c.dropped:
            errors.print(
                f"[yellow]warning:[/yellow] {c.task}/{c.measure} ({c.condition_a} vs {c.condition_b}): "
                f"{len(c.dropped)} participant(s) without a value in both conditions dropped: {', '.join(c.dropped)}",
                highlight=False,
            )
    if study.ignored_columns:
        errors.print(f"non-numeric columns not analysed: {', '.join(study.ignored_columns)}", style="dim")
    written = [write_text(out / f"{stem}.md", comparison_markdown(study, title))]
    written.append(write_comparison_csv(study, out / f"{stem}.csv"))
    for task in study.tasks:
        written.append(plot_boxplots(table, out / f"{stem}_{task}.png", task, study.measures, study.conditions))
    for path in written:
        console.print(f"wrote [bold]{path}[/bold]")


@study_app.command()
def compare(
    results: Path = typer.Argument(..., help="Results CSV: one row per participant x condition x task."),
    measure: Optional[list[str]] = typer.Option(None, "--measure", "-m", help="A measure column (repeat); default: every numeric column."),
    participant_col: str = typer.Option("participant", help="Column naming the participant."),
    condition_col: str = typer.Option("condition", help="Column naming the condition."),
    task_col: Optional[str] = typer.Option(None, help="Column naming the task (default: 'task' if present)."),
    conditions: Optional[str] = typer.Option(None, help=_CONDITIONS_HELP),
    holm: bool = typer.Option(False, "--holm", help="Holm-correct the pairwise p-values (more than two conditions)."),
    test: Optional[list[str]] = typer.Option(None, "--test", help=_TEST_HELP + " Or MEASURE=TEST (repeat)."),
    out: Path = typer.Option(Path("out/study"), help=_OUT_HELP),
) -> None:
    """Compare conditions per task and measure (Shapiro-Wilk, then paired t-test or Wilcoxon)."""
    from .results import read_results
    from .statistics import compare_conditions

    table = read_results(results, measure or None, participant_col, condition_col, task_col)
    study = compare_conditions(table, measure or None, _split(conditions), "holm" if holm else None, _tests(test))
    _report(study, table, out, "comparison", f"Paired comparison of {results.name}")


def _tests(values: list[str] | None) -> dict[str, str] | str:
    """``--test`` values: one TEST for every measure, or MEASURE=TEST pairs."""
    if not values:
        return "auto"
    if len(values) == 1 and "=" not in values[0]:
        return values[0].strip().lower()
    tests = {}
    for value in values:
        measure, equals, test = value.partition("=")
        if not equals:
            raise ConfigError(f"--test {value!r}", "canalsa study compare", "Give one TEST, or MEASURE=TEST for each")
        tests[measure.strip()] = test.strip().lower()
    return tests


def _questionnaire_report(
    scores, out: Path, stem: str, title: str, conditions: str | None, holm: bool, test: str = "auto"
) -> None:
    from .results import write_results
    from .statistics import compare_conditions

    table = scores.table
    path = write_results(table.rows, out / f"{stem}_scores.csv", table.measures)
    console.print(f"scored {len(table.rows)} answer rows; wrote [bold]{path}[/bold]")
    for measure, columns in scores.columns.items():
        console.print(f"  {measure}: mean of {', '.join(columns)}", highlight=False)
    study = compare_conditions(table, None, _split(conditions), "holm" if holm else None, test.strip().lower())
    _report(study, table, out, stem, title)


@study_app.command()
def tlx(
    answers: Path = typer.Argument(..., help="CSV of NASA-TLX answers: one row per participant x condition (x task)."),
    scale: int = typer.Option(100, help="100: answers 0-100 in steps of 5; 20: raw marks 0-20."),
    performance_reversed: bool = typer.Option(False, help="The form anchored performance 'failure' (0) to 'perfect'."),
    prefix: str = typer.Option("", help="Prefix of the subscale columns, e.g. 'tlx_'."),
    participant_col: str = typer.Option("participant", help="Column naming the participant."),
    condition_col: str = typer.Option("condition", help="Column naming the condition."),
    task_col: Optional[str] = typer.Option(None, help="Column naming the task (default: 'task' if present)."),
    conditions: Optional[str] = typer.Option(None, help=_CONDITIONS_HELP),
    holm: bool = typer.Option(False, "--holm", help="Holm-correct the pairwise p-values."),
    test: str = typer.Option("auto", help=_TEST_HELP + " The paper: wilcoxon."),
    out: Path = typer.Option(Path("out/study"), help=_OUT_HELP),
) -> None:
    """Score raw NASA-TLX (six subscales and their mean, 0-100) and compare the conditions."""
    from .questionnaires import score_tlx

    scores = score_tlx(answers, scale, performance_reversed, prefix, participant_col, condition_col, task_col)
    _questionnaire_report(scores, out, "tlx", f"NASA-TLX (raw) of {answers.name}", conditions, holm, test)


@study_app.command()
def use(
    answers: Path = typer.Argument(..., help="CSV of USE answers: columns use_1 ... use_30 (any subset)."),
    points: int = typer.Option(7, help="Points of the Likert scale."),
    prefix: str = typer.Option("use_", help="Prefix of the item columns."),
    participant_col: str = typer.Option("participant", help="Column naming the participant."),
    condition_col: str = typer.Option("condition", help="Column naming the condition."),
    task_col: Optional[str] = typer.Option(None, help="Column naming the task (default: 'task' if present)."),
    conditions: Optional[str] = typer.Option(None, help=_CONDITIONS_HELP),
    holm: bool = typer.Option(False, "--holm", help="Holm-correct the pairwise p-values."),
    test: str = typer.Option("auto", help=_TEST_HELP + " The paper: t."),
    out: Path = typer.Option(Path("out/study"), help=_OUT_HELP),
) -> None:
    """Score the USE questionnaire (mean per subscale) and compare the conditions."""
    from .questionnaires import score_use

    scores = score_use(answers, points, prefix, participant_col, condition_col, task_col)
    _questionnaire_report(scores, out, "use", f"USE questionnaire of {answers.name}", conditions, holm, test)


@study_app.command("import-log")
def import_log(
    directory: Path = typer.Argument(..., help="Folder of session logs: DIR/<participant>/<condition>/<task>.jsonl."),
    output: Path = typer.Option(Path("results.csv"), "-o", "--output", help="Results CSV to write."),
    time_limit: float = typer.Option(
        480.0, help="Time limit per task, s (the paper: 480): longer task times count as the limit; 0 for none."
    ),
) -> None:
    """Turn canalsa session logs into a results CSV for 'canalsa study compare'."""
    from .logs import import_logs
    from .results import write_results

    imported = import_logs(directory, time_limit if time_limit > 0 else None)
    table = imported.table
    extra = {"mapping": imported.mappings, "source": [str(p.relative_to(directory)) for p in imported.files]}
    path = write_results(table.rows, output, table.measures, extra)
    console.print(
        f"{len(table.rows)} logs: {len(table.participants)} participants, conditions {', '.join(table.conditions)}, "
        f"tasks {', '.join(table.tasks)}",
        highlight=False,
    )
    console.print(f"wrote [bold]{path}[/bold]")


@study_app.command()
def alignment(
    task: Optional[str] = typer.Option(None, help="A bundled task (relocation, painting, laundry); default relocation."),
    canal: Optional[Path] = typer.Option(None, help="A canal saved by 'canalsa build', instead of a task."),
    user: str = typer.Option("front", help="Where the user sits: front, left, right or rear."),
    distance: float = typer.Option(1.0, help="Distance of the user from the robot base, m."),
    mappings: str = typer.Option("fixed,dynamic,view-aligned", help="Mappings to assess, comma-separated."),
    out: Path = typer.Option(Path("out/study"), help=_OUT_HELP),
) -> None:
    """How well each mapping's stick directions match what the user expects, disk by disk."""
    from ..core.mapping import ViewFrame
    from .direction_agreement import agreement_report
    from .plots import plot_agreement
    from .tables import agreement_markdown

    if task is not None and canal is not None:
        raise ConfigError("both --task and --canal given", "canalsa study alignment", "Give one of them")
    name, loaded = _alignment_canal(task, canal)
    report = agreement_report(loaded, ViewFrame.from_name(user, distance), _split(mappings))
    console.print(_alignment_table(report, f"{name}, user {user}"))
    stem = f"alignment_{name}_{user}"
    markdown = write_text(out / f"{stem}.md", agreement_markdown(report, f"Direction agreement: {name}, user {user}"))
    plot = plot_agreement(report, out / f"{stem}.png", title=f"{name}: user {user}")
    console.print(f"wrote [bold]{markdown}[/bold] and [bold]{plot}[/bold]")


def _alignment_canal(task: str | None, canal_file: Path | None):
    if canal_file is not None:
        from ..core.canal import Canal

        return canal_file.stem, Canal.load(canal_file)
    from ..core.build import build_canal
    from ..tasks import bundled_demonstrations

    task = task or "relocation"
    return task, build_canal(bundled_demonstrations(task))


def _alignment_table(report, title: str) -> Table:
    table = Table(title=f"[bold]{title}", title_justify="left")
    for name in ("mapping", "right mean / p90 / max", "right ≤45°", "forward mean / p90 / max", "forward ≤45°",
                 "both ≤45°", "mapping changes", "meaning changes (R/F)", "dead", "duplicated"):  # fmt: skip
        table.add_column(name)
    for row in report.summary_rows():
        table.add_row(
            str(row["mapping"]),
            f"{row['right_mean']:.0f}° / {row['right_p90']:.0f}° / {row['right_max']:.0f}°",
            f"{row['right_within_45']:.0%}",
            f"{row['forward_mean']:.0f}° / {row['forward_p90']:.0f}° / {row['forward_max']:.0f}°",
            f"{row['forward_within_45']:.0%}",
            f"{row['both_within_45']:.0%}",
            str(row["mapping_changes"]),
            f"{row['right_meaning_changes']} / {row['forward_meaning_changes']}",
            str(row["dead"]),
            str(row["duplicated"]),
        )
    return table
