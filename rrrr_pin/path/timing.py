"""Timed trajectories: a solved path time-parametrised within joint velocity and acceleration limits.

:func:`time_path` hands the joint path to toppra (time-optimal path parametrisation by
reachability analysis, Pham & Pham 2018): a cubic spline (``toppra.SplineInterpolator``)
through the solved points, parametrised by the joint-space arc length s [rad], under
``JointVelocityConstraint`` and ``JointAccelerationConstraint`` (interpolation
discretisation), solved by ``toppra.algorithm.TOPPRA`` on the path's own points as the
grid. The trajectory starts and ends at rest. Between grid points the path acceleration
is constant, so the time of a point is t_(i+1) = t_i + 2 ds / (sd_i + sd_(i+1)) exactly
(sd = ds/dt), and its joint velocity is q'(s_i) sd_i.

toppra is imported inside :func:`time_path` only (it takes about 0.8 s). Radians, seconds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..checks import as_point
from ..errors import InvalidInput, NoSolution
from .result import PathSolution

__all__ = ["DEFAULT_VMAX", "DEFAULT_ACCEL_TIME", "MAX_GRIDPOINTS", "TimedPath", "default_limits", "time_path"]

DEFAULT_VMAX = math.radians(90.0)
"""[rad/s] the velocity limit of a joint whose URDF gives none (90 deg/s)."""
DEFAULT_ACCEL_TIME = 0.5
"""[s] the default acceleration limit takes a joint from rest to its velocity limit in this time
(amax = vmax / 0.5 s: 180 deg/s^2 for 90 deg/s)."""
MAX_GRIDPOINTS = 5000
"""The most toppra grid points; a longer path is parametrised on every k-th point, the rest interpolated."""


@dataclass(frozen=True)
class TimedPath:
    """A path's time law.

    Attributes:
        t: (N,) [s] the time of each point (0 at the first solved point; NaN where unsolved).
        qd: (N, nq) [rad/s] the joint velocities (NaN where unsolved).
        duration: [s] the time of the last solved point.
        vmax: (nq,) [rad/s], amax: (nq,) [rad/s^2] the limits it keeps.

    """

    t: np.ndarray
    qd: np.ndarray
    duration: float
    vmax: np.ndarray
    amax: np.ndarray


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
    owner = np.cumsum(moving) - 1  # each point takes the time of the last moving point at or before it
    t_out[idx] = t_keep[owner]
    qd_out[idx] = np.where(moving[:, None], qd_keep[owner], 0.0)
    return TimedPath(t_out, qd_out, float(t_keep[-1]), vmax, amax)


def _toppra(ss, q, grid, vmax, amax):
    """(sd [rad/s] at the grid points, the spline q(s)): toppra's time-optimal law of the spline through (ss, q)."""
    import logging

    logging.getLogger("toppra").setLevel(logging.ERROR)  # it logs every solver choice at INFO/WARNING
    import toppra
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    path = toppra.SplineInterpolator(ss, q)
    velocity = constraint.JointVelocityConstraint(np.c_[-vmax, vmax])
    acceleration = constraint.JointAccelerationConstraint(
        np.c_[-amax, amax], discretization_scheme=constraint.DiscretizationType.Interpolation)
    instance = algo.TOPPRA([velocity, acceleration], path, gridpoints=grid, solver_wrapper="seidel")
    _, sd, _ = instance.compute_parameterization(0.0, 0.0)
    if sd is None or not np.all(np.isfinite(sd)):
        raise NoSolution("toppra found no time law for the path within the joint limits "
                         f"(vmax {np.degrees(vmax).round(6).tolist()} deg/s, "
                         f"amax {np.degrees(amax).round(6).tolist()} deg/s^2)")
    return np.asarray(sd, dtype=float), path
