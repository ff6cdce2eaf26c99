"""The arm as mathematics: DH data, closed-form FK and Jacobian (eq. 1-2), the closed form of an arm, the workspace.

Radians and metres; numpy only (no Pinocchio).
"""

from __future__ import annotations

from . import closed_form as _closed_form
from . import dh as _dh
from . import fastmath as _fastmath
from . import planar as _planar
from . import workspace as _workspace
from .closed_form import *  # noqa: F403  (a facade re-exports its modules' public names)
from .dh import *  # noqa: F403  (a facade re-exports its modules' public names)
from .fastmath import *  # noqa: F403  (a facade re-exports its modules' public names)
from .planar import *  # noqa: F403  (a facade re-exports its modules' public names)
from .workspace import *  # noqa: F403  (a facade re-exports its modules' public names)

__all__ = [*_closed_form.__all__, *_dh.__all__, *_fastmath.__all__, *_planar.__all__, *_workspace.__all__]
