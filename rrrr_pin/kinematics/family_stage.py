"""The closed form's vectorised stage: many targets at once in numpy, the twin of :mod:`.family_kernel`.

:func:`stage` cuts and samples the circle of pitches of both shoulders of every target and
classifies the pieces; :func:`refine_many` refines a chosen sample of each target (Illinois
regula falsi on the objective's pitch derivative), step for step as
:func:`~rrrr_pin.kinematics.family_kernel.refine_member` does for one. Radians and metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..angles import TAU
from .family_kernel import EDGE, GRID, NUDGES, PER_PIECE, PITCH_TOL, PROBES, SLOTS, TRIES
from .planar import base_solve_array, solve_both_array, windows_array

__all__ = ["Stage", "stage", "pieces_of", "bracket", "refine_many", "minima_only", "local_minima"]


def _circle_hits(cx, cz, r1, px, pz, r2):
    """The two intersections of circle (c, r1) with circle (p, r2) (arrays): (x1, z1, x2, z2, ok)."""
    dx, dz = px - cx, pz - cz
    d2 = dx * dx + dz * dz
    with np.errstate(divide="ignore", invalid="ignore"):
        a = (r1 * r1 - r2 * r2 + d2) / (2.0 * d2)
        h2 = r1 * r1 / d2 - a * a
        ok = (d2 > 0.0) & (h2 >= -1e-15)
        h = np.sqrt(np.maximum(h2, 0.0))
        mx, mz = cx + a * dx, cz + a * dz
        return mx - h * dz, mz + h * dx, mx + h * dz, mz - h * dx, ok


def minima_only(f: np.ndarray) -> np.ndarray:
    """The sampled objective (..., S) with every sample that is not a local minimum set to inf.

    A minimum is below its left neighbour and not above its right one: of a run of equal
    samples (cuts that coincide) only the first counts.
    """
    left = np.concatenate([np.full(f.shape[:-1] + (1,), np.inf), f[..., :-1]], axis=-1)
    right = np.concatenate([f[..., 1:], np.full(f.shape[:-1] + (1,), np.inf)], axis=-1)
    return np.where((f < left) & (f <= right), f, np.inf)


def local_minima(f: np.ndarray) -> list[tuple[int, int, int]]:
    """(elbow, shoulder, sample) of the finite local minima of one target's sampled objective (2, 2, S), best first.

    The order is :func:`_minima_only`'s flattened stable sort, as :meth:`ArmFamily.best_many` ranks them.
    """
    flat = minima_only(f).ravel()
    idx = np.argsort(flat, kind="stable")[:TRIES]
    idx = idx[np.isfinite(flat[idx])]
    return [tuple(int(v) for v in np.unravel_index(i, f.shape)) for i in idx]


# ----------------------------------------------------------------------------- the vectorised stage


@dataclass(frozen=True)
class Stage:
    """One target set's cut circle: per shoulder (2, N) and per elbow, shoulder, target, sample (2, 2, N, S)."""

    t1: np.ndarray
    X: np.ndarray
    Z: np.ndarray
    r1: np.ndarray
    psi: np.ndarray
    cuts: np.ndarray  # (2, N, M) u of the cuts, sorted
    u: np.ndarray  # (2, N, S) the samples' u = phi - psi
    piece_in: np.ndarray  # (2, 2, N, M - 1): pieces of positive length inside the limits
    run_in: np.ndarray  # (2, 2, N, M - 1): the same, zero-length pieces counted in (a run goes on through them)
    f: np.ndarray  # (2, 2, N, S) the objective at the samples (inf outside)
    df: np.ndarray  # (2, 2, N, S) its pitch derivative (NaN at the windows' ends)
    wraps: np.ndarray  # (2, N): the window covers u = +-pi (the circle closes there)


def _joint_cuts(fam, j: int, seeds, shape):
    """Joint j's planar cut angles (K, 2, N) [rad]: its limits, or for a joint of a turn or more seed + pi."""
    g = fam.geometry
    if fam._limits[j][0]:
        return np.broadcast_to(np.array(fam._cuts[j]).reshape(-1, 1, 1), (len(fam._cuts[j]),) + shape)
    return np.broadcast_to((g.signs[j] * (seeds[:, j] + math.pi) + g.offsets[j]).reshape(1, 1, -1), (1,) + shape)


def _cut_points(fam, X, Z, psi, A, B, seed_phi, seeds):
    """(..., M) the pitch cuts about psi, u = phi - psi in [-pi, pi], sorted (see the module docstring)."""
    g = fam.geometry
    a2, a3, a4 = g.a2, g.a3, g.a4
    shape = X.shape
    fixed = np.broadcast_to(np.linspace(-math.pi, math.pi, GRID + 1)[:, None, None], (GRID + 1,) + shape)
    d2 = X * X + Z * Z
    t2, t3, t4 = (_joint_cuts(fam, j, seeds, shape) for j in (1, 2, 3))
    w2 = a2 * a2 + a3 * a3 + 2.0 * a2 * a3 * np.cos(t3)  # joint 3: the wrist distance
    with np.errstate(divide="ignore", invalid="ignore"):
        c = (d2 + a4 * a4 - w2) / (2.0 * a4 * np.sqrt(d2))
    u3 = np.where(np.abs(c) <= 1.0, np.arccos(np.clip(c, -1.0, 1.0)), np.nan)
    # joint 2: the elbow fixed, the wrist on two circles; joint 4: links 3 and 4 one rigid link, the elbow on two
    vx, vz = a3 + a4 * np.cos(t4), a4 * np.sin(t4)
    k2, k4 = len(t2), len(t4)
    zeros, ones = np.zeros((k4,) + shape), np.ones((k2,) + shape)
    cx = np.concatenate([a2 * np.cos(t2), zeros])
    cz = np.concatenate([a2 * np.sin(t2), zeros])
    r1 = np.concatenate([a3 * ones, a2 + zeros])
    r2 = np.concatenate([a4 * ones, np.hypot(vx, vz)])
    x1, z1, x2, z2, ok = _circle_hits(cx, cz, r1, X, Z, r2)
    shift = np.concatenate([0.0 * ones, t4 - np.arctan2(vz, vx)])  # joint 4: phi = angle(P - E) - delta + T
    hits = np.concatenate([np.arctan2(Z - z1, X - x1), np.arctan2(Z - z2, X - x2)]) + np.concatenate([shift, shift])
    hits = np.where(np.concatenate([ok, ok]), np.mod(hits - psi + math.pi, TAU) - math.pi, np.nan)
    seed_u = np.mod(seed_phi - psi + math.pi, TAU) - math.pi
    cuts = np.concatenate([fixed, np.stack([-A, -B, B, A, seed_u + 0.0 * A]), u3, -u3, hits])
    cuts.sort(axis=0)  # NaN (no such cut) last
    return np.moveaxis(np.where(np.isnan(cuts), math.pi, cuts), 0, -1)


def stage(fam, points: np.ndarray, seeds: np.ndarray) -> Stage:
    """Cut, sample and classify the circle of pitches of both shoulders for ``points`` (N, 3) [m]."""
    g = fam.geometry
    x, y, z = points[:, 0], points[:, 1], points[:, 2]
    t1_axis = np.arctan2(np.sin(g.signs[0] * seeds[:, 0] + g.offsets[0]), np.cos(g.signs[0] * seeds[:, 0]
                                                                               + g.offsets[0]))
    front = base_solve_array(g, x, y, z, False, t1_axis)
    back = base_solve_array(g, x, y, z, True, t1_axis)
    t1 = np.stack([front[0], back[0]])
    X = np.stack([front[1], back[1]])
    Z = np.stack([front[2], back[2]])
    ok = np.stack([front[3], back[3]])
    r1, in1 = fam._rep_array(0, g.signs[0] * (t1 - g.offsets[0]))
    psi, A, B = windows_array(g, X, Z)
    seed_phi = sum(g.signs[j] * seeds[:, j] + g.offsets[j] for j in (1, 2, 3))
    cuts = _cut_points(fam, X, Z, psi, A, B, seed_phi, seeds)
    a, b = cuts[..., :-1], cuts[..., 1:]
    frac = np.arange(PER_PIECE) / PER_PIECE
    u = (a[..., None] + (b - a)[..., None] * frac).reshape(a.shape[:-1] + (-1,))
    u = np.concatenate([u, cuts[..., -1:]], axis=-1)
    phi = psi[..., None] + u
    t2, t3, t4, dt2, dt3 = solve_both_array(g, X[..., None], Z[..., None], phi)
    wx, wz = X[..., None] - g.a4 * np.cos(phi), Z[..., None] - g.a4 * np.sin(phi)
    w2 = wx * wx + wz * wz
    w2_max, w2_min = g.constants[7], g.constants[8]
    inside = (w2 <= w2_max) & (w2 >= w2_min) & (ok & in1)[..., None]
    s2, s3, s4 = g.signs[1:]
    o2, o3, o4 = g.offsets[1:]
    r2, i2 = fam._rep_array(1, s2 * (t2 - o2))
    r3, i3 = fam._rep_array(2, s3 * (t3 - o3))
    r4, i4 = fam._rep_array(3, s4 * (t4 - o4))
    member = inside & i2 & i3 & i4
    sd = seeds.T[:, None, :, None]  # (4, 1, N, 1)
    d1, d2, d3, d4 = (fam.gap_array(j, r, sd[j]) for j, r in enumerate((r1[..., None], r2, r3, r4)))
    f = d1 ** 2 + d2 ** 2 + d3 ** 2 + d4 ** 2
    f = np.where(member, f, np.inf)
    with np.errstate(invalid="ignore"):
        df = 2.0 * (d2 * s2 * dt2 + d3 * s3 * dt3 + d4 * s4 * (1.0 - dt2 - dt3))
    classified = member[..., 1:-1:PER_PIECE]
    wraps = A >= math.pi - EDGE
    return Stage(t1, X, Z, r1, psi, cuts, u, classified & (b > a), classified | (b <= a), f, df, wraps)


# ----------------------------------------------------------------------------- refinement (scalar and array twins)


def pieces_of(st: Stage) -> list[list[tuple[float, float]]]:
    """Per branch index, the in-limit pitch intervals [(start, end), ...] [rad] of the stage's one target.

    Adjacent in-limit pieces merge; where the window covers the whole circle an interval may
    run through u = +-pi (its end then past pi).
    """
    out: list[list[tuple[float, float]]] = [[], [], [], []]
    for s in (0, 1):
        cuts, psi = st.cuts[s, 0], float(st.psi[s, 0])
        for e in (0, 1):
            spans: list[tuple[float, float]] = []
            for i in np.flatnonzero(st.piece_in[e, s, 0]):
                a, b = float(cuts[i]), float(cuts[i + 1])
                if spans and spans[-1][1] == a:
                    spans[-1] = (spans[-1][0], b)
                else:
                    spans.append((a, b))
            if len(spans) > 1 and spans[0][0] == -math.pi and spans[-1][1] == math.pi:
                spans[0] = (spans[-1][0], spans[0][1] + TAU)  # one interval through u = +-pi
                spans.pop()
            out[SLOTS[s][e]] = [(a + psi, b + psi) for a, b in spans]
    return out


def bracket(st: Stage, e, s, n, k):
    """The u [rad] of the nearest distinct samples on each side of sample k that the in-limit set reaches: (lo, hi).

    Arrays (one entry per target ``n``). A side that leaves the set stays at sample k; where the
    window covers the whole circle the samples run on through u = +-pi.
    """
    u = st.u[s, n]
    last = u.shape[-1] - 1
    run = st.run_in[e, s, n]
    rows = np.arange(len(n))
    uk = u[rows, k]
    closes = st.wraps[s, n]
    nxt = np.sum(u <= uk[:, None] + EDGE, axis=1)  # the first sample beyond u_k (by more than EDGE)
    prv = np.sum(u < uk[:, None] - EDGE, axis=1) - 1  # the last sample before it
    wrap_r = (nxt > last) & closes
    nxt_w = np.where(wrap_r, np.sum(u <= u[:, :1], axis=1), nxt)
    hi_ok = (nxt <= last) | wrap_r
    seg_r = np.where(wrap_r, nxt_w - 1, np.minimum(nxt, last) - 1)
    hi_ok &= run[rows, np.clip(seg_r, 0, last - 1) // PER_PIECE]
    hi = np.where(hi_ok, u[rows, np.clip(nxt_w, 0, last)] + np.where(wrap_r, TAU, 0.0), uk)
    wrap_l = (prv < 0) & closes
    prv_w = np.where(wrap_l, np.sum(u < u[:, -1:], axis=1) - 1, prv)
    lo_ok = (prv >= 0) | wrap_l
    lo_ok &= run[rows, np.clip(prv_w, 0, last - 1) // PER_PIECE]
    lo = np.where(lo_ok, u[rows, np.clip(prv_w, 0, last)] - np.where(wrap_l, TAU, 0.0), uk)
    return lo, hi


def _array_eval(fam, X, Z, phi, sign, r1, seeds):
    """(objective, derivative, q (N, 4), inside) of the elbows of ``sign`` at pitches ``phi`` (N,) [rad]."""
    g = fam.geometry
    t2, t3, t4, dt2, dt3 = solve_both_array(g, X, Z, phi, sign)
    wx, wz = X - g.a4 * np.cos(phi), Z - g.a4 * np.sin(phi)
    w2 = wx * wx + wz * wz
    ok = (w2 <= g.constants[7]) & (w2 >= g.constants[8])
    q, f, df = [r1], fam.gap_array(0, r1, seeds[:, 0]) ** 2, 0.0
    with np.errstate(invalid="ignore"):
        dt4 = 1.0 - dt2 - dt3
    for j, t, dt in ((1, t2, dt2), (2, t3, dt3), (3, t4, dt4)):
        r, inj = fam._rep_array(j, g.signs[j] * (t - g.offsets[j]))
        ok &= inj
        q.append(r)
        d = fam.gap_array(j, r, seeds[:, j])
        f = f + d ** 2
        with np.errstate(invalid="ignore"):
            df = df + 2.0 * d * g.signs[j] * dt
    return f, np.where(ok, df, np.nan), np.stack(q, axis=-1), ok


def _turn_between(slope, a, ga, b, gb, side_of: int, rows):
    """turn_between (the kernel) for the ``rows`` of arrays: the same probes, the same sub-brackets."""
    a, ga, b, gb = a.copy(), ga.copy(), b.copy(), gb.copy()
    open_ = rows & ((ga < 0.0) if side_of == 1 else (gb > 0.0))
    px, pg = (a.copy(), ga.copy()) if side_of == 1 else (b.copy(), gb.copy())
    a0, b0 = a.copy(), b.copy()
    for i in range(1, PROBES + 1):
        if not open_.any():
            break
        x = a0 + (b0 - a0) * (i / (PROBES + 1)) if side_of == 1 else b0 - (b0 - a0) * (i / (PROBES + 1))
        x, gx = slope(x, px)
        if side_of == 1:
            hit = open_ & (gx > 0.0)
            a, ga = np.where(hit, px, a), np.where(hit, pg, ga)
            b, gb = np.where(hit, x, b), np.where(hit, gx, gb)
            step = open_ & ~hit & (gx < 0.0)
        else:
            hit = open_ & (gx < 0.0)
            a, ga = np.where(hit, x, a), np.where(hit, gx, ga)
            b, gb = np.where(hit, px, b), np.where(hit, pg, gb)
            step = open_ & ~hit & (gx > 0.0)
        px, pg = np.where(step, x, px), np.where(step, gx, pg)
        open_ &= ~hit
    return a, ga, b, gb


def refine_many(fam, st: Stage, e, s, n, k, seeds):
    """refine_member for many targets ``n`` at once: (objective, q4 (len, 4), phi [rad]), the same steps."""
    X, Z, r1, psi = st.X[s, n], st.Z[s, n], st.r1[s, n], st.psi[s, n]
    sign = np.where(e == 0, -1.0, 1.0)
    uk, fk, gk = st.u[s, n, k], st.f[e, s, n, k], st.df[e, s, n, k]
    lo, hi = bracket(st, e, s, n, k)

    def at(u):
        return _array_eval(fam, X, Z, psi + u, sign, r1, seeds)

    def slope(u, towards):  # slope_at's nudges off a window end, row by row
        _, g, _, _ = at(u)
        start, span = u, towards - u
        for hair in NUDGES:
            bad = ~np.isfinite(g)
            if not bad.any():
                break
            u2 = start + np.copysign(np.minimum(0.5 * np.abs(span), np.maximum(hair * np.abs(span), 1e-10)), span)
            _, g2, _, _ = at(u2)
            u, g = np.where(bad, u2, u), np.where(bad, g2, g)
        return u, g

    best_f, best_u = fk.copy(), uk.copy()
    finite = np.isfinite(gk)
    right = (gk < 0.0) | ~finite
    left = (gk > 0.0) | ~finite
    for a, b, use, side_of in ((lo, uk, left, -1), (uk, hi, right, 1)):
        use = use & (b > a)
        if not use.any():
            continue
        sa, ga = slope(a, b)
        sb, gb = slope(b, a)
        at_k_a, at_k_b = (a == uk) & finite, (b == uk) & finite
        a, ga = np.where(at_k_a, a, sa), np.where(at_k_a, gk, ga)
        b, gb = np.where(at_k_b, b, sb), np.where(at_k_b, gk, gb)
        for far in ((lo, a) if side_of == -1 else (hi, b)):  # the far end, and a hair inside where it rounds out
            f_far, _, _, ok_far = at(far)
            better = use & ok_far & (f_far < best_f)
            best_f, best_u = np.where(better, f_far, best_f), np.where(better, far, best_u)
        turn = use & ~((ga < 0.0) & (gb > 0.0))  # it falls from uk but turns before the far end: probe
        if turn.any():
            a, ga, b, gb = _turn_between(slope, a, ga, b, gb, side_of, turn)
        live = use & (ga < 0.0) & (gb > 0.0)
        run = live.copy()
        x = a.copy()
        side = np.zeros(len(n), dtype=int)
        for _ in range(80):
            if not live.any():
                break
            with np.errstate(divide="ignore", invalid="ignore"):
                cand = b - gb * (b - a) / (gb - ga)
            cand = np.where((cand > a) & (cand < b), cand, 0.5 * (a + b))
            _, gx, _, _ = at(cand)
            bad = ~np.isfinite(gx)
            if bad.any():
                mid = 0.5 * (a + b)
                _, gm, _, _ = at(mid)
                cand, gx = np.where(bad, mid, cand), np.where(bad, gm, gx)
            x = np.where(live, cand, x)
            live = live & np.isfinite(gx)
            neg, pos = live & (gx < 0.0), live & (gx > 0.0)
            gb = np.where(neg & (side == -1), 0.5 * gb, gb)
            ga = np.where(pos & (side == 1), 0.5 * ga, ga)
            a, ga = np.where(neg, cand, a), np.where(neg, gx, ga)
            b, gb = np.where(pos, cand, b), np.where(pos, gx, gb)
            side = np.where(neg, -1, np.where(pos, 1, side))
            live = live & (gx != 0.0) & (b - a > PITCH_TOL)
        f, _, _, ok = at(x)
        better = run & ok & (f < best_f)
        best_f, best_u = np.where(better, f, best_f), np.where(better, x, best_u)
    _, _, q, ok = at(best_u)
    if not ok.all():  # a boundary sample the kernel's twin rounds outside: the staged values (as the scalar twin)
        g = fam.geometry
        t2, t3, t4, _, _ = solve_both_array(g, X, Z, psi + best_u, sign)
        staged = np.stack([r1] + [fam._rep_array(j, g.signs[j] * (t - g.offsets[j]))[0]
                                  for j, t in ((1, t2), (2, t3), (3, t4))], axis=-1)
        q = np.where(ok[:, None], q, staged)
    return best_f, q, psi + best_u
