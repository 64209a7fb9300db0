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

from .recorder import DemonstrationRecorder, RecorderState
from .rosbridge_feed import RosbridgeFeed
from .session import record_from_rosbridge, record_from_sim
from .teleop import Teleop, TeleopConfig

__all__ = [
    "DemonstrationRecorder",
    "RecorderState",
    "RosbridgeFeed",
    "Teleop",
    "TeleopConfig",
    "record_from_rosbridge",
    "record_from_sim",
]
