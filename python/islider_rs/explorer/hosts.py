"""Which pages may use a served explorer: the names it answers to.

A page of another site can reach a server on 127.0.0.1 by DNS rebinding:
its name is pointed at 127.0.0.1 after it loaded, and its scripts then ask
the server for ``/`` (a session's token) and open the websocket with both
the ``Host`` and the ``Origin`` headers naming that site. Tornado accepts a
websocket whose ``Origin`` equals its ``Host`` without asking Bokeh's
origin allow-list, and Bokeh checks no ``Host``. So every request is
checked here first, in the tornado application's router: its ``Host``
must be a name and port the explorer serves, and an ``Origin``, if sent,
that or one of the allowed ones. Anything else gets 403 and a line of
text, before any handler of Bokeh or Panel runs.
"""

from __future__ import annotations

import ipaddress
import logging
from urllib.parse import urlsplit

from tornado.httputil import HTTPServerRequest, split_host_and_port
from tornado.routing import Matcher, Rule
from tornado.web import Application, RequestHandler

log = logging.getLogger(__name__)

#: Bind addresses that listen on every interface.
WILDCARDS = frozenset({"0.0.0.0", "::", ""})


def _name_port(netloc: str, default_port: int) -> tuple[str, int] | None:
    """``("name", port)`` of ``name[:port]`` (``[v6]:port`` too), lower
    case, brackets dropped; None when it cannot be read."""
    netloc = netloc.strip().lower()
    if not netloc:
        return None
    name, port = split_host_and_port(netloc)
    if port is None:
        if ":" in name and not name.startswith("["):
            return None  # a bare IPv6 address or a bad port
        port = default_port
    name = name[1:-1] if name.startswith("[") and name.endswith("]") else name
    return (name, port) if name and 0 < port < 65536 else None


def _is_ip(name: str) -> bool:
    try:
        ipaddress.ip_address(name)
    except ValueError:
        return False
    return True


class Allowed:
    """The names (with their ports) a server on ``address``:``port`` answers
    to: ``localhost``, ``127.0.0.1`` and ``address`` at ``port``, and each
    of ``extra`` (``name`` or ``name:port``; without a port, ``port``).
    Bound to every interface (``0.0.0.0``, ``::``), any IP address at
    ``port`` too: a rebinding page has a name, and a request naming an
    address was sent by a page of that address. ``what`` names ``extra``
    in the error for an entry that is not a host."""

    def __init__(
        self,
        address: str,
        port: int,
        extra: list[str] | tuple[str, ...] = (),
        what: str = "allow_hosts",
    ):
        if not isinstance(port, int) or not 0 < port < 65536:
            raise ValueError(f"port={port!r} must be an integer from 1 to 65535")
        self.port = port
        self.any_ip = address in WILDCARDS
        names = ["localhost", "127.0.0.1"]
        if not self.any_ip:
            names.append(address)
        pairs = [(n.lower().strip("[]"), port) for n in names]
        for text in extra:
            pair = _name_port(str(text), port)
            if pair is None or "*" in pair[0]:
                raise ValueError(f"{what}: {text!r} is not a host name nor name:port")
            pairs.append(pair)
        self.pairs = frozenset(pairs)

    def host(self, value: str | None) -> bool:
        """Whether a ``Host`` header names this server."""
        pair = _name_port(value or "", 80)
        if pair is None:
            return False
        return pair in self.pairs or (self.any_ip and pair[1] == self.port and _is_ip(pair[0]))

    def origin(self, value: str | None, host: str | None) -> bool:
        """Whether a page of ``Origin`` ``value`` may use a request for
        ``host`` (already allowed): no ``Origin``, the same as the host, or
        an allowed name."""
        if value is None:
            return True
        try:
            parts = urlsplit(value.strip())
            netloc = parts.netloc
        except ValueError:
            return False
        if parts.scheme not in ("http", "https") or "@" in netloc:
            return False
        pair = _name_port(netloc, 443 if parts.scheme == "https" else 80)
        return pair is not None and (pair in self.pairs or pair == _name_port(host or "", 80))

    def origins(self) -> list[str]:
        """The allowed names as ``name:port`` for Bokeh's websocket origin
        allow-list (its own check, behind this one)."""
        return sorted(f"[{n}]:{p}" if ":" in n else f"{n}:{p}" for n, p in self.pairs)

    def __str__(self) -> str:
        return ", ".join(self.origins()) + (f", any IP address:{self.port}" if self.any_ip else "")


class _Foreign(Matcher):
    """Matches the requests the explorer refuses."""

    def __init__(self, allowed: Allowed):
        self.allowed = allowed

    def match(self, request: HTTPServerRequest) -> dict | None:
        host = request.headers.get("Host")
        if self.allowed.host(host) and self.allowed.origin(request.headers.get("Origin"), host):
            return None
        log.warning(
            "refused %s %s for Host %r, Origin %r: this explorer answers to %s",
            request.method,
            request.path,
            host,
            request.headers.get("Origin"),
            self.allowed,
        )
        return {}


class Refused(RequestHandler):
    """403 and one line of text, for every method."""

    def initialize(self, allowed: Allowed) -> None:
        self.allowed = allowed

    def prepare(self) -> None:
        self.set_status(403)
        self.set_header("Content-Type", "text/plain; charset=utf-8")
        self.set_header("X-Content-Type-Options", "nosniff")
        self.set_header("Cache-Control", "no-store")
        self.finish(
            f"403: this islider explorer answers only to {self.allowed} "
            "(another name: islider explore --allow-host NAME)\n"
        )


def refuse_other_hosts(app: Application, allowed: Allowed) -> None:
    """Make ``app`` refuse (403) every request whose ``Host`` or ``Origin``
    ``allowed`` does not allow: a rule ahead of all its routes."""
    router = app.default_router
    rule = router.process_rule(Rule(_Foreign(allowed), Refused, {"allowed": allowed}))
    router.rules.insert(0, rule)


__all__ = ["Allowed", "Refused", "WILDCARDS", "refuse_other_hosts"]
