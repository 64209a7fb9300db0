"""The study's Panda run loop: real-time factor per process and where the time goes.

One simulated participant does the relocation task in the ``ours`` condition for
``SIMULATED_SECONDS`` of controller time (headless, in this process, the study's 100 Hz control
and 500 Hz physics). The run loop is timed as a whole (the real-time factor: simulated seconds
per wall-clock second) and per part: the robot's ``command`` (physics steps, IK, state), the
controller tick, the participant (``poll`` and ``observe``) and the task episode's ``step``
(grasps, scene rules). Run ``python benchmarks/bench_run_loop.py``; prints one JSON object.

Two real-time factors: by wall-clock time (what a user waits; it drops with the machine's load)
and by the process's CPU time (``time.process_time``: what the loop costs, nearly independent
of other processes on a shared machine). The parts are CPU time per control tick, microseconds.
"""

from __future__ import annotations

import canalsa.robots.sim as sim  # first: it chooses MUJOCO_GL before mujoco is imported

import dataclasses
import json
import time
from collections import defaultdict

from canalsa.evaluation import StudyConfig, run_episode, study_design
from canalsa.evaluation.conditions import condition_named

SIMULATED_SECONDS = 60.0


def _timed(owner, name: str, totals: dict) -> None:
    """Wrap ``owner.name`` so that its CPU time adds up in ``totals[name]``."""
    original = getattr(owner, name)

    def wrapper(*args, **kwargs):
        started = time.process_time()
        try:
            return original(*args, **kwargs)
        finally:
            totals[name] += time.process_time() - started

    setattr(owner, name, wrapper)


def run() -> dict:
    """Run the episode once without timers (the real-time factor), once with; JSON-ready."""
    from canalsa.control import SharedController
    from canalsa.runner import Runner
    from canalsa.sim_tasks.episode import TaskEpisode
    from canalsa.users import SimulatedUser

    config = StudyConfig(tasks=("relocation",), participants=1, time_limit=SIMULATED_SECONDS)
    spec = next(s for s in study_design(config) if s.condition == "ours")
    condition_named("ours").canal("relocation")  # build (and compile numba) before timing
    loop: dict[str, float] = defaultdict(float)
    run_loop = Runner.run
    _timed(Runner, "run", loop)
    try:
        plain = run_episode(spec)
    finally:
        Runner.run = run_loop
    totals: dict[str, float] = defaultdict(float)
    originals = {(owner, name): getattr(owner, name) for owner, name in
                 ((sim.SimRobot, "command"), (SharedController, "tick"), (SimulatedUser, "poll"),
                  (SimulatedUser, "observe"), (TaskEpisode, "step"))}  # fmt: skip
    try:
        for owner, name in originals:
            _timed(owner, name, totals)
        _timed(Runner, "run", totals)
        timed = run_episode(spec)
    finally:
        Runner.run = run_loop
        for (owner, name), original in originals.items():
            setattr(owner, name, original)
    timed_loop = totals.pop("run")
    ticks = round(timed.simulated_seconds * spec.control_rate)
    parts = {name: round(1e6 * seconds / ticks, 1) for name, seconds in totals.items()}
    parts["other"] = round(1e6 * timed_loop / ticks - sum(parts.values()), 1)
    return {
        "task": spec.task,
        "condition": spec.condition,
        "simulated_s": round(plain.simulated_seconds, 1),
        "run_loop_s": round(plain.run_seconds, 2),
        "real_time_factor_wall": round(plain.real_time_factor, 1),
        "real_time_factor_cpu": round(plain.simulated_seconds / loop["run"], 1),
        "per_tick_us": parts,
        "ik_solver": dataclasses.asdict(sim.IKSettings())["solver"],
    }


if __name__ == "__main__":
    print(json.dumps(run(), indent=2))
