"""Inverse kinematics on Pinocchio data: the corrected Newton (any chain), its batch twin (the RRRR arm).

Every method returns an :class:`IKResult` (one target) or an :class:`IKBatchResult`
(many); :class:`Status` says why a solver stopped. Radians and metres.
The closed-form family of the RRRR arm is the subpackage :mod:`rrrr_pin.ik.family`.
"""

from __future__ import annotations

from .batch import BOUND, CHUNK, newton_batch
from .newton import (
    DEFAULT_MAX_ITER,
    DEFAULT_TOL,
    NewtonOptions,
    newton,
    newton_kernel,
    random_configuration,
    wrap_angles,
)
from .result import IKBatchResult, IKResult, Status, Validation, to_json

__all__ = [
    "IKResult",
    "IKBatchResult",
    "Status",
    "Validation",
    "to_json",
    "NewtonOptions",
    "newton",
    "newton_kernel",
    "random_configuration",
    "wrap_angles",
    "DEFAULT_TOL",
    "DEFAULT_MAX_ITER",
    "newton_batch",
    "CHUNK",
    "BOUND",
]
