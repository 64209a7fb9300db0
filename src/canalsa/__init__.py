"""canalsa: shared-autonomy control of assistive robot arms with canal surfaces.

The names below are the public API. They are loaded on first use (PEP 562), so importing one core
module, e.g. ``import canalsa.core.canal``, does not load the file formats, the tasks or the
robots. See ``docs/architecture.md`` for the layout.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from ._version import __version__

#: Public name -> the module that defines it.
_EXPORTS = {
    "CanalConfig": "canalsa.core.canal_config",
    "build_canal": "canalsa.core.build",
    "canal_from_directrix": "canalsa.core.build",
    "Canal": "canalsa.core.canal",
    "Disk": "canalsa.core.canal",
    "Demonstration": "canalsa.core.demos",
    "check_demonstration_set": "canalsa.core.demos",
    "DynamicMapping": "canalsa.core.mapping",
    "DynamicMappingConfig": "canalsa.core.mapping",
    "FixedAxesMapping": "canalsa.core.mapping",
    "GeoSACSAxesMapping": "canalsa.core.mapping",
    "InputMapping": "canalsa.core.mapping",
    "MappedAxes": "canalsa.core.mapping",
    "ViewAlignedMapping": "canalsa.core.mapping",
    "ViewFrame": "canalsa.core.mapping",
    "carry_mapping": "canalsa.core.mapping",
    "mapping_from_name": "canalsa.core.mapping",
    "carry_point": "canalsa.core.ratio",
    "ExecutedPath": "canalsa.core.refine",
    "refine_canal": "canalsa.core.refine",
    "SmoothingConfig": "canalsa.core.smoothing",
    "SmoothingResult": "canalsa.core.smoothing",
    "disk_intersections": "canalsa.core.smoothing",
    "smooth_canal": "canalsa.core.smoothing",
    "Command": "canalsa.control",
    "ControllerConfig": "canalsa.control",
    "ControllerState": "canalsa.control",
    "ControlMode": "canalsa.control",
    "Intent": "canalsa.control",
    "SessionLog": "canalsa.control",
    "SessionSummary": "canalsa.study.session_measures",
    "SharedController": "canalsa.control",
    "CanalFileError": "canalsa.errors",
    "CanalsaError": "canalsa.errors",
    "ConfigError": "canalsa.errors",
    "DemonstrationError": "canalsa.errors",
    "FormatError": "canalsa.errors",
    "InputError": "canalsa.errors",
    "InputTypeError": "canalsa.errors",
    "OutputError": "canalsa.errors",
    "FORMATS": "canalsa.formats",
    "load_demonstrations": "canalsa.formats",
    "save_demonstration": "canalsa.formats",
    "Robot": "canalsa.robots",
    "RobotState": "canalsa.robots",
    "TASKS": "canalsa.tasks",
    "bundled_demonstrations": "canalsa.tasks",
    "generate_demonstrations": "canalsa.tasks",
    "scene": "canalsa.tasks",
}

__all__ = ["__version__", *sorted(_EXPORTS)]

if TYPE_CHECKING:  # the same names, eagerly, for type checkers and IDEs
    from .control import (
        Command,
        ControlMode,
        ControllerConfig,
        ControllerState,
        Intent,
        SessionLog,
        SharedController,
    )
    from .core.build import build_canal, canal_from_directrix
    from .core.canal import Canal, Disk
    from .core.canal_config import CanalConfig
    from .core.demos import Demonstration, check_demonstration_set
    from .core.refine import ExecutedPath, refine_canal
    from .core.mapping import (
        DynamicMapping,
        DynamicMappingConfig,
        FixedAxesMapping,
        GeoSACSAxesMapping,
        InputMapping,
        MappedAxes,
        ViewAlignedMapping,
        ViewFrame,
        carry_mapping,
        mapping_from_name,
    )
    from .core.ratio import carry_point
    from .core.smoothing import SmoothingConfig, SmoothingResult, disk_intersections, smooth_canal
    from .errors import (
        CanalFileError,
        CanalsaError,
        ConfigError,
        DemonstrationError,
        FormatError,
        InputError,
        InputTypeError,
        OutputError,
    )
    from .formats import FORMATS, load_demonstrations, save_demonstration
    from .robots import Robot, RobotState
    from .study.session_measures import SessionSummary
    from .tasks import TASKS, bundled_demonstrations, generate_demonstrations, scene


def __getattr__(name: str) -> Any:
    """Load a public name from its module on first use and keep it (PEP 562)."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'canalsa' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
