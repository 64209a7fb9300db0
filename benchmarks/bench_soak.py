"""Soak: a simulated hour of the shared controller with a random user and a flaky device.

A :class:`RandomUser` pushes the stick in random directions (sometimes far beyond full
deflection), presses every action (start, stop, pause, reverse, home, gripper, speeds, the mode
button) and holds the rotate and reach buttons, at tick rates that change every few seconds between 10 Hz and 1 kHz; its
device now and then sends NaN or infinite sticks, stale sticks, and unplugs; the loop now and
then passes a broken ``dt`` (0, negative, NaN, 5 s). Every tick is checked:

* ``nan_commands``: commands with a non-finite number (must be 0);
* ``max_excess_m``: largest distance of the command (and of the target) from the disk centre at
  ``s``, measured in the disk plane, beyond ``radius + overshoot`` (``radius + reach`` while
  reaching and until what a reach left behind is back within the overshoot; must be <= 0 up to
  the documented relative slack of 1e-9);
* ``max_drift_m``: largest distance between the target and the canal point of the reported
  canal coordinates ``(s, rho, phi)`` (the target is a function of the canal coordinates, nothing
  accumulates in Cartesian space);
* at the end, the canal is traversed to the far end, back and forth again without touching the
  stick: the ratio rule keeps ``(rho, phi)`` exactly, and the command at each end is the same
  position, bit for bit, as at the first visit (``end_repeat_error_m``);
* memory: the resident memory of the process from the start to the end (``tracemalloc`` would
  slow the ticks five-fold), and how much the session log holds (it keeps every event in
  memory, by design).

Then, for ``robot_minutes``, the same random user drives the simulated Panda through the run loop
at 100 Hz: tracking error, rejected commands and real-time factor.

Run ``python benchmarks/bench_soak.py [HOURS]``; prints one JSON object.
"""

from __future__ import annotations

import dataclasses
import gc
import json
import math
import os
import random
import sys
import time
from collections import Counter

from canalsa.core.build import build_canal
from canalsa.core.canal import Canal
from canalsa.control import ControllerState, Intent, SharedController
from canalsa.core.mapping import ViewFrame, mapping_from_name
from canalsa.tasks import bundled_demonstrations

#: Tick rates of the soak, Hz (log-uniform).
RATES = (10.0, 1000.0)

#: Relative slack of the distance clamp (``canalsa.control.safety``), rounding not motion.
DISTANCE_SLACK = 1e-9

# Expected number of times per second the random user presses each action.
_PRESS_RATES = {
    "start": 0.05,
    "pause_toggle": 0.03,
    "reverse": 0.05,
    "gripper_toggle": 0.05,
    "speed_up": 0.03,
    "speed_down": 0.03,
    "home": 0.005,
    "stop": 0.002,
    "mode_toggle": 0.02,
}
_STICK_RATE, _ROTATE_RATE, _REACH_RATE = 0.4, 0.1, 0.05  # pushes, rotations and reaches per second
_NAN_RATE, _STALE_RATE, _UNPLUG_RATE = 0.01, 0.01, 0.005  # device faults per second
_BAD_DT_RATE = 0.002  # broken time steps per second
_BAD_DTS = (0.0, -0.01, 5.0, math.nan, math.inf)


class RandomUser:
    """A random user with a flaky device, as an input source (``poll(now)``, ``observe``).

    The user resumes when the robot is idle, paused or at an end (as a person would), so the
    robot keeps moving; the device's faults come as episodes of random length.

    Parameters
    ----------
    seed : int
    stop_rate : float
        Presses of ``stop`` per second (0 where nobody calls ``reset()`` afterwards).
    """

    def __init__(self, seed: int = 0, stop_rate: float = _PRESS_RATES["stop"]):
        self.rng = random.Random(seed)
        self.rates = dict(_PRESS_RATES, stop=stop_rate)
        self.counts: Counter[str] = Counter()
        self._last = None
        self._state = ControllerState.IDLE
        self._stick = (0.0, 0.0)
        self._stick_until = self._nan_until = self._stale_until = self._unplugged_until = -1.0
        self._held: tuple[str, ...] = ()
        self._held_until = self._reach_until = -1.0
        self._stale_age = 0.0

    def observe(self, command) -> None:
        """See the controller's state, to resume as a person would."""
        self._state = command.state

    def _episode(self, rate: float, dt: float) -> bool:
        return self.rng.random() < rate * dt

    def poll(self, now: float) -> Intent:
        dt = 0.0 if self._last is None else max(now - self._last, 0.0)
        self._last = now
        rng = self.rng
        if now >= self._unplugged_until and self._episode(_UNPLUG_RATE, dt):
            self._unplugged_until = now + rng.uniform(0.5, 5.0)
            self.counts["unplug"] += 1
        if now < self._unplugged_until:
            return Intent(connected=False)
        if now >= self._stick_until:
            self._stick = (0.0, 0.0)
            if self._episode(_STICK_RATE, dt):
                angle, size = rng.uniform(-math.pi, math.pi), rng.choice((rng.uniform(0.1, 1.0), 1.0, 1e6))
                self._stick = (size * math.cos(angle), size * math.sin(angle))
                self._stick_until = now + rng.uniform(0.05, 3.0)
                self.counts["push"] += 1
        if now >= self._held_until:
            self._held = ()
            if self._episode(_ROTATE_RATE, dt):
                self._held = rng.choice((("rotate_cw",), ("rotate_ccw",), ("rotate_cw", "rotate_ccw")))
                self._held_until = now + rng.uniform(0.1, 2.0)
        if now >= self._reach_until and self._episode(_REACH_RATE, dt):
            self._reach_until = now + rng.uniform(0.2, 4.0)
            self.counts["reach"] += 1
        if now >= self._nan_until and self._episode(_NAN_RATE, dt):
            self._nan_until = now + rng.uniform(0.05, 0.5)
            self.counts["nan"] += 1
        if now >= self._stale_until and self._episode(_STALE_RATE, dt):
            self._stale_until, self._stale_age = now + rng.uniform(0.1, 2.0), rng.uniform(0.3, 5.0)
            self.counts["stale"] += 1
        stick, age = self._stick, 0.0
        if now < self._nan_until:
            stick = rng.choice(((math.nan, 0.5), (math.inf, 0.0), (0.2, -math.inf), (math.nan, math.nan)))
        elif now < self._stale_until:
            age = self._stale_age
        pressed = tuple(name for name, rate in self.rates.items() if self._episode(rate, dt))
        if self._state in (ControllerState.IDLE, ControllerState.PAUSED) and self._episode(0.5, dt):
            pressed += ("start",)
        if self._state is ControllerState.AT_END and self._episode(0.5, dt):
            pressed += ("reverse",)
        self.counts.update(pressed)
        held = self._held + ("reach",) if now < self._reach_until else self._held
        intent = Intent.from_actions((0.0, 0.0), frozenset(pressed), held)
        # A broken device behind the Intent's own checks (which refuse these values): the
        # controller's checks must still hold.
        object.__setattr__(intent, "stick", stick)
        object.__setattr__(intent, "stick_age", age)
        return intent


class TickChecker:
    """Per-tick checks of the commands against the canal's own geometry."""

    def __init__(self, canal: Canal, overshoot: float, reach: float):
        self.canal = canal
        self.overshoot = overshoot
        self.reach = reach
        self._reach_left = False  # a reach's excess beyond the overshoot not yet shrunk back
        self.ticks = 0
        self.nan_commands = 0
        self.max_excess = -math.inf
        self.max_drift = 0.0

    def check(self, command) -> None:
        self.ticks += 1
        numbers = (*command.position, *command.orientation, *command.target, command.s, command.rho, command.phi)
        if not all(math.isfinite(v) for v in numbers):
            self.nan_commands += 1
            return
        disk = self.canal.disk_at(command.s)
        beyond = max(_in_plane_distance(point, disk) for point in (command.position, command.target)) - disk.radius
        self._reach_left = command.reaching or (self._reach_left and beyond > self.overshoot)
        limit = disk.radius + (self.reach if self._reach_left else self.overshoot)
        self.max_excess = max(self.max_excess, disk.radius + beyond - limit * (1.0 + DISTANCE_SLACK))
        expected = _canal_point(disk, command.rho, command.phi)
        self.max_drift = max(self.max_drift, math.dist(expected, command.target))


def _in_plane_distance(p, disk) -> float:
    d = [p[i] - disk.center[i] for i in range(3)]
    along = sum(d[i] * disk.tangent[i] for i in range(3))
    return math.sqrt(max(sum(v * v for v in d) - along * along, 0.0))


def _canal_point(disk, rho: float, phi: float) -> tuple[float, float, float]:
    a, b = rho * disk.radius * math.cos(phi), rho * disk.radius * math.sin(phi)
    return tuple(disk.center[i] + a * disk.x_axis[i] + b * disk.y_axis[i] for i in range(3))


def _soak_controller(controller: SharedController, seconds: float, seed: int, checker: TickChecker) -> RandomUser:
    """Tick ``controller`` for ``seconds`` of controller time at random rates with a random user.

    ``now`` is the user's clock: it runs on through broken and clamped time steps, which the
    controller does not integrate, so the loop ends on the controller's own time.
    """
    rng = random.Random(seed + 1)
    user = RandomUser(seed)
    now, stopped_since, end = 0.0, None, controller.time + seconds
    log_rate, high = math.log(RATES[0]), math.log(RATES[1])
    while controller.time < end:
        period = 1.0 / math.exp(rng.uniform(log_rate, high))
        segment_end = now + rng.uniform(5.0, 60.0)
        while now < segment_end and controller.time < end:
            dt = period * rng.uniform(0.9, 1.1)
            now += dt
            if rng.random() < _BAD_DT_RATE * dt:
                dt = rng.choice(_BAD_DTS)
                user.counts["bad_dt"] += 1
            command = controller.tick(dt, user.poll(now))
            user.observe(command)
            checker.check(command)
            if command.state is ControllerState.STOPPED:
                stopped_since = now if stopped_since is None else stopped_since
                if now - stopped_since > 2.0:  # the assistant resets after a stop
                    controller.reset()
                    stopped_since = None
    return user


def _settle(controller: SharedController, checker: TickChecker, seconds: float = 0.5):
    command = None
    for _ in range(int(seconds / 0.01)):
        command = controller.tick(0.01)
        checker.check(command)
    return command


def _run_to_end(controller: SharedController, checker: TickChecker, first: Intent, limit: float = 600.0):
    """Press ``first`` then tick at 100 Hz until the robot holds at an end (or is idle)."""
    command = controller.tick(0.01, first)
    checker.check(command)
    elapsed = 0.0
    while command.state not in (ControllerState.AT_END, ControllerState.IDLE) and elapsed < limit:
        command = controller.tick(0.01)
        checker.check(command)
        elapsed += 0.01
    return _settle(controller, checker)


def _traverses(controller: SharedController, checker: TickChecker) -> dict:
    """To the far end, then start, far, start, far without the stick: nothing may drift.

    The first full traverse ends any shrink-back of an excursion, so from then on the ratio rule
    keeps ``(rho, phi)`` exactly and each end is reached at the same position every time.
    """
    if controller.state is ControllerState.STOPPED:
        controller.reset()
    command = _settle(controller, checker, 1.0)  # the stick is released: a push in progress ends
    if command.state in (ControllerState.IDLE, ControllerState.PAUSED):
        command = controller.tick(0.01, Intent(start=True))
    _run_to_end(controller, checker, Intent(reverse=command.direction < 0))  # the far end
    visits = [_run_to_end(controller, checker, Intent(reverse=True)) for _ in range(4)]
    coordinates = {(v.rho, v.phi) for v in visits}
    return {
        "ends_reached_s": [round(v.s, 9) for v in visits],
        "ratio_rule_exact": len(coordinates) == 1,
        "end_repeat_error_m": max(
            math.dist(visits[0].position, visits[2].position), math.dist(visits[1].position, visits[3].position)
        ),
        "end_position_equals_target": all(v.position == v.target for v in visits),
    }


def _resident_bytes() -> int:
    """Resident memory of this process, bytes (``/proc`` on Linux, else the peak from getrusage)."""
    gc.collect()
    try:
        with open("/proc/self/statm") as statm:
            return int(statm.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    except OSError:
        import resource

        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        return peak if sys.platform == "darwin" else peak * 1024


def _log_bytes(events: list[dict]) -> int:
    """Memory held by the session log's events (dicts, keys are interned, values counted)."""
    return sys.getsizeof(events) + sum(sys.getsizeof(e) + sum(sys.getsizeof(v) for v in e.values()) for e in events)


def _soak_robot(canal: Canal, minutes: float, seed: int) -> dict:
    """The random user drives the simulated Panda through the run loop for ``minutes``."""
    from canalsa.robots.sim import SimRobot
    from canalsa.runner import RunConfig, Runner

    controller = SharedController(canal, mapping_from_name("dynamic"), ViewFrame.front())
    checker = TickChecker(canal, controller.config.overshoot, controller.config.reach)
    user = RandomUser(seed, stop_rate=0.0)  # the run loop never resets a stopped controller
    robot = SimRobot()
    try:
        runner = Runner(controller, robot, _Checked(user, checker), config=RunConfig(realtime=False))
        runner.approach()
        rejected = 0
        started = time.perf_counter()
        while controller.time < minutes * 60.0 - 1e-9:
            runner.tick(runner.ticks * runner.dt)
            state = runner.robot_state
            rejected += not state.ok
            numbers = (*state.position, *state.orientation, state.position_error)
            checker.nan_commands += not all(math.isfinite(v) for v in numbers)
        wall = time.perf_counter() - started
    finally:
        robot.close()
    return {
        "simulated_seconds": round(controller.time, 3),
        "ticks": runner.ticks,
        "wall_seconds": round(wall, 2),
        "real_time_factor": round(controller.time / wall, 1),
        "nan_values": checker.nan_commands,
        "rejected_commands": rejected,
        "max_excess_m": checker.max_excess,
        "max_tracking_error_m": round(runner.max_tracking_error, 5),
        "user": dict(user.counts),
    }


class _Checked:
    """An input source that also checks every command the run loop makes."""

    def __init__(self, user: RandomUser, checker: TickChecker):
        self.user, self.checker = user, checker

    def poll(self, now: float) -> Intent:
        return self.user.poll(now)

    def observe(self, command) -> None:
        self.user.observe(command)
        self.checker.check(command)


def run(hours: float = 1.0, robot_minutes: float = 10.0, seed: int = 0) -> dict:
    """Soak the controller for ``hours`` simulated hours, then the robot for ``robot_minutes``.

    Returns
    -------
    dict
        JSON-ready numbers (see the module notes).
    """
    canal = build_canal(bundled_demonstrations("relocation"))
    controller = SharedController(canal, mapping_from_name("dynamic"), ViewFrame.front())
    checker = TickChecker(canal, controller.config.overshoot, controller.config.reach)
    _soak_controller(controller, 10.0, seed + 7, checker)  # warm-up: first allocations, caches
    memory_start, log_start = _resident_bytes(), _log_bytes(controller.log.events)
    events_start, time_start = len(controller.log.events), controller.time
    started = time.perf_counter()
    user = _soak_controller(controller, hours * 3600.0, seed, checker)
    wall = time.perf_counter() - started
    soaked, ticks = controller.time - time_start, checker.ticks
    growth = _resident_bytes() - memory_start
    log_growth = _log_bytes(controller.log.events) - log_start
    traverses = _traverses(controller, checker)
    result = {
        "canal": {"disks": canal.n_disks, "length_m": round(canal.length, 3)},
        "simulated_seconds": round(soaked, 3),
        "ticks": ticks,
        "wall_seconds": round(wall, 2),
        "real_time_factor": round(soaked / wall, 1),
        "nan_commands": checker.nan_commands,
        "max_excess_m": checker.max_excess,
        "max_drift_m": checker.max_drift,
        **traverses,
        "memory_growth_kb": round(growth / 1024, 1),  # resident memory, end minus start
        "memory_growth_held_by_log_kb": round(log_growth / 1024, 1),
        "memory_growth_not_in_log_kb": round((growth - log_growth) / 1024, 1),
        "log_events": len(controller.log.events) - events_start,
        "safety": dataclasses.asdict(controller.safety_counts()),
        "user": dict(user.counts),
        "states_at_end": str(controller.state),
    }
    if robot_minutes > 0:
        result["robot"] = _soak_robot(canal, robot_minutes, seed)
    return result


if __name__ == "__main__":
    print(json.dumps(run(float(sys.argv[1]) if len(sys.argv) > 1 else 1.0), indent=2))
