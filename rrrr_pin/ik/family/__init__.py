"""The closed-form solution family of the RRRR arm: branches, pitch windows, at-pitch solves, searches, validation.

Radians and metres. See :mod:`rrrr_pin.ik.family.branches` for the branch conventions.
"""

from __future__ import annotations

from ...kinematics.planar import BRANCHES, SHOULDERS, Branch
from ..result import Validation
from . import arms as _arms
from . import branches as _branches
from . import limited as _limited
from . import search as _search
from . import validate as _validate
from .arms import *  # noqa: F403  (a facade re-exports its modules' public names)
from .branches import *  # noqa: F403  (a facade re-exports its modules' public names)
from .limited import *  # noqa: F403  (a facade re-exports its modules' public names)
from .search import *  # noqa: F403  (a facade re-exports its modules' public names)
from .validate import *  # noqa: F403  (a facade re-exports its modules' public names)

__all__ = [
    "Branch",
    "BRANCHES",
    "SHOULDERS",
    "Validation",
    *_branches.__all__,
    *_search.__all__,
    *_validate.__all__,
    *_limited.__all__,
    *_arms.__all__,
]
