"""The arm in meshcat: scenes, HTML export, a live server bound to 127.0.0.1, the page's overlay.

Imports meshcat and tornado: import this subpackage only where a scene is drawn.
"""

from __future__ import annotations

from . import client as _client
from . import scene as _scene
from . import server as _server
from . import spec as _spec
from . import timeline as _timeline
from .client import *  # noqa: F403  (a facade re-exports its modules' public names)
from .scene import *  # noqa: F403  (a facade re-exports its modules' public names)
from .server import *  # noqa: F403  (a facade re-exports its modules' public names)
from .spec import *  # noqa: F403  (a facade re-exports its modules' public names)
from .timeline import *  # noqa: F403  (a facade re-exports its modules' public names)

__all__ = [*_spec.__all__, *_scene.__all__, *_timeline.__all__, *_client.__all__, *_server.__all__]
