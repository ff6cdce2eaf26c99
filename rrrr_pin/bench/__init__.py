"""The benchmark: every solver and its peers, timed on the same targets in one run."""

from __future__ import annotations

from . import peers as _peers
from . import report as _report
from . import suite as _suite
from . import timing as _timing
from .peers import *  # noqa: F403  (a facade re-exports its modules' public names)
from .report import *  # noqa: F403  (a facade re-exports its modules' public names)
from .suite import *  # noqa: F403  (a facade re-exports its modules' public names)
from .timing import *  # noqa: F403  (a facade re-exports its modules' public names)

__all__ = [*_suite.__all__, *_peers.__all__, *_report.__all__, *_timing.__all__]
