"""The closed-form family of a detected arm, inside its joint limits.

For an arm found by :func:`rrrr_pin.robot.detect.detect_arm` (targets in the world, the
geometry in its base frame) the family members are the kernel's at each pitch; only
those inside the joint limits are answers. :func:`closest_in_limits` and
:func:`min_norm_in_limits` search that limited set: a dense pitch grid over all four
branches (vectorised), then each local minimum of a feasible run refined on the
continuous pitch (bounded Brent, scipy), with the run's ends found by bisection when the
optimum sits on a joint limit. A target reachable only outside the limits raises
:class:`~rrrr_pin.errors.NoSolution` saying so. Radians and metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...angles import TAU, wrap, wrap_array
from ...errors import NoSolution
from ...kinematics.planar import BRANCHES, ELBOW_SIGNS, Branch, base_solve, solve_array, solve_pair
from ...kinematics.workspace import workspace_of
from ...robot.detect import DetectedArm

__all__ = ["LimitedSolution", "GRID", "members_in_limits", "closest_in_limits", "min_norm_in_limits", "into_limits"]

GRID = 2048
"""Pitch samples over the full turn per branch (a feasible sliver narrower than 2 pi / GRID may be missed)."""
_SLACK = 1e-9
"""rad: limit slack (a joint exactly on its limit is inside)."""


@dataclass(frozen=True)
class LimitedSolution:
    """A family member inside the limits: q (4,) [rad], its branch, pitch [rad] and ||q - seed|| [rad] (not wrapped)."""

    q: np.ndarray
    branch: Branch
    pitch: float
    distance: float


def into_limits(q: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """Joint angles (..., 4) [rad] shifted by whole turns into [lower, upper] where that is possible."""
    q = np.array(q, dtype=float)
    for shift in (TAU, -TAU):
        moved = q + shift
        better = ((q < lower - _SLACK) | (q > upper + _SLACK)) & (moved >= lower - _SLACK) & (moved <= upper + _SLACK)
        q = np.where(better, moved, q)
    return q


def _joints(arm: DetectedArm, t: np.ndarray) -> np.ndarray:
    """Planar angles (..., 4) -> joint angles [rad], wrapped, then moved into the limits by whole turns."""
    g = arm.geometry
    q = (t - np.asarray(g.offsets)) * np.asarray(g.signs)
    q = wrap_array(q)
    return into_limits(q, arm.lower, arm.upper)


def _grid(arm: DetectedArm, point: np.ndarray, seed: np.ndarray):
    """(phi (G,), q (4, G, 4), feasible (4, G), distance (4, G)) over the pitch grid, per branch."""
    g = arm.geometry
    phi = np.linspace(-math.pi, math.pi, GRID, endpoint=False)
    q = np.full((4, GRID, 4), np.nan)
    ok = np.zeros((4, GRID), dtype=bool)
    for b, branch in enumerate(BRANCHES):
        plane = base_solve(g, *point, branch.shoulder == "back", seed_t1(arm, seed))
        if plane is None or not workspace_of(g).in_range(plane[1], plane[2]):
            continue
        t1, X, Z = plane
        t2, t3, t4, inside = solve_array(g, X, Z, phi, ELBOW_SIGNS[b])
        t = np.stack([np.full(GRID, t1), t2, t3, t4], axis=1)
        q[b] = _joints(arm, t)
        ok[b] = inside & arm.within_limits(q[b], slack=_SLACK)
    d = np.linalg.norm(q - seed, axis=-1)
    return phi, q, ok, np.where(ok, d, np.inf)


def seed_t1(arm: DetectedArm, seed) -> float:
    """The seed's planar base angle [rad] (used where the base angle is free)."""
    return wrap(arm.geometry.signs[0] * float(seed[0]) + arm.geometry.offsets[0])


def _member(arm: DetectedArm, point, b: int, phi: float, seed):
    """q (4,) [rad] of branch b at pitch phi, or None where it does not exist or leaves the limits."""
    g = arm.geometry
    plane = base_solve(g, *point, BRANCHES[b].shoulder == "back", seed_t1(arm, seed))
    if plane is None:
        return None
    t1, X, Z = plane
    inside, minus, plus, _ = solve_pair(g, X, Z, phi)
    t2, t3, t4, _, _ = plus if ELBOW_SIGNS[b] > 0 else minus
    q = _joints(arm, np.array([t1, t2, t3, t4]))
    return q if inside and arm.within_limits(q, slack=_SLACK) else None


def _distance(q, seed) -> float:
    """||q - seed|| [rad], not wrapped: a real joint does not pass through its limits."""
    return float(np.linalg.norm(q - seed))


def _edge(arm, point, b, inside_phi, outside_phi, seed) -> float:
    """The feasible end [rad] between a feasible and an infeasible pitch, by bisection to ~1e-13 rad."""
    for _ in range(60):
        mid = 0.5 * (inside_phi + outside_phi)
        if _member(arm, point, b, mid, seed) is not None:
            inside_phi = mid
        else:
            outside_phi = mid
        if abs(outside_phi - inside_phi) < 1e-13:
            break
    return inside_phi


def _refine(arm, point, b, k, phi, ok, seed):
    """The best member near grid index k of branch b: bounded Brent between the feasible neighbours."""
    from scipy.optimize import minimize_scalar

    step = TAU / GRID
    lo_i, hi_i = (k - 1) % GRID, (k + 1) % GRID
    lo = phi[k] - step if ok[b, lo_i] else _edge(arm, point, b, phi[k], phi[k] - step, seed)
    hi = phi[k] + step if ok[b, hi_i] else _edge(arm, point, b, phi[k], phi[k] + step, seed)
    candidates = [(phi[k],), (lo,), (hi,)]

    def objective(p):
        q = _member(arm, point, b, p, seed)
        return math.inf if q is None else _distance(q, seed)

    if hi > lo:
        found = minimize_scalar(objective, bounds=(lo, hi), method="bounded", options={"xatol": 1e-12})
        candidates.append((float(found.x),))
    best = min(((objective(p), p) for (p,) in candidates), key=lambda item: item[0])
    return best


def _search(arm: DetectedArm, target, seed) -> LimitedSolution:
    point = arm.to_base(target)
    workspace = workspace_of(arm.geometry)
    workspace.check(*point)
    phi, q, ok, d = _grid(arm, point, seed)
    if not ok.any():
        limits = ", ".join(f"{n} [{lo:.4g}, {hi:.4g}]" for n, lo, hi in zip(arm.names, arm.lower, arm.upper,
                                                                             strict=True))
        raise NoSolution(f"target {[float(v) for v in target]} is reachable, but only outside the joint limits "
                         f"({limits} rad)", target=target)
    best = (math.inf, None, None)
    for b in range(4):
        row = d[b]
        if not np.isfinite(row).any():
            continue
        left, right = np.roll(row, 1), np.roll(row, -1)
        minima = np.flatnonzero(np.isfinite(row) & (row <= left) & (row <= right))
        for k in minima[np.argsort(row[minima])][:8]:
            value, p = _refine(arm, point, b, int(k), phi, ok, seed)
            if value < best[0]:
                best = (value, b, p)
    value, b, p = best
    q = _member(arm, point, b, p, seed)
    return LimitedSolution(q, BRANCHES[b], wrap(p), value)


def members_in_limits(arm: DetectedArm, target, pitch: float, *, seed=None) -> dict[Branch, np.ndarray]:
    """The branches with a member inside the limits at pitch ``pitch`` [rad], each with q (4,) [rad]."""
    seed = np.zeros(4) if seed is None else np.asarray(seed, dtype=float)
    point = arm.to_base(target)
    workspace_of(arm.geometry).check(*point)
    out = {}
    for b, branch in enumerate(BRANCHES):
        q = _member(arm, point, b, pitch, seed)
        if q is not None:
            out[branch] = q
    return out


def closest_in_limits(arm: DetectedArm, target, seed) -> LimitedSolution:
    """The in-limit family member nearest ``seed`` (4,) [rad] for the world ``target`` [m]."""
    return _search(arm, np.asarray(target, dtype=float), np.asarray(seed, dtype=float))


def min_norm_in_limits(arm: DetectedArm, target) -> LimitedSolution:
    """The in-limit family member of least ||q|| [rad] for the world ``target`` [m]."""
    return _search(arm, np.asarray(target, dtype=float), np.zeros(4))
