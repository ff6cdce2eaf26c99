"""The closed-form family searched for one target in plain ``math`` (used by :func:`rrrr_pin.ik.family.closest`).

One target in plain ``math`` (numpy's per-call overhead dominates for one target). A window
interval [c - h, c + h] whose ends are window ends (q ~ sqrt of the distance to an end) is
parametrised as phi = c + h sin(theta), theta in [-pi/2, pi/2], which makes q(theta) smooth
up to the ends (their slope is the analytic limit); the full circle is phi = c + theta.
A coarse theta grid is subdivided until no joint moves more than _CHORD between
neighbours; every sign change (- to +) of df/dtheta whose Lipschitz lower bound (the
distance is 1-Lipschitz in q) could beat the best sample is refined to its root. The
shoulder nearer the seed in q1 is searched first; the other is skipped when
|wrap(q1 - seed1)| alone is no less than the best distance found (a rigorous bound).

Angles in radians, positions in metres. :func:`closest_scalar` returns (q, branch index,
pitch, distance) like the vectorised search in :mod:`rrrr_pin.ik.family.search`.
"""

from __future__ import annotations

import math

from ...angles import TAU, difference, wrap
from ...kinematics.planar import ELBOW_SIGNS, ArmGeometry, base_solve, solve_pair, windows

__all__ = ["closest_scalar"]

_PHI_TOL = 1e-13
"""Pitch tolerance [rad] of the refinement (as the vectorised search's)."""
_SIGN_OF = tuple(float(s) for s in ELBOW_SIGNS)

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
_PI = math.pi
_TAU = TAU


def _pair(arm: ArmGeometry, r, zz, th, phi, dphi, end, seed):
    """Both elbows at theta [rad]: phi(theta) = phi [rad], dphi/dtheta = dphi.

    ``end`` is 0 inside, else (kind, side, h): kind +1 outer / -1 inner window end, side -1
    left / +1 right, h the interval's half width [rad]. Returns the list
    [theta, phi, q2, f, df/dtheta (sign -1), q2, f, df/dtheta (sign +1), |q3|]
    (planar angles; f = squared distance of (t2, t3, t4) from the seed's, in (-pi, pi]).
    """
    _, minus, plus, (p, l1, w2, u, v) = solve_pair(arm, r, zz, phi, end[0] if end else 0)
    if end:  # limits at a window end: |dt3/dtheta| = 2 sqrt(a4 |p| h / v) (outer; u inner)
        kind, side, h = end
        rest = v if kind > 0 else u
        dt3 = 2.0 * math.sqrt(arm.a4 * abs(p) * h / rest) if rest > 0.0 else math.nan
        dq3u = -kind * side * dt3
        dq2u = -arm.a3 * l1 / w2 * dq3u if w2 > 0.0 else math.nan
    out = [th, phi]
    _, s2, s3, s4 = seed
    for sg, (q2, q3, q4, d2, d3) in ((-1.0, minus), (1.0, plus)):
        if end:
            dq2, dq3 = sg * dq2u, sg * dq3u
        else:
            dq2, dq3 = d2 * dphi, d3 * dphi
        # angles.difference inlined (the hot loop): wrap(a - b) for a, b in (-pi, pi]
        e2, e3, e4 = q2 - s2, q3 - s3, (_PI if q4 == -_PI else q4) - s4
        e2 = e2 - _TAU if e2 > _PI else (e2 + _TAU if e2 <= -_PI else e2)
        e3 = e3 - _TAU if e3 > _PI else (e3 + _TAU if e3 <= -_PI else e3)
        e4 = e4 - _TAU if e4 > _PI else (e4 + _TAU if e4 <= -_PI else e4)
        out += (q2, e2 * e2 + e3 * e3 + e4 * e4, 2.0 * (e2 * dq2 + e3 * dq3 + e4 * (dphi - dq2 - dq3)))
    out.append(plus[1])
    return out


def _fix(angle: float) -> float:
    return _PI if angle == -_PI else angle


def _intervals(arm, r, zz):
    """[(c, h, periodic, left kind, right kind)]: the window as phi = c + h sin(theta) or c + theta."""
    psi, big, small = windows(arm, r, zz)
    if small == 0.0 and big == _PI:
        return [(psi, 1.0, True, 0, 0, 0.0, 0.0)]
    if small == 0.0:
        return [(psi, big, False, 1, 1, psi - big, psi + big)]
    if big == _PI:
        return [(psi + _PI, _PI - small, False, -1, -1, psi + small, psi + TAU - small)]
    mid, half = 0.5 * (big + small), 0.5 * (big - small)
    return [(psi + mid, half, False, -1, 1, psi + small, psi + big),
            (psi - mid, half, False, 1, -1, psi - big, psi - small)]


def _moves(a, b):
    """Largest joint change [rad] between two samples, over both elbows."""
    dt3, dphi = b[8] - a[8], b[1] - a[1]
    m = abs(dt3)
    for d2, sg in ((b[2] - a[2], -1.0), (b[5] - a[5], 1.0)):
        d2 = d2 - _TAU if d2 > _PI else (d2 + _TAU if d2 <= -_PI else d2)  # angles.difference inlined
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
    dt3, d2 = sg * (b[8] - a[8]), difference(b[i], a[i])
    return math.sqrt(d2 * d2 + dt3 * dt3 + (b[1] - a[1] - d2 - dt3) ** 2)


def _samples(arm, r, zz, interval, seed):
    """Subdivided grid of :func:`_pair` samples over one interval, both ends included.

    q3 is extremal where w2 is (phi = psi: theta = 0 when c = psi; phi = psi + pi); when
    that extremum nearly touches a window bound, q3 has a near-kink of width ``width``.
    """
    c, h, periodic, left, right, phi_left, phi_right = interval
    a4, hi2, lo2 = arm.a4, arm.constants[3], arm.constants[4]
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
        step = TAU / (_COARSE - 1)
        grid = [_pair(arm, r, zz, th, c + th, 1.0, 0, seed) for th in
                [-_PI + i * step for i in range(_COARSE - 1)] + [_PI]]
    elif h == 0.0:
        return [_pair(arm, r, zz, 0.0, c, 0.0, 0, seed)]
    else:
        step = _PI / (_COARSE - 1)
        grid = [_pair(arm, r, zz, -0.5 * _PI, phi_left, 0.0, (left, -1, h), seed)]
        for i in range(1, _COARSE - 1):
            th = -0.5 * _PI + i * step
            grid.append(_pair(arm, r, zz, th, c + h * math.sin(th), h * math.cos(th), 0, seed))
        grid.append(_pair(arm, r, zz, 0.5 * _PI, phi_right, 0.0, (right, 1, h), seed))
    for th0, width in kinks:  # a geometric ladder of samples resolves a near-kink of q3
        offset, extra = width, []
        while offset < 0.5 * step and len(extra) < 60:
            extra += [th0 - offset, th0 + offset]
            offset *= 4.0
        for th in extra:
            if -lo_end <= th <= lo_end:
                phi, dphi = (c + th, 1.0) if periodic else (c + h * math.sin(th), h * math.cos(th))
                grid.append(_pair(arm, r, zz, th, phi, dphi, 0, seed))
        grid.sort(key=lambda sample: sample[0])
    i = 0
    while i < len(grid) - 1 and len(grid) < _MAX_SAMPLES:
        a, b = grid[i], grid[i + 1]
        if b[0] - a[0] > _MIN_STEP and (_moves(a, b) > _CHORD or _hidden(a, b)):
            th = 0.5 * (a[0] + b[0])
            phi, dphi = (c + th, 1.0) if periodic else (c + h * math.sin(th), h * math.cos(th))
            grid.insert(i + 1, _pair(arm, r, zz, th, phi, dphi, 0, seed))
        else:
            i += 1
    return grid


def _kink_width(d, a4, gap):
    """Pitch width [rad] of a near-kink of q3 whose bound is missed by ``gap`` [m^2] in w2."""
    return math.sqrt(max(gap, 0.0) / (a4 * d)) if d > 0.0 else math.inf


def _single(arm, r, zz, phi, sg, seed, end=0):
    """(f, df/dphi, t2, t3, t4) of the elbow of sign ``sg`` at pitch phi [rad] (planar angles, t4 in (-pi, pi]).

    ``end`` +1 / -1: phi is an outer / inner window end (the elbow exactly straight / folded).
    """
    _, minus, plus, _ = solve_pair(arm, r, zz, phi, end)
    q2, q3, q4, d2, d3 = plus if sg > 0.0 else minus
    q4 = _fix(q4)
    e2, e3, e4 = difference(q2, seed[1]), difference(q3, seed[2]), difference(q4, seed[3])
    g = 2.0 * (e2 * d2 + e3 * d3 + e4 * (1.0 - d2 - d3))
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


def closest_scalar(arm: ArmGeometry, point, seed, branch_ids, in_range):
    """(t (4 floats), branch index, pitch, distance) [rad] for one reachable target.

    Planar angles throughout: ``seed`` is the seed's planar angles, wrapped to (-pi, pi];
    the distance is ||wrap(t - seed)|| (equal to that of the joint angles, the signs
    being +-1). ``in_range(X, Z)`` says whether a shoulder reaches its in-plane target.
    """
    x, y, z = point
    best_d, best = math.inf, None
    faces = []
    for shoulder in (0, 1):
        ids = [b for b in branch_ids if b // 2 == shoulder]
        found = base_solve(arm, x, y, z, shoulder == 1, seed[0]) if ids else None
        if found is not None and in_range(found[1], found[2]):
            q1 = _fix(found[0])
            faces.append((difference(q1, seed[0]) ** 2, ids, q1, found[1], found[2]))
    # the nearer shoulder (in q1) first: every member of the other is at least |wrap(q1 - seed1)| away
    for f1, ids, q1, r, zz in sorted(faces, key=lambda face: face[0]):
        if math.sqrt(f1) >= best_d:
            continue
        pending = []
        for interval in _intervals(arm, r, zz):
            grid = _samples(arm, r, zz, interval, seed)
            for b in ids:
                j = 1 if _SIGN_OF[b] > 0.0 else 0
                fi, gi = 3 + 3 * j, 4 + 3 * j
                low = min(range(len(grid)), key=lambda i: grid[i][fi])
                d = math.sqrt(grid[low][fi] + f1)
                if d < best_d:
                    end = 0 if interval[2] else (interval[3] if low == 0 else (
                        interval[4] if low == len(grid) - 1 else 0))
                    best_d, best = d, (b, grid[low][1], r, zz, q1, end)
                for a, e in zip(grid, grid[1:], strict=False):
                    if a[gi] < 0.0 < e[gi]:
                        bound = 0.5 * (math.sqrt(a[fi] + f1) + math.sqrt(e[fi] + f1) - _ARC * _chord(a, e, j))
                        pending.append((min(a[fi], e[fi]), bound, b, interval, a, e, gi))
        pending.sort(key=lambda item: item[0])
        for _, bound, b, (c, h, periodic, *_), a, e, gi in pending:
            if bound >= best_d:
                continue
            sg = _SIGN_OF[b]

            def slope_of(th, r=r, zz=zz, sg=sg, c=c, h=h, periodic=periodic):
                if periodic:
                    return _single(arm, r, zz, c + th, sg, seed)[1]
                return _single(arm, r, zz, c + h * math.sin(th), sg, seed)[1] * h * math.cos(th)

            th = _root(a[0], e[0], a[gi], e[gi], slope_of, 1.0 if periodic else h)
            phi = c + th if periodic else c + h * math.sin(th)
            dist = math.sqrt(_single(arm, r, zz, phi, sg, seed)[0] + f1)
            if dist < best_d:
                best_d, best = dist, (b, phi, r, zz, q1, 0)
    b, phi, r, zz, q1, end = best
    q = [q1, *(_fix(angle) for angle in _single(arm, r, zz, phi, _SIGN_OF[b], seed, end)[2:])]
    distance = math.sqrt(sum(difference(angle, s) ** 2 for angle, s in zip(q, seed, strict=True)))
    return q, b, wrap(phi), distance
