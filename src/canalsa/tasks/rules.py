"""What every simulated study task defines: the :class:`TaskRules` protocol and its registry.

A task's rules say which objects it has (:mod:`canalsa.tasks.movables`), where they start
(seeded), what happens on every control tick (painting paints) and how it is scored. They are
pure numpy: they see object poses, never MuJoCo. :mod:`canalsa.sim_tasks.mujoco_scenes` builds the scene
from them and :class:`canalsa.sim_tasks.episode.TaskEpisode` runs them against the simulation.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from .laundry import LaundryRules
from .movables import Movable
from .painting import PaintingRules
from .relocation import RelocationRules
from .scenes import Scene, check_task
from .score import TaskScore

__all__ = ["TaskRules", "task_rules"]


class TaskRules(Protocol):
    """The rules of one simulated task.

    Attributes
    ----------
    task : str
        One of :data:`canalsa.tasks.TASKS`.
    scene : Scene
        Its fixed geometry.
    movables : tuple of Movable
        The objects the robot carries, in a fixed order (the index used by ``held``).
    observes : bool
        Whether :meth:`observe` does anything (painting paints). The episode reads the objects'
        poses on every tick only for rules that observe them.
    """

    task: str
    scene: Scene
    movables: tuple[Movable, ...]
    observes: bool

    def start_poses(self, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """Random start layout: positions (N, 3), metres, and scalar-last quaternions (N, 4)."""
        ...

    def reset(self) -> None:
        """Forget what the last episode left (the painting)."""
        ...

    def observe(self, positions: np.ndarray, orientations: np.ndarray, held: int | None) -> None:
        """Called on every control tick with the objects' poses and the index of the held one (if ``observes``)."""
        ...

    def score(self, positions: np.ndarray, orientations: np.ndarray, held: int | None) -> TaskScore:
        """The success measure for these poses."""
        ...


_RULES = {"relocation": RelocationRules, "painting": PaintingRules, "laundry": LaundryRules}


def task_rules(task: str) -> TaskRules:
    """Fresh rules of a study task.

    Parameters
    ----------
    task : str
        One of :data:`canalsa.tasks.TASKS`.

    Returns
    -------
    TaskRules

    Raises
    ------
    ConfigError
        If ``task`` is not one of :data:`canalsa.tasks.TASKS`.
    """
    return _RULES[check_task(task)]()
