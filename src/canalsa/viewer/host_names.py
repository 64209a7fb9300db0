"""The names a browser may use for the viewer's server, and the parsing of ``Host`` and origins.

A DNS-rebinding page reaches the server under a foreign name; :class:`~canalsa.viewer.channel.ChannelGuard`
refuses every request whose ``Host`` or ``Origin`` is not one of :func:`served_host_names`.
"""

from __future__ import annotations

import socket
from collections.abc import Iterable
from urllib.parse import urlsplit

__all__ = ["served_host_names", "split_netloc"]

_WILDCARD_HOSTS = ("", "0.0.0.0", "::")
_LOOPBACK_NAMES = ("127.0.0.1", "localhost", "[::1]")


def _bracketed(name: str) -> str:
    name = name.strip().lower()
    return f"[{name}]" if ":" in name and not name.startswith("[") else name


def served_host_names(host: str, extra: Iterable[str] = ()) -> frozenset[str]:
    """The names a browser may use for a server bound to ``host`` (lower case, IPv6 bracketed).

    Always the loopback names (127.0.0.1, ``localhost``, [::1]); ``host`` adds itself; a
    wildcard (``0.0.0.0``, ``::``, empty) also adds this computer's host name, its full name and
    their addresses; ``extra`` adds more (e.g. a DNS name of this computer). A DNS-rebinding
    page is on some other name, so it is never among them.
    """
    names = set(_LOOPBACK_NAMES)
    host = host.strip()
    if host:  # the printed address, also for a wildcard (browsers open http://0.0.0.0 locally)
        names.add(_bracketed(host))
    if host in _WILDCARD_HOSTS:
        for name in {socket.gethostname(), socket.getfqdn()}:
            names.add(_bracketed(name))
            try:
                infos = socket.getaddrinfo(name, None)
            except OSError:
                continue
            names.update(_bracketed(info[4][0]) for info in infos)
    names.update(_bracketed(name) for name in extra)
    return frozenset(names)


def split_netloc(netloc: str, default_port: int) -> tuple[str, int] | None:
    """``(name, port)`` of a ``Host`` header or an origin's network location, None if malformed."""
    try:
        parts = urlsplit(f"//{netloc.strip()}")
        name, port = parts.hostname, parts.port
    except ValueError:
        return None
    if not name or parts.username is not None or parts.path:
        return None
    return _bracketed(name), default_port if port is None else port
