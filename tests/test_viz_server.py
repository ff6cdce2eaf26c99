"""The meshcat server's guards: Host and Origin checks, ``/`` redirect, malformed messages.

Real servers on 127.0.0.1 and real HTTP / websocket clients; no browser. Every network wait is
bounded by ``TIMEOUT`` seconds and every server is closed by its fixture.
"""

from __future__ import annotations

import asyncio
import base64
import http.client
import json
import logging
import socket
import time

import meshcat.geometry as g
import pytest
import tornado.httpclient
import tornado.websocket
import umsgpack
import zmq

from rrrr_pin.viz.client import connect
from rrrr_pin.viz.server import LoopbackServer

TIMEOUT = 5.0  # s, for every request, connection and message
LOGGER = "rrrr_pin.viz.server"
BOX = g.Box([0.1, 0.1, 0.1])


@pytest.fixture
def server():
    with LoopbackServer() as instance:
        vis = connect(instance, timeout=TIMEOUT)
        try:
            vis["/x"].set_object(BOX)
            instance.vis = vis
            yield instance
        finally:
            vis.close()


def _other_port(port: int) -> int:
    return port + 1 if port < 65535 else port - 1


def _http(port: int, path: str, host: str | None, method: str = "GET", headers=()):
    """(status, headers, body) of one request to 127.0.0.1:port with this Host header."""
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=TIMEOUT)
    try:
        conn.putrequest(method, path, skip_host=True, skip_accept_encoding=True)
        if host is not None:
            conn.putheader("Host", host)
        for name, value in headers:
            conn.putheader(name, value)
        conn.endheaders()
        response = conn.getresponse()
        return response.status, dict(response.getheaders()), response.read()
    finally:
        conn.close()


def _run(coro):
    return asyncio.run(asyncio.wait_for(coro, 4 * TIMEOUT))


async def _ws(port: int, origin: str | None, host: str | None = None):
    headers = {}
    if origin is not None:
        headers["Origin"] = origin
    if host is not None:
        headers["Host"] = host
    request = tornado.httpclient.HTTPRequest(f"ws://127.0.0.1:{port}/", headers=headers,
                                             connect_timeout=TIMEOUT, request_timeout=TIMEOUT)
    return await asyncio.wait_for(tornado.websocket.websocket_connect(request), TIMEOUT)


async def _read(conn) -> bytes:
    message = await asyncio.wait_for(conn.read_message(), TIMEOUT)
    assert message is not None, "the server closed the websocket"
    return message


def _settle(server) -> None:
    """Wait until the server has finished (and logged) every earlier request: it is one thread."""
    assert _http(server.port, "/static/", f"127.0.0.1:{server.port}")[0] == 200


def _warnings(caplog) -> list[logging.LogRecord]:
    return [r for r in caplog.records if r.levelno >= logging.WARNING]


def _assert_no_traceback(caplog, capfd) -> None:
    out, err = capfd.readouterr()
    assert "Traceback" not in err and "Traceback" not in out
    assert out == ""
    assert "Traceback" not in caplog.text
    assert not [r for r in caplog.records if r.exc_info]


# ----------------------------------------------------------------------------- websocket Origin


@pytest.mark.parametrize("own", ["127.0.0.1", "localhost"])
def test_own_origin_gets_the_scene(server, own):
    async def scenario():
        conn = await _ws(server.port, f"http://{own}:{server.port}")
        try:
            message = await _read(conn)
        finally:
            conn.close()
        return message

    message = _run(scenario())
    assert isinstance(message, bytes)
    command = umsgpack.unpackb(message)
    assert command["type"] == "set_object" and command["path"] == "/x"


def _foreign_origins(port: int) -> list[str]:
    return ["http://evil.example", f"http://127.0.0.1:{_other_port(port)}", f"http://localhost:{_other_port(port)}",
            "null", f"https://127.0.0.1:{port}", f"http://127.0.0.1:{port}.evil.example",
            f"http://evil.example:{port}", "http://127.0.0.1"]


def test_foreign_origins_are_refused_with_one_log_line(server, caplog, capfd):
    for origin in _foreign_origins(server.port):
        caplog.clear()

        async def scenario(origin=origin):
            with pytest.raises(tornado.httpclient.HTTPClientError) as refused:
                conn = await _ws(server.port, origin)
                conn.close()
            return refused.value.code

        assert _run(scenario()) == 403, origin
        _settle(server)
        warnings = _warnings(caplog)
        assert len(warnings) == 1, (origin, [r.getMessage() for r in warnings])
        assert warnings[0].name == LOGGER and "Origin" in warnings[0].getMessage()
    _assert_no_traceback(caplog, capfd)
    # and the own page still connects afterwards
    assert _run(_first_message(server.port, f"http://127.0.0.1:{server.port}"))


async def _first_message(port: int, origin: str | None) -> bytes:
    conn = await _ws(port, origin)
    try:
        return await _read(conn)
    finally:
        conn.close()


def test_missing_origin_is_accepted(server):
    """A non-browser client sends no Origin; browsers always do (see the module docstring)."""
    assert umsgpack.unpackb(_run(_first_message(server.port, None)))["path"] == "/x"


def test_dns_rebinding_websocket_is_refused(server, caplog):
    """Origin equal to Host, both foreign: tornado alone would accept it as same-origin."""
    host = f"evil.example:{server.port}"

    async def scenario():
        with pytest.raises(tornado.httpclient.HTTPClientError) as refused:
            conn = await _ws(server.port, f"http://{host}", host=host)
            conn.close()
        return refused.value.code

    assert _run(scenario()) == 403
    _settle(server)
    assert [r.name for r in _warnings(caplog)] == [LOGGER]
    assert "Host" in _warnings(caplog)[0].getMessage()


# ----------------------------------------------------------------------------- HTTP Host


@pytest.mark.parametrize("path", ["/static/", "/", "/favicon.ico", "/static/main.min.js", "/nowhere"])
@pytest.mark.parametrize("host", ["evil.example", "evil.example:{port}", "127.0.0.1", "127.0.0.1:{other}",
                                  "localhost", "[::1]:{port}", "127.0.0.1:{port}.evil.example", ""])
def test_foreign_host_is_refused_with_one_log_line(server, caplog, capfd, path, host):
    host = host.format(port=server.port, other=_other_port(server.port))
    status, _, body = _http(server.port, path, host)
    assert status == 403
    assert b"Traceback" not in body
    _settle(server)
    warnings = _warnings(caplog)
    assert len(warnings) == 1 and warnings[0].name == LOGGER, [r.getMessage() for r in warnings]
    assert "Host" in warnings[0].getMessage()
    _assert_no_traceback(caplog, capfd)


@pytest.mark.parametrize("method", ["POST", "HEAD", "PUT", "PROPFIND"])
def test_foreign_host_is_refused_whatever_the_method(server, caplog, method):
    status, _, _ = _http(server.port, "/static/", "evil.example", method=method, headers=[("Content-Length", "0")])
    assert status == 403
    _settle(server)
    assert [r.name for r in _warnings(caplog)] == [LOGGER]


def test_missing_host_is_refused(server):
    with socket.create_connection(("127.0.0.1", server.port), timeout=TIMEOUT) as sock:
        sock.sendall(b"GET /static/ HTTP/1.0\r\n\r\n")
        reply = b""
        while chunk := sock.recv(4096):
            reply += chunk
    assert reply.startswith(b"HTTP/1.0 403") or reply.startswith(b"HTTP/1.1 403"), reply[:40]


@pytest.mark.parametrize("own", ["127.0.0.1:{port}", "localhost:{port}", "LOCALHOST:{port}"])
def test_own_host_is_served(server, caplog, own):
    host = own.format(port=server.port)
    status, _, body = _http(server.port, "/static/", host)
    assert status == 200 and b"<html" in body.lower()
    status, headers, _ = _http(server.port, "/", host)
    assert status == 302 and headers["Location"].endswith("/static/")
    status, headers, _ = _http(server.port, "/", host, method="HEAD")
    assert status == 302 and headers["Location"].endswith("/static/")
    assert _http(server.port, "/favicon.ico", host)[0] == 204
    _settle(server)
    assert _warnings(caplog) == []


def test_root_redirect_for_curl(server):
    """What ``curl http://127.0.0.1:PORT/`` sends."""
    status, headers, _ = _http(server.port, "/", f"127.0.0.1:{server.port}",
                               headers=[("User-Agent", "curl/8.0"), ("Accept", "*/*")])
    assert status == 302 and headers["Location"].endswith("/static/")


# ----------------------------------------------------------------------------- messages


GARBAGE = [
    "not json",
    bytes(range(256)) * 4,
    "[1, 2, 3]",
    '{"data": 5}',
    '{"type": "img", "data": "no comma"}',
    '{"type": "img", "data": "data:image/png;base64,!!!not base64!!!"}',
    '{"type": "img", "data": "data:image/png;base64,iVBORw0KGgo="}',  # well formed, but not asked for
]


def test_malformed_messages_are_dropped(server, caplog, capfd):
    caplog.set_level(logging.DEBUG, logger=LOGGER)
    own = f"http://127.0.0.1:{server.port}"

    async def scenario():
        first = await _ws(server.port, own)
        try:
            await _read(first)  # the scene
            for message in GARBAGE:
                await first.write_message(message, binary=isinstance(message, bytes))
            deadline = time.monotonic() + TIMEOUT
            while len([r for r in caplog.records if r.name == LOGGER]) < len(GARBAGE):
                assert time.monotonic() < deadline, "the server did not handle every message"
                await asyncio.sleep(0.02)
            # the connection is still served: a new object reaches it ...
            await asyncio.get_running_loop().run_in_executor(None, server.vis["/y"].set_object, BOX)
            update = umsgpack.unpackb(await _read(first))
            # ... and a second client still gets the whole scene
            second = await _ws(server.port, own)
            try:
                scene = [umsgpack.unpackb(await _read(second)) for _ in range(2)]
            finally:
                second.close()
        finally:
            first.close()
        return update, scene

    update, scene = _run(scenario())
    assert update["path"] == "/y"
    assert sorted(c["path"] for c in scene) == ["/x", "/y"]
    assert server.running
    _settle(server)
    ours = [r for r in caplog.records if r.name == LOGGER]
    assert len(ours) == len(GARBAGE)
    assert [r.levelno for r in ours].count(logging.WARNING) == 1  # one line per connection
    assert [r.name for r in _warnings(caplog)] == [LOGGER]
    _assert_no_traceback(caplog, capfd)


def test_capture_image_still_works(server, caplog):
    """The page's answer to ``capture_image`` reaches the zmq client; a second page's is dropped."""
    own = f"http://127.0.0.1:{server.port}"
    png = base64.b64decode("iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mP8z8DwHwAFBQIAX8jx0g"
                           "AAAABJRU5ErkJggg==")  # a 1x1 PNG
    reply = json.dumps({"type": "img", "data": "data:image/png;base64," + base64.b64encode(png).decode()})
    context = zmq.Context()
    client = context.socket(zmq.REQ)
    client.setsockopt(zmq.LINGER, 0)
    client.setsockopt(zmq.RCVTIMEO, int(TIMEOUT * 1000))
    client.connect(server.zmq_url)

    async def scenario():
        loop = asyncio.get_running_loop()
        first = await _ws(server.port, own)
        second = await _ws(server.port, own)
        try:
            await _read(first)
            await _read(second)
            command = {"type": "capture_image"}
            client.send_multipart([b"capture_image", b"", umsgpack.packb(command)])
            assert umsgpack.unpackb(await _read(first)) == command
            await first.write_message(reply)
            image = await loop.run_in_executor(None, client.recv)
            assert umsgpack.unpackb(await _read(second)) == command
            await second.write_message(reply)  # nobody asked any more: dropped
            client.send(b"url")
            url = await loop.run_in_executor(None, client.recv)
        finally:
            first.close()
            second.close()
        return image, url

    try:
        image, url = _run(scenario())
    finally:
        client.close(linger=0)
        context.term()
    assert image == png
    assert url.decode() == server.web_url
    _settle(server)
    warnings = _warnings(caplog)
    assert len(warnings) == 1 and warnings[0].name == LOGGER
    assert "no capture_image is pending" in warnings[0].getMessage()
