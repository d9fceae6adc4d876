"""A quiet viser server bound to localhost, and the page set-up every view shares.

viser's own default is ``0.0.0.0:8080``, which exposes the scene to the
network; here the default is ``127.0.0.1`` on a port the OS picks (port 0).
Websockets from pages of another origin are refused, and clients that hang up
mid-handshake leave no traceback (:mod:`._handshake`).
viser prints a banner and "Server stopped" on stdout with ``rich``; both are
swallowed so that stdout carries only what our commands print (the URL).
"""

from __future__ import annotations

import contextlib
import io
import socket
import threading

from ..errors import InputError

__all__ = ["ViewServer", "import_viser", "serve_until_interrupt", "url_of"]

_WILDCARD_LOOPBACK = {"0.0.0.0": "127.0.0.1", "": "127.0.0.1", "::": "::1"}


def import_viser():
    """``import viser``, or a :class:`~cspace_ompl.errors.MissingDependencyError` that
    names the ``pip install`` line of the ``view`` extra."""
    from .._optional import require

    return require("viser", feature="the viewer")


def url_of(host: str, port: int) -> str:
    """``http://host:port``, an IPv6 literal in brackets (``http://[::1]:8080``)."""
    h = host.strip()
    if ":" in h and not h.startswith("["):
        h = f"[{h}]"
    return f"http://{h}:{int(port)}"


def _check_bind(host: str, port: int) -> int:
    """Bind ``host:port`` once ourselves: viser retries an address it cannot bind forever.

    Returns the port bound (with ``port`` 0, a free one the OS chose).
    """
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
    except OSError as exc:
        raise InputError(
            f"--host {host}: {exc.strerror or exc}", hint="e.g. --host 127.0.0.1"
        ) from None
    family, kind, proto, _, addr = infos[0]
    with socket.socket(family, kind, proto) as sock:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            sock.bind(addr)
        except OSError as exc:
            raise InputError(
                f"cannot listen on {host}:{port}: {exc.strerror or exc}",
                hint="choose another --host or --port (no --port: a free one)",
            ) from None
        return int(sock.getsockname()[1])


class ViewServer:
    """A viser server on ``host:port`` (port 0: a free port chosen by the OS).

    Attributes
    ----------
    server : viser.ViserServer
    url : str
        ``http://host:port`` (IPv6 in brackets).
    local_url : str
        The URL a browser on this machine opens: :attr:`url`, or for a
        wildcard bind (``0.0.0.0``, ``::``) its loopback address.

    Notes
    -----
    A context manager: leaving it stops the server and joins viser's event
    loop thread, so no socket stays open after a test or a screenshot.

    The port is chosen (and registered with the Origin check) before viser
    binds it, so no websocket reaches the scene unchecked; if another process
    takes the port in between, viser moves to the next one, and that server is
    stopped (its scene still empty) and the start retried.
    """

    def __init__(self, host: str = "127.0.0.1", port: int = 0, title: str = "cspace_ompl") -> None:
        if not 0 <= int(port) <= 65535:
            raise InputError(f"--port {port} is not a TCP port", hint="use 0..65535 (0: any free)")
        host = host.strip()
        if host.startswith("[") and host.endswith("]"):  # --host [::1], as in a URL
            host = host[1:-1]
        self.host = host
        self._stopped = True
        self._start(host, int(port))
        self.url = url_of(host, self.port)
        self.local_url = url_of(_WILDCARD_LOOPBACK.get(host, host), self.port)
        self.server.gui.configure_theme(
            control_layout="floating",
            control_width="medium",
            show_logo=False,
            show_share_button=False,
            titlebar_content=None,
        )
        from ._slider_keys import keep_keys_on_sliders

        keep_keys_on_sliders(self.server.gui)
        self.lock = threading.RLock()  # GUI callbacks run on viser's thread pool

    def _start(self, host: str, port: int, attempts: int = 5) -> None:
        from ._handshake import guard, unguard

        viser = import_viser()
        for _ in range(attempts):
            wanted = _check_bind(host, port)
            self._policy = guard(host, wanted)
            try:
                with contextlib.redirect_stdout(io.StringIO()):
                    self.server = viser.ViserServer(host=host, port=wanted, verbose=False)
            except BaseException:
                unguard(self._policy)
                raise
            self._stopped = False
            self.port = int(self.server.get_port())
            if self.port == wanted:
                return
            # viser moved to the next port (taken since we looked): it serves
            # there unchecked, with an empty scene, until this stop.
            self.stop()
            if port:
                raise InputError(f"port {port} on {host} is in use", hint="choose another --port")
        raise InputError(f"no free port on {host} after {attempts} tries", hint="give --port N")

    def stop(self) -> None:
        """Stop the server (idempotent), silently."""
        if self._stopped:
            return
        self._stopped = True
        from ._handshake import unguard

        with contextlib.redirect_stdout(io.StringIO()):
            self.server.stop()
        unguard(self._policy)

    def __enter__(self) -> ViewServer:
        return self

    def __exit__(self, *exc) -> None:
        self.stop()

    def set_camera(self, position, look_at, up=(0.0, 0.0, 1.0), fov_deg: float = 50.0) -> None:
        """The camera every new client starts with (and existing clients now)."""
        import numpy as np

        cam = self.server.initial_camera
        cam.position = tuple(float(v) for v in position)
        cam.look_at = tuple(float(v) for v in look_at)
        cam.up = tuple(float(v) for v in up)
        cam.fov = float(np.radians(fov_deg))
        for client in self.server.get_clients().values():
            client.camera.position = cam.position
            client.camera.look_at = cam.look_at
            client.camera.up_direction = cam.up
            client.camera.fov = cam.fov


def serve_until_interrupt(page) -> None:
    """Keep ``page`` (anything with ``stop()``) served until Ctrl-C, then stop it."""
    import time

    try:
        while True:
            time.sleep(0.5)
    except KeyboardInterrupt:
        pass
    finally:
        page.stop()
