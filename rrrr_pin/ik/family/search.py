"""Searching the closed-form family: the member nearest a seed, and the least-norm member.

The objective ``f(phi) = ||wrap(q(phi) - seed)||^2`` [rad^2] is searched per branch
over the branch's pitch window (parametrised as the two pieces
``phi = psi +/- (B + t (A - B))``, t in [0, 1], so window ends are grid points): a
dense vectorised grid in t, then a bracketed root of the analytic derivative
df/dphi (Illinois regula falsi with bisection fallback) to ~1e-13 rad. That is the
``*_batch`` path; :func:`closest` and :func:`min_norm` (one target) run a scalar
``math`` search (see "scalar path" below) that agrees with it. Re-exported
by :mod:`rrrr_pin.family`, whose branch conventions apply.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...checks import as_vector
from ...errors import InvalidInput
from ...kinematics.dh import LinkLengths, fk_position, jacobian
from ...kinematics.workspace import reachable_xyz
from .branches import (
    _SHOULDER_SIGN,
    _SIGNS,
    BRANCHES,
    Branch,
    _constants,
    _per_target,
    _reach_ok,
    _targets,
    _wrap_array,
    wrap,
)
from .scalar import closest_scalar as _closest_scalar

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


def _window_arrays(rho, zz, links):
    """Vectorised :func:`_window_params`: (psi, A, B) [rad]."""
    a4, hi, lo = links.a4, links.a2 + links.a3, abs(links.a2 - links.a3)
    d = np.sqrt(rho * rho + zz * zz)
    with np.errstate(divide="ignore", invalid="ignore"):
        den = 4.0 * a4 * d
        outer = np.where(d > 0, (hi - d + a4) * (hi + d - a4) / den, 1.0)
        inner = np.where(d > 0, (lo - d + a4) * (lo + d - a4) / den, 0.0)
    big = 2.0 * np.arcsin(np.sqrt(np.clip(outer, 0.0, 1.0)))
    small = 2.0 * np.arcsin(np.sqrt(np.clip(inner, 0.0, 1.0)))
    return np.arctan2(zz, rho), big, small


def _difference(q, seed):
    """wrap(q - seed) [rad] for q and seed both already in (-pi, pi] (one conditional 2 pi)."""
    d = q - seed
    return d - (2.0 * np.pi) * (d > np.pi) + (2.0 * np.pi) * (d <= -np.pi)


def _evaluate(rho, zz, phi, sign, seed, links):
    """(q2, q3, q4, f, g) at pitch phi: f = sum wrap(q_i - seed_i)^2 (i = 2..4), g = df/dphi."""
    a2, a3, a4 = links.a2, links.a3, links.a4
    hi2, lo2, _, _ = _constants(links)
    c, s = np.cos(phi), np.sin(phi)
    wx, wz = rho - a4 * c, zz - a4 * s
    w2 = wx * wx + wz * wz
    u, v = np.maximum(hi2 - w2, 0.0), np.maximum(w2 - lo2, 0.0)
    c3 = (v - u) / (4.0 * a2 * a3)
    s3 = sign * np.sqrt(u * v) / (2.0 * a2 * a3)
    q3 = np.arctan2(s3, c3)
    k1, k2 = a2 + a3 * c3, a3 * s3
    q2 = np.arctan2(wz * k1 - wx * k2, wx * k1 + wz * k2)
    l1, l2 = a3 + a2 * c3, -a2 * s3
    pr, pim = wx * l1 + wz * l2, wx * l2 - wz * l1
    q4 = np.arctan2(s * pr + c * pim, c * pr - s * pim)
    zero = w2 == 0.0
    if zero.any():
        q4 = np.where(zero, _wrap_array(phi - q2 - q3), q4)
    e2, e3, e4 = (_difference(q, seed[..., k]) for k, q in ((1, q2), (2, q3), (3, q4)))
    with np.errstate(divide="ignore", invalid="ignore"):
        det = a2 * a3 * s3
        dq2 = a4 * a3 * ((s * pr + c * pim) / w2) / det  # sin(q4): |conj(w) l| = |w|^2
        dq3 = -a4 * (wx * s - wz * c) / det
        g = 2.0 * (e2 * dq2 + e3 * dq3 + e4 * (1.0 - dq2 - dq3))
    return q2, q3, q4, e2 * e2 + e3 * e3 + e4 * e4, g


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


def _closest_block(points, seeds, links, branch_ids):
    n, ids = len(points), np.array(branch_ids)
    seeds = _wrap_array(seeds)
    x, y, zz = points[:, 0], points[:, 1], points[:, 2] - links.a1
    rho = np.sqrt(x * x + y * y)
    axis = rho == 0.0
    seed1 = seeds[:, 0]
    q1 = np.stack([np.where(axis, seed1, _wrap_array(np.arctan2(y, x))),
                   np.where(axis, seed1, _wrap_array(np.arctan2(-y, -x)))], axis=1)
    cols = np.repeat(ids, 2)  # each branch: piece +1 and piece -1 of its window
    piece = np.tile([1.0, -1.0], len(ids))
    shoulder = (_SHOULDER_SIGN[cols] < 0).astype(int)
    rho_c = rho[:, None] * _SHOULDER_SIGN[cols]
    zz_c = np.broadcast_to(zz[:, None], rho_c.shape)
    sign = np.broadcast_to(_SIGNS[cols], rho_c.shape)
    psi, big, small = _window_arrays(rho_c, zz_c, links)
    span = big - small
    q1_c = q1[:, shoulder]
    f1 = _wrap_array(q1_c - seed1[:, None]) ** 2
    seed_c = np.broadcast_to(seeds[:, None, :], rho_c.shape + (4,))

    def phi_of(t, psi=psi, piece=piece, small=small, span=span):
        return psi + piece * (small + t * span)

    t = np.linspace(0.0, 1.0, _GRID)
    phi = phi_of(t, psi[..., None], piece[:, None], small[..., None], span[..., None])
    grid_args = (rho_c[..., None], zz_c[..., None], phi, sign[..., None], seed_c[..., None, :])
    _, _, _, f, g = _evaluate(*grid_args, links)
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
    # refine the bracketed columns, flattened
    sel = np.nonzero(bracket)
    if sel[0].size:
        args = (rho_c[sel], zz_c[sel], sign[sel], seed_c[sel])
        sub = (psi[sel], piece[sel[1]], small[sel], span[sel])

        def g_at(tt):
            return _evaluate(args[0], args[1], phi_of(tt, *sub), args[2], args[3], links)[4] * sub[1] * sub[3]

        t_ref = _refine(t[low[sel]], t[low[sel] + 1], glo[sel], ghi[sel], g_at, sub[3])
        f_ref = _evaluate(args[0], args[1], phi_of(t_ref, *sub), args[2], args[3], links)[3]
        better = f_ref < f_grid[sel]
        t_best[sel] = np.where(better, t_ref, t_best[sel])
        f_grid[sel] = np.where(better, f_ref, f_grid[sel])
    total = f_grid + f1
    total = np.where(np.isfinite(total), total, np.inf)
    col = np.argmin(total, axis=1)
    r = np.arange(n)
    phi_best = phi_of(t_best[r, col], psi[r, col], piece[col], small[r, col], span[r, col])
    q2, q3, q4, _, _ = _evaluate(rho_c[r, col], zz_c[r, col], phi_best, sign[r, col], seed_c[r, col], links)
    q = np.stack([q1_c[r, col], q2, q3, q4], axis=1)
    q[q == -np.pi] = np.pi
    return q, cols[col], _wrap_array(phi_best), np.sqrt(total[r, col])


def _closest_many(points, seeds, links, branch_ids) -> FamilyBatch:
    n = len(points)
    q, branch = np.full((n, 4), np.nan), np.full(n, -1)
    pitch, distance = np.full(n, np.nan), np.full(n, np.nan)
    ok = _reach_ok(points[:, 0] ** 2 + points[:, 1] ** 2, points[:, 2] - links.a1, links)
    index = np.nonzero(ok)[0]
    block = 256
    for start in range(0, len(index), block):
        part = index[start:start + block]
        q[part], branch[part], pitch[part], distance[part] = _closest_block(
            points[part], seeds[part], links, branch_ids)
    return FamilyBatch(q, branch, pitch, distance, ok)


def _branch_ids(branch) -> tuple[int, ...]:
    if branch is None:
        return tuple(range(4))
    if not isinstance(branch, Branch):
        raise InvalidInput("branch", branch, "must be a rrrr_pin.family.Branch or None")
    return (BRANCHES.index(branch),)


def _seed(seed) -> list[float]:
    seed = as_vector(seed, size=4, what="seed")
    if seed.shape != (4,):
        raise InvalidInput("seed", seed, f"must have shape (4,), got {seed.shape}")
    return [wrap(a) for a in seed.tolist()]


POLISH_TOL = 1e-14
"""Relative FK residual (of the reach) above which a family member is polished by Gauss-Newton."""
TRUST = 1e-9
"""Relative FK residual above which the scalar search's answer is replaced by the vectorised one's."""


def _polish(q: np.ndarray, point, links: LinkLengths) -> np.ndarray:
    """At most three minimum-norm Gauss-Newton steps on eq. 1 from ``q`` [rad].

    At a window end (straight or folded elbow) the closed form's square root keeps only
    half the digits (an FK error of ~1e-8 m); the steps restore full precision while
    moving q by about as much (the least joint change that does it).
    """
    target = np.asarray(point, dtype=float)
    for _ in range(3):
        residual = target - fk_position(q, links)
        if np.linalg.norm(residual) <= POLISH_TOL * links.reach:
            break
        q = q + np.linalg.lstsq(jacobian(q, links), residual, rcond=1e-12)[0]
    return _wrap_array(q)


def _finish(q, b, point, seed, links: LinkLengths) -> FamilySolution:
    q = np.array(q, dtype=float)
    if np.linalg.norm(fk_position(q, links) - np.asarray(point)) > POLISH_TOL * links.reach:
        q = _polish(q, point, links)
    distance = float(np.linalg.norm(_wrap_array(q - np.asarray(seed))))
    return FamilySolution(q, BRANCHES[b], wrap(float(q[1] + q[2] + q[3])), distance)


def _search(point, seed, links: LinkLengths, branch_ids) -> FamilySolution:
    """The scalar search, checked: an answer that misses the target is redone vectorised."""
    q, b, _, _ = _closest_scalar(point, seed, links, branch_ids)
    if np.linalg.norm(fk_position(np.array(q), links) - np.asarray(point)) > TRUST * links.reach:
        qs, bs, _, _ = _closest_block(np.array([point], dtype=float), np.array([seed], dtype=float), links,
                                      branch_ids)
        q, b = qs[0], int(bs[0])
    return _finish(q, b, point, seed, links)


def closest(target, seed, links: LinkLengths, *, branch: Branch | None = None) -> FamilySolution:
    """The family member nearest ``seed`` (4,) [rad] in ||wrap(q - seed)||, for ``target`` [m].

    Searches every branch (or only ``branch``) over its whole pitch window,
    window ends included. Raises :class:`Unreachable` outside the workspace.
    """
    return _search(reachable_xyz(target, links), _seed(seed), links, _branch_ids(branch))


def min_norm(target, links: LinkLengths) -> FamilySolution:
    """The family member of least ||q|| [rad] (angles wrapped to (-pi, pi]) for ``target`` [m]."""
    return _search(reachable_xyz(target, links), [0.0] * 4, links, (0, 1, 2, 3))


def closest_batch(targets, seeds, links: LinkLengths, *, branch: Branch | None = None) -> FamilyBatch:
    """Vectorised :func:`closest`: targets (N, 3) [m], seeds (4,) or (N, 4) [rad]."""
    points = _targets(targets)
    seeds = np.ascontiguousarray(_per_target(seeds, len(points), 4, "seeds"))
    return _closest_many(points, seeds, links, _branch_ids(branch))


def min_norm_batch(targets, links: LinkLengths) -> FamilyBatch:
    """Vectorised :func:`min_norm`: targets (N, 3) [m]."""
    points = _targets(targets)
    return _closest_many(points, np.zeros((len(points), 4)), links, tuple(range(4)))


