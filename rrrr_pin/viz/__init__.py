"""The arm in meshcat: scenes, HTML export, a live server bound to 127.0.0.1.

Imports meshcat and tornado: import this subpackage only where a scene is drawn.
"""

from __future__ import annotations

from .client import connect
from .scene import (
    GHOST_COLOURS,
    GHOST_OPACITY,
    MAX_FRAMES,
    PATH_COLOUR,
    TARGET_COLOUR,
    TRAIL_COLOUR,
    UNREACHABLE_COLOUR,
    UNREACHABLE_SIZE,
    Arm,
    ArmViewer,
    Scene,
    draw,
    export_html,
    path_scene,
    serve,
    thin,
)
from .server import HOST, REQUEST_TIMEOUT, LoopbackServer

__all__ = [
    "Arm",
    "Scene",
    "ArmViewer",
    "draw",
    "export_html",
    "serve",
    "thin",
    "path_scene",
    "MAX_FRAMES",
    "GHOST_COLOURS",
    "GHOST_OPACITY",
    "TARGET_COLOUR",
    "TRAIL_COLOUR",
    "PATH_COLOUR",
    "UNREACHABLE_COLOUR",
    "UNREACHABLE_SIZE",
    "HOST",
    "LoopbackServer",
    "connect",
    "REQUEST_TIMEOUT",
]
