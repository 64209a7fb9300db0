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

from ..cli_vocabulary import VocabularyGroup, folder_option, force_option, mapping_option, names_of, output_option
from ..cli_vocabulary import checked_choice, task_option, user_option
from ..errors import ConfigError
from ..vocabulary import MAPPING_NAMES, TASKS, VIEW_NAMES
from ..files import check_new_output, write_text
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # only annotations here; the commands import what they run (scipy.stats is slow)
    from .results import StudyTable
    from .statistics import StudyComparison

__all__ = ["study_app", "compare", "tlx", "use", "import_log", "alignment"]

study_app = typer.Typer(
    cls=VocabularyGroup,
    rich_markup_mode=None,
    add_completion=False,
    no_args_is_help=True,
    help="Statistics for user studies: paired comparisons, NASA-TLX and USE scores, session logs, mapping alignment.",
)
console = Console()
errors = Console(stderr=True)

_CONDITIONS_HELP = "Conditions to compare, in order (repeat, or comma-separated). Default: all, in file order."
_TEST_HELP = "Test: auto (Shapiro-Wilk chooses), t (paired t-test) or wilcoxon (signed-rank)."
_OUT_HELP = "Folder for the tables and plots."


def _conditions(values: list[str] | None) -> list[str] | None:
    """``--condition`` values as names in order; None (all conditions) when not given."""
    if values is None:
        return None
    names = list(names_of(values))
    if not names:
        raise ConfigError(f"{values!r} names no condition", "--condition", "Give names, e.g. --condition geosacs,ours")
    return names


def _check_outputs(paths, force: bool) -> None:
    """Refuse, before anything is written, to replace any of ``paths`` without ``--force``."""
    for path in paths:
        check_new_output(path, force)


def _comparison_table(study: StudyComparison, task: str) -> Table:
    from .tables import comparison_rows

    header, rows = comparison_rows(study, task)
    table = Table(*header, title=f"[bold]{task}", title_justify="left")
    for row in rows:
        table.add_row(*row)
    return table


def _report_files(out: Path, stem: str, tasks) -> list[Path]:
    """The files :func:`_report` writes: Markdown, CSV and one box plot per task."""
    return [out / f"{stem}.md", out / f"{stem}.csv", *(out / f"{stem}_{task}.png" for task in tasks)]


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
    conditions: Optional[list[str]] = typer.Option(None, "--condition", metavar="CONDITION", help=_CONDITIONS_HELP),
    holm: bool = typer.Option(False, "--holm", help="Holm-correct the pairwise p-values (more than two conditions)."),
    test: Optional[list[str]] = typer.Option(None, "--test", help=_TEST_HELP + " Or MEASURE=TEST (repeat)."),
    out: Path = folder_option(Path("out/study"), _OUT_HELP),
    force: bool = force_option("Overwrite the tables and plots if they exist."),
) -> None:
    """Compare conditions per task and measure (Shapiro-Wilk, then paired t-test or Wilcoxon)."""
    from .results import read_results
    from .statistics import compare_conditions

    table = read_results(results, measure or None, participant_col, condition_col, task_col)
    study = compare_conditions(table, measure or None, _conditions(conditions), "holm" if holm else None, _tests(test))
    _check_outputs(_report_files(out, "comparison", study.tasks), force)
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
    scores, out: Path, stem: str, title: str, conditions: list[str] | None, holm: bool, test: str, force: bool
) -> None:
    from .results import write_results
    from .statistics import compare_conditions

    table = scores.table
    study = compare_conditions(table, None, _conditions(conditions), "holm" if holm else None, test.strip().lower())
    _check_outputs([out / f"{stem}_scores.csv", *_report_files(out, stem, study.tasks)], force)
    path = write_results(table.rows, out / f"{stem}_scores.csv", table.measures)
    console.print(f"scored {len(table.rows)} answer rows; wrote [bold]{path}[/bold]")
    for measure, columns in scores.columns.items():
        console.print(f"  {measure}: mean of {', '.join(columns)}", highlight=False)
    _report(study, table, out, stem, title)


@study_app.command()
def tlx(
    answers: Path = typer.Argument(..., help="CSV of NASA-TLX answers: one row per participant x condition (x task)."),
    scale: int = typer.Option(100, help="100: answers 0-100 in steps of 5; 20: raw marks 0-20."),
    performance_reversed: bool = typer.Option(False, "--performance-reversed", help="The form anchored performance 'failure' (0) to 'perfect'."),
    prefix: str = typer.Option("", help="Prefix of the subscale columns, e.g. 'tlx_'."),
    participant_col: str = typer.Option("participant", help="Column naming the participant."),
    condition_col: str = typer.Option("condition", help="Column naming the condition."),
    task_col: Optional[str] = typer.Option(None, help="Column naming the task (default: 'task' if present)."),
    conditions: Optional[list[str]] = typer.Option(None, "--condition", metavar="CONDITION", help=_CONDITIONS_HELP),
    holm: bool = typer.Option(False, "--holm", help="Holm-correct the pairwise p-values."),
    test: str = typer.Option("auto", help=_TEST_HELP + " The paper: wilcoxon."),
    out: Path = folder_option(Path("out/study"), _OUT_HELP),
    force: bool = force_option("Overwrite the tables and plots if they exist."),
) -> None:
    """Score raw NASA-TLX (six subscales and their mean, 0-100) and compare the conditions."""
    from .questionnaires import score_tlx

    scores = score_tlx(answers, scale, performance_reversed, prefix, participant_col, condition_col, task_col)
    _questionnaire_report(scores, out, "tlx", f"NASA-TLX (raw) of {answers.name}", conditions, holm, test, force)


@study_app.command()
def use(
    answers: Path = typer.Argument(..., help="CSV of USE answers: columns use_1 ... use_30 (any subset)."),
    points: int = typer.Option(7, help="Points of the Likert scale."),
    prefix: str = typer.Option("use_", help="Prefix of the item columns."),
    participant_col: str = typer.Option("participant", help="Column naming the participant."),
    condition_col: str = typer.Option("condition", help="Column naming the condition."),
    task_col: Optional[str] = typer.Option(None, help="Column naming the task (default: 'task' if present)."),
    conditions: Optional[list[str]] = typer.Option(None, "--condition", metavar="CONDITION", help=_CONDITIONS_HELP),
    holm: bool = typer.Option(False, "--holm", help="Holm-correct the pairwise p-values."),
    test: str = typer.Option("auto", help=_TEST_HELP + " The paper: t."),
    out: Path = folder_option(Path("out/study"), _OUT_HELP),
    force: bool = force_option("Overwrite the tables and plots if they exist."),
) -> None:
    """Score the USE questionnaire (mean per subscale) and compare the conditions."""
    from .questionnaires import score_use

    scores = score_use(answers, points, prefix, participant_col, condition_col, task_col)
    _questionnaire_report(scores, out, "use", f"USE questionnaire of {answers.name}", conditions, holm, test, force)


@study_app.command("import-log")
def import_log(
    directory: Path = typer.Argument(..., help="Folder of session logs: DIR/<participant>/<condition>/<task>.jsonl."),
    output: Path = output_option("Results CSV to write.", Path("results.csv")),
    time_limit: float = typer.Option(
        480.0, help="Time limit per task, s (the paper: 480): longer task times count as the limit; 0 for none."
    ),
    force: bool = force_option("Overwrite the results CSV if it exists."),
) -> None:
    """Turn canalsa session logs into a results CSV for 'canalsa study compare'."""
    from .logs import import_logs
    from .results import write_results

    check_new_output(output, force)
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


#: The mappings ``canalsa study alignment`` assesses by default.
_ALIGNMENT_MAPPINGS = ("fixed", "dynamic", "view-aligned")


@study_app.command()
def alignment(
    task: Optional[str] = task_option(None, "A bundled task (relocation, painting, laundry); default relocation."),
    canal: Optional[Path] = typer.Option(None, help="A canal saved by 'canalsa build', instead of a task."),
    user: str = user_option(),
    distance: float = typer.Option(1.0, help="Distance of the user from the robot base, m."),
    mappings: Optional[list[str]] = mapping_option(
        None, f"Mappings to assess (repeat, or comma-separated). Default: {','.join(_ALIGNMENT_MAPPINGS)}."
    ),
    out: Path = folder_option(Path("out/study"), _OUT_HELP),
    force: bool = force_option("Overwrite the tables and plots if they exist."),
) -> None:
    """How well each mapping's stick directions match what the user expects, disk by disk."""
    from ..core.mapping import ViewFrame
    from .direction_agreement import agreement_report
    from .plots import plot_agreement
    from .tables import agreement_markdown

    if task is not None and canal is not None:
        raise ConfigError("both --task and --canal given", "canalsa study alignment", "Give one of them")
    task = None if task is None else checked_choice(task, TASKS, "--task", "task")
    user = checked_choice(user, VIEW_NAMES, "--user", "seat")
    chosen = [checked_choice(m, MAPPING_NAMES, "--mapping", "input mapping") for m in names_of(mappings, _ALIGNMENT_MAPPINGS)]
    name, loaded = _alignment_canal(task, canal)
    report = agreement_report(loaded, ViewFrame.from_name(user, distance), chosen)
    stem = f"alignment_{name}_{user}"
    _check_outputs([out / f"{stem}.md", out / f"{stem}.png"], force)
    console.print(_alignment_table(report, f"{name}, user {user}"))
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


#: Columns of the alignment table: (header, rich justification). Two-line headers and angles
#: without a degree sign in every cell keep it within 100 columns.
_ALIGNMENT_COLUMNS = (
    ("mapping", "left"), ("right, °\nmean/p90/max", "right"), ("right\n≤45°", "right"),
    ("forward, °\nmean/p90/max", "right"), ("fwd\n≤45°", "right"), ("both\n≤45°", "right"),
    ("mapping\nchanges", "right"), ("meaning\nchanges R/F", "right"), ("dead", "right"), ("dupli-\ncated", "right"),
)  # fmt: skip


def _alignment_table(report, title: str) -> Table:
    """The mappings side by side, at most 100 columns wide (``docs/study.md`` explains each column)."""
    from rich import box

    table = Table(title=f"[bold]{title}", title_justify="left", box=box.SIMPLE_HEAD, show_edge=False,
                  pad_edge=False, collapse_padding=True)
    for name, justify in _ALIGNMENT_COLUMNS:
        table.add_column(name, justify=justify, no_wrap=True)
    for row in report.summary_rows():
        table.add_row(
            str(row["mapping"]),
            f"{row['right_mean']:.0f}/{row['right_p90']:.0f}/{row['right_max']:.0f}",
            f"{row['right_within_45']:.0%}",
            f"{row['forward_mean']:.0f}/{row['forward_p90']:.0f}/{row['forward_max']:.0f}",
            f"{row['forward_within_45']:.0%}",
            f"{row['both_within_45']:.0%}",
            str(row["mapping_changes"]),
            f"{row['right_meaning_changes']} / {row['forward_meaning_changes']}",
            str(row["dead"]),
            str(row["duplicated"]),
        )
    return table
