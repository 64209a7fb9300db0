"""The inputs of a run: the :class:`InputSource` protocol, the :class:`AutoPilot` that plays a
user, :class:`MergedInput` of several sources and the viewer's on-screen controls
(:class:`ViewerInput`). :class:`canalsa.runner.Runner` polls one of them every tick.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Protocol, Sequence

from .control import HELD_ACTIONS, PRESS_ACTIONS, Command, ControllerState, Intent
from .errors import ConfigError

__all__ = ["InputSource", "AutoPilot", "MergedInput", "ViewerInput"]


class InputSource(Protocol):
    """Anything that turns a user (or a script) into intents: gamepads, keyboards, the viewer."""

    def poll(self, now: float) -> Intent:
        """The intent at time ``now`` (seconds on the run loop's clock)."""


class AutoPilot:
    """Runs the canal without a user: grasp, to the far end, release, back to the start, done.

    Used by ``canalsa demo --headless`` when no input device is given, so the whole loop runs.
    Where the demonstrations carried something (the canal's gripper is closed mid-way), it
    closes the gripper before starting and opens it at the far end, waiting ``gripper_wait``
    seconds each time for the fingers.

    Parameters
    ----------
    carries : bool
        Whether to close the gripper for the way out and open it at the far end.
    gripper_wait : float
        Seconds to wait after a gripper toggle, s.
    end_stroke : float
        Seconds spent at the far end tracing a circle with the stick before releasing, as a user
        painting on the board would; 0 for none.
    """

    #: Stick deflection while tracing the end stroke.
    STROKE_DEFLECTION = 0.8

    def __init__(self, carries: bool = False, gripper_wait: float = 1.0, end_stroke: float = 0.0) -> None:
        self.carries = carries
        self.gripper_wait = gripper_wait
        self.end_stroke = end_stroke
        self._phase = "grasp" if carries else "start"
        self._since = 0.0
        self._command: Command | None = None

    @classmethod
    def for_canal(cls, canal, task: str | None = None) -> "AutoPilot":
        """An autopilot that carries where the canal's demonstrations held the gripper closed.

        For the painting task it also paints: a circle traced with the stick on the board.
        """
        carries = canal.gripper is not None and bool(canal.gripper[canal.n_disks // 2] > 0.5)
        return cls(carries=carries, end_stroke=6.0 if task == "painting" else 0.0)

    @property
    def phase(self) -> str:
        """What it is doing: grasp(ing), start, forward, stroke/stroking, release/releasing,
        reverse, backward or done."""
        return self._phase

    @property
    def finished(self) -> bool:
        """True once the robot is back at the start."""
        return self._phase == "done"

    def observe(self, command: Command) -> None:
        """Watch the controller's last command to decide the next press."""
        self._command = command
        if command.state != ControllerState.AT_END:
            return
        if self._phase == "forward" and command.direction > 0:
            self._phase = "stroke" if self.end_stroke > 0 else self._after_far_end()
        elif self._phase == "backward" and command.direction < 0:
            self._phase = "done"

    def _after_far_end(self) -> str:
        return "release" if self.carries else "reverse"

    def _stroke(self, now: float) -> Intent:
        """The stick turning once around the circle over ``end_stroke`` seconds, then released."""
        if self._phase == "stroke":
            self._phase, self._since = "stroking", now
        elapsed = now - self._since
        if elapsed >= self.end_stroke:
            self._phase = self._after_far_end()
            return Intent()
        angle = 2.0 * math.pi * elapsed / self.end_stroke
        deflection = self.STROKE_DEFLECTION
        return Intent(stick=(deflection * math.cos(angle), deflection * math.sin(angle)))

    def poll(self, now: float) -> Intent:
        if self._phase in ("stroke", "stroking"):
            return self._stroke(now)
        phase, command = self._phase, self._command
        if phase == "grasp" and command is not None:
            self._phase, self._since = "grasping", now
            return Intent(gripper_toggle=command.gripper < 0.5)
        if phase == "release":
            self._phase, self._since = "releasing", now
            return Intent(gripper_toggle=command is not None and command.gripper >= 0.5)
        waited = now - self._since >= self.gripper_wait
        if phase == "start" or (phase == "grasping" and waited):
            self._phase = "forward"
            return Intent(start=True)
        if phase == "reverse" or (phase == "releasing" and waited):
            self._phase = "backward"
            return Intent(reverse=True)
        return Intent()


class MergedInput:
    """Several input sources as one: sticks by priority, actions from any, disconnect from any.

    Parameters
    ----------
    sources : sequence of InputSource
        In priority order: the first source with its stick pushed wins.
    """

    def __init__(self, sources: Sequence[InputSource]):
        if not sources:
            raise ConfigError("no input source given", "MergedInput", "Give at least one input source")
        self.sources = list(sources)

    def poll(self, now: float) -> Intent:
        intents = [source.poll(now) for source in self.sources]
        pushed = next((i for i in intents if i.stick != (0.0, 0.0)), intents[0])
        flags = {name: any(getattr(i, name) for i in intents) for name in PRESS_ACTIONS + HELD_ACTIONS}
        connected = all(i.connected for i in intents)
        return Intent(stick=pushed.stick, stick_age=pushed.stick_age, connected=connected, **flags)

    def observe(self, command: Command) -> None:
        for source in self.sources:
            observe = getattr(source, "observe", None)
            if observe is not None:
                observe(command)


class ViewerInput:
    """The viewer's on-screen controls; a closed page pauses only when it is the sole input."""

    def __init__(self, viewer: Any, pauses_when_closed: bool):
        self.viewer = viewer
        self.pauses_when_closed = pauses_when_closed

    def poll(self, now: float) -> Intent:
        intent = self.viewer.web_intent()
        if intent.connected or self.pauses_when_closed:
            return intent
        return dataclasses.replace(intent, connected=True)
