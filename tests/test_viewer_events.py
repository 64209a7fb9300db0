"""The run's events in the viewer, without a browser: the event line, the sounds, the run loop.

The page itself (the line shown, the sound function called with each kind, the mute box) is
tested in headless Chromium: ``test_viewer_browser.py::test_events_are_shown_with_a_sound_each``.
"""

from __future__ import annotations

import socket

import pytest

pytest.importorskip("viser", reason="the viewer needs viser (pip install canalsa[viewer])")

from canalsa.control import ControllerState, Intent  # noqa: E402
from canalsa.devices.profile import parse_profile  # noqa: E402
from canalsa.errors import ConfigError  # noqa: E402
from canalsa.feedback import DEFAULT_PHRASES, EVENTS, FeedbackEvents  # noqa: E402
from canalsa.runner import RunConfig, Runner  # noqa: E402
from canalsa.viewer import Viewer  # noqa: E402
from canalsa.viewer.event_feed import (  # noqa: E402
    EVENT_ICONS,
    SOUNDS,
    EventFeed,
    ShownEvent,
    event_line_html,
    sound_script_html,
)

from test_controller import ARCH, PLAIN, make  # noqa: E402
from test_faults import FakeRobot, Feed  # noqa: E402

PROFILE = '[buttons]\nstart = "start"\nb = "stop"\n\n[speech]\nphrases = { outside = "Draußen." }\n'


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def test_every_event_has_its_own_short_sound_and_a_symbol():
    assert set(SOUNDS) == set(EVENTS) == set(EVENT_ICONS)
    melodies = {(wave, notes) for wave, notes in SOUNDS.values()}
    assert len(melodies) == len(EVENTS), "two kinds sound the same"
    for wave, notes in SOUNDS.values():
        assert wave in ("sine", "square", "triangle", "sawtooth")
        assert all(20.0 < f < 5000.0 and 0.0 < d for f, d in notes)
        assert sum(d + 0.03 for _, d in notes) <= 0.6


def test_the_event_line_shows_the_text_and_plays_the_sound_only_when_asked():
    event = ShownEvent("outside", "Outside <the> canal.", 3, 1.0)
    loud, quiet = event_line_html(event, sound=True), event_line_html(event, sound=False)
    assert 'data-kind="outside"' in loud and "Outside &lt;the&gt; canal." in loud and "⚠" in loud
    assert "canalsaSound(&quot;outside&quot;)" in loud and "onerror" in loud
    assert "onerror" not in quiet and "Outside &lt;the&gt; canal." in quiet
    assert "No events yet" in event_line_html(None, sound=True)


def test_the_sound_script_is_synthesised_in_the_page_and_honours_the_mute_default():
    page = sound_script_html(muted=False)
    assert "createOscillator" in page and 'id="canalsa-mute"' in page
    assert "http" not in page and ".wav" not in page and ".mp3" not in page  # nothing is downloaded
    assert "? false :" in page and "? true :" in sound_script_html(muted=True)
    for kind in EVENTS:
        assert f"&quot;{kind}&quot;" in page


def test_reach_on_and_off_are_events():
    controller = make(**PLAIN)
    events = FeedbackEvents()
    seen = []
    controller.tick(0.01, Intent(start=True))
    for intent, seconds in ((Intent(), 1.0), (Intent(stick=(1.0, 0.0), reach=True), 8.0), (Intent(), 8.0)):
        for _ in range(round(seconds * 100)):
            seen += events.observe(controller.tick(0.01, intent))
    assert seen.index("reach_on") < seen.index("outside") < seen.index("reach_off") < seen.index("inside")
    assert seen.count("reach_on") == seen.count("reach_off") == 1
    assert DEFAULT_PHRASES["reach_on"] == "Reaching past the edge."


class FakeLine:
    content = ""


class FakePage:
    """A viser client whose ``gui.add_html`` records the page's event line."""

    def __init__(self, client_id: int):
        self.client_id = client_id
        self.gui = self
        self.line: FakeLine | None = None

    def add_html(self, content: str, order: float) -> FakeLine:
        self.line = FakeLine()
        self.line.content = content
        return self.line


def test_each_page_gets_the_events_and_a_later_page_sees_the_latest_silently():
    feed = EventFeed({"outside": "Draußen."})
    first = FakePage(1)
    feed.page_opened(first, order=1.25)
    assert "No events yet" in first.line.content
    feed.show("started", now=5.0)
    feed.show("outside", now=6.0)
    assert "Draußen." in first.line.content and "canalsaSound" in first.line.content
    later = FakePage(2)
    feed.page_opened(later, order=1.25)
    assert "Draußen." in later.line.content and "canalsaSound" not in later.line.content
    feed.page_closed(1)
    feed.show("stopped", now=7.0)
    assert "Stopped." in later.line.content and "Draußen." in first.line.content
    assert [e.kind for e in feed.history] == ["started", "outside", "stopped"]
    assert [e.number for e in feed.history] == [1, 2, 3] and feed.latest.time == 7.0
    with pytest.raises(ValueError, match="unknown event 'sneezed'"):
        feed.show("sneezed", now=8.0)


def test_the_run_loop_shows_its_events_in_the_viewer():
    profile = parse_profile(PROFILE, "mine.toml")
    viewer = Viewer(ARCH, port=free_port(), show_robot=False, profile=profile)
    viewer.start()
    try:

        def script(now: float) -> Intent:
            if now < 0.005:
                return Intent(start=True)
            if 1.0 <= now < 9.0:
                return Intent(stick=(1.0, 0.0), reach=True)
            return Intent(stop=now >= 12.0)

        runner = Runner(make(**PLAIN), FakeRobot(), Feed(script), viewer=viewer, config=RunConfig(realtime=False),
                        clock=lambda: 0.0)  # fmt: skip
        for _ in range(1300):
            command = runner.tick(runner.ticks * runner.dt)
        assert command.state == ControllerState.STOPPED
        kinds = [e.kind for e in viewer.events.history]
        assert kinds[0] == "started" and kinds[-1] == "stopped"
        assert {"reach_on", "outside", "reach_off", "correcting"} <= set(kinds)
        assert kinds.index("reach_on") < kinds.index("outside") < kinds.index("reach_off")
        shown = {e.kind: e.text for e in viewer.events.history}
        assert shown["outside"] == "Draußen." and shown["stopped"] == "Stopped."
    finally:
        viewer.stop()


def test_the_profile_can_start_the_page_muted():
    assert parse_profile(PROFILE, "mine.toml").speech.sounds
    quiet = parse_profile(PROFILE.replace("[speech]\n", "[speech]\nsounds = false\n"), "mine.toml")
    assert not quiet.speech.sounds
    with pytest.raises(ConfigError, match="sounds") as error:
        parse_profile(PROFILE.replace("[speech]\n", "[speech]\nsounds = 3\n"), "mine.toml")
    assert "mine.toml:6" in str(error.value)


def test_the_3d_view_rings_the_reach_bound_while_reaching():
    viewer = Viewer(ARCH, port=free_port(), show_robot=False, reach=0.12, scene_rate=1e9)
    viewer.start()
    try:
        controller = make(reach=0.12, **PLAIN)
        controller.tick(0.01, Intent(start=True))
        for _ in range(100):
            viewer.update(controller.tick(0.01))
        ring = viewer.drawing.handles["/current/reach"]
        assert not ring.visible
        for _ in range(50):
            command = controller.tick(0.01, Intent(stick=(1.0, 0.0), reach=True))
            viewer.update(command)
        assert ring.visible and ring.scale == pytest.approx(ARCH.radii[command.disk_index] + 0.12)
        viewer.update(controller.tick(0.01))
        assert not ring.visible
    finally:
        viewer.stop()
    with pytest.raises(ConfigError, match="reach = -1"):
        Viewer(ARCH, reach=-1)
