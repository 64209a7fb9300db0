"""The viewer's WebSocket as a hostile page sees it: raw WebSocket clients, no browser.

Each test starts a viewer on 127.0.0.1 (free port, frozen clock: a page's rate limit never
refills, so what passes does not depend on timing), opens pages as viser's web client does
(subprotocol, ``Origin``, a first camera pose), and waits on the guard's and the viewer's
state, never on wall-clock windows.
"""

from __future__ import annotations

import asyncio
import logging
import socket
import threading
import urllib.error
import urllib.request

import pytest

viser = pytest.importorskip("viser", reason="the viewer needs viser (pip install canalsa[viewer])")

import msgspec.msgpack  # noqa: E402
import websockets  # noqa: E402
import websockets.asyncio.client  # noqa: E402

from canalsa.viewer import Viewer, WebInput  # noqa: E402
from canalsa.viewer.channel import FLOOD_DROPS, MAX_FRAME_BYTES, PAGE_BURST, TokenBucket, served_host_names  # noqa: E402
from canalsa.viewer.web_input import HOLD_RATE  # noqa: E402

#: Longest wait for a state the server reaches by itself, seconds (a failure, not a window).
PATIENCE = 60.0

CAMERA = {
    "type": "ViewerCameraMessage",
    "wxyz": [1.0, 0.0, 0.0, 0.0],
    "position": [0.0, -1.0, 1.0],
    "fov": 1.0,
    "near": 0.01,
    "far": 100.0,
    "image_height": 480,
    "image_width": 640,
    "look_at": [0.4, 0.0, 0.3],
    "up_direction": [0.0, 0.0, 1.0],
}


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


class FrozenClock:
    def __call__(self) -> float:
        return 100.0


@pytest.fixture
def viewer(arch_canal):
    viewer = Viewer(arch_canal, port=free_port(), show_robot=False, clock=FrozenClock())
    viewer.start()
    yield viewer
    viewer.stop()


async def wait_until(predicate, what: str) -> None:
    loop = asyncio.get_running_loop()
    deadline = loop.time() + PATIENCE
    while not predicate():
        if loop.time() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        await asyncio.sleep(0.005)


class RawPage:
    """A WebSocket client speaking viser's protocol; it reads (and keeps the types of) everything sent to it."""

    def __init__(self, ws, client_id: int | None):
        self.ws = ws
        self.client_id = client_id
        self.received: list[str] = []
        self._reader = asyncio.create_task(self._read())

    async def _read(self) -> None:
        try:
            async for frame in self.ws:
                self.received.append(frame if isinstance(frame, str) else "binary")
        except websockets.ConnectionClosed:
            pass

    async def send(self, message) -> None:
        await self.ws.send(message if isinstance(message, (bytes, str)) else msgspec.msgpack.encode(message))

    async def click(self, handle, **extra) -> None:
        await self.send({"type": "GuiUpdateMessage", "uuid": handle._impl.uuid, "updates": {"value": True, **extra}})

    async def hold(self, handle, frequency: float = HOLD_RATE) -> None:
        await self.send({"type": "GuiButtonHoldMessage", "uuid": handle._impl.uuid, "frequency": frequency})

    async def close(self) -> None:
        await self.ws.close()
        await self._reader


def ws_url(viewer: Viewer) -> str:
    return f"ws://127.0.0.1:{viewer.server.get_port()}"


async def connect(viewer: Viewer, origin: str | None = "same", host: str | None = None):
    port = viewer.server.get_port()
    origin = f"http://127.0.0.1:{port}" if origin == "same" else origin
    uri = f"ws://{host or '127.0.0.1'}:{port}"
    return await websockets.asyncio.client.connect(
        uri,
        host="127.0.0.1",
        port=port,
        origin=origin,
        subprotocols=[f"viser-v{viser.__version__}"],
        max_size=None,
        open_timeout=PATIENCE,
    )


async def open_page(viewer: Viewer, **kwargs) -> RawPage:
    """Connect, send the first camera pose (viser then opens the page) and wait for the page."""
    before = set(viewer._handover)
    page = RawPage(await connect(viewer, **kwargs), None)
    await page.send(CAMERA)
    await wait_until(lambda: set(viewer._handover) - before, "the page to open")
    (page.client_id,) = set(viewer._handover) - before
    return page


async def screened(viewer: Viewer, page: RawPage, count: int) -> None:
    """Wait until the guard has looked at ``count`` frames of ``page``."""
    await wait_until(lambda: viewer.guard.screened[page.client_id] >= count, f"{count} frames of page {page.client_id}")


# -- who may connect ---------------------------------------------------------------------------


def test_foreign_origins_and_hosts_are_refused_at_the_handshake(viewer):
    port = viewer.server.get_port()

    async def scenario():
        refusals = []
        for kwargs in (
            {"origin": "http://evil.example"},  # any other page in the user's browser
            {"origin": f"http://evil.example:{port}", "host": "evil.example"},  # DNS rebinding
            {"origin": f"https://127.0.0.1:{port}"},
            {"origin": f"http://127.0.0.1:{port + 1}"},
            {"origin": "null"},
            {"origin": None},
        ):
            with pytest.raises(websockets.InvalidStatus) as refused:
                await connect(viewer, **kwargs)
            refusals.append(refused.value.response.status_code)
        assert not viewer._handover and viewer.seat.holder is None  # nobody got in
        page = await open_page(viewer, origin=f"http://localhost:{port}", host="localhost")
        assert viewer.seat.holder == page.client_id  # this server's own page (by another loopback name) does
        await page.close()
        return refusals

    assert asyncio.run(scenario()) == [403] * 6
    assert viewer.guard.refused["foreign Origin"] == 5 and viewer.guard.refused["foreign Host"] == 1

    page = urllib.request.Request(f"http://127.0.0.1:{port}/", headers={"Host": f"evil.example:{port}"})
    with pytest.raises(urllib.error.HTTPError) as refused:
        urllib.request.urlopen(page, timeout=PATIENCE)
    assert refused.value.code == 403  # a rebinding page cannot even read the viewer's page
    with urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=PATIENCE) as response:
        assert response.status == 200


def test_the_served_names_are_the_loopback_ones_plus_the_configured_host():
    assert served_host_names("127.0.0.1") == {"127.0.0.1", "localhost", "[::1]"}
    assert served_host_names("192.168.1.20") == {"127.0.0.1", "localhost", "[::1]", "192.168.1.20"}
    assert {"robot-pc.lab", "0.0.0.0"} <= served_host_names("0.0.0.0", ["Robot-PC.lab"])
    assert socket.gethostname().lower() in served_host_names("0.0.0.0")
    assert "evil.example" not in served_host_names("0.0.0.0")


def test_token_bucket_passes_its_burst_then_its_rate():
    now = [0.0]
    bucket = TokenBucket(rate=10.0, burst=3.0, clock=lambda: now[0])
    assert [bucket.take() for _ in range(4)] == [True, True, True, False]
    now[0] = 0.1
    assert bucket.take() and not bucket.take()


# -- what a page may send ------------------------------------------------------------------------


def attacks(viewer: Viewer, own_button) -> list:
    """Every message the issue's hostile tester sent, and garbage."""
    controls = viewer.controls
    stop, home, right = controls.buttons["stop"], controls.buttons["home"], controls.pad["right"]
    uuid = lambda handle: handle._impl.uuid  # noqa: E731
    update = lambda handle, updates: {"type": "GuiUpdateMessage", "uuid": uuid(handle), "updates": updates}  # noqa: E731
    return [
        update(stop, {"update_cb": []}),
        update(right, {"hold_cbs_from_freq": {}}),
        update(home, {"removed": True}),
        update(stop, {"disabled": True, "visible": False}),
        update(controls.strength, {"value": 0.1}),  # the shared slider belongs to the page in control
        update(controls.strength, {"value": "nan"}),
        update(own_button, {"update_cb": [], "value": False}),  # its own take-control button
        update(controls.buttons["start"], {"value": True}),
        {"type": "GuiButtonHoldMessage", "uuid": uuid(right), "frequency": HOLD_RATE},
        {"type": "GuiButtonHoldMessage", "uuid": uuid(right), "frequency": 1000.0},
        {"type": "GuiButtonHoldMessage", "uuid": uuid(stop), "frequency": HOLD_RATE},
        {"type": "GuiUpdateMessage", "uuid": "no-such-widget", "updates": {"value": True}},
        {"type": "GuiRemoveMessage", "uuid": uuid(stop)},
        {"type": "SceneNodeUpdateMessage", "name": "/canal", "updates": {"visible": False}},
        {"type": "GuiFormDirtyMessage", "uuid": uuid(stop)},
        {"type": "ResetGuiMessage"},
        {"type": "NoSuchMessage"},
        {**CAMERA, "fov": float("nan")},
        {**CAMERA, "extra": 1},
        [1, 2, 3],
        "a text frame",
        b"\xc1\xff not msgpack",
        b"\x00" * (MAX_FRAME_BYTES + 1),
    ]


def test_stop_joystick_and_home_survive_every_message_a_watcher_can_send(viewer, caplog):
    controls = viewer.controls
    stop, home, right = controls.buttons["stop"], controls.buttons["home"], controls.pad["right"]
    callbacks = (list(stop._impl.update_cb), dict(right._button_impl.hold_cbs_from_freq), list(home._impl.update_cb))

    async def scenario():
        operator = await open_page(viewer)
        watcher = await open_page(viewer)
        assert viewer.seat.holder == operator.client_id
        messages = attacks(viewer, viewer._handover[watcher.client_id].button)
        for _ in range(2):  # twice: each kind of drop is logged once
            for message in messages:
                await watcher.send(message)
        await screened(viewer, watcher, 1 + 2 * len(messages))
        assert viewer.seat.holder == operator.client_id
        intent = viewer.web_intent()
        assert not intent.start and intent.stick == (0.0, 0.0) and viewer.web_input.strength == 1.0

        # The operator's STOP, joystick and Home still work.
        await operator.click(stop)
        await operator.hold(right)
        await operator.click(home, update_cb=[])  # extra fields are dropped even from the operator
        await wait_until(lambda: viewer.web_input._pressed == ["stop", "home"], "STOP and Home")
        await wait_until(lambda: viewer.web_intent().stick != (0.0, 0.0), "the held direction")
        await watcher.click(stop)  # and the watcher's STOP too
        await wait_until(lambda: viewer.web_intent().stop, "the watcher's STOP")
        assert not watcher.ws.close_code and not operator.ws.close_code  # nobody was thrown out
        await watcher.close()
        await operator.close()

    with caplog.at_level(logging.WARNING):
        asyncio.run(scenario())
    assert (list(stop._impl.update_cb), dict(right._button_impl.hold_cbs_from_freq), list(home._impl.update_cb)) == callbacks
    assert not stop._impl.removed and not home._impl.removed and not stop.disabled and stop.visible
    guard = viewer.guard
    for reason in ("field 'update_cb'", "field 'removed'", "field 'hold_cbs_from_freq'", "text frame", "not msgpack",
                   "oversized frame", "message type 'GuiRemoveMessage'", "unknown widget", "widget of the page in control"):
        assert guard.dropped(reason) >= 2, reason
    lines = [r.getMessage() for r in caplog.records if r.name.startswith("canalsa")]
    assert all("\n" not in line for line in lines)
    reasons = [line for line in lines if "from page" in line]
    assert len(reasons) == len(set(reasons))  # one line per kind of drop and page
    assert not [r for r in caplog.records if r.exc_info or r.levelno >= logging.ERROR]  # no tracebacks


def test_one_page_controls_at_a_time_and_hands_over_explicitly(viewer):
    right, start = viewer.controls.pad["right"], viewer.controls.buttons["start"]

    async def scenario():
        first = await open_page(viewer)
        second = await open_page(viewer)
        notes = lambda: {p.client_id: viewer._handover[p.client_id].note.content for p in (first, second)}  # noqa: E731
        await wait_until(
            lambda: viewer.seat.holder == first.client_id
            and "This page controls the robot" in notes()[first.client_id]
            and f"Page {first.client_id} controls the robot" in notes()[second.client_id],
            "the first page in control, shown to both",
        )
        assert viewer._handover[second.client_id].button.visible and not viewer._handover[first.client_id].button.visible

        await second.hold(right)
        await second.click(start)
        await screened(viewer, second, 3)
        assert viewer.guard.dropped("widget of the page in control", second.client_id) == 2
        assert viewer.web_intent().stick == (0.0, 0.0)  # sticks are not summed: the watcher's is dropped

        await second.click(viewer._handover[second.client_id].button)  # "Take control"
        await wait_until(
            lambda: viewer.seat.holder == second.client_id
            and "This page controls the robot" in notes()[second.client_id]
            and f"Page {second.client_id} controls the robot" in notes()[first.client_id],
            "the handover, shown to every page",
        )  # the seat changes first, the notes follow
        assert f"Page {second.client_id} controls the robot" in notes()[first.client_id]  # shown to every page
        await first.hold(right)
        await screened(viewer, first, 2)
        assert viewer.guard.dropped("widget of the page in control", first.client_id) == 1
        await second.hold(right)
        await wait_until(lambda: viewer.web_intent().stick != (0.0, 0.0), "the new controller's stick")

        await second.close()
        await wait_until(
            lambda: viewer.seat.holder is None and "Nobody controls the robot" in viewer._handover[first.client_id].note.content,
            "the seat to be free, shown to the page left",
        )
        assert not viewer.web_intent().connected  # a web-driven robot pauses: nobody is at the controls
        await first.close()

    asyncio.run(scenario())


def test_stop_is_registered_before_a_floods_backlog_is_processed(arch_canal, monkeypatch):
    """The flood jams viser's callback threads (each hold callback blocks until released); STOP
    still registers, because the guard hands it to the web input in the event loop itself."""
    gate = threading.Event()
    held = []
    original = WebInput.hold_direction

    def jammed_hold(self, direction, now=None, client_id=None):
        gate.wait()
        held.append(direction)
        original(self, direction, now, client_id)

    monkeypatch.setattr(WebInput, "hold_direction", jammed_hold)
    viewer = Viewer(arch_canal, port=free_port(), show_robot=False, clock=FrozenClock())
    viewer.start()
    passed = int(PAGE_BURST) - 1  # what the frozen rate limit passes after the camera pose
    own_flood, flood = passed + FLOOD_DROPS - 1, 3 * (passed + FLOOD_DROPS)

    async def scenario():
        operator = await open_page(viewer)
        watcher = await open_page(viewer)
        right = viewer.controls.pad["right"]
        for _ in range(own_flood):
            await operator.hold(right)
        try:
            for _ in range(flood):
                await watcher.hold(right)
        except websockets.ConnectionClosed:
            pass  # thrown out while flooding
        await operator.click(viewer.controls.buttons["stop"])
        await wait_until(lambda: viewer.web_input._pressed == ["stop"], "STOP")
        backlog = len(held)  # flood callbacks run when STOP registered: none, they are all jammed
        gate.set()
        await screened(viewer, operator, 2 + own_flood)
        await wait_until(lambda: len(held) >= passed, "the flood's passed messages")
        await watcher._reader  # ends when the server closes the connection
        await operator.close()
        await wait_until(lambda: not viewer._handover, "both pages to close")
        return backlog, operator.client_id, watcher

    try:
        backlog, operator, watcher = asyncio.run(scenario())
        assert backlog == 0
        assert viewer.web_intent().stop
        guard = viewer.guard
        # The frozen rate limit passed the first burst of the operator's flood and dropped the
        # rest; the watcher's holds were all dropped, and it was thrown out for flooding.
        assert len(held) == passed
        assert guard.dropped("over the rate limit", operator) == own_flood - passed
        assert watcher.ws.close_code == 1008 and guard.disconnected == 1
        assert guard.dropped("over the rate limit", watcher.client_id) == FLOOD_DROPS + 1
    finally:
        gate.set()
        viewer.stop()


def test_stop_from_the_pad_or_a_watcher_acts_on_the_next_tick(arch_canal):
    from canalsa.control import ControllerState, Intent, SharedController
    from canalsa.core.mapping import ViewFrame, mapping_from_name
    from canalsa.runner import MergedInput

    class Source:
        def __init__(self, poll):
            self.poll = poll

    web = WebInput(clock=FrozenClock())
    web.page_opened(1)  # in control, holding "right"
    web.page_opened(2)  # a watcher
    pad = {"intent": Intent()}
    inputs = MergedInput([Source(lambda now: pad["intent"]), Source(lambda now: web.intent(now))])
    controller = SharedController(arch_canal, mapping_from_name("dynamic"), ViewFrame.front())
    controller.tick(0.01, Intent(start=True))
    for stop in (lambda: pad.update(intent=Intent(stop=True)), lambda: web.stop(client_id=2)):
        controller.reset()
        controller.tick(0.01, Intent(start=True))
        pad["intent"] = Intent()
        web.hold_direction("right", now=100.0, client_id=1)
        assert controller.tick(0.01, inputs.poll(100.0)).state == ControllerState.CORRECTING
        stop()
        web.hold_direction("right", now=100.0, client_id=1)  # the stick still pushed
        assert controller.tick(0.01, inputs.poll(100.0)).state == ControllerState.STOPPED
