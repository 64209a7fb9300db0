"""The study's files: results CSV, a Table-I-style report, the full comparison, and plots.

:func:`write_report` writes into one folder:

=======================  ===========================================================================
``results.csv``          one row per participant x condition x task: ``participant``, ``condition``,
                         ``task``, then every measure (:data:`canalsa.evaluation.measures.MEASURES`,
                         then :data:`~canalsa.evaluation.measures.RECORDED`); ``canalsa study
                         compare results.csv`` reads it
``episodes.csv``         the same rows with the design and the run: order in the session, user
                         model, layout seed, simulated and wall-clock seconds, real-time factor, how
                         the corrections ended
``participants.csv``     every participant's sampled parameters
``report.md``            Table I: per task, one row per measure, mean ± SD per condition and the
                         paired comparisons' p-values; the paper's Table I beside it; the
                         alignment of each condition's mapping along each task's canal; how fast
                         the simulation ran
``comparison.md/.csv``   every paired comparison in full (test, statistic, effect size, outliers)
``boxplots_<task>.png``  a box per condition for each measure, participants joined
``alignment_<task>.png`` each mapping's direction error along the task's canal
=======================  ===========================================================================

The statistics are :func:`canalsa.study.compare_conditions` (Shapiro-Wilk on the differences,
then a paired t-test or Wilcoxon signed-rank), with Holm's correction over the pairs of
conditions within each task and measure.
"""

from __future__ import annotations

import csv
import dataclasses
import itertools
import os
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path

import numpy as np

from ..core.mapping import ViewFrame
from ..files import atomic_open, ensure_folder, write_text
from ..study import (
    StudyRow,
    agreement_markdown,
    agreement_report,
    compare_conditions,
    comparison_markdown,
    read_results,
    write_comparison_csv,
    write_results,
)
from ..study.plots import plot_agreement, plot_boxplots
from ..study.statistics import StudyComparison
from ..study.tables import format_mean_sd, format_p
from .conditions import condition_named
from .measures import MEASURES, RECORDED
from .paper import paper_table
from .simulated_study import EpisodeResult, StudyConfig

__all__ = ["MEASURE_LABELS", "SUCCESS_LABELS", "measure_label", "write_results_csv", "table_i", "write_report"]

#: How the report names each measure.
MEASURE_LABELS = {
    "completion_time": "completion time (s)",
    "completed": "plan done within the limit (share)",
    "correction_time": "correction time (s)",
    "correction_share": "correction share",
    "wrong_direction_time": "wrong-direction time (s)",
    "excursions": "excursions out of the canal",
    "task_score": "task score",
    "corrections": "corrections",
    "notices": "wrong directions noticed",
    "presses": "button presses",
    "failed_grasps": "failed grasps",
}

#: The success measure's name per task.
SUCCESS_LABELS = {
    "relocation": "objects placed (of 3)",
    "laundry": "laundry score (of 10)",
    "painting": "similarity to the intended drawing (Dice)",
}


def measure_label(measure: str, task: str) -> str:
    """The report's name of ``measure`` on ``task``."""
    if measure == "success":
        return SUCCESS_LABELS.get(task, "success")
    return MEASURE_LABELS.get(measure, measure)


def write_results_csv(results: Sequence[EpisodeResult], path: str | Path) -> Path:
    """Write ``results.csv``: one row per participant x condition x task, every measure."""
    rows = [
        StudyRow(r.spec.participant_id, r.spec.condition, r.spec.task, r.measures.as_dict())
        for r in results
    ]
    return write_results(rows, path, (*MEASURES, *RECORDED))


def _write_csv(path: Path, header: Sequence[str], rows: Sequence[Sequence[object]]) -> Path:
    with atomic_open(path, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(header)
        writer.writerows(rows)
    return path


def _write_episodes(results: Sequence[EpisodeResult], path: Path) -> Path:
    header = ["participant", "condition", "task", "order", "seat", "user_model", "layout_seed", "simulated_s", "run_s",
              "wall_s", "real_time_factor", "reached", "accepted", "arrived"]  # fmt: skip
    rows = [
        [r.spec.participant_id, r.spec.condition, r.spec.task, r.spec.order, r.spec.view, r.spec.user_model,
         r.spec.layout_seed,
         f"{r.simulated_seconds:.2f}", f"{r.run_seconds:.2f}", f"{r.wall_seconds:.2f}", f"{r.real_time_factor:.2f}",
         r.reach_outcomes["reached"], r.reach_outcomes["accepted"], r.reach_outcomes["arrived"]]  # fmt: skip
        for r in results
    ]
    return _write_csv(path, header, rows)


def _write_participants(results: Sequence[EpisodeResult], path: Path) -> Path:
    participants = {r.spec.participant_id: r.spec.participant for r in results}
    names = [name for name in asdict(next(iter(participants.values()))) if name != "number"]
    rows = [[pid, *(f"{getattr(p, name):.6g}" for name in names)] for pid, p in participants.items()]
    return _write_csv(path, ["participant", *names], rows)


def table_i(comparison: StudyComparison, results: Sequence[EpisodeResult], conditions: Sequence[str]) -> str:
    """Table I as Markdown: rows = task x measure, columns = mean ± SD per condition and p per pair.

    Each p-value cell is the Holm-adjusted p of the pair's paired test, with ``t`` (paired
    t-test) or ``W`` (Wilcoxon signed-rank); an en dash where no test is defined (e.g. every
    difference equal), with the reason in ``comparison.md``.
    """
    pairs = list(itertools.combinations(conditions, 2))
    header = ["task", "measure", *(f"{c} (mean ± SD)" for c in conditions), *(f"p {a} vs {b}" for a, b in pairs)]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    found = {(c.task, c.measure, c.condition_a, c.condition_b): c for c in comparison.comparisons}
    for task in comparison.tasks:
        for measure in MEASURES:
            cells = [task, measure_label(measure, task)]
            for condition in conditions:
                values = np.array([getattr(r.measures, measure) for r in results
                                   if r.spec.task == task and r.spec.condition == condition], dtype=float)  # fmt: skip
                sd = float(values.std(ddof=1)) if len(values) > 1 else 0.0
                cells.append(format_mean_sd(float(values.mean()), sd) if len(values) else "–")
            for a, b in pairs:
                c = found.get((task, measure, a, b))
                if c is None or c.test is None:
                    cells.append("–")
                else:
                    letter = "t" if c.test.df is not None else "W"
                    cells.append(f"{format_p(c.p_adjusted if c.p_adjusted is not None else c.test.p_value)} ({letter})")
            lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _speed(results: Sequence[EpisodeResult], wall_seconds: float, jobs: int) -> list[str]:
    simulated = sum(r.simulated_seconds for r in results)
    run = sum(r.run_seconds for r in results)
    return [
        f"- {len(results)} episodes, {simulated:.0f} s simulated in {wall_seconds:.0f} s of wall-clock time "
        f"with {jobs} process{'es' if jobs > 1 else ''}: {len(results) / max(wall_seconds, 1e-9):.3f} episodes/s, "
        f"{simulated / max(wall_seconds, 1e-9):.1f}x real time overall.",
        f"- Real-time factor of the run loop in one process: {simulated / max(run, 1e-9):.1f}x "
        f"(episode median {np.median([r.real_time_factor for r in results]):.1f}x); building each episode's "
        f"robot and scene took {np.median([r.wall_seconds - r.run_seconds for r in results]):.1f} s (median).",
        f"- Machine: {os.cpu_count()} CPUs, load average {_load()} (1, 5, 15 min) when the report was written "
        "(wall-clock speeds fall with the load; the run-loop CPU cost does not).",
    ]


def _load() -> str:
    try:
        return " / ".join(f"{value:.1f}" for value in os.getloadavg())
    except OSError:  # not available on this platform
        return "unknown"


def write_report(
    results: Sequence[EpisodeResult],
    config: StudyConfig,
    out: str | Path,
    wall_seconds: float,
    jobs: int,
) -> dict[str, Path]:
    """Write every file of the study into ``out`` (see the module docstring); returns them by name."""
    out = ensure_folder(out)
    files = {
        "results": write_results_csv(results, out / "results.csv"),
        "episodes": _write_episodes(results, out / "episodes.csv"),
        "participants": _write_participants(results, out / "participants.csv"),
    }
    table = read_results(files["results"], measures=(*MEASURES, *RECORDED))
    comparison = compare_conditions(table, conditions=config.conditions, correction="holm")
    files["comparison"] = out / "comparison.md"
    write_text(files["comparison"], comparison_markdown(comparison, "Simulated study: every paired comparison"))
    files["comparison_csv"] = write_comparison_csv(comparison, out / "comparison.csv")
    alignment_sections = []
    for task in config.tasks:
        files[f"boxplots_{task}"] = plot_boxplots(table, out / f"boxplots_{task}.png", task, MEASURES, config.conditions)
        report = condition_agreement(task, ViewFrame.from_name(config.seat_of(task)), config.conditions)
        files[f"alignment_{task}"] = plot_agreement(report, out / f"alignment_{task}.png", f"{task}: mapping alignment")
        alignment_sections.append(agreement_markdown(report, f"{task}").replace("# ", "### ", 1))
    files["report"] = out / "report.md"
    write_text(files["report"], _report_text(results, config, comparison, alignment_sections, wall_seconds, jobs))
    return files


def _report_text(
    results: Sequence[EpisodeResult],
    config: StudyConfig,
    comparison: StudyComparison,
    alignment_sections: list[str],
    wall_seconds: float,
    jobs: int,
) -> str:
    orders = sorted({" → ".join(_order_of(results, r.spec.participant_id)) for r in results})
    seats = ", ".join(f"{task}: {config.seat_of(task)}" for task in config.tasks)
    paper = paper_table(results, config.conditions)
    population = getattr(config.population, "name", config.population)
    lines = [
        "# Simulated comparative study",
        "",
        f"{config.participants} simulated participants ({config.user_model} user model, population "
        f"{population}, seed {config.seed}), tasks {', '.join(config.tasks)}, conditions "
        f"{', '.join(config.conditions)}; within subjects, the condition order counterbalanced with a Williams "
        f"design ({len(orders)} orders); limit {config.time_limit:g} s per task; seats ({seats}). "
        "These are simulated users (see docs/evaluation.md): the numbers describe the conditions as the "
        "user model experiences them, not people.",
        "",
        "Conditions:",
        "",
        *(f"- `{name}`: {condition_named(name).description}." for name in config.conditions),
        "",
        "## Table I (simulated)",
        "",
        table_i(comparison, results, config.conditions),
        "",
        "Mean ± SD over the participants. p: paired comparison per task and measure (Shapiro–Wilk on the "
        "differences, then paired t-test (t) or Wilcoxon signed-rank (W)), Holm-corrected over the "
        f"{_pairs(len(config.conditions))} of conditions; '–': no test defined "
        "(see comparison.md). Completion time is the task time, start to stop, capped at the limit.",
        "",
        *([ "## The paper's Table I beside the simulation", "", paper, ""] if paper else []),
        "## Direction agreement along each task's canal",
        "",
        *alignment_sections,
        "",
        "## Simulation",
        "",
        *_speed(results, wall_seconds, jobs),
        "",
        "Files: results.csv, episodes.csv, participants.csv, comparison.md, comparison.csv, "
        "boxplots_<task>.png, alignment_<task>.png.",
    ]
    return "\n".join(lines) + "\n"


def _pairs(n: int) -> str:
    count = n * (n - 1) // 2
    return "1 pair" if count == 1 else f"{count} pairs"


def _order_of(results: Sequence[EpisodeResult], participant: str) -> tuple[str, ...]:
    episodes = sorted((r.spec.order, r.spec.condition) for r in results if r.spec.participant_id == participant)
    return tuple(dict.fromkeys(condition for _, condition in episodes))


def condition_agreement(task: str, view: ViewFrame, conditions: Sequence[str]):
    """Alignment of each condition's mapping along the task's canal as that condition builds it.

    The conditions' canals share their disk centres (smoothing turns the disks, it does not move
    them), so the per-condition results are gathered in one report on the first condition's
    canal, each named after its condition.
    """
    reports = [agreement_report(condition_named(c).canal(task), view, [condition_named(c).mapping]) for c in conditions]
    renamed = tuple(dataclasses.replace(r.mappings[0], name=c) for r, c in zip(reports, conditions))
    return dataclasses.replace(reports[0], mappings=renamed)
