"""The closed form's whole search for one target, as kernels: cut the circle of pitches, sample, refine.

:func:`best_member` is the search for one target (the cut circle, the samples, the local minima
and their refinement by :func:`~rrrr_pin.kinematics.family_kernel.refine_member`), the twin of the
numpy stage in :mod:`rrrr_pin.kinematics.family_stage`; :func:`best_members` runs it row by row.
Compiled by numba (:mod:`rrrr_pin.jit`) or run as Python. Radians and metres; the arm as
:class:`~rrrr_pin.kinematics.closed_form.ArmFamily`'s constant arrays.
"""

from __future__ import annotations

import math

import numpy as np

from ..angles import TAU
from ..jit import kernel
from .family_kernel import (
    EDGE,
    MAX_CUTS,
    MAX_SAMPLES,
    PER_PIECE,
    TRIES,
    circle_hit,
    gap,
    member_at,
    member_of,
    refine_member,
    rep_joint,
)
from .plane import base_plane, elbow_of, window_of, wrist_at

__all__ = ["cut_circle", "bracket_at", "best_member", "best_members"]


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
        if u[i] <= uk + EDGE:
            nxt += 1
        if u[i] < uk - EDGE:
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
    cv = cutv.copy()  # a joint of a turn or more is cut where it is opposite the seed (its distance wraps there)
    for j in range(3):
        if not lim[j + 1][0] > 0.0:
            cv[j, 0] = c[7 + j] * ((s1, s2, s3)[j] + math.pi) + c[11 + j]
    for sh in range(2):
        ok, t1, X, Z = base_plane(c[3], c[4], c[5], x, y, z, sh == 1, t1_axis)
        r1, in1 = rep_joint(lim[0][0], lim[0][1], lim[0][2], c[6] * (t1 - c[10]))
        psi, A, B = window_of(c[0], c[1], c[2], X, Z)
        m = cut_circle(c, cv, fixed, X, Z, psi, A, B, seed_phi, cuts[sh])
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
                if fk < left and fk <= right:  # of equal neighbours (coinciding cuts) the first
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
        e = idx // (2 * width)
        sh = (idx // width) % 2
        k = idx % width
        d1 = gap(lim[0][0], meta[sh, 2], s0)
        if r > 0 and d1 * d1 >= best_f:  # the base joint alone keeps this shoulder from doing better
            continue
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
