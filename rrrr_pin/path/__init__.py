"""Continuous Cartesian paths: shapes, the point-by-point family solve, the Newton cross-check, CSV and plot."""

from __future__ import annotations

from . import check as _check
from . import export as _export
from . import on_robot as _on_robot
from . import plot as _plot
from . import shapes as _shapes
from . import solver as _solver
from .check import *  # noqa: F403  (a facade re-exports its modules' public names)
from .export import *  # noqa: F403  (a facade re-exports its modules' public names)
from .on_robot import *  # noqa: F403  (a facade re-exports its modules' public names)
from .plot import *  # noqa: F403  (a facade re-exports its modules' public names)
from .shapes import *  # noqa: F403  (a facade re-exports its modules' public names)
from .solver import *  # noqa: F403  (a facade re-exports its modules' public names)

__all__ = [*_shapes.__all__, *_solver.__all__, *_on_robot.__all__, *_check.__all__, *_export.__all__, *_plot.__all__]
