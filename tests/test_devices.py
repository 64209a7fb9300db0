"""Profiles, stick shaping, keyboard, scripted input and cheat sheets (no SDL needed)."""

from __future__ import annotations

import io
import math
import os
import termios

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from matplotlib.image import imread

from canalsa.control.controller_config import ControllerConfig
from canalsa.control.intent import HELD_ACTIONS, PRESS_ACTIONS, Intent
from canalsa.devices import (
    ButtonActions,
    ButtonBinding,
    KeyboardInput,
    ScriptedInput,
    ScriptRecorder,
    ScriptStep,
    SpeedLimits,
    StickSettings,
    TerminalKeyboard,
    apply_speed_limits,
    bundled_profiles,
    keyboard_help,
    load_profile,
    parse_profile,
    parse_script,
    render_cheat_sheet,
    shape_stick,
)
from canalsa.devices.keyboard import ACTION_KEYS, TerminalKeyDecoder
from canalsa.devices.buttons import BUTTONS, BUTTON_ALIASES, TRIGGER_BUTTONS
from canalsa.errors import CanalsaError, ConfigError

MINIMAL = '[buttons]\nstart = "start"\nb = "stop"\n'


def _active(intent: Intent) -> set[str]:
    return {n for n in PRESS_ACTIONS + HELD_ACTIONS if getattr(intent, n)}


# -- profiles ---------------------------------------------------------------------------------


def test_bundled_profiles_load_and_have_the_papers_buttons():
    assert bundled_profiles() == ("dualsense", "generic", "ps5_access", "xbox")
    for name in bundled_profiles():
        profile = load_profile(name)
        actions = {b.action for b in profile.buttons}
        assert {"start", "stop", "reverse", "gripper_toggle"} <= actions, name
        assert {"pause_toggle", "speed_up", "speed_down", "rotate_cw", "rotate_ccw", "home"} <= actions, name
        assert profile.buttons_for("start") == ("start",), "Start starts (GeoSACS had Back)"
        assert profile.binding("back") is None, "a GeoSACS habit of pressing Back must do nothing"
        assert "start" not in profile.buttons_for("stop")
        assert profile.stick.deadzone >= 0.15
        assert profile.source == f"bundled:{name}"


def test_defaults_of_a_minimal_profile():
    profile = parse_profile(MINIMAL, "mine.toml")
    assert profile.name == "mine" and profile.layout == "generic"
    assert (profile.stick.side, profile.stick.deadzone, profile.stick.exponent) == ("left", 0.15, 1.0)
    assert profile.speeds == SpeedLimits(0.10, 0.033)
    assert profile.binding("b") == ButtonBinding("b", "stop", "press")


def test_aliases_name_the_sdl_buttons_and_held_actions_default_to_hold():
    profile = parse_profile(
        '[buttons]\noptions = "start"\ncircle = "stop"\nl1 = "rotate_ccw"\nr2 = { action = "rotate_cw", mode = "toggle" }\n'
    )
    assert [(b.button, b.action, b.mode) for b in profile.buttons] == [
        ("start", "start", "press"),
        ("b", "stop", "press"),
        ("leftshoulder", "rotate_ccw", "hold"),
        ("righttrigger", "rotate_cw", "toggle"),
    ]
    assert set(BUTTON_ALIASES.values()) <= set(BUTTONS + TRIGGER_BUTTONS)


def test_a_user_profile_loads_from_a_path(tmp_path):
    path = tmp_path / "my_chair.toml"
    path.write_text('name = "My chair"\n[stick]\ncurve = 1.5\ninvert_y = true\n[speeds]\nmax_progress_speed = 0.04\n' + MINIMAL)
    profile = load_profile(path)
    assert profile.name == "My chair" and profile.stick.exponent == 1.5 and profile.stick.invert_y
    assert profile.source == str(path)


BAD_PROFILES = [
    # (text, line, words in the message)
    ('[stick]\ndeadzone = 0.1\ncurve = "wobbly"\n' + MINIMAL, 3, "curve"),
    ('[stick]\n\ndeadzone = 1.5\n' + MINIMAL, 3, "outside"),
    ('[stick]\nside = "middle"\n' + MINIMAL, 2, "middle"),
    ('[speeds]\nmax_progress_speed = 0\n' + MINIMAL, 2, "outside"),
    ('[speeds]\ncorrection_speed = 2.0\n' + MINIMAL, 2, "outside"),
    ('[speeds]\nmax_speed = 0.1\n' + MINIMAL, 2, "unknown setting"),
    (MINIMAL + 'zz = "home"\n', 4, "unknown button 'zz'"),
    (MINIMAL + 'y = "dance"\n', 4, "unknown action 'dance'"),
    (MINIMAL + 'y = { action = "start", mode = "toggle" }\n', 4, "does not apply"),
    (MINIMAL + 'y = { action = "rotate_cw", mode = "sometimes" }\n', 4, "sometimes"),
    (MINIMAL + 'y = { action = "rotate_cw", speed = 3 }\n', 4, "unknown setting 'speed'"),
    (MINIMAL + 'east = "home"\n', 4, "same button as 'b'"),
    (MINIMAL + "y = 3\n", 4, "expected an action name"),
    ('[buttons]\nstart = "start"\n', 1, "no button is bound to 'stop'"),
    ('colour = "red"\n' + MINIMAL, 1, "unknown setting 'colour'"),
    ('name = "x"\nlayout = "psx"\n' + MINIMAL, 2, "'psx' is not one of"),
    ('name = "x"\nstick = 3\n' + MINIMAL, 2, "expected a table [stick]"),
    ('[stick]\ninvert_x = "yes"\n' + MINIMAL, 2, "true or false"),
    ('[stick]\ndeadzone = 0.2\ndeadzone = 0.3\n' + MINIMAL, 3, "not valid TOML"),
    ('[buttons]\nstart = "start\nb = "stop"\n', 2, "not valid TOML"),
]


@pytest.mark.parametrize("text, line, words", BAD_PROFILES)
def test_profile_errors_name_the_file_and_line(text, line, words):
    with pytest.raises(ConfigError) as error:
        parse_profile(text, "user.toml")
    assert error.value.where == f"user.toml:{line}"
    assert words in str(error.value)


def test_unknown_profile_name_lists_the_bundled_ones(tmp_path):
    with pytest.raises(ConfigError, match="xbox"):
        load_profile("playstation9")
    with pytest.raises(ConfigError, match="no such profile file"):
        load_profile(tmp_path / "missing.toml")


def test_speed_limits_cap_the_levels_and_set_the_correction_speed():
    config = ControllerConfig()  # levels 0.03 ... 0.1, initial level 2
    slow = apply_speed_limits(config, SpeedLimits(max_progress_speed=0.05, correction_speed=0.02))
    assert slow.speed_levels == (0.03, 0.045, 0.05) and slow.initial_speed_level == 2
    assert slow.correction_speed == 0.02
    very_slow = apply_speed_limits(config, SpeedLimits(0.02, 0.01))
    assert very_slow.speed_levels == (0.02,) and very_slow.initial_speed_level == 0
    fast = apply_speed_limits(config, SpeedLimits(0.15, 0.04))
    assert fast.speed_levels == (0.03, 0.045, 0.06, 0.08, 0.1, 0.15)


# -- stick shaping ----------------------------------------------------------------------------

unit = st.floats(-1.0, 1.0)


@settings(max_examples=200, deadline=None)
@given(x=unit, y=unit, deadzone=st.floats(0.0, 0.9), exponent=st.floats(0.2, 5.0))
@example(x=3e-66, y=3e-66, deadzone=0.0, exponent=4.9)  # a subnormal output: came out at 45.005 degrees
@example(x=5e-324, y=5e-324, deadzone=0.0, exponent=0.5)  # a subnormal reading: its length rounds to 5e-324
@example(x=1e-308, y=0.5, deadzone=0.0, exponent=5.0)  # a normal output with one subnormal component
def test_shaping_keeps_direction_stays_in_the_unit_disk_and_zeroes_the_deadzone(x, y, deadzone, exponent):
    jx, jy = shape_stick(x, y, deadzone, exponent)
    magnitude = math.hypot(x, y)
    out = math.hypot(jx, jy)
    assert math.isfinite(out) and out <= 1.0 + 1e-12
    if magnitude <= deadzone:
        assert (jx, jy) == (0.0, 0.0)
    elif out > 0:
        assert jx / out == pytest.approx(x / magnitude, abs=1e-9)  # same direction
        assert jy / out == pytest.approx(y / magnitude, abs=1e-9)
        expected = ((min(magnitude, 1.0) - deadzone) / (1.0 - deadzone)) ** exponent
        assert out == pytest.approx(expected, rel=1e-9, abs=1e-12)


@settings(max_examples=100, deadline=None)
@given(angle=st.floats(0, 2 * math.pi), deadzone=st.floats(0.0, 0.9), exponent=st.floats(0.2, 5.0))
def test_shaping_is_monotone_and_continuous_at_the_deadzone(angle, deadzone, exponent):
    radii = np.linspace(0.0, 1.0, 101)
    outs = [math.hypot(*shape_stick(r * math.cos(angle), r * math.sin(angle), deadzone, exponent)) for r in radii]
    assert all(b >= a for a, b in zip(outs, outs[1:]))
    assert outs[-1] == pytest.approx(1.0)
    near = [math.hypot(*shape_stick(deadzone + eps, 0.0, deadzone, exponent)) for eps in (1e-4, 1e-8, 1e-12)]
    assert near[0] > near[1] > near[2] and near[2] < 0.01  # tends to 0 at the deadzone's edge


def test_shaping_rejects_non_finite_readings():
    assert shape_stick(math.nan, 0.5, 0.1, 1.0) == (0.0, 0.0)
    assert shape_stick(math.inf, 0.0, 0.1, 1.0) == (0.0, 0.0)


def test_readings_and_outputs_too_small_to_carry_a_direction_are_zero():
    assert shape_stick(5e-324, 5e-324, 0.0, 1.0) == (0.0, 0.0)
    assert shape_stick(3e-66, 3e-66, 0.0, 4.9) == (0.0, 0.0)  # 3e-321 out: subnormal
    jx, jy = shape_stick(3e-60, 3e-60, 0.0, 4.9)  # 7e-292 out: normal, exactly 45 degrees
    assert jx == jy > 0.0


@pytest.mark.parametrize("deadzone, exponent", [(1.0, 1.0), (-0.1, 1.0), (math.nan, 1.0), (0.5, 0.0), (0.5, -1.0)])
def test_shaping_refuses_a_deadzone_or_exponent_it_cannot_use(deadzone, exponent):
    with pytest.raises(ConfigError, match="cannot shape a stick"):
        shape_stick(0.99, 0.0, deadzone, exponent)


@pytest.mark.parametrize(
    "settings_, message",
    [
        ({"deadzone": 1.0}, "deadzone = 1.0 is out of range"),
        ({"deadzone": -0.01}, "deadzone"),
        ({"deadzone": math.nan}, "deadzone"),
        ({"deadzone": True}, "deadzone"),
        ({"exponent": 0.0}, "exponent = 0.0 is out of range"),
        ({"exponent": 6.0}, "exponent"),
        ({"exponent": math.inf}, "exponent"),
        ({"side": "middle"}, "not a stick"),
        ({"invert_x": "yes"}, "invert_x"),
    ],
)
def test_stick_settings_refuse_values_out_of_range(settings_, message):
    with pytest.raises(ConfigError, match=message):
        StickSettings(**settings_)
    assert StickSettings(deadzone=0.9, exponent=5.0).deadzone == 0.9  # the ends of the ranges are fine


def test_profile_shape_applies_inversion_before_the_curve():
    profile = parse_profile('[stick]\ndeadzone = 0.0\ncurve = "cubic"\ninvert_x = true\n' + MINIMAL)
    assert profile.shape(0.5, 0.0) == (pytest.approx(-0.125), 0.0)


# -- button bookkeeping -----------------------------------------------------------------------


def test_button_actions_press_hold_and_toggle():
    actions = ButtonActions()
    start = ButtonBinding("start", "start")
    hold = ButtonBinding("lb", "rotate_ccw", "hold")
    toggle = ButtonBinding("rb", "rotate_cw", "toggle")
    actions.button_down("start", start)
    actions.button_down("start", start)  # already down: no second press
    actions.button_down("lb", hold)
    actions.button_down("rb", toggle)
    actions.button_up("rb")
    assert actions.take() == (("start",), frozenset({"rotate_ccw", "rotate_cw"}))
    actions.button_up("lb")
    assert actions.take() == ((), frozenset({"rotate_cw"}))
    actions.button_down("rb", toggle)
    assert actions.take() == ((), frozenset())
    actions.button_down("lb", hold)
    actions.button_down("rb", toggle)
    actions.button_up("start")
    actions.button_down("start", start)
    actions.release_all()  # unplugged: holds and toggles end, the last press still counts
    assert actions.take() == (("start",), frozenset())


# -- keyboard ---------------------------------------------------------------------------------


def test_terminal_bytes_decode_to_key_names_across_reads():
    decoder = TerminalKeyDecoder()
    assert decoder.feed(b"W \r+\x1b[A\x1bOD") == ["w", " ", "Enter", "+", "ArrowUp", "ArrowLeft"]
    assert decoder.feed(b"\x1b[") == []  # incomplete arrow: kept
    assert decoder.feed(b"Cg\x1b[1;5B\x1bx") == ["ArrowRight", "g", "ArrowDown", "x"]


def test_keys_cover_every_action_and_the_help_lists_them():
    assert set(ACTION_KEYS.values()) == set(PRESS_ACTIONS + HELD_ACTIONS)
    help_text = dict(keyboard_help())
    assert help_text["Space"] == "STOP" and help_text["Enter"] == "start / resume"
    assert "W / ↑" in help_text


def test_a_key_holds_the_stick_for_the_hold_time_and_repeats_extend_it():
    keys = KeyboardInput(hold_time=0.3)
    keys.press("d", 0.0)
    assert keys.poll(0.1).stick == (1.0, 0.0)
    keys.press("d", 0.25)  # the terminal repeats the held key
    assert keys.poll(0.5).stick == (1.0, 0.0)
    assert keys.poll(0.56).stick == (0.0, 0.0)
    keys.press("ArrowUp", 1.0)
    keys.press("ArrowRight", 1.0)
    jx, jy = keys.poll(1.1).stick
    assert jx == pytest.approx(math.sqrt(0.5)) and jy == pytest.approx(math.sqrt(0.5))
    keys.press("w", 2.0)
    keys.press("s", 2.0)
    assert keys.poll(2.1).stick == (0.0, 0.0)


def test_release_ends_a_hold_at_once():
    keys = KeyboardInput()
    keys.press("q", 0.0)
    assert keys.poll(0.1).rotate_ccw
    keys.release("q")
    assert not keys.poll(0.15).rotate_ccw


def test_actions_fire_once_and_toggle_repeats_are_ignored():
    keys = KeyboardInput(repeat_window=0.6)
    keys.press("Enter", 0.0)
    assert _active(keys.poll(0.0)) == {"start"}
    assert _active(keys.poll(0.1)) == set()
    for t in (1.0, 1.5, 1.53, 1.56):  # G held: first event, then terminal repeats
        keys.press("g", t)
    assert _active(keys.poll(1.6)) == {"gripper_toggle"}
    keys.press("g", 2.5)  # a new press after a pause
    assert _active(keys.poll(2.5)) == {"gripper_toggle"}
    for t in (3.0, 3.03, 3.06):  # Space repeats still stop every time: stop is never ignored
        keys.press(" ", t)
        assert _active(keys.poll(t)) == {"stop"}
    keys.press("+", 4.0)
    keys.press("+", 4.03)
    assert _active(keys.poll(4.05)) == {"speed_up"}
    keys.press("x", 5.0)  # not in the table
    assert _active(keys.poll(5.0)) == set() and keys.poll(5.0).connected


def test_terminal_keyboard_reads_a_real_pty_without_blocking_and_restores_it():
    master, slave = os.openpty()
    try:
        before = termios.tcgetattr(slave)
        with TerminalKeyboard(fd=slave) as terminal:
            local_flags = termios.tcgetattr(slave)[3]
            assert not local_flags & (termios.ICANON | termios.ECHO) and local_flags & termios.ISIG
            assert _active(terminal.poll(0.0)) == set()  # nothing typed: returns at once
            os.write(master, b"\rd")
            intent = terminal.poll(0.1)
            assert intent.start and intent.stick == (1.0, 0.0)
            os.write(master, b"\x1b[D")
            assert terminal.poll(0.2).stick == (0.0, 0.0)  # left cancels the held right
        assert termios.tcgetattr(slave) == before
    finally:
        os.close(master)
        os.close(slave)


def test_terminal_keyboard_refuses_a_non_terminal(tmp_path):
    with open(tmp_path / "not_a_tty", "w") as handle:
        with pytest.raises(ConfigError, match="standard input is not a terminal"):
            TerminalKeyboard(fd=handle.fileno())


# -- scripted input ---------------------------------------------------------------------------

SCRIPT = """\
# start, correct right, release and close the gripper, rotate, unplug
{"t": 0.0, "press": ["start"]}
{"t": 1.0, "stick": [0.5, 0]}

{"t": 2.0, "stick": [0, 0], "press": ["gripper_toggle", "speed_up"]}
{"t": 2.5, "hold": ["rotate_cw"]}
{"t": 3.0, "hold": []}
{"t": 4.0, "connected": false}
{"t": 5.0, "connected": true, "press": ["reverse"]}
"""


def test_a_script_replays_timed_steps_from_the_first_poll(tmp_path):
    path = tmp_path / "run.jsonl"
    path.write_text(SCRIPT)
    script = ScriptedInput(path)
    assert script.duration == 5.0 and not script.finished
    t0 = 100.0  # any clock: the first poll is the script's t = 0
    seen = {t: script.poll(t0 + t) for t in (0.0, 0.5, 1.0, 1.9, 2.2, 2.6, 3.1, 4.5, 5.0)}
    assert _active(seen[0.0]) == {"start"} and _active(seen[0.5]) == set()
    assert seen[1.0].stick == (0.5, 0.0) and seen[1.9].stick == (0.5, 0.0)
    assert seen[2.2].stick == (0.0, 0.0) and _active(seen[2.2]) == {"gripper_toggle", "speed_up"}
    assert _active(seen[2.6]) == {"rotate_cw"} and _active(seen[3.1]) == set()
    assert not seen[4.5].connected and seen[5.0].connected and seen[5.0].reverse
    assert script.finished


def test_presses_between_two_polls_are_not_lost():
    script = ScriptedInput([ScriptStep(0.1, press=("start",)), ScriptStep(0.2, press=("stop",))], t0=0.0)
    assert _active(script.poll(0.5)) == {"start", "stop"}


SCRIPT_ERRORS = [
    ('{"t": 1.0}\n{"t": 0.5}\n', 2, "goes back"),
    ('{"t": 0}\n\n{"t": 1, "stick": [2, 0]}\n', 3, "stick"),
    ('{"t": 0, "press": ["rotate_cw"]}\n', 1, "unknown action 'rotate_cw'"),
    ('{"t": 0, "hold": ["start"]}\n', 1, "unknown action 'start'"),
    ('{"t": 0, "jump": true}\n', 1, "unknown key"),
    ('{"stick": [0, 0]}\n', 1, "no time"),
    ('# comment\n{"t": -1}\n', 2, "number >= 0"),
    ('{"t": 0, "press": "start"}\n', 1, "not a list"),
    ('{"t": 0, "connected": 1}\n', 1, "true or false"),
    ('{"t": 0,}\n', 1, "not valid JSON"),
    ("[1, 2]\n", 1, "JSON object"),
    ('{"t": 0}\n{"t": 1, "stick": [1' + "0" * 400 + ', 0]}\n', 2, "stick jx = an integer of 401 digits is too large"),
    ('{"t": 1' + "0" * 400 + "}\n", 1, "an integer of 401 digits is not a finite number"),
    ('{"t": 0, "stick": [0.5, NaN]}\n', 1, "stick jy = nan is not finite"),
    ('{"t": 0, "stick": [Infinity, 0]}\n', 1, "stick jx = inf is not finite"),
    ('{"t": NaN}\n', 1, "not a finite number"),
    ('{"t": 0}\n{"t": 2, "stick": [5, 0]}\n', 2, "stick jx = 5 is beyond full deflection"),
    ('{"t": 0, "stick": [true, 0]}\n', 1, "stick jx = True is not a number"),
    ('{"t": 0, "stick": ["0.5", 0]}\n', 1, "is not a number"),
    ('{"t": 0, "stick": [0.5]}\n', 1, "is not a list of two numbers"),
    ('{"t": 0, "press": [0.5]}\n', 1, "unknown action 0.5"),
    ('{"t": 0, "press": [["start"]]}\n', 1, "unknown action"),
    ('{"t": 0, "connected": 0.5}\n', 1, "true or false"),
    ("[" * 100_000 + "]" * 100_000 + "\n", 1, "not a usable JSON line"),
]


@pytest.mark.parametrize("text, line, words", SCRIPT_ERRORS)
def test_script_errors_name_the_line(text, line, words):
    with pytest.raises(ConfigError) as error:
        parse_script(text, "run.jsonl")
    assert error.value.where == f"run.jsonl:{line}"
    assert words in str(error.value)


def test_a_bad_script_is_one_line_from_the_command_line_before_the_robot_starts(tmp_path):
    from canalsa.cli import main

    script = tmp_path / "bad.jsonl"
    script.write_text('{"t": 0, "press": ["start"]}\n{"t": 1, "stick": [1' + "0" * 400 + ", 0]}\n")
    canal = tmp_path / "canal.npz"
    from canalsa.core.build import canal_from_directrix

    from conftest import arch_points

    canal_from_directrix(arch_points(), 0.03).save(canal)
    out = tmp_path / "out"
    argv = ["run", str(canal), "--headless", "--input", f"script:{script}", "--output", str(out)]
    assert main(argv) == 1
    assert not out.exists(), "nothing ran"


@pytest.mark.parametrize(
    "step", [ScriptStep(0.0, stick=(5.0, 0.0)), ScriptStep(math.nan), ScriptStep(0.0, press=("jump",)), ScriptStep(0.0, connected=0.5)]
)
def test_steps_built_in_code_are_checked_when_the_input_is_made(step):
    with pytest.raises(ConfigError, match="ScriptedInput step 1"):
        ScriptedInput([ScriptStep(0.0), step])


def test_an_empty_or_missing_script_is_an_error(tmp_path):
    with pytest.raises(ConfigError, match="no steps"):
        parse_script("# nothing\n\n")
    with pytest.raises(ConfigError, match="no such input script"):
        ScriptedInput(tmp_path / "missing.jsonl")


def test_recording_then_replaying_gives_the_same_intents():
    keys = KeyboardInput(hold_time=0.3)
    events = {0.0: "Enter", 0.5: "d", 0.6: "d", 1.2: "q", 1.6: "g", 2.0: " "}
    times = [round(0.05 * i, 2) for i in range(50)]
    recorded = []
    stream = io.StringIO()
    recorder = ScriptRecorder(stream)
    for t in times:
        if t in events:
            keys.press(events[t], 10.0 + t)
        intent = keys.poll(10.0 + t)
        recorded.append(intent)
        recorder.record(10.0 + t, intent)
    replay = ScriptedInput(parse_script(stream.getvalue()))
    assert [replay.poll(t) for t in times] == recorded
    assert sum(i.stick != (0.0, 0.0) for i in recorded) > 0 and sum(i.rotate_ccw for i in recorded) > 0


# -- cheat sheet ------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["xbox", "ps5_access"])
def test_cheat_sheet_png_is_a4_and_shows_the_stop_button_in_red(tmp_path, name):
    path = render_cheat_sheet(load_profile(name), tmp_path / f"{name}.png")
    image = imread(path)
    assert image.shape[0] == pytest.approx(1240, abs=2) and image.shape[1] == pytest.approx(1754, abs=2)
    red = (image[..., 0] > 0.8) & (image[..., 1] < 0.25) & (image[..., 2] < 0.25)
    green = (image[..., 0] < 0.3) & (image[..., 1] > 0.55) & (image[..., 2] < 0.3)
    assert red.sum() > 300 and green.sum() > 300  # the STOP and START buttons are filled


def test_cheat_sheet_pdf_and_unsupported_formats(tmp_path):
    path = render_cheat_sheet(load_profile("dualsense"), tmp_path / "sheet.pdf")
    assert path.read_bytes().startswith(b"%PDF")
    buffer = io.BytesIO()
    assert render_cheat_sheet(load_profile("generic"), buffer, format="png") is None
    assert buffer.getvalue().startswith(b"\x89PNG")
    with pytest.raises(ConfigError, match="cannot write"):
        render_cheat_sheet(load_profile("xbox"), tmp_path / "sheet.bmp")


# ------------------------------------------------------------------------------ Intent checks
BAD_INTENTS = [
    (dict(speed_up=0.5), TypeError, "speed_up = 0.5 is not a bool"),
    (dict(start="yes"), TypeError, "start = 'yes' is not a bool"),
    (dict(connected=1), TypeError, "connected = 1 is not a bool"),
    (dict(rotate_cw=math.nan), TypeError, "rotate_cw = nan is not a bool"),
    (dict(stick=(10**400, 0.0)), ValueError, "an integer of 401 digits is too large"),
    (dict(stick=(math.nan, 0.0)), ValueError, "jx = nan is not finite"),
    (dict(stick=(0.0, -math.inf)), ValueError, "jy = -inf is not finite"),
    (dict(stick=(5.0, 0.0)), ValueError, "jx = 5.0 is beyond full deflection"),
    (dict(stick=(0.0, -1.01)), ValueError, "jy = -1.01 is beyond full deflection"),
    (dict(stick="left"), TypeError, "is not a pair of numbers"),
    (dict(stick=None), TypeError, "is not a pair of numbers"),
    (dict(stick=(1.0, 2.0, 3.0)), TypeError, "is not a pair of numbers"),
    (dict(stick=(True, 0.0)), TypeError, "jx = True is not a number"),
    (dict(stick=("0.5", 0.0)), TypeError, "jx = '0.5' is not a number"),
    (dict(stick_age=math.nan), ValueError, "stick_age = nan is not finite"),
    (dict(stick_age=math.inf), ValueError, "stick_age = inf is not finite"),
    (dict(stick_age=-0.1), ValueError, "stick_age = -0.1 s is negative"),
    (dict(stick_age=None), TypeError, "stick_age = None is not a number"),
]


@pytest.mark.parametrize("values, kind, words", BAD_INTENTS, ids=[w for *_, w in BAD_INTENTS])
def test_a_bad_intent_is_refused_at_construction_with_a_clear_error(values, kind, words):
    with pytest.raises(kind) as error:
        Intent(**values)
    assert words in str(error.value) and str(error.value).startswith("Intent: ")
    assert isinstance(error.value, CanalsaError)


def test_intent_actions_from_names_are_checked_too():
    with pytest.raises(ValueError, match="is not finite"):
        Intent.from_actions((math.nan, 0.0), ("start",))


def test_numpy_values_are_taken_as_plain_bools_and_floats():
    intent = Intent(stick=np.array([0.25, -0.5], dtype=np.float32), start=np.bool_(True), stick_age=np.float64(0.1))
    assert intent.stick == (0.25, -0.5) and type(intent.stick[0]) is float and type(intent.stick) is tuple
    assert intent.start is True and intent.stop is False
    assert type(intent.stick_age) is float


finite = st.floats(allow_nan=False, allow_infinity=False)


@given(st.tuples(finite | st.integers(-(10**500), 10**500), finite | st.integers(-(10**500), 10**500)))
def test_a_stick_is_taken_within_full_deflection_and_refused_beyond(stick):
    within = all(abs(v) <= 1.0 + 1e-6 for v in stick)
    if within:
        jx, jy = Intent(stick=stick).stick
        assert -1.0 <= jx <= 1.0 and -1.0 <= jy <= 1.0
        assert (jx, jy) == pytest.approx(stick, abs=1e-6)
    else:
        with pytest.raises(ValueError, match="beyond full deflection|too large"):
            Intent(stick=stick)


non_finite = st.sampled_from((math.nan, math.inf, -math.inf))


@given(st.tuples(non_finite, st.floats()) | st.tuples(st.floats(), non_finite))
def test_a_non_finite_stick_is_always_refused(stick):
    with pytest.raises(ValueError, match="not finite|beyond full deflection"):
        Intent(stick=stick)


def test_a_device_rounding_just_past_full_deflection_is_clipped():
    assert Intent(stick=(1.0 + 1e-12, -1.0 - 1e-9)).stick == (1.0, -1.0)
