"""A printable cheat sheet of a profile: the pad drawn with each button labelled by its action.

Study participants asked for one. :func:`render_cheat_sheet` writes a PNG, PDF or SVG (by the
file's suffix) with the pad outline, each bound button coloured and labelled, what the stick
does, and the profile's settings. For the PlayStation Access Controller it draws the round base
with the assignment we recommend for its nine buttons (``docs/devices.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

from matplotlib.figure import Figure
from matplotlib.patches import Circle, FancyArrowPatch, FancyBboxPatch, Polygon, Rectangle

from ..errors import ConfigError
from ..files import atomic_open
from .label_layout import LabelSlot, Part, place_labels
from .buttons import ACTION_LABELS, ButtonBinding, button_label
from .profile import Profile

__all__ = ["ACCESS_RING", "ACCESS_CENTRE", "LabelPlan", "cheat_sheet_figure", "label_plan", "render_cheat_sheet"]

#: Recommended DualSense button for each ring position of the Access Controller, clockwise from
#: the top (the stick towards the user).
ACCESS_RING = ("start", "y", "rightshoulder", "dpup", "a", "dpdown", "leftshoulder", "x")

#: Recommended DualSense button for the Access Controller's big centre button.
ACCESS_CENTRE = "b"

_COLOURS = {"stop": "#d62728", "start": "#2ca02c"}
_BOUND = "#1f77b4"
_UNBOUND = "#e6e6e6"
_OUTLINE = "#404040"
#: Approximate width of one character of a label (fontsize 11), drawing units.
_LABEL_CHAR_WIDTH = 0.115

# Button centres on a two-handed pad (units: roughly centimetres), per layout family.
_FACE = {"a": (0.0, -0.55), "b": (0.55, 0.0), "x": (-0.55, 0.0), "y": (0.0, 0.55)}
_DPAD = {"dpdown": (0.0, -0.5), "dpright": (0.5, 0.0), "dpleft": (-0.5, 0.0), "dpup": (0.0, 0.5)}
_CENTRES = {
    "xbox": {"face": (2.6, 0.6), "dpad": (-1.3, -0.9), "leftstick": (-2.6, 0.6), "rightstick": (1.3, -0.9)},
    "playstation": {"face": (2.6, 0.6), "dpad": (-2.6, 0.6), "leftstick": (-1.3, -0.9), "rightstick": (1.3, -0.9)},
}
_MIDDLE = {"touchpad": (0.0, 1.2), "back": (-0.8, 1.1), "start": (0.8, 1.1), "guide": (0.0, 0.3), "misc1": (0.0, -0.4)}
_MIDDLE_PLAYSTATION = {"back": (-1.4, 1.5), "start": (1.4, 1.5)}  # beside the touchpad
# Text inside the buttons of a generic pad, where the full names do not fit.
_SHORT_GENERIC = {"a": "S", "b": "E", "x": "W", "y": "N", "leftshoulder": "LB", "rightshoulder": "RB",
                  "lefttrigger": "LT", "righttrigger": "RT"}
_TOP = {"leftshoulder": (-2.6, 2.25), "rightshoulder": (2.6, 2.25), "lefttrigger": (-2.6, 2.85), "righttrigger": (2.6, 2.85)}


def render_cheat_sheet(profile: Profile, path: str | Path | BinaryIO, format: str | None = None) -> Path | None:
    """Draw the cheat sheet of ``profile`` and save it.

    Parameters
    ----------
    profile : Profile
    path : path or binary file
        ``.png``, ``.pdf`` or ``.svg``; a file object needs ``format``.
    format : str, optional
        ``"png"``, ``"pdf"`` or ``"svg"``; by default the path's suffix.

    Returns
    -------
    Path or None
        The path written (None for a file object).

    Raises
    ------
    ConfigError
        For an unsupported format.
    """
    is_path = isinstance(path, (str, Path))
    fmt = format or (Path(path).suffix.lstrip(".").lower() if is_path else None)
    if fmt not in ("png", "pdf", "svg"):
        raise ConfigError(f"cannot write a cheat sheet as {fmt!r}", str(path), "Use a .png, .pdf or .svg file")
    figure = cheat_sheet_figure(profile)
    if not is_path:
        figure.savefig(path, format=fmt, dpi=150)
        return None
    with atomic_open(path, "wb") as handle:
        figure.savefig(handle, format=fmt, dpi=150)
    return Path(path)


def cheat_sheet_figure(profile: Profile) -> Figure:
    """The cheat sheet as a matplotlib Figure (A4 landscape), without pyplot's global state."""
    figure = Figure(figsize=(11.69, 8.27))
    figure.text(0.5, 0.955, f"canalsa controls: {profile.name}", ha="center", fontsize=20, weight="bold")
    if profile.description:
        figure.text(0.5, 0.915, profile.description, ha="center", fontsize=11, color="#333333")
    pad = figure.add_axes((0.02, 0.30, 0.96, 0.58))
    pad.set_aspect("equal")
    pad.axis("off")
    if profile.layout == "access":
        _draw_access(pad, profile)
    else:
        _draw_two_handed(pad, profile)
    _draw_footer(figure, profile)
    return figure


# -- two-handed pads --------------------------------------------------------------------------


def _positions(layout: str) -> dict[str, tuple[float, float]]:
    centres = _CENTRES["playstation" if layout == "playstation" else "xbox"]
    positions = dict(_MIDDLE)
    if layout == "playstation":
        positions.update(_MIDDLE_PLAYSTATION)
    positions.update(_TOP)
    positions["leftstick"] = centres["leftstick"]
    positions["rightstick"] = centres["rightstick"]
    for name, (dx, dy) in _FACE.items():
        positions[name] = (centres["face"][0] + dx, centres["face"][1] + dy)
    for name, (dx, dy) in _DPAD.items():
        positions[name] = (centres["dpad"][0] + dx, centres["dpad"][1] + dy)
    return positions


def _draw_two_handed(ax, profile: Profile) -> None:
    ax.set_xlim(-9.5, 9.5)
    ax.set_ylim(-3.6, 3.6)
    outline = dict(facecolor="#f7f7f7", edgecolor=_OUTLINE, linewidth=2)
    ax.add_patch(FancyBboxPatch((-3.8, -1.6), 7.6, 3.7, boxstyle="round,pad=0.2,rounding_size=1.2", **outline))
    for side in (-1, 1):
        ax.add_patch(Polygon([(side * 1.6, -1.4), (side * 3.9, -1.2), (side * 3.4, -3.2), (side * 2.2, -3.0)],
                             closed=True, **outline))
    positions = _positions(profile.layout)
    for name, (x, y) in positions.items():
        if name == "touchpad" and profile.layout != "playstation":
            continue
        _draw_button(ax, profile, name, x, y)
    _draw_stick_arrows(ax, positions[f"{profile.stick.side}stick"])
    _annotate(ax, profile, positions, label_plan(profile))


def _two_handed_circles(name: str, x: float, y: float) -> tuple[tuple[float, float, float], ...]:
    """A two-handed pad's button as circles, for keeping leader lines off it (centre first)."""
    if name.endswith("stick"):
        return ((x, y, 0.62),)
    if name in _TOP:
        return tuple((x + dx, y, 0.22) for dx in (0.0, -0.55, 0.55))
    if name == "touchpad":
        return tuple((x + dx, y, 0.36) for dx in (0.0, -0.65, 0.65))
    if name.startswith("dp"):
        return ((x, y, 0.31),)
    return ((x, y, 0.3 if name in _FACE else 0.2),)


def _draw_button(ax, profile: Profile, name: str, x: float, y: float) -> None:
    binding = profile.binding(name)
    colour = _colour(binding)
    text_colour = "white" if binding else "#555555"
    if name.endswith("stick"):
        chosen = name == f"{profile.stick.side}stick"
        ax.add_patch(Circle((x, y), 0.62, facecolor="#cfe3f5" if chosen else _UNBOUND, edgecolor=_OUTLINE, lw=1.5))
        ax.add_patch(Circle((x, y), 0.38, facecolor=colour if binding else "#bbbbbb", edgecolor=_OUTLINE, lw=1))
        return
    if name in _TOP:
        ax.add_patch(FancyBboxPatch((x - 0.75, y - 0.2), 1.5, 0.4, boxstyle="round,pad=0.02,rounding_size=0.18",
                                    facecolor=colour, edgecolor=_OUTLINE, lw=1.2))
    elif name.startswith("dp"):
        ax.add_patch(Rectangle((x - 0.22, y - 0.22), 0.44, 0.44, facecolor=colour, edgecolor=_OUTLINE, lw=1.2))
    elif name == "touchpad":
        ax.add_patch(FancyBboxPatch((x - 1.0, y - 0.35), 2.0, 0.7, boxstyle="round,pad=0.02,rounding_size=0.15",
                                    facecolor=colour if binding else "#eeeeee", edgecolor=_OUTLINE, lw=1.2))
        return
    else:
        radius = 0.27 if name in _FACE else 0.18
        ax.add_patch(Circle((x, y), radius, facecolor=colour, edgecolor=_OUTLINE, lw=1.2))
    if name in _FACE and profile.layout in ("playstation", "access"):
        _draw_symbol(ax, name, x, y, text_colour)
    elif name in _FACE or name in _TOP:
        text = _SHORT_GENERIC[name] if profile.layout == "generic" else button_label(name, profile.layout)
        ax.text(x, y, text, ha="center", va="center", fontsize=8, color=text_colour, weight="bold")


def _draw_symbol(ax, name: str, x: float, y: float, colour: str) -> None:
    """PlayStation face symbols drawn as shapes (no font needed)."""
    r = 0.13
    style = dict(fill=False, edgecolor=colour, lw=1.6)
    if name == "a":  # cross
        ax.plot([x - r, x + r], [y - r, y + r], color=colour, lw=1.6)
        ax.plot([x - r, x + r], [y + r, y - r], color=colour, lw=1.6)
    elif name == "b":
        ax.add_patch(Circle((x, y), r, **style))
    elif name == "x":
        ax.add_patch(Rectangle((x - r, y - r), 2 * r, 2 * r, **style))
    else:
        ax.add_patch(Polygon([(x - r, y - r * 0.8), (x + r, y - r * 0.8), (x, y + r)], closed=True, **style))


def _draw_stick_arrows(ax, centre: tuple[float, float]) -> None:
    x, y = centre
    style = dict(arrowstyle="-|>", mutation_scale=18, color="#ff7f0e", lw=2.5)
    ax.add_patch(FancyArrowPatch((x, y), (x + 1.3, y), **style))
    ax.add_patch(FancyArrowPatch((x, y), (x, y + 1.3), **style))


@dataclass(frozen=True)
class LabelPlan:
    """Where the cheat sheet puts each bound button's label.

    Attributes
    ----------
    parts : list of Part
        Every button (and the Access Controller's stick) as circles: the obstacles.
    texts : dict of str to str
        Label of each bound button placed on the drawing.
    slots : dict of str to LabelSlot
        Where each label goes.
    """

    parts: list[Part]
    texts: dict[str, str]
    slots: dict[str, LabelSlot]


def label_plan(profile: Profile) -> LabelPlan:
    """The labels of ``profile``'s cheat sheet, leader lines clear of other buttons where possible."""
    if profile.layout == "access":
        positions = _access_positions()
        shapes = {name: ((x, y, 1.05 if name == ACCESS_CENTRE else 0.55),) for name, (x, y) in positions.items()}
        x, y = _ACCESS_STICK
        extra = [Part("stick", ((x, y, 0.45), (x + 0.8, y, 0.3), (x, y + 0.8, 0.3)), 0.0)]
    else:
        positions = _positions(profile.layout)
        if profile.layout != "playstation":
            positions.pop("touchpad", None)  # only PlayStation pads have one (it is not drawn)
        shapes = {name: _two_handed_circles(name, x, y) for name, (x, y) in positions.items()}
        extra = []
    texts = {b.button: _binding_text(profile, b) for b in profile.buttons if b.button in positions}
    parts = [Part(name, shapes[name], _LABEL_CHAR_WIDTH * len(texts.get(name, ""))) for name in positions] + extra
    slots = place_labels(parts, list(texts), left_x=-9.3, right_x=9.3, top=3.3, bottom=-3.3)
    return LabelPlan(parts, texts, slots)


def _annotate(ax, profile: Profile, positions, plan: LabelPlan) -> None:
    """Label every bound button at the side of the drawing, as planned."""
    for binding in (b for b in profile.buttons if b.button in plan.slots):
        slot = plan.slots[binding.button]
        ax.annotate(
            plan.texts[binding.button],
            xy=positions[binding.button],
            xytext=(slot.x, slot.y),
            ha="left" if slot.side < 0 else "right",
            va="center",
            fontsize=11,
            color=_COLOURS.get(binding.action, "#111111"),
            weight="bold" if binding.action in _COLOURS else "normal",
            arrowprops=dict(arrowstyle="-", color="#888888", lw=0.8, shrinkA=2, shrinkB=6),
        )


def _binding_text(profile: Profile, binding: ButtonBinding) -> str:
    label = button_label(binding.button, profile.layout)
    mode = {"hold": " (hold)", "toggle": " (press on / off)"}.get(binding.mode, "")
    return f"{label}: {ACTION_LABELS[binding.action]}{mode}"


def _colour(binding: ButtonBinding | None) -> str:
    if binding is None:
        return _UNBOUND
    return _COLOURS.get(binding.action, _BOUND)


# -- the Access Controller ---------------------------------------------------------------------


_ACCESS_CENTRE_Y = 0.5
_ACCESS_STICK = (0.0, -2.95)


def _access_positions() -> dict[str, tuple[float, float]]:
    """Centres of the Access Controller's ring buttons and its big centre button."""
    positions: dict[str, tuple[float, float]] = {}
    for i, name in enumerate(ACCESS_RING):
        angle = math.pi / 2 - i * 2 * math.pi / len(ACCESS_RING)
        positions[name] = (2.0 * math.cos(angle), _ACCESS_CENTRE_Y + 2.0 * math.sin(angle))
    positions[ACCESS_CENTRE] = (0.0, _ACCESS_CENTRE_Y)
    return positions


def _draw_access(ax, profile: Profile) -> None:
    ax.set_xlim(-9.5, 9.5)
    ax.set_ylim(-3.6, 3.6)
    ax.add_patch(Circle((0, _ACCESS_CENTRE_Y), 2.8, facecolor="#f7f7f7", edgecolor=_OUTLINE, lw=2))
    positions = _access_positions()
    for name, (x, y) in positions.items():
        binding = profile.binding(name)
        radius = 1.05 if name == ACCESS_CENTRE else 0.55
        ax.add_patch(Circle((x, y), radius, facecolor=_colour(binding), edgecolor=_OUTLINE, lw=1.5))
        label = button_label(name, "playstation").replace("D-pad ", "D-pad\n")
        ax.text(x, y, label, ha="center", va="center", fontsize=10 if name == ACCESS_CENTRE else 7.5,
                color="white" if binding else "#555555", weight="bold")
    ax.add_patch(Circle(_ACCESS_STICK, 0.45, facecolor="#cfe3f5", edgecolor=_OUTLINE, lw=1.5))
    _draw_stick_arrows(ax, _ACCESS_STICK)
    ax.text(_ACCESS_STICK[0] - 0.7, _ACCESS_STICK[1], "stick", ha="right", va="center", fontsize=9)
    _annotate(ax, profile, positions, label_plan(profile))


# -- footer: stick meaning, unplaced buttons, settings ----------------------------------------


def _draw_footer(figure: Figure, profile: Profile) -> None:
    stick = f"{profile.stick.side} stick"
    lines = [
        f"{stick} right  →  robot to your right",
        f"{stick} forward  →  away from you / up",
        "let go  →  the robot carries on along the task",
    ]
    mode = next((b for b in profile.buttons if b.action == "mode_toggle"), None)
    if mode is not None:
        lines.append(
            f"{button_label(mode.button, profile.layout)}  →  orientation mode: the stick tilts the tool"
        )
    figure.text(0.05, 0.255, "Stick (orange arrows)", fontsize=13, weight="bold")
    for i, line in enumerate(lines):
        figure.text(0.05, 0.215 - i * 0.035, line, fontsize=11)
    settings = [
        f"deadzone {profile.stick.deadzone:.2f}, response exponent {profile.stick.exponent:g}"
        + (", x inverted" if profile.stick.invert_x else "")
        + (", y inverted" if profile.stick.invert_y else ""),
        f"fastest progress {profile.speeds.max_progress_speed * 100:.1f} cm/s, "
        f"correction {profile.speeds.correction_speed * 100:.1f} cm/s per axis",
        f"profile: {profile.source}",
    ]
    figure.text(0.58, 0.255, "Settings", fontsize=13, weight="bold")
    for i, line in enumerate(settings):
        figure.text(0.58, 0.215 - i * 0.035, line, fontsize=10)
    drawn = set(_positions(profile.layout)) if profile.layout != "access" else set(ACCESS_RING) | {ACCESS_CENTRE}
    elsewhere = [b for b in profile.buttons if b.button not in drawn]
    if elsewhere:
        text = "Also: " + "; ".join(_binding_text(profile, b) for b in elsewhere)
        figure.text(0.05, 0.08, text, fontsize=10, wrap=True)
    if profile.layout == "access":
        figure.text(
            0.05, 0.045,
            "Assign these DualSense buttons to the Access Controller's buttons in its profile (PS5: Settings → "
            "Accessories → Access Controller); the pad sends the assigned DualSense button.",
            fontsize=9, color="#333333", wrap=True,
        )
