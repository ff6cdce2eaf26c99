"""Validation of an IK answer against the closed-form family.

Every configuration q of the RRRR arm that reaches P lies on the closed-form family:
it has a branch (shoulder front/back, elbow up/down) and a pitch phi = q2+q3+q4.
:func:`validate` identifies both, solves the closed form at that branch and pitch,
and checks that it gives the same q (wrapped, to ``q_tol`` rad) and that FK(q)
reproduces the target (to ``p_tol`` m).

An iterative answer misses the target by its residual e (up to 1e-10 m); near a
singularity that residual can move the joints by more than 1e-9 rad. So the
comparison is made after the first-order correction q + pinv(J) e (which is
reported as ``correction``): what is checked is that q is the family member at its
branch and pitch up to what its own residual accounts for.
"""

from __future__ import annotations

import math

import numpy as np

from ...angles import distance, reduce_in_place, wrap, wrap_array
from ...checks import as_point
from ...errors import NoSolution
from ...kinematics.planar import BRANCHES, ArmGeometry, base_solve, solve_pair
from ..result import Validation
from .branches import arm_of, identify, joints, member_at_pitch, solve_at_pitch_batch
from .search import closest

__all__ = ["validate", "validate_checked", "certify_batch", "angle_distance"]


def angle_distance(a, b) -> np.ndarray:
    """Element-wise wrapped difference a - b in (-pi, pi] [rad] (:func:`rrrr_pin.angles.wrap_array`)."""
    return wrap_array(np.asarray(a, dtype=float) - np.asarray(b, dtype=float))


SINGULAR = 1e-3
"""A configuration whose smallest Jacobian singular value is below SINGULAR * reach [m/rad] is singular."""


MAX_CORRECTION = 1e-6
"""rad: a first-order residual correction larger than this is not applied (q is near-singular)."""

ELBOW = 1e-4
"""|sin q3| below which the elbow counts as straight or folded (a pitch-window end)."""


def _q1_allowance(x: float, y: float, error: float, reach: float) -> float:
    """How far [rad] q1 is left free by a residual ``error`` [m] for a target at (x, y) [m] about the base axis.

    The endpoint is within |e| of the target, so at a distance r +- |e| from the axis: the
    angle between the two about the axis is at most 2 asin(|e| / (r - |e|)) (pi within 2|e|).
    """
    r = math.hypot(x, y)
    slack = error + 1e-15 * reach
    return math.pi if r <= 2.0 * slack else 2.0 * math.asin(min(1.0, slack / (r - slack)))


def _difference(q, closed, target, arm, error: float) -> float:
    """max |wrap(q - closed)| over the joints, q1 measured against its own allowance.

    q1 turns the endpoint about the base axis, at the distance r of the target from it:
    a residual e leaves q1 free by up to 2 asin(e / (r - e)), all of it within 2e of the axis.
    """
    if closed is None:
        return math.inf
    diff = np.abs(angle_distance(q, closed))
    diff[0] = max(0.0, diff[0] - _q1_allowance(target[0], target[1], error, arm.reach))
    return float(np.max(diff))



def _certify(arm, q: list[float], target: list[float], q_tol: float, p_tol: float) -> Validation | None:
    """The regular case of :func:`validate` in plain floats: its verdict where it passes, else None.

    The same test (the residual's first-order correction by the minimum-norm step, then the
    family member at the corrected branch and pitch from the one planar kernel,
    :func:`~rrrr_pin.kinematics.planar.base_solve` and
    :func:`~rrrr_pin.kinematics.planar.solve_pair`), computed without numpy and with one
    atan2 per wrapped angle, for the common case; anything it cannot certify (a miss, an
    ill-conditioned Jacobian, no member at that pitch) goes to the full check.
    """
    a2, a3, a4 = arm.a2, arm.a3, arm.a4
    t1, t2, t3, t4 = q if arm.identity_joints else arm.planar_angles(q)
    tx, ty, tz = target
    t23 = t2 + t3
    phi = t23 + t4
    c2, s2, c23, s23, c4, s4 = math.cos(t2), math.sin(t2), math.cos(t23), math.sin(t23), math.cos(phi), math.sin(phi)
    a4c, a4s = a4 * c4, a4 * s4
    d3r, d3h = a3 * s23 + a4s, a3 * c23 + a4c  # the links from the elbow: -dr/dt3, dh/dt3
    d2r, d2h = a2 * s2 + d3r, a2 * c2 + d3h
    r = arm.r0 + a2 * c2 + a3 * c23 + a4c
    h = arm.h0 + a2 * s2 + a3 * s23 + a4s
    c1, s1, lat = math.cos(t1), math.sin(t1), arm.lateral
    ex, ey, ez = tx - (c1 * r - s1 * lat), ty - (s1 * r + c1 * lat), tz - h
    error2 = ex * ex + ey * ey + ez * ez
    reach = arm.reach
    bound = p_tol * (reach if reach > 1.0 else 1.0)
    if not error2 <= bound * bound:
        return None
    error = math.sqrt(error2)
    # J in the arm's frame (radial, tangential, vertical) x (t1..t4); JJ^T is 3x3 with one zero.
    er, et = c1 * ex + s1 * ey, -s1 * ex + c1 * ey
    m00 = lat * lat + d2r * d2r + d3r * d3r + a4s * a4s
    m01, m11 = -lat * r, r * r
    m02 = -(d2r * d2h + d3r * d3h + a4s * a4c)
    m22 = d2h * d2h + d3h * d3h + a4c * a4c
    m0011, m0022, m1122 = m00 * m11, m00 * m22, m11 * m22
    det = m0011 * m22 - m01 * m01 * m22 - m02 * m02 * m11
    if not det > 1e-9 * m0011 * m22:  # near-singular: the full check decides
        return None
    inv = 1.0 / det
    m0122, m0211, m0102 = m01 * m22, m02 * m11, m01 * m02
    y0 = (m1122 * er - m0122 * et - m0211 * ez) * inv
    y1 = (-m0122 * er + (m0022 - m02 * m02) * et + m0102 * ez) * inv
    y2 = (-m0211 * er + m0102 * et + (m0011 - m01 * m01) * ez) * inv
    u0, u1, u2, u3 = -lat * y0 + r * y1, d2h * y2 - d2r * y0, d3h * y2 - d3r * y0, a4c * y2 - a4s * y0
    size = math.sqrt(u0 * u0 + u1 * u1 + u2 * u2 + u3 * u3)
    if size > MAX_CORRECTION:
        return None
    t1, t2, t3, t4 = t1 + u0, t2 + u1, t3 + u2, t4 + u3
    pi, sin, cos, atan2 = math.pi, math.sin, math.cos, math.atan2
    pitch = t2 + t3 + t4
    pitch = atan2(sin(pitch), cos(pitch))  # wrap(), inlined (the hot path)
    if pitch == -pi:
        pitch = pi
    radial = arm.r0 + a2 * cos(t2) + a3 * cos(t2 + t3) + a4 * cos(pitch)
    back = radial < -1e-12 * reach
    w3 = atan2(sin(t3), cos(t3))  # wrap(t3), inlined
    if w3 == -pi:
        w3 = pi
    up = w3 >= 0.0 if back else w3 <= 0.0
    branch = BRANCHES[(2 if back else 0) + (0 if up else 1)]
    plane = base_solve(arm, tx, ty, tz, back, t1 if tx or ty else wrap(t1))  # t1_axis: read on the axis only
    if plane is None:
        return None
    inside, minus, plus, _ = solve_pair(arm, plane[1], plane[2], pitch)
    if not inside:
        return None
    k1 = plane[0]
    k2, k3, k4 = (plus if back == up else minus)[:3]  # branch.sign > 0: front/down, back/up
    # |wrap(t - k)|: |t - k| itself where that is at most pi (the common case), else reduced.
    g1, g2, g3, g4 = abs(t1 - k1), abs(t2 - k2), abs(t3 - k3), abs(t4 - k4)
    if g1 > pi:
        g1 = distance(t1, k1)
    if g2 > pi:
        g2 = distance(t2, k2)
    if g3 > pi:
        g3 = distance(t3, k3)
    if g4 > pi:
        g4 = distance(t4, k4)
    if g1 > q_tol:  # q1 is held only to what the residual fixes (near the base axis)
        g1 = max(0.0, g1 - _q1_allowance(tx, ty, error, reach))
    worst = max(g1, g2, g3, g4)
    if worst > q_tol:
        return None
    if arm.identity_joints:  # atan2 outputs in [-pi, pi]: -pi is written pi, as joints() does
        closed = np.array((pi if k1 == -pi else k1, pi if k2 == -pi else k2, pi if k3 == -pi else k3,
                           pi if k4 == -pi else k4))
    else:
        closed = np.array(joints(arm, k1, k2, k3, k4))
    return Validation.trusted(ok=True, branch=branch, pitch=pitch, q_closed_form=closed, joint_difference=worst,
                              position_error=error, correction=size, singular=False, joint_tolerance=q_tol)


def validate(q, target, arm, *, q_tol: float = 1e-9, p_tol: float = 1e-9) -> Validation:
    """Check the answer ``q`` [rad] for ``target`` [m] against the closed-form family.

    Regular configurations: q, after the first-order correction of its residual, must
    equal the family member at its branch and pitch to ``q_tol`` [rad], and FK(q) must
    be within ``p_tol`` * max(1, reach) [m] of the target.

    Singular configurations (the outer and inner workspace boundaries, a straight or
    folded elbow, |sin q3| < ELBOW): there a residual e moves the joints by about
    sqrt(|e| / reach), and even the closed form is only that exact in floating point, so
    q must instead be within ``q_tol + 10 sqrt((|e| + 1e-15 reach) / a_min)`` (a_min the shortest
    of a2, a3, a4) of the
    nearest family member on its branch; the verdict says ``singular=True``.

    With a2 = a3 and the elbow folded the wrist sits on the shoulder and q2 is free (a
    2-D piece of the solution set that the pitch family does not parametrise): such a q
    is judged by FK alone.

    Near the base axis q1 is held only to what the residual fixes: a target at distance r
    from the axis leaves q1 free by up to 2 asin(|e| / (r - |e|)) (entirely free within 2|e|).
    """
    q = as_point(q, size=4, what="q")
    target = as_point(target, size=3, what="target")
    return validate_checked(q, target, arm_of(arm), q_tol=q_tol, p_tol=p_tol)


def validate_checked(q: np.ndarray, target: np.ndarray, arm: ArmGeometry, *, q_tol: float = 1e-9,
                     p_tol: float = 1e-9) -> Validation:
    """:func:`validate` on inputs checked at the caller's public boundary (nothing is checked again).

    ``q`` a finite float array (4,) [rad], ``target`` one (3,) [m], ``arm`` an
    :class:`~rrrr_pin.kinematics.planar.ArmGeometry`; tolerances [rad] and [m] as :func:`validate`.
    """
    fast = _certify(arm, q.tolist(), target.tolist(), q_tol, p_tol)
    if fast is not None:
        return fast
    residual = target - arm.fk(q)
    error = float(np.linalg.norm(residual))
    jac = arm.jacobian(q)
    step = np.linalg.lstsq(jac, residual, rcond=1e-12)[0]
    if np.linalg.norm(step) > MAX_CORRECTION:  # next to a singularity: not a first-order matter
        step = np.zeros_like(step)
    corrected = q + step
    branch, pitch = identify(corrected, arm)
    try:
        closed = member_at_pitch(arm, target.tolist(), pitch, branch=branch, seed=corrected)
    except NoSolution:
        closed = None
    difference = _difference(corrected, closed, target, arm, error)
    tolerance, singular = q_tol, False
    if difference > q_tol and (np.linalg.svd(jac, compute_uv=False)[-1] < SINGULAR * arm.reach
                               or abs(math.sin(arm.planar_angles(q.tolist())[2])) < ELBOW):
        singular = True
        shortest = min(arm.a2, arm.a3, arm.a4)  # the joint a residual moves most turns the shortest link
        tolerance = q_tol + 10.0 * math.sqrt((error + 1e-15 * arm.reach) / shortest)
        branch = identify(q, arm)[0]
        nearest = closest(target, q, arm, branch=branch)
        closed, pitch = nearest.q, nearest.pitch
        difference = _difference(q, closed, target, arm, error)
        if difference > tolerance and math.hypot(target[0], target[1]) <= 1e-9 * arm.reach:
            # Within 1e-9 reach of the base axis front and back are the same configurations
            # turned by pi: identify() cannot tell which a q is, so its nearest member is sought on both.
            other = closest(target, q, arm)
            other_difference = _difference(q, other.q, target, arm, error)
            if other_difference < difference:
                nearest, difference = other, other_difference
                closed, pitch, branch = other.q, other.pitch, other.branch
        _, t2, t3, _ = arm.planar_angles(q.tolist())
        wrist = math.hypot(arm.a2 * math.cos(t2) + arm.a3 * math.cos(t2 + t3),
                           arm.a2 * math.sin(t2) + arm.a3 * math.sin(t2 + t3))  # from the shoulder, in the plane
        if wrist <= 1e-9 * arm.reach + error:
            # a2 = a3 and the elbow folded: the wrist is on the shoulder and q2 turns freely
            # (q4 with it, the pitch fixed); only FK can judge such a q.
            difference = 0.0
    tol_p = p_tol * max(1.0, arm.reach)
    return Validation(
        ok=difference <= tolerance and error <= tol_p,
        branch=branch,
        pitch=pitch,
        q_closed_form=closed,
        joint_difference=difference,
        position_error=error,
        correction=float(np.linalg.norm(step)),
        singular=singular,
        joint_tolerance=tolerance,
    )


def certify_batch(q: np.ndarray, targets: np.ndarray, arm, *, tol: float):
    """The certificate of :func:`validate_checked` (its regular case) for many answers at once, vectorised.

    ``q`` (N, 4) [rad] and ``targets`` (N, 3) [m], already checked. The same test as the
    single check's fast path: FK(q) within ``tol`` * max(1, reach) [m] of the target, the
    residual's first-order (minimum-norm) correction at most ``MAX_CORRECTION`` [rad], and
    the corrected q equal, to ``tol`` [rad], to the family member at its branch and pitch
    (q1 against what the residual leaves it free by near the base axis). Returns
    ``(ok, branch, pitch)``: (N,) bool, (N,) index into :data:`~rrrr_pin.kinematics.planar.BRANCHES` (-1 where not
    ok) and (N,) pitch [rad] of the corrected q (NaN where not ok). Where ``ok`` is
    False nothing is decided: those answers go to the single check (singular,
    near-singular or missed ones). ``arm``: an ArmGeometry or the paper's LinkLengths.
    """
    n = len(q)
    if n == 0:
        return np.zeros(0, dtype=bool), np.full(0, -1), np.full(0, np.nan)
    arm = arm_of(arm)
    a2, a3, a4, lat = arm.a2, arm.a3, arm.a4, arm.lateral
    t1, t2, t3, t4 = (q[:, k] for k in range(4))
    tx, ty, tz = (targets[:, k] for k in range(3))
    t23, phi = t2 + t3, t2 + t3 + t4
    c2, s2, c23, s23, c4, s4 = np.cos(t2), np.sin(t2), np.cos(t23), np.sin(t23), np.cos(phi), np.sin(phi)
    r = arm.r0 + a2 * c2 + a3 * c23 + a4 * c4
    h = arm.h0 + a2 * s2 + a3 * s23 + a4 * s4
    c1, s1 = np.cos(t1), np.sin(t1)
    ex, ey, ez = tx - (c1 * r - s1 * lat), ty - (s1 * r + c1 * lat), tz - h
    error = np.sqrt(ex * ex + ey * ey + ez * ez)
    ok = error <= tol * max(1.0, arm.reach)
    er, et = c1 * ex + s1 * ey, -s1 * ex + c1 * ey
    dr = (-(a2 * s2 + a3 * s23 + a4 * s4), -(a3 * s23 + a4 * s4), -a4 * s4)
    dh = (a2 * c2 + a3 * c23 + a4 * c4, a3 * c23 + a4 * c4, a4 * c4)
    m00 = lat * lat + dr[0] ** 2 + dr[1] ** 2 + dr[2] ** 2
    m01, m11 = -lat * r, r * r
    m02 = dr[0] * dh[0] + dr[1] * dh[1] + dr[2] * dh[2]
    m22 = dh[0] ** 2 + dh[1] ** 2 + dh[2] ** 2
    det = m00 * m11 * m22 - m01 * m01 * m22 - m02 * m02 * m11
    ok &= det > 1e-9 * m00 * m11 * m22  # near-singular: the single check decides
    inv = 1.0 / np.where(ok, det, 1.0)
    y0 = ((m11 * m22) * er - (m01 * m22) * et - (m02 * m11) * ez) * inv
    y1 = (-(m01 * m22) * er + (m00 * m22 - m02 * m02) * et + (m01 * m02) * ez) * inv
    y2 = (-(m02 * m11) * er + (m01 * m02) * et + (m00 * m11 - m01 * m01) * ez) * inv
    step = np.stack([-lat * y0 + r * y1, dr[0] * y0 + dh[0] * y2, dr[1] * y0 + dh[1] * y2,
                     dr[2] * y0 + dh[2] * y2], axis=1)
    ok &= np.linalg.norm(step, axis=1) <= MAX_CORRECTION
    t = q + step
    pitch = np.array([wrap(v) for v in (t[:, 1] + t[:, 2] + t[:, 3]).tolist()])  # as the single check, to the bit
    radial = arm.r0 + a2 * np.cos(t[:, 1]) + a3 * np.cos(t[:, 1] + t[:, 2]) + a4 * np.cos(pitch)
    back = radial < -1e-12 * arm.reach
    w3 = reduce_in_place(t[:, 2].copy())  # regular: the elbow is not at +-pi
    up = np.where(back, w3 >= 0.0, w3 <= 0.0)
    branch = 2 * back + ~up
    closed, valid = solve_at_pitch_batch(targets, pitch, arm, seeds=t)
    rows = np.arange(n)
    ok &= valid[rows, branch]
    member = closed[rows, branch]
    diff = np.abs(reduce_in_place(t - np.where(ok[:, None], member, 0.0)))
    distance = np.hypot(tx, ty)
    slack = error + 1e-15 * arm.reach
    allowance = np.where(distance <= 2.0 * slack, np.pi,
                         2.0 * np.arcsin(np.minimum(1.0, slack / np.maximum(distance - slack, 1e-300))))
    diff[:, 0] = np.maximum(0.0, diff[:, 0] - allowance)
    ok &= diff.max(axis=1) <= tol
    return ok, np.where(ok, branch, -1), np.where(ok, pitch, np.nan)
