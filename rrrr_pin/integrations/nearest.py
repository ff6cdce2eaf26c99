"""The in-limit configuration whose tool point is nearest a target: where a teleoperated arm saturates.

A target out of reach, or reachable only outside the joint limits, has no answer; a servo loop
wants the answer for the nearest point the arm can reach inside its limits instead (it holds
there and does not jump). :func:`nearest_reachable` finds it: the arm's closed-form FK on a grid
over the in-limit box (vectorised), the seed beside, then the best few refined by bounded
quasi-Newton (L-BFGS-B) with central-difference gradients. Radians and metres, base frame.
"""

from __future__ import annotations

import numpy as np

from ..kinematics.closed_form import ArmFamily

__all__ = ["nearest_reachable", "GRID", "STARTS"]

GRID = 9
"""Samples per joint of the starting grid (GRID**4 FK, vectorised)."""
STARTS = 6
"""Grid points (besides the seed) refined by L-BFGS-B."""
_STEP = 1e-7
"""rad: the central differences' step."""


def _box(fam: ArmFamily) -> tuple[np.ndarray, np.ndarray]:
    """The joints' limits (4,) [rad], a turn about 0 where a joint has none."""
    lo = np.where(np.isfinite(fam.lower), fam.lower, -np.pi)
    hi = np.where(np.isfinite(fam.upper), fam.upper, np.pi)
    return lo, hi


def nearest_reachable(fam: ArmFamily, point, seed4) -> np.ndarray:
    """The in-limit q4 (4,) [rad] whose tool point is nearest the base-frame ``point`` (3,) [m].

    ``seed4`` (4,) [rad] (clamped into the limits) is one of the starts: from the last answer
    of a servo loop the search starts where it was.
    """
    from scipy.optimize import minimize  # only when saturating: scipy stays out of the import

    g = fam.geometry
    point = np.asarray(point, dtype=float)
    lo, hi = _box(fam)
    axes = [np.linspace(lo[j], hi[j], GRID) for j in range(4)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 4)
    gap = np.linalg.norm(g.fk(grid) - point, axis=-1)
    starts = [np.clip(np.asarray(seed4, dtype=float), lo, hi)]
    starts += list(grid[np.argsort(gap)[:STARTS]])
    eye = np.eye(4) * _STEP

    def cost(q):
        probe = np.vstack([q, q + eye, q - eye])
        d2 = np.sum((g.fk(probe) - point) ** 2, axis=-1)
        return d2[0], (d2[1:5] - d2[5:]) / (2.0 * _STEP)

    best_q, best_f = None, np.inf
    bounds = list(zip(lo, hi, strict=True))
    for q0 in starts:
        found = minimize(cost, q0, jac=True, method="L-BFGS-B", bounds=bounds,
                         options={"ftol": 1e-20, "gtol": 1e-14, "maxiter": 400})
        q = np.clip(found.x, lo, hi)
        f = float(np.sum((g.fk(q) - point) ** 2))
        if f < best_f:
            best_q, best_f = q, f
    return best_q
