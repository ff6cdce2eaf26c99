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
from .plane import elbow_at

__all__ = ["gap", "turn_between", "PROBES", "NUDGES", "member_at", "refine_member", "rep_joint", "slope_at",
           "circle_hit", "LIMIT_SLACK", "GRID", "PER_PIECE", "EDGE", "SLOTS", "FIXED_PITCHES", "TRIES", "PITCH_TOL",
           "MAX_CUTS", "MAX_SAMPLES"]

LIMIT_SLACK = 1e-9
"""rad: a joint this far past its limit still counts as inside (a joint exactly on its limit is inside)."""
GRID = 8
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
TRIES = 6
"""Local minima of the samples refined per target, the best first (all of them: a dip between two samples
can hide below any sampled value)."""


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
def gap(bounded: float, q: float, s: float) -> float:
    """A joint's distance q - s [rad] as the search measures it: plain, or the short way round (a wide joint)."""
    return q - s if bounded > 0.0 else (q - s + math.pi) % TAU - math.pi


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
    d1, d2 = gap(lim[0][0], r1, s0), gap(lim[1][0], q2, s1)
    d3, d4 = gap(lim[2][0], q3, s2), gap(lim[3][0], q4, s3)
    f = d1 * d1 + d2 * d2 + d3 * d3 + d4 * d4
    df = 2.0 * (d2 * c[7] * dt2 + d3 * c[8] * dt3 + d4 * c[9] * (1.0 - dt2 - dt3))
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
    start = u
    for hair in NUDGES:  # off a window end, where the slope is infinite (the elbow's square root)
        if ok and math.isfinite(g):
            return u, g
        span = towards - start
        u = start + math.copysign(min(0.5 * abs(span), max(hair * abs(span), 1e-10)), span)
        ok, _, g, _, _, _ = member_at(c, lim, X, Z, psi + u, sg, r1, s0, s1, s2, s3)
    return u, (g if ok and math.isfinite(g) else math.nan)


NUDGES = (1e-9, 1e-6)
"""Relative steps (of the bracket, at least 1e-10 rad) off a window end to read a finite slope."""
PROBES = 8
"""Inner points a bracket is probed at when the slope falls from the sample but has turned by the far end."""


@kernel
def turn_between(c, lim, X, Z, r1, psi, sg, a, ga, b, gb, side_of, s0, s1, s2, s3):
    """A sub-bracket of [a, b] [rad] where the objective's slope goes from < 0 to > 0, probed from the sample's end.

    ``side_of`` 1: the sample is ``a`` (slope ``ga`` < 0), probed rightwards; -1: it is ``b``
    (slope ``gb`` > 0), leftwards, at :data:`PROBES` evenly spaced inner points. Returns
    (a, ga, b, gb): the probes on each side of the first turn, or the input where none turns (a kernel).
    """
    if (side_of == 1 and not ga < 0.0) or (side_of == -1 and not gb > 0.0):
        return a, ga, b, gb
    px, pg = (a, ga) if side_of == 1 else (b, gb)
    for i in range(1, PROBES + 1):
        x = a + (b - a) * (i / (PROBES + 1)) if side_of == 1 else b - (b - a) * (i / (PROBES + 1))
        x, gx = slope_at(c, lim, X, Z, r1, psi, sg, x, px, s0, s1, s2, s3)
        if side_of == 1:
            if gx > 0.0:
                return px, pg, x, gx
            if gx < 0.0:
                px, pg = x, gx
        else:
            if gx < 0.0:
                return x, gx, px, pg
            if gx > 0.0:
                px, pg = x, gx
    return a, ga, b, gb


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
        for far in ((lo, a) if side_of == -1 else (hi, b)):  # the far end, and a hair inside where it rounds out:
            ok, f, _, _, _, _ = member_at(c, lim, X, Z, psi + far, sg, r1, s0, s1, s2, s3)  # the answer if f falls
            if ok and f < best_f:  # all the way to a limit or a window end
                best_f, best_u = f, far
        if not ga < 0.0 < gb:  # it falls from uk but turns before the far end: find where the slope turns
            a, ga, b, gb = turn_between(c, lim, X, Z, r1, psi, sg, a, ga, b, gb, side_of, s0, s1, s2, s3)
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
