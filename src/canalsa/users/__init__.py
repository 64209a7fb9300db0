"""Simulated users: participants with human limits who drive the controller like a gamepad.

* :class:`Participant`, :func:`sample_participants` -- sampled limits and habits, per seed.
* :class:`Perception` -- what a participant sees: the tool, late, in their own view frame.
* :mod:`~canalsa.users.goals` -- where they want the tool or the object, and task plans.
* :class:`ExpectationModel` -- believes right is right and forward is away (or up), and tries
  other stick directions when the robot goes the wrong way.
* :class:`AdaptiveModel` -- starts from that belief and learns the stick's effect online with
  recursive least squares.
* :class:`SimulatedUser` -- the input source: ``poll(now) -> Intent`` and ``observe(command)``.

``docs/evaluation.md`` describes the model and its parameters.
"""

from .adaptive import AdaptiveModel, RecursiveLeastSquares
from .expectation import STICK_HYPOTHESES, ExpectationModel, belief_axes
from .goals import Goal, Grasp, Press, Reach, Release, Stroke, TaskPlan, Travel, Wait, reach_plan, task_plan
from .models import MODEL_NAMES, make_model
from .motor import Hand
from .participant import (
    KNOB_NAMES,
    PARAMETER_RANGES,
    POPULATIONS,
    Participant,
    Population,
    sample_participant,
    sample_participants,
)
from .perception import Percept, Perception, SceneView, disk_context
from .simulated_user import SimulatedUser, StickModel

__all__ = [
    "AdaptiveModel",
    "ExpectationModel",
    "Goal",
    "Grasp",
    "Hand",
    "KNOB_NAMES",
    "MODEL_NAMES",
    "PARAMETER_RANGES",
    "Participant",
    "Percept",
    "Perception",
    "Press",
    "Reach",
    "RecursiveLeastSquares",
    "Release",
    "STICK_HYPOTHESES",
    "SceneView",
    "SimulatedUser",
    "StickModel",
    "Stroke",
    "TaskPlan",
    "Travel",
    "Wait",
    "belief_axes",
    "disk_context",
    "make_model",
    "reach_plan",
    "POPULATIONS",
    "Population",
    "sample_participant",
    "sample_participants",
    "task_plan",
]
