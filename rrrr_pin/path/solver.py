"""Continuous Cartesian paths: targets along a line, circle, polyline, solved into a joint trajectory.

:func:`solve_path` applies a pitch policy. ``"smooth"`` (the default) optimises one pitch
profile over the whole path (:mod:`rrrr_pin.path.smooth`, assembled by
:mod:`rrrr_pin.path.smooth_path`). The point-by-point policies walk the targets in order;
each point is the member of the closed-form family (:mod:`rrrr_pin.ik.family`) on the
current branch nearest the previous solution (``"min-motion"``: a Gauss-Newton/secant
search over the pitch warm-started from the previous pitch, clamped to the branch's pitch
window) or at the held pitch (``"constant"``). The branch is kept unless keeping it would
make a joint jump larger than ``max_joint_step``; then the global
:func:`~rrrr_pin.ik.family.closest` decides (unless ``branch=`` holds it). Every place where
continuity breaks is reported as a :class:`PathBreak` (``"unreachable"``, ``"branch"``,
``"jump"``, ``"pitch"``, ``"singular"``), never hidden. :func:`cross_check`
(:mod:`rrrr_pin.path.check`) re-solves every point with the corrected Newton
(:func:`rrrr_pin.ik.newton.newton`) seeded from the previous point.

The joint step of a point is max_k |wrap(q_k - q_prev_k)| [rad] (the largest single
joint change); positions are metres, angles radians.
"""

from __future__ import annotations

import math

import numpy as np

from ..angles import TAU, difference, wrap
from ..checks import as_point, as_points, as_scalar
from ..errors import InvalidInput
from ..ik import family
from ..ik.family.branches import joints
from ..kinematics.planar import BRANCHES, ArmGeometry, Branch, base_solve, solve_pair, windows
from ..kinematics.workspace import workspace_of
from .limits import limit_breaks
from .result import (
    BREAK_KINDS,
    DEFAULT_MAX_JOINT_STEP,
    DEFAULT_PITCH_POLICY,
    PITCH_POLICIES,
    BreakKind,
    PathBreak,
    PathSolution,
    unreachable_break,
)

__all__ = ["solve_path"]


# ----------------------------------------------------------------------------- the local solver


def _fix(angle: float) -> float:
    return math.pi if angle == -math.pi else angle


def _member(arm: ArmGeometry, X: float, Z: float, phi: float, sign: float):
    """(t2, t3, t4, dt2, dt3) [rad, rad/rad] of the elbow of ``sign`` at pitch phi; dt* None at sin t3 ~ 0."""
    _, minus, plus, _ = solve_pair(arm, X, Z, phi)
    t2, t3, t4, d2, d3 = plus if sign > 0.0 else minus
    if abs(arm.a2 * arm.a3 * math.sin(t3)) < 1e-14 or not math.isfinite(d2):
        return t2, t3, t4, None, None
    return t2, t3, t4, d2, d3


def _local(arm: ArmGeometry, point, prev, branch, phi0: float, *, hold: bool):
    """Return (t, pitch, pitch_moved): the member of ``branch`` nearest ``prev``, from phi0 [rad].

    Planar angles (``t``, ``prev``; equal to the joint angles for the paper's arm). With
    ``hold``, the member at the feasible pitch nearest phi0 instead. None where the
    branch's shoulder cannot face the target.

    The pitch is phi = psi + side * t with t the offset into the window; where the two
    window pieces join (B = 0 or A = pi) t runs on across the join. The search is a
    safeguarded secant/Gauss-Newton on df/dt with a shrinking bracket (bisection when a
    step leaves it), so it converges to the local minimum the warm start descends into.
    """
    found = base_solve(arm, *point, branch.shoulder == "back", prev[0])
    if found is None:
        return None
    q1, rho, zz = found
    q1 = _fix(q1)
    psi, high, low = windows(arm, rho, zz)
    delta = difference(wrap(phi0), _fix(psi))
    side, t = (1.0 if delta >= 0.0 else -1.0), abs(delta)
    sign = branch.sign
    if hold:
        t_held = min(max(t, low), high)
        q2, q3, q4, _, _ = _member(arm, rho, zz, psi + side * t_held, sign)
        phi = wrap(psi + side * t_held)
        return (q1, _fix(q2), _fix(q3), _fix(q4)), phi, t_held != t
    eps = 1e-14 * (high - low)
    bl = -high if low == 0.0 else low + eps
    bh = TAU - low if high == math.pi else high - eps
    if low == 0.0 and high == math.pi:
        bl, bh = t - math.pi, t + math.pi
    t = min(max(t, bl), bh)
    p2, p3, p4 = prev[1], prev[2], prev[3]
    t_old = g_old = None
    for _ in range(60):
        q2, q3, q4, d2, d3 = _member(arm, rho, zz, psi + side * t, sign)
        if d2 is None:  # numerically on a window end
            break
        e2, e3, e4 = difference(q2, p2), difference(q3, p3), difference(_fix(q4), p4)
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
    phi = wrap(psi + side * t)
    return (q1, _fix(q2), _fix(q3), _fix(q4)), phi, False


def _step(q, prev) -> float:
    return max(abs(difference(a, b)) for a, b in zip(q, prev, strict=False))


def _held_candidates(arm, point, prev, phi):
    """Each branch at its pitch nearest ``phi`` (for a jump under the constant policy)."""
    out = []
    for branch in BRANCHES:
        found = _local(arm, point, prev, branch, phi, hold=True)
        if found is not None:
            out.append((_step(found[0], prev), found[0], branch, found[1]))
    return min(out, key=lambda c: c[0])



def _first(arm, point, seed, policy, pitch, only=None):
    """Return the first point's (q, branch, pitch, pitch_moved): the member nearest the guess.

    At ``pitch`` [rad] when one is held (or at the pitch nearest it when none exists there);
    on the branch ``only`` when given (from the guess's pitch, or the held one).
    """
    if only is not None:
        hold = policy == "constant"
        phi0 = pitch if hold and pitch is not None else seed[1] + seed[2] + seed[3]
        found = _local(arm, point, seed, only, phi0, hold=hold)
        if found is not None:  # the pitch moved only if one was given to hold
            return found[0], only, found[1], found[2] and pitch is not None
    if policy == "constant" and pitch is not None:
        _, q, branch, pitch_now = _held_candidates(arm, point, seed, pitch)
        return q, branch, pitch_now, abs(difference(pitch_now, pitch)) > 1e-12
    return _nearest(arm, point, seed)


def _planar(arm: ArmGeometry, q) -> tuple[float, ...]:
    """Planar angles [rad] of joint angles q, wrapped to (-pi, pi] (the paper's arm: q itself)."""
    return tuple(q) if arm.identity_joints else tuple(wrap(v) for v in arm.planar_angles(q))


def _nearest(arm: ArmGeometry, point, prev_t):
    """(t, branch, pitch, False): the global family member nearest the planar angles ``prev_t``."""
    best = family.closest(point, joints(arm, *prev_t), arm)
    return _planar(arm, [float(v) for v in best.q]), best.branch, best.pitch, False


def solve_path(targets, arm, *, seed=None, pitch_policy: str = DEFAULT_PITCH_POLICY,
               pitch: float | None = None, max_joint_step: float = DEFAULT_MAX_JOINT_STEP,
               branch: Branch | None = None, limits=None) -> PathSolution:
    """Solve the targets (N, 3) [m] in order into a joint trajectory.

    Args:
        targets: (N >= 1, 3) [m].
        arm: the arm: an ArmGeometry, or the paper's LinkLengths [m].
        seed: guess (4,) [rad] for the first point (default: the paper's guess).
        pitch_policy: ``"smooth"`` (the default: one pitch profile optimised over the whole
            path, away from the straight/folded elbow, :mod:`rrrr_pin.path.smooth`; a
            passage the path forces through a singularity is a ``"singular"`` break),
            ``"min-motion"`` (each point the member nearest the previous one) or
            ``"constant"`` (hold the pitch q2 + q3 + q4; where the branch cannot reach the
            target at that pitch, the nearest pitch it can, with a ``"pitch"`` break).
        pitch: the pitch [rad] held by ``"constant"`` (default: the first point's).
        max_joint_step: a joint step above this [rad] is a ``"jump"`` break, and makes the
            solver look on the other branches (a ``"branch"`` break if one is nearer).
        branch: a :class:`~rrrr_pin.kinematics.planar.Branch` to keep the whole path on
            (default: any; where keeping it moves a joint too far, a ``"jump"`` break).
        limits: a :class:`~rrrr_pin.path.limits.PathLimits` of this arm (its base frame; ``seed``
            then in its joints): every point inside its joint limits, the first the in-limit
            member nearest the guess; where the path cannot go on inside them, a ``"limit"`` break
            (None: no limits).

    Unreachable points get NaN rows and one ``"unreachable"`` break per run; the next
    solved point continues from the last solved one.

    """
    from ..paper.tables import PAPER_GUESS

    arm = family.arm_of(arm)
    points = as_points(targets)
    if len(points) < 1:
        raise InvalidInput("targets", points.shape, "must have shape (N, 3) with N >= 1")
    if pitch_policy not in PITCH_POLICIES:
        raise InvalidInput("pitch policy", pitch_policy, f"is not one of {', '.join(PITCH_POLICIES)}")
    seed = as_point(PAPER_GUESS if seed is None else seed, size=4, what="seed").astype(float)
    if pitch is not None:
        pitch = wrap(as_scalar(pitch, what="pitch"))
    threshold = as_scalar(max_joint_step, what="max joint step")
    if threshold <= 0.0:
        raise InvalidInput("max joint step", max_joint_step, "must be > 0 rad")
    if branch is not None and not isinstance(branch, Branch):
        raise InvalidInput("branch", branch, "must be a Branch (shoulder front|back, elbow up|down)")
    hold = pitch_policy == "constant"
    workspace = workspace_of(arm)
    if pitch_policy == "smooth":
        from .smooth_path import solve_smooth

        return solve_smooth(points, arm, seed=seed, seed_t=_planar(arm, [wrap(v) for v in seed.tolist()]),
                            workspace=workspace, max_joint_step=threshold, branch=branch, limits=limits)
    n = len(points)
    q_out, pitch_out, step_out = np.full((n, 4), np.nan), np.full(n, np.nan), np.full(n, np.nan)
    branches: list = [None] * n
    breaks: list[PathBreak] = []
    only, prev, branch = branch, None, None
    phi = phi_prev = 0.0
    gap = None  # start of the current unreachable run
    held_ok, solved = True, 0
    seed_t = _planar(arm, [wrap(v) for v in seed.tolist()])
    kept, cut, prev4, given = np.ones(n, dtype=bool), {}, seed, pitch is not None
    for i, point in enumerate(points.tolist()):
        if not workspace.contains(*point):
            gap = i if gap is None else gap
            continue
        if gap is not None:
            breaks.append(unreachable_break(workspace, points, gap, i - 1))
            gap = None
        mark, before = len(breaks), branch  # the breaks so far, the previous point's branch
        if prev is None:
            q, branch, phi, moved = _first(arm, point, seed_t, pitch_policy, pitch, only)
            pitch = phi if hold and pitch is None else pitch
            step = 0.0
        else:
            guess = pitch if hold else (phi + difference(phi, phi_prev) if solved > 1 else phi)
            found = _local(arm, point, prev, branch, guess, hold=hold)
            q, phi_new, moved = found if found is not None else (prev, phi, False)
            step = _step(q, prev) if found is not None else math.inf
            if step > threshold and only is not None:
                breaks.append(PathBreak(i, BreakKind.JUMP, f"point {i}: a joint moves "
                                        f"{math.degrees(step):.4g} deg, over the "
                                        f"{math.degrees(threshold):.4g} deg threshold (kept on branch {only})"))
            if step > threshold and only is None:
                if hold:
                    alt_step, alt_q, alt_branch, alt_phi = _held_candidates(arm, point, prev, pitch)
                else:
                    alt_q, alt_branch, alt_phi, _ = _nearest(arm, point, prev)
                    alt_step = _step(alt_q, prev)
                if alt_step < step - 1e-12:
                    if alt_branch != branch:
                        breaks.append(PathBreak(i, BreakKind.BRANCH, f"point {i}: branch {branch} -> {alt_branch} "
                                                f"(staying would move a joint {math.degrees(step):.4g} deg, "
                                                f"switching {math.degrees(alt_step):.4g} deg)"))
                    q, branch, phi_new, step = alt_q, alt_branch, alt_phi, alt_step
                    moved = hold and abs(difference(phi_new, pitch)) > 1e-12
                if step > threshold:
                    breaks.append(PathBreak(i, BreakKind.JUMP, f"point {i}: a joint moves "
                                            f"{math.degrees(step):.4g} deg, over the "
                                            f"{math.degrees(threshold):.4g} deg threshold"))
            phi_prev, phi = phi, phi_new
        if limits is not None:
            done = limits.settle(point, joints(arm, *q), branch, phi, prev4,
                                 threshold if prev is not None else math.inf, only=only, hold=hold)
            if done.q is None:  # no in-limit member: the point is unsolved, the walk goes on from the last one
                kept[i], cut[i] = False, done.joint
                continue
            if done.joint is not None:
                cut[i] = done.joint
            if done.changed:  # the policy's breaks here were about the configuration replaced
                del breaks[mark:]
                if prev is not None and done.branch != before:
                    breaks.append(PathBreak(i, BreakKind.BRANCH, f"point {i}: branch {before} -> {done.branch} "
                                            "(inside the joint limits)"))
                if prev is not None and done.step > threshold:
                    breaks.append(PathBreak(i, BreakKind.JUMP, f"point {i}: a joint moves "
                                            f"{math.degrees(done.step):.4g} deg, over the "
                                            f"{math.degrees(threshold):.4g} deg threshold (inside the joint limits)"))
                moved = hold and abs(difference(done.pitch, pitch)) > 1e-12
            q, branch, phi, prev4 = _planar(arm, done.q), done.branch, done.pitch, done.q
            if prev is None and hold and not given:  # the first point's pitch, held: the one inside the limits
                pitch, moved = phi, False
            step = done.step if prev is not None else 0.0
        if hold and moved and held_ok:
            breaks.append(PathBreak(i, BreakKind.PITCH, f"point {i}: the pitch {math.degrees(pitch):.6g} deg "
                                    f"cannot be held on branch {branch}; using {math.degrees(phi):.6g} deg"))
        held_ok = not moved
        q_out[i] = joints(arm, *q) if limits is None else prev4
        pitch_out[i], step_out[i], branches[i] = phi, step, branch
        prev, solved = q, solved + 1
    if gap is not None:
        breaks.append(unreachable_break(workspace, points, gap, n - 1))
    breaks += limit_breaks(cut, kept)
    breaks.sort(key=lambda b: (b.index, BREAK_KINDS.index(b.kind)))
    return PathSolution(points, q_out, tuple(branches), pitch_out, step_out, tuple(breaks), pitch_policy,
                        pitch if hold else None, seed, only)
