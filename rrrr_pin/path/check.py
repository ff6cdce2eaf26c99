"""The corrected Newton as a cross-check of a solved path (:func:`cross_check`).

Re-exported by :mod:`rrrr_pin.path`. Angles in radians, positions in metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..angles import wrap_array
from ..ik.newton import newton
from .result import PathBreak, PathSolution

__all__ = ["CrossCheck", "cross_check", "all_breaks", "AGREEMENT_SLACK", "FIRST_POINT_SLACK"]

AGREEMENT_SLACK = 1e-7
"""[rad] Newton agrees at a point (after the first) when it lands within the family's step
from the previous point plus this of the family's answer: ``deviation <= step + AGREEMENT_SLACK``."""
FIRST_POINT_SLACK = 1e-9
"""[rad] At the first point Newton agrees when the family's answer is no farther from the seed
than Newton's plus this (the family's answer is the closest member; Newton's may be another)."""


@dataclass(frozen=True)
class CrossCheck:
    """The corrected Newton re-solving each point of a :class:`PathSolution`.

    Attributes:
        q: (N, nq) [rad], Newton's answer seeded from the previous family point (the
            path's seed for the first); NaN at unreachable points.
        converged: (N,) bool, Newton met its tolerance.
        deviation: (N,) [rad], ||wrap(q_newton - q_family)||.
        agrees: (N,) bool: converged, and ``deviation <= bound``; for the first point:
            converged, and the family answer is no farther from the seed than Newton's
            (+ :data:`FIRST_POINT_SLACK`; the family's is the closest member) under the
            min-motion policy without a held branch; converged otherwise (the pitch
            policy or the branch, not the guess, picks the first point).
        breaks: a ``"cross-check"`` :class:`PathBreak` for each point that disagrees.
        bound: (N,) [rad], the largest deviation that agrees at each point: the family's
            step ||wrap(q_family - q_previous)|| + :data:`AGREEMENT_SLACK`; inf at the first
            solved point (judged as above), NaN at unreachable points.

    """

    q: np.ndarray
    converged: np.ndarray
    deviation: np.ndarray
    agrees: np.ndarray
    breaks: tuple[PathBreak, ...]
    bound: np.ndarray

    @property
    def checked(self) -> np.ndarray:
        """(N,) bool: the points Newton re-solved (the solved points of the path)."""
        return ~np.isnan(self.bound)

    @property
    def all_agree(self) -> bool:
        """Newton agrees at every checked point (True, vacuously, when none was checked)."""
        return bool(self.agrees[self.checked].all())

    def worst(self, among=None) -> int | None:
        """Index of the point with the largest deviation among checked points with a finite bound.

        ``among``, an (N,) bool mask, restricts the points looked at; None if there is none.
        """
        mask = self.checked & np.isfinite(self.bound)
        if among is not None:
            mask &= np.asarray(among, dtype=bool)
        if not mask.any():
            return None
        index = np.nonzero(mask)[0]
        return int(index[np.argmax(self.deviation[index])])


def _norm_wrapped(a, b) -> float:
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    return float(np.linalg.norm(wrap_array(d)))


def cross_check(path: PathSolution, model, data, frame: int, *, tol: float = 1e-10) -> CrossCheck:
    """Re-solve every solved point of ``path`` by :func:`rrrr_pin.ik.newton.newton` and compare.

    Newton (no restarts, tolerance ``tol`` [m]) is seeded from the previous family point
    (the path's seed for the first); angles in radians. See :class:`CrossCheck` for when it agrees.
    """
    n = len(path.targets)
    q_n, deviation, bound = np.full(path.q.shape, np.nan), np.full(n, np.nan), np.full(n, np.nan)
    converged, agrees = np.zeros(n, dtype=bool), np.zeros(n, dtype=bool)
    breaks, seed, first = [], path.seed, True
    for i in np.nonzero(path.reachable)[0]:
        result = newton(model, data, frame, path.targets[i], seed, tol=tol, restarts=0)
        q_f = path.q[i]
        q_n[i], converged[i] = result.q, result.converged
        deviation[i] = _norm_wrapped(result.q, q_f)
        family_step = _norm_wrapped(q_f, seed)
        if first:
            bound[i] = math.inf
            # the policy or the held branch, not the guess, picks the first point
            chosen = path.held_pitch is not None or path.policy == "smooth" or path.held_branch is not None
            ok = chosen or family_step <= _norm_wrapped(result.q, seed) + FIRST_POINT_SLACK
        else:
            bound[i] = family_step + AGREEMENT_SLACK
            ok = deviation[i] <= bound[i]
        agrees[i] = result.converged and ok
        if not agrees[i]:
            breaks.append(PathBreak(int(i), "cross-check", f"point {i}: Newton ({result.status}) lands "
                                    f"{math.degrees(deviation[i]):.4g} deg from the family answer"))
        seed, first = q_f, False
    return CrossCheck(q_n, converged, deviation, agrees, tuple(breaks), bound)


def all_breaks(path: PathSolution, check: CrossCheck | None = None) -> tuple[PathBreak, ...]:
    """The breaks of ``path`` and of its cross-check (if any), in index order."""
    extra = check.breaks if check is not None else ()
    return tuple(sorted((*path.breaks, *extra), key=lambda b: b.index))
