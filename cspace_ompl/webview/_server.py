"""A quiet viser server bound to localhost, and the page set-up every view shares.

viser's own default is ``0.0.0.0:8080``, which exposes the scene to the
network; here the default is ``127.0.0.1`` on a port the OS picks (port 0).
viser prints a banner and "Server stopped" on stdout with ``rich``; both are
swallowed so that stdout carries only what our commands print (the URL).
"""

from __future__ import annotations

import contextlib
import io
import socket
import threading

from ..errors import CliError

__all__ = ["ViewServer", "import_viser", "serve_until_interrupt"]


def import_viser():
    """``import viser``, or a :class:`CliError` that names the extra to install."""
    try:
        import viser
    except ImportError:
        raise CliError(
            "the viewer needs the 'viser' package",
            hint="pip install 'cspace_ompl[view]'",
        ) from None
    return viser


def _check_bind(host: str, port: int) -> None:
    """Bind ``host:port`` once ourselves: viser retries an address it cannot bind forever."""
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
    except OSError as exc:
        raise CliError(
            f"--host {host}: {exc.strerror or exc}", hint="e.g. --host 127.0.0.1"
        ) from None
    family, kind, proto, _, addr = infos[0]
    with socket.socket(family, kind, proto) as sock:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            sock.bind(addr)
        except OSError as exc:
            raise CliError(
                f"cannot listen on {host}:{port}: {exc.strerror or exc}",
                hint="choose another --host or --port (no --port: a free one)",
            ) from None


class ViewServer:
    """A viser server on ``host:port`` (port 0: a free port chosen by the OS).

    Attributes
    ----------
    server : viser.ViserServer
    url : str
        ``http://host:port``.

    Notes
    -----
    A context manager: leaving it stops the server and joins viser's event
    loop thread, so no socket stays open after a test or a screenshot.
    """

    def __init__(self, host: str = "127.0.0.1", port: int = 0, title: str = "cspace_ompl") -> None:
        viser = import_viser()
        if not 0 <= int(port) <= 65535:
            raise CliError(f"--port {port} is not a TCP port", hint="use 0..65535 (0: any free)")
        _check_bind(host, int(port))
        with contextlib.redirect_stdout(io.StringIO()):
            self.server = viser.ViserServer(host=host, port=int(port), verbose=False)
        self.host = host
        self.port = int(self.server.get_port())
        if port and self.port != int(port):  # viser moves to the next port when one is taken
            self.stop()
            raise CliError(f"port {port} on {host} is in use", hint="choose another --port")
        self.url = f"http://{host}:{self.port}"
        self.server.gui.configure_theme(
            control_layout="floating",
            control_width="medium",
            show_logo=False,
            show_share_button=False,
            titlebar_content=None,
        )
        self.lock = threading.RLock()  # GUI callbacks run on viser's thread pool
        self._stopped = False

    def stop(self) -> None:
        """Stop the server (idempotent), silently."""
        if self._stopped:
            return
        self._stopped = True
        with contextlib.redirect_stdout(io.StringIO()):
            self.server.stop()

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
