"""Continuous Cartesian paths: targets along a line, circle, polyline, solved point by point.

:func:`solve_path` walks the targets in order; each point is the member of the
closed-form family (:mod:`rrrr_pin.family`) on the current branch nearest the previous
solution (``"min-motion"``: a Gauss-Newton/secant search over the pitch warm-started
from the previous pitch, clamped to the branch's pitch window) or at the held pitch
(``"constant"``). The branch is kept unless keeping it would make a joint jump larger
than ``max_joint_step``; then the global :func:`~rrrr_pin.family.closest` decides.
Every place where continuity breaks is reported as a :class:`PathBreak`
(``"unreachable"``, ``"branch"``, ``"jump"``, ``"pitch"``), never hidden.
:func:`cross_check` (:mod:`rrrr_pin.path_check`) re-solves every point with the
corrected Newton (:func:`rrrr_pin.newton.newton`) seeded from the previous point.

The joint step of a point is max_k |wrap(q_k - q_prev_k)| [rad] (the largest single
joint change); positions are metres, angles radians.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..checks import as_vector
from ..errors import InvalidInput
from ..ik import family
from ..ik.family.branches import _fix
from ..kinematics.dh import LinkLengths
from ..kinematics.workspace import RELATIVE_SLACK

__all__ = [
    "PITCH_POLICIES",
    "BREAK_KINDS",
    "DEFAULT_MAX_JOINT_STEP",
    "PathBreak",
    "PathSolution",
    "solve_path",
]

PITCH_POLICIES = ("min-motion", "constant")
BREAK_KINDS = ("unreachable", "branch", "jump", "pitch", "cross-check")
DEFAULT_MAX_JOINT_STEP = math.radians(10.0)
"""Default threshold [rad] above which a joint step is reported as a ``"jump"``."""
_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class PathBreak:
    """A place where the trajectory is not continuous.

    Point ``index``, ``kind`` (one of :data:`BREAK_KINDS`) and a one-line ``message``;
    ``last_index`` is the last point of an unreachable run (else None).
    """

    index: int
    kind: str
    message: str
    last_index: int | None = None


@dataclass(frozen=True)
class PathSolution:
    """The joint trajectory of a path.

    Attributes:
        targets: (N, 3) [m].
        q: (N, 4) [rad], each angle in (-pi, pi]; NaN rows at unreachable points.
        branch: N entries, the :class:`~rrrr_pin.family.Branch` of each point (None: unreachable).
        pitch: (N,) [rad], q2 + q3 + q4 wrapped (NaN: unreachable).
        joint_step: (N,) [rad], max |wrap(q_i - q_prev)| over the joints from the previous
            solved point (0 for the first solved point, NaN at unreachable points).
        breaks: the continuity breaks, in index order.
        policy: the pitch policy; held_pitch: the pitch [rad] held by ``"constant"`` (else None).
        seed: the guess (4,) [rad] the first point was solved from.

    """

    targets: np.ndarray
    q: np.ndarray
    branch: tuple
    pitch: np.ndarray
    joint_step: np.ndarray
    breaks: tuple[PathBreak, ...]
    policy: str
    held_pitch: float | None
    seed: np.ndarray

    @property
    def reachable(self) -> np.ndarray:
        """(N,) bool: the points that were solved."""
        return ~np.isnan(self.q[:, 0])

    @property
    def max_joint_step(self) -> float:
        """The largest joint step [rad] along the path."""
        steps = self.joint_step[self.reachable]
        return float(steps.max()) if steps.size else 0.0


# ----------------------------------------------------------------------------- the local solver


class _Arm:
    """Link constants and the scalar family evaluation used in the per-point loop."""

    def __init__(self, links: LinkLengths) -> None:
        self.links = links
        a2, a3, _a4 = self.a2, self.a3, self.a4 = links.a2, links.a3, links.a4
        self.a1 = links.a1
        self.hi, self.lo = a2 + a3, abs(a2 - a3)
        self.hi2, self.lo2 = self.hi**2, self.lo**2
        slack = RELATIVE_SLACK * links.reach
        self.d2_min = max(links.inner_radius - slack, 0.0) ** 2
        self.d2_max = (links.reach + slack) ** 2

    def window(self, rho: float, zz: float) -> tuple[float, float, float]:
        """(psi, A, B) [rad]: the branch exists for B <= |wrap(phi - psi)| <= A."""
        a4, hi, lo = self.a4, self.hi, self.lo
        d = math.sqrt(rho * rho + zz * zz)
        psi = math.atan2(zz, rho)
        if d == 0.0:
            return psi, math.pi, 0.0
        outer = min(max((hi - d + a4) * (hi + d - a4) / (4.0 * a4 * d), 0.0), 1.0)
        inner = min(max((lo - d + a4) * (lo + d - a4) / (4.0 * a4 * d), 0.0), 1.0)
        return psi, 2.0 * math.asin(math.sqrt(outer)), 2.0 * math.asin(math.sqrt(inner))

    def member(self, rho: float, zz: float, phi: float, sign: float):
        """(q2, q3, q4, dq2, dq3) [rad, rad/rad] at pitch phi; dq* = d q* / d phi (None at s3 = 0)."""
        a2, a3, a4 = self.a2, self.a3, self.a4
        c, s = math.cos(phi), math.sin(phi)
        wx, wz = rho - a4 * c, zz - a4 * s
        w2 = wx * wx + wz * wz
        u, v = max(self.hi2 - w2, 0.0), max(w2 - self.lo2, 0.0)
        c3 = (v - u) / (4.0 * a2 * a3)
        s3 = sign * math.sqrt(u * v) / (2.0 * a2 * a3)
        q3 = math.atan2(s3, c3)
        k1, k2 = a2 + a3 * c3, a3 * s3
        q2 = math.atan2(wz * k1 - wx * k2, wx * k1 + wz * k2)
        q4 = phi - q2 - q3
        q4 = q4 - _TWO_PI if q4 > math.pi else (q4 + _TWO_PI if q4 <= -math.pi else q4)
        q4 = q4 - _TWO_PI if q4 > math.pi else (q4 + _TWO_PI if q4 <= -math.pi else q4)
        det = a2 * a3 * s3
        if abs(det) < 1e-14:
            return q2, q3, q4, None, None
        return q2, q3, q4, a4 * a3 * math.sin(q4) / det, -a4 * (wx * s - wz * c) / det


def _diff(a: float, b: float) -> float:
    """wrap(a - b) for a, b in (-pi, pi] [rad]."""
    d = a - b
    return d - _TWO_PI if d > math.pi else (d + _TWO_PI if d <= -math.pi else d)


def _plane(point, shoulder: float, q1_prev: float):
    x, y = float(point[0]), float(point[1])
    rho = math.sqrt(x * x + y * y)
    if rho == 0.0:
        return q1_prev, 0.0
    return _fix(math.atan2(shoulder * y, shoulder * x)), shoulder * rho


def _local(arm: _Arm, point, prev, branch: family.Branch, phi0: float, *, hold: bool):
    """Return (q, pitch, pitch_moved): the member of ``branch`` nearest ``prev``, from phi0 [rad].

    With ``hold``, the member at the feasible pitch nearest phi0 instead.

    The pitch is phi = psi + side * t with t the offset into the window; where the two
    window pieces join (B = 0 or A = pi) t runs on across the join. The search is a
    safeguarded secant/Gauss-Newton on df/dt with a shrinking bracket (bisection when a
    step leaves it), so it converges to the local minimum the warm start descends into.
    """
    shoulder = 1.0 if branch.shoulder == "front" else -1.0
    q1, rho = _plane(point, shoulder, prev[0])
    zz = float(point[2]) - arm.a1
    psi, high, low = arm.window(rho, zz)
    delta = _diff(family.wrap(phi0), _fix(psi))
    side, t = (1.0 if delta >= 0.0 else -1.0), abs(delta)
    sign = branch.sign
    if hold:
        t_held = min(max(t, low), high)
        q2, q3, q4, _, _ = arm.member(rho, zz, psi + side * t_held, sign)
        phi = family.wrap(psi + side * t_held)
        return (q1, _fix(q2), _fix(q3), _fix(q4)), phi, t_held != t
    eps = 1e-14 * (high - low)
    bl = -high if low == 0.0 else low + eps
    bh = _TWO_PI - low if high == math.pi else high - eps
    if low == 0.0 and high == math.pi:
        bl, bh = t - math.pi, t + math.pi
    t = min(max(t, bl), bh)
    p2, p3, p4 = prev[1], prev[2], prev[3]
    t_old = g_old = None
    for _ in range(60):
        q2, q3, q4, d2, d3 = arm.member(rho, zz, psi + side * t, sign)
        if d2 is None:  # numerically on a window end
            break
        e2, e3, e4 = _diff(q2, p2), _diff(q3, p3), _diff(q4, p4)
        d4 = 1.0 - d2 - d3
        g = side * (e2 * d2 + e3 * d3 + e4 * d4)  # (1/2) df/dt
        if g > 0.0:
            bh = t
        elif g < 0.0:
            bl = t
        else:
            break
        if t_old is not None and (g - g_old) * (t - t_old) > 0.0:
            t_new = t - g * (t - t_old) / (g - g_old)  # secant, where the slope says convex
        else:
            t_new = t - g / (d2 * d2 + d3 * d3 + d4 * d4)  # Gauss-Newton
        if not bl < t_new < bh:
            t_new = 0.5 * (bl + bh)
        t_old, g_old = t, g
        if abs(t_new - t) < 1e-13 or bh - bl < 1e-13:
            break
        t = t_new
    phi = family.wrap(psi + side * t)
    return (q1, _fix(q2), _fix(q3), _fix(q4)), phi, False


def _step(q, prev) -> float:
    return max(abs(_diff(a, b)) for a, b in zip(q, prev, strict=False))


def _held_candidates(arm, point, prev, phi):
    """Each branch at its pitch nearest ``phi`` (for a jump under the constant policy)."""
    out = []
    for branch in family.BRANCHES:
        q, pitch, _ = _local(arm, point, prev, branch, phi, hold=True)
        out.append((_step(q, prev), q, branch, pitch))
    return min(out, key=lambda c: c[0])



def _first(arm, point, seed, policy, pitch):
    """Return the first point's (q, branch, pitch, pitch_moved): the member nearest the guess.

    At ``pitch`` [rad] when one is held (or at the pitch nearest it when none exists there).
    """
    if policy == "constant" and pitch is not None:
        _, q, branch, pitch_now = _held_candidates(arm, point, seed, pitch)
        return q, branch, pitch_now, abs(_diff(pitch_now, pitch)) > 1e-12
    best = family.closest(point, seed, arm.links)
    return tuple(float(v) for v in best.q), best.branch, best.pitch, False


def _unreachable_break(arm, targets, start, stop) -> PathBreak:
    x, y, z = targets[start]
    distance = math.sqrt(x * x + y * y + (z - arm.a1) ** 2)
    count = stop - start + 1
    return PathBreak(start, "unreachable",
                     f"point {start} target {[float(x), float(y), float(z)]} is out of reach (distance "
                     f"{distance:.6g} m from the shoulder, reachable [{arm.links.inner_radius:.6g}, "
                     f"{arm.links.reach:.6g}] m); {count} point(s) {start}..{stop} unsolved", stop)


def solve_path(targets, links: LinkLengths, *, seed=None, pitch_policy: str = "min-motion",
               pitch: float | None = None, max_joint_step: float = DEFAULT_MAX_JOINT_STEP) -> PathSolution:
    """Solve the targets (N, 3) [m] in order into a joint trajectory.

    Args:
        targets: (N >= 1, 3) [m].
        links: the arm's link lengths [m].
        seed: guess (4,) [rad] for the first point (default: the paper's guess).
        pitch_policy: ``"min-motion"`` (each point the member nearest the previous one) or
            ``"constant"`` (hold the pitch q2 + q3 + q4; where the branch cannot reach the
            target at that pitch, the nearest pitch it can, with a ``"pitch"`` break).
        pitch: the pitch [rad] held by ``"constant"`` (default: the first point's).
        max_joint_step: a joint step above this [rad] is a ``"jump"`` break, and makes the
            solver look on the other branches (a ``"branch"`` break if one is nearer).

    Unreachable points get NaN rows and one ``"unreachable"`` break per run; the next
    solved point continues from the last solved one.

    """
    from ..paper.tables import PAPER_GUESS

    points = as_vector(targets, size=3, what="targets")
    if points.ndim != 2 or len(points) < 1:
        raise InvalidInput("targets", points.shape, "must have shape (N, 3) with N >= 1")
    if pitch_policy not in PITCH_POLICIES:
        raise InvalidInput("pitch policy", pitch_policy, f"is not one of {', '.join(PITCH_POLICIES)}")
    seed = as_vector(PAPER_GUESS if seed is None else seed, size=4, what="seed").astype(float)
    if seed.shape != (4,):
        raise InvalidInput("seed", seed.tolist(), "must be one vector of 4 angles [rad]")
    if pitch is not None:
        pitch = family.wrap(float(as_vector([pitch], size=1, what="pitch")[0]))
    threshold = float(as_vector([max_joint_step], size=1, what="max joint step")[0])
    if threshold <= 0.0:
        raise InvalidInput("max joint step", max_joint_step, "must be > 0 rad")
    arm, hold = _Arm(links), pitch_policy == "constant"
    n = len(points)
    q_out, pitch_out, step_out = np.full((n, 4), np.nan), np.full(n, np.nan), np.full(n, np.nan)
    branches: list = [None] * n
    breaks: list[PathBreak] = []
    prev = branch = None
    phi = phi_prev = 0.0
    gap = None  # start of the current unreachable run
    held_ok, solved = True, 0
    d2_min, d2_max, a1 = arm.d2_min, arm.d2_max, arm.a1
    for i, point in enumerate(points.tolist()):
        x, y, z = point
        d2 = x * x + y * y + (z - a1) ** 2
        if not d2_min <= d2 <= d2_max:
            gap = i if gap is None else gap
            continue
        if gap is not None:
            breaks.append(_unreachable_break(arm, points, gap, i - 1))
            gap = None
        if prev is None:
            q, branch, phi, moved = _first(arm, point, seed, pitch_policy, pitch)
            pitch = phi if hold and pitch is None else pitch
            step = 0.0
        else:
            guess = pitch if hold else (phi + _diff(phi, phi_prev) if solved > 1 else phi)
            q, phi_new, moved = _local(arm, point, prev, branch, guess, hold=hold)
            step = _step(q, prev)
            if step > threshold:
                if hold:
                    alt_step, alt_q, alt_branch, alt_phi = _held_candidates(arm, point, prev, pitch)
                else:
                    best = family.closest(point, prev, links)
                    alt_q, alt_branch, alt_phi = tuple(float(v) for v in best.q), best.branch, best.pitch
                    alt_step = _step(alt_q, prev)
                if alt_step < step - 1e-12:
                    if alt_branch != branch:
                        breaks.append(PathBreak(i, "branch", f"point {i}: branch {branch} -> {alt_branch} "
                                                f"(staying would move a joint {math.degrees(step):.4g} deg, "
                                                f"switching {math.degrees(alt_step):.4g} deg)"))
                    q, branch, phi_new, step = alt_q, alt_branch, alt_phi, alt_step
                    moved = hold and abs(_diff(phi_new, pitch)) > 1e-12
                if step > threshold:
                    breaks.append(PathBreak(i, "jump", f"point {i}: a joint moves "
                                            f"{math.degrees(step):.4g} deg, over the "
                                            f"{math.degrees(threshold):.4g} deg threshold"))
            phi_prev, phi = phi, phi_new
        if hold and moved and held_ok:
            breaks.append(PathBreak(i, "pitch", f"point {i}: the pitch {math.degrees(pitch):.6g} deg cannot "
                                    f"be held on branch {branch}; using {math.degrees(phi):.6g} deg"))
        held_ok = not moved
        q_out[i], pitch_out[i], step_out[i], branches[i] = q, phi, step, branch
        prev, solved = q, solved + 1
    if gap is not None:
        breaks.append(_unreachable_break(arm, points, gap, n - 1))
    breaks.sort(key=lambda b: (b.index, BREAK_KINDS.index(b.kind)))
    return PathSolution(points, q_out, tuple(branches), pitch_out, step_out, tuple(breaks), pitch_policy,
                        pitch if hold else None, seed)


