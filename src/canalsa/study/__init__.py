"""Measures and statistics for real and simulated user studies.

* :mod:`~canalsa.study.direction_agreement`: what each mapping's stick directions do against what the user
  expects, disk by disk along a canal (no users needed); its results are
  :mod:`~canalsa.study.agreement_results`;
* :mod:`~canalsa.study.results`: the results table (one row per participant x condition x task)
  and its CSV file;
* :mod:`~canalsa.study.statistics`: paired comparisons of every pair of conditions, per task and
  measure, with Holm's correction; one test is :mod:`~canalsa.study.paired_tests` (Shapiro-Wilk,
  then paired t-test or Wilcoxon signed-rank, effect sizes), the summary of one condition with
  its outliers (Tukey's fences) :mod:`~canalsa.study.condition_summary`;
* :mod:`~canalsa.study.questionnaires`: NASA-TLX (raw) and USE scoring;
* :mod:`~canalsa.study.session_measures`: the measures of one session, from its log;
* :mod:`~canalsa.study.correction_polling`: the correction time as the GeoSACS authors' node
  counted it (a 0.2 s correction loop);
* :mod:`~canalsa.study.logs`: session logs to a results table;
* :mod:`~canalsa.study.tables`, :mod:`~canalsa.study.plots`: Markdown/CSV tables and figures;
* :mod:`~canalsa.study.cli`: the ``canalsa study`` commands.

``docs/study.md`` describes the measures, the tests and the file layouts. The names below load on
first use (PEP 562): ``canalsa.study.session_measures`` does not import scipy.stats.
"""

from __future__ import annotations

import importlib
from typing import Any

#: Public name -> the submodule that defines it.
_EXPORTS = {
    "AgreementReport": "direction_agreement",
    "AngleSummary": "direction_agreement",
    "MappingAgreement": "direction_agreement",
    "agreement_report": "direction_agreement",
    "expected_directions": "direction_agreement",
    "LogImport": "logs",
    "import_logs": "logs",
    "TLX_SUBSCALES": "questionnaires",
    "USE_ITEMS": "questionnaires",
    "USE_SUBSCALES": "questionnaires",
    "QuestionnaireScores": "questionnaires",
    "score_tlx": "questionnaires",
    "score_use": "questionnaires",
    "StudyRow": "results",
    "StudyTable": "results",
    "read_results": "results",
    "write_results": "results",
    "ConditionSummary": "statistics",
    "PairedComparison": "statistics",
    "PairedTest": "statistics",
    "StudyComparison": "statistics",
    "TukeyFences": "statistics",
    "compare_conditions": "statistics",
    "holm_adjust": "statistics",
    "paired_test": "statistics",
    "rank_biserial": "statistics",
    "tukey_fences": "statistics",
    "agreement_markdown": "tables",
    "comparison_markdown": "tables",
    "write_comparison_csv": "tables",
    "SessionSummary": "session_measures",
    "summarize_session": "session_measures",
    "polled_correction_time": "correction_polling",
}

__all__ = list(_EXPORTS)


def __getattr__(name: str) -> Any:
    """Load a public name from its submodule on first use (PEP 562)."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'canalsa.study' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
