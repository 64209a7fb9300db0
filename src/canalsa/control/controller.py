"""The shared-autonomy controller: the robot advances along the canal, the user corrects it.

:class:`SharedController` is a pure state machine: ``tick(dt, intent) -> Command``. It never reads
a clock, sleeps or does I/O; the caller passes the time step ``dt`` (seconds), so every behaviour is
the same at any tick rate. ``docs/controller.md`` draws the states and lists the rules.

The target is kept in canal coordinates ``(s, rho, phi)``. Progress changes ``s`` only, so the ratio
rule (``rho`` and ``phi`` kept on later disks) holds by construction; a correction changes ``rho``
and ``phi`` on the disk at ``s`` only. The commanded position follows the target through the safety
limits of :mod:`canalsa.control.safety`.
"""

from __future__ import annotations

from ..core.canal import Canal
from ..errors import type_error
from ..core.mapping import InputMapping, MappedAxes, ViewFrame
from .canal_progress import CanalProgress
from .command import Command, ControlMode, ControllerState
from .controller_config import ControllerConfig
from .disk_target import DiskTarget
from .intent import Intent
from .progress import ProgressProfile
from .safety import InputGuard, MotionLimiter, SafetyCounts, clamp_to_disk
from .session_log import SessionLog
from .session_metadata import session_metadata, view_record
from .tool_rotation import ToolRotation
from .tool_tilt import ToolTilt

__all__ = ["SharedController"]

IDLE = ControllerState.IDLE
RUNNING = ControllerState.RUNNING
CORRECTING = ControllerState.CORRECTING
ORIENTING = ControllerState.ORIENTING
PAUSED = ControllerState.PAUSED
AT_END = ControllerState.AT_END
STOPPED = ControllerState.STOPPED

#: States in which the robot moves (progress, corrections, tilt, rotation).
_MOVING = (RUNNING, CORRECTING, ORIENTING, AT_END)

#: States of a push of the stick (no progress): a correction or a tilt.
_PUSHING = (CORRECTING, ORIENTING)

_NOTHING = Intent()


class SharedController:
    """Runs a canal in shared autonomy, one tick at a time.

    Parameters
    ----------
    canal : Canal
        The task's canal.
    mapping : InputMapping
        How the stick maps onto each disk (:func:`canalsa.core.mapping.mapping_from_name`). The
        controller owns it from now on (it keeps the mapping's hysteresis state) and resets it.
    view : ViewFrame
        Where the user is; change it later with :meth:`set_view`.
    config : ControllerConfig, optional
        Defaults that work when omitted.
    log : SessionLog, optional
        Where events go; a new one (with the session's metadata) when omitted.

    Raises
    ------
    TypeError
        If an argument has the wrong type.

    Notes
    -----
    A tick does, in this order: check ``dt`` (clamped to ``[0, max_dt]``, controller time
    advances by it); ``stop`` (latches; nothing else happens while stopped); the device
    connection (disconnected: pause, ignore the rest); the actions ``pause_toggle``, ``start``,
    ``reverse``, ``home``, ``speed_up``, ``speed_down``, ``gripper_toggle``, ``mode_toggle``;
    then motion: while the stick is held a correction (position mode) or a tilt (orientation
    mode), else progress; rotation; finally the command through the safety limits.
    """

    def __init__(
        self,
        canal: Canal,
        mapping: InputMapping,
        view: ViewFrame,
        config: ControllerConfig | None = None,
        log: SessionLog | None = None,
    ) -> None:
        where = "SharedController"
        if not isinstance(canal, Canal):
            raise type_error(f"canal is a {type(canal).__name__}", where, "Pass a Canal (Canal.load or build_canal)")
        if not (callable(getattr(mapping, "map", None)) and callable(getattr(mapping, "reset", None))):
            raise type_error(
                f"mapping is a {type(mapping).__name__}, not an input mapping",
                where,
                "Pass e.g. canalsa.core.mapping.mapping_from_name('dynamic')",
            )
        config = ControllerConfig() if config is None else config
        if not isinstance(config, ControllerConfig):
            raise type_error(f"config is a {type(config).__name__}", where, "Pass a ControllerConfig")
        self._check_view(view)
        self._canal = canal
        self._mapping = mapping
        self._view = view
        self._right = tuple(view.right.tolist())
        self._config = config
        self._profile = ProgressProfile(canal, config)
        self._log = SessionLog(session_metadata(canal, mapping, view, config)) if log is None else log
        self._guard = InputGuard(config, self._log)
        self._progress = CanalProgress(canal, self._profile, config)
        self._on_disk = DiskTarget(
            self._log,
            config.correction_speed,
            config.overshoot,
            config.shrink_back_disks * canal.spacing,
            config.reach,
            config.reach_speed_factor,
        )
        self._tool = ToolRotation(self._log, config.rotation_rate)
        self._tilt = ToolTilt(self._log, config.tilt_rate, config.max_tilt)
        self._mode = ControlMode.POSITION
        self._grippers = None if canal.gripper is None else [1.0 if g >= 0.5 else 0.0 for g in canal.gripper.tolist()]

        self._state = IDLE
        self._time = 0.0
        self._homing = False
        self._gripper = self._grippers[0] if self._grippers is not None else 0.0
        self._speed = 0.0
        self._latched: MappedAxes | None = None
        self._distance_clamped = 0

        mapping.reset()
        self._disk = canal.disk_at(0.0)
        self._axes: MappedAxes | None = None
        self._limiter = MotionLimiter(self._on_disk.point(self._disk), config.max_speed, config.max_acceleration)

    # ------------------------------------------------------------------------- properties
    @property
    def canal(self) -> Canal:
        return self._canal

    @property
    def config(self) -> ControllerConfig:
        return self._config

    @property
    def mapping(self) -> InputMapping:
        return self._mapping

    @property
    def view(self) -> ViewFrame:
        """The user's view frame."""
        return self._view

    @property
    def log(self) -> SessionLog:
        """The session log the controller writes to."""
        return self._log

    @property
    def profile(self) -> ProgressProfile:
        """The speed factors along the canal."""
        return self._profile

    @property
    def state(self) -> ControllerState:
        return self._state

    @property
    def mode(self) -> ControlMode:
        """What the stick does: move the robot or tilt the tool (``mode_toggle`` switches)."""
        return self._mode

    @property
    def time(self) -> float:
        """Controller time, s: the sum of the integrated ``dt``."""
        return self._time

    def safety_counts(self) -> SafetyCounts:
        """How often each safety rule acted so far."""
        guard, limiter = self._guard, self._limiter
        return SafetyCounts(
            nonfinite_inputs=guard.nonfinite_inputs,
            nonpositive_dt=guard.nonpositive_dt,
            clamped_dt=guard.clamped_dt,
            stale_stick=guard.stale_stick,
            disconnections=guard.disconnections,
            speed_limited=limiter.speed_limited,
            acceleration_limited=limiter.acceleration_limited,
            distance_clamped=self._distance_clamped,
        )

    # ------------------------------------------------------------------------- public API
    def set_view(self, view: ViewFrame) -> None:
        """The user moved: map the stick for ``view`` from the next tick on.

        With ``latch_mapping`` a correction in progress keeps its mapping until the stick is
        released.
        """
        self._check_view(view)
        self._view = view
        self._right = tuple(view.right.tolist())
        self._axes = None
        self._log.record("view", self._time, **view_record(view))

    def reset(self) -> None:
        """Leave any state (in particular ``stopped``) for ``idle``, where the robot is.

        The target, the rotation and tilt offsets, the control mode, the gripper and the speed
        level are kept and the commanded position starts from where it was held, so nothing
        jumps; ``start`` then runs forward from here and ``home`` drives back to the start.
        """
        self._end_push(self._time)
        self._state = IDLE
        self._progress.direction = 1
        self._homing = False
        self._log.record("reset", self._time, s=self._progress.s)

    def current_command(self) -> Command:
        """The command of the current state, without a tick: no time passes, nothing is counted.

        What the robot is to hold before the first tick (the canal's start, for the approach)
        or after the last.
        """
        return self._command(0.0)

    def pause(self, reason: str) -> None:
        """Pause as the pause action does, for a reason found outside the controller.

        The run loop calls it when the tracking watchdog trips (``reason="tracking_lost"``).
        Only a moving state (running, correcting, at the end) pauses; ``start`` resumes.
        """
        if self._state in _MOVING:
            self._pause(self._time, str(reason))

    def tick(self, dt: float, intent: Intent = _NOTHING) -> Command:
        """Advance the controller by ``dt`` seconds with the user's ``intent``.

        Parameters
        ----------
        dt : float
            Time since the previous tick, s. Non-finite or ``<= 0``: nothing moves (counted);
            above ``max_dt``: clamped (counted).
        intent : Intent
            The user's input on this tick; ``Intent()`` (the default) is nothing pressed.

        Returns
        -------
        Command
            Always finite, within ``radius + overshoot`` of the disk centre at ``s`` (within
            ``radius + reach`` while reaching and until what a reach left behind shrank back).
        """
        guard = self._guard
        dt = guard.check_dt(dt, self._time)
        self._time += dt
        t = self._time
        self._log.end_time = t
        self._speed = 0.0
        if self._state is STOPPED or intent.stop:
            if self._state is not STOPPED:
                self._stop(t)
            return self._command(0.0)
        if guard.check_connected(intent.connected, t):
            jx, jy = guard.check_stick(intent.stick, intent.stick_age, t)
            self._act(intent, t)
            turn = intent.rotate_cw - intent.rotate_ccw
            reach = intent.reach
        else:
            jx = jy = 0.0
            turn = 0
            reach = False
            if self._state in _MOVING:
                self._pause(t, "disconnected")
        state = self._state
        if state in _MOVING:
            if reach or self._on_disk.reaching:
                self._set_reach(reach, t)
            if reach or ((jx != 0.0 or jy != 0.0) and self._mode is ControlMode.POSITION):
                if state is ORIENTING:
                    self._end_push(t)  # reach held in orientation mode: the stick moves the robot
                self._correct(jx, jy, dt, t)
            elif jx != 0.0 or jy != 0.0:
                if state is CORRECTING:
                    self._end_push(t)  # reach let go in orientation mode: the stick tilts again
                self._orient(jx, jy, dt, t)
            else:
                if state in _PUSHING:
                    self._release(t)
                if self._state is RUNNING:
                    self._advance(dt, t)
            self._tool.turn(turn, dt, t)
        else:
            self._tool.turn(0, dt, t)
        return self._command(dt)

    # ------------------------------------------------------------------------ actions
    def _act(self, intent: Intent, t: float) -> None:
        if intent.pause_toggle:
            if self._state in _MOVING:
                self._pause(t, "user")
            elif self._state is PAUSED:
                self._resume(t)
        if intent.start:
            if self._state is IDLE:
                self._start(t)
            elif self._state is PAUSED:
                self._resume(t)
        if intent.reverse and self._state in (RUNNING, CORRECTING, AT_END, PAUSED):
            self._reverse(t)
        if intent.home:
            self._home(t)
        if intent.speed_up or intent.speed_down:
            progress = self._progress
            if progress.change_level(intent.speed_up - intent.speed_down):
                self._log.record("speed", t, level=progress.level, speed=progress.level_speed)
        if intent.gripper_toggle:
            self._gripper = 1.0 - self._gripper
            self._log.record("gripper", t, value=self._gripper, s=self._progress.s)
        if intent.mode_toggle:
            self._toggle_mode(t)

    def _toggle_mode(self, t: float) -> None:
        """Switch what the stick does; a push in progress ends (the next tick starts the other kind)."""
        if self._state in _PUSHING:
            self._release(t)
        position = self._mode is ControlMode.POSITION
        self._mode = ControlMode.ORIENTATION if position else ControlMode.POSITION
        self._log.record("mode", t, mode=str(self._mode), s=self._progress.s)

    def _start(self, t: float) -> None:
        self._progress.direction = 1
        self._homing = False
        self._log.record("start", t, s=self._progress.s)
        self._state = RUNNING
        if self._progress.at_end():
            self._arrive(t)

    def _resume(self, t: float) -> None:
        self._state = AT_END if self._progress.at_end() else RUNNING
        self._log.record("resume", t, s=self._progress.s)

    def _pause(self, t: float, reason: str) -> None:
        self._end_push(t)
        self._state = PAUSED
        self._log.record("pause", t, reason=reason, s=self._progress.s)

    def _stop(self, t: float) -> None:
        self._end_push(t)
        self._tool.turn(0, 0.0, t)
        self._state = STOPPED
        self._limiter.hold(self._limiter.position)
        self._log.record("stop", t, s=self._progress.s)

    def _reverse(self, t: float) -> None:
        progress = self._progress
        progress.direction = -progress.direction
        self._homing = False
        self._log.record("reverse", t, direction=progress.direction, s=progress.s)
        if self._state is RUNNING and self._progress.at_end():
            self._arrive(t)
        elif self._state is AT_END and not self._progress.at_end():
            self._state = RUNNING

    def _home(self, t: float) -> None:
        if self._state is IDLE and self._progress.s <= 0.0:
            return
        self._homing = True
        self._progress.direction = -1
        self._log.record("home", t, s=self._progress.s)
        if self._state in (IDLE, PAUSED, AT_END, RUNNING):
            self._state = RUNNING
            if self._progress.s <= 0.0:
                self._arrive(t)

    def _arrive(self, t: float) -> None:
        """The running target reached the end it was heading to."""
        if self._homing:
            self._homing = False
            self._progress.direction = 1
            self._state = IDLE
            self._log.record("homed", t, s=self._progress.s)
        else:
            self._state = AT_END
            self._log.record("at_end", t, end=self._progress.end_name(), s=self._progress.s)

    # ------------------------------------------------------------------------- motion
    def _advance(self, dt: float, t: float) -> None:
        """Progress along the canal for ``dt`` seconds at the level speed and the zone factor."""
        progress = self._progress
        travelled = progress.advance(dt)
        self._speed = progress.speed()
        if travelled:
            s = progress.s
            self._disk = self._canal.disk_at(s)
            self._axes = None
            self._on_disk.progressed(travelled, self._disk, t, s)
        if progress.at_end():
            self._arrive(t)

    def _current_axes(self) -> MappedAxes:
        """The mapping on the disk at ``s`` for the current view (evaluated once per disk)."""
        if self._axes is None:
            disk = self._disk
            self._axes = self._mapping.map(disk.center, disk.tangent, disk.x_axis, disk.y_axis, self._view)
        return self._axes

    def _correct(self, jx: float, jy: float, dt: float, t: float) -> None:
        """Move the target on the current disk with the stick (no progress)."""
        if self._state is not CORRECTING:
            self._begin_correction(t)
        axes = self._latched if self._latched is not None else self._current_axes()
        self._on_disk.push(jx, jy, dt, t, axes, self._disk, self._progress.s)

    def _set_reach(self, held: bool, t: float) -> None:
        """Reach pressed or let go (in a moving state); holding it keeps a correction going."""
        on_disk = self._on_disk
        if held:
            on_disk.start_reach(t, self._progress.s)
        elif on_disk.reaching:
            on_disk.end_reach(t, self._disk, self._progress.s)

    def _begin_correction(self, t: float) -> None:
        axes = self._current_axes()
        self._latched = axes if self._config.latch_mapping else None
        self._on_disk.begin(t, self._progress.s, axes.case)
        self._state = CORRECTING

    def _orient(self, jx: float, jy: float, dt: float, t: float) -> None:
        """Tilt the tool with the stick (orientation mode: no progress, the target stays)."""
        self._state = ORIENTING
        orientation = self._tilt.orientation(self._tool.orientation(self._disk.orientation))
        self._tilt.push(jx, jy, dt, t, orientation, self._right)

    def _release(self, t: float) -> None:
        """The stick was let go: log the push and go back to progress (or the end)."""
        self._end_push(t)
        self._state = RUNNING
        if self._progress.at_end():
            if self._homing:
                self._arrive(t)
            else:
                self._state = AT_END

    def _finish_correction(self, t: float) -> None:
        self._on_disk.end_reach(t, self._disk, self._progress.s)
        self._on_disk.finish(t, self._disk)
        self._latched = None

    def _end_push(self, t: float) -> None:
        """Log and end a correction or a tilt in progress (the state is the caller's business)."""
        if self._on_disk.correcting:
            self._finish_correction(t)
        self._tilt.finish(t)

    # ------------------------------------------------------------------------ command
    def _command(self, dt: float) -> Command:
        disk, on_disk, progress, tilt = self._disk, self._on_disk, self._progress, self._tilt
        target = on_disk.point(disk)
        limiter = self._limiter
        previous = limiter.position
        position, clamped = clamp_to_disk(
            limiter.step(target, dt), disk.center, disk.tangent, disk.radius + on_disk.excess_limit
        )
        if clamped:
            self._distance_clamped += 1
            limiter.correct(position, dt, previous)
        axes = self._latched if self._latched is not None else self._current_axes()
        rho = on_disk.rho
        return Command(
            position=position,
            orientation=tilt.orientation(self._tool.orientation(disk.orientation)),
            gripper=self._gripper,
            state=self._state,
            s=progress.s,
            disk_index=disk.index,
            rho=rho,
            phi=on_disk.phi,
            out_of_canal=rho > 1.0,
            mapping_case=axes.case,
            mapped_axes=axes,
            speed_level=progress.level,
            speed=self._speed,
            direction=progress.direction,
            target=target,
            rotation_offset=self._tool.angle,
            demonstrated_gripper=None if self._grippers is None else self._grippers[disk.index],
            time=self._time,
            reaching=on_disk.reaching,
            mode=self._mode,
            tilt_offset=tilt.offset,
            tilt=tilt.angle,
        )

    # ------------------------------------------------------------------------ helpers
    @staticmethod
    def _check_view(view: object) -> None:
        if not isinstance(view, ViewFrame):
            raise type_error(
                f"view is a {type(view).__name__}", "SharedController", "Pass a ViewFrame, e.g. ViewFrame.front()"
            )
