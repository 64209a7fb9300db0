"""canalsa: shared-autonomy control of assistive robot arms with canal surfaces.

The public names below are imported on first use (PEP 562), so ``import canalsa`` itself is
cheap: the ``canalsa`` command installs its SIGINT/SIGTERM handlers before any heavy import
(``canalsa.stop_signals``).
"""

import importlib

__version__ = "0.1.0"

#: The public names of each module.
_MODULES = {
    "build": ("CanalConfig", "build_canal", "canal_from_directrix"),
    "canal": ("Canal", "Disk"),
    "control": (
        "Command",
        "ControllerConfig",
        "ControllerState",
        "Intent",
        "SessionLog",
        "SessionSummary",
        "SharedController",
    ),
    "demos": ("Demonstration", "check_demonstration_set"),
    "errors": (
        "CanalFileError",
        "CanalsaError",
        "ConfigError",
        "DemonstrationError",
        "FormatError",
        "InputError",
        "InputTypeError",
    ),
    "formats": ("FORMATS", "load_demonstrations", "save_demonstration"),
    "mapping": (
        "DynamicMapping",
        "DynamicMappingConfig",
        "FixedAxesMapping",
        "InputMapping",
        "MappedAxes",
        "ViewAlignedMapping",
        "ViewFrame",
        "carry_mapping",
        "mapping_from_name",
    ),
    "ratio": ("carry_point",),
    "robots": ("Robot", "RobotState"),
    "smoothing": ("SmoothingConfig", "SmoothingResult", "disk_intersections", "smooth_canal"),
    "tasks": ("TASKS", "bundled_demonstrations", "generate_demonstrations", "scene"),
}
_EXPORTS = {name: module for module, names in _MODULES.items() for name in names}

__all__ = [
    "FORMATS",
    "TASKS",
    "Command",
    "ControllerConfig",
    "ControllerState",
    "Intent",
    "SessionLog",
    "SessionSummary",
    "SharedController",
    "Robot",
    "RobotState",
    "SmoothingConfig",
    "SmoothingResult",
    "disk_intersections",
    "smooth_canal",
    "DynamicMapping",
    "DynamicMappingConfig",
    "FixedAxesMapping",
    "InputMapping",
    "MappedAxes",
    "ViewAlignedMapping",
    "ViewFrame",
    "bundled_demonstrations",
    "carry_mapping",
    "generate_demonstrations",
    "mapping_from_name",
    "scene",
    "Canal",
    "CanalConfig",
    "CanalFileError",
    "CanalsaError",
    "ConfigError",
    "Demonstration",
    "DemonstrationError",
    "Disk",
    "FormatError",
    "InputError",
    "InputTypeError",
    "__version__",
    "build_canal",
    "canal_from_directrix",
    "carry_point",
    "check_demonstration_set",
    "load_demonstrations",
    "save_demonstration",
]


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'canalsa' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
