"""The paper's Table I, and the simulation's numbers held against it.

The paper's study had two conditions, GeoSACS and "ours" (the ``geosacs`` and ``ours``
conditions of :mod:`canalsa.evaluation.conditions`), and reported mean ± SD over its
participants for relocation and laundry (painting was judged by eye, with no number):

==========  ======================  ================  ================
task        measure                 GeoSACS           ours
==========  ======================  ================  ================
relocation  completion time (s)     259.02 ± 71.05    220.45 ± 36.60
relocation  correction time (s)     69.29 ± 52.94     54.70 ± 30.22
relocation  objects placed (of 3)   2.55 ± 0.58       3.0 ± 0.0
laundry     completion time (s)     427.13 ± 69.70    385.84 ± 75.50
laundry     correction time (s)     121.43 ± 44.05    107.57 ± 42.64
laundry     laundry score (of 10)   8.26 ± 0.95       9.26 ± 0.96
==========  ======================  ================  ================

:func:`paper_table` prints them beside the simulation's, with the difference of the means.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ["PaperValue", "PAPER_TABLE_I", "PAPER_MEASURES", "SIMULATED_MEASURE", "simulated_value", "paper_table"]


@dataclass(frozen=True)
class PaperValue:
    """Mean and SD of one measure in one condition of the paper's study."""

    mean: float
    sd: float


#: ``(task, measure) -> {condition: PaperValue}``; measures named as in
#: :data:`canalsa.evaluation.measures.MEASURES` (``success``: objects placed, laundry score).
PAPER_TABLE_I: dict[tuple[str, str], dict[str, PaperValue]] = {
    ("relocation", "completion_time"): {"geosacs": PaperValue(259.02, 71.05), "ours": PaperValue(220.45, 36.60)},
    ("relocation", "correction_time"): {"geosacs": PaperValue(69.29, 52.94), "ours": PaperValue(54.70, 30.22)},
    ("relocation", "success"): {"geosacs": PaperValue(2.55, 0.58), "ours": PaperValue(3.0, 0.0)},
    ("laundry", "completion_time"): {"geosacs": PaperValue(427.13, 69.70), "ours": PaperValue(385.84, 75.50)},
    ("laundry", "correction_time"): {"geosacs": PaperValue(121.43, 44.05), "ours": PaperValue(107.57, 42.64)},
    ("laundry", "success"): {"geosacs": PaperValue(8.26, 0.95), "ours": PaperValue(9.26, 0.96)},
}

#: The ``(task, measure)`` pairs of :data:`PAPER_TABLE_I`, in order.
PAPER_MEASURES = tuple(PAPER_TABLE_I)

_LABELS = {"completion_time": "completion time (s)", "correction_time": "correction time (s, polled as GeoSACS)"}
_SUCCESS = {"relocation": "objects placed (of 3)", "laundry": "laundry score (of 10)"}


#: The simulated measure each of the paper's is compared with: the paper's correction time was
#: counted by the authors' polled correction loop (:mod:`canalsa.study.correction_polling`).
SIMULATED_MEASURE = {"correction_time": "polled_correction_time"}


def simulated_value(results: Sequence, task: str, measure: str, condition: str) -> PaperValue | None:
    """Mean and SD (ddof 1) over the results of ``condition`` on ``task``; None when there are none.

    ``results`` are :class:`~canalsa.evaluation.EpisodeResult` objects; ``measure`` is one of
    the paper's (:data:`PAPER_TABLE_I`), read as :data:`SIMULATED_MEASURE` says.
    """
    field = SIMULATED_MEASURE.get(measure, measure)
    values = np.array([getattr(r.measures, field) for r in results
                       if r.spec.task == task and r.spec.condition == condition], dtype=float)  # fmt: skip
    if len(values) == 0:
        return None
    return PaperValue(float(values.mean()), float(values.std(ddof=1)) if len(values) > 1 else 0.0)


def _cell(value: PaperValue | None) -> str:
    return "–" if value is None else f"{value.mean:.2f} ± {value.sd:.2f}"


def _error(simulated: PaperValue | None, paper: PaperValue) -> str:
    if simulated is None:
        return "–"
    difference = simulated.mean - paper.mean
    relative = f" ({100.0 * difference / paper.mean:+.0f} %)" if paper.mean else ""
    return f"{difference:+.2f}{relative}"


def paper_table(results: Sequence, conditions: Sequence[str]) -> str:
    """The paper's Table I beside the simulation's, as Markdown ('' when nothing compares).

    One row per measure of :data:`PAPER_TABLE_I` whose task was simulated; for each of the
    paper's conditions that was simulated: the paper's mean ± SD, the simulation's, and the
    difference of the means (simulated − paper, and relative to the paper's mean).
    """
    shared = [c for c in ("geosacs", "ours") if c in conditions]
    tasks = {r.spec.task for r in results}
    rows = [(task, measure) for task, measure in PAPER_MEASURES if task in tasks]
    if not shared or not rows:
        return ""
    header = ["task", "measure"]
    for condition in shared:
        header += [f"paper {condition}", f"simulated {condition}", f"error {condition}"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for task, measure in rows:
        cells = [task, _SUCCESS[task] if measure == "success" else _LABELS[measure]]
        for condition in shared:
            paper = PAPER_TABLE_I[task, measure][condition]
            simulated = simulated_value(results, task, measure, condition)
            cells += [_cell(paper), _cell(simulated), _error(simulated, paper)]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)
