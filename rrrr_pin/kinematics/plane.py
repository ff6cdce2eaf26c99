"""The planar kernel's scalar pieces, as compiled kernels (:mod:`rrrr_pin.jit`): one source for Python and numba.

:func:`base_plane` (the base joint's solve), :func:`window_of` (a shoulder's pitch window) and
:func:`elbow_at` (one elbow of the planar 3R at a pitch: the scalar twin of
:func:`~rrrr_pin.kinematics.planar.solve_both_array`). :mod:`.planar` builds its
``base_solve`` and ``windows`` on them. Radians and metres; plain floats in and out.
"""

from __future__ import annotations

import math

from ..jit import kernel

__all__ = ["base_plane", "window_of", "wrist_at", "elbow_of", "elbow_at"]


@kernel
def base_plane(r0: float, h0: float, e: float, x: float, y: float, z: float, back: bool, t1_axis: float):
    """:func:`base_solve` on the shoulder's (r0, h0) and the lateral offset ``e`` [m]: (ok, t1, X, Z) (a kernel)."""
    rho2 = x * x + y * y
    if e == 0.0:
        if rho2 == 0.0:
            return True, t1_axis, (-0.0 if back else 0.0) - r0, z - h0
        rho = math.sqrt(rho2)
        if back:
            return True, math.atan2(-y, -x), -rho - r0, z - h0
        return True, math.atan2(y, x), rho - r0, z - h0
    r2 = rho2 - e * e
    if r2 < 0.0:
        return False, 0.0, 0.0, 0.0
    r = -math.sqrt(r2) if back else math.sqrt(r2)
    return True, math.atan2(y * r - x * e, x * r + y * e), r - r0, z - h0


@kernel
def window_of(a2: float, a3: float, a4: float, X: float, Z: float):
    """:func:`windows` on the link lengths a2, a3, a4 [m]: (psi, A, B) [rad] (a kernel)."""
    hi, lo = a2 + a3, abs(a2 - a3)
    d = math.hypot(X, Z)
    psi = math.atan2(Z, X)
    if d == 0.0:
        return psi, math.pi, 0.0
    den = 4.0 * a4 * d  # (1 - cos A)/2 and (1 - cos B)/2, factored against cancellation
    outer = (hi - d + a4) * (hi + d - a4) / den
    inner = (lo - d + a4) * (lo + d - a4) / den
    big = 2.0 * math.asin(math.sqrt(min(max(outer, 0.0), 1.0)))
    small = 2.0 * math.asin(math.sqrt(min(max(inner, 0.0), 1.0)))
    return psi, big, small


@kernel
def wrist_at(a2: float, a3: float, a4: float, hi2: float, lo2: float, i4: float, i2: float, X: float, Z: float,
             phi: float):
    """What both elbows of the planar 3R at pitch ``phi`` [rad] share: (w2, base, off, t3m, k, c3, rr) (a kernel).

    ``w2`` is the squared wrist distance [m^2]; :func:`elbow_of` finishes one elbow from these.
    """
    c, s = math.cos(phi), math.sin(phi)
    wx, wz = X - a4 * c, Z - a4 * s
    w2 = wx * wx + wz * wz
    u = hi2 - w2
    v = w2 - lo2
    u = u if u > 0.0 else 0.0
    v = v if v > 0.0 else 0.0
    c3, m3 = (v - u) * i4, math.sqrt(u * v) * i2
    p = s * wx - c * wz
    den = a2 * m3
    if den == 0.0:
        k = math.inf if p * a4 > 0.0 else (-math.inf if p * a4 < 0.0 else math.nan)
    else:
        k = a4 * p / den
    return w2, math.atan2(wz, wx), math.atan2(a3 * m3, a2 + a3 * c3), math.atan2(m3, c3), k, c3, s * wz + c * wx


@kernel
def elbow_of(a2: float, a3: float, a4: float, phi: float, w2: float, base: float, off: float, t3m: float, k: float,
             c3: float, rr: float, sg: float):
    """One elbow ``sg`` (+-1) from :func:`wrist_at`'s shared values: (t2, t3, t4, dt2, dt3) [rad] (a kernel).

    The angles are not wrapped; dt = d t / d phi (inf/NaN where sin t3 = 0 or the wrist is on the shoulder).
    """
    t2 = base - sg * off
    t3 = sg * t3m
    if w2 == 0.0:
        return t2, t3, phi - t2 - t3, math.nan, math.nan
    return t2, t3, phi - t2 - t3, (sg * ((a3 + a2 * c3) * k) - a4 * rr) / w2, sg * (-k / a3)


@kernel
def elbow_at(a2: float, a3: float, a4: float, hi2: float, lo2: float, i4: float, i2: float, X: float, Z: float,
             phi: float, sg: float):
    """The scalar twin of :func:`solve_both_array` for one elbow ``sg`` (+-1): (w2, t2, t3, t4, dt2, dt3) (a kernel).

    ``w2`` is the squared wrist distance [m^2] (the caller tells whether it is in range); the
    angles [rad] are not wrapped, dt = d t / d phi (inf/NaN where sin t3 = 0).
    """
    w2, base, off, t3m, k, c3, rr = wrist_at(a2, a3, a4, hi2, lo2, i4, i2, X, Z, phi)
    t2, t3, t4, dt2, dt3 = elbow_of(a2, a3, a4, phi, w2, base, off, t3m, k, c3, rr, sg)
    return w2, t2, t3, t4, dt2, dt3
