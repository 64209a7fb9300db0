"""The commanded trajectory in the session log: ``path`` records at a modest rate, small logs."""

from __future__ import annotations

import io
import json

import numpy as np
import pytest

from canalsa.control import Intent
from canalsa.control.trajectory_log import TRAJECTORY_EVENT, TRAJECTORY_PERIOD, TrajectoryRecorder
from canalsa.core.canal_identity import canal_digest
from canalsa.runner import RunConfig, Runner

from test_controller import ARCH, make
from test_faults import FakeRobot


def run_loop(intent_at, seconds: float) -> Runner:
    """A headless 100 Hz run on the arch canal, playing ``intent_at(t)``."""

    class Feed:
        def poll(self, now):
            return intent_at(now)

    runner = Runner(make(), FakeRobot(), Feed(), config=RunConfig(realtime=False), clock=lambda: 0.0)
    for _ in range(round(seconds / runner.dt)):
        runner.tick(runner.ticks * runner.dt)
    return runner


def paths(runner: Runner) -> list[dict]:
    return runner.controller.log.of_kind(TRAJECTORY_EVENT)


def test_records_come_every_period_while_moving_and_at_every_state_change():
    # wait 0.5 s, start, run to 3 s, push the stick 1 s, run on to 6 s.
    runner = run_loop(lambda t: Intent(start=0.5 <= t < 0.505, stick=(1.0, 0.0) if 3.0 <= t < 4.0 else (0.0, 0.0)), 6.0)
    records = paths(runner)
    assert records[0]["t"] == pytest.approx(0.01) and records[1]["t"] == pytest.approx(0.51)  # idle: held still
    gaps = np.diff([r["t"] for r in records[1:]])
    assert gaps.max() <= TRAJECTORY_PERIOD + 0.011
    assert 50 <= len(records) <= 65  # ~10 per second, not one per tick
    states = [r["state"] for r in records]
    changes = [(a, b) for a, b in zip(states, states[1:]) if a != b]
    assert changes == [("idle", "running"), ("running", "correcting"), ("correcting", "running")]
    correcting = [r for r in records if r["state"] == "correcting"]
    assert correcting[-1]["rho"] > 0.1  # the correction moved the target off the centre
    for record in records:  # positions are the commanded ones, rounded to 0.1 mm
        assert len(record["p"]) == 3 and record["dir"] == 1
        assert 0.0 <= record["s"] <= ARCH.length


def test_nothing_is_recorded_while_the_command_holds_still():
    runner = run_loop(lambda t: Intent(), 5.0)  # never started: the robot holds
    assert len(paths(runner)) == 1  # the first command only


def test_the_header_names_the_canal_and_the_period():
    runner = run_loop(lambda t: Intent(start=t < 0.005), 0.5)
    out = io.StringIO()
    runner.controller.log.write_jsonl(out)
    header = json.loads(out.getvalue().splitlines()[0])
    assert header["trajectory"] == {"period": TRAJECTORY_PERIOD, "canal_digest": canal_digest(ARCH)}


def test_a_minute_of_running_and_correcting_adds_less_than_100_kB():
    def busy(t):  # start, then alternate 2 s running and 1 s correcting, back and forth
        phase = t % 3.0
        return Intent(start=t < 0.005, stick=(0.0, 1.0 if (t // 3) % 2 else -1.0) if phase >= 2.0 else (0.0, 0.0))

    runner = run_loop(busy, 60.0)
    out = io.StringIO()
    runner.controller.log.write_jsonl(out)
    size = sum(len(line) + 1 for line in out.getvalue().splitlines() if f'"{TRAJECTORY_EVENT}"' in line)
    assert 40_000 < size < 100_000


def test_the_period_must_be_positive():
    from canalsa.control import SessionLog

    with pytest.raises(ValueError, match="not positive"):
        TrajectoryRecorder(SessionLog(), ARCH, period=0.0)
