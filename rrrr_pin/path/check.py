"""The corrected Newton as a cross-check of a solved path (:func:`cross_check`).

Re-exported by :mod:`rrrr_pin.path`. Angles in radians, positions in metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..ik.newton import newton
from .solver import PathBreak, PathSolution

__all__ = ["CrossCheck", "cross_check"]


@dataclass(frozen=True)
class CrossCheck:
    """The corrected Newton re-solving each point of a :class:`PathSolution`.

    Attributes:
        q: (N, 4) [rad], Newton's answer seeded from the previous family point (the
            path's seed for the first); NaN at unreachable points.
        converged: (N,) bool, Newton met its tolerance.
        deviation: (N,) [rad], ||wrap(q_newton - q_family)||.
        agrees: (N,) bool: converged, and Newton's answer is within the family step
            (+1e-7 rad) of the family's; for the first point: converged, and the family
            answer is no farther from the seed than Newton's (the family's is the closest).
        breaks: a ``"cross-check"`` :class:`PathBreak` for each point that disagrees.

    """

    q: np.ndarray
    converged: np.ndarray
    deviation: np.ndarray
    agrees: np.ndarray
    breaks: tuple[PathBreak, ...]


def _norm_wrapped(a, b) -> float:
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    return float(np.linalg.norm(np.arctan2(np.sin(d), np.cos(d))))


def cross_check(path: PathSolution, model, data, frame: int, *, tol: float = 1e-10) -> CrossCheck:
    """Re-solve every solved point of ``path`` by :func:`rrrr_pin.newton.newton` and compare.

    Newton (no restarts, tolerance ``tol`` [m]) is seeded from the previous family point.
    """
    n = len(path.targets)
    q_n, deviation = np.full((n, 4), np.nan), np.full(n, np.nan)
    converged, agrees = np.zeros(n, dtype=bool), np.zeros(n, dtype=bool)
    breaks, seed, first = [], path.seed, True
    for i in np.nonzero(path.reachable)[0]:
        result = newton(model, data, frame, path.targets[i], seed, tol=tol, restarts=0)
        q_f = path.q[i]
        q_n[i], converged[i] = result.q, result.converged
        deviation[i] = _norm_wrapped(result.q, q_f)
        family_step = _norm_wrapped(q_f, seed)
        if first:
            ok = path.held_pitch is not None or family_step <= _norm_wrapped(result.q, seed) + 1e-9
        else:
            ok = deviation[i] <= family_step + 1e-7
        agrees[i] = result.converged and ok
        if not agrees[i]:
            breaks.append(PathBreak(int(i), "cross-check", f"point {i}: Newton ({result.status}) lands "
                                    f"{math.degrees(deviation[i]):.4g} deg from the family answer"))
        seed, first = q_f, False
    return CrossCheck(q_n, converged, deviation, agrees, tuple(breaks))
