"""Who may control the robot from the browser: the access token and its prompt on the page.

A viewer bound to this computer only (:data:`LOCAL_HOSTS`) lets every page control the robot. A
viewer bound to any other address (:func:`needs_token`) is reachable from the network, so it
makes a random token (:func:`new_token`), the launcher prints it, and each page must enter it
before its joystick, buttons and keys count. Until then a page can only watch.

:class:`ControlAccess` is the bookkeeping (any thread may call it): which pages (viser client
ids) have entered the right token, how many wrong tokens each has tried, and which are locked
out after :data:`MAX_WRONG_TOKENS`. :func:`add_access_prompt` adds a page's own "Access token"
field and note (per-client GUI: what one page types is never sent to the others).

The page sends the field's text on every keystroke (and viser may drop intermediate keystrokes),
so there is no submit button: each text received is checked, and a text counts as a wrong try
only when it is at least as long as the token (a shorter text cannot be the token, so typing it
character by character costs no tries).
"""

from __future__ import annotations

import hmac
import secrets
import threading
from collections.abc import Callable
from dataclasses import dataclass

import viser

from ..errors import ConfigError
from .channel import ChannelGuard, WidgetRule

__all__ = [
    "LOCAL_HOSTS",
    "MAX_WRONG_TOKENS",
    "MIN_TOKEN_LENGTH",
    "AccessPrompt",
    "AccessStatus",
    "ControlAccess",
    "add_access_prompt",
    "needs_token",
    "new_token",
    "prompt_markdown",
]

#: Host names that only this computer can reach: binding to them needs no token.
LOCAL_HOSTS = ("127.0.0.1", "localhost", "::1")

#: Wrong tokens a page may try before it is locked out (it can then only watch).
MAX_WRONG_TOKENS = 10

#: Shortest token accepted, characters.
MIN_TOKEN_LENGTH = 8

#: Random bytes of a generated token: 72 bits, 12 URL-safe characters.
_TOKEN_BYTES = 9

#: GUI order of the prompt: before every other widget of the right panel.
_PROMPT_ORDER = -1.0


def needs_token(host: str) -> bool:
    """Whether a server bound to ``host`` is reachable from other computers (so needs a token).

    Every address but 127.0.0.1, ``localhost`` and ::1 does, including ``0.0.0.0``, ``::`` and
    the empty string (all interfaces).
    """
    return host.strip().lower() not in LOCAL_HOSTS


def new_token() -> str:
    """A fresh random token: 12 URL-safe characters (``A-Z a-z 0-9 - _``), 72 random bits."""
    return secrets.token_urlsafe(_TOKEN_BYTES)


def _checked_token(token: object) -> str:
    printable = isinstance(token, str) and token.isascii() and token.isprintable() and " " not in token
    if not printable or len(token) < MIN_TOKEN_LENGTH:
        raise ConfigError(
            f"access token {token!r} is not {MIN_TOKEN_LENGTH} or more printable ASCII characters without spaces",
            "Viewer(token=...)",
            "Leave token=None for a random one, or give e.g. secrets.token_urlsafe(9)",
        )
    return token


@dataclass(frozen=True)
class AccessStatus:
    """Where one page stands.

    Attributes
    ----------
    granted : bool
        The page may control the robot.
    wrong_tokens : int
        Wrong tokens it has tried.
    locked : bool
        It tried :attr:`ControlAccess.max_wrong` wrong tokens and may only watch.
    """

    granted: bool
    wrong_tokens: int = 0
    locked: bool = False


class ControlAccess:
    """Which browser pages may control the robot.

    Parameters
    ----------
    token : str or None
        The token pages must enter (at least :data:`MIN_TOKEN_LENGTH` printable ASCII
        characters, no spaces); None lets every page control (a viewer on this computer only).
    max_wrong : int
        Wrong tokens a page may try before it is locked out.

    Notes
    -----
    A page is a viser client id: one connection. The program itself (client id None, e.g. a
    button value set from Python) may always control. The token is compared in constant time.

    Raises
    ------
    ConfigError
        For a malformed token or a ``max_wrong`` below 1.
    """

    def __init__(self, token: str | None, max_wrong: int = MAX_WRONG_TOKENS):
        if isinstance(max_wrong, bool) or not isinstance(max_wrong, int) or max_wrong < 1:
            raise ConfigError(f"max_wrong = {max_wrong!r} is not a positive count", "ControlAccess", "Use e.g. 10")
        self._token = None if token is None else _checked_token(token)
        self.max_wrong = max_wrong
        self._lock = threading.Lock()
        self._granted: set[int] = set()
        self._wrong: dict[int, int] = {}

    @classmethod
    def for_host(cls, host: str, token: str | None = None, require_token: bool = False) -> ControlAccess:
        """The access rule of a server on ``host``: a token if :func:`needs_token`, if
        ``require_token`` or if a ``token`` is given (a random one unless given); else none."""
        if token is None and (require_token or needs_token(host)):
            token = new_token()
        return cls(token)

    @property
    def token(self) -> str | None:
        """The token pages must enter; None when every page may control."""
        return self._token

    @property
    def required(self) -> bool:
        """Whether pages must enter a token."""
        return self._token is not None

    def allows(self, client_id: int | None) -> bool:
        """Whether events from page ``client_id`` (None: this program) may control the robot."""
        if self._token is None or client_id is None:
            return True
        with self._lock:
            return client_id in self._granted

    def status(self, client_id: int) -> AccessStatus:
        """Where page ``client_id`` stands."""
        if self._token is None:
            return AccessStatus(granted=True)
        with self._lock:
            return self._status(client_id)

    def _status(self, client_id: int) -> AccessStatus:
        wrong = self._wrong.get(client_id, 0)
        return AccessStatus(client_id in self._granted, wrong, wrong >= self.max_wrong)

    def try_token(self, client_id: int, text: str) -> AccessStatus:
        """Check the text page ``client_id`` typed as its token; returns where the page stands.

        The right token (surrounding spaces ignored) grants control. A wrong text at least as
        long as the token counts as a wrong try; shorter texts (the token being typed) do not.
        A locked-out or already granted page is not checked again.
        """
        if self._token is None:
            return AccessStatus(granted=True)
        attempt = str(text).strip().encode("utf-8")
        expected = self._token.encode("ascii")
        with self._lock:
            status = self._status(client_id)
            if status.granted or status.locked:
                return status
            if hmac.compare_digest(attempt, expected):
                self._granted.add(client_id)
            elif len(attempt) >= len(expected):
                self._wrong[client_id] = status.wrong_tokens + 1
            return self._status(client_id)

    def forget(self, client_id: int) -> None:
        """Drop page ``client_id`` (it disconnected; viser never reuses a client id)."""
        with self._lock:
            self._granted.discard(client_id)
            self._wrong.pop(client_id, None)


def prompt_markdown(status: AccessStatus, max_wrong: int = MAX_WRONG_TOKENS) -> str:
    """The note above a page's token field (Markdown) for its ``status``."""
    if status.granted:
        return "**✓ Token accepted:** this page may control the robot."
    if status.locked:
        return (
            f"**⚠ Locked out** after {max_wrong} wrong tokens: this page can only watch. Ask the "
            "person running canalsa for the token and reload the page."
        )
    note = (
        "**Watching only.** To control the robot, enter the token printed where canalsa was "
        "started (its terminal, line *access token: …*)."
    )
    if status.wrong_tokens:
        note += f"  \n✗ Wrong token ({status.wrong_tokens} of {max_wrong} tries)."
    return note


@dataclass(frozen=True)
class AccessPrompt:
    """One page's token prompt (its own widgets: other pages never see them).

    Attributes
    ----------
    note : viser.GuiMarkdownHandle
        What the page may do, and the wrong tries.
    field : viser.GuiTextHandle
        The "Access token" field; removed once the token is right, disabled on lock-out.
    """

    note: viser.GuiMarkdownHandle
    field: viser.GuiTextHandle


def add_access_prompt(
    client: viser.ClientHandle,
    access: ControlAccess,
    guard: ChannelGuard | None = None,
    on_granted: Callable[[int], None] | None = None,
) -> AccessPrompt:
    """Add the "Access token" field and its note at the top of ``client``'s page.

    Every text the page sends is checked with :meth:`ControlAccess.try_token`; the note then
    shows the result, and ``on_granted(client_id)`` is called once the token is right. The
    check runs in viser's event loop, so the texts are checked one by one in the order they
    arrive, each exactly once. The ``guard`` lets only this page type into its field.
    """
    gui = client.gui
    client_id = client.client_id
    with gui.add_folder("Control access", order=_PROMPT_ORDER):
        note = gui.add_markdown(prompt_markdown(access.status(client_id), access.max_wrong))
        field = gui.add_text(
            "Access token", "", hint="The token printed where canalsa was started; needed to move the robot"
        )
    if guard is not None:
        guard.allow(field, WidgetRule("text", owner=client_id))

    async def on_text(_event: viser.GuiEvent) -> None:
        status = access.try_token(client_id, field.value)
        note.content = prompt_markdown(status, access.max_wrong)
        if status.granted:
            field.remove()
            if on_granted is not None:
                on_granted(client_id)
        elif status.locked:
            field.disabled = True

    field.on_update(on_text)
    return AccessPrompt(note=note, field=field)
