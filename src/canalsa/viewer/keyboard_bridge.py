"""The keyboard on the page: a script that presses the on-screen buttons with the keys.

The page script (``keyboard_bridge.js`` beside this module, with its grid layout in
``keyboard_bridge.css``) runs once per page (guarded by ``window.canalsaKeys``), sees key events
before viser (capture phase on window) and stops the ones it uses, ignores auto-repeat and keys
typed into form fields, and presses buttons found by their label: pointerdown/pointerup for held
buttons (viser's hold timer), click() for the others. Losing focus releases every held key. It
also lays out the pad (3 columns) and the action buttons (2 columns) with CSS grid classes. Both
files are templates: ``%(name)s`` is filled in by :func:`keyboard_bridge_html`.
"""

from __future__ import annotations

import html
import json
from functools import cache
from importlib import resources

from ..control.intent import HELD_ACTIONS
from ..devices.keyboard import ACTION_KEYS, STICK_KEYS
from .control_labels import ACTION_BUTTON_LABELS, BUTTONS_CLASS, PAD_CLASS, PAD_DIRECTIONS, PAD_LABELS, PAD_LAYOUT

__all__ = ["keyboard_bridge_html"]


@cache
def _template(name: str) -> str:
    """The text of the package data file ``name`` beside this module."""
    return resources.files(__package__).joinpath(name).read_text(encoding="utf-8")


def _key_bindings() -> dict[str, list[str]]:
    """Key name -> ``[kind, button label]`` with kind ``"hold"`` or ``"click"``, for the page script."""
    bindings: dict[str, list[str]] = {}
    for key, (jx, jy) in STICK_KEYS.items():
        direction = next(d for d, v in PAD_DIRECTIONS.items() if v == (jx, jy))
        bindings[key] = ["hold", PAD_LABELS[direction]]
    for key, action in ACTION_KEYS.items():
        kind = "hold" if action in HELD_ACTIONS else "click"
        bindings[key] = [kind, ACTION_BUTTON_LABELS[action]]
    return bindings


def keyboard_bridge_html() -> str:
    """HTML for ``gui.add_html``: the page script (keyboard to buttons) and the grid layout.

    Viser inserts the HTML with ``innerHTML``, which does not run ``<script>`` elements, so the
    script runs from the ``onerror`` handler of an image whose (empty, local) data URL never
    loads: no request leaves the page.
    """
    values = {
        "keys": json.dumps(_key_bindings()),
        "pad": json.dumps([PAD_LABELS[d] for row in PAD_LAYOUT for d in row if d is not None]),
        "buttons": json.dumps(list(ACTION_BUTTON_LABELS.values())),
        "pad_class": PAD_CLASS,
        "buttons_class": BUTTONS_CLASS,
    }
    script = "\n" + _template("keyboard_bridge.js") % values
    style = "\n<style>\n" + _template("keyboard_bridge.css") % values + "</style>\n"
    return f'{style}<img alt="" src="data:," style="display:none" onerror="{html.escape(script, quote=True)}">'
