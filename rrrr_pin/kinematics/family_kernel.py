"""The closed form's scalar kernels: one target per call, compiled by numba (:mod:`rrrr_pin.jit`) or run as Python.

:func:`best_member` is the whole search for one target (the cut circle, the samples, the
local minima and their refinement), the twin of the numpy stage in
:mod:`rrrr_pin.kinematics.family_stage`; :func:`best_members` runs it row by row. The
constants that both twins share live here. Radians and metres; the arm as
:class:`~rrrr_pin.kinematics.closed_form.ArmFamily`'s constant arrays.
"""

from __future__ import annotations

import math

import numpy as np

from ..angles import TAU
from ..jit import kernel
from .plane import base_plane, elbow_at, elbow_of, window_of, wrist_at

__all__ = ["best_member", "best_members", "member_at", "refine_member", "rep_joint", "slope_at", "circle_hit",
           "cut_circle", "bracket_at", "LIMIT_SLACK", "GRID", "PER_PIECE", "EDGE", "SLOTS", "FIXED_PITCHES", "TRIES",
           "WORTH", "PITCH_TOL", "MAX_CUTS", "MAX_SAMPLES"]

LIMIT_SLACK = 1e-9
"""rad: a joint this far past its limit still counts as inside (a joint exactly on its limit is inside)."""
GRID = 12
"""Fixed cuts over the circle of pitches (besides the computed ones): the samples' spacing is at most 2 pi / 36."""
PER_PIECE = 2
"""Samples per piece between consecutive cuts (its start and two inner points)."""
EDGE = 1e-12
"""rad: slack on the pitch windows' ends when telling a sample inside a window."""
# (shoulder, elbow index) -> index in BRANCHES; elbow index 0 is the elbow of sin(t3) < 0.
SLOTS = ((0, 1), (3, 2))
_ELBOW_SHOULDER = ((0, 0), (1, 0), (1, 1), (0, 1))
"""Branch index -> (elbow index, shoulder index), the inverse of SLOTS."""
FIXED_PITCHES = np.linspace(-math.pi, math.pi, GRID + 1)
FIXED_PITCHES.flags.writeable = False
TRIES = 4
"""Local minima of the samples refined per target (the best first)."""
WORTH = 1.25
"""A further local minimum is refined when its sampled objective is within this factor of the best refined one."""


@kernel
def rep_joint(bounded: float, lo: float, hi: float, q: float):
    """A joint angle ``q`` [rad] moved by whole turns into [lo, hi]: (value, inside) (a kernel; ArmFamily._rep's)."""
    if bounded > 0.0:
        r = q - TAU * math.floor((q - lo + LIMIT_SLACK) / TAU)
        return r, r <= hi + LIMIT_SLACK
    r = q - TAU * math.floor((q + math.pi) / TAU)
    if r < lo - LIMIT_SLACK:
        r += TAU
    elif r > hi + LIMIT_SLACK:
        r -= TAU
    return r, lo - LIMIT_SLACK <= r <= hi + LIMIT_SLACK


@kernel
def member_of(c, lim, w2: float, t2: float, t3: float, t4: float, dt2: float, dt3: float, r1: float, s0: float,
              s1: float, s2: float, s3: float):
    """A member from its planar angles [rad]: (inside, objective, d objective / d phi, q2, q3, q4) (a kernel).

    ``c``, ``lim``: :class:`ArmFamily`'s constant arrays; ``w2`` the squared wrist distance [m^2];
    ``r1`` the base joint [rad]; the seed (s0..s3) [rad]. The joint values come even where the
    member is outside.
    """
    ok = c[15] <= w2 <= c[14]
    q2, ok2 = rep_joint(lim[1][0], lim[1][1], lim[1][2], c[7] * (t2 - c[11]))
    q3, ok3 = rep_joint(lim[2][0], lim[2][1], lim[2][2], c[8] * (t3 - c[12]))
    q4, ok4 = rep_joint(lim[3][0], lim[3][1], lim[3][2], c[9] * (t4 - c[13]))
    f = (r1 - s0) ** 2 + (q2 - s1) ** 2 + (q3 - s2) ** 2 + (q4 - s3) ** 2
    df = 2.0 * ((q2 - s1) * c[7] * dt2 + (q3 - s2) * c[8] * dt3 + (q4 - s3) * c[9] * (1.0 - dt2 - dt3))
    return ok and ok2 and ok3 and ok4, f, df, q2, q3, q4


@kernel
def member_at(c, lim, X: float, Z: float, phi: float, sg: float, r1: float, s0: float, s1: float, s2: float,
              s3: float):
    """The member of elbow ``sg`` at pitch ``phi`` [rad]: :func:`member_of`'s tuple (a kernel)."""
    w2, t2, t3, t4, dt2, dt3 = elbow_at(c[0], c[1], c[2], c[16], c[17], c[18], c[19], X, Z, phi, sg)
    return member_of(c, lim, w2, t2, t3, t4, dt2, dt3, r1, s0, s1, s2, s3)


PITCH_TOL = 1e-11
"""rad: the refinement stops when its bracket is this narrow (the objective is then exact to ~1e-22 rad^2)."""


@kernel
def slope_at(c, lim, X, Z, r1, psi, sg, u, towards, s0, s1, s2, s3):
    """(u, d objective / d phi) at ``u`` [rad], or a hair towards ``towards`` where it is not finite (a window end)."""
    ok, _, g, _, _, _ = member_at(c, lim, X, Z, psi + u, sg, r1, s0, s1, s2, s3)
    if not (ok and math.isfinite(g)):
        u = u + 1e-9 * (towards - u)
        ok, _, g, _, _, _ = member_at(c, lim, X, Z, psi + u, sg, r1, s0, s1, s2, s3)
        if not (ok and math.isfinite(g)):
            g = math.nan
    return u, g


@kernel
def refine_member(c, lim, X, Z, r1, psi, sg, uk, fk, gk, lo, hi, s0, s1, s2, s3):
    """(objective, u [rad]) of the best member between ``lo`` and ``hi`` about the sample ``uk`` (a kernel).

    From the sample's derivative ``gk``, the side where the objective falls; there, where the
    derivative changes sign, Illinois regula falsi on it to :data:`PITCH_TOL`. u = phi - psi.
    """
    best_f, best_u = fk, uk
    finite = math.isfinite(gk)
    for side_of in (-1, 1):
        if finite and (gk == 0.0 or (side_of == -1 and gk < 0.0) or (side_of == 1 and gk > 0.0)):
            continue
        a, b = (lo, uk) if side_of == -1 else (uk, hi)
        if not b > a:
            continue
        if a == uk and finite:
            ga = gk
        else:
            a, ga = slope_at(c, lim, X, Z, r1, psi, sg, a, b, s0, s1, s2, s3)
        if b == uk and finite:
            gb = gk
        else:
            b, gb = slope_at(c, lim, X, Z, r1, psi, sg, b, a, s0, s1, s2, s3)
        if not ga < 0.0 < gb:
            continue
        side = 0
        x = a
        for _ in range(80):
            x = b - gb * (b - a) / (gb - ga)
            if not a < x < b:
                x = 0.5 * (a + b)
            ok, _, gx, _, _, _ = member_at(c, lim, X, Z, psi + x, sg, r1, s0, s1, s2, s3)
            if not (ok and math.isfinite(gx)):
                x = 0.5 * (a + b)
                ok, _, gx, _, _, _ = member_at(c, lim, X, Z, psi + x, sg, r1, s0, s1, s2, s3)
                if not (ok and math.isfinite(gx)):
                    break
            if gx == 0.0:
                break
            if gx < 0.0:
                a, ga = x, gx
                if side == -1:
                    gb *= 0.5
                side = -1
            else:
                b, gb = x, gx
                if side == 1:
                    ga *= 0.5
                side = 1
            if b - a <= PITCH_TOL:
                break
        ok, f, _, _, _, _ = member_at(c, lim, X, Z, psi + x, sg, r1, s0, s1, s2, s3)
        if ok and f < best_f:
            best_f, best_u = f, x
    return best_f, best_u


MAX_CUTS = GRID + 1 + 5 + 2 * 3 + 4 * 3
MAX_SAMPLES = PER_PIECE * (MAX_CUTS - 1) + 1


@kernel
def circle_hit(cx: float, cz: float, r1: float, px: float, pz: float, r2: float):
    """The two intersections of circle (c, r1) with circle (p, r2): (x1, z1, x2, z2, ok) (a kernel; _circle_hits's)."""
    dx, dz = px - cx, pz - cz
    d2 = dx * dx + dz * dz
    if d2 == 0.0:
        return 0.0, 0.0, 0.0, 0.0, False
    a = (r1 * r1 - r2 * r2 + d2) / (2.0 * d2)
    h2 = r1 * r1 / d2 - a * a
    if not h2 >= -1e-15:
        return 0.0, 0.0, 0.0, 0.0, False
    h = math.sqrt(h2) if h2 > 0.0 else 0.0
    mx, mz = cx + a * dx, cz + a * dz
    return mx - h * dz, mz + h * dx, mx + h * dz, mz - h * dx, True


@kernel
def cut_circle(c, cutv, fixed, X: float, Z: float, psi: float, A: float, B: float, seed_phi: float, cuts):
    """Fill ``cuts`` with the sorted pitch cuts u = phi - psi [rad] of one shoulder; their count (a kernel).

    The same cuts as the numpy twin (_cut_points): the fixed grid, the windows' ends, the
    seed's pitch and every joint's limit crossings (NaN -> pi after sorting).
    """
    a2, a3, a4 = c[0], c[1], c[2]
    m = 0
    for k in range(fixed.shape[0]):
        cuts[m] = fixed[k]
        m += 1
    cuts[m] = -A
    cuts[m + 1] = -B
    cuts[m + 2] = B
    cuts[m + 3] = A
    cuts[m + 4] = (seed_phi - psi + math.pi) % TAU - math.pi
    m += 5
    d2 = X * X + Z * Z
    d = math.sqrt(d2)
    for i in range(3):  # joint 3: the wrist distance (both signs of u)
        t = cutv[1, i]
        if math.isnan(t):
            continue
        w2 = a2 * a2 + a3 * a3 + 2.0 * a2 * a3 * math.cos(t)
        v = math.nan
        if d > 0.0:
            cc = (d2 + a4 * a4 - w2) / (2.0 * a4 * d)
            if abs(cc) <= 1.0:
                v = math.acos(cc)
        cuts[m] = v
        cuts[m + 1] = -v
        m += 2
    for j in (0, 2):  # joint 2: the elbow fixed; joint 4: links 3 and 4 one rigid link
        for i in range(3):
            t = cutv[j, i]
            if math.isnan(t):
                continue
            if j == 0:
                cx, cz, r1, r2, shift = a2 * math.cos(t), a2 * math.sin(t), a3, a4, 0.0
            else:
                vx, vz = a3 + a4 * math.cos(t), a4 * math.sin(t)
                cx, cz, r1, r2, shift = 0.0, 0.0, a2, math.hypot(vx, vz), t - math.atan2(vz, vx)
            x1, z1, x2, z2, ok = circle_hit(cx, cz, r1, X, Z, r2)
            if ok:
                cuts[m] = (math.atan2(Z - z1, X - x1) + shift - psi + math.pi) % TAU - math.pi
                cuts[m + 1] = (math.atan2(Z - z2, X - x2) + shift - psi + math.pi) % TAU - math.pi
            else:
                cuts[m] = math.nan
                cuts[m + 1] = math.nan
            m += 2
    cuts[:m] = np.sort(cuts[:m])
    for i in range(m):
        if math.isnan(cuts[i]):
            cuts[i] = math.pi
    return m


@kernel
def bracket_at(u, run, last: int, k: int, closes: bool):
    """The u [rad] of the nearest distinct samples on each side of sample k inside the in-limit run (a kernel)."""
    uk = u[k]
    nxt = 0
    prv = -1
    first_after = 0
    last_before = -1
    for i in range(last + 1):
        if u[i] <= uk:
            nxt += 1
        if u[i] < uk:
            prv += 1
        if u[i] <= u[0]:
            first_after += 1
        if u[i] < u[last]:
            last_before += 1
    hi = uk
    if nxt <= last:
        if run[(nxt - 1) // PER_PIECE]:
            hi = u[nxt]
    elif closes:
        if run[max(first_after - 1, 0) // PER_PIECE]:
            hi = u[min(first_after, last)] + TAU
    lo = uk
    if prv >= 0:
        if run[min(max(prv, 0), last - 1) // PER_PIECE]:
            lo = u[prv]
    elif closes:
        if run[min(max(last_before, 0), last - 1) // PER_PIECE]:
            lo = u[max(last_before, 0)] - TAU
    return lo, hi


@kernel
def best_member(c, lim, cutv, fixed, x, y, z, s0, s1, s2, s3, only, out):
    """The in-limit member nearest the seed (s0..s3) [rad] for the base-frame point (x, y, z) [m] (a kernel).

    ``only``: a branch index, or -1 for all. Writes ``out`` (8,): q1..q4 [rad], the branch
    index, the pitch [rad] (not wrapped), the objective [rad^2] and 1.0 when found (0.0: none).
    The same stage, candidates and refinement as the numpy twin (:meth:`ArmFamily.best`).
    """
    cuts = np.empty((2, MAX_CUTS))
    u = np.empty((2, MAX_SAMPLES))
    f = np.full((2, 2, MAX_SAMPLES), np.inf)
    df = np.full((2, 2, MAX_SAMPLES), np.nan)
    run = np.zeros((2, 2, MAX_CUTS), dtype=np.bool_)
    meta = np.zeros((2, 5))  # X, Z, r1, psi, closes
    count = np.zeros(2, dtype=np.int64)
    a1 = c[6] * s0 + c[10]
    t1_axis = math.atan2(math.sin(a1), math.cos(a1))
    seed_phi = 0.0
    seed_phi = seed_phi + (c[7] * s1 + c[11])
    seed_phi = seed_phi + (c[8] * s2 + c[12])
    seed_phi = seed_phi + (c[9] * s3 + c[13])
    for sh in range(2):
        ok, t1, X, Z = base_plane(c[3], c[4], c[5], x, y, z, sh == 1, t1_axis)
        r1, in1 = rep_joint(lim[0][0], lim[0][1], lim[0][2], c[6] * (t1 - c[10]))
        psi, A, B = window_of(c[0], c[1], c[2], X, Z)
        m = cut_circle(c, cutv, fixed, X, Z, psi, A, B, seed_phi, cuts[sh])
        n = PER_PIECE * (m - 1) + 1
        count[sh] = n
        meta[sh, 0], meta[sh, 1], meta[sh, 2], meta[sh, 3] = X, Z, r1, psi
        meta[sh, 4] = 1.0 if A >= math.pi - EDGE else 0.0
        for i in range(m - 1):
            a, b = cuts[sh, i], cuts[sh, i + 1]
            for k in range(PER_PIECE):
                u[sh, PER_PIECE * i + k] = a + (b - a) * (k / PER_PIECE)
        u[sh, n - 1] = cuts[sh, m - 1]
        wanted = (only < 0 or only == (0 if sh == 0 else 3), only < 0 or only == (1 if sh == 0 else 2))
        if ok and in1 and (wanted[0] or wanted[1]):
            for k in range(n):
                phi = psi + u[sh, k]
                w2, base, off, t3m, kk, c3, rr = wrist_at(c[0], c[1], c[2], c[16], c[17], c[18], c[19], X, Z, phi)
                for e in range(2):
                    if not wanted[e]:
                        continue
                    t2, t3, t4, dt2, dt3 = elbow_of(c[0], c[1], c[2], phi, w2, base, off, t3m, kk, c3, rr,
                                                    -1.0 if e == 0 else 1.0)
                    inside, fk, gk, _, _, _ = member_of(c, lim, w2, t2, t3, t4, dt2, dt3, r1, s0, s1, s2, s3)
                    if inside:
                        f[e, sh, k] = fk
                        df[e, sh, k] = gk
        for e in range(2):  # the pieces: each decided by its inner sample (a zero-length one runs on)
            for i in range(m - 1):
                cls = math.isfinite(f[e, sh, PER_PIECE * i + 1])
                run[e, sh, i] = cls or not cuts[sh, i + 1] > cuts[sh, i]
    # candidates: the local minima (over each elbow's and shoulder's samples), best first, ties by position
    width = MAX_SAMPLES
    cand_f = np.full(4 * width, np.inf)
    for e in range(2):
        for sh in range(2):
            n = count[sh]
            for k in range(n):
                fk = f[e, sh, k]
                if not math.isfinite(fk):
                    continue
                left = f[e, sh, k - 1] if k > 0 else math.inf
                right = f[e, sh, k + 1] if k < n - 1 else math.inf
                if fk <= left and fk <= right:
                    cand_f[(e * 2 + sh) * width + k] = fk
    order = np.argsort(cand_f, kind="mergesort")
    out[7] = 0.0
    best_f = math.inf
    best = (0, 0, 0.0)
    for r in range(TRIES):
        idx = order[r]
        fk = cand_f[idx]
        if not math.isfinite(fk):
            break
        if r > 0 and fk > WORTH * best_f + 1e-6:
            break
        e = idx // (2 * width)
        sh = (idx // width) % 2
        k = idx % width
        n = count[sh]
        lo, hi = bracket_at(u[sh], run[e, sh], n - 1, k, meta[sh, 4] > 0.0)
        value, uu = refine_member(c, lim, meta[sh, 0], meta[sh, 1], meta[sh, 2], meta[sh, 3], -1.0 if e == 0 else 1.0,
                                  u[sh, k], fk, df[e, sh, k], lo, hi, s0, s1, s2, s3)
        if r == 0 or value < best_f:
            best_f = value
            best = (e, sh, uu)
    if not math.isfinite(best_f):
        return
    e, sh, uu = best
    X, Z, r1, psi = meta[sh, 0], meta[sh, 1], meta[sh, 2], meta[sh, 3]
    _, _, _, q2, q3, q4 = member_at(c, lim, X, Z, psi + uu, -1.0 if e == 0 else 1.0, r1, s0, s1, s2, s3)
    out[0], out[1], out[2], out[3] = r1, q2, q3, q4
    out[4] = float((0 if e == 0 else 1) if sh == 0 else (3 if e == 0 else 2))
    out[5] = psi + uu
    out[6] = best_f
    out[7] = 1.0


@kernel
def best_members(c, lim, cutv, fixed, points, seeds, only, out):
    """:func:`best_member` for every row of ``points`` (N, 3) [m] and ``seeds`` (N, 4) [rad] into ``out`` (N, 8)."""
    for i in range(points.shape[0]):
        best_member(c, lim, cutv, fixed, points[i, 0], points[i, 1], points[i, 2], seeds[i, 0], seeds[i, 1],
                    seeds[i, 2], seeds[i, 3], only, out[i])
