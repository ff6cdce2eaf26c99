"""Timed trajectories: a solved path time-parametrised within joint velocity and acceleration limits.

:func:`time_path` hands the joint path to toppra (time-optimal path parametrisation by
reachability analysis, Pham & Pham 2018): a cubic spline (``toppra.SplineInterpolator``)
through the solved points, parametrised by the joint-space arc length s [rad], under
``JointVelocityConstraint`` and ``JointAccelerationConstraint`` (interpolation
discretisation), solved by ``toppra.algorithm.TOPPRA`` on the path's own points as the
grid. The trajectory starts and ends at rest. Between grid points the path acceleration
is constant, so the time of a point is t_(i+1) = t_i + 2 ds / (sd_i + sd_(i+1)) exactly
(sd = ds/dt), and its joint velocity is q'(s_i) sd_i. toppra runs on limits rescaled to
about 1 (the time law of vmax/c, amax/c^2 is c times slower), so tiny and huge limits
alike stay within its numerical range.

toppra bounds the motion along the spline, but the output is the points: moving through
them at their times can accelerate harder where the joint path bends sharply (a kink of
the constant or min-motion pitch policy). The point-wise measure -- the mean velocity of
each interval, and the change of it between neighbouring intervals over the time between
their midpoints (central finite differences) -- is therefore checked too, and where it
exceeds a limit by more than :data:`STRETCH_TOLERANCE` the whole time law is stretched
uniformly by the smallest factor that brings every joint back within its limits (speeds
scale by 1/f, accelerations by 1/f^2). :attr:`TimedPath.stretch` says by how much; a
stretched law is within the limits but no longer time-optimal for the path.

toppra is imported inside :func:`time_path` only (it takes about 0.8 s). Radians, seconds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..checks import as_point
from ..errors import InvalidInput, NoSolution
from .result import PathSolution

__all__ = ["DEFAULT_VMAX", "DEFAULT_ACCEL_TIME", "MAX_GRIDPOINTS", "STRETCH_TOLERANCE", "TimedPath",
           "default_limits", "point_rates", "time_path"]

DEFAULT_VMAX = math.radians(90.0)
"""[rad/s] the velocity limit of a joint whose URDF gives none (90 deg/s)."""
DEFAULT_ACCEL_TIME = 0.5
"""[s] the default acceleration limit takes a joint from rest to its velocity limit in this time
(amax = vmax / 0.5 s: 180 deg/s^2 for 90 deg/s)."""
MAX_GRIDPOINTS = 5000
"""The most toppra grid points; a longer path is parametrised on every k-th point, the rest interpolated."""
STRETCH_TOLERANCE = 0.01
"""[1] how far (a share) the points' finite-difference speed or acceleration may exceed a limit before the
time law is stretched (toppra's own law through smooth points is within it)."""


@dataclass(frozen=True)
class TimedPath:
    """A path's time law.

    Attributes:
        t: (N,) [s] the time of each point (0 at the first solved point; NaN where unsolved).
        qd: (N, nq) [rad/s] the joint velocities (NaN where unsolved).
        duration: [s] the time of the last solved point.
        vmax: (nq,) [rad/s], amax: (nq,) [rad/s^2] the limits it keeps.
        stretch: [1] the factor toppra's time-optimal law was stretched by so that the points keep the
            limits (1.0: not stretched; above 1 the joint path has kinks and the law is not time-optimal).

    """

    t: np.ndarray
    qd: np.ndarray
    duration: float
    vmax: np.ndarray
    amax: np.ndarray
    stretch: float = 1.0


def default_limits(model, *, vmax=None, amax=None) -> tuple[np.ndarray, np.ndarray]:
    """Per-joint (vmax [rad/s], amax [rad/s^2]) for a Pinocchio ``model``.

    ``vmax``/``amax``: one number for every joint or one per joint (nv); by default the
    URDF's velocity limit where it gives one (finite, > 0), else :data:`DEFAULT_VMAX`, and
    amax = vmax / :data:`DEFAULT_ACCEL_TIME`.
    """
    nv = model.nv
    if vmax is None:
        urdf = np.asarray(model.velocityLimit, dtype=float)
        v = np.where(np.isfinite(urdf) & (urdf > 0.0), urdf, DEFAULT_VMAX)
    else:
        v = _per_joint(vmax, nv, "vmax")
    a = v / DEFAULT_ACCEL_TIME if amax is None else _per_joint(amax, nv, "amax")
    return v, a


def _per_joint(value, n: int, what: str) -> np.ndarray:
    flat = np.atleast_1d(np.asarray(value, dtype=object)).ravel()
    if flat.size not in (1, n):
        raise InvalidInput(what, flat.tolist(), f"must be one number or {n}, one per joint")
    out = as_point((np.repeat(flat, n) if flat.size == 1 else flat).tolist(), size=n, what=what)
    if not (out > 0.0).all():
        raise InvalidInput(what, out.tolist(), "must be > 0")
    return out


def point_rates(q, t) -> tuple[np.ndarray, np.ndarray]:
    """Finite differences of points ``q`` (N, nq) [rad] at times ``t`` (N,) [s]: (velocity, acceleration).

    The velocity (N-1, nq) [rad/s] is the mean over each interval, the acceleration the change of it between
    neighbouring intervals over the time between their midpoints (N-2, nq) [rad/s^2]. ``t`` must
    increase strictly.
    """
    q, t = np.asarray(q, dtype=float), np.asarray(t, dtype=float)
    v = np.diff(q, axis=0) / np.diff(t)[:, None]
    mid = 0.5 * (t[1:] + t[:-1])
    return v, np.diff(v, axis=0) / np.diff(mid)[:, None]


def _stretch(q, t, vmax, amax) -> float:
    """The smallest factor >= 1 by which stretching the times ``t`` brings the points ``q`` within the limits."""
    v, a = point_rates(q, t)
    speed, accel = float((np.abs(v) / vmax).max(initial=0.0)), float((np.abs(a) / amax).max(initial=0.0))
    if max(speed, accel) <= 1.0 + STRETCH_TOLERANCE:
        return 1.0
    return max(1.0, speed, math.sqrt(accel))


def time_path(solution: PathSolution, *, vmax, amax) -> TimedPath:
    """The time-optimal law of ``solution``'s solved points within ``vmax`` (nq,) [rad/s] and ``amax`` (nq,) [rad/s^2].

    The joint path is unwrapped across +-pi. Unsolved points get NaN; a path that does not
    move (or has one solved point) takes 0 s. Raises :class:`NoSolution` when toppra finds
    no parametrisation.
    """
    q_all = solution.q
    nq = q_all.shape[1]
    vmax, amax = _per_joint(vmax, nq, "vmax"), _per_joint(amax, nq, "amax")
    n = len(q_all)
    t_out, qd_out = np.full(n, np.nan), np.full((n, nq), np.nan)
    idx = np.nonzero(solution.reachable)[0]
    if len(idx) == 0:
        return TimedPath(t_out, qd_out, 0.0, vmax, amax)
    q = np.unwrap(q_all[idx], axis=0)
    ds = np.linalg.norm(np.diff(q, axis=0), axis=1)
    s = np.r_[0.0, np.cumsum(ds)]
    moving = np.r_[True, ds > 1e-12 * max(1.0, s[-1])]  # points that move on from the previous one
    if s[-1] <= 0.0 or moving.sum() < 2:
        t_out[idx], qd_out[idx] = 0.0, 0.0
        return TimedPath(t_out, qd_out, 0.0, vmax, amax)
    keep = np.nonzero(moving)[0]
    ss, qq = s[keep], q[keep]
    grid = ss if len(ss) <= MAX_GRIDPOINTS else ss[np.unique(np.linspace(0, len(ss) - 1, MAX_GRIDPOINTS).round()
                                                             .astype(int))]
    sd_grid, spline = _toppra(ss, qq, grid, vmax, amax)
    x = np.interp(ss, grid, sd_grid ** 2)  # sd^2 is linear in s between grid points (constant sdd)
    sd = np.sqrt(np.maximum(x, 0.0))
    dt = 2.0 * np.diff(ss) / np.maximum(sd[1:] + sd[:-1], 1e-300)
    t_keep = np.r_[0.0, np.cumsum(dt)]
    qd_keep = np.asarray(spline(ss, 1)).reshape(len(ss), nq) * sd[:, None]
    stretch = _stretch(qq, t_keep, vmax, amax)
    t_keep, qd_keep = t_keep * stretch, qd_keep / stretch
    owner = np.cumsum(moving) - 1  # each point takes the time of the last moving point at or before it
    t_out[idx] = t_keep[owner]
    qd_out[idx] = np.where(moving[:, None], qd_keep[owner], 0.0) + 0.0  # + 0.0: no -0.0 at rest
    return TimedPath(t_out, qd_out, float(t_keep[-1]), vmax, amax, stretch)


def _toppra(ss, q, grid, vmax, amax):
    """(sd [rad/s] at the grid points, the spline q(s)): toppra's time-optimal law of the spline through (ss, q)."""
    import logging

    logging.getLogger("toppra").setLevel(logging.ERROR)  # it logs every solver choice at INFO/WARNING
    import toppra
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    path = toppra.SplineInterpolator(ss, q)
    # The law of (vmax / c, amax / c^2) is sd / c: solve it with limits about 1, then scale back.
    c = min(float(vmax.max()), math.sqrt(float(amax.max())))
    velocity = constraint.JointVelocityConstraint(np.c_[-vmax, vmax] / c)
    acceleration = constraint.JointAccelerationConstraint(
        np.c_[-amax, amax] / (c * c), discretization_scheme=constraint.DiscretizationType.Interpolation)
    instance = algo.TOPPRA([velocity, acceleration], path, gridpoints=grid, solver_wrapper="seidel")
    _, sd, _ = instance.compute_parameterization(0.0, 0.0)
    if sd is None or not np.all(np.isfinite(sd)):
        raise NoSolution("toppra found no time law for the path within the joint limits "
                         f"(vmax {' '.join(f'{v:g}' for v in np.degrees(vmax))} deg/s, "
                         f"amax {' '.join(f'{a:g}' for a in np.degrees(amax))} deg/s^2)")
    return c * np.asarray(sd, dtype=float), path
