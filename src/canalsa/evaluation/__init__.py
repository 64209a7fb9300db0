"""The simulated comparative study of input mappings (``canalsa eval``).

* :mod:`~canalsa.evaluation.conditions` -- the conditions as data (``geosacs``, ``ours``, ...);
* :mod:`~canalsa.evaluation.paper` -- the paper's Table I, held against the simulation;
* :mod:`~canalsa.evaluation.calibration` -- fit the participants on the paper's GeoSACS column;
* :mod:`~canalsa.evaluation.cluster` -- the episodes as Ray tasks;
* :mod:`~canalsa.evaluation.simulated_study` -- design (within subjects, Williams-counterbalanced condition
  order), episodes on the simulated robot, parallel processes;
* :mod:`~canalsa.evaluation.measures` -- completion time, correction time and share, success,
  wrong-direction time, excursions;
* :mod:`~canalsa.evaluation.report` -- results.csv, a Table-I-style report.md, box plots;
* :mod:`~canalsa.evaluation.cli` -- the ``canalsa eval`` command function.

``docs/evaluation.md`` explains the design and how to read the report.
"""

from typing import TYPE_CHECKING

from .._lazy import lazy_exports

#: Public name -> the module that defines it (loaded on first use).
_EXPORTS = {
    "CONDITIONS": ".conditions",
    "CONDITION_NAMES": ".conditions",
    "EpisodeMeasures": ".measures",
    "EpisodeResult": ".simulated_study",
    "EpisodeSpec": ".simulated_study",
    "MEASURES": ".measures",
    "PAPER_CONDITIONS": ".conditions",
    "PAPER_SEATS": ".simulated_study",
    "PAPER_TIME_LIMIT": ".simulated_study",
    "RECORDED": ".measures",
    "StudyCondition": ".conditions",
    "StudyConfig": ".simulated_study",
    "USER_MODELS": ".simulated_study",
    "WrongDirectionMeter": ".measures",
    "condition_named": ".conditions",
    "condition_orders": ".simulated_study",
    "dice_similarity": ".measures",
    "episode_measures": ".measures",
    "run_episode": ".simulated_study",
    "run_study": ".simulated_study",
    "study_design": ".simulated_study",
    "task_canal": ".simulated_study",
}

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

if TYPE_CHECKING:  # the same names, eagerly, for type checkers
    from .conditions import CONDITION_NAMES, CONDITIONS, PAPER_CONDITIONS, StudyCondition, condition_named
    from .measures import MEASURES, RECORDED, EpisodeMeasures, WrongDirectionMeter, dice_similarity, episode_measures
    from .simulated_study import (
        PAPER_SEATS,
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
    "CONDITIONS",
    "CONDITION_NAMES",
    "PAPER_CONDITIONS",
    "PAPER_SEATS",
    "StudyCondition",
    "condition_named",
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
