"""The arm in meshcat: scenes, HTML export, a live server bound to 127.0.0.1.

Imports meshcat and tornado: import this subpackage only where a scene is drawn.
"""

from __future__ import annotations

from .scene import (
    GHOST_COLOURS,
    GHOST_OPACITY,
    MAX_FRAMES,
    TARGET_COLOUR,
    TRAIL_COLOUR,
    Arm,
    ArmViewer,
    Scene,
    draw,
    export_html,
    serve,
    thin,
)
from .server import HOST, REQUEST_TIMEOUT, LoopbackServer, connect

__all__ = [
    "Arm",
    "Scene",
    "ArmViewer",
    "draw",
    "export_html",
    "serve",
    "thin",
    "MAX_FRAMES",
    "GHOST_COLOURS",
    "GHOST_OPACITY",
    "TARGET_COLOUR",
    "TRAIL_COLOUR",
    "HOST",
    "LoopbackServer",
    "connect",
    "REQUEST_TIMEOUT",
]
