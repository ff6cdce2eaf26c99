"""The vectorised family search for many targets: a coarse bracket per window piece, then secant steps.

Used by :func:`rrrr_pin.ik.family.closest_batch` and :func:`~rrrr_pin.ik.family.min_norm_batch`
(the objective, the branch conventions and the answer are theirs). For every target, shoulder
and elbow the pitch window ``B <= |phi - psi| <= A`` is cut into its two pieces
``phi = psi +- (B + t (A - B))`` and each piece is parametrised as
``t = (1 - cos(pi s)) / 2``, s in [0, 1]: at a real window end (elbow straight or folded)
q ~ sqrt(pitch - end) becomes smooth in s, and the near-kinks of q3 (w2 almost touching a
2R bound at phi = psi or psi + pi) sit on the pieces' first / last sample. A fixed grid of
:data:`SAMPLES` values of s per piece is evaluated for all targets at once as (2, n, 4 K)
arrays (both elbows; both shoulders and both pieces side by side) with the cheap kernel
:func:`~rrrr_pin.kinematics.planar.solve_both_array` (three atan2 per sample; when the
shoulder is on the base axis with no lateral offset, the back shoulder's family is the
front's mirrored, t -> (pi - t2, -t3, -t4), and is not recomputed), giving
f = ||wrap(t - seed)||^2 and its slope df/ds (analytic; the finite limit at a window end).

A grid interval is refined when df/ds changes from - to + across it and its lower bound
(the distance is 1-Lipschitz in q; arc <= :data:`ARC` x chord) could beat the best sample:
Illinois regula falsi on df/ds, all such intervals of all targets flattened into one array
that shrinks as they converge (pitch to ~1e-13 rad). A target is *unsure* when an interval
whose chord exceeds :data:`CHORD` (or whose samples hide an extremum pair) could still beat
its answer: the caller redoes those targets (a denser sweep, then the adaptive scalar
search :func:`~rrrr_pin.ik.family.scalar.closest_scalar`). An optimum at a window end is
returned with the elbow exactly straight / folded (no sqrt(eps) loss there).

Cost: about 2 x 4 x 16 samples per target, each some 60 array operations; that, not
Python, bounds the speed (~10-20 us per target on a 2-core Xeon VM).

Planar angles [rad] and metres throughout; inputs are trusted (checked by the caller).
"""

from __future__ import annotations

import math

import numpy as np

from ...angles import reduce_in_place
from ...kinematics.planar import (
    ELBOW_SIGNS,
    ArmGeometry,
    base_solve_array,
    solve_array,
    solve_both_array,
    windows_array,
)
from ...kinematics.workspace import workspace_of

__all__ = ["SAMPLES", "CHORD", "ARC", "sweep"]

SAMPLES = 16
"""Samples of s per window piece (both ends included)."""
CHORD = 0.6
"""Largest joint-space chord [rad] between neighbouring samples trusted by the lower bound."""
ARC = 1.25
"""Assumed bound on (arc length of q) / (chord of q) between neighbouring samples."""
CHUNK = 256
"""Targets per block of the grid (its (2, n, 4 K) arrays stay in cache)."""
SETTLE = 64 * CHUNK
"""Targets whose intervals are refined together (fewer, longer array operations)."""
PHI_TOL = 1e-13
"""Pitch tolerance [rad] of the refinement."""
MAX_STEPS = 80
"""Cap on the refinement steps (bisection from step 40 on)."""
_TINY = 1e-200
"""Scale of the slope at a piece end that is no window end (there ds/dphi vanishes)."""


def _objective(arm, X, Z, phi, s2, s3, s4, sign=None):
    """(t2, t3, t4, f, df/dphi, errors): f = sum of squared wrapped differences from the seed (planar angles)."""
    return _score(*solve_both_array(arm, X, Z, phi, sign), s2, s3, s4)


def _score(t2, t3, t4, dt2, dt3, s2, s3, s4):
    """:func:`_objective` of the kernel's angles and slopes."""
    e2, e3, e4 = reduce_in_place(t2 - s2), reduce_in_place(t3 - s3), reduce_in_place(t4 - s4)
    with np.errstate(invalid="ignore"):
        g = 2.0 * (e2 * dt2 + e3 * dt3 + e4 * (1.0 - dt2 - dt3))
    return t2, t3, t4, e2 * e2 + e3 * e3 + e4 * e4, g, (e2, e3, e4)


def _end_slope(arm, d, angle, span, inner, errors):
    """df/ds [rad^2] at a real window end, s the piece's grid parameter (q is linear in s there).

    Near an end |phi - end| = span pi^2 s'^2 / 4 (s' = s or 1 - s) and |t3| moves from 0
    (straight) or pi (folded) by sqrt(2 a4 |p| |phi - end| / (a2 a3)), p = d sin(end - psi):
    dt3/ds = -sign kappa at both ends; dt2 = -(a3 l1 / w2) dt3 (l1 = a3 + a2 cos t3),
    dt4 = -dt2 - dt3 (the pitch does not move to first order). ``angle`` = |end - psi| [rad].
    """
    a2, a3, a4 = arm.a2, arm.a3, arm.a4
    kappa = 0.5 * math.pi * np.sqrt(2.0 * a4 * d * np.abs(np.sin(angle)) * span / (a2 * a3))
    # a3 l1 / w2 at the folded / straight elbow (a2 = a3: no inner end, the wrist reaches the shoulder)
    ratio = (a3 / (a3 - a2) if a3 != a2 else 0.0) if inner else a3 / (a2 + a3)
    dt3 = np.array([1.0, -1.0])[:, None, None] * kappa  # -sign kappa, sign = -1, +1
    dt2 = -ratio * dt3
    e2, e3, e4 = errors
    return 2.0 * (e2 * dt2 + e3 * dt3 - e4 * (dt2 + dt3))


def _block(arm: ArmGeometry, x, y, z, seeds, allowed, in_range, k):
    """The grid of one block of targets, k samples per piece: (:func:`_grid_pick`'s output, per-shoulder data)."""
    s1, s2, s3, s4 = (seeds[:, i:i + 1] for i in range(4))
    grid_s = np.linspace(0.0, 1.0, k)
    piece = np.repeat([1.0, -1.0, 1.0, -1.0], k)  # columns: shoulder 0 (+, -), shoulder 1 (+, -)
    t_col = np.tile(0.5 * (1.0 - np.cos(math.pi * grid_s)), 4)
    dt_col = np.tile(0.5 * math.pi * np.sin(math.pi * grid_s), 4)
    planes = [base_solve_array(arm, x, y, z, back, s1[:, 0]) for back in (False, True)]
    X = np.stack([pl[1] for pl in planes], axis=1)  # (n, 2)
    Z = np.stack([pl[2] for pl in planes], axis=1)
    faces = np.stack([pl[3] & in_range(pl[1], pl[2]) for pl in planes], axis=1)
    q1 = np.stack([pl[0] for pl in planes], axis=1)
    q1[q1 == -np.pi] = np.pi
    f1 = reduce_in_place(q1 - s1) ** 2
    psi, big, small = windows_array(arm, X, Z)
    span, dist = big - small, np.hypot(X, Z)
    rep = np.repeat(np.arange(2), 2 * k)  # shoulder of each column
    col = (X[:, rep], Z[:, rep], psi[:, rep], small[:, rep], span[:, rep])
    phi = col[2] + piece * (col[3] + t_col * col[4])
    if arm.r0 == 0.0 and arm.lateral == 0.0:  # the back shoulder's family is the front's, mirrored
        front = solve_both_array(arm, col[0][:, :2 * k], col[1][:, :2 * k], phi[:, :2 * k])
        swap = np.r_[k:2 * k, 0:k]  # back piece +- at s = front piece -+ at s, the other elbow
        back = [(math.pi - a if m == 0 else (-a if m < 3 else a))[::-1][:, :, swap] for m, a in enumerate(front)]
        kernel = [np.concatenate([a, b], axis=2) for a, b in zip(front, back, strict=True)]
    else:
        kernel = solve_both_array(arm, col[0], col[1], phi)
    t2, t3, t4, f, g, errors = _score(*kernel, s2, s3, s4)  # (2, n, 4k)
    with np.errstate(invalid="ignore", divide="ignore"):
        slope = g * (piece * col[4] * dt_col)
        for start, inner in ((0, True), (k - 1, False)):
            cols = np.arange(start, 4 * k, k)
            angle = col[3][:, cols] if inner else big[:, rep][:, cols]
            real = angle > 0.0 if inner else angle < math.pi
            end = _end_slope(arm, dist[:, rep][:, cols], angle, col[4][:, cols], inner,
                             [e[:, :, cols] for e in errors])
            soft = piece[cols] * g[:, :, cols] * _TINY
            slope[:, :, cols] = np.where(real, end, soft)
    total = f + f1[:, rep]
    ok = faces[:, rep][None] & allowed[:, rep][:, None, :]  # allowed: (2 elbows, 2 shoulders)
    total = np.where(ok & np.isfinite(total), total, np.inf)
    return (_grid_pick(k, col, piece, (t2, t3, t4), total, slope, g, f1[:, rep], seeds),
            (X, Z, psi, small, span, q1, big))


def _phi_of(s, psi, small, span, piece):
    """(phi, dphi/ds) [rad] of a piece at grid parameter ``s``."""
    return (psi + piece * (small + span * (0.5 - 0.5 * np.cos(math.pi * s))),
            piece * span * (0.5 * math.pi) * np.sin(math.pi * s))


def _refine(arm, params, lo, hi, glo, ghi):
    """Illinois regula falsi on df/ds in [lo, hi] (slope - at lo, + at hi): (s, f) at the roots.

    Where ``flat`` the slope used is df/dphi (times piece span): the same root, but no
    vanishing factor ds/dphi at a piece end that is no window end (the secant would stall
    there); elsewhere df/ds, finite at a real window end where df/dphi is not.
    """
    X, Z, psi, small, span, piece, sign, s2, s3, s4, flat = params
    m = len(lo)
    out_s, out_f = np.empty(m), np.empty(m)
    idx = np.arange(m)
    side, last = np.zeros(m), np.full(m, np.nan)
    scale = span * (0.5 * math.pi)  # bounds |dphi/ds|
    for step in range(MAX_STEPS):
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            x = (lo * ghi - hi * glo) / (ghi - glo)
        bad = ~((x > lo) & (x < hi)) if step < MAX_STEPS // 2 else np.ones(x.shape, dtype=bool)
        x = np.where(bad, 0.5 * (lo + hi), x)
        phi, dphi = _phi_of(x, psi, small, span, piece)
        f, g = _objective(arm, X, Z, phi, s2, s3, s4, sign)[3:5]
        gx = g * np.where(flat, piece * span, dphi)
        neg, pos = gx < 0.0, gx > 0.0
        ghi = np.where(neg & (side < 0.0), 0.5 * ghi, ghi)
        glo = np.where(pos & (side > 0.0), 0.5 * glo, glo)
        lo, glo = np.where(neg, x, lo), np.where(neg, gx, glo)
        hi, ghi = np.where(pos, x, hi), np.where(pos, gx, ghi)
        side = np.where(neg, -1.0, np.where(pos, 1.0, side))
        done = ~(neg | pos) | ((hi - lo) * scale <= PHI_TOL) | (np.abs(x - last) * scale <= PHI_TOL)
        if step == MAX_STEPS - 1:
            done[:] = True
        out_s[idx[done]], out_f[idx[done]] = x[done], f[done]
        if done.all():
            break
        keep = ~done
        idx, lo, hi, glo, ghi, side, last, scale = (a[keep] for a in (idx, lo, hi, glo, ghi, side, x, scale))
        X, Z, psi, small, span, piece, sign, s2, s3, s4, flat = (
            a[keep] for a in (X, Z, psi, small, span, piece, sign, s2, s3, s4, flat))
    return out_s, out_f


_BRANCH_OF = np.array([[next(b for b in range(4) if b // 2 == sh and ELBOW_SIGNS[b] == sg) for sg in (-1.0, 1.0)]
                       for sh in (0, 1)])
"""Index into BRANCHES of (shoulder, elbow j): elbow j has sign 2 j - 1."""


def _grid_pick(k, col, piece, angles, total, slope, gphi, f1c, seeds):
    """Each target's best sample, the intervals to refine and the least lower bound of the doubtful ones.

    Returns ``(best_d, pick_j, pick_c, pick_s, doubt, candidates)``; ``candidates`` is
    (target row, j, c, lo, hi, glo, ghi, refine params) of the intervals to refine.
    """
    n, width = total.shape[1], total.shape[2]
    d = np.sqrt(total)
    flat_d = d.transpose(1, 0, 2).reshape(n, 2 * width)
    best = np.argmin(flat_d, axis=1)
    best_d = flat_d[np.arange(n), best]
    pick_j, pick_c = best // width, best % width
    grid_s = np.linspace(0.0, 1.0, k)
    t2, t3, t4 = angles
    with np.errstate(invalid="ignore"):
        chord = np.sqrt(reduce_in_place(np.diff(t2, axis=-1)) ** 2 + np.diff(t3, axis=-1) ** 2
                        + reduce_in_place(np.diff(t4, axis=-1)) ** 2)
        da, db = d[..., :-1], d[..., 1:]
        lower = 0.5 * (da + db - ARC * chord)
        inside = (np.arange(width - 1) % k) != k - 1
        ga, gb = slope[..., :-1], slope[..., 1:]
        cand = (ga < 0.0) & (gb > 0.0) & inside & (lower < best_d[None, :, None])
        hidden = ((ga < 0.0) & (gb < 0.0) & (db > da)) | ((ga > 0.0) & (gb > 0.0) & (db < da))
        doubtful = inside & ((chord > CHORD) | hidden | np.isnan(chord))
        doubt = np.where(doubtful, np.where(np.isnan(lower), -np.inf, lower), np.inf).min(axis=(0, 2))
    j, i, c = np.nonzero(cand)
    small, span = col[3][i, c], col[4][i, c]
    left, right = c % k == 0, c % k == k - 2
    flat = ~((left & (small > 0.0)) | (right & (small + span < math.pi)))  # touches no real window end
    scale = np.where(flat, piece[c] * span, 1.0)
    glo = np.where(flat, gphi[j, i, c], 1.0) * np.where(flat, scale, ga[j, i, c])
    ghi = np.where(flat, gphi[j, i, c + 1], 1.0) * np.where(flat, scale, gb[j, i, c])
    params = [col[0][i, c], col[1][i, c], col[2][i, c], small, span, piece[c], 2.0 * j - 1.0,
              seeds[i, 1], seeds[i, 2], seeds[i, 3], flat]
    candidates = (i, j, c, grid_s[c % k], grid_s[c % k + 1], glo, ghi, f1c[i, c], params)
    return best_d, pick_j, pick_c, grid_s[pick_c % k], doubt, candidates


def _settle(arm: ArmGeometry, k: int, blocks, offsets):
    """Refine the candidates of several blocks at once, then each target's answer.

    ``blocks``: the :func:`_block` outputs; ``offsets``: each block's first row.
    Returns (angles (n, 4), branch, pitch, unsure) over the blocks' rows.
    """
    cat = np.concatenate
    best_d, pick_j, pick_c, pick_s, doubt = (cat([b[0][m] for b in blocks]) for m in range(5))
    shoulder_cols = [cat([b[1][m] for b in blocks]) for m in range(7)]  # X, Z, psi, small, span, q1, big: (n, 2)
    cands = [b[0][5] for b in blocks]
    rows = cat([cd[0] + off for cd, off in zip(cands, offsets, strict=True)])
    j, c, lo, hi, glo, ghi, f1 = (cat([cd[m] for cd in cands]) for m in range(1, 8))
    params = [cat([cd[8][m] for cd in cands]) for m in range(11)]
    final = best_d.copy()
    if rows.size:
        s_ref, f_ref = _refine(arm, params, lo, hi, glo, ghi)
        d_ref = np.sqrt(f_ref + f1)
        np.minimum.at(final, rows, d_ref)
        win = (d_ref == final[rows]) & (d_ref < best_d[rows])
        pick_j[rows[win]], pick_c[rows[win]], pick_s[rows[win]] = j[win], c[win], s_ref[win]
    unsure = (doubt < final) | ~np.isfinite(final)
    n = len(best_d)
    at = np.arange(n), pick_c // (2 * k)
    X, Z, psi, small, span, q1, big = (a[at] for a in shoulder_cols)
    piece = np.where((pick_c // k) % 2 == 0, 1.0, -1.0)
    pitch, _ = _phi_of(pick_s, psi, small, span, piece)
    sign = 2.0 * pick_j - 1.0
    t2, t3, t4, _ = solve_array(arm, X, Z, pitch, sign)
    end = np.where((pick_s == 1.0) & (big < math.pi), 1, np.where((pick_s == 0.0) & (small > 0.0), -1, 0))
    ends = np.nonzero(end)[0]
    if ends.size:  # exactly at the window end (q ~ sqrt(pitch - end): no rounding of the pitch inside it)
        pitch[ends] = psi[ends] + piece[ends] * np.where(end[ends] > 0, big[ends], small[ends])
        exact = solve_both_array(arm, X[ends], Z[ends], pitch[ends], sign[ends], end[ends])
        t2[ends], t3[ends], t4[ends] = (reduce_in_place(a) for a in exact[:3])
    out = np.stack([q1, t2, t3, t4], axis=1)
    out[out == -np.pi] = np.pi
    return out, _BRANCH_OF[at[1], pick_j], pitch, unsure


def sweep(arm: ArmGeometry, points: np.ndarray, seeds: np.ndarray, branch_ids, *,
          samples: int = SAMPLES) -> tuple[np.ndarray, ...]:
    """The search for targets (N, 3) [m] that are reachable on one of ``branch_ids``.

    ``seeds`` (N, 4): planar angles [rad] in (-pi, pi]. Returns ``(t, branch, pitch, unsure)``:
    planar angles (N, 4) [rad] in (-pi, pi], the index into BRANCHES, the pitch [rad] (not
    wrapped), and whether the answer is unsure (see the module docstring). ``samples``: grid
    samples per window piece (>= 3).
    """
    n = len(points)
    allowed = np.zeros((2, 2), dtype=bool)  # (elbow j, shoulder)
    for b in branch_ids:
        allowed[int(ELBOW_SIGNS[b] > 0.0), b // 2] = True
    in_range = workspace_of(arm).in_range
    t, branch = np.empty((n, 4)), np.empty(n, dtype=int)
    pitch, unsure = np.empty(n), np.empty(n, dtype=bool)
    for first in range(0, n, SETTLE):
        starts = range(first, min(first + SETTLE, n), CHUNK)
        blocks = []
        for start in starts:
            p = points[start:start + CHUNK]
            blocks.append(_block(arm, p[:, 0], p[:, 1], p[:, 2], seeds[start:start + CHUNK], allowed, in_range,
                                 samples))
        part = slice(first, min(first + SETTLE, n))
        t[part], branch[part], pitch[part], unsure[part] = _settle(arm, samples, blocks,
                                                                   [start - first for start in starts])
    return t, branch, pitch, unsure
