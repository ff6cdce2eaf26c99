"""Inverse kinematics on Pinocchio data: the corrected Newton (any chain), its batch twin (the RRRR arm).

The closed-form family of the RRRR arm is the subpackage :mod:`rrrr_pin.ik.family`.
"""

from __future__ import annotations

from .batch import BOUND, CHUNK, BatchNewtonResult, newton_batch
from .newton import DEFAULT_MAX_ITER, DEFAULT_TOL, NewtonResult, newton, wrap_angles

__all__ = [
    "NewtonResult",
    "newton",
    "wrap_angles",
    "DEFAULT_TOL",
    "DEFAULT_MAX_ITER",
    "BatchNewtonResult",
    "newton_batch",
    "CHUNK",
    "BOUND",
]
