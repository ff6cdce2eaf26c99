"""The closed-form solution family of the RRRR arm: branches, pitch windows, at-pitch solves, searches, validation.

Radians and metres. See :mod:`rrrr_pin.ik.family.branches` for the branch conventions.
"""

from __future__ import annotations

from ...kinematics.planar import BRANCHES, SHOULDERS, Branch
from ..result import Validation
from .branches import (
    arm_of,
    identify,
    pitch_windows,
    solutions_at_pitch,
    solve_at_pitch,
    solve_at_pitch_batch,
)
from .search import FamilyBatch, FamilySolution, closest, closest_batch, min_norm, min_norm_batch
from .validate import angle_distance, validate

__all__ = [
    "arm_of",
    "Branch",
    "BRANCHES",
    "SHOULDERS",
    "solve_at_pitch",
    "solutions_at_pitch",
    "pitch_windows",
    "identify",
    "solve_at_pitch_batch",
    "FamilySolution",
    "FamilyBatch",
    "closest",
    "min_norm",
    "closest_batch",
    "min_norm_batch",
    "Validation",
    "validate",
    "angle_distance",
]
