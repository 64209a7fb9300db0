"""The browser viewer without a browser: server life cycle, scene content, panel, web input."""

from __future__ import annotations

import dataclasses
import math
import socket
import urllib.error
import urllib.request

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

pytest.importorskip("viser", reason="the viewer needs viser (pip install canalsa[viewer])")

from canalsa.control import Command, ControllerState, Intent, SharedController  # noqa: E402
from canalsa.errors import ConfigError  # noqa: E402
from canalsa.core.mapping import ViewFrame, mapping_from_name  # noqa: E402
from canalsa.tasks import scene  # noqa: E402
from canalsa.viewer import Viewer, WebInput  # noqa: E402
from canalsa.viewer.access import (  # noqa: E402
    MAX_WRONG_TOKENS,
    AccessStatus,
    ControlAccess,
    needs_token,
    prompt_markdown,
)
from canalsa.viewer.handover import ControlSeat, handover_markdown  # noqa: E402
from canalsa.tasks.score import TaskScore  # noqa: E402
from canalsa.viewer.panel import STATUS_LINES, format_score, format_timer, status_markdown  # noqa: E402
from canalsa.viewer.scene import ARROW_LENGTH, LABEL_DISTANCE, default_urdf_path, ring_segments  # noqa: E402
from canalsa.viewer.web_input import PAD_DIRECTIONS, RELEASE_AFTER, keyboard_bridge_html  # noqa: E402


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


class FakeClock:
    """A settable clock for the viewer's throttling and the web input."""

    def __init__(self, t: float = 100.0):
        self.t = t

    def __call__(self) -> float:
        return self.t


@pytest.fixture
def controller(arch_canal):
    return SharedController(arch_canal, mapping_from_name("dynamic"), ViewFrame.front())


@pytest.fixture
def viewer(arch_canal):
    """A started viewer without robot model on a free local port, with a fake clock; always stopped."""
    viewer = Viewer(arch_canal, port=free_port(), show_robot=False, profile="xbox", clock=FakeClock())
    viewer.start()
    yield viewer
    viewer.stop()


def correcting_command(controller, stick=(1.0, 0.0), ticks=30) -> Command:
    controller.tick(0.01, Intent(start=True))
    for _ in range(50):
        controller.tick(0.01)
    command = None
    for _ in range(ticks):
        command = controller.tick(0.01, Intent(stick=stick))
    assert command.state == ControllerState.CORRECTING
    return command


# -- server life cycle --------------------------------------------------------------------------


def test_start_serves_the_page_on_localhost_and_stop_closes_it(arch_canal):
    port = free_port()
    viewer = Viewer(arch_canal, port=port, show_robot=False)
    assert not viewer.running
    try:
        viewer.start()
        assert viewer.url == f"http://127.0.0.1:{port}"
        with urllib.request.urlopen(viewer.url, timeout=60) as response:
            page = response.read()
        assert response.status == 200 and b"<html" in page.lower()
        assert viewer.start() is viewer  # idempotent
    finally:
        viewer.stop()
    assert not viewer.running
    with pytest.raises(urllib.error.URLError):
        urllib.request.urlopen(f"http://127.0.0.1:{port}", timeout=2)
    viewer.stop()  # idempotent


def test_a_non_local_host_warns(arch_canal):
    viewer = Viewer(arch_canal, host="127.0.0.2", port=free_port(), show_robot=False)
    try:
        with pytest.warns(UserWarning, match="anyone with the access token can move it"):
            viewer.start()
        assert viewer.url.startswith("http://127.0.0.2:")
        assert viewer.token is not None and viewer.token not in viewer.url
    finally:
        viewer.stop()


def test_update_before_start_and_bad_arguments_raise(arch_canal, controller):
    viewer = Viewer(arch_canal, port=free_port(), show_robot=False)
    with pytest.raises(RuntimeError, match="not running"):
        viewer.update(controller.tick(0.01))
    with pytest.raises(ConfigError, match="port"):
        Viewer(arch_canal, port=70000)
    with pytest.raises(ConfigError, match="scene_rate"):
        Viewer(arch_canal, scene_rate=0.0)
    with pytest.raises(ConfigError, match="no bundled gamepad profile"):
        Viewer(arch_canal, profile="no-such-pad")


# -- the 3-D scene ------------------------------------------------------------------------------


def test_scene_has_the_directrix_and_every_kth_disk(viewer, arch_canal):
    handles = viewer.drawing.handles
    directrix = handles["/canal/directrix"].points
    assert directrix.shape == (arch_canal.n_disks - 1, 2, 3)
    np.testing.assert_allclose(directrix[:, 0], arch_canal.centers[:-1], atol=1e-6)
    np.testing.assert_allclose(directrix[-1, 1], arch_canal.centers[-1], atol=1e-6)
    shown = viewer.drawing.disks_shown
    k = viewer.drawing.disk_every
    assert k == math.ceil(arch_canal.n_disks / 40)
    assert shown[0] == 0 and shown[-1] == arch_canal.n_disks - 1 and np.all(np.diff(shown)[:-1] == k)
    rings = handles["/canal/rings"].points.reshape(len(shown), -1, 2, 3)
    distances = np.linalg.norm(rings[:, :, 0] - arch_canal.centers[shown][:, None], axis=-1)
    np.testing.assert_allclose(distances, np.broadcast_to(arch_canal.radii[shown][:, None], distances.shape), rtol=1e-5)
    assert handles["/canal/disks"].opacity < 0.5


def test_ring_segments_lie_on_the_circles():
    centers = np.array([[0.0, 0.0, 0.0], [1.0, 2.0, 3.0]])
    x_axes = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    y_axes = np.array([[0.0, 1.0, 0.0], [0.0, 1.0, 0.0]])
    segments = ring_segments(centers, x_axes, y_axes, np.array([0.1, 0.2])).reshape(2, -1, 2, 3)
    np.testing.assert_allclose(np.linalg.norm(segments[0] - centers[0], axis=-1), 0.1)
    np.testing.assert_allclose(np.linalg.norm(segments[1] - centers[1], axis=-1), 0.2)
    np.testing.assert_allclose(segments[1][..., 0], 1.0)  # in the plane x = 1 of that disk
    np.testing.assert_allclose(segments[0][1:, 0], segments[0][:-1, 1])  # a closed chain


def test_update_draws_the_current_disk_and_the_stick_arrows(viewer, controller, arch_canal):
    command = correcting_command(controller)
    viewer.update(command)
    handles = viewer.drawing.handles
    i = command.disk_index
    np.testing.assert_allclose(handles["/current"].position, arch_canal.centers[i], atol=1e-6)
    assert handles["/current/ring"].scale == pytest.approx(arch_canal.radii[i])
    axes = handles["/current/axes"].points
    np.testing.assert_allclose(np.linalg.norm(axes[:, 1] - axes[:, 0], axis=1), arch_canal.radii[i], rtol=1e-6)
    arrows = handles["/mapping/arrows"].points
    start = np.asarray(command.position)
    np.testing.assert_allclose(arrows[:, 0], [start, start], atol=1e-6)
    right = command.mapped_axes.displacement(1.0, 0.0)
    forward = command.mapped_axes.displacement(0.0, 1.0)
    np.testing.assert_allclose(arrows[0, 1], start + ARROW_LENGTH * right, atol=1e-6)
    np.testing.assert_allclose(arrows[1, 1], start + ARROW_LENGTH * forward, atol=1e-6)
    # The user sits in front (+x) facing the robot: stick right is the user's right, +y.
    assert right[1] > 0.9
    labels = [np.asarray(handles[f"/mapping/{name}_label"].position) for name in ("right", "forward")]
    np.testing.assert_allclose(labels[0], start + LABEL_DISTANCE * ARROW_LENGTH * np.asarray(right), atol=1e-6)
    np.testing.assert_allclose(labels[1], start + LABEL_DISTANCE * ARROW_LENGTH * np.asarray(forward), atol=1e-6)
    # The labels sit beyond the arrow heads: apart from each other and off the tool.
    assert min(np.linalg.norm(label - start) for label in labels) > ARROW_LENGTH
    assert np.linalg.norm(labels[0] - labels[1]) > ARROW_LENGTH
    np.testing.assert_allclose(handles["/ee/commanded"].position, start, atol=1e-6)
    # The commanded orientation goes to viser scalar-first.
    x, y, z, w = command.orientation
    np.testing.assert_allclose(handles["/ee/commanded"].wxyz, [w, x, y, z], atol=1e-6)
    assert handles["/mapping/arrows"].visible and not handles["/ee/actual"].visible


def test_update_is_throttled_to_the_scene_rate(arch_canal, controller):
    clock = FakeClock()
    viewer = Viewer(arch_canal, port=free_port(), show_robot=False, scene_rate=10.0, clock=clock)
    viewer.start()
    try:
        first = controller.tick(0.01, Intent(start=True))
        viewer.update(first)
        for _ in range(100):
            moved = controller.tick(0.01)
        arrows = viewer.drawing.handles["/mapping/arrows"]
        clock.t += 0.05
        viewer.update(moved)  # too soon: nothing sent
        np.testing.assert_allclose(arrows.points[0, 0], first.position, atol=1e-6)
        clock.t += 0.06
        viewer.update(moved)
        np.testing.assert_allclose(arrows.points[0, 0], moved.position, atol=1e-6)
        assert np.linalg.norm(np.subtract(moved.position, first.position)) > 0.01
    finally:
        viewer.stop()


def test_task_scene_boxes_and_moving_objects(arch_canal, controller):
    relocation = scene("relocation")
    viewer = Viewer(arch_canal, port=free_port(), show_robot=False, scene=relocation, clock=FakeClock())
    viewer.start()
    try:
        handles = viewer.drawing.handles
        for box in relocation.boxes:
            np.testing.assert_allclose(handles[f"/scene/boxes/{box.name}"].position, box.center)
        assert "/scene/surfaces/place_zone" in handles
        cube = handles["/scene/objects/cube"]
        np.testing.assert_allclose(cube.position, relocation.objects[0].center)
        quarter_turn = (0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5))  # x, y, z, w
        viewer.update(controller.tick(0.01), scene_objects={"cube": ((0.4, 0.1, 0.5), quarter_turn)})
        np.testing.assert_allclose(cube.position, (0.4, 0.1, 0.5))
        np.testing.assert_allclose(cube.wxyz, (math.sqrt(0.5), 0.0, 0.0, math.sqrt(0.5)))
        viewer._last["scene"] = -np.inf
        with pytest.raises(ConfigError, match="without a size"):
            viewer.update(controller.tick(0.01), scene_objects={"sock": ((0.3, 0.0, 0.1), (0, 0, 0, 1))})
        viewer._last["scene"] = -np.inf
        viewer.update(controller.tick(0.01), scene_objects={"sock": ((0.3, 0.0, 0.1), (0, 0, 0, 1), (0.1, 0.05, 0.02))})
        np.testing.assert_allclose(handles["/scene/objects/sock"].position, (0.3, 0.0, 0.1))
        assert handles["/scene/objects/sock"].color == (220, 60, 60)  # no colour given: the default
        viewer._last["scene"] = -np.inf
        colours = {"red_cube": (0.85, 0.2, 0.15), "green_cube": (0.2, 0.65, 0.3), "blue_cube": (0.2, 0.4, 0.85)}
        cubes = {name: ((0.4, 0.0, 0.1), (0, 0, 0, 1), (0.04,) * 3, rgb) for name, rgb in colours.items()}
        viewer.update(controller.tick(0.01), scene_objects=cubes)
        drawn = {name: handles[f"/scene/objects/{name}"].color for name in colours}
        assert drawn == {"red_cube": (217, 51, 38), "green_cube": (51, 166, 76), "blue_cube": (51, 102, 217)}
    finally:
        viewer.stop()


@pytest.mark.skipif(default_urdf_path() is None, reason="the Panda URDF comes with pybullet (pip install pybullet)")
def test_robot_model_follows_the_robot_state(arch_canal, controller):
    from canalsa.robots import RobotState

    viewer = Viewer(arch_canal, port=free_port(), clock=FakeClock())
    viewer.start()
    try:
        drawing = viewer.drawing
        assert drawing.has_robot_model and not drawing.handles["/robot"].visible
        joints = np.array([0.0, -0.35, 0.0, -2.12, 0.0, 1.77, 0.79])
        np.testing.assert_allclose(drawing.joint_configuration(joints, 0.0), np.r_[joints, 0.04])  # open
        np.testing.assert_allclose(drawing.joint_configuration(joints, 1.0), np.r_[joints, 0.0])  # closed
        with pytest.raises(ConfigError, match="joint positions"):
            drawing.joint_configuration(np.zeros(12), 0.0)
        state = RobotState(
            position=np.array([0.45, 0.0, 0.45]), orientation=np.array([1.0, 0.0, 0.0, 0.0]),
            gripper=0.5, joint_positions=joints, time=0.0,
        )
        viewer.update(controller.tick(0.01), robot_state=state)
        assert drawing.handles["/robot"].visible and drawing.handles["/ee/actual"].visible
        np.testing.assert_allclose(drawing.handles["/ee/actual"].position, state.position)
        np.testing.assert_allclose(drawing.handles["/ee/actual"].wxyz, (0.0, 1.0, 0.0, 0.0))
    finally:
        viewer.stop()


# -- the panel ----------------------------------------------------------------------------------


def test_panel_shows_state_score_timer_and_camera(viewer, controller):
    idle = controller.tick(0.01)
    viewer.update(idle, score=TaskScore(0.0, 3.0, {"red_cube": 0.0}), timer=12.0)  # launched 12 s ago
    status = viewer.panel.status.content
    assert "**Score:** 0 / 3 · **Time:** 00:00" in status and "TaskScore" not in status
    command = correcting_command(controller)
    image = np.zeros((48, 64, 3), dtype=np.uint8)
    image[:, :32] = 255
    viewer.update(dataclasses.replace(command, state=ControllerState.RUNNING), timer=20.0)  # Start
    viewer._last["panel"] = -np.inf
    viewer.update(command, score=TaskScore(2.0, 3.0), timer=103.4, camera_image=image)
    status = viewer.panel.status.content
    assert "correcting" in status and "Score:** 2 / 3" in status and "**Time:** 01:23" in status  # from Start
    assert f"**Speed level:** {command.speed_level + 1}" in status
    np.testing.assert_array_equal(viewer.panel.camera.image, image)
    assert viewer.panel.camera.visible
    sheet = viewer.panel.cheat_sheet.content
    assert "Xbox controller" in sheet and "| Menu | start / resume |" in sheet and "| B | STOP |" in sheet
    assert "| LB | rotate left (hold) |" in sheet and "W / ↑" in sheet
    assert viewer.panel.drawing.image.shape[2] == 3
    viewer._last["camera"] = -np.inf
    with pytest.raises(ConfigError, match="uint8"):
        viewer.update(command, camera_image=np.zeros((4, 4, 3)))


def test_status_text_and_timer_format(controller, arch_canal):
    command = controller.tick(0.01)
    text = status_markdown(command, arch_canal.length)
    assert "waiting for start" in text and "**Score:** – · **Time:** –" in text and "**Canal:** inside" in text
    outside = status_markdown(dataclasses.replace(command, out_of_canal=True), arch_canal.length, 3, 12.0)
    assert "OUTSIDE" in outside and "**Score:** 3 · **Time:** 00:12" in outside
    assert text.count("\n") == outside.count("\n") == STATUS_LINES - 1  # the joystick below never moves
    assert format_timer(5.0) == "00:05" and format_timer(3725.0) == "1:02:05" and format_timer(math.nan) == "--:--"
    assert format_score(TaskScore(1.5, 10.0)) == "1.5 / 10" and format_score("2 / 3") == "2 / 3"
    assert format_score(None) == "–" and format_score(2) == "2" and format_score(0.5) == "0.5"


def test_profile_less_cheat_sheet_lists_the_keyboard(arch_canal):
    viewer = Viewer(arch_canal, port=free_port(), show_robot=False)
    viewer.start()
    try:
        sheet = viewer.panel.cheat_sheet.content
        assert "Gamepad" not in sheet and "| Space | STOP |" in sheet and viewer.panel.drawing is None
    finally:
        viewer.stop()


# -- the web input ------------------------------------------------------------------------------


def test_clicked_buttons_and_strength_become_intent_actions(viewer):
    controls = viewer.controls
    assert set(controls.pad) == set(PAD_DIRECTIONS)
    controls.buttons["start"].value = True  # what a click in the page does
    controls.buttons["gripper_toggle"].value = True
    intent = viewer.web_intent(100.0)
    assert intent.start and intent.gripper_toggle and not intent.stop and intent.stick == (0.0, 0.0)
    assert not intent.connected  # no page is open
    assert not viewer.web_intent(100.0).start  # a press fires once
    controls.strength.value = 0.5
    viewer.web_input.hold_direction("forward", now=100.0)
    assert viewer.web_intent(100.05).stick == pytest.approx((0.0, 0.5))


def test_held_direction_releases_after_the_hold_messages_stop():
    web = WebInput(clock=FakeClock(10.0))
    web.hold_direction("right")
    intent = web.intent(10.1)
    assert intent.stick == pytest.approx((1.0, 0.0)) and intent.stick_age == pytest.approx(0.1)
    assert web.intent(10.0 + RELEASE_AFTER + 0.01).stick == (0.0, 0.0)
    web.hold_action("rotate_cw", now=20.0)
    assert web.intent(20.1).rotate_cw and not web.intent(20.0 + RELEASE_AFTER + 0.01).rotate_cw
    assert not intent.connected
    web.page_opened(0)  # takes the free seat
    web.page_opened(1)  # watches
    assert web.intent(30.0).connected and web.seat.holder == 0
    web.page_closed(0)
    assert not web.intent(30.0).connected  # nobody controls until a page takes control
    assert web.seat.take(1) and web.intent(30.0).connected
    web.page_closed(1)
    assert not web.intent(30.0).connected
    with pytest.raises(ConfigError, match="pad direction"):
        web.hold_direction("up")
    with pytest.raises(ConfigError, match="press action"):
        web.press("rotate_cw")


@pytest.mark.parametrize("strength", [math.nan, math.inf, 10**400, "0.5x", None, [0.5]])
def test_a_strength_a_page_cannot_mean_is_ignored_and_the_intent_stays_valid(strength):
    web = WebInput()
    web.set_strength(0.5)
    web.set_strength(strength)
    web.hold_direction("right", now=0.0)
    assert web.strength == 0.5 and web.intent(0.05).stick == (0.5, 0.0)


@settings(max_examples=60, deadline=None)
@given(
    held=st.sets(st.sampled_from(sorted(PAD_DIRECTIONS)), min_size=1),
    strength=st.floats(0.1, 1.0),
)
def test_pad_stick_is_the_clipped_sum_of_held_directions(held, strength):
    web = WebInput()
    web.set_strength(strength)
    for direction in held:
        web.hold_direction(direction, now=0.0)
    jx, jy = web.intent(0.05).stick
    total = np.sum([PAD_DIRECTIONS[d] for d in held], axis=0)
    norm = np.linalg.norm(total)
    if norm < 1e-9:
        assert (jx, jy) == (0.0, 0.0)
    else:
        expected = total * strength / max(norm, 1.0)
        np.testing.assert_allclose((jx, jy), expected, atol=1e-12)
        assert math.hypot(jx, jy) <= strength + 1e-12


def test_keyboard_bridge_binds_the_devices_key_table():
    html = keyboard_bridge_html()
    assert 'src="data:,"' in html and "<script" not in html  # nothing to fetch, nothing innerHTML ignores
    for key in ("ArrowUp", "&quot;w&quot;", "Enter", "&quot; &quot;", "&quot;g&quot;"):
        assert key in html


# -- access token -------------------------------------------------------------------------------

TOKEN = "s3cret-T0ken"


def test_only_addresses_of_this_computer_need_no_token():
    for host in ("127.0.0.1", "localhost", "::1", "LocalHost", " 127.0.0.1 "):
        assert not needs_token(host), host
    for host in ("0.0.0.0", "::", "", "192.168.1.20", "127.0.0.2", "robot-pc", "10.0.0.1"):
        assert needs_token(host), host


def test_the_viewer_makes_a_random_token_off_this_computer_only(arch_canal):
    # Construction binds nothing: the servers of these viewers are never started.
    local = Viewer(arch_canal, show_robot=False)
    assert local.token is None and not local.access.required and local.access.allows(7)
    exposed = [Viewer(arch_canal, host="0.0.0.0", show_robot=False) for _ in range(2)]
    tokens = [viewer.token for viewer in exposed]
    assert all(isinstance(t, str) and len(t) >= 8 for t in tokens) and tokens[0] != tokens[1]
    assert all(not viewer.access.allows(7) and viewer.access.allows(None) for viewer in exposed)
    assert Viewer(arch_canal, show_robot=False, require_token=True).token is not None
    assert Viewer(arch_canal, show_robot=False, token=TOKEN).token == TOKEN
    assert Viewer(arch_canal, host="0.0.0.0", show_robot=False, token=TOKEN).token == TOKEN
    for bad in ("short", "has a space", 12345678, "tøken-with-ü", "tab\tinside"):
        with pytest.raises(ConfigError, match="printable ASCII"):
            Viewer(arch_canal, show_robot=False, token=bad)


def test_the_right_token_grants_and_wrong_ones_are_counted_until_lock_out():
    access = ControlAccess(TOKEN, max_wrong=3)
    for length in range(len(TOKEN)):  # typing the token: every shorter text is free
        assert access.try_token(1, TOKEN[:length]) == AccessStatus(granted=False)
    assert access.try_token(1, "x" * len(TOKEN)) == AccessStatus(granted=False, wrong_tokens=1)
    assert access.try_token(1, TOKEN + "x") == AccessStatus(granted=False, wrong_tokens=2)
    assert access.try_token(1, f"  {TOKEN}\t") == AccessStatus(granted=True, wrong_tokens=2)  # spaces trimmed
    assert access.allows(1) and not access.allows(2)
    for attempt in range(3):
        assert access.try_token(2, f"wrong-token-{attempt}").wrong_tokens == attempt + 1
    assert access.status(2) == AccessStatus(granted=False, wrong_tokens=3, locked=True)
    assert access.try_token(2, TOKEN) == AccessStatus(granted=False, wrong_tokens=3, locked=True)
    assert not access.allows(2) and access.allows(1)  # one page's lock-out leaves the others alone
    access.forget(1)
    assert not access.allows(1) and access.status(1) == AccessStatus(granted=False)
    assert ControlAccess(None).try_token(5, "anything") == AccessStatus(granted=True)
    with pytest.raises(ConfigError, match="max_wrong"):
        ControlAccess(TOKEN, max_wrong=0)


def test_the_prompt_says_what_the_page_may_do():
    waiting = prompt_markdown(AccessStatus(granted=False))
    assert "Watching only" in waiting and "token printed where canalsa was started" in waiting
    assert "Wrong" not in waiting
    assert f"Wrong token (4 of {MAX_WRONG_TOKENS} tries)" in prompt_markdown(AccessStatus(False, 4))
    assert "Locked out" in prompt_markdown(AccessStatus(False, MAX_WRONG_TOKENS, locked=True))
    assert "may control the robot" in prompt_markdown(AccessStatus(granted=True, wrong_tokens=2))


def test_web_input_ignores_the_pages_without_the_token():
    access = ControlAccess(TOKEN)
    web = WebInput(clock=FakeClock(10.0), seat=ControlSeat(access))
    watcher, operator = 3, 4
    web.page_opened(watcher)
    web.page_opened(operator)
    assert not web.intent(10.0).connected  # open pages that may only watch do not count

    def act(client_id):
        web.press("start", client_id=client_id)
        web.hold_direction("right", now=10.0, client_id=client_id)
        web.hold_action("rotate_cw", now=10.0, client_id=client_id)
        web.set_strength(0.5, client_id=client_id)

    act(watcher)
    act(operator)
    ignored = web.intent(10.05)
    assert not ignored.start and ignored.stick == (0.0, 0.0) and not ignored.rotate_cw and web.strength == 1.0

    assert access.try_token(operator, TOKEN).granted
    assert not web.seat.take(watcher)  # without the token a page cannot take control
    assert web.seat.offer(operator)  # what the viewer does once the token is right
    act(watcher)
    assert web.intent(10.05) == Intent.from_actions((0.0, 0.0), (), frozenset(), connected=True)
    act(operator)
    accepted = web.intent(10.05)
    assert accepted.start and accepted.stick == pytest.approx((0.5, 0.0)) and accepted.rotate_cw and accepted.connected

    web.press("stop", client_id=watcher)  # STOP counts from every page, even a watcher
    assert web.intent(10.1).stop
    web.press("stop")  # and from this program (client id None)
    assert web.intent(10.1).stop
    web.page_closed(operator)
    assert not web.intent(10.1).connected  # the watcher alone does not keep a web-driven robot going


def test_one_page_controls_at_a_time_and_a_handover_releases_the_stick():
    web = WebInput(clock=FakeClock(10.0))
    changes = []
    web.seat.on_change(lambda previous, holder: changes.append((previous, holder)))
    for page in (1, 2, 3):
        web.page_opened(page)
    assert web.seat.holder == 1 and changes == [(None, 1)]
    for page in (1, 2, 3):  # each page holds "right"; only the page in control counts
        web.hold_direction("right", now=10.0, client_id=page)
        web.press("home", client_id=page)
    intent = web.intent(10.05)
    assert intent.stick == pytest.approx((1.0, 0.0)) and intent.home  # not summed: one page
    web.hold_direction("forward", now=10.0, client_id=1)
    assert web.seat.take(2) and changes[-1] == (1, 2)  # the explicit handover
    assert web.intent(10.05).stick == (0.0, 0.0)  # page 1's held buttons are released
    web.hold_direction("right", now=10.06, client_id=1)
    web.hold_direction("back", now=10.06, client_id=2)
    assert web.intent(10.1).stick == pytest.approx((0.0, -1.0))
    web.press("stop", client_id=2)
    web.page_closed(2)  # a STOP pending when the page closes is not lost
    closed = web.intent(10.1)
    assert closed.stop and not closed.connected and web.seat.holder is None
    assert not web.seat.offer(3) or web.seat.holder == 3  # a free seat can be offered again
def test_a_started_viewer_with_a_token_gates_the_web_input(arch_canal):
    viewer = Viewer(arch_canal, port=free_port(), show_robot=False, token=TOKEN, clock=FakeClock())
    viewer.start()
    try:
        assert viewer.url == f"http://127.0.0.1:{viewer.server.get_port()}"
        viewer.web_input.press("start", client_id=11)
        assert not viewer.web_intent(100.0).start
        viewer.access.try_token(11, TOKEN)
        viewer.seat.offer(11)  # what the page's prompt does once the token is right
        viewer.web_input.press("start", client_id=11)
        assert viewer.web_intent(100.0).start
        viewer.controls.strength.value = 0.4  # set by this program: allowed
        assert viewer.web_input.strength == pytest.approx(0.4)
    finally:
        viewer.stop()
