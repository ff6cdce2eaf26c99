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

from ...checks import as_point
from ...errors import NoSolution
from ..result import Validation
from .branches import arm_of, identify, solve_at_pitch
from .search import closest

__all__ = ["Validation", "validate", "angle_distance"]


def angle_distance(a, b) -> np.ndarray:
    """Element-wise wrapped difference a - b in (-pi, pi] [rad]."""
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    return np.arctan2(np.sin(d), np.cos(d))


SINGULAR = 1e-3
"""A configuration whose smallest Jacobian singular value is below SINGULAR * reach [m/rad] is singular."""


MAX_CORRECTION = 1e-6
"""rad: a first-order residual correction larger than this is not applied (q is near-singular)."""

ELBOW = 1e-4
"""|sin q3| below which the elbow counts as straight or folded (a pitch-window end)."""


def _difference(q, closed, target, arm, error: float) -> float:
    """max |wrap(q - closed)| over the joints, q1 measured against its own allowance.

    q1 turns the endpoint about the base axis, at the distance r of the target from it:
    a residual e leaves q1 free by up to 2 asin(e / (r - e)), all of it within 2e of the axis.
    """
    if closed is None:
        return math.inf
    diff = np.abs(angle_distance(q, closed))
    r = math.hypot(target[0], target[1])
    slack = error + 1e-15 * arm.reach
    # The endpoint is within |e| of the target, so at a distance r +- |e| from the axis: the
    # angle between the two about the axis is at most 2 asin(|e| / (r - |e|)).
    q1_allowance = math.pi if r <= 2.0 * slack else 2.0 * math.asin(min(1.0, slack / (r - slack)))
    diff[0] = max(0.0, diff[0] - q1_allowance)
    return float(np.max(diff))


def validate(q, target, arm, *, q_tol: float = 1e-9, p_tol: float = 1e-9) -> Validation:
    """Check the answer ``q`` [rad] for ``target`` [m] against the closed-form family.

    Regular configurations: q, after the first-order correction of its residual, must
    equal the family member at its branch and pitch to ``q_tol`` [rad], and FK(q) must
    be within ``p_tol`` * max(1, reach) [m] of the target.

    Singular configurations (the outer and inner workspace boundaries, a straight or
    folded elbow, |sin q3| < ELBOW): there a residual e moves the joints by about
    sqrt(|e| / reach), and even the closed form is only that exact in floating point, so
    q must instead be within ``q_tol + 10 sqrt((|e| + 1e-15 reach) / reach)`` of the
    nearest family member on its branch; the verdict says ``singular=True``.

    With a2 = a3 and the elbow folded the wrist sits on the shoulder and q2 is free (a
    2-D piece of the solution set that the pitch family does not parametrise): such a q
    is judged by FK alone.

    Near the base axis q1 is held only to what the residual fixes: a target at distance r
    from the axis leaves q1 free by up to 2 asin(|e| / (r - |e|)) (entirely free within 2|e|).
    """
    q = as_point(q, size=4, what="q")
    target = as_point(target, size=3, what="target")
    arm = arm_of(arm)
    residual = target - arm.fk(q)
    error = float(np.linalg.norm(residual))
    jac = arm.jacobian(q)
    step = np.linalg.lstsq(jac, residual, rcond=1e-12)[0]
    if np.linalg.norm(step) > MAX_CORRECTION:  # next to a singularity: not a first-order matter
        step = np.zeros_like(step)
    corrected = q + step
    branch, pitch = identify(corrected, arm)
    try:
        closed = solve_at_pitch(target, pitch, arm, branch=branch, seed=corrected)
    except NoSolution:
        closed = None
    difference = _difference(corrected, closed, target, arm, error)
    tolerance, singular = q_tol, False
    if difference > q_tol and (np.linalg.svd(jac, compute_uv=False)[-1] < SINGULAR * arm.reach
                               or abs(math.sin(arm.planar_angles(q.tolist())[2])) < ELBOW):
        singular = True
        tolerance = q_tol + 10.0 * math.sqrt((error + 1e-15 * arm.reach) / arm.reach)
        branch = identify(q, arm)[0]
        nearest = closest(target, q, arm, branch=branch)
        closed, pitch = nearest.q, nearest.pitch
        difference = _difference(q, closed, target, arm, error)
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
