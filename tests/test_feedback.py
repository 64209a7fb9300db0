"""Feedback the user can hear: run events found once each, spoken off the control loop."""

from __future__ import annotations

import shutil
import threading
import wave

import numpy as np
import pytest

from canalsa.core.build import canal_from_directrix
from canalsa.control import Intent, SharedController
from canalsa.devices.profile import parse_profile
from canalsa.errors import ConfigError
from canalsa.feedback import DEFAULT_PHRASES, EVENTS, FeedbackEvents, Speaker, SpeechSettings, render_speech
from canalsa.core.mapping import ViewFrame, mapping_from_name

DT = 0.01


@pytest.fixture
def controller():
    line = np.column_stack([np.full(80, 0.45), np.linspace(-0.2, 0.2, 80), np.full(80, 0.3)])
    canal = canal_from_directrix(line, 0.02)
    return SharedController(canal, mapping_from_name("dynamic"), ViewFrame.from_name("front"))


def play(controller, detector, steps):
    """Feed ``(seconds, intent)`` steps; the events in order."""
    events = []
    for seconds, intent in steps:
        for _ in range(int(round(seconds / DT))):
            command = controller.tick(DT, intent)
            events += detector.observe(command, connected=intent.connected)
    return events


def test_each_change_of_a_run_is_reported_once(controller):
    events = play(controller, FeedbackEvents(), [
        (0.05, Intent(start=True)), (1.0, Intent()),               # started
        (2.0, Intent(stick=(1.0, 0.0))),                           # correcting, then outside the canal
        (2.0, Intent()),                                           # back inside, running again
        (0.05, Intent(connected=False)), (0.5, Intent(connected=False)),  # unplugged: paused
        (0.05, Intent()), (0.05, Intent(start=True)), (1.0, Intent()),    # plugged in, resumed
        (0.05, Intent(stop=True)), (0.5, Intent()),                # stopped
    ])  # fmt: skip
    assert events == [
        "started", "correcting", "outside", "started", "inside", "pad_disconnected", "pad_connected",
        "started", "stopped",
    ]  # fmt: skip


def test_a_quick_nudge_is_not_talked_over(controller):
    events = play(controller, FeedbackEvents(settle=0.5), [
        (0.05, Intent(start=True)), (1.0, Intent()), (0.2, Intent(stick=(0.3, 0.0))), (1.0, Intent()),
    ])  # fmt: skip
    assert events == ["started"]


def test_the_watchdog_event_replaces_the_plain_pause(controller):
    detector = FeedbackEvents()
    play(controller, detector, [(0.05, Intent(start=True)), (1.0, Intent())])
    command = controller.tick(DT, Intent(connected=False))
    assert detector.observe(command, connected=True, tracking_lost=True) == ["tracking_lost"]


class Recorder:
    def __init__(self, gate: threading.Event | None = None):
        self.said: list[str] = []
        self.gate = gate
        self.speaking = threading.Event()

    def __call__(self, text: str) -> None:
        self.speaking.set()
        if self.gate is not None:
            self.gate.wait(60.0)
        self.said.append(text)


def test_the_speaker_never_blocks_and_says_urgent_events_first():
    gate = threading.Event()
    recorder = Recorder(gate)
    with Speaker(SpeechSettings(enabled=True), play=recorder, max_pending=3) as speaker:
        speaker.say("started")
        assert recorder.speaking.wait(60.0)  # being spoken, held by the gate
        for event in ("correcting", "outside", "inside", "at_end", "stopped"):
            speaker.say(event)  # returns at once although the speaker is busy
        gate.set()
        assert speaker.wait_idle(60.0)
    # Stop jumps the queue; the oldest waiting phrases make room for newer ones.
    assert recorder.said == [DEFAULT_PHRASES[e] for e in ("started", "stopped", "inside", "at_end")]
    assert speaker.dropped == 2


def test_the_speaker_says_only_what_the_user_chose_and_survives_a_broken_sound_card():
    def broken(text: str) -> None:
        raise OSError("no sound card")

    settings = SpeechSettings(enabled=True, events=("stopped",), phrases={"stopped": "Halt."})
    with Speaker(settings, play=broken) as speaker:
        speaker.say("started")
        speaker.say("stopped")
        assert speaker.wait_idle(60.0)
    assert speaker.failures == 1 and speaker.spoken == []
    with Speaker(SpeechSettings(enabled=False), play=Recorder()) as silent:
        silent.say("stopped")
        assert silent.wait_idle(60.0) and silent.spoken == []


def test_profiles_choose_voice_rate_events_and_phrases():
    profile = parse_profile(
        '[buttons]\nstart = "start"\nb = "stop"\n\n'
        '[speech]\nenabled = true\nvoice = "de"\nrate = 140\nevents = ["stopped", "at_end"]\n'
        'phrases = { stopped = "Angehalten." }\n',
        "mine.toml",
    )
    assert profile.speech.enabled and profile.speech.voice == "de" and profile.speech.rate == 140
    assert profile.speech.events == ("stopped", "at_end") and profile.speech.phrase("stopped") == "Angehalten."


@pytest.mark.parametrize(
    "table, problem",
    [('rate = 1000', "rate: 1000 is outside"), ('events = ["sneezed"]', "events"), ('voice = "en; rm"', "voice")],
)
def test_bad_speech_settings_name_their_line(table, problem):
    text = f'[buttons]\nstart = "start"\nb = "stop"\n\n[speech]\n{table}\n'
    with pytest.raises(ConfigError, match=problem) as error:
        parse_profile(text, "mine.toml")
    assert "mine.toml:6" in str(error.value)


def _loudness(path) -> tuple[float, float]:
    with wave.open(str(path)) as audio:
        frames = np.frombuffer(audio.readframes(audio.getnframes()), dtype=np.int16)
        return float(np.sqrt(np.mean(frames.astype(float) ** 2))), audio.getnframes() / audio.getframerate()


@pytest.mark.skipif(shutil.which("espeak-ng") is None, reason="needs Debian's espeak-ng (.ci/run installs it)")
def test_every_event_is_rendered_as_non_silent_speech(tmp_path):
    durations = {}
    for event in EVENTS:
        path = render_speech(DEFAULT_PHRASES[event], tmp_path / f"{event}.wav")
        rms, seconds = _loudness(path)
        assert rms > 300.0, event  # well above the silence of an empty render
        durations[event] = seconds
    # Each phrase has its own length: longer sentences last longer.
    assert durations["tracking_lost"] > durations["paused"] and durations["pad_connected"] > durations["stopped"]
    with Speaker(SpeechSettings(enabled=True), play=lambda text: render_speech(text, tmp_path / "said.wav")) as speaker:
        speaker.say("at_end")
        assert speaker.wait_idle(60.0)
    assert speaker.spoken == ["at_end"] and _loudness(tmp_path / "said.wav")[0] > 300.0


def test_the_run_loop_speaks_its_events(controller):
    from canalsa.runner import RunConfig, Runner

    from test_faults import Feed, FakeRobot

    recorder = Recorder()
    polls = iter(range(10**6))

    def script(now: float) -> Intent:  # start on the first tick, stop after 2 s of running
        tick = next(polls)
        return Intent(start=tick == 0, stop=tick == 200)

    robot = FakeRobot(controller.canal.centers[0], controller.canal.orientations[0])
    with Speaker(SpeechSettings(enabled=True), play=recorder) as speaker:
        runner = Runner(controller, robot, Feed(script), config=RunConfig(realtime=False), speaker=speaker)
        runner.run(duration=3.0)
        assert speaker.wait_idle(60.0)
    assert speaker.spoken == ["started", "stopped"]


def test_an_arm_that_stops_following_is_announced(controller):
    from canalsa.runner import RunConfig, Runner

    from test_faults import Feed, FakeRobot

    robot = FakeRobot(controller.canal.centers[0], controller.canal.orientations[0])
    polls = iter(range(10**6))

    def script(now: float) -> Intent:  # start; the arm freezes after 1 s of running
        tick = next(polls)
        robot.frozen = tick >= 100
        return Intent(start=tick == 0)

    with Speaker(SpeechSettings(enabled=True), play=Recorder()) as speaker:
        runner = Runner(controller, robot, Feed(script), config=RunConfig(realtime=False), speaker=speaker)
        runner.run(duration=4.0)
        assert speaker.wait_idle(60.0)
    assert runner.tracking_loss is not None
    assert speaker.spoken == ["started", "tracking_lost"]
