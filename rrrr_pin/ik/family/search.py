"""Searching the closed-form family: the member nearest a seed, and the least-norm member.

The objective ``f(phi) = ||wrap(q(phi) - seed)||^2`` [rad^2] is searched per branch
over the branch's pitch window (parametrised as the two pieces
``phi = psi +/- (B + t (A - B))``, t in [0, 1], so window ends are grid points): a
dense vectorised grid in t, then a bracketed root of the analytic derivative
df/dphi (Illinois regula falsi with bisection fallback) to ~1e-13 rad. That is the
``*_batch`` path; :func:`closest` and :func:`min_norm` (one target) run a scalar
``math`` search (see "scalar path" below) that agrees with it. Re-exported
by :mod:`rrrr_pin.ik.family`, whose branch conventions apply.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...angles import difference_array, wrap, wrap_array
from ...checks import as_point, as_points, as_xyz, per_target
from ...errors import InvalidInput
from ...kinematics.planar import (
    BRANCHES,
    ELBOW_SIGNS,
    SHOULDER_SIGNS,
    ArmGeometry,
    Branch,
    base_solve_array,
    solve_array,
    windows_array,
)
from ...kinematics.workspace import reachable_xyz, workspace_of
from .branches import arm_of, joints, joints_array
from .scalar import closest_scalar

__all__ = ["FamilySolution", "FamilyBatch", "closest", "min_norm", "closest_batch", "min_norm_batch"]

_GRID = 96
_PHI_TOL = 1e-13


@dataclass(frozen=True)
class FamilySolution:
    """A family member chosen by :func:`closest` or :func:`min_norm`.

    Attributes:
        q: joint angles (4,) [rad], each in (-pi, pi].
        branch: its :class:`Branch`.
        pitch: its pitch q2 + q3 + q4 [rad], in (-pi, pi].
        distance: ||wrap(q - seed)|| [rad] (for :func:`min_norm`, ||q||).

    """

    q: np.ndarray
    branch: Branch
    pitch: float
    distance: float


@dataclass(frozen=True)
class FamilyBatch:
    """Batch results of :func:`closest_batch` / :func:`min_norm_batch`.

    Attributes: q (N, 4) [rad]; branch (N,) int index into :data:`BRANCHES` (-1 if
    not ok); pitch (N,) [rad]; distance (N,) [rad]; ok (N,) bool (False: the target
    is unreachable and its row is NaN).
    """

    q: np.ndarray
    branch: np.ndarray
    pitch: np.ndarray
    distance: np.ndarray
    ok: np.ndarray


def _evaluate(arm, X, Z, phi, sign, seed):
    """(t2, t3, t4, f, g) at pitch phi: f = sum wrap(t_i - seed_i)^2 (i = 2..4), g = df/dphi (planar angles)."""
    t2, t3, t4, _, dt2, dt3 = solve_array(arm, X, Z, phi, sign, derivative=True)
    t4 = np.where(t4 == -np.pi, np.pi, t4)
    e2, e3, e4 = (difference_array(t, seed[..., k]) for k, t in ((1, t2), (2, t3), (3, t4)))
    with np.errstate(invalid="ignore"):
        g = 2.0 * (e2 * dt2 + e3 * dt3 + e4 * (1.0 - dt2 - dt3))
    return t2, t3, t4, e2 * e2 + e3 * e3 + e4 * e4, g


def _refine(lo, hi, glo, ghi, g_at, span):
    """Bracketed root of g in t (Illinois regula falsi, bisection when it stalls)."""
    active = np.ones(lo.shape, dtype=bool)
    side = np.zeros(lo.shape)
    for it in range(120):
        active &= (hi - lo) * span > _PHI_TOL
        if not active.any():
            break
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            x = (lo * ghi - hi * glo) / (ghi - glo)
        bad = ~np.isfinite(x) | (x <= lo) | (x >= hi) | (it >= 60)
        x = np.where(bad, 0.5 * (lo + hi), x)
        gx = g_at(x)
        neg, pos = active & (gx < 0), active & (gx > 0)
        done = active & ~neg & ~pos
        ghi = np.where(neg & (side < 0), 0.5 * ghi, ghi)
        glo = np.where(pos & (side > 0), 0.5 * glo, glo)
        lo, glo = np.where(neg | done, x, lo), np.where(neg, gx, glo)
        hi, ghi = np.where(pos | done, x, hi), np.where(pos, gx, ghi)
        side = np.where(neg, -1.0, np.where(pos, 1.0, side))
    return 0.5 * (lo + hi)


def _closest_block(arm: ArmGeometry, points, seeds, branch_ids):
    """The vectorised search for a block of targets; seeds are planar angles in (-pi, pi]."""
    n, ids = len(points), np.array(branch_ids)
    x, y, z = points[:, 0], points[:, 1], points[:, 2]
    seed1 = seeds[:, 0]
    planes = [base_solve_array(arm, x, y, z, back, seed1) for back in (False, True)]
    in_range = workspace_of(arm).in_range
    cols = np.repeat(ids, 2)  # each branch: piece +1 and piece -1 of its window
    piece = np.tile([1.0, -1.0], len(ids))
    shoulder = (SHOULDER_SIGNS[cols] < 0).astype(int)
    X = np.stack([planes[0][1], planes[1][1]], axis=1)[:, shoulder]
    Z = np.broadcast_to(planes[0][2][:, None], X.shape)
    faces = np.stack([pl[3] & in_range(pl[1], pl[2]) for pl in planes], axis=1)[:, shoulder]
    sign = np.broadcast_to(ELBOW_SIGNS[cols], X.shape)
    psi, big, small = windows_array(arm, X, Z)
    span = big - small
    q1 = wrap_array(np.stack([planes[0][0], planes[1][0]], axis=1))[:, shoulder]
    f1 = difference_array(q1, seed1[:, None]) ** 2
    seed_c = np.broadcast_to(seeds[:, None, :], X.shape + (4,))

    def phi_of(t, psi=psi, piece=piece, small=small, span=span):
        return psi + piece * (small + t * span)

    t = np.linspace(0.0, 1.0, _GRID)
    phi = phi_of(t, psi[..., None], piece[:, None], small[..., None], span[..., None])
    _, _, _, f, g = _evaluate(arm, X[..., None], Z[..., None], phi, sign[..., None], seed_c[..., None, :])
    g = g * (piece[:, None] * span[..., None])  # d f / d t
    g[..., 0] = np.where(np.isfinite(g[..., 0]), g[..., 0], -np.inf)
    g[..., -1] = np.where(np.isfinite(g[..., -1]), g[..., -1], np.inf)
    best = np.argmin(f, axis=-1)
    f_grid = np.take_along_axis(f, best[..., None], -1)[..., 0]
    g_best = np.take_along_axis(g, best[..., None], -1)[..., 0]
    low = np.where(g_best < 0, best, best - 1)
    bracket = (low >= 0) & (low + 1 <= _GRID - 1) & (g_best != 0)
    low = np.clip(low, 0, _GRID - 2)
    glo = np.take_along_axis(g, low[..., None], -1)[..., 0]
    ghi = np.take_along_axis(g, low[..., None] + 1, -1)[..., 0]
    bracket &= (glo < 0) & (ghi > 0)
    t_best = t[best]
    sel = np.nonzero(bracket)  # refine the bracketed columns, flattened
    if sel[0].size:
        args = (X[sel], Z[sel], sign[sel], seed_c[sel])
        sub = (psi[sel], piece[sel[1]], small[sel], span[sel])

        def g_at(tt):
            return _evaluate(arm, args[0], args[1], phi_of(tt, *sub), args[2], args[3])[4] * sub[1] * sub[3]

        t_ref = _refine(t[low[sel]], t[low[sel] + 1], glo[sel], ghi[sel], g_at, sub[3])
        f_ref = _evaluate(arm, args[0], args[1], phi_of(t_ref, *sub), args[2], args[3])[3]
        better = f_ref < f_grid[sel]
        t_best[sel] = np.where(better, t_ref, t_best[sel])
        f_grid[sel] = np.where(better, f_ref, f_grid[sel])
    total = np.where(faces, f_grid + f1, np.inf)
    total = np.where(np.isfinite(total), total, np.inf)
    col = np.argmin(total, axis=1)
    r = np.arange(n)
    phi_best = phi_of(t_best[r, col], psi[r, col], piece[col], small[r, col], span[r, col])
    t2, t3, t4, _, _ = _evaluate(arm, X[r, col], Z[r, col], phi_best, sign[r, col], seed_c[r, col])
    angles = np.stack([q1[r, col], t2, t3, t4], axis=1)
    angles[angles == -np.pi] = np.pi
    return angles, cols[col], wrap_array(phi_best), np.sqrt(total[r, col])


def _closest_many(arm: ArmGeometry, points, seeds, branch_ids) -> FamilyBatch:
    """Search every reachable target; ``seeds`` (N, 4) are joint angles [rad]."""
    n = len(points)
    q, branch = np.full((n, 4), np.nan), np.full(n, -1)
    pitch, distance = np.full(n, np.nan), np.full(n, np.nan)
    ok = workspace_of(arm).shoulder_masks(points)[:, [b // 2 for b in branch_ids]].any(axis=1)
    seeds_t = _planar_seeds(arm, seeds)
    index = np.nonzero(ok)[0]
    block = 256
    for start in range(0, len(index), block):
        part = index[start:start + block]
        q[part], branch[part], pitch[part], distance[part] = _closest_block(arm, points[part], seeds_t[part],
                                                                            branch_ids)
    q[index] = joints_array(arm, q[index])
    return FamilyBatch(q, branch, pitch, distance, ok)


def _planar_seeds(arm: ArmGeometry, seeds: np.ndarray) -> np.ndarray:
    """Seeds (N, 4) [rad] as planar angles wrapped to (-pi, pi] (the search's coordinates)."""
    return wrap_array(seeds * np.asarray(arm.signs) + np.asarray(arm.offsets))


def _branch_ids(branch) -> tuple[int, ...]:
    if branch is None:
        return tuple(range(4))
    if not isinstance(branch, Branch):
        raise InvalidInput("branch", branch, "must be a rrrr_pin.kinematics.planar.Branch or None")
    return (BRANCHES.index(branch),)


POLISH_TOL = 1e-14
"""Relative FK residual (of the reach) above which a family member is polished by Gauss-Newton."""
TRUST = 1e-9
"""Relative FK residual above which the scalar search's answer is replaced by the vectorised one's."""


def _polish(arm: ArmGeometry, q: np.ndarray, point: np.ndarray) -> np.ndarray:
    """At most three minimum-norm Gauss-Newton steps on the closed-form FK from ``q`` [rad].

    At a window end (straight or folded elbow) the closed form's square root keeps only
    half the digits (an FK error of ~1e-8 m); the steps restore full precision while
    moving q by about as much (the least joint change that does it).
    """
    for _ in range(3):
        residual = point - arm.fk(q)
        if np.linalg.norm(residual) <= POLISH_TOL * arm.reach:
            break
        q = q + np.linalg.lstsq(arm.jacobian(q), residual, rcond=1e-12)[0]
    return wrap_array(q)


def _finish(arm: ArmGeometry, q, b, point, seed) -> FamilySolution:
    q = np.array(q, dtype=float)
    if np.linalg.norm(arm.fk(q) - point) > POLISH_TOL * arm.reach:
        q = _polish(arm, q, point)
    distance = float(np.linalg.norm(difference_array(q, np.asarray(seed))))
    _, t2, t3, t4 = arm.planar_angles(q.tolist())
    return FamilySolution(q, BRANCHES[b], wrap(t2 + t3 + t4), distance)


def _search(arm: ArmGeometry, point, seed: list[float], branch_ids) -> FamilySolution:
    """The scalar search, checked: an answer that misses the target is redone vectorised.

    ``seed``: joint angles [rad], each in (-pi, pi].
    """
    seed_t = [wrap(v) for v in arm.planar_angles(seed)]
    t, b, _, _ = closest_scalar(arm, point, seed_t, branch_ids, workspace_of(arm).in_range)
    q = np.array(joints(arm, *t))
    target = np.asarray(point)
    if np.linalg.norm(arm.fk(q) - target) > TRUST * arm.reach:
        found = _closest_many(arm, target[None, :], np.array([seed], dtype=float), branch_ids)
        q, b = found.q[0], int(found.branch[0])
    return _finish(arm, q, b, target, seed)


def _seed(seed) -> list[float]:
    return [wrap(a) for a in as_point(seed, size=4, what="seed").tolist()]


def closest(target, seed, arm, *, branch: Branch | None = None) -> FamilySolution:
    """The family member nearest ``seed`` (4,) [rad] in ||wrap(q - seed)||, for ``target`` [m].

    ``arm``: an ArmGeometry or the paper's LinkLengths. Searches every branch (or only
    ``branch``) over its whole pitch window, window ends included. Raises
    :class:`~rrrr_pin.errors.Unreachable` outside the workspace.
    """
    arm = arm_of(arm)
    return _search(arm, reachable_xyz(as_xyz(target), arm), _seed(seed), _branch_ids(branch))


def min_norm(target, arm) -> FamilySolution:
    """The family member of least ||q|| [rad] (angles wrapped to (-pi, pi]) for ``target`` [m]."""
    arm = arm_of(arm)
    return _search(arm, reachable_xyz(as_xyz(target), arm), [0.0] * 4, (0, 1, 2, 3))


def closest_batch(targets, seeds, arm, *, branch: Branch | None = None) -> FamilyBatch:
    """Vectorised :func:`closest`: targets (N, 3) [m], seeds (4,) or (N, 4) [rad]."""
    arm = arm_of(arm)
    points = as_points(targets)
    seeds = np.ascontiguousarray(per_target(seeds, len(points), 4, "seeds"))
    return _closest_many(arm, points, seeds, _branch_ids(branch))


def min_norm_batch(targets, arm) -> FamilyBatch:
    """Vectorised :func:`min_norm`: targets (N, 3) [m]."""
    arm = arm_of(arm)
    points = as_points(targets)
    return _closest_many(arm, points, np.zeros((len(points), 4)), tuple(range(4)))
