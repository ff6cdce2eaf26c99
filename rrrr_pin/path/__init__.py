"""Continuous Cartesian paths: shapes, the point-by-point family solve, the Newton cross-check, CSV and plot."""

from __future__ import annotations

from . import check as _check
from . import export as _export
from . import limits as _limits
from . import on_robot as _on_robot
from . import plot as _plot
from . import result as _result
from . import shapes as _shapes
from . import smooth as _smooth
from . import smooth_path as _smooth_path
from . import solver as _solver
from . import timing as _timing
from .check import *  # noqa: F403  (a facade re-exports its modules' public names)
from .export import *  # noqa: F403  (a facade re-exports its modules' public names)
from .limits import *  # noqa: F403  (a facade re-exports its modules' public names)
from .on_robot import *  # noqa: F403  (a facade re-exports its modules' public names)
from .plot import *  # noqa: F403  (a facade re-exports its modules' public names)
from .result import *  # noqa: F403  (a facade re-exports its modules' public names)
from .shapes import *  # noqa: F403  (a facade re-exports its modules' public names)
from .smooth import *  # noqa: F403  (a facade re-exports its modules' public names)
from .smooth_dp import BAND, GRID, LIMIT_JUMP_COST, LIMIT_NODE_COST, SIN_FLOOR, SINGULARITY_WEIGHT
from .smooth_path import *  # noqa: F403  (a facade re-exports its modules' public names)
from .solver import *  # noqa: F403  (a facade re-exports its modules' public names)
from .timing import *  # noqa: F403  (a facade re-exports its modules' public names)

__all__ = [*_shapes.__all__, *_result.__all__, *_solver.__all__, *_smooth.__all__,
           "GRID", "BAND", "SINGULARITY_WEIGHT", "SIN_FLOOR", "LIMIT_NODE_COST", "LIMIT_JUMP_COST",
           *_smooth_path.__all__, *_limits.__all__,
           *_timing.__all__,
           *_on_robot.__all__, *_check.__all__, *_export.__all__, *_plot.__all__]
