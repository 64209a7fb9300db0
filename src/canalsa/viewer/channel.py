"""The guard on the viewer's WebSocket: who may connect, and what a page may send.

Viser accepts a WebSocket from any ``Origin`` and ``Host``, and its GUI handler sets *any*
attribute of a widget's server-side state that a message names (``update_cb``,
``hold_cbs_from_freq``, ``removed``...), so any page could drive the robot or disable STOP.
Viser has no option for either, so :class:`ChannelGuard` wraps the viser server's WebSocket
server at one place, :meth:`ChannelGuard.install`:

* the server's ``process_request`` hook (:meth:`ChannelGuard.check_request`) answers HTTP 403
  to a request whose ``Host`` is not one of this server's names (DNS rebinding pages have a
  foreign one) and to a WebSocket handshake whose ``Origin`` is not this server's own page
  (``http://host:port``), and 503 beyond :data:`MAX_PAGES` open pages;
* each accepted connection's ``recv`` is replaced by a filter (:class:`_PageFilter`) that
  passes on only the messages a page of the canalsa viewer sends: the value of one of its own
  widgets (:class:`WidgetRule`), a held button's repeat, and its camera pose, each checked
  field by field. Everything else is dropped and counted (:attr:`ChannelGuard.drops`), and
  each kind of drop is logged once per page as one line (logger ``canalsa.viewer``);
* a token bucket per page (:data:`PAGE_RATE`, :data:`PAGE_BURST`) drops a flood before it
  reaches viser's callbacks, and a page that goes on flooding (:data:`FLOOD_DROPS` messages
  over its limit) is disconnected; a click on a *fast* widget (STOP) is handed to its callback
  right in the filter, before the rate limit and before anything queued behind it in viser.

The viser server is found through the running tasks of its event loop (the coroutine that
holds the websockets ``Server`` it serves with); connections accepted before the guard was
installed are closed (the page reconnects through the guard).
"""

from __future__ import annotations

import asyncio
import http
import logging
import threading
import time
from collections import Counter
from collections.abc import Callable, Iterable
from urllib.parse import urlsplit

import msgspec.msgpack
import viser
import viser._messages
import websockets.asyncio.server

from ..errors import ConfigError
from .host_names import served_host_names, split_netloc
from .message_rules import MAX_TEXT_LENGTH, OVER_LIMIT, Drop, TokenBucket, WidgetRule, check_camera

__all__ = [
    "FLOOD_DROPS",
    "FLOOD_FORGIVE",
    "MAX_FRAME_BYTES",
    "MAX_PAGES",
    "MAX_TEXT_LENGTH",
    "PAGE_BURST",
    "PAGE_RATE",
    "ChannelGuard",
    "TokenBucket",
    "WidgetRule",
    "served_host_names",
]

LOG = logging.getLogger("canalsa.viewer")

#: Messages per second a page may send on average (hold repeats at 20 Hz per held button,
#: camera poses while the view is dragged, keystrokes), Hz.
PAGE_RATE = 200.0

#: Messages a page may send at once above :data:`PAGE_RATE`.
PAGE_BURST = 100.0

#: Pages that may be open at once; further handshakes get HTTP 503.
MAX_PAGES = 16

#: Largest frame a page may send, bytes (a camera pose is ~300 bytes).
MAX_FRAME_BYTES = 16 * 1024

#: Messages over its rate limit after which a page is disconnected (close code 1008), less
#: :data:`FLOOD_FORGIVE` a second: a page that floods stops costing the server anything. The
#: viewer's own page never goes over its rate limit.
FLOOD_DROPS = 500

#: Messages over the rate limit forgiven per second, Hz.
FLOOD_FORGIVE = 50.0

#: Drops between two yields of the filter to the event loop (a flood cannot hog it).
_YIELD_EVERY = 32


class ChannelGuard:
    """Admission and message filter of one viewer's WebSocket (see the module notes).

    Parameters
    ----------
    host : str
        The address the server is bound to (for :func:`served_host_names`).
    may_control : callable(client_id) -> bool
        Whether a page is the one in control (for ``controller_only`` widgets).
    allowed_hosts : iterable of str
        More names this computer is reached by.
    rate, burst : float
        Each page's rate limit, messages per second and at once.
    max_pages : int
        Pages open at once.
    clock : callable() -> float
        Seconds, for the rate limit.

    Attributes
    ----------
    drops : collections.Counter
        Dropped messages: by reason, by ``"<client id>:<reason>"`` and ``"total"``.
    refused : collections.Counter
        Refused requests by reason (``foreign Host``, ``foreign Origin``, ``too many pages``).
    screened : collections.Counter
        Frames each page (client id) sent, whatever became of them.
    disconnected : int
        Pages closed for flooding.
    """

    def __init__(
        self,
        host: str,
        may_control: Callable[[int], bool],
        allowed_hosts: Iterable[str] = (),
        *,
        rate: float = PAGE_RATE,
        burst: float = PAGE_BURST,
        max_pages: int = MAX_PAGES,
        clock: Callable[[], float] = time.monotonic,
    ):
        TokenBucket(rate, burst)  # validates
        self.host_names = served_host_names(host, allowed_hosts)
        self.may_control = may_control
        self.rate, self.burst, self.max_pages, self._clock = rate, burst, max_pages, clock
        self.drops: Counter[str] = Counter()
        self.refused: Counter[str] = Counter()
        self.screened: Counter[int | None] = Counter()
        self.disconnected = 0
        self._rules: dict[str, WidgetRule] = {}
        self._handles: dict[str, object] = {}
        self._lock = threading.Lock()
        self._port: int | None = None
        self._server: websockets.asyncio.server.Server | None = None
        self._viser: viser.ViserServer | None = None

    # -- widgets ------------------------------------------------------------------------------

    def allow(self, handle, rule: WidgetRule) -> None:
        """Let pages send values of the viser widget ``handle`` as ``rule`` says."""
        with self._lock:
            self._rules[handle._impl.uuid] = rule
            self._handles[handle._impl.uuid] = handle

    def forget_page(self, client_id: int) -> None:
        """Drop the rules of page ``client_id``'s own widgets (it closed)."""
        with self._lock:
            for uuid in [u for u, r in self._rules.items() if r.owner == client_id]:
                del self._rules[uuid], self._handles[uuid]

    def _rule(self, uuid: object, client_id: int) -> WidgetRule:
        with self._lock:
            rule = self._rules.get(uuid) if isinstance(uuid, str) else None
        if rule is None or rule.owner not in (None, client_id):
            raise Drop("unknown widget")
        return rule

    # -- installation ---------------------------------------------------------------------------

    def install(self, server: viser.ViserServer) -> None:
        """Guard ``server`` (a started viser server): every later request and message passes here.

        Raises
        ------
        ConfigError
            If this viser version's WebSocket server cannot be found (the viewer then does
            not start: it never runs unguarded).
        """
        websock = server._websock_server
        loop = websock._background_event_loop
        found = asyncio.run_coroutine_threadsafe(_find_websockets_server(), loop).result(timeout=10.0)
        if found is None:
            raise ConfigError(
                f"cannot guard the WebSocket of viser {viser.__version__}",
                "canalsa.viewer.channel",
                "Install the viser version canalsa is tested with (see pyproject.toml)",
            )
        self._viser, self._server, self._port = server, found, server.get_port()
        original_request, original_handler = found.process_request, found.handler

        def process_request(connection, request):
            refusal = self.check_request(connection, request)
            if refusal is not None:
                return refusal
            return original_request(connection, request) if original_request is not None else None

        async def handler(connection) -> None:
            _PageFilter(self, connection).attach()
            await original_handler(connection)

        async def swap() -> None:
            found.process_request, found.handler = process_request, handler
            for connection in tuple(found.handlers):  # accepted before the guard: reconnect through it
                await connection.close(1012, "viewer guard installed: reconnect")

        asyncio.run_coroutine_threadsafe(swap(), loop).result(timeout=10.0)

    # -- handshake ----------------------------------------------------------------------------

    def _served(self, netloc: str | None, default_port: int) -> bool:
        split = split_netloc(netloc, default_port) if netloc else None
        return split is not None and split[0] in self.host_names and split[1] == self._port

    def check_request(self, connection, request) -> object | None:
        """An HTTP 403 (or 503) response for a request that must not get through, else None.

        Every request needs a ``Host`` naming this server (name in :attr:`host_names`, the
        served port); a WebSocket handshake also needs an ``Origin`` that is this server's page.
        """
        headers = request.headers
        if not self._served(headers.get("Host"), 80):
            return self._refuse(connection, http.HTTPStatus.FORBIDDEN, "foreign Host", headers.get("Host"))
        if headers.get("Upgrade", "").lower() != "websocket":
            return None
        origin = headers.get("Origin") or ""
        parts = urlsplit(origin)
        if parts.scheme != "http" or parts.path not in ("", "/") or not self._served(parts.netloc, 80):
            return self._refuse(connection, http.HTTPStatus.FORBIDDEN, "foreign Origin", origin or None)
        if len(self._server.handlers) > self.max_pages:  # this handshake's own connection counts
            return self._refuse(connection, http.HTTPStatus.SERVICE_UNAVAILABLE, "too many pages", None)
        return None

    def _refuse(self, connection, status: http.HTTPStatus, reason: str, value: str | None):
        first = self.refused[reason] == 0
        self.refused[reason] += 1
        if first:
            LOG.warning("viewer: refused a connection (%s %r, HTTP %d); further ones are only counted", reason, value, status)
        return connection.respond(status, f"canalsa viewer: {reason}\n")

    # -- messages -------------------------------------------------------------------------------

    def client_id_of(self, connection) -> int | None:
        """The viser client id of an accepted connection (None before viser registered it)."""
        live = self._viser._websock_server._live_connections
        return next((cid for cid, c in tuple(live.items()) if c is connection), None)

    def screen(self, raw: object, client_id: int, bucket: TokenBucket) -> bytes | None:
        """The frame to pass on to viser for ``raw`` from page ``client_id``, or None if it was
        consumed (a fast click); raises :class:`Drop` for one to drop."""
        if not isinstance(raw, bytes):
            raise Drop("text frame")
        if len(raw) > MAX_FRAME_BYTES:
            raise Drop("oversized frame")
        try:
            mapping = msgspec.msgpack.decode(raw)
        except (msgspec.DecodeError, ValueError):
            raise Drop("not msgpack") from None
        if not isinstance(mapping, dict):
            raise Drop("not a message")
        kind = mapping.get("type")
        if kind == "GuiUpdateMessage":
            return self._screen_update(mapping, client_id, bucket)
        if not bucket.take():
            raise Drop(OVER_LIMIT)
        if kind == "GuiButtonHoldMessage":
            return self._screen_hold(mapping, client_id)
        if kind == "ViewerCameraMessage":
            check_camera({k: v for k, v in mapping.items() if k != "type"})
            return raw
        raise Drop(f"message type {str(kind)[:40]!r}")

    def _screen_update(self, mapping: dict, client_id: int, bucket: TokenBucket) -> bytes | None:
        if set(mapping) != {"type", "uuid", "updates"} or not isinstance(mapping["updates"], dict):
            raise Drop("malformed GuiUpdateMessage")
        rule = self._rule(mapping["uuid"], client_id)
        updates = mapping["updates"]
        for name in updates:
            if name != "value":
                self._count(client_id, f"field {str(name)[:40]!r}")
        if "value" not in updates:
            raise Drop("no widget value")
        value = rule.checked_value(updates["value"])
        if value is None:
            raise Drop(f"bad {rule.kind} value")
        if rule.fast is not None:
            rule.fast(client_id)
            return None
        if not bucket.take():
            raise Drop(OVER_LIMIT)
        if rule.controller_only and not self.may_control(client_id):
            if rule.kind == "number":
                self._echo(mapping["uuid"], client_id)
            raise Drop("widget of the page in control")
        return msgspec.msgpack.encode({"type": "GuiUpdateMessage", "uuid": mapping["uuid"], "updates": {"value": value}})

    def _echo(self, uuid: str, client_id: int) -> None:
        """Send page ``client_id`` the value in use of a widget it may not change (the page has
        already moved it on screen)."""
        handle = self._handles.get(uuid)
        client = self._viser._connected_clients.get(client_id)
        if handle is not None and client is not None:
            message = viser._messages.GuiUpdateMessage(uuid=uuid, updates={"value": handle.value})
            client._websock_connection.queue_message(message)

    def _screen_hold(self, mapping: dict, client_id: int) -> bytes:
        if set(mapping) != {"type", "uuid", "frequency"}:
            raise Drop("malformed GuiButtonHoldMessage")
        rule = self._rule(mapping["uuid"], client_id)
        if rule.kind != "hold" or mapping["frequency"] != rule.frequency:
            raise Drop("hold of a widget that is not held")
        if rule.controller_only and not self.may_control(client_id):
            raise Drop("widget of the page in control")
        return msgspec.msgpack.encode({"type": "GuiButtonHoldMessage", "uuid": mapping["uuid"], "frequency": rule.frequency})

    def _count(self, client_id: int | None, reason: str) -> None:
        with self._lock:
            first = self.drops[f"{client_id}:{reason}"] == 0
            self.drops[f"{client_id}:{reason}"] += 1
            self.drops[reason] += 1
            self.drops["total"] += 1
        if first:
            LOG.warning("viewer: dropped a message from page %s (%s); further ones are only counted", client_id, reason)

    def dropped(self, reason: str | None = None, client_id: int | None = None) -> int:
        """Messages dropped (for ``reason``, from page ``client_id``; all by default)."""
        with self._lock:
            if reason is None:
                return self.drops["total"] if client_id is None else sum(
                    n for k, n in self.drops.items() if k.startswith(f"{client_id}:")
                )
            return self.drops[reason if client_id is None else f"{client_id}:{reason}"]


class _PageFilter:
    """One connection's ``recv``: returns only the frames :meth:`ChannelGuard.screen` passes."""

    def __init__(self, guard: ChannelGuard, connection):
        self.guard = guard
        self.connection = connection
        self.bucket = TokenBucket(guard.rate, guard.burst, guard._clock)
        self._recv = connection.recv
        self._client_id: int | None = None
        self._flood = TokenBucket(FLOOD_FORGIVE, FLOOD_DROPS, guard._clock)

    def attach(self) -> None:
        self.connection.recv = self.recv

    async def _disconnect(self) -> None:
        LOG.warning("viewer: closed page %s: it kept sending over its rate limit of %g messages a second", self._client_id, self.guard.rate)
        self.guard.disconnected += 1
        await self.connection.close(1008, "flooding: over the rate limit")
        while True:  # discard what arrived before the close, until recv raises ConnectionClosed
            await self._recv()

    async def recv(self, *_args, **_kwargs) -> bytes:
        if self._client_id is None:
            self._client_id = self.guard.client_id_of(self.connection)
        drops = 0
        while True:
            raw = await self._recv()
            self.guard.screened[self._client_id] += 1
            try:
                passed = self.guard.screen(raw, self._client_id, self.bucket)
            except Drop as drop:
                self.guard._count(self._client_id, drop.reason)
                passed = None
                if drop.reason == OVER_LIMIT and not self._flood.take():
                    await self._disconnect()
            except Exception as error:  # a bug in a check must not drop the page's connection
                self.guard._count(self._client_id, f"unchecked message ({type(error).__name__})")
                passed = None
            if passed is not None:
                return passed
            drops += 1
            if drops % _YIELD_EVERY == 0:
                await asyncio.sleep(0)


async def _find_websockets_server() -> websockets.asyncio.server.Server | None:
    """The websockets ``Server`` a coroutine of this event loop serves with, or None."""
    for task in asyncio.all_tasks():
        coro = task.get_coro()
        while coro is not None and getattr(coro, "cr_frame", None) is not None:
            for value in coro.cr_frame.f_locals.values():
                if isinstance(value, websockets.asyncio.server.Server):
                    return value
            coro = coro.cr_await
    return None
