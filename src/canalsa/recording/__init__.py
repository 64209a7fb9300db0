"""Recording demonstrations: from a real robot's pose topic, or by teleoperating the simulator.

* :mod:`~canalsa.recording.recorder`: :class:`DemonstrationRecorder`, pure: samples in, a
  :class:`~canalsa.core.demos.Demonstration` out, between a start and a stop.
* :mod:`~canalsa.recording.teleop`: :class:`Teleop`, free 3-D stick control of a target pose.
* :mod:`~canalsa.recording.rosbridge_feed`: :class:`RosbridgeFeed`, poses and gripper from
  rosbridge topics into a recorder.
* :mod:`~canalsa.recording.session`: the recording loops for a rosbridge robot and the simulator.
* :mod:`~canalsa.recording.cli`: the ``canalsa record`` command.

See ``docs/ros.md`` ("Recording demonstrations").
"""

from typing import TYPE_CHECKING

from .._lazy import lazy_exports

#: Public name -> the module that defines it (loaded on first use, so ``canalsa --help`` stays fast).
_EXPORTS = {
    "DemonstrationRecorder": ".recorder",
    "RecorderState": ".recorder",
    "RosbridgeFeed": ".rosbridge_feed",
    "Teleop": ".teleop",
    "TeleopConfig": ".teleop",
    "record_from_rosbridge": ".session",
    "record_from_sim": ".session",
}

__all__ = sorted(_EXPORTS)

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

if TYPE_CHECKING:  # the same names, eagerly, for type checkers
    from .recorder import DemonstrationRecorder, RecorderState
    from .rosbridge_feed import RosbridgeFeed
    from .session import record_from_rosbridge, record_from_sim
    from .teleop import Teleop, TeleopConfig
