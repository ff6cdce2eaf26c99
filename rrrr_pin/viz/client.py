"""A meshcat client for a :class:`~rrrr_pin.viz.server.LoopbackServer`: no prints, no hanging requests."""

from __future__ import annotations

import meshcat
import zmq

from ..errors import ViewerError
from .server import REQUEST_TIMEOUT, LoopbackServer

__all__ = ["connect"]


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
