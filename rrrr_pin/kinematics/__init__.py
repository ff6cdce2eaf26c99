"""The arm as mathematics: DH data, closed-form FK and Jacobian (eq. 1-2), the workspace, fast sin/cos.

Radians and metres; numpy only (no Pinocchio).
"""

from __future__ import annotations

from .dh import PAPER_LINKS, DHRow, LinkLengths, dh_table, dh_transform, fk_points, fk_position, jacobian
from .fastmath import MAX_ACCURATE, sincos, sincos_into
from .workspace import (
    RELATIVE_SLACK,
    check_reachable,
    reachable_mask,
    reachable_xyz,
    sample_reachable,
    shoulder_distance,
)

__all__ = [
    "LinkLengths",
    "DHRow",
    "PAPER_LINKS",
    "dh_table",
    "dh_transform",
    "fk_position",
    "fk_points",
    "jacobian",
    "RELATIVE_SLACK",
    "shoulder_distance",
    "check_reachable",
    "reachable_xyz",
    "reachable_mask",
    "sample_reachable",
    "MAX_ACCURATE",
    "sincos",
    "sincos_into",
]
