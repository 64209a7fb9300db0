"""The shared-autonomy controller: intents in, commands out, one tick at a time.

* :class:`Intent` — what the user asks for on one tick (stick, actions).
* :class:`SharedController` — the state machine, ``tick(dt, intent) -> Command``.
* :class:`Command` — pose, gripper, state and canal coordinates for the robot and the viewer.
* :class:`ControllerConfig` — speeds, corrections, elastic boundary, slow zones, safety limits.
* :class:`SessionLog` — events with controller time, JSON Lines, and the study's measures.
"""

from .command import Command, ControlMode, ControllerState
from .controller_config import ControllerConfig
from .controller import SharedController
from .intent import HELD_ACTIONS, PRESS_ACTIONS, Intent
from .progress import ProgressProfile, zone_factors
from .safety import SafetyCounts
from .session_log import SESSION_LOG_SCHEMA_VERSION, SessionLog

__all__ = [
    "Command",
    "ControlMode",
    "ControllerConfig",
    "ControllerState",
    "HELD_ACTIONS",
    "Intent",
    "PRESS_ACTIONS",
    "ProgressProfile",
    "SESSION_LOG_SCHEMA_VERSION",
    "SafetyCounts",
    "SessionLog",
    "SharedController",
    "zone_factors",
]
