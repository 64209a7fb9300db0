"""canalsa: shared-autonomy control of assistive robot arms with canal surfaces."""

__version__ = "0.1.0"

from .build import CanalConfig, build_canal, canal_from_directrix  # noqa: E402
from .canal import Canal, Disk  # noqa: E402
from .control import (  # noqa: E402
    Command,
    ControllerConfig,
    ControllerState,
    Intent,
    SessionLog,
    SessionSummary,
    SharedController,
)
from .demos import Demonstration, check_demonstration_set  # noqa: E402
from .errors import CanalFileError, CanalsaError, ConfigError, DemonstrationError, FormatError, OutputError  # noqa: E402
from .formats import FORMATS, load_demonstrations, save_demonstration  # noqa: E402
from .mapping import (  # noqa: E402
    DynamicMapping,
    DynamicMappingConfig,
    FixedAxesMapping,
    InputMapping,
    MappedAxes,
    ViewAlignedMapping,
    ViewFrame,
    carry_mapping,
    mapping_from_name,
)
from .ratio import carry_point  # noqa: E402
from .robots import Robot, RobotState  # noqa: E402
from .smoothing import SmoothingConfig, SmoothingResult, disk_intersections, smooth_canal  # noqa: E402
from .tasks import TASKS, bundled_demonstrations, generate_demonstrations, scene  # noqa: E402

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
    "OutputError",
    "__version__",
    "build_canal",
    "canal_from_directrix",
    "carry_point",
    "check_demonstration_set",
    "load_demonstrations",
    "save_demonstration",
]
