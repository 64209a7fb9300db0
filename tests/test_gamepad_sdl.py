"""The gamepad through the real SDL path: SDL virtual joysticks stand in for the pads.

Each virtual pad is attached with ``SDL_JoystickAttachVirtualEx`` as a game-controller-type
joystick with a USB vendor and product (SDL gives it an automatic mapping in which button ``i`` is
``SDL_GameControllerButton i`` and axis ``i`` is ``SDL_GameControllerAxis i``), driven with
``SDL_JoystickSetVirtualAxis/Button`` and unplugged with ``SDL_JoystickDetachVirtual``.
"""

from __future__ import annotations

import ctypes
import warnings

import pytest

with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    sdl2 = pytest.importorskip("sdl2")

from canalsa.devices.gamepad import (  # noqa: E402
    Gamepad,
    list_gamepads,
    sdl_version,
    start_sdl,
    stop_sdl,
    suggest_profile,
)
from canalsa.devices.buttons import BUTTONS, TRIGGER_BUTTONS  # noqa: E402
from canalsa.control.intent import HELD_ACTIONS, PRESS_ACTIONS  # noqa: E402
from canalsa.devices.profile import load_profile, parse_profile  # noqa: E402

XBOX = (0x045E, 0x0B12, b"Test Xbox Series Controller")
ACCESS = (0x054C, 0x0E5F, b"Test Access Controller")
DUALSENSE = (0x054C, 0x0CE6, b"Test DualSense")
OTHER = (0x1234, 0x5678, b"Test Generic Pad")

FULL = 32767
SUBSYSTEMS = sdl2.SDL_INIT_GAMECONTROLLER | sdl2.SDL_INIT_JOYSTICK | sdl2.SDL_INIT_EVENTS


class VirtualPad:
    """One SDL virtual game controller."""

    def __init__(self, vendor: int, product: int, name: bytes):
        desc = sdl2.SDL_VirtualJoystickDesc()
        desc.version = sdl2.SDL_VIRTUAL_JOYSTICK_DESC_VERSION
        desc.type = sdl2.SDL_JOYSTICK_TYPE_GAMECONTROLLER
        desc.naxes = sdl2.SDL_CONTROLLER_AXIS_MAX
        desc.nbuttons = 15  # a .. dpright
        desc.vendor_id, desc.product_id, desc.name = vendor, product, name
        self._name = name
        index = sdl2.SDL_JoystickAttachVirtualEx(ctypes.byref(desc))
        assert index >= 0, sdl2.SDL_GetError()
        self.joystick = sdl2.SDL_JoystickOpen(index)
        assert self.joystick, sdl2.SDL_GetError()
        self.instance_id = sdl2.SDL_JoystickInstanceID(self.joystick)
        self.attached = True
        self.trigger("lefttrigger", 0.0)  # at rest, as on a real pad
        self.trigger("righttrigger", 0.0)

    def button(self, name: str, down: bool) -> None:
        button = sdl2.SDL_GameControllerGetButtonFromString(name.encode())
        assert sdl2.SDL_JoystickSetVirtualButton(self.joystick, button, int(down)) == 0

    def axis(self, name: str, value: int) -> None:
        axis = sdl2.SDL_GameControllerGetAxisFromString(name.encode())
        assert sdl2.SDL_JoystickSetVirtualAxis(self.joystick, axis, value) == 0

    def trigger(self, name: str, level: float) -> None:
        """Set a trigger's travel in [0, 1] (SDL maps the whole joystick axis range onto it)."""
        self.axis(name, round(-32768 + level * 65535))

    def unplug(self) -> None:
        for index in range(sdl2.SDL_NumJoysticks()):
            if sdl2.SDL_JoystickGetDeviceInstanceID(index) == self.instance_id:
                sdl2.SDL_JoystickClose(self.joystick)
                assert sdl2.SDL_JoystickDetachVirtual(index) == 0
                self.attached = False
                return
        raise AssertionError("virtual pad not found")


@pytest.fixture
def pads():
    """Attach virtual pads with ``pads(vendor, product, name)``; SDL is shut down afterwards."""
    start_sdl(sdl2)  # as canalsa starts it: without SDL's signal handlers
    attached: list[VirtualPad] = []

    def attach(vendor: int, product: int, name: bytes) -> VirtualPad:
        pad = VirtualPad(vendor, product, name)
        attached.append(pad)
        return pad

    yield attach
    for pad in attached:
        if pad.attached:
            pad.unplug()
    stop_sdl(sdl2)
    assert sdl2.SDL_WasInit(SUBSYSTEMS) == 0, "a Gamepad was left open"


def _active(intent) -> set[str]:
    return {n for n in PRESS_ACTIONS + HELD_ACTIONS if getattr(intent, n)}


def test_sdl_is_recent_enough_for_the_access_controller():
    assert sdl_version() >= (2, 30, 0)


def test_profile_button_names_are_sdls_own():
    buttons = [sdl2.SDL_GameControllerGetButtonFromString(n.encode()) for n in BUTTONS]
    assert sorted(buttons) == list(range(len(BUTTONS)))
    axes = [sdl2.SDL_GameControllerGetAxisFromString(n.encode()) for n in TRIGGER_BUTTONS]
    assert axes == [sdl2.SDL_CONTROLLER_AXIS_TRIGGERLEFT, sdl2.SDL_CONTROLLER_AXIS_TRIGGERRIGHT]


def test_pads_are_identified_by_vendor_product_and_type(pads):
    pads(*XBOX)
    pads(*ACCESS)
    pads(*DUALSENSE)
    pads(*OTHER)
    infos = {info.name: info for info in list_gamepads()}
    xbox, access = infos["Test Xbox Series Controller"], infos["Test Access Controller"]
    assert (xbox.vendor, xbox.product, xbox.kind) == (0x045E, 0x0B12, "XBOXONE")
    assert (access.vendor, access.product, access.kind) == (0x054C, 0x0E5F, "PS5")
    assert len(xbox.guid) == 32 and xbox.guid != access.guid
    assert [suggest_profile(infos[n.decode()]) for n in (XBOX[2], ACCESS[2], DUALSENSE[2], OTHER[2])] == [
        "xbox", "ps5_access", "dualsense", "generic",
    ]


@pytest.mark.parametrize("profile_name, pad", [("xbox", XBOX), ("dualsense", DUALSENSE), ("ps5_access", ACCESS)])
def test_every_press_binding_fires_its_action_once_per_press(pads, profile_name, pad):
    profile = load_profile(profile_name)
    virtual = pads(*pad)
    with Gamepad(profile) as gamepad:
        assert gamepad.connected and gamepad.info.name == pad[2].decode()
        gamepad.poll(0.0)
        for binding in profile.buttons:
            if binding.mode != "press":
                continue
            virtual.button(binding.button, True)
            assert _active(gamepad.poll(1.0)) == {binding.action}, binding
            assert _active(gamepad.poll(1.1)) == set(), "held button fired again"
            virtual.button(binding.button, False)
            assert _active(gamepad.poll(1.2)) == set()


def test_start_is_start_and_stop_is_a_separate_button(pads):
    """GeoSACS started with Back and stopped with Start; ours starts with Start (Menu)."""
    profile = load_profile("xbox")
    assert profile.buttons_for("start") == ("start",)
    assert profile.buttons_for("stop") == ("b",)
    virtual = pads(*XBOX)
    with Gamepad(profile) as gamepad:
        virtual.button("start", True)
        intent = gamepad.poll(0.0)
        assert intent.start and not intent.stop


def test_a_press_and_release_between_two_polls_still_counts(pads):
    virtual = pads(*XBOX)
    with Gamepad(load_profile("xbox")) as gamepad:
        gamepad.poll(0.0)
        virtual.button("b", True)
        sdl2.SDL_PumpEvents()
        virtual.button("b", False)
        sdl2.SDL_PumpEvents()
        assert _active(gamepad.poll(0.1)) == {"stop"}


def test_hold_mode_rotates_only_while_held(pads):
    virtual = pads(*XBOX)
    with Gamepad(load_profile("xbox")) as gamepad:
        virtual.button("leftshoulder", True)
        assert [gamepad.poll(t).rotate_ccw for t in (0.0, 0.1, 0.2)] == [True, True, True]
        virtual.button("leftshoulder", False)
        assert not gamepad.poll(0.3).rotate_ccw


def test_toggle_mode_rotates_from_one_press_to_the_next(pads):
    profile = load_profile("ps5_access")
    assert profile.binding("rightshoulder").mode == "toggle"
    virtual = pads(*ACCESS)
    with Gamepad(profile) as gamepad:
        virtual.button("rightshoulder", True)
        sdl2.SDL_PumpEvents()
        virtual.button("rightshoulder", False)
        assert [gamepad.poll(t).rotate_cw for t in (0.0, 0.1, 0.2)] == [True, True, True]
        virtual.button("rightshoulder", True)
        assert not gamepad.poll(0.3).rotate_cw
        virtual.button("rightshoulder", False)
        assert not gamepad.poll(0.4).rotate_cw


def test_stick_has_deadzone_curve_and_forward_is_positive(pads):
    profile = load_profile("ps5_access")  # quadratic curve, deadzone 0.15
    virtual = pads(*ACCESS)
    with Gamepad(profile) as gamepad:
        virtual.axis("leftx", int(0.1 * FULL))
        virtual.axis("lefty", int(-0.05 * FULL))
        assert gamepad.poll(0.0).stick == (0.0, 0.0)
        virtual.axis("leftx", 0)
        virtual.axis("lefty", -FULL)  # SDL: pushed away from the user = negative y
        jx, jy = gamepad.poll(0.1).stick
        assert jx == 0.0 and jy == pytest.approx(1.0)
        virtual.axis("lefty", int(-0.575 * FULL))  # half-way between deadzone and full
        jx, jy = gamepad.poll(0.2).stick
        assert jy == pytest.approx(0.5**2, abs=1e-3)
        virtual.axis("leftx", FULL)
        virtual.axis("lefty", 0)
        intent = gamepad.poll(0.3)
        assert intent.stick == (pytest.approx(1.0), 0.0) and intent.stick_age == 0.0


def test_right_stick_and_inverted_axes_come_from_the_profile(pads):
    profile = parse_profile(
        '[stick]\nside = "right"\ndeadzone = 0.0\ninvert_x = true\n[buttons]\nstart = "start"\nb = "stop"\n'
    )
    virtual = pads(*OTHER)
    with Gamepad(profile) as gamepad:
        virtual.axis("leftx", FULL)  # the left stick is ignored
        virtual.axis("rightx", FULL // 2)
        virtual.axis("righty", FULL // 2)  # pulled towards the user
        jx, jy = gamepad.poll(0.0).stick
        assert jx == pytest.approx(-0.5, abs=1e-4) and jy == pytest.approx(-0.5, abs=1e-4)


def test_a_trigger_can_be_a_button(pads):
    profile = parse_profile('[buttons]\nstart = "start"\nrt = "stop"\nlt = { action = "rotate_ccw" }\n')
    virtual = pads(*XBOX)
    with Gamepad(profile) as gamepad:
        virtual.trigger("righttrigger", 0.4)
        assert not gamepad.poll(0.0).stop
        virtual.trigger("righttrigger", 1.0)
        assert gamepad.poll(0.1).stop
        virtual.trigger("righttrigger", 0.4)  # between the release and press levels: still down
        virtual.trigger("lefttrigger", 0.8)
        intent = gamepad.poll(0.2)
        assert not intent.stop and intent.rotate_ccw
        virtual.trigger("righttrigger", 0.9)
        assert not gamepad.poll(0.3).stop, "never released, so not pressed again"
        virtual.trigger("righttrigger", 0.1)
        virtual.trigger("lefttrigger", 0.1)
        intent = gamepad.poll(0.4)
        assert not intent.stop and not intent.rotate_ccw
        virtual.trigger("righttrigger", 0.9)
        assert gamepad.poll(0.5).stop


def test_unplugging_reports_disconnected_and_replugging_is_picked_up_by_guid(pads):
    virtual = pads(*XBOX)
    with Gamepad(load_profile("xbox")) as gamepad:
        guid = gamepad.info.guid
        virtual.button("leftshoulder", True)
        virtual.axis("leftx", FULL)
        intent = gamepad.poll(0.0)
        assert intent.connected and intent.rotate_ccw and intent.stick[0] > 0.9
        virtual.unplug()
        intent = gamepad.poll(0.1)
        assert not intent.connected and intent.stick == (0.0, 0.0) and _active(intent) == set()
        assert not gamepad.connected
        other = pads(*OTHER)  # a different pad is not taken in its place
        other.button("start", True)
        intent = gamepad.poll(0.2)
        assert not intent.connected and not intent.start
        again = pads(*XBOX)
        intent = gamepad.poll(0.3)
        assert intent.connected and gamepad.info.guid == guid
        assert _active(intent) == set(), "buttons held before the unplug must not stay held"
        again.button("b", True)
        assert gamepad.poll(0.4).stop
        other.button("b", True)  # events of the other pad are ignored
        again.button("b", False)
        assert not gamepad.poll(0.5).stop


def test_a_stop_pressed_just_before_the_unplug_still_counts(pads):
    virtual = pads(*XBOX)
    with Gamepad(load_profile("xbox")) as gamepad:
        gamepad.poll(0.0)
        virtual.button("b", True)
        sdl2.SDL_PumpEvents()
        virtual.unplug()
        intent = gamepad.poll(0.1)
        assert not intent.connected and intent.stop


def test_a_pad_plugged_in_after_start_is_found(pads):
    with Gamepad(load_profile("dualsense")) as gamepad:
        assert not gamepad.poll(0.0).connected
        virtual = pads(*DUALSENSE)
        assert gamepad.poll(0.1).connected
        virtual.button("start", True)  # Options
        assert gamepad.poll(0.2).start


@pytest.mark.parametrize("by", ["name", "guid"])
def test_the_pad_can_be_chosen_by_name_or_guid(pads, by):
    first = pads(*XBOX)
    second = pads(*ACCESS)
    guid = next(i.guid for i in list_gamepads() if i.name == ACCESS[2].decode())
    device = "access controller" if by == "name" else guid.upper()
    with Gamepad(load_profile("ps5_access"), device=device) as gamepad:
        assert gamepad.info.guid == guid
        first.button("b", True)
        assert not gamepad.poll(0.0).stop
        second.button("b", True)
        assert gamepad.poll(0.1).stop


# --------------------------------------------------------------------------------- signals
PROBING = """
import sys
sys.path.insert(0, {tests!r})
from test_gamepad_sdl import XBOX, VirtualPad, sdl2
from canalsa.devices import Gamepad, list_gamepads, load_profile
if {with_pad!r}:
    gamepad = Gamepad(load_profile("xbox"))  # starts SDL: the virtual pad needs it
    VirtualPad(*XBOX)
    print("probing", flush=True)
    while True:
        gamepad.poll(0.0)
        list_gamepads()
else:
    print("probing", flush=True)
    while True:
        list_gamepads()
"""


@pytest.mark.parametrize("with_pad", [False, True], ids=["probing", "polling-a-pad"])
def test_sigterm_during_pad_probing_is_not_swallowed_by_sdl(with_pad):
    """SDL installs its own SIGTERM handler (which only queues SDL_QUIT) unless told not to."""
    import signal
    import subprocess
    import sys
    from pathlib import Path

    code = PROBING.format(tests=str(Path(__file__).parent), with_pad=with_pad)
    child = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline() == "probing\n", child.stderr.read()
        child.send_signal(signal.SIGTERM)  # Python has no SIGTERM handler: the default ends it
        try:
            child.wait(timeout=60.0)
        except subprocess.TimeoutExpired:
            pass
        assert child.poll() == -signal.SIGTERM, "SIGTERM was swallowed while SDL probed the pads"
    finally:
        if child.poll() is None:
            child.kill()
        child.communicate()
