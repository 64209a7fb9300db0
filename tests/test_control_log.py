"""The session log (events, JSON Lines, summary) and the controller configuration."""

import io
import json
import math

import pytest

from canalsa.control import ControllerConfig, Intent, SessionLog
from canalsa.errors import ConfigError, FormatError
from canalsa.study.session_measures import summarize_session

from test_controller import ARCH, PLAIN, make, run


def scripted_session():
    """Start, a 1.5 s correction out of the canal, gripper, pause, two reversals, the far end."""
    controller = make(speed_levels=(0.06, 0.1), initial_speed_level=1, **PLAIN)
    controller.tick(0.01, Intent(start=True))
    run(controller, 1.0, 100)
    run(controller, 1.5, 100, Intent(stick=(1.0, 0.0)))
    run(controller, 1.0, 100)
    controller.tick(0.01, Intent(gripper_toggle=True))
    controller.tick(0.01, Intent(pause_toggle=True))
    run(controller, 0.5, 100)
    controller.tick(0.01, Intent(pause_toggle=True))
    controller.tick(0.01, Intent(reverse=True))
    run(controller, 0.3, 100)
    controller.tick(0.01, Intent(reverse=True))
    arrived = None
    for _ in range(3000):
        command = controller.tick(0.01)
        if command.state == "at_end":
            arrived = command.time
            break
    run(controller, 0.5, 100)
    return controller, arrived


def test_session_log_records_every_event_with_controller_time():
    controller, arrived = scripted_session()
    kinds = [e["event"] for e in controller.log.events]
    assert kinds == [
        "start", "excursion_start", "correction", "excursion_end", "gripper",
        "pause", "resume", "reverse", "reverse", "at_end",
    ]
    times = [e["t"] for e in controller.log.events]
    assert times == sorted(times) and times[0] == pytest.approx(0.01)
    (correction,) = controller.log.of_kind("correction")
    assert correction["duration"] == pytest.approx(1.5) and correction["end"] == correction["t"]
    assert correction["start"] == pytest.approx(1.02)
    excess = 0.03 * -math.expm1(-(0.033 * 1.5 - 0.03) / 0.03)
    assert correction["distance"] == pytest.approx(0.03 + excess, rel=1e-9)
    assert correction["rho_end"] == pytest.approx(1.0 + excess / 0.03, rel=1e-9)
    assert correction["mapping_case"] == "fixed"
    (end,) = controller.log.of_kind("excursion_end")
    # The shrink-back window is 10 disk spacings of progress at 0.1 m/s.
    assert end["t"] - correction["t"] == pytest.approx(10 * ARCH.spacing / 0.1, abs=0.011)
    assert controller.log.of_kind("at_end")[0]["t"] == arrived


def test_summary_gives_the_papers_measures():
    controller, arrived = scripted_session()
    summary = summarize_session(controller.log)
    # never stopped: the task time runs to the end of the log, and the task is not completed
    assert not summary.completed and summary.completion_time == pytest.approx(controller.time - 0.01)
    assert summary.first_arrival_s == pytest.approx(arrived - 0.01)
    assert summary.total_time == pytest.approx(controller.time - 0.01)
    assert summary.correction_time == pytest.approx(1.5)
    assert summary.correction_share == pytest.approx(1.5 / summary.total_time)
    assert summary.correction_distance == pytest.approx(controller.log.of_kind("correction")[0]["distance"])
    assert (summary.corrections, summary.excursions, summary.pauses, summary.reversals) == (1, 1, 1, 2)
    assert (summary.gripper_toggles, summary.stops, summary.safety_events) == (1, 0, 0)


def test_summary_of_a_session_that_never_started_or_finished():
    controller = make()
    run(controller, 1.0, 100)
    summary = summarize_session(controller.log)
    assert not summary.completed and summary.completion_time is None and summary.first_arrival_s is None
    assert summary.total_time == 0.0 and summary.correction_share == 0.0
    controller.tick(0.01, Intent(start=True))
    run(controller, 1.0, 100, Intent(stick=(0.0, 0.5)))
    controller.tick(0.01, Intent(stop=True))
    summary = summarize_session(controller.log)
    assert summary.stops == 1 and summary.corrections == 1 and summary.first_arrival_s is None
    assert summary.completed and summary.completion_time == pytest.approx(2.02 - 1.01)
    assert summary.correction_time == pytest.approx(1.0)  # ticks 1.02 .. 2.01, ended by stop at 2.02


def _ride_to(controller, state):
    for _ in range(20000):
        if controller.tick(0.01).state == state:
            return controller.time
    raise AssertionError(f"never reached {state}")


def test_completion_time_is_the_task_time_over_several_trips():
    """Three trips there and back, then stop: completion is start -> stop, not the first arrival."""
    controller = make(speed_levels=(0.1,), initial_speed_level=0, **PLAIN)
    controller.tick(0.01, Intent(start=True))
    started = controller.log.of_kind("start")[0]["t"]
    arrivals = []
    for trip in range(3):
        arrivals.append(_ride_to(controller, "at_end"))
        controller.tick(0.01, Intent(reverse=True))
        _ride_to(controller, "at_end")
        controller.tick(0.01, Intent(reverse=True))
    run(controller, 0.5, 100)
    controller.tick(0.01, Intent(stop=True))
    stopped = controller.log.of_kind("stop")[0]["t"]
    run(controller, 2.0, 100)  # idle after the stop: not task time
    summary = summarize_session(controller.log)
    assert len([e for e in controller.log.of_kind("at_end") if e.get("end") == "far"]) == 3
    assert summary.completed and summary.completion_time == pytest.approx(stopped - started)
    assert summary.first_arrival_s == pytest.approx(arrivals[0] - started, abs=0.011)
    assert summary.completion_time > 4 * summary.first_arrival_s
    assert summary.total_time == pytest.approx(controller.time - started)
    capped = summarize_session(controller.log, time_limit=summary.first_arrival_s)
    assert not capped.completed and capped.completion_time == pytest.approx(summary.first_arrival_s)
    assert summarize_session(controller.log, time_limit=1e4).completed


def test_jsonl_round_trip(tmp_path):
    controller, _ = scripted_session()
    path = tmp_path / "logs" / "session.jsonl"
    controller.log.write_jsonl(path)
    lines = [json.loads(line) for line in path.read_text(encoding="utf-8").splitlines()]
    assert lines[0]["event"] == "session" and lines[0]["format"] == "canalsa-session-log"
    assert lines[0]["schema"] == 1 and lines[0]["mapping"] == "fixed"
    assert lines[0]["canal"]["n_disks"] == ARCH.n_disks and lines[0]["config"]["overshoot"] == 0.03
    assert lines[-1] == {"event": "end", "t": controller.time}
    assert lines[1:-1] == controller.log.events
    again = SessionLog.read_jsonl(path)
    assert again.events == controller.log.events and summarize_session(again) == summarize_session(controller.log)
    assert again.to_records() == lines
    unlimited = make(max_speed=math.inf, max_acceleration=math.inf)
    unlimited.log.write_jsonl(tmp_path / "unlimited.jsonl")  # strict JSON has no infinity
    assert SessionLog.read_jsonl(tmp_path / "unlimited.jsonl").metadata["config"]["max_speed"] == "inf"
    buffer = io.StringIO()
    controller.log.write_jsonl(buffer)
    assert buffer.getvalue() == path.read_text(encoding="utf-8")


@pytest.mark.parametrize(
    "text, message",
    [
        ("not json\n", "line 1 is not JSON"),
        ('{"event": "start", "t": 0.0}\n{"event": "end", "t": 1.0}\n', "not a canalsa session log"),
        ('{"event": "session", "t": 0.0, "format": "canalsa-session-log", "schema": 99}\n', "schema 99"),
        ('{"event": "session", "t": 0.0, "format": "canalsa-session-log", "schema": 1}\n[1, 2]\n', "line 2"),
        ('{"event": "session", "t": 0.0, "format": "canalsa-session-log", "schema": 1}\n{"event": "start", "t": 0}\n',
         "no end line"),
    ],
)
def test_reading_a_broken_log_says_what_is_wrong(tmp_path, text, message):
    path = tmp_path / "broken.jsonl"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(FormatError, match=message):
        SessionLog.read_jsonl(path)
    with pytest.raises(FormatError, match="cannot read"):
        SessionLog.read_jsonl(tmp_path / "missing.jsonl")


# ------------------------------------------------------------------------ configuration
def test_config_loads_from_a_toml_table(tmp_path):
    path = tmp_path / "profile.toml"
    path.write_text(
        "[controller]\nspeed_levels = [0.02, 0.05]\ninitial_speed_level = 0\nlatch_mapping = false\n"
        "overshoot = 0\nmax_acceleration = inf\nshrink_back_disks = 4\n",
        encoding="utf-8",
    )
    config = ControllerConfig.from_toml(path)
    assert config.speed_levels == (0.02, 0.05) and config.initial_speed == 0.02
    assert config.latch_mapping is False and config.overshoot == 0.0 and math.isinf(config.max_acceleration)
    assert config.shrink_back_disks == 4 and config.correction_speed == 0.033
    defaults = ControllerConfig()
    assert defaults.initial_speed == 0.06 and defaults.stick_timeout == 0.25


@pytest.mark.parametrize(
    "settings_, message",
    [
        ({"speed_levels": [0.05, 0.02]}, "increase"),
        ({"speed_levels": []}, "not a list"),
        ({"speed_levels": [0.0, 0.1]}, "not a positive speed"),
        ({"initial_speed_level": 5}, "not an index"),
        ({"end_zone_factor": 0.0}, r"outside \[0.01, 1\]"),
        ({"overshoot": -0.01}, "negative"),
        ({"shrink_back_disks": 0}, ">= 1"),
        ({"max_speed": 0.05}, "below the fastest"),
        ({"wide_quantile": 1.0}, r"outside \[0, 1\)"),
        ({"stick_timeout": math.nan}, "not a number"),
        ({"correction_speed": "fast"}, "expected a number"),
        ({"overshot": 0.02}, "unknown setting"),
    ],
)
def test_config_rejects_bad_values(settings_, message):
    with pytest.raises(ConfigError, match=message):
        ControllerConfig.from_mapping(settings_)
