"""The study as printed: its tables, its Newton iteration, its geometric solver, the reproduction.

Degrees where the paper is quoted; radians and metres otherwise.
"""

from __future__ import annotations

from . import geometric as _geometric
from . import newton as _newton
from . import report as _report
from . import reproduce as _reproduce
from . import tables as _tables
from .geometric import *  # noqa: F403  (a facade re-exports its modules' public names)
from .newton import *  # noqa: F403  (a facade re-exports its modules' public names)
from .report import *  # noqa: F403  (a facade re-exports its modules' public names)
from .reproduce import *  # noqa: F403  (a facade re-exports its modules' public names)
from .tables import *  # noqa: F403  (a facade re-exports its modules' public names)

__all__ = [*_tables.__all__, *_newton.__all__, *_geometric.__all__, *_reproduce.__all__, *_report.__all__]
