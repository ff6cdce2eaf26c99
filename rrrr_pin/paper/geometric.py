"""The paper's geometric solution, ``InvKin_Geometric.m`` (Appendix II), as printed.

It is one branch of the closed-form family (:mod:`rrrr_pin.ik.family`): front
shoulder, elbow up (theta3 = -(pi - beta)), last link horizontal (pitch 0). Its
angles are returned as the MATLAB code computes them (theta2 = alpha + gamma is not
wrapped). Unlike the MATLAB code, which returns a string or complex angles:

* a target outside the workspace raises :class:`Unreachable` (the exact shell test
  of :mod:`rrrr_pin.kinematics.workspace`; the code tests only the outer sphere);
* a reachable target that this branch cannot reach (an acos argument outside
  [-1, 1]) raises :class:`NoSolution`; NaN is never returned.

About 14 % of the paper arm's workspace volume is of the second kind (:func:`coverage`).
"""

from __future__ import annotations

import math

import numpy as np

from ..checks import as_vector
from ..errors import InvalidInput, NoSolution
from ..kinematics.dh import LinkLengths
from ..kinematics.workspace import check_reachable, sample_reachable

__all__ = ["paper_geometric", "paper_solvable", "coverage", "unsolvable_example"]


def paper_geometric(target, links: LinkLengths) -> np.ndarray:
    """Joint angles (theta1..theta4) [rad] of ``InvKin_Geometric.m`` for ``target`` [m].

    Raises :class:`Unreachable` outside the workspace and :class:`NoSolution` where
    the paper's branch (last link horizontal, elbow up) has no solution.
    """
    point = check_reachable(target, links)
    xe, ye, ze = float(point[0]), float(point[1]), float(point[2])
    a1, a2, a3, a4 = links.as_tuple()
    theta1 = math.atan2(ye, xe)
    r = math.sqrt(xe * xe + ye * ye)
    r2 = r - a4
    z2 = ze - a1
    h = math.sqrt(r2 * r2 + z2 * z2)
    cos_beta = (a2 * a2 + a3 * a3 - h * h) / (2.0 * a2 * a3)
    cos_alpha = (h * h + a2 * a2 - a3 * a3) / (2.0 * a2 * h) if h > 0.0 else math.nan
    if not (-1.0 <= cos_beta <= 1.0 and -1.0 <= cos_alpha <= 1.0):
        raise NoSolution(
            f"target {point.tolist()} is reachable but not by the paper's geometric branch "
            f"(last link horizontal, elbow up): its wrist would be {h:.6g} m from the shoulder, "
            f"outside [{abs(a2 - a3):.6g}, {a2 + a3:.6g}] m (acos argument "
            f"{cos_beta if not -1.0 <= cos_beta <= 1.0 else cos_alpha:.6g})",
            target=point,
            pitch=0.0,
        )
    beta = math.acos(cos_beta)
    theta3 = -(math.pi - beta)
    gamma = math.atan2(z2, r2)
    alpha = math.acos(cos_alpha)
    theta2 = alpha + gamma
    theta4 = -(theta2 + theta3)
    return np.array([theta1, theta2, theta3, theta4])


def paper_solvable(targets, links: LinkLengths) -> np.ndarray:
    """Whether :func:`paper_geometric` solves each of ``targets`` (N, 3) [m]: bool (N,).

    Vectorised: the acos arguments of the MATLAB code are in [-1, 1] exactly when
    the wrist distance h [m] is in [|a2 - a3|, a2 + a3] (and h > 0).
    """
    points = as_vector(targets, size=3, what="targets")
    if points.ndim != 2:
        raise InvalidInput("targets", targets, "must be a finite (N, 3) array")
    a1, a2, a3, a4 = links.as_tuple()
    r2 = np.sqrt(points[:, 0] ** 2 + points[:, 1] ** 2) - a4
    z2 = points[:, 2] - a1
    h2 = r2 * r2 + z2 * z2
    h = np.sqrt(h2)
    with np.errstate(divide="ignore", invalid="ignore"):
        cos_beta = (a2 * a2 + a3 * a3 - h2) / (2.0 * a2 * a3)
        cos_alpha = (h2 + a2 * a2 - a3 * a3) / (2.0 * a2 * h)
    return (np.abs(cos_beta) <= 1.0) & (np.abs(cos_alpha) <= 1.0) & (h > 0.0)


def coverage(links: LinkLengths, *, n: int = 100_000, rng: np.random.Generator) -> float:
    """Share (0..1) of ``n`` uniformly sampled reachable targets that the paper's branch solves."""
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise InvalidInput("sample count", n, "must be an integer >= 1")
    return float(np.mean(paper_solvable(sample_reachable(n, links, rng=rng), links)))


def unsolvable_example(links: LinkLengths) -> np.ndarray:
    """A reachable target [m] (3,) that :func:`paper_geometric` cannot solve.

    A point straight above the shoulder, inside the workspace, whose wrist (a4 behind
    it, the last link being horizontal) is farther than a2 + a3 from the shoulder.
    """
    hi = links.a2 + links.a3
    low = max(math.sqrt(max(hi * hi - links.a4**2, 0.0)), links.inner_radius)
    height = 0.5 * (low + links.reach)
    return np.array([0.0, 0.0, links.a1 + height])
