"""The arm as a robot description: URDF generation, Pinocchio loading, example-robot-data arms."""

from __future__ import annotations

from . import detect as _detect
from . import erd as _erd
from . import model as _model
from . import paper_arm as _paper_arm
from . import urdf as _urdf
from .detect import *  # noqa: F403  (a facade re-exports its modules' public names)
from .erd import *  # noqa: F403  (a facade re-exports its modules' public names)
from .model import *  # noqa: F403  (a facade re-exports its modules' public names)
from .paper_arm import *  # noqa: F403  (a facade re-exports its modules' public names)
from .urdf import *  # noqa: F403  (a facade re-exports its modules' public names)

__all__ = [*_detect.__all__, *_erd.__all__, *_model.__all__, *_paper_arm.__all__, *_urdf.__all__]
