"""The opening handshake of our viser servers: a foreign ``Origin`` is refused, and
clients that hang up early leave no traceback.

**Origin.** A browser lets any page open a websocket to any address, and says
where the page came from in the ``Origin`` header; the server must check it.
viser accepts every origin, so a page from another site, open in a browser on
this machine, could read the whole scene (robot, obstacles, paths). Here a
websocket upgrade to one of our servers is answered ``403 Forbidden`` unless
its ``Origin`` is the served address: scheme ``http``, the served port, and
as host

* the ``--host`` given (a name is compared as a name, so a page of another
  name that resolves here -- DNS rebinding -- is refused);
* for a loopback host (``127.0.0.1``, ``localhost``, ``::1``): any of
  ``127.0.0.1``, ``localhost`` and ``[::1]``;
* for a wildcard bind (``0.0.0.0``, ``::``): those, this machine's host name,
  and any IP address of this machine (one this process can bind).

A request without ``Origin`` is accepted: browsers always send one with a
websocket, so it comes from a program (``websockets``, ``curl``), which could
send any header anyway. The check defends against pages, not programs;
anyone who can reach the port with a program sees the scene (hence the
``127.0.0.1`` default).

**Quiet hang-ups.** A client that connects and closes before sending a full
request (a port probe, a tab closed while loading) makes ``websockets`` log
"opening handshake failed" with a traceback, unless viser's own log filter
happens to be installed already (it is added on the first HTTP request). For
our servers such a handshake -- a client that went away, or sent no valid
websocket request -- ends silently (a ``DEBUG`` record on
``cspace_ompl.webview``). Everything else still propagates and is logged: an
exception from viser's request handler is also logged on
``cspace_ompl.webview`` at ``ERROR``, because viser's filter hides it.

**How it hooks in.** viser 1.1 builds its server with
``websockets.asyncio.server.serve(...)`` and passes its own
``process_request`` (its HTTP file server), so neither ``origins=`` nor a
``process_request`` of ours can be passed in. Instead
:meth:`ServerConnection.handshake` is wrapped, once per process, by
:func:`guard`: for a connection whose local address belongs to a registered
server, the wrapper puts the Origin check in front of viser's
``process_request`` and absorbs the hang-up errors (a refusal prints one
warning line per origin on stderr); connections of every
other ``websockets`` server in the process go to the original method
untouched. A server is registered *before* viser binds its port
(:class:`~._server.ViewServer` picks the port first), so no connection is
ever accepted unchecked.
"""

from __future__ import annotations

import http
import inspect
import ipaddress
import logging
import socket
import threading
import urllib.parse
from dataclasses import dataclass, field

__all__ = ["OriginPolicy", "guard", "unguard"]

_LOG = logging.getLogger("cspace_ompl.webview")
_LOOPBACK_NAMES = frozenset({"127.0.0.1", "localhost", "::1"})
_WILDCARDS = frozenset({"", "0.0.0.0", "::"})

_lock = threading.Lock()
_policies: dict[int, list[OriginPolicy]] = {}  # by port
_installed = False


def _bare(host: str) -> str:
    """``[::1]`` -> ``::1``, lower case (hosts compare case-insensitively)."""
    h = host.strip().lower()
    return h[1:-1] if h.startswith("[") and h.endswith("]") else h


def _is_loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def _ip_of_this_machine(host: str) -> bool:
    """True for an IP literal this process can bind (so, an address of this machine)."""
    try:
        ip = ipaddress.ip_address(host)
    except ValueError:
        return False
    if ip.is_loopback or ip.is_unspecified:
        return True
    family = socket.AF_INET6 if ip.version == 6 else socket.AF_INET
    try:
        with socket.socket(family, socket.SOCK_STREAM) as s:
            s.bind((str(ip), 0))
    except OSError:
        return False
    return True


@dataclass
class OriginPolicy:
    """Which ``Origin`` headers a server on ``host:port`` accepts (see the module notes).

    Attributes
    ----------
    host : str
        The bound host, bare (no brackets), lower case.
    port : int
    addresses : frozenset of str
        The local IP addresses the server listens on (empty: all, a wildcard
        bind).
    hosts : frozenset of str
        Host names and literals accepted as the ``Origin``'s host.
    """

    host: str
    port: int
    addresses: frozenset[str] = field(default_factory=frozenset)
    hosts: frozenset[str] = field(default_factory=frozenset)

    @classmethod
    def for_server(cls, host: str, port: int) -> OriginPolicy:
        h = _bare(host)
        hosts = {h}
        addresses: set[str] = set()
        if h in _WILDCARDS:
            hosts |= _LOOPBACK_NAMES | {socket.gethostname().lower()}
        else:
            if _is_loopback(h):
                hosts |= _LOOPBACK_NAMES
            try:
                infos = socket.getaddrinfo(h, port, type=socket.SOCK_STREAM)
            except OSError:
                infos = []
            addresses = {_bare(str(info[4][0])) for info in infos}
        return cls(h, int(port), frozenset(addresses), frozenset(hosts))

    @property
    def wildcard(self) -> bool:
        return self.host in _WILDCARDS

    def serves(self, local_ip: str) -> bool:
        """Whether a connection to ``local_ip`` (on :attr:`port`) reached this server."""
        ip = _bare(local_ip)
        if ip.startswith("::ffff:"):  # an IPv4 client on a dual-stack socket
            ip = ip[7:]
        return self.wildcard or ip in self.addresses

    def allows(self, origin: str | None) -> bool:
        """Whether a websocket whose ``Origin`` header is ``origin`` may connect."""
        if origin is None:
            return True
        try:
            u = urllib.parse.urlsplit(origin.strip())
            port = u.port or (80 if u.scheme == "http" else None)
        except ValueError:  # a malformed port or bracket
            return False
        host = _bare(u.hostname or "")
        if u.scheme != "http" or port != self.port or not host:
            return False
        return host in self.hosts or (self.wildcard and _ip_of_this_machine(host))


def guard(host: str, port: int) -> OriginPolicy:
    """Check the handshakes of the server that is about to listen on ``host:port``.

    Call before the server binds; returns the policy, to pass to :func:`unguard`
    when the server stops.

    Raises
    ------
    InputError
        When the installed ``websockets`` has no asyncio server to hook
        (the viewer then refuses to start rather than serve unchecked).
    """
    policy = OriginPolicy.for_server(host, port)
    with _lock:
        _install()
        _policies.setdefault(policy.port, []).append(policy)
    return policy


def unguard(policy: OriginPolicy) -> None:
    """Forget ``policy`` (its server has stopped); idempotent."""
    with _lock:
        left = [p for p in _policies.get(policy.port, []) if p is not policy]
        if left:
            _policies[policy.port] = left
        else:
            _policies.pop(policy.port, None)


def _policy_of(connection) -> OriginPolicy | None:
    sockname = connection.transport.get_extra_info("sockname")
    if not sockname or len(sockname) < 2:
        return None
    with _lock:
        for policy in _policies.get(int(sockname[1]), ()):
            if policy.serves(str(sockname[0])):
                return policy
    return None


def _install() -> None:
    """Wrap ``ServerConnection.handshake`` once (caller holds the lock)."""
    global _installed
    if _installed:
        return
    from .._optional import require

    # websockets >= 13 has the asyncio server; an older one is reported as too old
    ServerConnection = require(
        "websockets.asyncio.server", feature="the viewer's Origin check"
    ).ServerConnection
    from websockets.exceptions import InvalidHandshake

    original = ServerConnection.handshake
    # The client's fault, not ours: it hung up, or sent no valid websocket request.
    hang_ups = (InvalidHandshake, EOFError, ConnectionError)

    async def handshake(self, process_request=None, process_response=None, *args, **kwargs):
        policy = _policy_of(self)
        if policy is None:  # another server of this process: untouched
            return await original(self, process_request, process_response, *args, **kwargs)
        checked = _checked_process_request(policy, process_request)
        try:
            return await original(self, checked, process_response, *args, **kwargs)
        except hang_ups as exc:
            # Returning leaves the protocol not OPEN: websockets closes the
            # socket without logging anything.
            _LOG.debug("handshake ended by the client: %r", exc)
            return None

    handshake.__wrapped__ = original
    ServerConnection.handshake = handshake
    _installed = True


def _checked_process_request(policy: OriginPolicy, inner):
    """viser's ``process_request`` behind the Origin check, its errors logged."""

    def process_request(connection, request):
        if request.headers.get("Upgrade", "").lower() == "websocket":
            origin = request.headers.get("Origin")
            if not policy.allows(origin):
                _warn_once(origin)
                return connection.respond(
                    http.HTTPStatus.FORBIDDEN, "Forbidden: this page's Origin may not connect.\n"
                )
        if inner is None:
            return None
        try:
            response = inner(connection, request)
        except Exception:
            _LOG.error("the viewer's HTTP handler failed on %s", request.path, exc_info=True)
            raise
        if inspect.isawaitable(response):
            return _logged(response, request.path)
        return response

    return process_request


_warned: set[str | None] = set()


def _warn_once(origin: str | None) -> None:
    """One stderr line per refused origin (a page may retry in a loop)."""
    with _lock:
        if origin in _warned or len(_warned) > 100:
            return
        _warned.add(origin)
    _LOG.warning(
        "cspace-ompl: refused a websocket from Origin %r (only pages of this viewer's own "
        "address may connect)",
        origin if origin is None else origin[:200],
    )


async def _logged(awaitable, path: str):
    try:
        return await awaitable
    except Exception:
        _LOG.error("the viewer's HTTP handler failed on %s", path, exc_info=True)
        raise
