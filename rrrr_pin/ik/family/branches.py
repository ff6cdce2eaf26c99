"""The closed-form solution family of the RRRR arm's position IK, one target at a time.

Three equations, four joints: the solutions form a one-parameter family. The
parameter is the last link's pitch ``phi = q2 + q3 + q4`` [rad] (wrapped to
(-pi, pi]). For a target P = (x, y, z) [m] the arm plane has the radial
coordinate ``rho`` and the height ``zz = z - a1`` about the shoulder; the wrist is
``w = (rho - a4 cos phi, zz - a4 sin phi)`` and a 2R solve of (a2, a3) to w gives
q2 and q3, then ``q4 = phi - q2 - q3``.

Branch convention (:class:`Branch`):

* shoulder ``"front"``: q1 = atan2(y, x), rho = +sqrt(x^2 + y^2);
  shoulder ``"back"``: q1 = atan2(y, x) + pi (wrapped), rho = -sqrt(x^2 + y^2)
  (the arm leans over the base axis).
* elbow, front shoulder: ``"up"`` <=> q3 <= 0 (the paper's branch, theta3 = -(pi - beta)),
  ``"down"`` <=> q3 >= 0; back shoulder: the mirror, ``"up"`` <=> q3 >= 0.
* both elbows of a shoulder exist on the same pitch windows and coincide at
  their ends (straight or fully folded elbow).
* on the base axis (x = y = 0) q1 is free: every branch uses the seed's q1 when
  one is given, else 0; front and back are then the same set of configurations.

Every angle is wrapped to (-pi, pi] with atan2 (products of unit complex numbers),
never by division or modulo. ``*_batch`` functions are the vectorised kernels
(numpy, no Python loop over targets); :func:`closest` and :func:`min_norm` search the
family over the pitch (dense grid, then a bracketed root of the derivative).
"""

from __future__ import annotations

import math

import numpy as np

from ...checks import as_point, as_vector
from ...errors import InvalidInput, NoSolution
from ...kinematics.dh import LinkLengths
from ...kinematics.planar import BRANCHES, SHOULDERS, Branch
from ...kinematics.workspace import RELATIVE_SLACK, reachable_xyz

__all__ = [
    "Branch",
    "BRANCHES",
    "SHOULDERS",
    "wrap",
    "solve_at_pitch",
    "solutions_at_pitch",
    "pitch_windows",
    "identify",
    "solve_at_pitch_batch",
]

WINDOW_SLACK = 4e-12
"""Slack on the wrist distance, as a fraction of the reach, at the windows' ends."""



def wrap(angle: float) -> float:
    """``angle`` [rad] wrapped to (-pi, pi] through atan2."""
    out = math.atan2(math.sin(angle), math.cos(angle))
    return math.pi if out == -math.pi else out


def _fix(angle: float) -> float:
    return math.pi if angle == -math.pi else angle


def _constants(links: LinkLengths):
    a2, a3 = links.a2, links.a3
    hi, lo = a2 + a3, abs(a2 - a3)
    tol = WINDOW_SLACK * links.reach
    return hi * hi, lo * lo, (hi + tol) ** 2, max(lo - tol, 0.0) ** 2


def _planar(rho: float, zz: float, phi: float, sign: float, links: LinkLengths):
    """(q2, q3, q4) [rad] reaching (rho, zz) [m] in the arm plane at pitch phi, or None."""
    a2, a3, a4 = links.a2, links.a3, links.a4
    hi2, lo2, w2_max, w2_min = _constants(links)
    c, s = math.cos(phi), math.sin(phi)
    wx, wz = rho - a4 * c, zz - a4 * s
    w2 = wx * wx + wz * wz
    if not w2_min <= w2 <= w2_max:
        return None
    u, v = max(hi2 - w2, 0.0), max(w2 - lo2, 0.0)
    c3 = (v - u) / (4.0 * a2 * a3)
    s3 = sign * math.sqrt(u * v) / (2.0 * a2 * a3)
    q3 = math.atan2(s3, c3)
    k1, k2 = a2 + a3 * c3, a3 * s3  # w = e(q2) * (k1 + i k2)
    q2 = math.atan2(wz * k1 - wx * k2, wx * k1 + wz * k2)
    if w2 == 0.0:  # wrist on the shoulder (a2 = a3): q2 is free, q4 follows from it
        q4 = wrap(phi - q2 - q3)
    else:  # e(q4) ~ e(phi) conj(w) (a3 + a2 conj(e(q3)))
        l1, l2 = a3 + a2 * c3, -a2 * s3
        pr, pi_ = wx * l1 + wz * l2, wx * l2 - wz * l1
        q4 = math.atan2(s * pr + c * pi_, c * pr - s * pi_)
    return _fix(q2), _fix(q3), _fix(q4)


def _arm_plane(point, branch_shoulder: str, q1_axis: float):
    """(q1 [rad], rho [m], z [m]) of a target for a shoulder; q1_axis is used on the base axis."""
    x, y, z = point
    rho = math.sqrt(x * x + y * y)
    if rho == 0.0:
        return q1_axis, (0.0 if branch_shoulder == "front" else -0.0), z
    if branch_shoulder == "front":
        return _fix(math.atan2(y, x)), rho, z
    return _fix(math.atan2(-y, -x)), -rho, z


def _window_params(rho: float, zz: float, links: LinkLengths) -> tuple[float, float, float]:
    """(psi, A, B) [rad]: the shoulder's branches exist where B <= |phi - psi| <= A."""
    a4 = links.a4
    hi, lo = links.a2 + links.a3, abs(links.a2 - links.a3)
    d = math.hypot(rho, zz)
    psi = math.atan2(zz, rho)
    if d == 0.0:
        return psi, math.pi, 0.0
    den = 4.0 * a4 * d  # (1 - cos A)/2 and (1 - cos B)/2, factored against cancellation
    outer = (hi - d + a4) * (hi + d - a4) / den
    inner = (lo - d + a4) * (lo + d - a4) / den
    big = 2.0 * math.asin(math.sqrt(min(max(outer, 0.0), 1.0)))
    small = 2.0 * math.asin(math.sqrt(min(max(inner, 0.0), 1.0)))
    return psi, big, small


def _wrap_interval(lo: float, hi: float) -> list[tuple[float, float]]:
    width = hi - lo
    start = wrap(lo)
    if start == math.pi and width > 0.0:
        start = -math.pi
    end = start + width
    if end <= math.pi:
        return [(start, end)]
    return [(start, math.pi), (-math.pi, end - 2.0 * math.pi)]


def _windows(rho: float, zz: float, links: LinkLengths) -> list[tuple[float, float]]:
    psi, big, small = _window_params(rho, zz, links)
    if small == 0.0 and big == math.pi:
        return [(-math.pi, math.pi)]
    if small == 0.0:
        pieces = _wrap_interval(psi - big, psi + big)
    elif big == math.pi:
        pieces = _wrap_interval(psi + small, psi + 2.0 * math.pi - small)
    else:
        pieces = _wrap_interval(psi + small, psi + big) + _wrap_interval(psi - big, psi - small)
    return sorted(pieces)


def _check_shoulder(shoulder: str) -> None:
    if shoulder not in SHOULDERS:
        raise InvalidInput("shoulder", shoulder, "must be 'front' or 'back'")


def pitch_windows(target, links: LinkLengths, *, shoulder: str) -> list[tuple[float, float]]:
    """Sorted intervals [rad] of pitch phi in [-pi, pi] where ``shoulder``'s branches exist.

    ``[(-pi, pi)]`` is the whole circle; an interval (p, p) is a single pitch (a
    target on the workspace boundary). Raises :class:`Unreachable` outside the workspace.
    """
    _check_shoulder(shoulder)
    point = reachable_xyz(target, links)
    _, rho, z = _arm_plane(point, shoulder, 0.0)
    return _windows(rho, z - links.a1, links)


def _pitch(pitch) -> float:
    if type(pitch) is float and math.isfinite(pitch):
        return pitch
    return float(as_vector([pitch], size=1, what="pitch")[0])


def _q1_axis(seed) -> float:
    if seed is None:
        return 0.0
    return wrap(float(as_point(seed, size=4, what="seed")[0]))


def _format_windows(windows: list[tuple[float, float]]) -> str:
    return ", ".join(f"[{math.degrees(a):.6g}, {math.degrees(b):.6g}] deg" for a, b in windows)


def solve_at_pitch(target, pitch: float, links: LinkLengths, *, branch: Branch, seed=None) -> np.ndarray:
    """Joint angles q (4,) [rad] reaching ``target`` [m] on ``branch`` with pitch ``pitch`` [rad].

    ``seed`` (4,) [rad] is optional; only its q1 is used, for a target on the base
    axis where q1 is free. Raises :class:`Unreachable` outside the workspace and
    :class:`NoSolution` when the branch has no solution at that pitch.
    """
    if not isinstance(branch, Branch):
        raise InvalidInput("branch", branch, "must be a rrrr_pin.family.Branch")
    point = reachable_xyz(target, links)
    phi = _pitch(pitch)
    q1, rho, z = _arm_plane(point, branch.shoulder, _q1_axis(seed))
    angles = _planar(rho, z - links.a1, phi, branch.sign, links)
    if angles is None:
        windows = _windows(rho, z - links.a1, links)
        raise NoSolution(
            f"target {list(point)} has no solution on branch {branch} at pitch "
            f"{math.degrees(phi):.6g} deg ({phi:.9g} rad); that branch exists for pitch in "
            f"{_format_windows(windows)}",
            target=point,
            pitch=phi,
        )
    return np.array((q1, *angles))


def solutions_at_pitch(target, pitch: float, links: LinkLengths, *, seed=None) -> dict[Branch, np.ndarray]:
    """The branches that exist at pitch ``pitch`` [rad], each with its q (4,) [rad]."""
    point = reachable_xyz(target, links)
    phi = _pitch(pitch)
    q1_axis = _q1_axis(seed)
    found = {}
    for branch in BRANCHES:
        q1, rho, z = _arm_plane(point, branch.shoulder, q1_axis)
        angles = _planar(rho, z - links.a1, phi, branch.sign, links)
        if angles is not None:
            found[branch] = np.array((q1, *angles))
    return found


def identify(q, links: LinkLengths) -> tuple[Branch, float]:
    """The branch and the pitch [rad] of a configuration ``q`` (4,) [rad].

    Front/back is the sign of the endpoint's radial coordinate in the arm plane
    (the configuration's q1 against atan2(y, x) of its endpoint); an endpoint on
    the base axis counts as front. The elbow follows the module's convention.
    """
    q = as_point(q, size=4, what="q")
    q2, q3 = float(q[1]), float(q[2])
    phi = wrap(q2 + q3 + float(q[3]))
    rho = links.a2 * math.cos(q2) + links.a3 * math.cos(q2 + q3) + links.a4 * math.cos(phi)
    shoulder = "back" if rho < -1e-12 * links.reach else "front"
    q3 = wrap(q3)
    up = q3 <= 0.0 if shoulder == "front" else q3 >= 0.0
    return Branch(shoulder, "up" if up else "down"), phi


# ----------------------------------------------------------------------------- batch kernels

_CHUNK = 1 << 14
_SIGNS = np.array([b.sign for b in BRANCHES])
_SHOULDER_SIGN = np.array([1.0 if b.shoulder == "front" else -1.0 for b in BRANCHES])


def _wrap_array(angle: np.ndarray) -> np.ndarray:
    out = np.arctan2(np.sin(angle), np.cos(angle))
    out[out == -np.pi] = np.pi
    return out


def _targets(targets, what: str = "targets") -> np.ndarray:
    points = as_vector(targets, size=3, what=what)
    if points.ndim != 2:
        raise InvalidInput(what, targets, f"must have shape (N, 3), got {points.shape}")
    return points


def _per_target(value, n: int, size: int | None, what: str) -> np.ndarray:
    """A scalar/(size,) value broadcast to (n,) or (n, size), validated finite."""
    if size is None:
        array = as_vector(np.reshape(np.asarray(value), (-1, 1)), size=1, what=what)[:, 0]
        if array.shape not in ((1,), (n,)):
            raise InvalidInput(what, value, f"must be a scalar or have shape ({n},), got {array.shape}")
        return np.broadcast_to(array, (n,))
    array = as_vector(value, size=size, what=what)
    if array.shape not in ((size,), (n, size)):
        raise InvalidInput(what, value, f"must have shape ({size},) or ({n}, {size}), got {array.shape}")
    return np.broadcast_to(array, (n, size))


def _reach_ok(rho2: np.ndarray, zz: np.ndarray, links: LinkLengths) -> np.ndarray:
    slack = RELATIVE_SLACK * links.reach
    d2 = rho2 + zz * zz
    return (d2 >= max(links.inner_radius - slack, 0.0) ** 2) & (d2 <= (links.reach + slack) ** 2)


def _batch_chunk(p, c, s, phi, q1_axis, links, out, valid):
    a2, a3, a4 = links.a2, links.a3, links.a4
    hi2, lo2, w2_max, w2_min = _constants(links)
    x, y, zz = p[:, 0], p[:, 1], p[:, 2] - links.a1
    rho2 = x * x + y * y
    rho = np.sqrt(rho2)
    ok = _reach_ok(rho2, zz, links)
    q1 = (np.arctan2(y, x), np.arctan2(-y, -x))
    axis = rho == 0.0
    if axis.any():
        for angle in q1:
            angle[axis] = q1_axis[axis]
    for shoulder, r in ((0, rho), (1, -rho)):
        wx = r - a4 * c
        wz = zz - a4 * s
        w2 = wx * wx + wz * wz
        inside = (w2 <= w2_max) & (w2 >= w2_min) & ok
        u = np.maximum(hi2 - w2, 0.0)
        v = np.maximum(w2 - lo2, 0.0)
        s3 = np.sqrt(u * v)
        s3 *= 1.0 / (2.0 * a2 * a3)
        c3 = v - u
        c3 *= 1.0 / (4.0 * a2 * a3)
        q3 = np.arctan2(s3, c3)
        k1, k2 = a2 + a3 * c3, a3 * s3
        l1, l2 = a3 + a2 * c3, a2 * s3
        e0, e1, f0, f1 = wz * k1, wx * k2, wx * k1, wz * k2  # q2 = atan2(e0 - sg e1, f0 + sg f1)
        c1, c2, d1, d2 = wx * l1, wz * l2, wx * l2, wz * l1
        r0, r1 = c * c1 + s * d2, s * d1 - c * c2  # q4 = atan2(i0 - sg i1, r0 + sg r1)
        i0, i1 = s * c1 - c * d2, s * c2 + c * d1
        zero = w2 == 0.0
        for b in (2 * shoulder, 2 * shoulder + 1):
            sg = _SIGNS[b]
            out[:, b, 0] = q1[shoulder]
            np.arctan2(e0 - sg * e1, f0 + sg * f1, out=out[:, b, 1])
            np.multiply(q3, sg, out=out[:, b, 2])
            np.arctan2(i0 - sg * i1, r0 + sg * r1, out=out[:, b, 3])
            if zero.any():
                fix = out[zero, b]
                fix[:, 3] = _wrap_array(np.broadcast_to(phi, zero.shape)[zero] - fix[:, 1] - fix[:, 2])
                out[zero, b] = fix
            valid[:, b] = inside
    out[out == -np.pi] = np.pi
    if not valid.all():
        out[~valid] = np.nan


def solve_at_pitch_batch(targets, pitch, links: LinkLengths, *, seeds=None) -> tuple[np.ndarray, np.ndarray]:
    """All four branches at a pitch for many targets, vectorised.

    Args:
        targets: (N, 3) [m].
        pitch: scalar or (N,) [rad].
        links: the link lengths [m].
        seeds: optional (4,) or (N, 4) [rad]; only q1 is used, on the base axis.

    Returns:
        ``(q, valid)``: q (N, 4, 4) [rad], axis 1 indexing :data:`BRANCHES` (NaN where
        a branch does not exist or the target is unreachable), valid (N, 4) bool.

    """
    points = _targets(targets)
    n = len(points)
    phi = _per_target(pitch, n, None, "pitch")
    q1_axis = np.zeros(n) if seeds is None else _wrap_array(_per_target(seeds, n, 4, "seeds")[:, 0])
    q = np.empty((n, 4, 4))
    valid = np.empty((n, 4), dtype=bool)
    scalar = phi.strides == (0,)
    for start in range(0, n, _CHUNK):
        part = slice(start, min(start + _CHUNK, n))
        angle = phi[part]
        if scalar:
            angle = float(phi[0])
            c, s = math.cos(angle), math.sin(angle)
        else:
            c, s = np.cos(angle), np.sin(angle)
        _batch_chunk(points[part], c, s, angle, q1_axis[part], links, q[part], valid[part])
    return q, valid
