"""The arm's workspace: where the tool can be, for any :class:`~rrrr_pin.kinematics.planar.ArmGeometry`.

In the arm plane the planar 3R chain reaches exactly the distances ``[r_in, reach]`` from
the shoulder, ``reach = a2 + a3 + a4`` and ``r_in = max(0, 2 max(a2, a3, a4) - reach)``; the
base yaw turns the plane. A target P [m] is reachable when, for the front or the back
shoulder (:func:`~rrrr_pin.kinematics.planar.base_solve`), its in-plane distance from the
shoulder is in that range. For the paper's arm (shoulder on the base axis at height a1)
that is the spherical shell ``r_in <= |P - (0, 0, a1)| <= reach``. Distances on the
boundary count as reachable, with a relative slack of :data:`RELATIVE_SLACK` of the reach
for rounding.

:class:`Workspace` is the one implementation (contains, mask, distance, sample); the
module functions take the paper's :class:`~rrrr_pin.kinematics.dh.LinkLengths` too.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from ..checks import as_point, as_vector, as_xyz, check_count
from ..errors import Unreachable
from .dh import LinkLengths
from .planar import ArmGeometry, base_solve, base_solve_array, geometry_of

__all__ = [
    "RELATIVE_SLACK",
    "Workspace",
    "workspace_of",
    "shoulder_distance",
    "check_reachable",
    "reachable_xyz",
    "reachable_mask",
    "sample_reachable",
]

RELATIVE_SLACK = 1e-12
"""Boundary slack, as a fraction of the reach (dimensionless)."""


class Workspace:
    """The reachable set of one arm (positions [m] in its base frame).

    Attributes:
        arm: the geometry; r_in, reach: the in-plane distance range about the shoulder [m];
        low2, high2: the squared range with the rounding slack [m^2].

    """

    __slots__ = ("arm", "r_in", "reach", "low2", "high2", "_simple")

    def __init__(self, arm: ArmGeometry) -> None:
        self.arm = arm
        self.r_in, self.reach = arm.inner_radius, arm.reach
        slack = RELATIVE_SLACK * arm.reach
        self.low2 = max(self.r_in - slack, 0.0) ** 2
        self.high2 = (self.reach + slack) ** 2
        self._simple = arm.r0 == 0.0 and arm.lateral == 0.0  # both shoulders see the same distance

    def in_range(self, X, Z):
        """Whether in-plane points (X, Z) [m] about the shoulder are at a reachable distance."""
        d2 = X * X + Z * Z
        return (d2 >= self.low2) & (d2 <= self.high2)

    def distances(self, x: float, y: float, z: float) -> tuple[float, float]:
        """Distances [m] of the target from the front and the back shoulder, in the arm plane (inf: none)."""
        out = []
        for back in (False, True):
            plane = base_solve(self.arm, x, y, z, back, 0.0)
            out.append(math.inf if plane is None else math.hypot(plane[1], plane[2]))
        return out[0], out[1]

    def distance(self, target) -> float:
        """The in-plane distance [m] from the shoulder that is nearest to being in range."""
        x, y, z = as_point(target, size=3, what="target").tolist()
        return self._nearest(self.distances(x, y, z))

    def _nearest(self, distances) -> float:
        def miss(d):
            return max(self.r_in - d, d - self.reach, 0.0)

        return min(distances, key=miss)

    def contains(self, x: float, y: float, z: float) -> bool:
        """Whether the target (x, y, z) [m] is reachable (floats, trusted)."""
        for back in (False, True):
            plane = base_solve(self.arm, x, y, z, back, 0.0)
            if plane is not None and self.low2 <= plane[1] * plane[1] + plane[2] * plane[2] <= self.high2:
                return True
            if self._simple:
                return False
        return False

    def check(self, x: float, y: float, z: float) -> None:
        """Raise :class:`Unreachable` (with the distance and bounds) unless the target is reachable."""
        if not self.contains(x, y, z):
            distance = self._nearest(self.distances(x, y, z))
            raise Unreachable((x, y, z), distance, self.r_in, self.reach)

    def shoulder_masks(self, points: np.ndarray) -> np.ndarray:
        """(N, 2) bool: whether the front / back shoulder reaches each of the targets (N, 3) [m]."""
        x, y, z = points[..., 0], points[..., 1], points[..., 2]
        masks = []
        for back in (False, True):
            _, X, Z, ok = base_solve_array(self.arm, x, y, z, back, 0.0)
            masks.append(ok & self.in_range(X, Z))
        return np.stack(masks, axis=-1)

    def mask(self, points) -> np.ndarray:
        """Which targets (..., 3) [m] are reachable: a bool array (...)."""
        points = as_vector(points, size=3, what="targets")
        return self.shoulder_masks(points).any(axis=-1)

    def sample(self, n: int, *, rng: np.random.Generator) -> np.ndarray:
        """``n`` targets [m], shape (n, 3), uniformly distributed in the workspace volume.

        For a shoulder on the base axis with no lateral offset (the paper's arm) the
        distance from the shoulder is drawn with density proportional to r^2 on [r_in,
        reach] and the direction uniformly on the sphere; otherwise targets are drawn
        uniformly in the bounding cylinder and kept where :meth:`mask` says reachable.
        """
        n = check_count(n, "sample count")
        arm = self.arm
        if self._simple:
            u = rng.random(n)
            radius = np.cbrt(self.r_in**3 + u * (self.reach**3 - self.r_in**3))
            direction = rng.standard_normal((n, 3))
            norm = np.linalg.norm(direction, axis=1)
            norm[norm == 0.0] = 1.0  # probability zero; keeps the shape without NaN
            points = direction * (radius / norm)[:, None]
            points[:, 2] += arm.h0
            return points
        big = math.hypot(abs(arm.r0) + self.reach, arm.lateral)
        found, total = [], 0
        while total < n:
            m = max(2 * (n - total), 64)
            rad = big * np.sqrt(rng.random(m))
            angle = rng.uniform(-math.pi, math.pi, m)
            candidates = np.stack([rad * np.cos(angle), rad * np.sin(angle),
                                   arm.h0 + self.reach * rng.uniform(-1.0, 1.0, m)], axis=1)
            keep = candidates[self.shoulder_masks(candidates).any(axis=1)]
            found.append(keep)
            total += len(keep)
        return np.concatenate(found)[:n]


@lru_cache(maxsize=64)
def _cached(arm: ArmGeometry) -> Workspace:
    return Workspace(arm)


_last: tuple = (None, None)
"""(arm object, its Workspace): the hot path solves one arm many times (an identity check, no hashing)."""


def workspace_of(arm: ArmGeometry | LinkLengths) -> Workspace:
    """The (cached) :class:`Workspace` of an arm given by its geometry or the paper's link lengths [m]."""
    global _last
    key, found = _last
    if key is arm:
        return found
    found = _cached(geometry_of(arm) if isinstance(arm, LinkLengths) else arm)
    _last = (arm, found)
    return found


def shoulder_distance(target, links: ArmGeometry | LinkLengths) -> float:
    """Distance [m] of the target [m] from the shoulder, in the arm plane (the paper's arm: |P - (0, 0, a1)|)."""
    return workspace_of(links).distance(target)


def reachable_xyz(target, links: ArmGeometry | LinkLengths) -> tuple[float, float, float]:
    """The target [m] as three floats (x, y, z); :class:`Unreachable` if outside the workspace.

    Raises :class:`~rrrr_pin.errors.InvalidInput` for a target that is not 3 finite numbers.
    """
    x, y, z = as_xyz(target)
    workspace_of(links).check(x, y, z)
    return x, y, z


_FLOAT64 = np.dtype(np.float64)


def check_reachable(target, links: ArmGeometry | LinkLengths) -> np.ndarray:
    """Like :func:`reachable_xyz`, but returns the target as a (new) float array (3,) [m]."""
    if type(target) is np.ndarray and target.dtype is _FLOAT64 and target.shape == (3,):  # the hot path
        x, y, z = target.tolist()
        if math.isfinite(x + y + z) and workspace_of(links).contains(x, y, z):  # else: the checks say what is wrong
            return target.copy()
    return np.array(reachable_xyz(target, links))


def reachable_mask(targets, links: ArmGeometry | LinkLengths) -> np.ndarray:
    """Which targets (..., 3) [m] are in the workspace: a bool array (...)."""
    return workspace_of(links).mask(targets)


def sample_reachable(n: int, links: ArmGeometry | LinkLengths, *, rng: np.random.Generator) -> np.ndarray:
    """``n`` targets [m], shape (n, 3), uniformly distributed in the workspace volume (see :meth:`Workspace.sample`)."""
    return workspace_of(links).sample(n, rng=rng)
