"""The whole loop headless: input → controller → simulated Panda, through the CLI and in code."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

pytest.importorskip("mujoco")

from canalsa import SessionLog, SharedController, ViewFrame, build_canal, mapping_from_name  # noqa: E402
from canalsa.cli import main  # noqa: E402
from conftest import only_run_folder  # noqa: E402
from canalsa.runner import AutoPilot, MergedInput, Runner, RunConfig  # noqa: E402
from canalsa.tasks import bundled_demonstrations  # noqa: E402


@pytest.fixture(scope="module")
def robot():
    from canalsa.robots.sim import SimRobot

    robot = SimRobot()
    yield robot
    robot.close()


@pytest.fixture(scope="module")
def painting_canal():
    return build_canal(bundled_demonstrations("painting"))


def test_autopilot_runs_to_the_far_end_and_back(robot, painting_canal):
    controller = SharedController(painting_canal, mapping_from_name("dynamic"), ViewFrame.front())
    runner = Runner(controller, robot, AutoPilot(), config=RunConfig(realtime=False))
    runner.approach()
    pilot = runner.inputs
    result = runner.run(until=lambda: pilot.finished, duration=120.0)
    assert pilot.finished
    assert result.last_command.state == "at_end" and result.last_command.s == pytest.approx(0.0, abs=1e-9)
    events = [r["event"] for r in controller.log.to_records()]
    assert "start" in events and "reverse" in events
    assert result.max_tracking_error < 0.01
    # How fast this runs is measured by benchmarks/bench_sim.py, not asserted on a shared machine.
    assert result.simulated_seconds == pytest.approx(result.ticks * runner.dt)


def test_merged_input_prefers_a_pushed_stick_and_collects_actions():
    from canalsa import Intent

    class Fixed:
        def __init__(self, intent):
            self.intent = intent

        def poll(self, now):
            return self.intent

    merged = MergedInput([Fixed(Intent(start=True)), Fixed(Intent(stick=(0.5, 0.0), connected=False))])
    intent = merged.poll(0.0)
    assert intent.start and intent.stick == (0.5, 0.0) and not intent.connected


def test_cli_run_with_a_scripted_correction_gripper_and_reverse(tmp_path, painting_canal):
    canal_path = painting_canal.save(tmp_path / "painting.npz")
    script = tmp_path / "script.jsonl"
    script.write_text(
        "\n".join(
            json.dumps(step)
            for step in (
                {"t": 0.0, "press": ["start"]},
                {"t": 2.0, "stick": [0.3, 0.0]},
                {"t": 3.0, "stick": [0.0, 0.0], "press": ["gripper_toggle"]},
                {"t": 6.0, "press": ["reverse"]},
                {"t": 9.0},
            )
        )
        + "\n"
    )
    out = tmp_path / "out"
    status = main(["run", str(canal_path), "--headless", "--input", f"script:{script}", "--output", str(out)])
    assert status == 0
    log = SessionLog.read_jsonl(only_run_folder(out) / "session.jsonl")
    events = [r["event"] for r in log.to_records()]
    for expected in ("start", "correction", "gripper", "reverse"):
        assert any(e.startswith(expected) for e in events), (expected, events)
    summary = json.loads((only_run_folder(out) / "summary.json").read_text())
    assert summary["corrections"] == 1
    # 1 s at 30 % deflection, 0.033 m/s per axis at full deflection, inside the canal.
    assert summary["correction_distance"] == pytest.approx(0.3 * 0.033, rel=0.05)
    assert summary["max_tracking_error_m"] < 0.01
    for record in log.to_records():
        for value in record.values():
            if isinstance(value, float):
                assert math.isfinite(value)


def test_headless_run_needs_a_way_to_end(tmp_path, painting_canal):
    canal_path = painting_canal.save(tmp_path / "painting.npz")
    assert main(["run", str(canal_path), "--headless", "--input", "gamepad", "--output", str(tmp_path)]) == 1


@pytest.mark.parametrize("task", ["relocation", "painting", "laundry"])
def test_demo_runs_each_task_headless_with_a_script(tmp_path, task):
    script = tmp_path / "script.jsonl"
    steps = (
        {"t": 0.0, "press": ["gripper_toggle"]},
        {"t": 1.0, "press": ["start"]},
        {"t": 3.0, "stick": [0.4, 0.4]},
        {"t": 3.5, "stick": [0.0, 0.0]},
        {"t": 5.0, "press": ["reverse"]},
        {"t": 6.0},
    )
    script.write_text("".join(json.dumps(step) + "\n" for step in steps))
    out = tmp_path / "out"
    assert main(["demo", "--task", task, "--headless", "--input", f"script:{script}", "--output", str(out)]) == 0
    out = only_run_folder(out)
    assert out.name.endswith(f"_{task}")
    events = [r["event"] for r in SessionLog.read_jsonl(out / "session.jsonl").to_records()]
    for expected in ("gripper", "start", "correction", "reverse"):
        assert any(e.startswith(expected) for e in events), (expected, events)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["max_tracking_error_m"] < 0.02
    assert summary["score"]["maximum"] == {"relocation": 3, "painting": 3, "laundry": 10}[task]
    if task == "painting":
        assert (out / "painting.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_stop_requested_during_the_approach_ends_the_run_stopped(robot, painting_canal):
    controller = SharedController(painting_canal, mapping_from_name("dynamic"), ViewFrame.front())
    runner = Runner(controller, robot, AutoPilot(), config=RunConfig(realtime=False))
    start = runner.robot_state.position.copy()
    runner.request_stop()  # as SIGINT/SIGTERM would, before the approach moved anything
    state = runner.approach()
    result = runner.run(duration=10.0)
    np.testing.assert_allclose(state.position, start, atol=0.01)
    assert result.ticks == 0 and result.last_command.state == "stopped"
    assert "stop" in [r["event"] for r in controller.log.to_records()]
