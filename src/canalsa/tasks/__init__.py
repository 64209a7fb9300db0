"""The bundled study tasks: relocation, painting and laundry.

Each task has a scene of fixed geometry (:func:`scene`, see :mod:`canalsa.tasks.scenes`) and two
shipped demonstrations (:func:`bundled_demonstrations`), generated once by
``tools/make_task_demos.py`` with :func:`generate_demonstrations` and seed :data:`BUNDLED_SEED`.
See ``docs/tasks.md``.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from ..core.demos import Demonstration
from ..errors import FormatError
from .scenes import TASKS, Box, Opening, Rectangle, Scene, Target, check_task, scene
from .synthetic_demos import generate_demonstrations

__all__ = [
    "TASKS",
    "BUNDLED_SEED",
    "BUNDLED_FILE_NAMES",
    "Box",
    "Opening",
    "Rectangle",
    "Scene",
    "Target",
    "scene",
    "generate_demonstrations",
    "bundled_demonstration_paths",
    "bundled_demonstrations",
]

#: Seed the shipped demonstrations were generated with.
BUNDLED_SEED = 0

#: File names of a task's shipped demonstrations, in ``canalsa/data/demos/<task>/``.
BUNDLED_FILE_NAMES = ("demo1.csv", "demo2.csv")


def bundled_demonstration_paths(task: str) -> list[Path]:
    """Paths of a task's shipped demonstration files (canalsa CSV).

    Parameters
    ----------
    task : str
        One of :data:`TASKS`.

    Returns
    -------
    list of Path
        ``demo1.csv`` and ``demo2.csv`` in the installed package's ``data/demos/<task>/``.

    Raises
    ------
    ConfigError
        If ``task`` is not one of :data:`TASKS`.
    FormatError
        If a file is missing from the installation.
    """
    folder = resources.files("canalsa").joinpath("data", "demos", check_task(task))
    paths = [Path(str(folder.joinpath(name))) for name in BUNDLED_FILE_NAMES]
    for path in paths:
        if not path.is_file():
            raise FormatError(
                "bundled demonstration file is missing",
                str(path),
                "Reinstall canalsa, or regenerate the files with `python tools/make_task_demos.py`",
            )
    return paths


def bundled_demonstrations(task: str) -> list[Demonstration]:
    """Load a task's two shipped demonstrations.

    Parameters
    ----------
    task : str
        One of :data:`TASKS`.

    Returns
    -------
    list of Demonstration
        Two demonstrations with positions, scalar-last orientations, gripper and times;
        ``source`` is the file path.

    Raises
    ------
    ConfigError
        If ``task`` is not one of :data:`TASKS`.
    """
    from ..formats import load_demonstrations  # on use: the file formats load scipy.io and friends

    return load_demonstrations(bundled_demonstration_paths(task), format="csv")
