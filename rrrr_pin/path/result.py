"""The result types of a solved path: :class:`PathSolution`, its :class:`PathBreak` s and their kinds.

Re-exported by :mod:`rrrr_pin.path`. Angles in radians, positions in metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import numpy as np

__all__ = [
    "PITCH_POLICIES",
    "DEFAULT_PITCH_POLICY",
    "BreakKind",
    "BREAK_KINDS",
    "DEFAULT_MAX_JOINT_STEP",
    "PathBreak",
    "PathSolution",
    "unreachable_break",
]

PITCH_POLICIES = ("smooth", "min-motion", "constant")
"""The pitch policies: ``smooth`` (the default; :mod:`rrrr_pin.path.smooth`), ``min-motion``, ``constant``."""
DEFAULT_PITCH_POLICY = "smooth"


class BreakKind(str, Enum):
    """Why a path's continuity breaks at a point (the CLI's JSON ``kind`` is the value)."""

    UNREACHABLE = "unreachable"
    BRANCH = "branch"
    JUMP = "jump"
    PITCH = "pitch"
    CROSS_CHECK = "cross-check"
    SINGULAR = "singular"
    LIMIT = "limit"

    def __str__(self) -> str:
        return self.value


BREAK_KINDS = tuple(kind.value for kind in BreakKind)
"""The break kinds' names, in report order."""
DEFAULT_MAX_JOINT_STEP = math.radians(10.0)
"""Default threshold [rad] above which a joint step is reported as a ``"jump"``."""


@dataclass(frozen=True)
class PathBreak:
    """A place where the trajectory is not continuous.

    Point ``index``, ``kind`` (one of :data:`BREAK_KINDS`) and a one-line ``message``;
    ``last_index`` is the last point of an unreachable run (else None); ``joint_speed``
    [rad/m]: for a ``singular`` break, the largest joint speed there per unit tool speed
    (rad/s per m/s; else None); ``joint``: for a ``limit`` break, the name of the joint whose
    limit stops the path (else None).
    """

    index: int
    kind: BreakKind
    message: str
    last_index: int | None = None
    joint_speed: float | None = None
    joint: str | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "kind", BreakKind(self.kind))  # the names of BREAK_KINDS are accepted


@dataclass(frozen=True)
class PathSolution:
    """The joint trajectory of a path.

    Attributes:
        targets: (N, 3) [m].
        q: (N, 4) [rad], each angle in (-pi, pi]; NaN rows at unreachable points.
        branch: N entries, the :class:`~rrrr_pin.kinematics.planar.Branch` of each point (None: unreachable).
        pitch: (N,) [rad], q2 + q3 + q4 wrapped (NaN: unreachable).
        joint_step: (N,) [rad], max |wrap(q_i - q_prev)| over the joints from the previous
            solved point (0 for the first solved point, NaN at unreachable points).
        breaks: the continuity breaks, in index order.
        policy: the pitch policy; held_pitch: the pitch [rad] held by ``"constant"`` (else None).
        seed: the guess (4,) [rad] the first point was solved from.
        held_branch: the :class:`~rrrr_pin.kinematics.planar.Branch` the whole path was kept
            on (``branch=``), or None.

    """

    targets: np.ndarray
    q: np.ndarray
    branch: tuple
    pitch: np.ndarray
    joint_step: np.ndarray
    breaks: tuple[PathBreak, ...]
    policy: str
    held_pitch: float | None
    seed: np.ndarray
    held_branch: object = None

    @property
    def reachable(self) -> np.ndarray:
        """(N,) bool: the points that were solved."""
        return ~np.isnan(self.q[:, 0])

    @property
    def max_joint_step(self) -> float:
        """The largest joint step [rad] along the path."""
        steps = self.joint_step[self.reachable]
        return float(steps.max()) if steps.size else 0.0


def unreachable_break(workspace, targets, start: int, stop: int) -> PathBreak:
    """The ``"unreachable"`` break of the run of points start..stop (a Workspace, targets (N, 3) [m])."""
    x, y, z = (float(v) for v in targets[start])
    distance = workspace.distance((x, y, z))
    count = stop - start + 1
    return PathBreak(start, BreakKind.UNREACHABLE,
                     f"point {start} target {[x, y, z]} is out of reach (distance "
                     f"{distance:.6g} m from the shoulder, reachable [{workspace.r_in:.6g}, "
                     f"{workspace.reach:.6g}] m); {count} point(s) {start}..{stop} unsolved", stop)
