"""The viewer's page in headless Chromium (Debian's ``chromium`` package, driven by Playwright).

The page must load from 127.0.0.1 alone, show the canal and the cheat sheet, and its on-screen
joystick, buttons and keyboard must move the robot through ``Viewer.web_intent``; with an access
token, only after the page has entered it. Screenshots go
to the test's temporary folder; with ``CANALSA_SAVE_SCREENSHOTS=1`` also to ``docs/images/``.
Never run ``playwright install``: the test uses the system Chromium.

Software rendering on a busy machine can stall the page for seconds, so every test waits for a
state (a text shown, a controller state reached, a distance moved), never for a fixed time; the
timeouts only end a test that hangs.
"""

from __future__ import annotations

import os
import shutil
import socket
import time
from pathlib import Path
from urllib.parse import urlsplit

import numpy as np
import pytest

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--enable-unsafe-swiftshader",
    "--use-angle=swiftshader",
    "--disable-background-networking",
    "--disable-component-update",
    "--no-first-run",
]
DOCS_IMAGES = Path(__file__).resolve().parents[1] / "docs" / "images"

#: Longest wait for anything on the page, ms (Playwright's unit), and for a state of the loop, s.
PAGE_TIMEOUT_MS = 120_000
GIVE_UP_S = 120.0

if not CHROMIUM.is_file():
    pytest.skip(f"{CHROMIUM} not found: install Debian's chromium (apt-get install chromium)", allow_module_level=True)
sync_api = pytest.importorskip("playwright.sync_api", reason="the browser test needs playwright (pip install playwright)")
pytest.importorskip("viser", reason="the viewer needs viser (pip install canalsa[viewer])")

from canalsa import build_canal, bundled_demonstrations  # noqa: E402
from canalsa.control import ControllerState, SharedController  # noqa: E402
from canalsa.core.mapping import ViewFrame, mapping_from_name  # noqa: E402
from canalsa.tasks import scene  # noqa: E402
from canalsa.viewer import Viewer  # noqa: E402
from canalsa.viewer.handover import TAKE_CONTROL_LABEL  # noqa: E402
from canalsa.viewer.web_input import ACTION_BUTTON_LABELS, PAD_LABELS  # noqa: E402


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


@pytest.fixture(scope="module")
def canal():
    return build_canal(bundled_demonstrations("relocation"))


@pytest.fixture(scope="module")
def browser():
    with sync_api.sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS, headless=True)
        yield browser
        browser.close()


class Page:
    """A page on the viewer, with every request it made and every foreign one blocked."""

    def __init__(self, browser, viewer: Viewer, width: int = 1400, height: int = 900):
        self.context = browser.new_context(viewport={"width": width, "height": height})
        self.context.set_default_timeout(PAGE_TIMEOUT_MS)  # screenshots wait for a frame: slow when busy
        self.requests: list[str] = []
        local = urlsplit(viewer.url).netloc
        self.context.route("**/*", lambda route: self._route(route, local))
        self.page = self.context.new_page()
        self.page.on("websocket", lambda socket_: self.requests.append(socket_.url))
        self.page.goto(viewer.url)
        self.page.wait_for_function("document.documentElement.dataset.canalsaKeys === 'ready'", timeout=PAGE_TIMEOUT_MS)
        self.page.get_by_role("button", name=ACTION_BUTTON_LABELS["start"]).wait_for(timeout=PAGE_TIMEOUT_MS)

    def wait_for_smooth_frames(self, give_up_ms: int = 30_000) -> None:
        """Wait until the page draws frames quickly again (or ``give_up_ms`` have passed: on a
        busy machine frames may never be quick, and the tests do not depend on it). The first
        frame with a new large mesh (the robot) compiles shaders in software and blocks the page
        for seconds, and with it the timers that send the held buttons' messages."""
        self.page.evaluate(
            """(giveUp) => new Promise((resolve) => {
                 const begin = performance.now();
                 let last = begin, quick = 0;
                 const frame = (t) => { quick = t - last < 100 ? quick + 1 : 0; last = t;
                                        if (quick >= 5 || t - begin > giveUp) resolve();
                                        else requestAnimationFrame(frame); };
                 requestAnimationFrame(frame);
               })""",
            give_up_ms,
        )

    def _route(self, route, local: str) -> None:
        self.requests.append(route.request.url)
        if urlsplit(route.request.url).netloc == local or route.request.url.startswith("data:"):
            route.continue_()
        else:
            route.abort()

    def foreign_requests(self, viewer: Viewer) -> list[str]:
        local = urlsplit(viewer.url).netloc
        return [url for url in self.requests if not url.startswith("data:") and urlsplit(url).netloc != local]

    def close_notifications(self) -> None:
        """Close viser's toasts (e.g. 'Software WebGL rendering detected') before a screenshot.

        Clicked from a script: Playwright's click waits for the toast to stop moving, which on a
        busy machine (software rendering, sliding toasts) can take longer than any timeout."""
        self.page.evaluate("document.querySelectorAll('.mantine-Notification-closeButton').forEach((b) => b.click())")

    def button_centre(self, label: str) -> tuple[float, float]:
        box = self.page.get_by_role("button", name=label, exact=True).bounding_box()
        return box["x"] + box["width"] / 2, box["y"] + box["height"] / 2

    def click(self, label: str) -> None:
        """Click a GUI button with the mouse (Playwright's own click waits for the software-rendered
        page to be idle for two frames, which takes seconds)."""
        self.page.mouse.click(*self.button_centre(label))

    def field(self, label: str):
        """The text box of the GUI input labelled ``label`` (viser's labels are not tied to it,
        but share a row with it)."""
        row_of_label = "xpath=ancestor::div[contains(@class, 'mantine-Flex-root')][1]"
        row = self.page.locator("label", has_text=label).locator(row_of_label)
        return row.locator("input:not([type=hidden])").first

    def canvas_screenshot(self) -> bytes:
        return self.page.screenshot(clip=self.page.locator("canvas").first.bounding_box())

    def close(self) -> None:
        self.context.close()


def save_screenshot(page: Page, tmp_path: Path, name: str) -> Path:
    path = tmp_path / name
    page.page.screenshot(path=str(path))
    if os.environ.get("CANALSA_SAVE_SCREENSHOTS") == "1":
        DOCS_IMAGES.mkdir(parents=True, exist_ok=True)
        shutil.copy(path, DOCS_IMAGES / name)
    return path


def canal_blue_pixels(png: bytes) -> int:
    """Pixels of the canal's blue (40, 110, 200) in a PNG screenshot."""
    import matplotlib.image
    import io

    rgb = (matplotlib.image.imread(io.BytesIO(png))[..., :3] * 255).astype(int)
    return int(np.sum(np.all(np.abs(rgb - (40, 110, 200)) < (40, 40, 45), axis=-1)))


def wait_until(condition, what: str, timeout: float = GIVE_UP_S) -> None:
    """Poll ``condition()`` every 50 ms until it holds; fail after ``timeout`` seconds."""
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, f"timed out after {timeout:g} s waiting for {what}"
        time.sleep(0.05)


def drive_until(viewer: Viewer, controller: SharedController, done, what: str, timeout: float = GIVE_UP_S) -> list:
    """Run the control loop on the page's input until ``done(trace)``; returns the trace, a list
    of (intent, command) pairs. Fails after ``timeout`` seconds of wall time."""
    trace = []
    last = time.monotonic()
    deadline = last + timeout
    while not trace or not done(trace):
        assert time.monotonic() < deadline, f"timed out after {timeout:g} s waiting for {what}"
        time.sleep(0.01)
        now = time.monotonic()
        intent = viewer.web_intent(now)
        command = controller.tick(now - last, intent)
        viewer.update(command)
        trace.append((intent, command))
        last = now
    return trace


def drive(viewer: Viewer, controller: SharedController, seconds: float) -> list:
    """Run the control loop on the page's input for ``seconds`` of wall time; returns the trace.

    Only for checking that inputs are *ignored*: a busy machine can only make that check weaker
    (an input arriving late), never make it fail.
    """
    end = time.monotonic() + seconds
    return drive_until(viewer, controller, lambda trace: time.monotonic() >= end, f"{seconds} s")


def step_right(before, after, p0, p1) -> float:
    """How far a step from ``p0`` to ``p1`` (m) between two correcting commands went along the
    first one's "stick right" axis; 0 unless both commands are correcting (the canal's own
    progress does not count)."""
    if not before.state == after.state == ControllerState.CORRECTING:
        return 0.0
    right = np.asarray(before.mapped_axes.displacement(1.0, 0.0))
    return float(np.subtract(p1, p0) @ right / np.linalg.norm(right))


class MovedRight:
    """A ``done`` condition of :func:`drive_until` and :func:`run_simulated`: the robot has
    corrected more than ``distance`` m to the user's right, summed over the correcting steps (so
    a page stalled by software rendering, its held button released and pressed again, still
    counts). ``sample`` gives a trace entry's (command, position); each call adds the new steps."""

    def __init__(self, distance: float, sample):
        self.distance, self.sample = distance, sample
        self.moved, self._counted = 0.0, 1

    def __call__(self, trace) -> bool:
        for k in range(self._counted, len(trace)):
            (before, p0), (after, p1) = self.sample(trace[k - 1]), self.sample(trace[k])
            self.moved += step_right(before, after, p0, p1)
        self._counted = max(len(trace), 1)
        return self.moved > self.distance


def wait_for_blue_pixels(page: "Page", done, what: str) -> int:
    """Screenshot the 3-D view until ``done(count)`` of the canal's blue pixels; returns the count."""
    deadline = time.monotonic() + GIVE_UP_S
    while not done(count := canal_blue_pixels(page.canvas_screenshot())):
        assert time.monotonic() < deadline, f"timed out after {GIVE_UP_S:g} s waiting for {what} ({count} pixels)"
        time.sleep(0.2)
    return count


def test_page_loads_from_localhost_only_and_shows_canal_and_cheat_sheet(browser, canal, tmp_path):
    viewer = Viewer(canal, port=free_port(), profile="xbox", scene=scene("relocation"))
    viewer.start()
    page = None
    try:
        controller = SharedController(canal, mapping_from_name("dynamic"), ViewFrame.front())
        viewer.update(controller.tick(0.01))
        page = Page(browser, viewer)
        page.page.get_by_text("Gamepad: Xbox controller").wait_for(timeout=PAGE_TIMEOUT_MS)  # raises if never shown
        page.page.get_by_role("cell", name="open / close gripper").first.wait_for(timeout=PAGE_TIMEOUT_MS)
        page.close_notifications()
        with_canal = wait_for_blue_pixels(page, lambda count: count > 300, "the canal to be drawn")
        page.wait_for_smooth_frames()
        save_screenshot(page, tmp_path, "viewer_canal.png")
        for name in ("/canal/directrix", "/canal/rings", "/canal/disks", "/current"):
            viewer.drawing.handles[name].visible = False
        wait_for_blue_pixels(page, lambda count: count < with_canal - 300, "the hidden canal to vanish")
        assert page.requests, "the page made no request at all"
        assert page.foreign_requests(viewer) == []
        assert viewer.web_intent().connected
        page.close()
        page = None
        wait_until(lambda: not viewer.web_intent().connected, "the closed page to count as a disconnection")
    finally:
        if page is not None:
            page.close()
        viewer.stop()


@pytest.fixture(scope="module")
def input_page(browser, canal):
    """One viewer (no robot model, to keep software rendering light) and its page, for the input tests."""
    viewer = Viewer(canal, port=free_port(), show_robot=False)
    viewer.start()
    page = None
    try:
        viewer.update(SharedController(canal, mapping_from_name("dynamic"), ViewFrame.front()).tick(0.01))
        page = Page(browser, viewer, width=1100, height=720)  # smaller: less software rendering
        page.wait_for_smooth_frames()
        yield viewer, page
    finally:
        if page is not None:
            page.close()
        viewer.stop()


def fresh_controller(viewer: Viewer, canal) -> SharedController:
    viewer.web_intent()  # drop presses left by another test
    return SharedController(canal, mapping_from_name("dynamic"), ViewFrame.front())


def test_on_screen_joystick_and_buttons_move_the_robot(input_page, canal):
    viewer, page = input_page
    controller = fresh_controller(viewer, canal)
    page.click(ACTION_BUTTON_LABELS["start"])
    started = drive_until(viewer, controller, lambda trace: trace[-1][1].state == ControllerState.RUNNING, "start")
    assert all(intent.connected for intent, _ in started)  # the page is open
    assert any(intent.start for intent, _ in started)

    page.page.mouse.move(*page.button_centre(PAD_LABELS["right"]))
    page.page.mouse.down()
    held = drive_until(viewer, controller, MovedRight(0.02, lambda pair: (pair[1], pair[1].position)), "2 cm right")
    page.page.mouse.up()
    released = drive_until(
        viewer, controller,
        lambda trace: trace[-1][0].stick == (0.0, 0.0) and trace[-1][1].state == ControllerState.RUNNING,
        "the release",
    )  # fmt: skip

    sticks = np.array([intent.stick for intent, _ in held])
    assert np.all(sticks[:, 1] == 0.0) and np.all(sticks[:, 0] >= 0.0), "only the right button was held"
    assert np.any(sticks[:, 0] > 0.99), "the pad's right button never reached web_intent"
    assert released[-1][1].s >= held[-1][1].s  # resumed along the canal from the corrected point
    assert page.foreign_requests(viewer) == []


def test_browser_keyboard_presses_the_on_screen_buttons(input_page, canal):
    viewer, page = input_page
    controller = fresh_controller(viewer, canal)
    page.page.mouse.click(550, 600)  # focus the page (the 3-D view)
    page.page.keyboard.press("Enter")
    page.page.keyboard.down("w")
    held = drive_until(
        viewer, controller,
        lambda trace: any(intent.stick[1] > 0.99 and command.state == ControllerState.CORRECTING
                          for intent, command in trace),
        "a forward correction from the w key",
    )  # fmt: skip
    page.page.keyboard.up("w")
    page.page.keyboard.press("g")
    after = drive_until(
        viewer, controller,
        lambda trace: any(intent.gripper_toggle for intent, _ in trace) and trace[-1][0].stick == (0.0, 0.0),
        "the gripper toggle from g and the release of w",
    )  # fmt: skip
    assert any(intent.start for intent, _ in held)
    assert all(intent.stick[0] == 0.0 for intent, _ in held + after)  # w is forward only


def test_the_mode_key_turns_the_stick_into_a_tilt_and_the_page_says_so(input_page, canal):
    viewer, page = input_page
    controller = fresh_controller(viewer, canal)
    page.page.mouse.click(550, 600)  # focus the page (the 3-D view)
    page.page.keyboard.press("Enter")
    page.page.keyboard.press("m")
    drive_until(viewer, controller, lambda trace: trace[-1][1].mode == "orientation", "the press of m")
    page.page.keyboard.down("d")
    tilting = drive_until(
        viewer, controller,
        lambda trace: trace[-1][1].state == ControllerState.ORIENTING and trace[-1][1].tilt > 0.05,
        "a tilt from m, then d",
    )  # fmt: skip
    page.page.keyboard.up("d")
    # The robot holds its place while it tilts. (On a loaded machine the page's hold messages can
    # arrive late, the stick goes stale and progress resumes between two tilts: compare within
    # each uninterrupted tilt.)
    commands = [command for _, command in tilting]
    pairs = [(a, b) for a, b in zip(commands, commands[1:]) if a.state == b.state == ControllerState.ORIENTING]
    assert pairs and all(a.target == b.target for a, b in pairs)
    shown = lambda text: lambda trace: page.page.get_by_text(text).is_visible()  # noqa: E731
    # The viewer sends the mode line at its panel rate: keep the loop running until the page shows it.
    drive_until(viewer, controller, shown("orientation · stick tilts the tool"), "the orientation mode line")
    page.page.keyboard.press("m")
    drive_until(viewer, controller, lambda trace: trace[-1][1].mode == "position", "the second press of m")
    drive_until(viewer, controller, shown("position · stick moves the robot"), "the position mode line")


def run_simulated(viewer: Viewer, controller: SharedController, robot, done, what: str) -> list:
    """The demo's loop (page input, controller, simulated robot, viewer) until ``done(trace)``;
    returns the trace, (command, robot state) pairs. Fails after :data:`GIVE_UP_S` of wall time."""
    trace = []
    last = time.monotonic()
    deadline = last + GIVE_UP_S
    while not trace or not done(trace):
        assert time.monotonic() < deadline, f"timed out after {GIVE_UP_S:g} s waiting for {what}"
        time.sleep(0.01)
        now = time.monotonic()
        command = controller.tick(now - last, viewer.web_intent(now))
        state = robot.command(np.asarray(command.position), np.asarray(command.orientation), command.gripper, now - last)
        render = lambda: robot.render("front", 240, 180)  # noqa: E731 - called only when an image is due
        viewer.update(command, state, score="0 / 3", timer=command.time, camera_image=render)
        trace.append((command, state))
        last = now
    return trace


def test_full_loop_with_the_simulated_robot_and_its_camera(browser, canal, tmp_path):
    sim = pytest.importorskip("canalsa.robots.sim", reason="the simulated robot needs mujoco, mink and pybullet")
    robot = sim.SimRobot()
    robot.render("front", 240, 180)  # the first image sets up the renderer: not inside the loop
    # Without shadows: the software renderer draws the robot in ~0.3 s instead of ~0.9 s, which
    # would otherwise delay the page's hold messages beyond the release time.
    viewer = Viewer(
        canal, port=free_port(), profile="xbox", scene=scene("relocation"), shadows=False, scene_rate=15.0,
        camera_rate=2.0,
    )
    viewer.start()
    page = None
    try:
        controller = SharedController(canal, mapping_from_name("dynamic"), ViewFrame.front())
        viewer.update(controller.tick(0.01), robot.state())  # the robot model shows from the start
        page = Page(browser, viewer)
        page.close_notifications()
        page.wait_for_smooth_frames()
        page.click(ACTION_BUTTON_LABELS["start"])
        begin = controller.time
        running = run_simulated(
            viewer, controller, robot,
            lambda trace: trace[-1][0].state == ControllerState.RUNNING and controller.time - begin >= 2.0,
            "2 s of running",
        )  # fmt: skip
        command, state = running[-1]
        assert command.s > 0.0
        assert np.linalg.norm(state.position - np.asarray(command.position)) < 0.05
        assert viewer.drawing.handles["/robot"].visible and viewer.panel.camera.visible
        page.page.get_by_text("front camera").wait_for(timeout=PAGE_TIMEOUT_MS)  # raises if it never shows
        page.page.locator("img[src^='blob:'], img[src^='data:image']").first.wait_for(timeout=PAGE_TIMEOUT_MS)

        page.page.mouse.move(*page.button_centre(PAD_LABELS["right"]))
        page.page.mouse.down()
        # The arm may still be catching up with the run when the push begins (that lag moves it
        # too), so wait until both the command and the measured arm moved 1 cm to the right.
        commanded = MovedRight(0.01, lambda pair: (pair[0], pair[0].position))
        measured = MovedRight(0.01, lambda pair: (pair[0], pair[1].position))
        held = run_simulated(
            viewer, controller, robot, lambda trace: commanded(trace) & measured(trace),
            "the command and the arm to move 1 cm to the right",
        )  # fmt: skip
        page.page.mouse.up()
        viewer.server.scene.configure_default_lights(cast_shadow=True)  # for the picture
        page.wait_for_smooth_frames()
        save_screenshot(page, tmp_path, "viewer.png")  # the last update shows the correction
        assert commanded.moved > 0.01 and measured.moved > 0.01
        assert page.foreign_requests(viewer) == []
    finally:
        if page is not None:
            page.close()
        viewer.stop()
        robot.close()


def test_a_page_controls_the_robot_only_after_entering_the_token(browser, canal):
    token = "test-Token-42"
    viewer = Viewer(canal, port=free_port(), show_robot=False, token=token)
    viewer.start()
    operator = watcher = None
    try:
        controller = SharedController(canal, mapping_from_name("dynamic"), ViewFrame.front())
        viewer.update(controller.tick(0.01))
        operator = Page(browser, viewer, width=1100, height=720)
        operator.page.get_by_text("Watching only").wait_for(timeout=PAGE_TIMEOUT_MS)
        operator.wait_for_smooth_frames()
        assert not viewer.web_intent().connected  # an open page without the token does not count

        operator.click(ACTION_BUTTON_LABELS["start"])
        operator.page.mouse.move(*operator.button_centre(PAD_LABELS["right"]))
        operator.page.mouse.down()
        ignored = drive(viewer, controller, 1.0)
        operator.page.mouse.up()
        assert not any(intent.start or intent.stick != (0.0, 0.0) for intent, _ in ignored)
        assert ignored[-1][1].state == ControllerState.IDLE

        # The page sends at most one message per 50 ms and drops the older one of two sent
        # closer together: space inputs out (a pause, not a wait for a result: a later page
        # event can only come later, so a busy machine spaces them out more, never less).
        time.sleep(0.2)
        strength = operator.field("Stick strength")
        strength.fill("0.3")
        strength.press("Tab")
        # The slider goes back: the page may not change it.
        wait_until(lambda: strength.input_value() == "1", "the server to reset the slider")
        assert viewer.web_input.strength == 1.0

        operator.field("Access token").fill("wrong-Token-4")
        operator.page.get_by_text("Wrong token (1 of 10 tries)").wait_for(timeout=PAGE_TIMEOUT_MS)
        time.sleep(0.2)
        operator.field("Access token").fill(token)
        operator.page.get_by_text("This page controls the robot").wait_for(timeout=PAGE_TIMEOUT_MS)
        assert operator.page.locator("label", has_text="Access token").count() == 0  # the field is gone
        assert viewer.web_intent().connected

        # A second page sees its own empty field, not the token typed in the first.
        watcher = Page(browser, viewer, width=900, height=600)
        watcher.page.get_by_text("Watching only").wait_for(timeout=PAGE_TIMEOUT_MS)
        assert watcher.field("Access token").input_value() == ""
        for attempt in range(1, 11):  # ten wrong tokens lock the page out
            time.sleep(0.1)
            watcher.field("Access token").fill(f"wrong-Token-{attempt:02d}")
            expected = "Locked out" if attempt == 10 else f"Wrong token ({attempt} of 10 tries)"
            watcher.page.get_by_text(expected).wait_for(timeout=PAGE_TIMEOUT_MS)
        assert watcher.field("Access token").is_disabled()
        watcher.click(ACTION_BUTTON_LABELS["start"])
        assert not any(intent.start for intent, _ in drive(viewer, controller, 0.5))

        operator.click(ACTION_BUTTON_LABELS["start"])
        started = drive_until(viewer, controller, lambda trace: trace[-1][1].state == ControllerState.RUNNING, "start")
        assert any(intent.start for intent, _ in started)
        assert operator.foreign_requests(viewer) == [] and watcher.foreign_requests(viewer) == []
    finally:
        for page in (operator, watcher):
            if page is not None:
                page.close()
        viewer.stop()


def test_using_the_page_sends_nothing_the_guard_drops(input_page, canal):
    viewer, page = input_page
    controller = fresh_controller(viewer, canal)
    page.page.mouse.move(*page.button_centre(PAD_LABELS["left"]))
    page.page.mouse.down()
    drive_until(viewer, controller, lambda trace: trace[-1][0].stick[0] < 0.0, "the left button's push")
    page.page.mouse.up()
    time.sleep(0.2)  # the page sends at most one value per widget per 50 ms (a spacing, see above)
    strength = page.field("Stick strength")
    strength.fill("0.6")
    strength.press("Tab")
    # The page in control may set it.
    wait_until(lambda: viewer.web_input.strength == pytest.approx(0.6), "the page's stick strength")
    viewer.controls.strength.value = 1.0
    assert viewer.guard.dropped() == 0, viewer.guard.drops  # the whitelist covers the page's own messages
    assert not viewer.guard.refused


def test_take_control_hands_the_robot_over_between_pages(browser, canal):
    viewer = Viewer(canal, port=free_port(), show_robot=False)
    viewer.start()
    first = second = None
    try:
        viewer.update(SharedController(canal, mapping_from_name("dynamic"), ViewFrame.front()).tick(0.01))
        first = Page(browser, viewer, width=1100, height=720)
        first.page.get_by_text("This page controls the robot").wait_for(timeout=PAGE_TIMEOUT_MS)
        second = Page(browser, viewer, width=1100, height=720)
        holder = viewer.seat.holder
        second.page.get_by_text(f"Page {holder} controls the robot").wait_for(timeout=PAGE_TIMEOUT_MS)
        take = second.page.get_by_role("button", name=TAKE_CONTROL_LABEL)
        take.wait_for(timeout=PAGE_TIMEOUT_MS)
        assert first.page.get_by_role("button", name=TAKE_CONTROL_LABEL).is_hidden()
        second.click(TAKE_CONTROL_LABEL)
        second.page.get_by_text("This page controls the robot").wait_for(timeout=PAGE_TIMEOUT_MS)
        new_holder = viewer.seat.holder
        assert new_holder not in (None, holder)
        first.page.get_by_text(f"Page {new_holder} controls the robot").wait_for(timeout=PAGE_TIMEOUT_MS)  # shown to all
        first.page.get_by_text("Control handed over").first.wait_for(timeout=PAGE_TIMEOUT_MS)  # and announced
        first.page.get_by_role("button", name=TAKE_CONTROL_LABEL).wait_for(timeout=PAGE_TIMEOUT_MS)
        assert viewer.web_intent().connected and viewer.guard.dropped() == 0
    finally:
        for page in (first, second):
            if page is not None:
                page.close()
        viewer.stop()


def test_events_are_shown_with_a_sound_each(browser, canal):
    from canalsa.feedback import DEFAULT_PHRASES, EVENTS

    viewer = Viewer(canal, port=free_port(), show_robot=False)
    viewer.start()
    pages = []
    try:
        viewer.update(SharedController(canal, mapping_from_name("dynamic"), ViewFrame.front()).tick(0.01))
        viewer.show_event("started")  # before the page opens: shown there, but not played
        page = Page(browser, viewer, width=1100, height=720)
        pages.append(page)
        page.page.locator(".canalsa-event[data-kind='started']").wait_for(timeout=PAGE_TIMEOUT_MS)
        page.page.wait_for_function("typeof window.canalsaSound === 'function'", timeout=PAGE_TIMEOUT_MS)
        page.page.evaluate(
            "() => { window.heard = []; window.canalsaOnSound = (kind, muted) => { window.heard.push([kind, muted]); }; }"
        )
        assert page.page.evaluate("window.canalsaSoundLog") == []
        for number, kind in enumerate(EVENTS, start=1):
            viewer.show_event(kind)
            page.page.wait_for_function(f"window.heard.length >= {number}", timeout=PAGE_TIMEOUT_MS)
            line = page.page.locator(".canalsa-event").first
            assert line.get_attribute("data-kind") == kind, page.page.evaluate("window.heard")
            assert DEFAULT_PHRASES[kind] in line.inner_text()
        assert page.page.evaluate("window.heard") == [[kind, False] for kind in EVENTS]
        # The page's own mute box: the sound function is still called, and says it is muted.
        page.page.locator("#canalsa-mute").check()
        viewer.show_event("outside")
        page.page.wait_for_function(f"window.heard.length >= {len(EVENTS) + 1}", timeout=PAGE_TIMEOUT_MS)
        assert page.page.evaluate("window.heard[window.heard.length - 1]") == ["outside", True]
        assert page.page.evaluate("localStorage.getItem('canalsa-muted')") == "1"
        assert page.page.evaluate("() => window.canalsaSound('at_end')") is False  # muted: no tones
        page.page.locator("#canalsa-mute").uncheck()
        assert page.page.evaluate("() => window.canalsaSound('at_end')") is True  # the tones were scheduled
        # A page opened later shows the latest event without playing it.
        later = Page(browser, viewer, width=1100, height=720)
        pages.append(later)
        later.page.locator(".canalsa-event[data-kind='outside']").wait_for(timeout=PAGE_TIMEOUT_MS)
        later.page.wait_for_function("typeof window.canalsaSound === 'function'", timeout=PAGE_TIMEOUT_MS)
        assert later.page.evaluate("window.canalsaSoundLog") == []
        viewer.show_event("stopped")
        later.page.wait_for_function("window.canalsaSoundLog.length === 1", timeout=PAGE_TIMEOUT_MS)
        assert later.page.evaluate("window.canalsaSoundLog") == ["stopped"]
        assert page.foreign_requests(viewer) == [] and later.foreign_requests(viewer) == []
    finally:
        for page in pages:
            page.close()
        viewer.stop()
