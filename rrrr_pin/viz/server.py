"""A meshcat server that listens on 127.0.0.1 only, run in a thread that is always shut down.

meshcat 0.3.2's own server (``meshcat.Visualizer()``, ``meshcat-server``) calls tornado's
``listen(port)`` without an address, so its web page is served on every interface although
it prints ``127.0.0.1``. :class:`LoopbackServer` subclasses its
:class:`~meshcat.servers.zmqserver.ZMQWebSocketBridge` so that the HTTP/websocket server and
the zmq socket both bind the loopback address, runs its tornado loop in a daemon thread of
this process (so no server process can outlive it) and closes every socket in
:meth:`LoopbackServer.close`. :func:`connect` gives a ``meshcat.Visualizer`` that talks to it
without printing anything, and whose requests time out instead of hanging.

Binding 127.0.0.1 keeps other machines out, but not web pages: any page the user visits can
make the browser open ``ws://127.0.0.1:PORT/``, and a page on a domain whose DNS answer is
switched to 127.0.0.1 (DNS rebinding) can read the server's answers as same-origin. So the
server also refuses, with 403 and one ``WARNING`` line on the ``rrrr_pin.viz.server`` logger
(no traceback, no tornado access-log line):

* any HTTP request (static files, the websocket upgrade, ``/``, the favicon, unknown paths,
  any method) whose ``Host`` header is not ``127.0.0.1:PORT`` or ``localhost:PORT``, PORT
  the bound port (case-insensitive; a missing ``Host`` is refused too). ``[::1]`` is not
  accepted: the server does not bind it.
* a websocket whose ``Origin`` header is not exactly (case-insensitive) ``http://127.0.0.1:PORT`` or
  ``http://localhost:PORT`` (the viewer's own page). ``Origin: null`` (sandboxed frames,
  ``file://`` pages) is refused.

A websocket **without** an ``Origin`` header is accepted. Browsers always send ``Origin`` on
a websocket handshake (RFC 6455, section 4.1) and a page cannot remove it, so a missing
``Origin`` means a non-browser program on this machine; such a program could as well send the
scene commands to the zmq port, which has no authentication at all (it is loopback-only).
Refusing it would only break local tools and scripts, not stop an attacker.

``GET /`` (not a websocket upgrade) redirects (302) to ``/static/``, the viewer's page (meshcat's
``index.html``, with ``page_html`` put before its ``</body>`` when given: the overlay); the
page's own websocket, opened at ``ws://HOST:PORT/``, works as in meshcat. A websocket message
that is not the page's answer to ``capture_image`` (``{"type": "img", "data": "data:...;base64,..."}``
while a capture is pending) is dropped; the first one of each connection is logged with one
``WARNING`` line, later ones at ``DEBUG``, never with a traceback.
"""

from __future__ import annotations

import asyncio
import base64
import json
import logging
import re
import threading
from pathlib import Path

import tornado.web
import tornado.websocket
import zmq
from meshcat.servers import zmqserver

from ..errors import ViewerError

__all__ = ["HOST", "LoopbackServer", "REQUEST_TIMEOUT", "START_TIMEOUT", "THREAD_NAME", "VIEWER_PATH"]

HOST = "127.0.0.1"
REQUEST_TIMEOUT = 20.0
"""Seconds a request to the server (a scene command, the static export) may take."""
START_TIMEOUT = 10.0  # s
THREAD_NAME = "rrrr-pin-meshcat"
VIEWER_PATH = "/static/"
"""Path of the viewer's page; ``GET /`` redirects there."""

log = logging.getLogger("rrrr_pin.viz.server")


def _own_hosts(port: int) -> frozenset[str]:
    """The ``Host`` header values of requests to this server on ``port`` (lower case)."""
    return frozenset({f"{HOST}:{port}", f"localhost:{port}"})


def _own_origins(port: int) -> frozenset[str]:
    """The ``Origin`` header values of the viewer's own page on ``port`` (lower case)."""
    return frozenset(f"http://{host}" for host in _own_hosts(port))


def _refuse(handler: tornado.web.RequestHandler, why: str) -> None:
    """Answer 403 and log one warning line; tornado's access log skips the request."""
    handler.refused = True
    request = handler.request
    log.warning("refused %s %r from %s: %s", request.method, request.uri, request.remote_ip, why)
    handler.set_status(403)
    handler.finish("Forbidden\n")


def _image_bytes(message) -> bytes | None:
    """The image in the page's answer to ``capture_image``, or None if ``message`` is not one."""
    try:
        reply = json.loads(message)
        mime, code = reply["data"].split(",", 1)
        if reply.get("type") != "img" or not mime.startswith("data:image/"):
            return None
        return base64.b64decode(code, validate=True)
    except Exception:  # anything a client sends: not JSON, not UTF-8, not a dict, bad base64...
        return None


class _AnyMethod(tuple):
    """``SUPPORTED_METHODS`` that contains every method, so that all of them get the 403."""

    def __contains__(self, method) -> bool:
        return True


class _QuietWebSocketHandler(zmqserver.WebSocketHandler):
    """meshcat's websocket handler without its prints, for the viewer's own page only.

    A plain ``GET /`` is redirected to the page; a websocket from another origin is refused;
    messages other than a pending ``capture_image`` answer are dropped.
    """

    refused = False
    _warned = False

    async def get(self, *args, **kwargs):  # noqa: D102
        if self.request.headers.get("Upgrade", "").lower() != "websocket":
            self.redirect(VIEWER_PATH)  # a browser or curl asking for http://127.0.0.1:PORT/
            return
        origin = self.request.headers.get("Origin")
        if origin is not None and not self.check_origin(origin):
            _refuse(self, f"websocket from foreign Origin {origin!r}")
            return
        await super().get(*args, **kwargs)

    def head(self, *args, **kwargs):  # noqa: D102
        self.redirect(VIEWER_PATH)

    def check_origin(self, origin):  # noqa: D102
        return origin.lower() in self.application.origins

    def open(self):  # noqa: D102
        self.bridge.websocket_pool.add(self)
        self.bridge.send_scene(self)

    def on_message(self, message):  # noqa: D102
        image = _image_bytes(message)
        if image is not None and self.bridge.capture_pending:
            self.bridge.capture_pending = False
            self.bridge.zmq_stream.send(image)
            return
        why = "not an image" if image is None else "no capture_image is pending"
        report = log.debug if self._warned else log.warning
        self._warned = True
        report("dropped a websocket message (%d %s, %s) from %s", len(message),
               "bytes" if isinstance(message, bytes) else "characters", why, self.request.remote_ip)

    def on_close(self):  # noqa: D102
        self.bridge.websocket_pool.discard(self)


class _ViewerPage(tornado.web.RequestHandler):
    """meshcat's viewer page with the server's ``page_html`` before its ``</body>`` (not cached)."""

    def initialize(self, html: str) -> None:  # noqa: D102
        self.html = html

    def get(self):  # noqa: D102
        self.set_header("Content-Type", "text/html; charset=utf-8")
        self.set_header("Cache-Control", "no-store")
        self.finish(self.html)


def _viewer_html(extra: str) -> str:
    """meshcat's ``index.html`` with ``extra`` before its last ``</body>``."""
    page = (Path(zmqserver.VIEWER_ROOT) / zmqserver.VIEWER_HTML).read_text(encoding="utf-8")
    at = page.rfind("</body>")
    return page + extra if at < 0 else page[:at] + extra + page[at:]


class _NoFavicon(tornado.web.RequestHandler):
    """Answer browsers' favicon request with 204, so tornado logs no 404 warning."""

    def get(self):  # noqa: D102
        self.set_status(204)


class _Refused(tornado.web.RequestHandler):
    """403 for a request whose ``Host`` is not this server, whatever its path and method."""

    SUPPORTED_METHODS = _AnyMethod()
    refused = False

    def initialize(self, why: str) -> None:  # noqa: D102
        self.why = why

    def prepare(self):  # noqa: D102
        _refuse(self, self.why)


class _LoopbackApplication(tornado.web.Application):
    """A tornado application bound to 127.0.0.1 that serves only requests addressed to it.

    Until ``listen`` has bound the port, ``hosts`` and ``origins`` are empty (all refused).
    """

    http_server = None
    port: int | None = None
    hosts: frozenset[str] = frozenset()
    origins: frozenset[str] = frozenset()

    def listen(self, port, address=HOST, **kwargs):  # noqa: D102
        self.http_server = super().listen(port, address=HOST, **kwargs)
        (self.port,) = {sock.getsockname()[1] for sock in self.http_server._sockets.values()}
        self.hosts = _own_hosts(self.port)
        self.origins = _own_origins(self.port)
        return self.http_server

    def find_handler(self, request, **kwargs):  # noqa: D102
        host = request.headers.get("Host")  # several Host headers come joined by ',': refused
        if host is None or host.lower() not in self.hosts:
            return self.get_handler_delegate(request, _Refused, {"why": f"foreign Host {host!r}"})
        return super().find_handler(request, **kwargs)

    def log_request(self, handler):  # noqa: D102
        if not getattr(handler, "refused", False):  # refusals have logged their own line
            super().log_request(handler)


class _LoopbackBridge(zmqserver.ZMQWebSocketBridge):
    """meshcat's zmq-to-websocket bridge bound to 127.0.0.1 (HTTP, websocket and zmq).

    ``capture_pending`` is true from a ``capture_image`` command until a page answers it, so
    that an unasked (or second) answer is not sent on the zmq socket, which expects none.
    Writes to a websocket that went away drop it instead of logging a traceback.
    """

    capture_pending = False
    page_html = ""

    def handle_zmq(self, frames):  # noqa: D102
        if frames and frames[0] == b"capture_image":
            self.capture_pending = True
        super().handle_zmq(frames)

    def _write(self, websocket, data: bytes) -> None:
        try:
            future = websocket.write_message(data, binary=True)
        except tornado.websocket.WebSocketClosedError:
            self.websocket_pool.discard(websocket)
            return
        future.add_done_callback(lambda f: f.cancelled() or f.exception())  # retrieve, not log

    def forward_to_websockets(self, frames):  # noqa: D102
        cmd, path, data = frames
        for websocket in list(self.websocket_pool):
            self._write(websocket, data)

    def send_scene(self, websocket):  # noqa: D102
        for node in zmqserver.walk(self.tree):
            for data in (node.object, *node.properties, node.transform, node.animation):
                if data is not None:
                    self._write(websocket, data)

    def make_app(self):  # noqa: D102
        index = rf"/static/(?:{re.escape(zmqserver.VIEWER_HTML)})?"
        page = [(index, _ViewerPage, {"html": _viewer_html(self.page_html)})]
        return _LoopbackApplication([
            *(page if self.page_html else []),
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
        page_html: HTML put before the ``</body>`` of the viewer's page (e.g. a script), or "".

    Attributes:
        port: the web port in use.
        web_url: ``http://127.0.0.1:PORT/static/``, the page to open.
        zmq_url: ``tcp://127.0.0.1:PORT`` of the scene commands.

    Raises:
        ViewerError: the port is busy or out of range, or the server did not come up
            within 10 s.

    Use as a context manager, or call :meth:`close` (idempotent) in a ``finally``.

    """

    def __init__(self, *, port: int = 0, page_html: str = "") -> None:
        if not isinstance(port, int) or isinstance(port, bool) or not 0 <= port <= 65535:
            raise ViewerError(f"port {port!r} is not a TCP port number (0..65535)")
        self._ready = threading.Event()
        self._failure: str | None = None
        self._bridge: _LoopbackBridge | None = None
        self._loop = None
        self._closed = False
        self._page_html = str(page_html)
        self._thread = threading.Thread(target=self._serve, args=(port,), name=THREAD_NAME, daemon=True)
        self._thread.start()
        if not self._ready.wait(START_TIMEOUT):
            self.close()
            raise ViewerError(f"the meshcat server on {HOST}:{port} did not come up in {START_TIMEOUT:g} s")
        if self._failure is not None:
            self._thread.join(START_TIMEOUT)
            raise ViewerError(self._failure)
        bridge = self._bridge
        self.port = int(bridge.app.port)
        self.web_url = bridge.web_url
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
        bridge.page_html = self._page_html
        try:
            bridge.__init__(zmq_url=f"tcp://{HOST}:*", host=HOST, port=port)
            bridge.fileserver_port = bridge.app.port  # meshcat keeps the 0 asked for
            bridge.web_url = f"http://{HOST}:{bridge.app.port}{VIEWER_PATH}"  # its ``url`` answer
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
