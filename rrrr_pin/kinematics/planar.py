"""The one planar kernel of the base-yaw + three-parallel-pitch arm (the paper's RRRR is one case).

Placeholder while the kernel moves here: the solution branches.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import InvalidInput

__all__ = ["Branch", "BRANCHES", "SHOULDERS", "ELBOWS"]

SHOULDERS = ("front", "back")
ELBOWS = ("up", "down")


@dataclass(frozen=True)
class Branch:
    """One of the four solution branches: ``shoulder`` "front"|"back", ``elbow`` "up"|"down"."""

    shoulder: str
    elbow: str

    def __post_init__(self) -> None:
        if self.shoulder not in SHOULDERS:
            raise InvalidInput("shoulder", self.shoulder, "must be 'front' or 'back'")
        if self.elbow not in ELBOWS:
            raise InvalidInput("elbow", self.elbow, "must be 'up' or 'down'")

    @property
    def sign(self) -> float:
        """Sign of sin(q3) on this branch (+1 or -1)."""
        return -1.0 if (self.shoulder == "front") == (self.elbow == "up") else 1.0

    def __str__(self) -> str:
        return f"{self.shoulder}/{self.elbow}"


BRANCHES = tuple(Branch(s, e) for s in SHOULDERS for e in ELBOWS)
"""The four branches; batch results index this tuple (front/up, front/down, back/up, back/down)."""
