"""canalsa: shared-autonomy control of assistive robot arms with canal surfaces."""

from .demos import Demonstration, check_demonstration_set
from .errors import CanalFileError, CanalsaError, ConfigError, DemonstrationError, FormatError

__version__ = "0.1.0"

__all__ = [
    "CanalFileError",
    "CanalsaError",
    "ConfigError",
    "Demonstration",
    "DemonstrationError",
    "FormatError",
    "check_demonstration_set",
    "__version__",
]
