"""What is worth telling the user: state changes of a run, found in the stream of commands.

:class:`FeedbackEvents` watches the controller's commands (and whether the input device is
connected, and whether the tracking watchdog tripped) and reports each change once, as one of
:data:`EVENTS`. It is pure: no clock, no I/O; the speaker and the viewer turn the events into
speech and sounds.
"""

from __future__ import annotations

from ..control.command import Command, ControlMode, ControllerState

__all__ = ["EVENTS", "DEFAULT_PHRASES", "FeedbackEvents"]

#: Events, in the order of :data:`DEFAULT_PHRASES`.
EVENTS = (
    "started",
    "paused",
    "correcting",
    "outside",
    "inside",
    "at_end",
    "stopped",
    "tracking_lost",
    "pad_disconnected",
    "pad_connected",
    "reach_on",
    "reach_off",
    "orientation_mode",
    "position_mode",
)

#: What is said for each event (short: a sentence the user hears while the robot moves).
DEFAULT_PHRASES = {
    "started": "Moving along the task.",
    "paused": "Paused.",
    "correcting": "Correcting.",
    "outside": "Outside the canal.",
    "inside": "Back inside the canal.",
    "at_end": "At the end.",
    "stopped": "Stopped.",
    "tracking_lost": "The arm is not following. Paused.",
    "pad_disconnected": "Controller disconnected. Paused.",
    "pad_connected": "Controller connected. Press start to go on.",
    "reach_on": "Reaching past the edge.",
    "reach_off": "Reach off.",
    "orientation_mode": "Orientation mode: the stick tilts the tool.",
    "position_mode": "Position mode: the stick moves the robot.",
}

_STATE_EVENTS = {
    ControllerState.RUNNING: "started",
    ControllerState.PAUSED: "paused",
    ControllerState.CORRECTING: "correcting",
    ControllerState.AT_END: "at_end",
    ControllerState.STOPPED: "stopped",
}


class FeedbackEvents:
    """Turns a run's commands into events, each change reported once.

    Correcting after running (and running after correcting) happen many times a minute; they
    are reported only when the state held for ``settle`` seconds of controller time, so a
    user nudging the stick is not talked over.

    Parameters
    ----------
    settle : float
        Seconds a running/correcting state must last before it is reported.
    """

    def __init__(self, settle: float = 0.5):
        self.settle = settle
        self._state: ControllerState | None = None
        self._reported: ControllerState | None = None
        self._since = 0.0
        self._outside = False
        self._connected = True
        self._tracking_lost = False
        self._reaching = False
        self._mode = ControlMode.POSITION

    def observe(self, command: Command, connected: bool = True, tracking_lost: bool = False) -> list[str]:
        """The events of this tick (usually none).

        Parameters
        ----------
        command : Command
            The controller's command of this tick.
        connected : bool
            Whether the user's input device is connected.
        tracking_lost : bool
            Whether the tracking watchdog holds the run.
        """
        events: list[str] = []
        if connected != self._connected:
            events.append("pad_connected" if connected else "pad_disconnected")
            self._connected = connected
        if tracking_lost and not self._tracking_lost:
            events.append("tracking_lost")
        self._tracking_lost = tracking_lost
        events.extend(self._state_events(command, quiet=bool(events)))
        if command.mode != self._mode:
            self._mode = command.mode
            events.append("orientation_mode" if self._mode == ControlMode.ORIENTATION else "position_mode")
        if command.reaching != self._reaching:
            self._reaching = command.reaching
            events.append("reach_on" if self._reaching else "reach_off")
        if command.out_of_canal != self._outside:
            self._outside = command.out_of_canal
            events.append("outside" if self._outside else "inside")
        return events

    def _state_events(self, command: Command, quiet: bool) -> list[str]:
        state = command.state
        if state != self._state:
            self._state, self._since = state, command.time
        if state == self._reported or state not in _STATE_EVENTS:
            return []
        brief = state in (ControllerState.RUNNING, ControllerState.CORRECTING)
        if brief and command.time - self._since < self.settle:
            return []
        self._reported = state
        if quiet and state == ControllerState.PAUSED:
            return []  # the disconnection or the watchdog already said why it paused
        return [_STATE_EVENTS[state]]
