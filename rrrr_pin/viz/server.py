"""A meshcat server that listens on 127.0.0.1 only, run in a thread that is always shut down.

meshcat 0.3.2's own server (``meshcat.Visualizer()``, ``meshcat-server``) calls tornado's
``listen(port)`` without an address, so its web page is served on every interface although
it prints ``127.0.0.1``. :class:`LoopbackServer` subclasses its
:class:`~meshcat.servers.zmqserver.ZMQWebSocketBridge` so that the HTTP/websocket server and
the zmq socket both bind the loopback address, runs its tornado loop in a daemon thread of
this process (so no server process can outlive it) and closes every socket in
:meth:`LoopbackServer.close`. :func:`connect` gives a ``meshcat.Visualizer`` that talks to it
without printing anything, and whose requests time out instead of hanging.
"""

from __future__ import annotations

import asyncio
import threading

import meshcat
import tornado.web
import zmq
from meshcat.servers import zmqserver

from ..errors import ViewerError

__all__ = ["HOST", "LoopbackServer", "connect", "REQUEST_TIMEOUT"]

HOST = "127.0.0.1"
REQUEST_TIMEOUT = 20.0
"""Seconds a request to the server (a scene command, the static export) may take."""
START_TIMEOUT = 10.0  # s
THREAD_NAME = "rrrr-pin-meshcat"


class _QuietWebSocketHandler(zmqserver.WebSocketHandler):
    """meshcat's websocket handler without its ``opened:``/``closed:`` prints."""

    def open(self):  # noqa: D102
        self.bridge.websocket_pool.add(self)
        self.bridge.send_scene(self)

    def on_close(self):  # noqa: D102
        self.bridge.websocket_pool.discard(self)

    def check_origin(self, origin):  # noqa: D102
        return True  # the static page and the socket share the loopback origin


class _NoFavicon(tornado.web.RequestHandler):
    """Answer browsers' favicon request with 204, so tornado logs no 404 warning."""

    def get(self):  # noqa: D102
        self.set_status(204)


class _LoopbackApplication(tornado.web.Application):
    """A tornado application whose ``listen`` binds 127.0.0.1 and keeps its server."""

    http_server = None

    def listen(self, port, address=HOST, **kwargs):  # noqa: D102
        self.http_server = super().listen(port, address=HOST, **kwargs)
        return self.http_server


class _LoopbackBridge(zmqserver.ZMQWebSocketBridge):
    """meshcat's zmq-to-websocket bridge bound to 127.0.0.1 (HTTP, websocket and zmq)."""

    def make_app(self):  # noqa: D102
        return _LoopbackApplication([
            (r"/static/(.*)", zmqserver.StaticFileHandlerNoCache,
             {"path": zmqserver.VIEWER_ROOT, "default_filename": zmqserver.VIEWER_HTML}),
            (r"/", _QuietWebSocketHandler, {"bridge": self}),
            (r"/favicon.ico", _NoFavicon),
        ])

    def setup_zmq(self, url):  # noqa: D102
        socket = self.context.socket(zmq.REP)
        socket.setsockopt(zmq.LINGER, 0)
        socket.bind(url)
        endpoint = socket.getsockopt(zmq.LAST_ENDPOINT).decode("ascii")  # the port chosen for '*'
        stream = zmqserver.ZMQStream(socket)
        stream.on_recv(self.handle_zmq)
        return socket, stream, endpoint


class LoopbackServer:
    """A meshcat server on 127.0.0.1, serving in a thread of this process until :meth:`close`.

    Args:
        port: TCP port of the web page and websocket; 0 lets the system choose a free one.

    Attributes:
        port: the web port in use.
        web_url: ``http://127.0.0.1:PORT/static/``, the page to open.
        zmq_url: ``tcp://127.0.0.1:PORT`` of the scene commands.

    Raises:
        ViewerError: the port is busy or out of range, or the server did not come up
            within 10 s.

    Use as a context manager, or call :meth:`close` (idempotent) in a ``finally``.

    """

    def __init__(self, *, port: int = 0) -> None:
        if not isinstance(port, int) or isinstance(port, bool) or not 0 <= port <= 65535:
            raise ViewerError(f"port {port!r} is not a TCP port number (0..65535)")
        self._ready = threading.Event()
        self._failure: str | None = None
        self._bridge: _LoopbackBridge | None = None
        self._loop = None
        self._closed = False
        self._thread = threading.Thread(target=self._serve, args=(port,), name=THREAD_NAME, daemon=True)
        self._thread.start()
        if not self._ready.wait(START_TIMEOUT):
            self.close()
            raise ViewerError(f"the meshcat server on {HOST}:{port} did not come up in {START_TIMEOUT:g} s")
        if self._failure is not None:
            self._thread.join(START_TIMEOUT)
            raise ViewerError(self._failure)
        bridge = self._bridge
        sockets = list(bridge.app.http_server._sockets.values())
        self.port = int(sockets[0].getsockname()[1])
        self.web_url = f"http://{HOST}:{self.port}/static/"
        self.zmq_url = bridge.zmq_url

    def _serve(self, port: int) -> None:
        loop = asyncio.new_event_loop()
        asyncio.set_event_loop(loop)
        try:
            self._bridge = self._start_bridge(port)
            if self._bridge is None:
                return
            self._loop = self._bridge.ioloop
            self._loop.add_callback(self._ready.set)
            self._loop.start()
        finally:
            self._ready.set()
            self._release()
            loop.close()

    def _start_bridge(self, port: int) -> _LoopbackBridge | None:
        """The bound bridge, or None with ``self._failure`` set (nothing left bound)."""
        bridge = _LoopbackBridge.__new__(_LoopbackBridge)
        bridge.context = zmq.Context()  # its own, so that closing can wait for the socket to go
        try:
            bridge.__init__(zmq_url=f"tcp://{HOST}:*", host=HOST, port=port)
            return bridge
        except OSError as exc:
            why = "is busy" if exc.errno in (98, 48) else f"cannot be bound ({exc.strerror or exc})"
            self._failure = f"port {port} on {HOST} {why}; choose another with --port"
        except zmq.ZMQError as exc:
            self._failure = f"the meshcat zmq socket on {HOST} cannot be bound ({exc})"
        if getattr(bridge, "zmq_stream", None) is not None:  # bound before the web port failed
            bridge.zmq_stream.close(linger=0)
        bridge.context.term()
        return None

    def _release(self) -> None:
        """Close the HTTP server, the websockets and the zmq socket (in the server thread)."""
        bridge = self._bridge
        if bridge is None:
            return
        for websocket in list(bridge.websocket_pool):
            websocket.close()
        server = getattr(bridge.app, "http_server", None)
        if server is not None:
            server.stop()
        bridge.zmq_stream.close(linger=0)
        bridge.context.term()  # returns once the zmq socket is really closed
        self._bridge = None

    @property
    def running(self) -> bool:
        """True while the server thread serves."""
        return self._thread.is_alive() and not self._closed

    def close(self) -> None:
        """Stop serving and release the ports; waits for the server thread (idempotent)."""
        if self._closed:
            return
        self._closed = True
        if self._loop is not None:
            self._loop.add_callback(self._loop.stop)
        self._thread.join(START_TIMEOUT)

    def __enter__(self) -> LoopbackServer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        state = "running" if self.running else "closed"
        return f"<LoopbackServer {getattr(self, 'web_url', '?')} {state}>"


class _Window(meshcat.visualizer.ViewerWindow):
    """A meshcat client window for a known server: no prints, no hanging requests."""

    def __init__(self, zmq_url: str, web_url: str, *, timeout: float = REQUEST_TIMEOUT) -> None:
        self.server_proc = None
        self.zmq_url = zmq_url
        self.web_url = web_url
        self.timeout_ms = int(timeout * 1000)
        self.connect_zmq()

    def connect_zmq(self):  # noqa: D102
        self.zmq_socket = self.context.socket(zmq.REQ)
        self.zmq_socket.setsockopt(zmq.LINGER, 0)
        self.zmq_socket.setsockopt(zmq.RCVTIMEO, self.timeout_ms)
        self.zmq_socket.setsockopt(zmq.SNDTIMEO, self.timeout_ms)
        self.zmq_socket.connect(self.zmq_url)

    def _request(self, call):
        try:
            return call()
        except zmq.Again:
            raise ViewerError(f"the meshcat server at {self.zmq_url} did not answer "
                              f"within {self.timeout_ms / 1000:g} s") from None
        except zmq.ZMQError as exc:
            raise ViewerError(f"the meshcat server at {self.zmq_url} failed: {exc}") from None

    def send(self, command):  # noqa: D102
        return self._request(lambda: super(_Window, self).send(command))

    def get_scene(self):  # noqa: D102
        return self._request(lambda: super(_Window, self).get_scene())

    def close(self) -> None:
        """Close the client socket."""
        self.zmq_socket.close(linger=0)


def connect(server: LoopbackServer, *, timeout: float = REQUEST_TIMEOUT) -> meshcat.Visualizer:
    """A ``meshcat.Visualizer`` talking to ``server``; requests time out after ``timeout`` [s].

    Close it with ``visualizer.close()`` (the server stays up).
    """
    if not server.running:
        raise ViewerError(f"the meshcat server {server.web_url} is closed")
    return meshcat.Visualizer(window=_Window(server.zmq_url, server.web_url, timeout=timeout))
