"""SIGINT and SIGTERM during a run: the loop ends, the robot is told to hold, the log is written.

The command line is run as a real process (``python -m canalsa run ... --duration 600``) and
signalled at the moments it announces: once its handlers are installed (the start-up), once it
prints that it approaches the canal's start, once it prints that the run loop ticked, and during
a recording. The run loop itself is also signalled in this process with a fake robot, to see the
hold command. ``docs/safety.md`` describes the behaviour.
"""

from __future__ import annotations

import json
import os
import queue
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from canalsa.core.build import build_canal
from canalsa.control import Intent, SessionLog
from canalsa.formats import load_demonstrations
from canalsa.runner import RunConfig, Runner
from canalsa.tasks import bundled_demonstrations

from conftest import only_run_folder
from test_controller import make
from test_faults import FakeRobot

STARTUP_LIMIT = 180.0  # s: imports, the simulator and the approach on a loaded 2-core machine
STATES = ("idle", "running", "correcting", "paused", "at_end", "stopped")
RUNNING = "running: "  # the line `canalsa run`/`demo` prints after the run loop's first tick
APPROACHING = "approaching the canal's start"  # ... and before the first command
STATUS = {signal.SIGINT: 130, signal.SIGTERM: 143}


def last_event(log: SessionLog) -> str:
    """The name of the log's last event, trajectory records (``path``) aside."""
    return [event["event"] for event in log.events if event["event"] != "path"][-1]

def handles(pid: int, signum: int) -> bool | None:
    """Whether process ``pid`` has a handler for ``signum`` (Linux ``/proc``); None where unknown."""
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return None
    caught = next(line for line in status.splitlines() if line.startswith("SigCgt:"))
    return bool(int(caught.split()[1], 16) >> (signum - 1) & 1)


class CliRun:
    """``python -m canalsa ARGS`` as a child process whose output lines are read as they come."""

    def __init__(self, *args: str):
        env = dict(os.environ, PYTHONUNBUFFERED="1")
        self.process = subprocess.Popen(
            [sys.executable, "-m", "canalsa", *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
            env=env,
        )  # fmt: skip
        self.lines: queue.Queue[str | None] = queue.Queue()
        self.stdout: list[str] = []
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        for line in self.process.stdout:
            self.lines.put(line)
        self.lines.put(None)

    def wait_for(self, marker: str) -> None:
        """Block until a stdout line contains ``marker`` (fails if the process ends first)."""
        while True:
            try:
                line = self.lines.get(timeout=STARTUP_LIMIT)
            except queue.Empty:
                raise AssertionError(f"no {marker!r} line within {STARTUP_LIMIT} s: {self.stdout}") from None
            if line is None:
                raise AssertionError(f"ended before {marker!r}: {self.stdout} {self.process.stderr.read()}")
            self.stdout.append(line)
            if marker in line:
                return

    def wait_for_handlers(self) -> None:
        """Block until the process has a SIGTERM handler: canalsa's, installed before its imports."""
        deadline = time.monotonic() + STARTUP_LIMIT
        while not handles(self.process.pid, signal.SIGTERM):
            assert self.process.poll() is None and time.monotonic() < deadline, "no SIGTERM handler"
            time.sleep(0.002)  # polling /proc for a state, not waiting out a window

    def signal(self, signum: int, times: int = 1) -> None:
        for k in range(times):
            if k:
                time.sleep(0.002)  # repeated signals 2 ms apart, as a impatient supervisor sends
            self.process.send_signal(signum)

    def finish(self) -> tuple[int, str, str]:
        """Wait for the end; the exit status, all of stdout and stderr."""
        self.process.wait(timeout=STARTUP_LIMIT)  # stdout is the reader's; stderr is one line
        stderr = self.process.stderr.read()
        self._reader.join(timeout=STARTUP_LIMIT)
        while (line := self.lines.get()) is not None:
            self.stdout.append(line)
        return self.process.returncode, "".join(self.stdout), stderr

    def kill(self) -> None:
        if self.process.poll() is None:
            self.process.kill()
            self.process.wait()
        self._reader.join(timeout=STARTUP_LIMIT)
        self.process.stderr.close()


@pytest.fixture
def cli_runs():
    """Start ``CliRun`` children with ``cli_runs(*args)``; every one is killed if still alive."""
    started: list[CliRun] = []

    def start(*args: str) -> CliRun:
        started.append(CliRun(*args))
        return started[-1]

    yield start
    for run in started:
        run.kill()


def assert_one_line_and_status(status: int, stderr: str, signum: int) -> None:
    assert status == STATUS[signum], f"{signum.name}: exit {status}\n{stderr}"
    assert "Traceback" not in stderr and len(stderr.strip().splitlines()) == 1, stderr
    assert signum.name in stderr


def assert_valid_log(out: Path, end_before: float = 600.0) -> SessionLog:
    """Every line of the session log is JSON; it reads back; the summary agrees with it."""
    out = only_run_folder(out)
    lines = (out / "session.jsonl").read_text().splitlines()
    records = [json.loads(line) for line in lines]  # every line is JSON
    assert records[0]["event"] == "session" and records[-1]["event"] == "end"
    log = SessionLog.read_jsonl(out / "session.jsonl")
    assert 0.0 <= log.end_time < end_before, "the signal cut the run short"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["simulated_seconds"] == pytest.approx(log.end_time)
    assert summary["final_state"] == "stopped", "a signal stops the controller, as the STOP button does"
    return log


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


def run_args(canal: Path, script: Path, out: Path) -> list[str]:
    return ["run", str(canal), "--headless", "--input", f"script:{script}", "--duration", "600", "--output", str(out)]


def test_sigint_and_sigterm_end_a_cli_run_with_a_valid_log_and_summary(canal_and_script, tmp_path, cli_runs):
    pytest.importorskip("mujoco", reason="canalsa run drives the simulated robot")
    canal, script = canal_and_script
    runs = {signum: (cli_runs(*run_args(canal, script, tmp_path / signum.name)), tmp_path / signum.name)
            for signum in (signal.SIGINT, signal.SIGTERM)}  # fmt: skip
    for signum, (run, _) in runs.items():
        run.wait_for(RUNNING)  # after the first tick of the run loop
        run.signal(signum)
    for signum, (run, out) in runs.items():
        status, stdout, stderr = run.finish()
        assert_one_line_and_status(status, stderr, signum)
        assert stderr.startswith(f"stopped by {signum.name}")
        assert "wrote session_log" in stdout
        log = assert_valid_log(out)
        assert log.of_kind("start"), "the run loop ran"
        summary = json.loads((only_run_folder(out) / "summary.json").read_text())
        assert 0 < summary["ticks"] < 60_000


def test_repeated_sigterms_during_the_start_up_end_it_with_one_line_and_143(canal_and_script, tmp_path, cli_runs):
    """Three SIGTERMs 2 ms apart as soon as canalsa's handlers are in (imports, canal, simulator)."""
    if handles(os.getpid(), signal.SIGTERM) is None:
        pytest.skip("needs /proc to see when the handlers are installed")
    canal, script = canal_and_script
    run = cli_runs(*run_args(canal, script, tmp_path / "out"))
    run.wait_for_handlers()
    run.signal(signal.SIGTERM, times=3)
    status, stdout, stderr = run.finish()
    assert_one_line_and_status(status, stderr, signal.SIGTERM)
    if list((tmp_path / "out").glob("*/session.jsonl")):  # the signals came once the robot was reached
        assert_valid_log(tmp_path / "out")
    else:
        assert stderr.startswith("interrupted by SIGTERM during the start-up"), stderr


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_signals_during_a_demos_approach_hold_the_arm_and_write_the_log(signum, tmp_path, cli_runs):
    """``canalsa demo --headless``: the task's own approach, signalled (three times) once it begins."""
    pytest.importorskip("mujoco", reason="canalsa demo drives the simulated robot")
    out = tmp_path / "out"
    run = cli_runs("demo", "--task", "relocation", "--headless", "--duration", "600", "--output", str(out))
    run.wait_for(APPROACHING)  # printed before the first command of the approach
    run.signal(signum, times=3)
    status, stdout, stderr = run.finish()
    assert_one_line_and_status(status, stderr, signum)
    assert "wrote session_log" in stdout
    assert_valid_log(out)


def test_sigterms_during_a_recording_end_it_with_one_line_and_143(tmp_path, cli_runs):
    pytest.importorskip("mujoco", reason="canalsa record --robot sim drives the simulated robot")
    script = tmp_path / "record.jsonl"
    steps = [{"t": 0.0, "press": ["start"], "stick": [0.5, 0.0]}, {"t": 590.0}]
    script.write_text("".join(json.dumps(step) + "\n" for step in steps))
    output = tmp_path / "demo.csv"
    run = cli_runs("record", "-o", str(output), "--robot", "sim", "--input", f"script:{script}")
    run.wait_for("recording: ")
    run.signal(signal.SIGTERM, times=3)
    status, stdout, stderr = run.finish()
    assert_one_line_and_status(status, stderr, signal.SIGTERM)
    if output.exists():  # what was recorded until the signal is kept
        (demo,) = load_demonstrations([output])
        assert demo.times[-1] < 590.0 and str(output) in stdout.replace("\n", "")
    else:  # the signal came before a usable recording: why, in the one line
        assert stderr.startswith(f"error: {output}") and stderr.rstrip().endswith("(stopped by SIGTERM)")


class Commands:
    """A robot that passes commands on and keeps them (to see the hold command)."""

    def __init__(self, robot):
        self.robot, self.commands = robot, []

    def __getattr__(self, name):
        return getattr(self.robot, name)

    def command(self, position, orientation, gripper, dt):
        self.commands.append((tuple(position), float(dt)))
        return self.robot.command(position, orientation, gripper, dt)


@pytest.mark.parametrize("after", [0, 60], ids=["before-the-start", "while-recording"])
def test_a_stop_signal_ends_a_sim_recording_holds_the_arm_and_keeps_the_samples(after):
    pytest.importorskip("mujoco", reason="teleoperates the simulated robot")
    from canalsa.devices import ScriptedInput, ScriptStep
    from canalsa.core.mapping import ViewFrame
    from canalsa.recording.session import record_from_sim
    from canalsa.robots.sim import SimRobot

    steps = [ScriptStep(0.05, press=("start",), stick=(0.5, 0.0)), ScriptStep(600.0)]  # started on tick 5
    robot = Commands(SimRobot())
    try:
        ticks = iter(range(10**6))
        demo = record_from_sim(
            robot, ScriptedInput(steps), ViewFrame.from_name("front"), realtime=False, print_line=lambda line: None,
            should_stop=lambda: next(ticks) >= after,
        )  # fmt: skip
    finally:
        robot.close()
    if not after:
        assert demo is None, "the signal came before the first sample: nothing to keep"
        assert [dt for _, dt in robot.commands] == [0.0], "only the hold command"
    else:
        assert demo.n_samples == after - 5, "every sample until the signal is kept"
        assert len(robot.commands) == after + 1 and robot.commands[-1][1] == 0.0, "then the arm is told to hold"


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
    assert last_event(log) == "stop"
    assert result.last_command.state == "stopped"
    assert json.loads(Path(files["summary"]).read_text())["final_state"] == "stopped"


class SignallingRobot(FakeRobot):
    """A fake robot that sends ``signum`` to this process when it gets its ``at``-th command."""

    def __init__(self, signum: int, at: int):
        super().__init__()
        self.signum, self.at = signum, at

    def command(self, position, orientation, gripper, dt):
        state = super().command(position, orientation, gripper, dt)
        if len(self.commands) == self.at:
            os.kill(os.getpid(), self.signum)
        return state


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_signal_during_the_approach_stops_the_arm_there_and_the_run_ends_stopped(signum, tmp_path):
    robot = SignallingRobot(signum, at=10)
    runner = Runner(make(), robot, SignalAt(signum, 10**9), config=RunConfig(realtime=False), clock=lambda: 0.0)
    before = signal.getsignal(signum)
    runner.approach()
    assert len(robot.commands) == 10, "the approach stops on the tick of the signal"
    result = runner.run(duration=600.0)
    assert signal.getsignal(signum) is before, "the previous handler is restored"
    assert result.ticks == 0 and result.last_command.state == "stopped"
    *_, last_approach, hold = robot.commands
    assert hold[3] == 0.0 and hold[0] == last_approach[0], "held where the approach stopped"
    log = SessionLog.read_jsonl(runner.write_outputs(tmp_path, result)["session_log"])
    assert last_event(log) == "stop"
