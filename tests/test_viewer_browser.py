"""The viewer's page in headless Chromium (Debian's ``chromium`` package, driven by Playwright).

The page must load from 127.0.0.1 alone, show the canal and the cheat sheet, and its on-screen
joystick, buttons and keyboard must move the robot through ``Viewer.web_intent``; with an access
token, only after the page has entered it. Screenshots go
to the test's temporary folder; with ``CANALSA_SAVE_SCREENSHOTS=1`` also to ``docs/images/``.
Never run ``playwright install``: the test uses the system Chromium.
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
from canalsa.viewer.web_input import ACTION_BUTTON_LABELS, PAD_LABELS, RELEASE_AFTER  # noqa: E402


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
        self.requests: list[str] = []
        local = urlsplit(viewer.url).netloc
        self.context.route("**/*", lambda route: self._route(route, local))
        self.page = self.context.new_page()
        self.page.on("websocket", lambda socket_: self.requests.append(socket_.url))
        self.page.goto(viewer.url)
        self.page.wait_for_function("document.documentElement.dataset.canalsaKeys === 'ready'", timeout=60_000)
        self.page.get_by_role("button", name=ACTION_BUTTON_LABELS["start"]).wait_for(timeout=30_000)

    def wait_for_smooth_frames(self) -> None:
        """Wait until the page draws frames quickly again. The first frame with a new large mesh
        (the robot) compiles shaders in software and blocks the page for seconds, and with it
        the timers that send the held buttons' messages."""
        self.page.evaluate(
            """() => new Promise((resolve) => {
                 let last = performance.now(), quick = 0;
                 const frame = (t) => { quick = t - last < 100 ? quick + 1 : 0; last = t;
                                        if (quick >= 5) resolve(); else requestAnimationFrame(frame); };
                 requestAnimationFrame(frame);
               })"""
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
        """Close viser's toasts (e.g. 'Software WebGL rendering detected') before a screenshot."""
        for button in self.page.locator(".mantine-Notification-closeButton").all():
            button.click()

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


def drive(viewer: Viewer, controller: SharedController, seconds: float, period: float = 0.01) -> list:
    """Run the control loop on the page's input for ``seconds`` of wall time; returns (intent, command) pairs."""
    trace = []
    last = time.monotonic()
    end = last + seconds
    while time.monotonic() < end:
        time.sleep(period)
        now = time.monotonic()
        intent = viewer.web_intent(now)
        command = controller.tick(now - last, intent)
        viewer.update(command)
        trace.append((intent, command))
        last = now
    return trace


def test_page_loads_from_localhost_only_and_shows_canal_and_cheat_sheet(browser, canal, tmp_path):
    viewer = Viewer(canal, port=free_port(), profile="xbox", scene=scene("relocation"))
    viewer.start()
    page = None
    try:
        controller = SharedController(canal, mapping_from_name("dynamic"), ViewFrame.front())
        viewer.update(controller.tick(0.01))
        page = Page(browser, viewer)
        page.page.get_by_text("Gamepad: Xbox controller").wait_for(timeout=20_000)  # raises if never shown
        page.page.get_by_role("cell", name="open / close gripper").first.wait_for(timeout=20_000)
        time.sleep(1.0)  # let the scene arrive and render
        page.close_notifications()
        with_canal = page.canvas_screenshot()
        save_screenshot(page, tmp_path, "viewer_canal.png")
        for name in ("/canal/directrix", "/canal/rings", "/canal/disks", "/current"):
            viewer.drawing.handles[name].visible = False
        time.sleep(1.0)
        without_canal = page.canvas_screenshot()
        assert canal_blue_pixels(with_canal) > canal_blue_pixels(without_canal) + 300
        assert page.requests, "the page made no request at all"
        assert page.foreign_requests(viewer) == []
        assert viewer.web_intent().connected
        page.close()
        page = None
        deadline = time.monotonic() + 10.0
        while viewer.web_intent().connected and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not viewer.web_intent().connected  # closing the page is a disconnection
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
    started = drive(viewer, controller, 0.5)
    assert all(intent.connected for intent, _ in started)  # the page is open
    assert any(intent.start for intent, _ in started)
    assert started[-1][1].state == ControllerState.RUNNING

    page.page.mouse.move(*page.button_centre(PAD_LABELS["right"]))
    page.page.mouse.down()
    held = drive(viewer, controller, 1.5)
    page.page.mouse.up()
    released = drive(viewer, controller, RELEASE_AFTER + 0.5)

    sticks = np.array([intent.stick for intent, _ in held])
    assert np.any(sticks[:, 0] > 0.99), "the pad's right button never reached web_intent"
    correcting = [command for _, command in held if command.state == ControllerState.CORRECTING]
    assert len(correcting) > 10
    first, last = correcting[0], correcting[-1]
    moved = np.subtract(last.position, first.position)
    right = first.mapped_axes.displacement(1.0, 0.0)
    assert moved @ right > 0.02, f"moved {moved} m, stick right is {right}"
    assert released[-1][0].stick == (0.0, 0.0)
    assert released[-1][1].state == ControllerState.RUNNING
    assert page.foreign_requests(viewer) == []


def test_browser_keyboard_presses_the_on_screen_buttons(input_page, canal):
    viewer, page = input_page
    controller = fresh_controller(viewer, canal)
    page.page.mouse.click(550, 600)  # focus the page (the 3-D view)
    page.page.keyboard.press("Enter")
    page.page.keyboard.down("w")
    held = drive(viewer, controller, 1.0)
    page.page.keyboard.up("w")
    page.page.keyboard.press("g")
    after = drive(viewer, controller, RELEASE_AFTER + 0.3)
    assert any(intent.start for intent, _ in held)
    assert any(intent.stick[1] > 0.99 for intent, _ in held)
    assert any(command.state == ControllerState.CORRECTING for _, command in held)
    assert any(intent.gripper_toggle for intent, _ in after)
    assert after[-1][0].stick == (0.0, 0.0)


def run_simulated(viewer: Viewer, controller: SharedController, robot, seconds: float) -> list:
    """The demo's loop (page input, controller, simulated robot, viewer) for ``seconds`` of
    controller time, or ten times that in wall time on a very busy machine."""
    trace = []
    last = time.monotonic()
    start, give_up = controller.time, last + 10.0 * seconds
    while controller.time - start < seconds and time.monotonic() < give_up:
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
        running = run_simulated(viewer, controller, robot, 2.0)
        command, state = running[-1]
        assert command.state == ControllerState.RUNNING and command.s > 0.0
        assert np.linalg.norm(state.position - np.asarray(command.position)) < 0.05
        assert viewer.drawing.handles["/robot"].visible and viewer.panel.camera.visible
        page.page.get_by_text("front camera").wait_for(timeout=20_000)  # raises if it never shows
        page.page.locator("img[src^='blob:'], img[src^='data:image']").first.wait_for(timeout=20_000)

        page.page.mouse.move(*page.button_centre(PAD_LABELS["right"]))
        page.page.mouse.down()
        held = run_simulated(viewer, controller, robot, 1.5)
        page.page.mouse.up()
        viewer.server.scene.configure_default_lights(cast_shadow=True)  # for the picture
        time.sleep(1.0)
        save_screenshot(page, tmp_path, "viewer.png")  # the last update shows the correction
        correcting = [(c, st) for c, st in held if c.state == ControllerState.CORRECTING]
        assert len(correcting) > 5
        right = correcting[0][0].mapped_axes.displacement(1.0, 0.0)
        assert (correcting[-1][1].position - correcting[0][1].position) @ right > 0.01  # the arm moved right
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
        operator.page.get_by_text("Watching only").wait_for(timeout=20_000)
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
        # closer together: pause between inputs.
        time.sleep(0.2)
        strength = operator.field("Stick strength")
        strength.fill("0.3")
        strength.press("Tab")
        deadline = time.monotonic() + 10.0
        while strength.input_value() != "1" and time.monotonic() < deadline:
            time.sleep(0.05)
        assert strength.input_value() == "1"  # the slider went back: the page may not change it
        assert viewer.web_input.strength == 1.0

        operator.field("Access token").fill("wrong-Token-4")
        operator.page.get_by_text("Wrong token (1 of 10 tries)").wait_for(timeout=20_000)
        time.sleep(0.2)
        operator.field("Access token").fill(token)
        operator.page.get_by_text("This page controls the robot").wait_for(timeout=20_000)
        assert operator.page.locator("label", has_text="Access token").count() == 0  # the field is gone
        assert viewer.web_intent().connected

        # A second page sees its own empty field, not the token typed in the first.
        watcher = Page(browser, viewer, width=900, height=600)
        watcher.page.get_by_text("Watching only").wait_for(timeout=20_000)
        assert watcher.field("Access token").input_value() == ""
        for attempt in range(1, 11):  # ten wrong tokens lock the page out
            time.sleep(0.1)
            watcher.field("Access token").fill(f"wrong-Token-{attempt:02d}")
            expected = "Locked out" if attempt == 10 else f"Wrong token ({attempt} of 10 tries)"
            watcher.page.get_by_text(expected).wait_for(timeout=20_000)
        assert watcher.field("Access token").is_disabled()
        watcher.click(ACTION_BUTTON_LABELS["start"])
        assert not any(intent.start for intent, _ in drive(viewer, controller, 0.5))

        operator.click(ACTION_BUTTON_LABELS["start"])
        started = drive(viewer, controller, 0.5)
        assert any(intent.start for intent, _ in started)
        assert started[-1][1].state == ControllerState.RUNNING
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
    held = drive(viewer, controller, 0.5)
    page.page.mouse.up()
    time.sleep(0.2)  # the page sends at most one value per widget per 50 ms
    strength = page.field("Stick strength")
    strength.fill("0.6")
    strength.press("Tab")
    deadline = time.monotonic() + 20.0
    while viewer.web_input.strength != pytest.approx(0.6) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert any(intent.stick[0] < 0.0 for intent, _ in held)
    assert viewer.web_input.strength == pytest.approx(0.6)  # the page in control may set it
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
        first.page.get_by_text("This page controls the robot").wait_for(timeout=60_000)
        second = Page(browser, viewer, width=1100, height=720)
        holder = viewer.seat.holder
        second.page.get_by_text(f"Page {holder} controls the robot").wait_for(timeout=60_000)
        take = second.page.get_by_role("button", name=TAKE_CONTROL_LABEL)
        take.wait_for(timeout=60_000)
        assert first.page.get_by_role("button", name=TAKE_CONTROL_LABEL).is_hidden()
        second.click(TAKE_CONTROL_LABEL)
        second.page.get_by_text("This page controls the robot").wait_for(timeout=60_000)
        new_holder = viewer.seat.holder
        assert new_holder not in (None, holder)
        first.page.get_by_text(f"Page {new_holder} controls the robot").wait_for(timeout=60_000)  # shown to all
        first.page.get_by_text("Control handed over").first.wait_for(timeout=60_000)  # and announced
        first.page.get_by_role("button", name=TAKE_CONTROL_LABEL).wait_for(timeout=60_000)
        assert viewer.web_intent().connected and viewer.guard.dropped() == 0
    finally:
        for page in (first, second):
            if page is not None:
                page.close()
        viewer.stop()
