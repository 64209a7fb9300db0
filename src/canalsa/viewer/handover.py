"""Which page controls the robot: one at a time, handed over explicitly, shown on every page.

Every page may watch, and every page may press STOP. Of the pages that may control (all pages
on this computer; with an access token, the pages that entered it, see
:mod:`~canalsa.viewer.access`) exactly one *holds* control at a time: its joystick, buttons
and keys count, the others only watch. :class:`ControlSeat` is that bookkeeping (any thread
may call it):

* the first page that may control takes the seat when it is free (:meth:`ControlSeat.offer`),
  so one user opening the page drives at once;
* another page takes it only by clicking its own **Take control** button
  (:meth:`ControlSeat.take`); the page that had it becomes a watcher;
* when the page in control closes, the seat is free and a page that may control must take it
  (a web-driven robot pauses meanwhile: nobody is at the controls).

:func:`add_handover_widgets` adds a page's own note ("This page controls the robot" / "Page 3
controls the robot") and button; :class:`ControlSeat` calls its listeners on every change, so
the viewer rewrites the note of every open page and shows a notification on each.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass

import viser

from .access import ControlAccess

__all__ = ["ControlSeat", "HandoverWidgets", "add_handover_widgets", "handover_markdown", "TAKE_CONTROL_LABEL"]

#: Text of each page's handover button (unique on the page).
TAKE_CONTROL_LABEL = "✋ Take control"

#: GUI order of the handover note: at the very top of the right panel.
_HANDOVER_ORDER = -2.0


class ControlSeat:
    """The one page in control.

    Parameters
    ----------
    access : ControlAccess
        Which pages may control at all (token).

    Notes
    -----
    Pages are viser client ids. The program itself (client id None) always counts as in
    control, e.g. a button value set from Python.
    """

    def __init__(self, access: ControlAccess):
        self.access = access
        self._lock = threading.Lock()
        self._holder: int | None = None
        self._listeners: list[Callable[[int | None, int | None], None]] = []

    @property
    def holder(self) -> int | None:
        """The page in control, or None when nobody is."""
        with self._lock:
            return self._holder

    def allows(self, client_id: int | None) -> bool:
        """Whether events from page ``client_id`` (None: this program) control the robot."""
        if client_id is None:
            return True
        with self._lock:
            return client_id == self._holder

    def on_change(self, listener: Callable[[int | None, int | None], None]) -> None:
        """Call ``listener(previous, holder)`` after every change of the page in control."""
        self._listeners.append(listener)

    def _move(self, client_id: int | None, only_if_free: bool) -> bool:
        with self._lock:
            previous = self._holder
            if previous == client_id or (only_if_free and previous is not None):
                return previous == client_id
            self._holder = client_id
        for listener in tuple(self._listeners):
            listener(previous, client_id)
        return True

    def take(self, client_id: int) -> bool:
        """Page ``client_id`` asks for control (its Take control button); granted to a page that
        may control (:meth:`ControlAccess.allows`). Returns whether it now holds control."""
        if not self.access.allows(client_id):
            return False
        return self._move(client_id, only_if_free=False)

    def offer(self, client_id: int) -> bool:
        """Page ``client_id`` opened (or entered the token): it takes control if nobody holds it
        and it may control. Returns whether it now holds control."""
        if not self.access.allows(client_id):
            return False
        return self._move(client_id, only_if_free=True)

    def leave(self, client_id: int) -> None:
        """Page ``client_id`` closed; if it held control, nobody does now."""
        with self._lock:
            holds = self._holder == client_id
        if holds:
            self._move(None, only_if_free=False)


def handover_markdown(client_id: int, holder: int | None, may_control: bool) -> str:
    """The handover note of page ``client_id`` (Markdown) when ``holder`` is in control."""
    if holder == client_id:
        return "**🎮 This page controls the robot.** Other pages watch; STOP works on every page."
    who = "Nobody controls the robot." if holder is None else f"**Page {holder} controls the robot**; this page (page {client_id}) watches."
    if may_control:
        return f"{who} Press *{TAKE_CONTROL_LABEL}* to drive from here. STOP works on every page."
    return f"{who} STOP works on every page."


@dataclass(frozen=True)
class HandoverWidgets:
    """One page's own handover note and button.

    Attributes
    ----------
    client : viser.ClientHandle
    note : viser.GuiMarkdownHandle
    button : viser.GuiButtonHandle
        Shown while the page may take control and does not hold it.
    """

    client: viser.ClientHandle
    note: viser.GuiMarkdownHandle
    button: viser.GuiButtonHandle

    def show(self, seat: ControlSeat) -> None:
        """Rewrite the note and show or hide the button for the seat's current holder."""
        client_id = self.client.client_id
        holder = seat.holder
        may_control = seat.access.allows(client_id)
        self.note.content = handover_markdown(client_id, holder, may_control)
        self.button.visible = may_control and holder != client_id


def add_handover_widgets(client: viser.ClientHandle, seat: ControlSeat) -> HandoverWidgets:
    """Add the handover note and the **Take control** button at the top of ``client``'s page.

    A click takes control when the page may control (:meth:`ControlSeat.take`); the seat's
    listeners then update every page.
    """
    gui = client.gui
    with gui.add_folder("Who controls the robot", order=_HANDOVER_ORDER):
        note = gui.add_markdown("")
        button = gui.add_button(TAKE_CONTROL_LABEL, color="orange", hint="Drive the robot from this page")
    widgets = HandoverWidgets(client=client, note=note, button=button)

    def on_click(_event: viser.GuiEvent) -> None:
        seat.take(client.client_id)

    button.on_click(on_click)
    widgets.show(seat)
    return widgets
