"""Simulated Panda: physics rate, IK solve time, real-time factor of command(), camera rendering.

Run ``python benchmarks/bench_sim.py``; prints one JSON object. The command loop runs the
controller at 100 Hz and physics at 500 Hz (the defaults) along a 10 s circle of radius 10 cm at
about 6 cm/s, the speed of the study tasks. The autopilot run is the whole headless loop
(``Runner`` with the shared controller, as ``canalsa run --headless`` without real-time pacing)
along the painting canal to its far end and back; it must run faster than real time (factor > 1).
"""

from __future__ import annotations

import canalsa.robots.sim as sim  # first: it chooses MUJOCO_GL before mujoco is imported

import json
import statistics
import time

import mujoco
import numpy as np

CONTROL_PERIOD = 0.01  # s, 100 Hz


def _circle(t: float, home: np.ndarray) -> np.ndarray:
    """A 10 cm circle in the vertical y-z plane through the home position, 0.6 rad/s (6 cm/s)."""
    angle = 0.6 * t
    return home + 0.10 * np.array([0.0, np.sin(angle), np.cos(angle) - 1.0])


def _physics_steps_per_second(robot: sim.SimRobot, steps: int = 5000) -> float:
    robot.reset()
    started = time.perf_counter()
    for _ in range(steps):
        mujoco.mj_step(robot.model, robot.data)
    return steps / (time.perf_counter() - started)


def _ik_solve_seconds(robot: sim.SimRobot, ticks: int = 500) -> list[float]:
    state = robot.reset()
    ik = sim.DifferentialIK(robot.model, robot.description, robot.description.ee_site, sim.IKSettings())
    measured = np.asarray(robot.description.home, dtype=float)
    times = []
    for k in range(ticks):
        ik.set_target(_circle(k * CONTROL_PERIOD, state.position), state.orientation)
        started = time.perf_counter()
        measured, _ = ik.solve(measured)
        times.append(time.perf_counter() - started)
    return times


def _command_loop(robot: sim.SimRobot, seconds: float = 10.0) -> dict:
    home = robot.reset()
    ticks = int(round(seconds / CONTROL_PERIOD))
    times, errors = [], []
    started = time.perf_counter()
    for k in range(ticks):
        tick_started = time.perf_counter()
        state = robot.command(_circle(k * CONTROL_PERIOD, home.position), home.orientation, 0.0, CONTROL_PERIOD)
        times.append(time.perf_counter() - tick_started)
        errors.append(state.position_error)
    wall = time.perf_counter() - started
    return {
        "simulated_s": round(state.time, 3),
        "wall_s": round(wall, 3),
        "real_time_factor": round(state.time / wall, 2),
        "command_median_ms": round(statistics.median(times) * 1000, 3),
        "command_p99_ms": round(float(np.percentile(times, 99)) * 1000, 3),
        "max_position_error_mm": round(max(errors[50:]) * 1000, 3),
    }


def _autopilot_run(robot: sim.SimRobot) -> dict:
    from canalsa import SharedController, ViewFrame, build_canal, mapping_from_name
    from canalsa.runner import AutoPilot, Runner, RunConfig
    from canalsa.tasks import bundled_demonstrations

    controller = SharedController(
        build_canal(bundled_demonstrations("painting")), mapping_from_name("dynamic"), ViewFrame.front()
    )
    runner = Runner(controller, robot, AutoPilot(), config=RunConfig(realtime=False))
    runner.approach()
    pilot = runner.inputs
    result = runner.run(until=lambda: pilot.finished, duration=120.0)
    return {
        "finished": pilot.finished,
        "simulated_s": round(result.simulated_seconds, 2),
        "wall_s": round(result.wall_seconds, 3),
        "real_time_factor": round(result.real_time_factor, 2),
    }


def _render_seconds(robot: sim.SimRobot, camera: str, width: int, height: int, frames: int = 20) -> float:
    robot.render(camera, width, height)  # warm-up: creates the OpenGL context
    times = []
    for _ in range(frames):
        started = time.perf_counter()
        robot.render(camera, width, height)
        times.append(time.perf_counter() - started)
    return statistics.median(times)


def run() -> dict:
    """Measure the simulation; returns a JSON-ready dictionary."""
    started = time.perf_counter()
    robot = sim.SimRobot()
    build_seconds = time.perf_counter() - started
    physics = _physics_steps_per_second(robot)
    ik_times = _ik_solve_seconds(robot)
    results = {
        "mujoco_version": mujoco.__version__,
        "gl_backend": sim.GL_BACKEND,
        "model_build_s": round(build_seconds, 3),
        "physics_timestep_s": robot.model.opt.timestep,
        "physics_steps_per_s": round(physics),
        "ik_rate_hz": sim.IKSettings().rate,
        "ik_solve_median_ms": round(statistics.median(ik_times) * 1000, 3),
        "ik_solve_p99_ms": round(float(np.percentile(ik_times, 99)) * 1000, 3),
        "command_loop_100hz_control_500hz_physics": _command_loop(robot),
        "autopilot_run_painting": _autopilot_run(robot),
        "render_front_640x480_ms": round(_render_seconds(robot, "front", 640, 480) * 1000, 2),
        "render_wrist_320x240_ms": round(_render_seconds(robot, "wrist", 320, 240) * 1000, 2),
    }
    robot.close()
    return results


if __name__ == "__main__":
    print(json.dumps(run(), indent=2))
