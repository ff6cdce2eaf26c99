"""The one planar kernel of a base-yaw + three-parallel-pitch arm (the paper's RRRR arm is one case).

Geometry (:class:`ArmGeometry`), in the arm's base frame (z along the base axis):

* the base joint turns the arm plane about z by ``t1 = s1 q1 + o1``;
* in that plane the shoulder (joint 2's axis) sits at radial distance ``r0`` and height
  ``h0``, and the whole chain is offset sideways from the base axis by ``lateral`` (along
  the pitch axes, the plane's normal);
* the three pitch joints turn the links ``a2``, ``a3``, ``a4`` (lengths [m] of the fixed
  2-D link vectors shoulder->elbow, elbow->wrist, wrist->tool) by the planar angles
  ``t_j = s_j q_j + o_j`` (j = 2, 3, 4): an axis sign ``s_j = +-1`` and a zero offset
  ``o_j`` [rad] per joint absorb flipped axes and link vectors that are not along the
  joint's zero direction.

FK: ``p = Rz(t1) (r, lateral, h)`` with ``r = r0 + a2 cos t2 + a3 cos(t2+t3) + a4 cos phi``,
``h = h0 + a2 sin t2 + a3 sin(t2+t3) + a4 sin phi`` and the pitch ``phi = t2 + t3 + t4``.
The paper's arm is ``r0 = 0, h0 = a1, lateral = 0``, signs +1, offsets 0.

Inverse at a pitch (the kernel): the base solve gives, for each shoulder ("front": the
target at ``r = +sqrt(rho^2 - lateral^2)`` in the plane, "back": at ``-sqrt(...)``), ``t1``
and the target's in-plane coordinates ``(X, Z)`` about the shoulder; the wrist is
``w = (X - a4 cos phi, Z - a4 sin phi)`` and a 2R solve of (a2, a3) to w gives t2, t3, then
``t4 = phi - t2 - t3`` (through atan2 of unit complex numbers, never by subtraction).
:func:`solve_array` is the broadcasting form, :func:`solve_pair` its scalar twin (both
elbows at once, for the hot one-target searches); both also give dt2/dphi and dt3/dphi.
:func:`windows` / :func:`windows_array` give the pitch window where a shoulder's branches
exist: ``B <= |phi - psi| <= A``.

Radians and metres throughout. Inputs are trusted here (checked once by the callers).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from ..angles import wrap, wrap_array
from ..errors import InvalidInput
from .dh import LinkLengths
from .plane import base_plane, window_of

__all__ = [
    "Branch",
    "BRANCHES",
    "SHOULDERS",
    "ELBOWS",
    "SHOULDER_SIGNS",
    "ELBOW_SIGNS",
    "WINDOW_SLACK",
    "ArmGeometry",
    "geometry_of",
    "fk_point",
    "base_solve",
    "base_solve_array",
    "solve_pair",
    "solve_array",
    "solve_both_array",
    "windows",
    "windows_array",
]

SHOULDERS = ("front", "back")
ELBOWS = ("up", "down")
WINDOW_SLACK = 4e-12
"""Slack on the wrist distance, as a fraction of the reach, at the windows' ends (dimensionless)."""
WRIST_ON_SHOULDER = 1e-12
"""w2 / (a2 + a3)^2 below which the wrist is on the shoulder: t4 = phi - t2 - t3 (the e(t4) product is noise)."""


@dataclass(frozen=True)
class Branch:
    """One of the four solution branches: ``shoulder`` "front"|"back", ``elbow`` "up"|"down".

    The elbow is "up" when sin(t3) <= 0 on the front shoulder (the paper's branch,
    theta3 = -(pi - beta)) and when sin(t3) >= 0 on the back one (its mirror).
    """

    shoulder: str
    elbow: str

    def __post_init__(self) -> None:
        if self.shoulder not in SHOULDERS:
            raise InvalidInput("shoulder", self.shoulder, "must be 'front' or 'back'")
        if self.elbow not in ELBOWS:
            raise InvalidInput("elbow", self.elbow, "must be 'up' or 'down'")

    @property
    def sign(self) -> float:
        """Sign of sin(t3) on this branch (+1 or -1)."""
        return -1.0 if (self.shoulder == "front") == (self.elbow == "up") else 1.0

    def __str__(self) -> str:
        return f"{self.shoulder}/{self.elbow}"


BRANCHES = tuple(Branch(s, e) for s in SHOULDERS for e in ELBOWS)
"""The four branches; batch results index this tuple (front/up, front/down, back/up, back/down)."""
ELBOW_SIGNS = np.array([b.sign for b in BRANCHES])
"""Sign of sin(t3) per entry of :data:`BRANCHES`."""
SHOULDER_SIGNS = np.array([1.0 if b.shoulder == "front" else -1.0 for b in BRANCHES])
"""+1 front, -1 back, per entry of :data:`BRANCHES`."""


@dataclass(frozen=True)
class ArmGeometry:
    """A base-yaw + three-parallel-pitch arm in its base frame (see the module docstring).

    Attributes:
        a2, a3, a4: link lengths [m] (> 0).
        r0, h0: the shoulder's radial distance and height in the arm plane [m].
        lateral: the chain's sideways offset from the base axis [m].
        signs: axis signs (s1, s2, s3, s4), each +1 or -1.
        offsets: joint zero offsets (o1, o2, o3, o4) [rad]: t_j = s_j q_j + o_j.

    """

    a2: float
    a3: float
    a4: float
    r0: float = 0.0
    h0: float = 0.0
    lateral: float = 0.0
    signs: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)
    offsets: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    reach: float = field(init=False)
    inner_radius: float = field(init=False)
    identity_joints: bool = field(init=False)
    constants: tuple = field(init=False, repr=False)

    def __post_init__(self) -> None:
        a2, a3, a4 = self.a2, self.a3, self.a4
        set_ = object.__setattr__
        set_(self, "reach", a2 + a3 + a4)
        set_(self, "inner_radius", max(0.0, 2.0 * max(a2, a3, a4) - (a2 + a3 + a4)))
        set_(self, "identity_joints", self.signs == (1.0, 1.0, 1.0, 1.0) and self.offsets == (0.0, 0.0, 0.0, 0.0))
        hi, lo = a2 + a3, abs(a2 - a3)
        slack = WINDOW_SLACK * self.reach
        set_(self, "constants", (a2, a3, a4, hi * hi, lo * lo, 1.0 / (4.0 * a2 * a3), 1.0 / (2.0 * a2 * a3),
                                 (hi + slack) ** 2, max(lo - slack, 0.0) ** 2))

    @classmethod
    def from_links(cls, links: LinkLengths) -> ArmGeometry:
        """The paper's arm for ``links`` [m]: shoulder at height a1 on the base axis, no offsets."""
        return cls(links.a2, links.a3, links.a4, 0.0, links.a1, 0.0)

    def planar_angles(self, q) -> tuple[float, float, float, float]:
        """(t1, t2, t3, t4) [rad] of joint angles ``q`` (4 floats) [rad]."""
        return tuple(s * v + o for s, v, o in zip(self.signs, q, self.offsets, strict=True))

    def joint_angles(self, t) -> tuple[float, float, float, float]:
        """Joint angles q [rad] of planar angles ``t`` (4 floats) [rad] (not wrapped)."""
        return tuple(s * (v - o) for s, v, o in zip(self.signs, t, self.offsets, strict=True))

    def fk(self, q) -> np.ndarray:
        """Tool position [m] in the base frame at joint angles ``q`` (..., 4) [rad], closed form."""
        q = np.asarray(q, dtype=float)
        signs, offsets = np.asarray(self.signs), np.asarray(self.offsets)
        t = q * signs + offsets
        t2, t23, phi = t[..., 1], t[..., 1] + t[..., 2], t[..., 1] + t[..., 2] + t[..., 3]
        r = self.r0 + self.a2 * np.cos(t2) + self.a3 * np.cos(t23) + self.a4 * np.cos(phi)
        h = self.h0 + self.a2 * np.sin(t2) + self.a3 * np.sin(t23) + self.a4 * np.sin(phi)
        c1, s1 = np.cos(t[..., 0]), np.sin(t[..., 0])
        return np.stack([c1 * r - s1 * self.lateral, s1 * r + c1 * self.lateral, h], axis=-1)

    def jacobian(self, q) -> np.ndarray:
        """d fk / d q [m/rad] at joint angles ``q`` (..., 4) [rad], shape (..., 3, 4), closed form."""
        q = np.asarray(q, dtype=float)
        signs = np.asarray(self.signs)
        t = q * signs + np.asarray(self.offsets)
        t2, t23, phi = t[..., 1], t[..., 1] + t[..., 2], t[..., 1] + t[..., 2] + t[..., 3]
        c = (np.cos(t2), np.cos(t23), np.cos(phi))
        s = (np.sin(t2), np.sin(t23), np.sin(phi))
        lengths = (self.a2, self.a3, self.a4)
        r = self.r0 + sum(a * ck for a, ck in zip(lengths, c, strict=True))
        c1, s1 = np.cos(t[..., 0]), np.sin(t[..., 0])
        jac = np.zeros(q.shape[:-1] + (3, 4))
        jac[..., 0, 0] = (-s1 * r - c1 * self.lateral) * signs[0]
        jac[..., 1, 0] = (c1 * r - s1 * self.lateral) * signs[0]
        for k in range(3):  # joint k + 2 moves links k + 2 .. 4
            dr = -sum(lengths[i] * s[i] for i in range(k, 3))
            dh = sum(lengths[i] * c[i] for i in range(k, 3))
            jac[..., 0, k + 1] = c1 * dr * signs[k + 1]
            jac[..., 1, k + 1] = s1 * dr * signs[k + 1]
            jac[..., 2, k + 1] = dh * signs[k + 1]
        return jac


@lru_cache(maxsize=64)
def geometry_of(links: LinkLengths) -> ArmGeometry:
    """The (cached) :class:`ArmGeometry` of the paper's arm with ``links`` [m]."""
    return ArmGeometry.from_links(links)


def fk_point(arm: ArmGeometry, q) -> tuple[float, float, float]:
    """Tool position (x, y, z) [m] at joint angles ``q`` (4 floats) [rad]: :meth:`ArmGeometry.fk` in plain math."""
    t1, t2, t3, t4 = arm.planar_angles(q)
    t23 = t2 + t3
    phi = t23 + t4
    r = arm.r0 + arm.a2 * math.cos(t2) + arm.a3 * math.cos(t23) + arm.a4 * math.cos(phi)
    h = arm.h0 + arm.a2 * math.sin(t2) + arm.a3 * math.sin(t23) + arm.a4 * math.sin(phi)
    c1, s1, e = math.cos(t1), math.sin(t1), arm.lateral
    return c1 * r - s1 * e, s1 * r + c1 * e, h


# ----------------------------------------------------------------------------- the base joint


def base_solve(arm: ArmGeometry, x: float, y: float, z: float, back: bool, t1_axis: float):
    """(t1 [rad], X [m], Z [m]) of one shoulder for the target (x, y, z) [m], or None.

    ``back`` picks the shoulder. (X, Z) are the target's in-plane coordinates about the
    shoulder. ``t1_axis`` is used where t1 is free (a target on the base axis, lateral = 0).
    None when the target is nearer the base axis than the lateral offset.
    """
    ok, t1, X, Z = base_plane(arm.r0, arm.h0, arm.lateral, x, y, z, back, t1_axis)
    return (t1, X, Z) if ok else None


def base_solve_array(arm: ArmGeometry, x, y, z, back: bool, t1_axis):
    """:func:`base_solve` for arrays: (t1, X, Z, ok) [rad, m, m, bool]; t1_axis where t1 is free."""
    e = arm.lateral
    rho2 = x * x + y * y
    if e == 0.0:
        rho = np.sqrt(rho2)
        t1 = np.arctan2(-y, -x) if back else np.arctan2(y, x)
        axis = rho2 == 0.0
        if axis.any():
            t1 = np.where(axis, t1_axis, t1)
        r = -rho if back else rho
        return t1, r - arm.r0, z - arm.h0, np.ones(np.shape(rho2), dtype=bool)
    r2 = rho2 - e * e
    ok = r2 >= 0.0
    r = np.sqrt(np.maximum(r2, 0.0))
    if back:
        r = -r
    return np.arctan2(y * r - x * e, x * r + y * e), r - arm.r0, z - arm.h0, ok


# ----------------------------------------------------------------------------- the planar 3R at a pitch


def solve_pair(arm: ArmGeometry, X: float, Z: float, phi: float, end: int = 0):
    """Both elbows at pitch ``phi`` [rad] for the in-plane target (X, Z) [m] about the shoulder.

    Returns ``(inside, (t2, t3, t4, dt2, dt3) for sign -1, (...) for sign +1, aux)``: ``inside``
    is whether the wrist distance is within the (slightly slackened) 2R range; angles [rad]
    (t4 in (-pi, pi]), dt = d t / d phi (NaN where sin t3 = 0 or the wrist is on the
    shoulder). Outside the range the elbow is clamped straight or folded. ``end`` +1 / -1
    forces the exactly straight / folded elbow (at an outer / inner window end).
    ``aux = (p, l1, w2, u, v)``: p = sin(phi) wx - cos(phi) wz [m], l1 = a3 + a2 cos t3 [m],
    the squared wrist distance w2 [m^2], u = (a2 + a3)^2 - w2 and v = w2 - (a2 - a3)^2
    (clamped at 0) [m^2], for the limits of the derivatives at a window end.
    The scalar twin of :func:`solve_array`.
    """
    a2, a3, a4, hi2, lo2, i4, i2, w2_max, w2_min = arm.constants
    c, s = math.cos(phi), math.sin(phi)
    wx, wz = X - a4 * c, Z - a4 * s
    w2 = wx * wx + wz * wz
    inside = w2_min <= w2 <= w2_max
    u, v = hi2 - w2, w2 - lo2
    u, v = (u if u > 0.0 else 0.0), (v if v > 0.0 else 0.0)
    if end:
        u, v = (0.0, v) if end > 0 else (u, 0.0)
    c3, m3 = (v - u) * i4, math.sqrt(u * v) * i2
    t3 = math.atan2(m3, c3)
    k1, k2 = a2 + a3 * c3, a3 * m3
    ea, eb, ec, ed = wz * k1, wx * k2, wx * k1, wz * k2
    l1, l2 = a3 + a2 * c3, a2 * m3
    p, rr = s * wx - c * wz, s * wz + c * wx
    out, tiny = [inside], WRIST_ON_SHOULDER * hi2
    for sg in (-1.0, 1.0):
        t2 = math.atan2(ea - sg * eb, ec + sg * ed)
        if w2 <= tiny:  # the wrist on the shoulder (a2 = a3): t2 is free (noise), t4 follows from it
            d = phi - t2 - sg * t3
            t4 = wrap(d)
        else:  # e(t4) ~ e(phi) conj(w) (a3 + a2 conj(e(t3)))
            pr, pim = wx * l1 - sg * wz * l2, -sg * wx * l2 - wz * l1
            t4 = math.atan2(s * pr + c * pim, c * pr - s * pim)
        if m3 > 0.0 and w2 > 0.0:
            det = sg * a2 * m3
            dt3 = -a4 * p / (a3 * det)
            dt2 = a4 * (l1 * p / det - rr) / w2
        else:
            dt2 = dt3 = math.nan
        out.append((t2, sg * t3, t4, dt2, dt3))
    out.append((p, l1, w2, u, v))
    return out


def solve_array(arm: ArmGeometry, X, Z, phi, sign, *, derivative: bool = False):
    """The planar 3R at pitch ``phi`` [rad], broadcasting over X, Z [m], phi and ``sign`` (+-1).

    Returns ``(t2, t3, t4, inside)`` [rad, bool], with ``derivative`` also ``(dt2, dt3)`` = d t / d phi
    (inf/NaN where sin t3 = 0). Where not ``inside`` the elbow is clamped (the caller masks those rows).
    """
    a2, a3, a4, hi2, lo2, i4, i2, w2_max, w2_min = arm.constants
    c, s = np.cos(phi), np.sin(phi)
    wx, wz = X - a4 * c, Z - a4 * s
    w2 = wx * wx + wz * wz
    inside = (w2 <= w2_max) & (w2 >= w2_min)
    u, v = np.maximum(hi2 - w2, 0.0), np.maximum(w2 - lo2, 0.0)
    c3 = (v - u) * i4
    s3 = sign * np.sqrt(u * v) * i2
    t3 = np.arctan2(s3, c3)
    k1, k2 = a2 + a3 * c3, a3 * s3
    t2 = np.arctan2(wz * k1 - wx * k2, wx * k1 + wz * k2)
    l1, l2 = a3 + a2 * c3, -a2 * s3
    pr, pim = wx * l1 + wz * l2, wx * l2 - wz * l1
    t4 = np.arctan2(s * pr + c * pim, c * pr - s * pim)
    zero = w2 <= WRIST_ON_SHOULDER * hi2
    if np.any(zero):
        d = phi - t2 - t3
        t4 = np.where(zero, wrap_array(d), t4)
    if not derivative:
        return t2, t3, t4, inside
    with np.errstate(divide="ignore", invalid="ignore"):
        det = a2 * s3
        p = s * wx - c * wz
        dt3 = -a4 * p / (a3 * det)
        dt2 = a4 * (l1 * p / det - (s * wz + c * wx)) / w2
    return t2, t3, t4, inside, dt2, dt3


def solve_both_array(arm: ArmGeometry, X, Z, phi, sign=None, end=None):
    """Both elbows of :func:`solve_array` at pitch ``phi`` [rad] (broadcasting), cheaply: three atan2 in all.

    ``t2 = atan2(w) -+ atan2(a3 sin t3, a2 + a3 cos t3)``, ``t4 = phi - t2 - t3``: the angles are
    NOT wrapped (solve_array's modulo 2 pi, to a few ulp). Returns ``(t2, t3, t4, dt2, dt3)``
    [rad] of shape ``(2,) + broadcast shape`` (index 0: the elbow of sign -1), dt = d t / d phi;
    with ``sign`` (+-1, broadcasting) only that elbow, of the broadcast shape. ``end`` +1 / -1
    (broadcasting; 0: neither) forces the elbow exactly straight / folded (at a window end).
    """
    a2, a3, a4, hi2, lo2, i4, i2, _, _ = arm.constants
    c, s = np.cos(phi), np.sin(phi)
    wx, wz = X - a4 * c, Z - a4 * s
    w2 = wx * wx + wz * wz
    u, v = np.maximum(hi2 - w2, 0.0), np.maximum(w2 - lo2, 0.0)
    if end is not None:
        u, v = np.where(end > 0, 0.0, u), np.where(end < 0, 0.0, v)
    c3, m3 = (v - u) * i4, np.sqrt(u * v) * i2
    sg = np.array([-1.0, 1.0]).reshape((2,) + (1,) * np.ndim(m3)) if sign is None else sign
    t2 = np.arctan2(wz, wx) - sg * np.arctan2(a3 * m3, a2 + a3 * c3)
    t3 = sg * np.arctan2(m3, c3)
    t4 = phi - t2 - t3
    with np.errstate(divide="ignore", invalid="ignore"):
        p = s * wx - c * wz
        k = a4 * p / (a2 * m3)  # dt3 = -sg k / a3, dt2 = a4 (sg l1 k / a4 - rr) / w2
        dt3 = sg * (-k / a3)
        dt2 = (sg * ((a3 + a2 * c3) * k) - a4 * (s * wz + c * wx)) / w2
    return t2, t3, t4, dt2, dt3


# ----------------------------------------------------------------------------- pitch windows


def windows(arm: ArmGeometry, X: float, Z: float) -> tuple[float, float, float]:
    """(psi, A, B) [rad]: the branches of a shoulder exist where B <= |wrap(phi - psi)| <= A.

    (X, Z) [m] is the target about the shoulder; ``A = pi`` and ``B = 0`` mean no bound.
    """
    return window_of(arm.a2, arm.a3, arm.a4, X, Z)


def windows_array(arm: ArmGeometry, X, Z):
    """:func:`windows` for arrays: (psi, A, B) [rad]."""
    a2, a3, a4 = arm.a2, arm.a3, arm.a4
    hi, lo = a2 + a3, abs(a2 - a3)
    d = np.hypot(X, Z)
    with np.errstate(divide="ignore", invalid="ignore"):
        den = 4.0 * a4 * d
        outer = np.where(d > 0, (hi - d + a4) * (hi + d - a4) / den, 1.0)
        inner = np.where(d > 0, (lo - d + a4) * (lo + d - a4) / den, 0.0)
    big = 2.0 * np.arcsin(np.sqrt(np.clip(outer, 0.0, 1.0)))
    small = 2.0 * np.arcsin(np.sqrt(np.clip(inner, 0.0, 1.0)))
    return np.arctan2(Z, X), big, small
