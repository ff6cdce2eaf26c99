"""The Levenberg-Marquardt attempts of the corrected Newton (:mod:`rrrr_pin.ik.newton`), in plain floats.

:func:`lm_attempt` runs one attempt from a configuration; models with four coordinates (the
RRRR arm) take the unrolled :func:`lm_four`, all others :func:`lm_generic`: the same
iteration (tested equal), the first the hot path. Radians and metres; inputs are trusted.
"""

from __future__ import annotations

import math
from operator import mul

import numpy as np
import pinocchio as pin

from .result import Status

__all__ = ["DEFAULT_MAX_ITER", "STALL_STEPS", "ILL_CONDITIONED", "SINGULAR_RATIO", "lm_attempt", "lm_generic",
           "lm_four", "damped_lstsq"]

DEFAULT_MAX_ITER = 100
"""Default iteration cap of one attempt."""
STALL_STEPS = 12
"""Steps without a 2% drop of the best squared residual after which an attempt is stalled."""

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_CONVERGED, _STALLED, _MAX_ITER = Status.CONVERGED, Status.STALLED, Status.MAX_ITER  # read once, not per solve


def _solve3(a00, a01, a02, a11, a12, a22, ex, ey, ez):
    """y = A^-1 e for a well-conditioned symmetric 3x3 A, by its adjugate."""
    c00 = a11 * a22 - a12 * a12
    c01 = a02 * a12 - a01 * a22
    c02 = a01 * a12 - a02 * a11
    det = a00 * c00 + a01 * c01 + a02 * c02
    c11 = a00 * a22 - a02 * a02
    c12 = a01 * a02 - a00 * a12
    c22 = a00 * a11 - a01 * a01
    inv = 1.0 / det
    return (
        (c00 * ex + c01 * ey + c02 * ez) * inv,
        (c01 * ex + c11 * ey + c12 * ez) * inv,
        (c02 * ex + c12 * ey + c22 * ez) * inv,
    )


ILL_CONDITIONED = 1e-9
"""det(A) / (a00 a11 a22) below which the normal equations are solved by least squares instead."""
SINGULAR_RATIO = 1e-8
"""det(A) / trace(A)^3 below which an answer is near-singular (a shell, a fold): :func:`_polish` refines it.

(About sigma_min^2 sigma_mid^2 / sigma_max^4 of J: 1e-8 flags sigma_min / sigma_max below ~1e-3.)"""


def _ill(det: float, tr: float) -> bool:
    """Whether the last normal matrix (det, trace) was near-singular (see SINGULAR_RATIO)."""
    return det < SINGULAR_RATIO * tr * tr * tr

def damped_lstsq(rows, ex, ey, ez, lam) -> list[float]:
    """dq = argmin |J dq - e|^2 + lam |dq|^2 by an SVD least squares on [J; sqrt(lam) I].

    Forming J J^T squares J's condition number: near a singularity (e.g. a target a
    nanometre off the base axis, where q1 moves the endpoint by 1e-9 m/rad) the
    adjugate loses the small direction in rounding. This is the accurate, slower path.
    """
    jac = np.array(rows)
    n = jac.shape[1]
    system = np.vstack([jac, math.sqrt(lam) * np.eye(n)])
    rhs = np.concatenate([[ex, ey, ez], np.zeros(n)])
    return np.linalg.lstsq(system, rhs, rcond=None)[0].tolist()


class _Progress:
    """The stall test: the best squared residual must drop 2% within STALL_STEPS steps."""

    __slots__ = ("best", "since")

    def __init__(self) -> None:
        self.best = math.inf
        self.since = 0

    def stalled(self, err2: float) -> bool:
        if err2 < 0.98 * self.best:
            self.best, self.since = err2, 0
            return False
        self.since += 1
        return self.since >= STALL_STEPS


def lm_attempt(model, data, frame, target, q, tol, max_iter, damping, lower, upper, record, state=None):
    """One LM run from ``q``; returns (q, status, iterations, error [m], iterates).

    ``state``: a list, if given, gets one bool appended: whether the last step's normal
    matrix was near-singular (:func:`_ill`), the sign of a shell or fold.

    Models with four coordinates (the RRRR arm) take the unrolled :func:`lm_four`, all
    others the generic :func:`lm_generic`; both are the same iteration.
    """
    if model.nq == model.nv == 4:
        return lm_four(model, data, frame, target, q, tol, max_iter, damping, lower, upper, record, state)
    return lm_generic(model, data, frame, target, q, tol, max_iter, damping, lower, upper, record, state)


def lm_generic(model, data, frame, target, q, tol, max_iter, damping, lower, upper, record, state=None):
    """One LM run from ``q`` for any model; returns (q, status, iterations, error [m], iterates).

    The hot loop works on Python floats: for 3xN matrices this beats numpy's per-call
    overhead. One Pinocchio call per iteration (computeFrameJacobian also updates the
    frame placement, read through a live reference to ``data.oMf[frame]``).
    """
    nq_is_nv = model.nq == model.nv
    tol2 = tol * tol
    tx, ty, tz = float(target[0]), float(target[1]), float(target[2])
    placement = data.oMf[frame]  # a live reference into data
    compute = pin.computeFrameJacobian
    iterates = [q.copy()] if record else None
    progress = _Progress()
    err2 = math.inf
    det, tr = 1.0, 0.0  # of the last step's normal matrix: _ill tells a near-singular one
    for it in range(max_iter + 1):
        jac = compute(model, data, q, frame, _LWA)
        if jac.ndim == 1:  # one degree of freedom: eigenpy gives the (6, 1) Jacobian as a (6,) vector
            jac = jac.reshape(6, 1)
        x, y, z = placement.translation.tolist()
        ex, ey, ez = tx - x, ty - y, tz - z
        err2 = ex * ex + ey * ey + ez * ez
        if err2 < tol2:
            if state is not None:
                state.append(det < SINGULAR_RATIO * tr * tr * tr)
            return q, _CONVERGED, it, math.sqrt(err2), iterates
        if it == max_iter:
            break
        if progress.stalled(err2):
            if state is not None:
                state.append(det < SINGULAR_RATIO * tr * tr * tr)
            return q, _STALLED, it, math.sqrt(err2), iterates
        j0, j1, j2 = jac[:3].tolist()
        lam = damping * err2
        # sum(..., lam) adds in the order _solve4 does (lam first): the two paths agree bit for bit.
        a00, a11, a22 = sum(map(mul, j0, j0), lam), sum(map(mul, j1, j1), lam), sum(map(mul, j2, j2), lam)
        a01, a02, a12 = sum(map(mul, j0, j1)), sum(map(mul, j0, j2)), sum(map(mul, j1, j2))
        det = a00 * (a11 * a22 - a12 * a12) + a01 * (a02 * a12 - a01 * a22) + a02 * (a01 * a12 - a02 * a11)
        tr = a00 + a11 + a22
        if det > ILL_CONDITIONED * a00 * a11 * a22:
            y0, y1, y2 = _solve3(a00, a01, a02, a11, a12, a22, ex, ey, ez)
            dq = np.array([u * y0 + v * y1 + w * y2 for u, v, w in zip(j0, j1, j2)])
        else:
            dq = np.array(damped_lstsq((j0, j1, j2), ex, ey, ez, lam))
        q = q + dq if nq_is_nv else pin.integrate(model, q, dq)
        if lower is not None:
            np.clip(q, lower, upper, out=q)
        if record:
            iterates.append(q.copy())
    if state is not None:
        state.append(det < SINGULAR_RATIO * tr * tr * tr)
    return q, _MAX_ITER, max_iter, math.sqrt(err2), iterates


def lm_four(model, data, frame, target, q, tol, max_iter, damping, lower, upper, record, state=None):
    """:func:`_solve` unrolled for four coordinates (q kept as four floats).

    The 3x3 solve and the stall test are inlined: this loop is the hot path.
    """
    tol2 = tol * tol
    tx, ty, tz = float(target[0]), float(target[1]), float(target[2])
    placement = data.oMf[frame]
    compute = pin.computeFrameJacobian
    q0, q1, q2, q3 = q.tolist()
    q = np.array((q0, q1, q2, q3))  # the buffer handed to Pinocchio, updated in place
    lo = None if lower is None else lower.tolist()
    hi = None if upper is None else upper.tolist()
    iterates = [q.copy()] if record else None
    best, since = math.inf, 0
    err2 = math.inf
    det, tr = 1.0, 0.0  # of the last step's normal matrix: _ill tells a near-singular one
    for it in range(max_iter + 1):
        jac = compute(model, data, q, frame, _LWA)
        x, y, z = placement.translation.tolist()
        ex, ey, ez = tx - x, ty - y, tz - z
        err2 = ex * ex + ey * ey + ez * ez
        if err2 < tol2:
            if state is not None:
                state.append(det < SINGULAR_RATIO * tr * tr * tr)
            return q, _CONVERGED, it, math.sqrt(err2), iterates
        if it == max_iter:
            break
        if err2 < 0.98 * best:  # the stall test of _Progress, inlined
            best, since = err2, 0
        else:
            since += 1
            if since >= STALL_STEPS:
                if state is not None:
                    state.append(det < SINGULAR_RATIO * tr * tr * tr)
                return q, _STALLED, it, math.sqrt(err2), iterates
        (p0, p1, p2, p3), (r0, r1, r2, r3), (s0, s1, s2, s3) = jac[:3].tolist()
        lam = damping * err2
        a00 = lam + p0 * p0 + p1 * p1 + p2 * p2 + p3 * p3
        a01 = p0 * r0 + p1 * r1 + p2 * r2 + p3 * r3
        a02 = p0 * s0 + p1 * s1 + p2 * s2 + p3 * s3
        a11 = lam + r0 * r0 + r1 * r1 + r2 * r2 + r3 * r3
        a12 = r0 * s0 + r1 * s1 + r2 * s2 + r3 * s3
        a22 = lam + s0 * s0 + s1 * s1 + s2 * s2 + s3 * s3
        c00 = a11 * a22 - a12 * a12
        c01 = a02 * a12 - a01 * a22
        c02 = a01 * a12 - a02 * a11
        det = a00 * c00 + a01 * c01 + a02 * c02
        tr = a00 + a11 + a22
        if det > ILL_CONDITIONED * a00 * a11 * a22:
            inv = 1.0 / det
            c11 = a00 * a22 - a02 * a02
            c12 = a01 * a02 - a00 * a12
            c22 = a00 * a11 - a01 * a01
            y0 = (c00 * ex + c01 * ey + c02 * ez) * inv
            y1 = (c01 * ex + c11 * ey + c12 * ez) * inv
            y2 = (c02 * ex + c12 * ey + c22 * ez) * inv
            q0 += p0 * y0 + r0 * y1 + s0 * y2
            q1 += p1 * y0 + r1 * y1 + s1 * y2
            q2 += p2 * y0 + r2 * y1 + s2 * y2
            q3 += p3 * y0 + r3 * y1 + s3 * y2
        else:
            d0, d1, d2, d3 = damped_lstsq(((p0, p1, p2, p3), (r0, r1, r2, r3), (s0, s1, s2, s3)), ex, ey, ez, lam)
            q0, q1, q2, q3 = q0 + d0, q1 + d1, q2 + d2, q3 + d3
        if lo is not None:
            q0 = min(max(q0, lo[0]), hi[0])
            q1 = min(max(q1, lo[1]), hi[1])
            q2 = min(max(q2, lo[2]), hi[2])
            q3 = min(max(q3, lo[3]), hi[3])
        q[0], q[1], q[2], q[3] = q0, q1, q2, q3
        if record:
            iterates.append(q.copy())
    if state is not None:
        state.append(det < SINGULAR_RATIO * tr * tr * tr)
    return q, _MAX_ITER, max_iter, math.sqrt(err2), iterates


