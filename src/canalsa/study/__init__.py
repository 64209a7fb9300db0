"""Measures and statistics for real and simulated user studies.

* :mod:`~canalsa.study.direction_agreement`: what each mapping's stick directions do against what the user
  expects, disk by disk along a canal (no users needed);
* :mod:`~canalsa.study.results`: the results table (one row per participant x condition x task)
  and its CSV file;
* :mod:`~canalsa.study.statistics`: paired comparisons chosen as the paper did (Shapiro-Wilk,
  then paired t-test or Wilcoxon signed-rank), effect sizes, Tukey's fences, Holm's correction;
* :mod:`~canalsa.study.questionnaires`: NASA-TLX (raw) and USE scoring;
* :mod:`~canalsa.study.logs`: session logs to a results table;
* :mod:`~canalsa.study.tables`, :mod:`~canalsa.study.plots`: Markdown/CSV tables and figures;
* :mod:`~canalsa.study.cli`: the ``canalsa study`` commands.

``docs/study.md`` describes the measures, the tests and the file layouts.
"""

from .direction_agreement import AgreementReport, AngleSummary, MappingAgreement, agreement_report, expected_directions
from .logs import LogImport, import_logs
from .questionnaires import TLX_SUBSCALES, USE_ITEMS, USE_SUBSCALES, QuestionnaireScores, score_tlx, score_use
from .results import StudyRow, StudyTable, read_results, write_results
from .statistics import (
    ConditionSummary,
    PairedComparison,
    PairedTest,
    StudyComparison,
    TukeyFences,
    compare_conditions,
    holm_adjust,
    paired_test,
    rank_biserial,
    tukey_fences,
)
from .tables import agreement_markdown, comparison_markdown, write_comparison_csv

__all__ = [
    "AgreementReport",
    "AngleSummary",
    "MappingAgreement",
    "agreement_report",
    "expected_directions",
    "LogImport",
    "import_logs",
    "TLX_SUBSCALES",
    "USE_ITEMS",
    "USE_SUBSCALES",
    "QuestionnaireScores",
    "score_tlx",
    "score_use",
    "StudyRow",
    "StudyTable",
    "read_results",
    "write_results",
    "ConditionSummary",
    "PairedComparison",
    "PairedTest",
    "StudyComparison",
    "TukeyFences",
    "compare_conditions",
    "holm_adjust",
    "paired_test",
    "rank_biserial",
    "tukey_fences",
    "agreement_markdown",
    "comparison_markdown",
    "write_comparison_csv",
]
