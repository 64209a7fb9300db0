"""The simulated comparative study of input mappings (``canalsa eval``).

* :mod:`~canalsa.evaluation.simulated_study` -- design (within subjects, Williams-counterbalanced mapping
  order), episodes on the simulated robot, parallel processes;
* :mod:`~canalsa.evaluation.measures` -- completion time, correction time and share, success,
  wrong-direction time, excursions;
* :mod:`~canalsa.evaluation.report` -- results.csv, a Table-I-style report.md, box plots;
* :mod:`~canalsa.evaluation.cli` -- the ``canalsa eval`` command function.

``docs/evaluation.md`` explains the design and how to read the report.
"""

from .measures import MEASURES, RECORDED, EpisodeMeasures, WrongDirectionMeter, dice_similarity, episode_measures
from .simulated_study import (
    PAPER_TIME_LIMIT,
    USER_MODELS,
    EpisodeResult,
    EpisodeSpec,
    StudyConfig,
    condition_orders,
    run_episode,
    run_study,
    study_design,
    task_canal,
)

__all__ = [
    "MEASURES",
    "PAPER_TIME_LIMIT",
    "RECORDED",
    "USER_MODELS",
    "EpisodeMeasures",
    "EpisodeResult",
    "EpisodeSpec",
    "StudyConfig",
    "WrongDirectionMeter",
    "condition_orders",
    "dice_similarity",
    "episode_measures",
    "run_episode",
    "run_study",
    "study_design",
    "task_canal",
]
