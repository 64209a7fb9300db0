"""SIGINT and SIGTERM during a run: the loop ends, the robot is told to hold, the log is written.

The command line is run as a real process (``python -m canalsa run ... --duration 600``) and
signalled once its run loop has started; the run loop itself is also signalled in this process
with a fake robot, to see the hold command. ``docs/safety.md`` describes the behaviour.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from canalsa.core.build import build_canal
from canalsa.control import Intent, SessionLog
from canalsa.runner import RunConfig, Runner
from canalsa.tasks import bundled_demonstrations

from conftest import only_run_folder
from test_controller import make
from test_faults import FakeRobot

STARTUP_LIMIT = 120.0  # s: imports, the simulator and the approach on a loaded 2-core machine
STATES = ("idle", "running", "correcting", "paused", "at_end", "stopped")


def handles(pid: int, signum: int) -> bool | None:
    """Whether process ``pid`` has a handler for ``signum`` (Linux ``/proc``); None where unknown."""
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return None
    caught = next(line for line in status.splitlines() if line.startswith("SigCgt:"))
    return bool(int(caught.split()[1], 16) >> (signum - 1) & 1)


def wait_for_run_loop(process: subprocess.Popen) -> None:
    """Wait until the run loop has installed its SIGTERM handler (Python itself never does)."""
    deadline = time.monotonic() + STARTUP_LIMIT
    while time.monotonic() < deadline:
        assert process.poll() is None, f"the run ended by itself: {process.communicate()}"
        caught = handles(process.pid, signal.SIGTERM)
        if caught is None:  # no /proc: give the start-up a generous fixed time
            time.sleep(10.0)
            return
        if caught:
            return
        time.sleep(0.05)
    raise AssertionError("the run loop did not start in time")


@pytest.fixture(scope="module")
def canal_and_script(tmp_path_factory) -> tuple[Path, Path]:
    folder = tmp_path_factory.mktemp("signals")
    canal = build_canal(bundled_demonstrations("relocation")).save(folder / "relocation.npz")
    script = folder / "script.jsonl"
    steps = [
        {"t": 0.0, "press": ["start"]},
        {"t": 1.0, "stick": [0.4, 0.0]},
        {"t": 2.0, "stick": [0.0, 0.0]},
        {"t": 590.0},
    ]  # fmt: skip  (the script outlasts the signal)
    script.write_text("".join(json.dumps(step) + "\n" for step in steps))
    return canal, script


def test_sigint_and_sigterm_end_a_cli_run_with_a_valid_log_and_summary(canal_and_script, tmp_path):
    pytest.importorskip("mujoco", reason="canalsa run drives the simulated robot")
    canal, script = canal_and_script
    runs = {}
    for signum in (signal.SIGINT, signal.SIGTERM):
        out = tmp_path / signum.name
        command = [sys.executable, "-m", "canalsa", "run", str(canal), "--headless", "--input", f"script:{script}",
                   "--duration", "600", "--out", str(out)]  # fmt: skip
        process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        runs[signum] = (process, out)
    try:
        for process, _ in runs.values():
            wait_for_run_loop(process)
        time.sleep(0.5)  # let the loops run a little
        for signum, (process, _) in runs.items():
            process.send_signal(signum)
        for signum, (process, out) in runs.items():
            stdout, stderr = process.communicate(timeout=STARTUP_LIMIT)
            assert process.returncode == 0, f"{signum.name}: exit {process.returncode}\n{stderr}"
            assert "wrote session_log" in stdout and "Traceback" not in stderr
            out = only_run_folder(out)
            lines = (out / "session.jsonl").read_text().splitlines()
            records = [json.loads(line) for line in lines]  # every line is JSON
            assert records[0]["event"] == "session" and records[-1]["event"] == "end"
            log = SessionLog.read_jsonl(out / "session.jsonl")
            assert log.of_kind("start"), "the run loop ran"
            assert 0.0 < log.end_time < 600.0, "the signal cut the run short"
            summary = json.loads((out / "summary.json").read_text())
            assert summary["simulated_seconds"] == pytest.approx(log.end_time)
            assert 0 < summary["ticks"] < 60_000 and summary["final_state"] in STATES
    finally:
        for process, _ in runs.values():
            if process.poll() is None:
                process.kill()
                process.wait()


class SignalAt:
    """An input source that sends ``signum`` to this process on its ``tick``-th poll."""

    def __init__(self, signum: int, tick: int):
        self.signum, self.tick, self.polls = signum, tick, 0

    def poll(self, now: float) -> Intent:
        self.polls += 1
        if self.polls == self.tick:
            os.kill(os.getpid(), self.signum)
        return Intent(start=self.polls == 1)


def signalled_run(signum: int, tmp_path: Path):
    robot = FakeRobot()
    runner = Runner(make(), robot, SignalAt(signum, 50), config=RunConfig(realtime=False), clock=lambda: 0.0)
    before = signal.getsignal(signum)
    result = runner.run(duration=600.0)
    assert signal.getsignal(signum) is before, "the previous handler is restored"
    return runner, robot, result, runner.write_outputs(tmp_path, result)


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_signal_ends_the_loop_after_its_tick_and_holds_the_robot(signum, tmp_path):
    runner, robot, result, files = signalled_run(signum, tmp_path)
    assert result.ticks == 50 and len(robot.commands) == 51
    *_, last_tick, hold = robot.commands
    measured = runner.robot_state
    assert hold == (tuple(measured.position), tuple(measured.orientation), measured.gripper, 0.0)
    assert hold[0] == last_tick[0], "the robot holds where it was commanded last"
    log = SessionLog.read_jsonl(files["session_log"])
    assert 0.5 - 1e-9 <= log.end_time <= 0.51 + 1e-9  # (a stop tick may close the run)
    assert json.loads(Path(files["summary"]).read_text())["ticks"] == 50


def test_a_signal_latches_the_controllers_stop_in_the_log(tmp_path):
    _, _, result, files = signalled_run(signal.SIGTERM, tmp_path)
    log = SessionLog.read_jsonl(files["session_log"])
    assert log.events[-1]["event"] == "stop"
    assert result.last_command.state == "stopped"
    assert json.loads(Path(files["summary"]).read_text())["final_state"] == "stopped"
