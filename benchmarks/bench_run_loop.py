"""The study's Panda run loop: real-time factor per process and where the time goes.

One simulated participant does a study task (default relocation) in the ``ours`` condition for
``SIMULATED_SECONDS`` of controller time (headless, in this process, the study's 100 Hz control
and 500 Hz physics). The run loop is timed as a whole (the real-time factor: simulated seconds
per second) and per part: the simulated robot's physics steps (``physics``), IK solve and
actuator targets (``ik``), measured state (``state``) and the rest of its ``command`` (command
checks; ``command_rest``), the motion envelope of the guarded robot (``envelope``), the controller
tick, the participant (``poll`` and ``observe``), the task episode's ``step`` (grasps, scene
rules) and the run loop itself (``other``).

Run ``nice -n 10 python benchmarks/bench_run_loop.py [relocation|painting|laundry]``; prints one
JSON object. Two real-time factors: by wall-clock time (what a user waits; it drops with the
machine's load) and by the process's CPU time (``time.process_time``: what the loop costs; far
less sensitive to other processes, though a loaded machine still slows it by sharing caches and
cores, so compare CPU figures measured under a similar load, reported as ``load_average``). The
parts are CPU time per control tick, microseconds, from a second run with timers, less the
timers' own cost (``timer_cost_us`` per timed call, measured); ``other`` is the rest of that run
(the run loop itself, the guarded robot, the input wrapper). The timed run is a little slower
than the plain one (``cpu_per_tick_us``): the timers also cost cache.
"""

from __future__ import annotations

import canalsa.robots.sim as sim  # first: it chooses MUJOCO_GL before mujoco is imported

import dataclasses
import json
import os
import sys
import time
from collections import defaultdict

from canalsa.evaluation import StudyConfig, run_episode, study_design
from canalsa.evaluation.conditions import condition_named

SIMULATED_SECONDS = 60.0


def _timed(owner, name: str, totals: dict, part: str, calls: dict | None = None) -> None:
    """Wrap ``owner.name`` so that its CPU time adds up in ``totals[part]`` (calls in ``calls[part]``)."""
    original = getattr(owner, name)

    def wrapper(*args, **kwargs):
        started = time.process_time()
        try:
            return original(*args, **kwargs)
        finally:
            totals[part] += time.process_time() - started
            if calls is not None:
                calls[part] += 1

    setattr(owner, name, wrapper)


class _Empty:
    def call(self) -> None:
        """Nothing: the cost of a timed call is the timer's."""


def _timer_cost(calls: int = 20000) -> float:
    """CPU seconds a timed call adds to a call (two ``process_time`` reads and the bookkeeping)."""
    empty, totals, counts = _Empty(), defaultdict(float), defaultdict(int)
    started = time.process_time()
    for _ in range(calls):
        empty.call()
    plain = time.process_time() - started
    _timed(_Empty, "call", totals, "empty", counts)
    started = time.process_time()
    for _ in range(calls):
        empty.call()
    return max(0.0, (time.process_time() - started - plain) / calls)


def _parts() -> tuple:
    """The parts timed, as (owner, method, part name), those the code at hand has.

    The physics, IK and state are inside the robot's ``command``: subtracted from it below.
    """
    from canalsa.control import SharedController
    from canalsa.control.envelope import MotionEnvelope
    from canalsa.sim_tasks.episode import TaskEpisode
    from canalsa.users import SimulatedUser

    parts = (
        (sim.SimRobot, "command", "command_rest"), (sim.SimRobot, "_physics", "physics"),
        (sim.SimRobot, "_control_tick", "ik"), (sim.SimRobot, "state", "state"),
        (MotionEnvelope, "limit", "envelope"), (MotionEnvelope, "watch", "envelope"),
        (SharedController, "tick", "tick"), (SimulatedUser, "poll", "poll"),
        (SimulatedUser, "observe", "observe"), (TaskEpisode, "step", "step"),
    )  # fmt: skip
    return tuple(part for part in parts if hasattr(part[0], part[1]))


def run(task: str = "relocation") -> dict:
    """Run the episode once without timers (the real-time factor), once with; JSON-ready."""
    from canalsa.runner import Runner

    config = StudyConfig(tasks=(task,), participants=1, time_limit=SIMULATED_SECONDS)
    spec = next(s for s in study_design(config) if s.condition == "ours")
    condition_named("ours").canal(task)  # build (and compile numba) before timing
    loop: dict[str, float] = defaultdict(float)
    run_loop = Runner.run
    _timed(Runner, "run", loop, "run")
    try:
        plain = run_episode(spec)
    finally:
        Runner.run = run_loop
    totals: dict[str, float] = defaultdict(float)
    calls: dict[str, int] = defaultdict(int)
    parts = _parts()
    originals = {(owner, name): getattr(owner, name) for owner, name, _ in parts}
    try:
        for owner, name, part in parts:
            _timed(owner, name, totals, part, calls)
        _timed(Runner, "run", totals, "run")
        timed = run_episode(spec)
    finally:
        Runner.run = run_loop
        for (owner, name), original in originals.items():
            setattr(owner, name, original)
    # A part's time includes about half of its own timer's cost; the robot's command contains
    # its physics, IK and state, and their whole timers: keep only the rest under its name.
    cost = _timer_cost()
    timed_loop = totals.pop("run") - cost * sum(calls.values())
    for part, count in calls.items():
        totals[part] -= 0.5 * cost * count
    nested = ("physics", "ik", "state")
    totals["command_rest"] -= sum(totals[part] + cost * calls[part] for part in nested if part in calls)
    ticks = round(timed.simulated_seconds * spec.control_rate)
    per_tick = {name: round(1e6 * seconds / ticks, 1) for name, seconds in totals.items()}
    per_tick["other"] = round(1e6 * timed_loop / ticks - sum(per_tick.values()), 1)  # timers removed
    cpu_per_tick = 1e6 * loop["run"] / (plain.simulated_seconds * spec.control_rate)
    return {
        "load_average": [round(x, 2) for x in os.getloadavg()],
        "nice": os.nice(0),
        "task": spec.task,
        "condition": spec.condition,
        "simulated_s": round(plain.simulated_seconds, 1),
        "run_loop_s": round(plain.run_seconds, 2),
        "real_time_factor_wall": round(plain.real_time_factor, 1),
        "real_time_factor_cpu": round(plain.simulated_seconds / loop["run"], 1),
        "cpu_per_tick_us": round(cpu_per_tick, 1),
        "timer_cost_us": round(1e6 * cost, 2),
        "per_tick_us": per_tick,
        "ik_solver": dataclasses.asdict(sim.IKSettings())["solver"],
    }


if __name__ == "__main__":
    print(json.dumps(run(*sys.argv[1:2]), indent=2))
