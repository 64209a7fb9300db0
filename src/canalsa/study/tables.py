"""Tables of study results: Markdown for reading, CSV for further analysis.

:func:`comparison_markdown` lays out a :class:`~canalsa.study.statistics.StudyComparison` like
Table I of the paper (mean and SD per condition, test, p-value), one section per task;
:func:`write_comparison_csv` writes every number of every comparison. :func:`agreement_markdown`
tabulates an :class:`~canalsa.study.direction_agreement.AgreementReport`.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

from ..files import atomic_open
from .direction_agreement import AgreementReport
from .statistics import NORMALITY_ALPHA, TUKEY_K, PairedComparison, StudyComparison

__all__ = [
    "format_number",
    "format_mean_sd",
    "format_p",
    "comparison_rows",
    "comparison_markdown",
    "write_comparison_csv",
    "agreement_markdown",
    "COMPARISON_CSV_COLUMNS",
]

#: Columns of :func:`write_comparison_csv`, in order.
COMPARISON_CSV_COLUMNS = (
    "task",
    "measure",
    "condition_a",
    "condition_b",
    "n",
    "dropped",
    "mean_a",
    "sd_a",
    "median_a",
    "mean_b",
    "sd_b",
    "median_b",
    "mean_difference",
    "sd_difference",
    "shapiro_w",
    "shapiro_p",
    "test",
    "statistic",
    "df",
    "p_value",
    "p_holm",
    "effect_size",
    "effect_size_name",
    "outliers_a",
    "outliers_b",
    "note",
)


def format_number(value: float | None) -> str:
    """Four significant digits; an en dash for None."""
    return "–" if value is None else f"{value:.4g}"


def format_mean_sd(mean: float, sd: float) -> str:
    """``mean ± sd`` with the decimals that give the mean three significant digits (at most 4)."""
    magnitude = abs(mean) if mean != 0.0 else abs(sd)
    decimals = 2 if magnitude == 0.0 else min(4, max(0, 2 - math.floor(math.log10(magnitude))))
    return f"{mean:.{decimals}f} ± {sd:.{decimals}f}"


def format_p(p: float | None) -> str:
    """A p-value with three decimals, ``< 0.001`` below that; an en dash for None."""
    if p is None:
        return "–"
    return "< 0.001" if p < 0.001 else f"{p:.3f}"


def _comparison_cells(comparison: PairedComparison, correction: bool) -> dict[str, str]:
    """Display texts of one comparison: ``a``, ``b`` (mean ± SD), ``n``, ``test``,
    ``statistic``, ``p``, ``p_holm`` (when ``correction``), ``effect``, ``outliers``."""
    c = comparison
    test = c.test
    cells = {
        "a": "–" if c.a is None else format_mean_sd(c.a.mean, c.a.sd),
        "b": "–" if c.b is None else format_mean_sd(c.b.mean, c.b.sd),
        "n": str(c.n) + (f" ({len(c.dropped)} dropped)" if c.dropped else ""),
        "test": test.test if test else f"none: {c.note}",
        "statistic": "–" if test is None else ("t" if test.df is not None else "W") + f" = {format_number(test.statistic)}",
        "p": format_p(test.p_value if test else None),
        "effect": "–" if test is None else f"{test.effect_size_name} = {test.effect_size:.2f}",
        "outliers": _outliers(c),
    }
    if correction:
        cells["p_holm"] = format_p(c.p_adjusted)
    return cells


def _outliers(c: PairedComparison) -> str:
    parts = [f"{s.condition}: {', '.join(s.outliers)}" for s in (c.a, c.b) if s is not None and s.outliers]
    return "; ".join(parts) if parts else "none"


def comparison_markdown(study: StudyComparison, title: str | None = None) -> str:
    """The comparison as Markdown: method notes, then one table per task."""
    lines = [f"# {title or 'Paired comparison'}", ""]
    if study.source:
        lines += [f"Data: `{study.source}`.", ""]
    lines += _method_notes(study)
    for task in study.tasks:
        lines += ["", f"## {task}", ""]
        header, rows = comparison_rows(study, task)
        lines.append("| " + " | ".join(header) + " |")
        lines.append("|" + "---|" * len(header))
        lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def _method_notes(study: StudyComparison) -> list[str]:
    conditions = ", ".join(study.conditions)
    notes = [
        f"Conditions: {conditions}. Differences are later minus earlier condition.",
        "",
        f"Test per task and measure: Shapiro–Wilk on the paired differences; paired t-test if "
        f"p > {NORMALITY_ALPHA:g}, else Wilcoxon signed-rank (zero differences discarded). Effect size: "
        "Cohen's d_z for the t-test, matched-pairs rank-biserial r for Wilcoxon (positive when the later "
        f"condition is larger). Mean ± SD over the paired participants. Outliers: outside Tukey's fences "
        f"({TUKEY_K:g} IQR) per condition, flagged, not removed.",
    ]
    if study.forced_tests:
        names = {"t": "paired t-test", "wilcoxon": "Wilcoxon signed-rank"}
        forced = "; ".join(f"{m}: {names[test]}" for m, test in study.forced_tests)
        notes += ["", f"Test forced (not chosen by Shapiro–Wilk) for {forced}."]
    if study.pairwise:
        pairs = len(study.conditions) * (len(study.conditions) - 1) // 2
        corrected = "Holm-corrected" if study.correction == "holm" else "not corrected for multiple comparisons"
        notes += ["", f"{len(study.conditions)} conditions: each pair is compared ({pairs} comparisons per "
                      f"task and measure), p-values {corrected} within each task and measure."]  # fmt: skip
    if study.dropped_pairs:
        notes += ["", f"{study.dropped_pairs} participant values were dropped for lack of a pair (see 'n')."]
    if study.ignored_columns:
        notes += ["", f"Non-numeric columns not analysed: {', '.join(study.ignored_columns)}."]
    return notes


def comparison_rows(study: StudyComparison, task: str) -> tuple[list[str], list[list[str]]]:
    """Column names and display rows of one task's comparisons (Table I layout)."""
    correction = study.correction == "holm"
    two = not study.pairwise
    a_name, b_name = (study.conditions if two else ("condition a", "condition b"))
    header = ["measure", f"{a_name} (mean ± SD)", f"{b_name} (mean ± SD)", "n", "test", "statistic", "p"]
    header += ["p (Holm)"] if correction else []
    header += ["effect size", "outliers"]
    rows = []
    for c in study.of_task(task):
        cells = _comparison_cells(c, correction)
        a, b = (cells["a"], cells["b"]) if two else (f"{c.condition_a}: {cells['a']}", f"{c.condition_b}: {cells['b']}")
        row = [c.measure, a, b, cells["n"], cells["test"], cells["statistic"], cells["p"]]
        row += [cells["p_holm"]] if correction else []
        row += [cells["effect"], cells["outliers"]]
        rows.append(row)
    return header, rows


def write_comparison_csv(study: StudyComparison, path: str | Path) -> Path:
    """Write every comparison as one CSV row (:data:`COMPARISON_CSV_COLUMNS`); None is empty."""
    path = Path(path)
    with atomic_open(path, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(COMPARISON_CSV_COLUMNS)
        for c in study.comparisons:
            writer.writerow(["" if v is None else v for v in _csv_values(c)])
    return path


def _csv_values(c: PairedComparison) -> list:
    def of(value: object, name: str) -> object:
        return None if value is None else getattr(value, name)

    test, a, b = c.test, c.a, c.b
    return [
        c.task,
        c.measure,
        c.condition_a,
        c.condition_b,
        c.n,
        " ".join(c.dropped),
        of(a, "mean"),
        of(a, "sd"),
        of(a, "median"),
        of(b, "mean"),
        of(b, "sd"),
        of(b, "median"),
        c.mean_difference,
        c.sd_difference,
        of(test, "normality_statistic"),
        of(test, "normality_p"),
        of(test, "test"),
        of(test, "statistic"),
        of(test, "df"),
        of(test, "p_value"),
        c.p_adjusted,
        of(test, "effect_size"),
        of(test, "effect_size_name"),
        " ".join(of(a, "outliers") or ()),
        " ".join(of(b, "outliers") or ()),
        c.note,
    ]


def agreement_markdown(report: AgreementReport, title: str = "Direction agreement") -> str:
    """The alignment summary as Markdown: one row per mapping, angles in degrees."""
    view = report.view
    lines = [
        f"# {title}",
        "",
        f"{report.n_disks} disks ({int(report.vertical.sum())} near-vertical); user at "
        f"{tuple(round(float(v), 3) for v in view.origin)} facing {tuple(round(float(v), 3) for v in view.forward)}. "
        "Errors: angle between what the stick axis does and what the user expects (right: the view's right; "
        "forward: away on near-horizontal disks, up on near-vertical ones), projected on the disk plane.",
        f"Expectation within 5° of the disk normal (no better in-plane direction): right on "
        f"{int(report.right_degenerate.sum())} disks, forward on {int(report.forward_degenerate.sum())}.",
        "",
        "| mapping | right mean / median / p90 / max | right ≤ 45° | forward mean / median / p90 / max "
        "| forward ≤ 45° | both ≤ 45° | raw mean right / forward | mapping changes | meaning changes right / forward "
        "| dead | duplicated |",
        "|" + "---|" * 11,
    ]
    for row in report.summary_rows():
        lines.append(
            f"| {row['mapping']} | {_angles(row, 'right')} | {row['right_within_45']:.0%} | {_angles(row, 'forward')} "
            f"| {row['forward_within_45']:.0%} | {row['both_within_45']:.0%} "
            f"| {row['right_raw_mean']:.1f}° / {row['forward_raw_mean']:.1f}° | {row['mapping_changes']} "
            f"| {row['right_meaning_changes']} / {row['forward_meaning_changes']} | {row['dead']} | {row['duplicated']} |"
        )
    return "\n".join(lines) + "\n"


def _angles(row: dict, axis: str) -> str:
    return " / ".join(f"{row[f'{axis}_{k}']:.1f}°" for k in ("mean", "median", "p90", "max"))
