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

import math
from dataclasses import dataclass

import numpy as np

from .dh import LinkLengths, as_vector
from .errors import InvalidInput
from .family import (
    _SHOULDER_SIGN,
    _SIGNS,
    BRANCHES,
    Branch,
    _constants,
    _fix,
    _per_target,
    _reach_ok,
    _targets,
    _window_params,
    _wrap_array,
    wrap,
)
from .workspace import reachable_xyz

__all__ = ["FamilySolution", "FamilyBatch", "closest", "min_norm", "closest_batch", "min_norm_batch"]

_GRID = 96
_PHI_TOL = 1e-13
_SIGN_OF = tuple(b.sign for b in BRANCHES)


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


def closest(target, seed, links: LinkLengths, *, branch: Branch | None = None) -> FamilySolution:
    """The family member nearest ``seed`` (4,) [rad] in ||wrap(q - seed)||, for ``target`` [m].

    Searches every branch (or only ``branch``) over its whole pitch window,
    window ends included. Raises :class:`Unreachable` outside the workspace.
    """
    point = reachable_xyz(target, links)
    seed = _seed(seed)
    q, b, pitch, distance = _closest_scalar(point, seed, links, _branch_ids(branch))
    return FamilySolution(np.array(q), BRANCHES[b], pitch, distance)


def min_norm(target, links: LinkLengths) -> FamilySolution:
    """The family member of least ||q|| [rad] (angles wrapped to (-pi, pi]) for ``target`` [m]."""
    q, b, pitch, distance = _closest_scalar(reachable_xyz(target, links), [0.0] * 4, links, (0, 1, 2, 3))
    return FamilySolution(np.array(q), BRANCHES[b], pitch, distance)


def closest_batch(targets, seeds, links: LinkLengths, *, branch: Branch | None = None) -> FamilyBatch:
    """Vectorised :func:`closest`: targets (N, 3) [m], seeds (4,) or (N, 4) [rad]."""
    points = _targets(targets)
    seeds = np.ascontiguousarray(_per_target(seeds, len(points), 4, "seeds"))
    return _closest_many(points, seeds, links, _branch_ids(branch))


def min_norm_batch(targets, links: LinkLengths) -> FamilyBatch:
    """Vectorised :func:`min_norm`: targets (N, 3) [m]."""
    points = _targets(targets)
    return _closest_many(points, np.zeros((len(points), 4)), links, tuple(range(4)))


# ----------------------------------------------------------------------------- scalar path
# One target in plain ``math`` (numpy's per-call overhead dominates for one target). A window
# interval [c - h, c + h] whose ends are window ends (q ~ sqrt of the distance to an end) is
# parametrised as phi = c + h sin(theta), theta in [-pi/2, pi/2], which makes q(theta) smooth
# up to the ends (their slope is the analytic limit); the full circle is phi = c + theta.
# A coarse theta grid is subdivided until no joint moves more than _CHORD between
# neighbours; every sign change (- to +) of df/dtheta whose Lipschitz lower bound (the
# distance is 1-Lipschitz in q) could beat the best sample is refined to its root.

_COARSE = 9
"""Grid samples per window interval before subdivision."""
_CHORD = 0.6
"""Largest change [rad] of any joint between neighbouring samples after subdivision."""
_MIN_STEP = 1e-15
"""Smallest theta step [rad] of the subdivision (q2 turns fast where the wrist nears the shoulder)."""
_MAX_SAMPLES = 600
"""Cap on the samples of one interval (only reached next to a wrist exactly on the shoulder)."""
_ARC = 1.25
"""Assumed bound on (arc length of q) / (chord of q) between neighbouring samples."""
_PI, _TAU = math.pi, 2.0 * math.pi


def _wrapped(d: float) -> float:
    """Wrap d [rad] to (-pi, pi] by adding multiples of 2 pi (|d| up to a few turns)."""
    while d > _PI:
        d -= _TAU
    while d <= -_PI:
        d += _TAU
    return d


def _link_constants(links):
    a2, a3 = links.a2, links.a3
    hi2, lo2, _, _ = _constants(links)
    return a2, a3, links.a4, hi2, lo2, 1.0 / (4.0 * a2 * a3), 1.0 / (2.0 * a2 * a3)


def _pair(r, zz, th, phi, dphi, end, seed, k):
    """Both elbows at theta [rad]: phi(theta) = phi [rad], dphi/dtheta = dphi.

    ``end`` is 0 inside, else (kind, side, h): kind +1 outer / -1 inner window end, side -1
    left / +1 right, h the interval's half width [rad]. Returns the list
    [theta, phi, q2, f, df/dtheta (sign -1), q2, f, df/dtheta (sign +1), |q3|].
    """
    a2, a3, a4, hi2, lo2, i4, i2 = k
    c, s = math.cos(phi), math.sin(phi)
    wx, wz = r - a4 * c, zz - a4 * s
    w2 = wx * wx + wz * wz
    u, v = hi2 - w2, w2 - lo2
    u, v = (u if u > 0.0 else 0.0), (v if v > 0.0 else 0.0)
    if end:  # exactly straight (outer) or folded (inner) elbow
        u, v = (0.0, v) if end[0] > 0 else (u, 0.0)
    c3, m3 = (v - u) * i4, math.sqrt(u * v) * i2
    t3 = math.atan2(m3, c3)
    k1, k2 = a2 + a3 * c3, a3 * m3
    ea, eb, ec, ed = wz * k1, wx * k2, wx * k1, wz * k2
    p, l1 = s * wx - c * wz, a3 + a2 * c3
    reg2 = 0.0
    if end:  # limits at a window end: |dt3/dtheta| = 2 sqrt(a4 |p| h / v) (outer; u inner)
        kind, side, h = end
        rest = v if kind > 0 else u
        dt3 = 2.0 * math.sqrt(a4 * abs(p) * h / rest) if rest > 0.0 else math.nan
        dq3u = -kind * side * dt3
        dq2u = -a3 * l1 / w2 * dq3u if w2 > 0.0 else math.nan
    elif m3 > 0.0 and w2 > 0.0:
        dq3u = -a4 * p / (a2 * a3 * m3) * dphi
        dq2u = a4 * l1 * p / (a2 * m3 * w2) * dphi
        reg2 = -a4 * (s * wz + c * wx) / w2 * dphi
    else:
        dq3u = dq2u = math.nan
    d4 = _wrapped(phi - seed[3])
    out = [th, phi]
    for sg in (-1.0, 1.0):
        q2 = math.atan2(ea - sg * eb, ec + sg * ed)
        q3 = sg * t3
        e2, e3, e4 = q2 - seed[1], q3 - seed[2], d4 - q2 - q3
        e2 = e2 - _TAU if e2 > _PI else (e2 + _TAU if e2 <= -_PI else e2)
        e3 = e3 - _TAU if e3 > _PI else (e3 + _TAU if e3 <= -_PI else e3)
        e4 = e4 - _TAU if e4 > _PI else (e4 + _TAU if e4 <= -_PI else e4)
        dq2, dq3 = sg * dq2u + reg2, sg * dq3u
        out += (q2, e2 * e2 + e3 * e3 + e4 * e4, 2.0 * (e2 * dq2 + e3 * dq3 + e4 * (dphi - dq2 - dq3)))
    out.append(t3)
    return out


def _intervals(r, zz, links):
    """[(c, h, periodic, left kind, right kind)]: the window as phi = c + h sin(theta) or c + theta."""
    psi, big, small = _window_params(r, zz, links)
    if small == 0.0 and big == _PI:
        return [(psi, 1.0, True, 0, 0, 0.0, 0.0)]
    if small == 0.0:
        return [(psi, big, False, 1, 1, psi - big, psi + big)]
    if big == _PI:
        return [(psi + _PI, _PI - small, False, -1, -1, psi + small, psi + _TAU - small)]
    mid, half = 0.5 * (big + small), 0.5 * (big - small)
    return [(psi + mid, half, False, -1, 1, psi + small, psi + big),
            (psi - mid, half, False, 1, -1, psi - big, psi - small)]


def _moves(a, b):
    """Largest joint change [rad] between two samples, over both elbows."""
    dt3, dphi = b[8] - a[8], b[1] - a[1]
    m = abs(dt3)
    for i, sg in ((2, -1.0), (5, 1.0)):
        d2 = b[i] - a[i]
        d2 = d2 - _TAU if d2 > _PI else (d2 + _TAU if d2 <= -_PI else d2)
        m = max(m, abs(d2), abs(dphi - d2 - sg * dt3))
    return m


def _hidden(a, b):
    """Whether an extremum pair hides between two samples (e.g. next to a near-kink of q3).

    True when, on either elbow, f rises although both slopes are negative (or falls
    although both are positive).
    """
    for fi in (3, 6):
        if (a[fi + 1] < 0.0 and b[fi + 1] < 0.0 and b[fi] > a[fi]) or (
                a[fi + 1] > 0.0 and b[fi + 1] > 0.0 and b[fi] < a[fi]):
            return True
    return False


def _chord(a, b, j):
    """||q(b) - q(a)|| [rad] on elbow j (0: sign -1, 1: sign +1)."""
    i, sg = 2 + 3 * j, 2.0 * j - 1.0
    dt3, d2 = sg * (b[8] - a[8]), b[i] - a[i]
    d2 = d2 - _TAU if d2 > _PI else (d2 + _TAU if d2 <= -_PI else d2)
    return math.sqrt(d2 * d2 + dt3 * dt3 + (b[1] - a[1] - d2 - dt3) ** 2)


def _samples(r, zz, interval, seed, k, links):
    """Subdivided grid of :func:`_pair` samples over one interval, both ends included.

    q3 is extremal where w2 is (phi = psi: theta = 0 when c = psi; phi = psi + pi); when
    that extremum nearly touches a window bound, q3 has a near-kink of width ``width``.
    """
    c, h, periodic, left, right, phi_left, phi_right = interval
    a4, (_, _, _, hi2, lo2, _, _) = links.a4, k
    d = math.hypot(r, zz)
    near, far = _kink_width(d, a4, (d - a4) ** 2 - lo2), _kink_width(d, a4, hi2 - (d + a4) ** 2)
    if periodic:
        kinks = [(0.0, near), (-_PI, far), (_PI, far)]
    elif abs(wrap(c - math.atan2(zz, r))) < 1.0:
        kinks = [(0.0, near / h)] if h > 0.0 else []
    else:
        kinks = [(0.0, far / h)] if h > 0.0 else []
    lo_end = _PI if periodic else 0.5 * _PI
    if periodic:
        step = _TAU / (_COARSE - 1)
        grid = [_pair(r, zz, th, c + th, 1.0, 0, seed, k) for th in
                [-_PI + i * step for i in range(_COARSE - 1)] + [_PI]]
    elif h == 0.0:
        return [_pair(r, zz, 0.0, c, 0.0, 0, seed, k)]
    else:
        step = _PI / (_COARSE - 1)
        grid = [_pair(r, zz, -0.5 * _PI, phi_left, 0.0, (left, -1, h), seed, k)]
        for i in range(1, _COARSE - 1):
            th = -0.5 * _PI + i * step
            grid.append(_pair(r, zz, th, c + h * math.sin(th), h * math.cos(th), 0, seed, k))
        grid.append(_pair(r, zz, 0.5 * _PI, phi_right, 0.0, (right, 1, h), seed, k))
    for th0, width in kinks:  # a geometric ladder of samples resolves a near-kink of q3
        offset, extra = width, []
        while offset < 0.5 * step and len(extra) < 60:
            extra += [th0 - offset, th0 + offset]
            offset *= 4.0
        for th in extra:
            if -lo_end <= th <= lo_end:
                phi, dphi = (c + th, 1.0) if periodic else (c + h * math.sin(th), h * math.cos(th))
                grid.append(_pair(r, zz, th, phi, dphi, 0, seed, k))
        grid.sort(key=lambda sample: sample[0])
    i = 0
    while i < len(grid) - 1 and len(grid) < _MAX_SAMPLES:
        a, b = grid[i], grid[i + 1]
        if b[0] - a[0] > _MIN_STEP and (_moves(a, b) > _CHORD or _hidden(a, b)):
            th = 0.5 * (a[0] + b[0])
            phi, dphi = (c + th, 1.0) if periodic else (c + h * math.sin(th), h * math.cos(th))
            grid.insert(i + 1, _pair(r, zz, th, phi, dphi, 0, seed, k))
        else:
            i += 1
    return grid


def _kink_width(d, a4, gap):
    """Pitch width [rad] of a near-kink of q3 whose bound is missed by ``gap`` [m^2] in w2."""
    return math.sqrt(max(gap, 0.0) / (a4 * d)) if d > 0.0 else math.inf


def _single(r, zz, phi, sg, seed, k, end=0):
    """(f, df/dphi, q2, q3, q4) of the elbow of sign ``sg`` at pitch phi [rad]; q as :func:`_evaluate`.

    ``end`` +1 / -1: phi is an outer / inner window end (the elbow exactly straight / folded).
    """
    a2, a3, a4, hi2, lo2, i4, i2 = k
    c, s = math.cos(phi), math.sin(phi)
    wx, wz = r - a4 * c, zz - a4 * s
    w2 = wx * wx + wz * wz
    u, v = hi2 - w2, w2 - lo2
    u, v = (u if u > 0.0 else 0.0), (v if v > 0.0 else 0.0)
    if end:
        u, v = (0.0, v) if end > 0 else (u, 0.0)
    c3, s3 = (v - u) * i4, sg * math.sqrt(u * v) * i2
    q3 = math.atan2(s3, c3)
    k1, k2 = a2 + a3 * c3, a3 * s3
    q2 = math.atan2(wz * k1 - wx * k2, wx * k1 + wz * k2)
    l1, l2 = a3 + a2 * c3, -a2 * s3
    pr, pim = wx * l1 + wz * l2, wx * l2 - wz * l1
    q4 = math.atan2(s * pr + c * pim, c * pr - s * pim) if w2 != 0.0 else _wrapped(phi - q2 - q3)
    e2, e3, e4 = _wrapped(q2 - seed[1]), _wrapped(q3 - seed[2]), _wrapped(q4 - seed[3])
    det = a2 * s3
    if det != 0.0 and w2 > 0.0:
        p = s * wx - c * wz
        dq3 = -a4 * p / (a3 * det)
        dq2 = a4 * (l1 * p / det - (s * wz + c * wx)) / w2
        g = 2.0 * (e2 * dq2 + e3 * dq3 + e4 * (1.0 - dq2 - dq3))
    else:
        g = math.nan
    return e2 * e2 + e3 * e3 + e4 * e4, g, q2, q3, q4


def _root(lo, hi, glo, ghi, slope_of, h):
    """Bracketed root in theta of slope_of (Illinois regula falsi, bisection when it stalls).

    Stops when the bracket or the last step is below _PHI_TOL in phi (h bounds dphi/dtheta).
    """
    side, last = 0, math.inf
    for it in range(120):
        if (hi - lo) * h <= _PHI_TOL:
            break
        x = (lo * ghi - hi * glo) / (ghi - glo)
        if it >= 60 or not lo < x < hi:
            x = 0.5 * (lo + hi)
        gx = slope_of(x)
        if gx < 0.0:
            if side < 0:
                ghi *= 0.5
            lo, glo, side = x, gx, -1
        elif gx > 0.0:
            if side > 0:
                glo *= 0.5
            hi, ghi, side = x, gx, 1
        else:
            return x
        if abs(x - last) * h <= _PHI_TOL:
            return x
        last = x
    return 0.5 * (lo + hi)


def _closest_scalar(point, seed, links, branch_ids):
    """(q (4 floats), branch index, pitch, distance) [rad] for one reachable target; seed wrapped."""
    k = _link_constants(links)
    x, y, z = point
    zz = z - links.a1
    rho = math.sqrt(x * x + y * y)
    best_d, best = math.inf, None
    pending = []
    for shoulder in (0, 1):
        ids = [b for b in branch_ids if b // 2 == shoulder]
        if not ids:
            continue
        if rho == 0.0:
            q1, r = seed[0], (0.0 if shoulder == 0 else -0.0)
        else:
            q1 = _fix(math.atan2(y, x) if shoulder == 0 else math.atan2(-y, -x))
            r = rho if shoulder == 0 else -rho
        f1 = _wrapped(q1 - seed[0]) ** 2
        for interval in _intervals(r, zz, links):
            grid = _samples(r, zz, interval, seed, k, links)
            for b in ids:
                j = 1 if _SIGN_OF[b] > 0.0 else 0
                fi, gi = 3 + 3 * j, 4 + 3 * j
                low = min(range(len(grid)), key=lambda i: grid[i][fi])
                d = math.sqrt(grid[low][fi] + f1)
                if d < best_d:
                    end = 0 if interval[2] else (interval[3] if low == 0 else (
                        interval[4] if low == len(grid) - 1 else 0))
                    best_d, best = d, (b, grid[low][1], r, q1, end)
                for a, e in zip(grid, grid[1:], strict=False):
                    if a[gi] < 0.0 < e[gi]:
                        bound = 0.5 * (math.sqrt(a[fi] + f1) + math.sqrt(e[fi] + f1) - _ARC * _chord(a, e, j))
                        pending.append((min(a[fi], e[fi]), bound, b, r, q1, f1, interval, a, e, gi))
    pending.sort(key=lambda item: item[0])
    for _, bound, b, r, q1, f1, (c, h, periodic, *_), a, e, gi in pending:
        if bound >= best_d:
            continue
        sg = _SIGN_OF[b]

        def slope_of(th, r=r, sg=sg, c=c, h=h, periodic=periodic):
            if periodic:
                return _single(r, zz, c + th, sg, seed, k)[1]
            return _single(r, zz, c + h * math.sin(th), sg, seed, k)[1] * h * math.cos(th)

        th = _root(a[0], e[0], a[gi], e[gi], slope_of, 1.0 if periodic else h)
        phi = c + th if periodic else c + h * math.sin(th)
        dist = math.sqrt(_single(r, zz, phi, sg, seed, k)[0] + f1)
        if dist < best_d:
            best_d, best = dist, (b, phi, r, q1, 0)
    b, phi, r, q1, end = best
    q = [q1, *(_fix(angle) for angle in _single(r, zz, phi, _SIGN_OF[b], seed, k, end)[2:])]
    distance = math.sqrt(sum(_wrapped(angle - s) ** 2 for angle, s in zip(q, seed, strict=True)))
    return q, b, wrap(phi), distance
