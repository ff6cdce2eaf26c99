"""Inverse kinematics on Pinocchio data: the corrected Newton (any chain), its batch twin (the RRRR arm).

Every method returns an :class:`IKResult` (one target) or an :class:`IKBatchResult`
(many); :class:`Status` says why a solver stopped. Radians and metres.
The closed-form family of the RRRR arm is the subpackage :mod:`rrrr_pin.ik.family`.
"""

from __future__ import annotations

from . import batch as _batch
from . import loops as _loops
from . import newton as _newton
from . import polish as _polish
from . import result as _result
from . import tolerance as _tolerance
from .batch import *  # noqa: F403  (a facade re-exports its modules' public names)
from .loops import *  # noqa: F403
from .newton import *  # noqa: F403
from .polish import *  # noqa: F403
from .result import *  # noqa: F403
from .tolerance import *  # noqa: F403

__all__ = [*_result.__all__, *_tolerance.__all__, *_loops.__all__, *_polish.__all__, *_newton.__all__, *_batch.__all__]
