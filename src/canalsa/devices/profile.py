"""Controller profiles: which button does what, how the stick feels, how fast the robot may go.

A profile is a small TOML file, like the settings a wheelchair user knows from their chair: the
stick used and its deadzone and response curve, the maximum speeds, and one line per button saying
which action it triggers. The bundled ones live in ``canalsa/data/profiles/`` (``xbox``,
``dualsense``, ``ps5_access``, ``generic``); users write their own and pass its path.
``docs/devices.md`` lists every key.

Every mistake in a profile raises :class:`~canalsa.errors.ConfigError` naming the file and line.

The vocabulary of buttons and actions is in :mod:`canalsa.devices.buttons`, the stick's shaping in
:mod:`canalsa.devices.stick`, the speed limits in :mod:`canalsa.devices.speed_limits`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Mapping

from ..control.intent import PRESS_ACTIONS
from ..errors import ConfigError
from ..files import read_user_text
from ..feedback.speech import SpeechSettings
from ..typed_config import TomlDocument, is_number
from .buttons import ACTIONS, BUTTONS, BUTTON_ALIASES, ButtonBinding, LAYOUTS, TRIGGER_BUTTONS
from .speed_limits import MAX_SPEED_LIMIT, SpeedLimits
from .stick import CURVES, MAX_DEADZONE, MAX_EXPONENT, MIN_EXPONENT, StickSettings, shape_stick

__all__ = ["Profile", "bundled_profiles", "load_profile", "parse_profile"]


@dataclass(frozen=True)
class Profile:
    """A controller profile: stick settings, speeds and button bindings.

    Parameters
    ----------
    name : str
        Short name shown to the user.
    description : str
        One or two sentences: which controller, for whom.
    layout : str
        One of :data:`LAYOUTS`; selects the button names printed on cheat sheets.
    stick : StickSettings
    speeds : SpeedLimits
    buttons : tuple of ButtonBinding
        At most one binding per button; ``start`` and ``stop`` are always bound.
    speech : SpeechSettings
        Spoken feedback for this user (the ``[speech]`` table; off unless enabled).
    source : str
        Where the profile came from (a path or ``bundled:NAME``), for messages.
    """

    name: str
    description: str
    layout: str
    stick: StickSettings
    speeds: SpeedLimits
    buttons: tuple[ButtonBinding, ...]
    source: str = "<memory>"
    speech: SpeechSettings = field(default_factory=SpeechSettings)

    def buttons_for(self, action: str) -> tuple[str, ...]:
        """SDL names of the buttons bound to ``action`` (empty if none)."""
        return tuple(b.button for b in self.buttons if b.action == action)

    def binding(self, button: str) -> ButtonBinding | None:
        """The binding of SDL button ``button``, or None if it does nothing."""
        return next((b for b in self.buttons if b.button == button), None)

    def shape(self, x: float, y: float) -> tuple[float, float]:
        """Apply this profile's inversion, deadzone and curve to a raw stick reading.

        Parameters
        ----------
        x, y : float
            Raw deflection in [-1, 1]; ``x`` positive right, ``y`` positive forward (away from
            the user). Devices convert their own conventions first.

        Returns
        -------
        tuple of float
            ``(jx, jy)`` within the unit disk.
        """
        if self.stick.invert_x:
            x = -x
        if self.stick.invert_y:
            y = -y
        return shape_stick(x, y, self.stick.deadzone, self.stick.exponent)


def bundled_profiles() -> tuple[str, ...]:
    """Names of the profiles shipped with canalsa, sorted."""
    folder = resources.files("canalsa").joinpath("data", "profiles")
    return tuple(sorted(p.name[: -len(".toml")] for p in folder.iterdir() if p.name.endswith(".toml")))


def load_profile(name_or_path: str | Path) -> Profile:
    """Load a bundled profile by name (``"xbox"``) or a user's profile from a ``.toml`` path.

    Raises
    ------
    ConfigError
        Unknown name, missing file, or any mistake in the file (with its line number).
    """
    text_name = str(name_or_path)
    if text_name in bundled_profiles():
        resource = resources.files("canalsa").joinpath("data", "profiles", f"{text_name}.toml")
        return parse_profile(resource.read_text(encoding="utf-8"), f"bundled:{text_name}")
    path = Path(name_or_path)
    if path.suffix != ".toml" and not path.exists():
        raise ConfigError(
            f"no bundled gamepad profile named {text_name!r}",
            fix=f"Use one of {', '.join(bundled_profiles())}, or the path of your own .toml profile",
        )
    text = read_user_text(path, "profile", "Give a bundled profile name or the path of a .toml profile")
    return parse_profile(text, str(path))


def parse_profile(text: str, source: str = "<memory>") -> Profile:
    """Build a :class:`Profile` from the text of a TOML profile.

    Parameters
    ----------
    text : str
        The file's content.
    source : str
        The file's name, used in error messages as ``source:line``.

    Raises
    ------
    ConfigError
        Naming the line of the offending key or of the TOML syntax error.
    """
    reader = TomlDocument(text, source)
    data = reader.data
    reader.check_keys(None, data, {"name", "description", "layout", "stick", "speeds", "buttons", "speech"})
    layout = reader.choice(None, data, "layout", LAYOUTS, "generic")
    stick = _parse_stick(reader, reader.table("stick"))
    speeds = _parse_speeds(reader, reader.table("speeds"))
    buttons = _parse_buttons(reader, reader.table("buttons"))
    speech = _parse_speech(reader, reader.table("speech"))
    return Profile(
        name=reader.string(None, data, "name", Path(source).stem),
        description=reader.string(None, data, "description", ""),
        layout=layout,
        stick=stick,
        speeds=speeds,
        buttons=buttons,
        source=source,
        speech=speech,
    )


def _parse_speech(reader: TomlDocument, table: Mapping[str, Any]) -> SpeechSettings:
    from ..feedback.events import EVENTS

    reader.check_keys("speech", table, {"enabled", "voice", "rate", "events", "phrases", "sounds"})
    events = table.get("events", list(EVENTS))
    if not isinstance(events, list) or not all(isinstance(e, str) and e in EVENTS for e in events):
        raise reader.error("speech", "events", f"{events!r} is not a list of events", f"Use some of {list(EVENTS)}")
    phrases = table.get("phrases", {})
    if not isinstance(phrases, Mapping) or not all(k in EVENTS and isinstance(v, str) for k, v in phrases.items()):
        raise reader.error("speech", "phrases", "expected a table of event = \"text\"", f"Events: {list(EVENTS)}")
    voice = reader.string("speech", table, "voice", "en")
    enabled = reader.boolean("speech", table, "enabled", False)
    rate = int(reader.number("speech", table, "rate", 170, 80, 450))
    sounds = reader.boolean("speech", table, "sounds", True)
    try:
        return SpeechSettings(
            enabled=enabled, voice=voice, rate=rate, events=tuple(events), phrases=dict(phrases), sounds=sounds
        )
    except ConfigError as exc:  # the voice name is the only check left to the settings
        raise reader.error("speech", "voice", exc.what, exc.fix) from None


def _parse_stick(reader: TomlDocument, table: Mapping[str, Any]) -> StickSettings:
    reader.check_keys("stick", table, {"side", "deadzone", "curve", "invert_x", "invert_y"})
    deadzone = reader.number("stick", table, "deadzone", 0.15, 0.0, MAX_DEADZONE)
    curve = table.get("curve", "linear")
    if isinstance(curve, str) and curve in CURVES:
        exponent = CURVES[curve]
    elif is_number(curve) and MIN_EXPONENT <= curve <= MAX_EXPONENT:
        exponent = float(curve)
    else:
        raise reader.error(
            "stick", "curve", f"curve {curve!r} is not one of {list(CURVES)} nor an exponent in [{MIN_EXPONENT}, {MAX_EXPONENT}]"
        )
    return StickSettings(
        side=reader.choice("stick", table, "side", ("left", "right"), "left"),
        deadzone=deadzone,
        exponent=exponent,
        invert_x=reader.boolean("stick", table, "invert_x", False),
        invert_y=reader.boolean("stick", table, "invert_y", False),
    )


def _parse_speeds(reader: TomlDocument, table: Mapping[str, Any]) -> SpeedLimits:
    reader.check_keys("speeds", table, {"max_progress_speed", "correction_speed"})
    defaults = SpeedLimits()
    return SpeedLimits(
        max_progress_speed=reader.number(
            "speeds", table, "max_progress_speed", defaults.max_progress_speed, 0.0, MAX_SPEED_LIMIT, open_low=True
        ),
        correction_speed=reader.number(
            "speeds", table, "correction_speed", defaults.correction_speed, 0.0, MAX_SPEED_LIMIT, open_low=True
        ),
    )


def _parse_buttons(reader: TomlDocument, table: Mapping[str, Any]) -> tuple[ButtonBinding, ...]:
    bindings: dict[str, ButtonBinding] = {}
    written_as: dict[str, str] = {}
    for key, value in table.items():
        button = BUTTON_ALIASES.get(key, key)
        if button not in BUTTONS and button not in TRIGGER_BUTTONS:
            raise reader.error(
                "buttons",
                key,
                f"unknown button {key!r}",
                f"Use an SDL name {list(BUTTONS + TRIGGER_BUTTONS)} or an alias {sorted(BUTTON_ALIASES)}",
            )
        if button in bindings:
            raise reader.error("buttons", key, f"button {key!r} is the same button as {written_as[button]!r}")
        action, mode = _parse_binding_value(reader, key, value)
        bindings[button] = ButtonBinding(button, action, mode)
        written_as[button] = key
    for required in ("start", "stop"):
        if not any(b.action == required for b in bindings.values()):
            raise ConfigError(
                f"no button is bound to {required!r}",
                f"{reader.source}:{reader.line_of('buttons') or 1}",
                f"Add a line such as `start = \"{required}\"` under [buttons]; every profile needs start and stop",
            )
    return tuple(bindings.values())


def _parse_binding_value(reader: TomlDocument, key: str, value: Any) -> tuple[str, str]:
    if isinstance(value, str):
        action, mode = value, None
    elif isinstance(value, Mapping):
        reader.check_keys("buttons", value, {"action", "mode"}, key)
        action, mode = value.get("action"), value.get("mode")
    else:
        raise reader.error("buttons", key, f"expected an action name or {{ action = ..., mode = ... }}, got {value!r}")
    if action not in ACTIONS:
        raise reader.error("buttons", key, f"unknown action {action!r}", f"Use one of {list(ACTIONS)}")
    if action in PRESS_ACTIONS:
        if mode not in (None, "press"):
            raise reader.error(
                "buttons", key, f"mode {mode!r} does not apply to {action!r}, which fires once per press",
                "Remove the mode or use mode = \"press\"",
            )
        return action, "press"
    if mode not in (None, "hold", "toggle"):
        raise reader.error("buttons", key, f"mode {mode!r} is not \"hold\" or \"toggle\"")
    return action, mode or "hold"
