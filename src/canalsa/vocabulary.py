"""The names a user types: tasks, seats, mappings, study conditions and user models.

Plain constants, importable without numpy, so that the command line can list them in its options
and ``--help`` without loading the modules that implement them. Those modules re-export their
names from here (``canalsa.tasks.TASKS``, ``canalsa.core.mapping.VIEW_NAMES``, ...), so there is
one list of each. ``docs/cli.md`` lists the options that take them.
"""

from __future__ import annotations

__all__ = [
    "TASKS",
    "VIEW_NAMES",
    "MAPPING_NAMES",
    "CONDITION_NAMES",
    "PAPER_CONDITIONS",
    "MODEL_NAMES",
    "USER_MODELS",
    "PAPER_SEATS",
    "PAPER_TIME_LIMIT",
    "PAPER_POPULATION",
]

#: Names of the bundled study tasks.
TASKS = ("relocation", "painting", "laundry")

#: Where the user sits around the robot (:meth:`canalsa.core.mapping.ViewFrame.from_name`).
VIEW_NAMES = ("front", "left", "right", "rear")

#: Input mappings by name (:func:`canalsa.core.mapping.mapping_from_name`).
MAPPING_NAMES = ("fixed", "geosacs-axes", "dynamic", "view-aligned")

#: Conditions of the simulated study (:data:`canalsa.evaluation.conditions.CONDITIONS`).
CONDITION_NAMES = ("geosacs", "ours", "view-aligned")

#: The paper's two conditions, the default of ``canalsa eval``.
PAPER_CONDITIONS = ("geosacs", "ours")

#: The simulated participants' internal models of the stick (:func:`canalsa.users.make_model`).
MODEL_NAMES = ("expectation", "adaptive")

#: Values of ``canalsa eval --user-model``: one internal model for everyone, or "mixed"
#: (even-numbered participants expect, odd-numbered ones adapt).
USER_MODELS = (*MODEL_NAMES, "mixed")

#: The paper's limit per task, s.
PAPER_TIME_LIMIT = 480.0

#: The simulated participants of ``canalsa eval`` by default: the population calibrated on the
#: paper's GeoSACS column (:data:`canalsa.users.POPULATIONS`; docs/results/calibration.md).
PAPER_POPULATION = "paper-geosacs-fit"

#: Where the paper's participants sat, per task (one of :data:`VIEW_NAMES` each).
PAPER_SEATS: dict[str, str] = {"relocation": "front", "painting": "rear", "laundry": "left"}
