"""Corrected Newton-pinv position IK on Pinocchio data (the default ``newton`` method).

What it fixes in the paper's iteration (see :mod:`rrrr_pin.paper`): angles are radians,
so the step is a real Newton step, not one damped by pi/180; the stop is on the
position residual, not on the step; the angles are wrapped with atan2, never divided.

The step is a Levenberg-Marquardt (damped least-squares) step on the 3xN position
Jacobian, solved through the 3x3 normal equations, ``dq = J^T (J J^T + lambda I)^-1 e``,
with ``lambda = damping * |e|^2`` (Sugihara's choice): far from the target and near a
singularity the step is damped, at the solution it is a pure Gauss-Newton (minimum-norm
pinv) step and converges quadratically. A singular seed such as q = 0 (arm stretched)
works because the damped normal matrix stays invertible.

Any Pinocchio model and frame will do (UR5, Panda, ...): it is position-only.

Tolerances scale with the arm (:func:`default_tol`, :func:`arm_size`): 1e-10 m for an arm
of size 1-10 m (the paper's arm: exactly as before), 1e-10 of the size below 1 m and 1e-11
of it above 10 m, never below :data:`FLOOR_ULPS` ulp of the size (floating-point resolution).

On the workspace shells the Jacobian is singular and the LM step stalls or crawls (a fold:
the residual is radial, second order in the joints). After the first attempt that does
not converge (when ``restarts`` > 0), and after any that converges at a near-singular
Jacobian, :func:`_polish` continues from where it stopped: Newton with the second-order
term (saddle-free), the plain and doubled Gauss-Newton steps, and a fold step that uses J
where the residual no longer resolves the joints. Random restarts follow as before.
"""

from __future__ import annotations

import dataclasses
import math
import weakref
from dataclasses import dataclass
from functools import lru_cache
from operator import mul

import numpy as np
import pinocchio as pin

from ..angles import wrap as wrap_angle
from ..checks import as_point, check_count, check_damping, check_flag, check_model_data, check_rng, check_stop
from ..errors import InvalidInput
from ..robot.model import check_frame
from .result import IKResult, Status

__all__ = [
    "NewtonOptions",
    "newton",
    "newton_kernel",
    "random_configuration",
    "wrap_angles",
    "DEFAULT_TOL",
    "DEFAULT_MAX_ITER",
    "arm_size",
    "default_tol",
    "effective_tol",
    "check_tol_for",
]

DEFAULT_TOL = 1e-10
"""Default position tolerance [m] of an arm of size 1-10 m (see :func:`default_tol`)."""
TOL_BAND = (1.0, 10.0)
"""m: arm sizes whose default tolerance is DEFAULT_TOL exactly; below, 1e-10 * size; above, 1e-11 * size."""
FLOOR_ULPS = 16
"""No tolerance is below FLOOR_ULPS ulp of the arm's size (FK itself is only that exact)."""
DEFAULT_MAX_ITER = 100
"""Default iteration cap."""
STALL_STEPS = 12
"""Steps without a 2% drop of the best squared residual after which an attempt is stalled."""

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


_check_flag = check_flag


_SIZES: dict = {}
"""id(model) -> (weak reference to the model, {frame: (size, default tol, floor) [m]}): :func:`_arm`'s cache."""


def _size_of(model: pin.Model, frame: int) -> float:
    total = float(np.linalg.norm(model.frames[frame].placement.translation))
    joint = int(model.frames[frame].parentJoint)
    while joint > 0:
        total += float(np.linalg.norm(model.jointPlacements[joint].translation))
        jm = model.joints[joint]
        if jm.nq == 1 and jm.shortname().startswith(("JointModelP", "JointModelPrismatic")):
            lo, hi = float(model.lowerPositionLimit[jm.idx_q]), float(model.upperPositionLimit[jm.idx_q])
            travel = max(abs(lo), abs(hi))
            total += travel if math.isfinite(travel) else 0.0
        joint = int(model.parents[joint])
    return total


def _arm(model: pin.Model, frame: int) -> tuple[float, float, float]:
    """(size [m], default tolerance [m], floor [m]) of the chain to ``frame``, cached (see :func:`arm_size`)."""
    entry = _SIZES.get(id(model))
    if entry is not None and entry[0]() is model:
        found = entry[1].get(frame)
        if found is not None:
            return found
    else:
        key = id(model)
        entry = (weakref.ref(model, lambda _ref, key=key: _SIZES.pop(key, None)), {})
        _SIZES[key] = entry
    size = _size_of(model, frame)
    found = (size, effective_tol(None, size), effective_tol(0.0, size))
    entry[1][frame] = found
    return found


def arm_size(model: pin.Model, frame: int) -> float:
    """The size of the chain to ``frame`` [m]: an upper bound of the frame's distance from the base.

    The sum of the joint-placement translation norms along the chain, plus the frame's
    offset and the travel of prismatic joints (the paper's arm: a1 + a2 + a3 + a4 = 4.5 m).
    Computed once per model and frame and cached on the model's identity, checked by a
    weak reference (a model edited in place after its first solve keeps its old size).
    """
    return _arm(model, frame)[0]


def default_tol(size: float) -> float:
    """The default position tolerance [m] of an arm of ``size`` [m] (see :data:`TOL_BAND`).

    1e-10 m for sizes 1-10 m; 1e-10 * size below (a 1e-5 relative error of a micro-arm is not
    "converged"); 1e-11 * size above (a 1e6 m arm cannot resolve 1e-10 m). Continuous in size.
    """
    low, high = TOL_BAND
    if size <= 0.0:
        return DEFAULT_TOL
    return DEFAULT_TOL * min(size / low, 1.0) * max(1.0, size / high)


def effective_tol(tol: float | None, size: float) -> float:
    """The tolerance [m] a solve uses: ``tol`` (None: :func:`default_tol`), at least FLOOR_ULPS ulp of ``size``."""
    base = default_tol(size) if tol is None else tol
    return max(base, FLOOR_ULPS * math.ulp(max(size, 1e-300)))


def check_tol_for(tol: float | None, size: float) -> None:
    """Refuse a tolerance larger than the arm's size [m]: every configuration would be "converged"."""
    if tol is not None and size > 0.0 and tol > size:
        raise InvalidInput("tolerance", tol, f"m is larger than the arm's size ({size:.6g} m): every configuration "
                           "would count as converged; give a tolerance well below it (default: 1e-10 of it)")


@dataclass(frozen=True)
class NewtonOptions:
    """Options of :func:`newton` (validated when made: :class:`InvalidInput` names a bad one).

    Attributes:
        tol_m: stop when |FK(q) - target| < tol_m [m]; None (the default): scaled with the
            arm, :func:`default_tol` (1e-10 m for the paper's arm). Never below FLOOR_ULPS ulp
            of the arm's size, and refused above the size.
        max_iter: iteration cap per attempt.
        damping: lambda = damping * |e|^2 [1/m^2]; 0 gives plain Gauss-Newton.
        restarts: extra attempts from uniformly random configurations within the
            limits (or [-pi, pi] [rad]) when an attempt does not converge.
        respect_limits: project every iterate onto the model's position limits.
        wrap: wrap the answer's revolute angles to (-pi, pi] [rad] (where limits allow).
    """

    tol_m: float | None = None
    max_iter: int = DEFAULT_MAX_ITER
    damping: float = 0.1
    restarts: int = 4
    respect_limits: bool = False
    wrap: bool = True

    def __post_init__(self) -> None:
        check_stop(DEFAULT_TOL if self.tol_m is None else self.tol_m, self.max_iter, unit="m")
        set_ = object.__setattr__
        set_(self, "tol_m", None if self.tol_m is None else float(self.tol_m))
        set_(self, "max_iter", int(self.max_iter))
        set_(self, "damping", check_damping(self.damping))
        set_(self, "restarts", check_count(self.restarts, "restarts", minimum=0))
        set_(self, "respect_limits", _check_flag(self.respect_limits, "respect_limits"))
        set_(self, "wrap", _check_flag(self.wrap, "wrap"))


@lru_cache(maxsize=16)
def _revolute_indices(model: pin.Model) -> tuple[int, ...]:
    """Indices in q of the one-DOF revolute joints (cached per model object)."""
    return tuple(
        joint.idx_q
        for joint in model.joints[1:]
        if joint.nq == 1 and joint.shortname().startswith(("JointModelR", "JointModelRevolute"))
    )


def wrap_angles(q: np.ndarray, model: pin.Model) -> np.ndarray:
    """Wrap each one-DOF revolute coordinate of ``q`` to (-pi, pi] with atan2 [rad].

    A coordinate is left as it is when its wrapped value would leave the model's limits.
    """
    out = np.array(q, dtype=float).tolist()
    lower, upper = model.lowerPositionLimit.tolist(), model.upperPositionLimit.tolist()
    for i in _revolute_indices(model):
        wrapped = wrap_angle(out[i])
        if lower[i] - 1e-12 <= wrapped <= upper[i] + 1e-12:
            out[i] = wrapped
    return np.array(out)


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

POLISH_STEPS = 40
"""Iteration cap of :func:`_polish`."""
POLISH_FAILS = 4
"""Consecutive steps without a lower residual after which :func:`_polish` stops."""
_FD_STEP = 1e-7
"""rad (or m): the forward-difference step of the second-order term in :func:`_polish`."""


def _damped_lstsq(rows, ex, ey, ez, lam) -> list[float]:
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


def _solve(model, data, frame, target, q, tol, max_iter, damping, lower, upper, record, state=None):
    """One LM run from ``q``; returns (q, status, iterations, error [m], iterates).

    ``state``: a list, if given, gets one bool appended: whether the last step's normal
    matrix was near-singular (:func:`_ill`), the sign of a shell or fold.

    Models with four coordinates (the RRRR arm) take the unrolled :func:`_solve4`, all
    others the generic :func:`_solve_generic`; both are the same iteration.
    """
    if model.nq == model.nv == 4:
        return _solve4(model, data, frame, target, q, tol, max_iter, damping, lower, upper, record, state)
    return _solve_generic(model, data, frame, target, q, tol, max_iter, damping, lower, upper, record, state)


def _solve_generic(model, data, frame, target, q, tol, max_iter, damping, lower, upper, record, state=None):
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
        x, y, z = placement.translation.tolist()
        ex, ey, ez = tx - x, ty - y, tz - z
        err2 = ex * ex + ey * ey + ez * ez
        if err2 < tol2:
            if state is not None:
                state.append(det < SINGULAR_RATIO * tr * tr * tr)
            return q, Status.CONVERGED, it, math.sqrt(err2), iterates
        if it == max_iter:
            break
        if progress.stalled(err2):
            if state is not None:
                state.append(det < SINGULAR_RATIO * tr * tr * tr)
            return q, Status.STALLED, it, math.sqrt(err2), iterates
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
            dq = np.array(_damped_lstsq((j0, j1, j2), ex, ey, ez, lam))
        q = q + dq if nq_is_nv else pin.integrate(model, q, dq)
        if lower is not None:
            np.clip(q, lower, upper, out=q)
        if record:
            iterates.append(q.copy())
    if state is not None:
        state.append(det < SINGULAR_RATIO * tr * tr * tr)
    return q, Status.MAX_ITER, max_iter, math.sqrt(err2), iterates


def _solve4(model, data, frame, target, q, tol, max_iter, damping, lower, upper, record, state=None):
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
            return q, Status.CONVERGED, it, math.sqrt(err2), iterates
        if it == max_iter:
            break
        if err2 < 0.98 * best:  # the stall test of _Progress, inlined
            best, since = err2, 0
        else:
            since += 1
            if since >= STALL_STEPS:
                if state is not None:
                    state.append(det < SINGULAR_RATIO * tr * tr * tr)
                return q, Status.STALLED, it, math.sqrt(err2), iterates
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
            d0, d1, d2, d3 = _damped_lstsq(((p0, p1, p2, p3), (r0, r1, r2, r3), (s0, s1, s2, s3)), ex, ey, ez, lam)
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
    return q, Status.MAX_ITER, max_iter, math.sqrt(err2), iterates


def _polish(model, data, frame, target, q, tol2, noise2, lower, upper, steps=POLISH_STEPS):
    """Finish an attempt at a fold (a workspace shell) where LM stalls, crawls or stops early.

    Three kinds of candidate step, of which the one with the lowest residual is taken:

    * Newton on phi = |e|^2 / 2 with the second-order term, H = J^T J - sum_i e_i d2FK_i
      (forward differences of J), made positive by |eigenvalues| (saddle-free) plus mu;
    * the Gauss-Newton (pinv) step, and the doubled one (Newton's step for a double root);
    * at a singular J (a shell), the fold step: Newton on the two conditions of a point on
      the fold, the residual off the null direction u vanishes and u^T J = 0 (there the
      residual, quadratic in the joints, no longer resolves them, but J still does). It is
      taken when it does not raise the residual above the noise ``noise2`` and lowers
      |J^T u|: it brings a stretched or folded arm to exactly stretched or folded.

    Stops after POLISH_FAILS steps without progress (or ``steps``). Returns (q, err2, iterations).
    """
    nv = model.nv
    simple = model.nq == nv
    compute = pin.computeFrameJacobian

    def moved(q, dq):
        out = q + dq if simple else pin.integrate(model, q, dq)
        if lower is not None:
            np.clip(out, lower, upper, out=out)
        return out

    def error(q):
        pin.forwardKinematics(model, data, q)
        e = target - pin.updateFramePlacement(model, data, frame).translation
        return e, float(e @ e)

    def jacobian(q):
        return compute(model, data, q, frame, _LWA)[:3].copy()

    q = np.array(q, dtype=float)
    e, err2 = error(q)
    jac = jacobian(q)
    mu, fails, it = 0.0, 0, 0
    for it in range(1, steps + 1):  # noqa: B007 (it is returned)
        if fails >= POLISH_FAILS or err2 == 0.0:
            break
        sing_u, sing, _ = np.linalg.svd(jac)
        top = float(sing[0]) or 1.0
        u = sing_u[:, -1] if len(sing) == 3 else None
        singular = u is not None and sing[-1] < 1e-3 * top
        g = jac.T @ e
        second_e = np.empty((nv, nv))
        second_u = np.empty((nv, nv))
        ju = jac.T @ u if singular else None
        for k in range(nv):
            dk = np.zeros(nv)
            dk[k] = _FD_STEP
            jk = compute(model, data, q + dk if simple else pin.integrate(model, q, dk), frame, _LWA)[:3]
            second_e[:, k] = (jk.T @ e - g) / _FD_STEP
            if singular:
                second_u[:, k] = (jk.T @ u - ju) / _FD_STEP
        hess = jac.T @ jac - 0.5 * (second_e + second_e.T)
        w, v = np.linalg.eigh(hess)
        scale = float(np.max(np.abs(w))) or 1.0
        newton_step = v @ ((v.T @ g) / (np.abs(w) + max(mu, 1e-15 * scale)))
        gauss = np.linalg.lstsq(jac, e, rcond=1e-15)[0]
        best = None
        best2 = err2
        for step in (newton_step, gauss, 2.0 * gauss):
            if np.all(np.isfinite(step)):
                trial = moved(q, step)
                te, t2 = error(trial)
                if t2 < best2:
                    best, best2 = (trial, te), t2
        if singular:
            off = np.eye(3) - np.outer(u, u)
            system = np.vstack([off @ jac, second_u])
            rhs = np.concatenate([off @ e, -ju])
            fold = np.linalg.lstsq(system, rhs, rcond=1e-15)[0]
            if np.all(np.isfinite(fold)):
                # The fold step with u frozen misses the regular directions at first order:
                # a Gauss-Newton correction of the residual off the new null direction follows.
                trial = moved(q, fold)
                te, t2 = error(trial)
                tj = jacobian(trial)
                limit = max(best2, noise2)
                if t2 <= limit and np.linalg.norm(tj.T @ u) < 0.5 * np.linalg.norm(ju):
                    best, best2 = (trial, te), t2
                tu = np.linalg.svd(tj)[0][:, -1]
                trial = moved(trial, np.linalg.lstsq(tj, te - tu * (tu @ te), rcond=1e-15)[0])
                te, t2 = error(trial)
                if t2 < best2 or (t2 <= limit and np.linalg.norm(jacobian(trial).T @ u) < 0.5 * np.linalg.norm(ju)):
                    best, best2 = (trial, te), t2
        if best is None:
            fails += 1
            mu = max(10.0 * mu, 1e-9 * scale)
            continue
        (q, e), err2 = best, best2
        jac = jacobian(q)
        fails, mu = 0, mu * 0.1
    return q, err2, it

def random_configuration(model: pin.Model, rng: np.random.Generator) -> np.ndarray:
    """A configuration (model.nq,) drawn with ``rng`` only, uniformly per degree of freedom [rad or m].

    Each one-coordinate joint (revolute, prismatic) is drawn uniformly within its position
    limits intersected with [-pi, pi]; every other joint (a continuous revolute, whose
    coordinates are (cos, sin); a spherical or free joint) gets a tangent vector drawn
    uniformly in [-pi, pi] per velocity coordinate, mapped by ``pin.integrate`` from the
    neutral configuration (a continuous joint: (cos, sin) of a uniform angle).
    Unlike ``pin.randomConfiguration`` (Pinocchio's own generator) it is reproducible.
    Raises :class:`InvalidInput` unless ``rng`` is a ``numpy.random.Generator``.
    """
    _check_model(model)
    if rng is None or check_rng(rng) is None:
        raise InvalidInput("rng", rng, "must be a numpy.random.Generator (np.random.default_rng(seed))")
    lower = np.where(np.isfinite(model.lowerPositionLimit), model.lowerPositionLimit, -math.pi)
    upper = np.where(np.isfinite(model.upperPositionLimit), model.upperPositionLimit, math.pi)
    lower, upper = np.maximum(lower, -math.pi), np.minimum(upper, math.pi)
    if model.nq == model.nv:
        return rng.uniform(lower, upper)
    lo, hi = np.full(model.nv, -math.pi), np.full(model.nv, math.pi)
    for joint in model.joints[1:]:
        if joint.nq == joint.nv:
            iq, iv, n = joint.idx_q, joint.idx_v, joint.nq
            lo[iv : iv + n], hi[iv : iv + n] = lower[iq : iq + n], upper[iq : iq + n]
    return pin.integrate(model, pin.neutral(model), rng.uniform(lo, hi))


def newton_kernel(
    model: pin.Model,
    data: pin.Data,
    frame: int,
    target: np.ndarray,
    q0: np.ndarray,
    options: NewtonOptions,
    *,
    rng: np.random.Generator | None = None,
    record: bool = False,
) -> IKResult:
    """:func:`newton` on trusted inputs: nothing is checked again.

    For callers that validated at their own public boundary (:func:`rrrr_pin.solve`):
    ``frame`` a valid index, ``target`` a finite float array (3,) [m], ``q0`` a finite
    float array (model.nq,) [rad] (not modified), ``options`` a :class:`NewtonOptions`.
    """
    size, tol, floor = _arm(model, frame)
    if options.tol_m is not None:
        check_tol_for(options.tol_m, size)
        tol = max(options.tol_m, floor)
    max_iter, damping = options.max_iter, options.damping
    q = np.array(q0, dtype=float)
    lower = upper = None
    if options.respect_limits:
        lower = np.asarray(model.lowerPositionLimit, dtype=float)
        upper = np.asarray(model.upperPositionLimit, dtype=float)
        q = np.clip(q, lower, upper)
    tol2 = tol * tol
    total = 0
    attempt = 0
    polished = False
    while True:
        state: list[bool] = []
        q_end, status, its, err, iterates = _solve(
            model, data, frame, target, q, tol, max_iter, damping, lower, upper, record, state
        )
        ill = state[0]
        total += its
        converged = status is Status.CONVERGED
        if (converged and ill) or (not converged and not polished and options.restarts > 0):
            # A stall or a fold (a shell: J singular, the residual radial and second order in
            # the joints): the second-order polish from here (at most max_iter steps), down to the
            # floating-point floor when LM converged at a
            # near-singular Jacobian. Once per solve, and only where restarts are allowed (it is
            # not counted as one); then the random restarts as before.
            polished = True
            noise2 = floor * floor
            q_pol, err2, extra = _polish(model, data, frame, target, q_end, tol2, noise2, lower, upper,
                                            min(POLISH_STEPS, max_iter))
            total += extra
            if err2 < err * err:
                q_end, err = q_pol, math.sqrt(err2)
                if record:
                    iterates.append(q_pol.copy())
            if err2 < tol2:
                status = Status.CONVERGED
        if status is Status.CONVERGED or attempt >= options.restarts:
            break
        attempt += 1
        rng = rng if rng is not None else np.random.default_rng(0)
        q = random_configuration(model, rng)
    if options.wrap:
        q_end = wrap_angles(q_end, model)
    if options.respect_limits and status is not Status.CONVERGED:
        on_limit = np.any(np.isclose(q_end, lower) | np.isclose(q_end, upper))
        status = Status.JOINT_LIMIT if on_limit else status
    return IKResult(
        q=q_end,
        status=status,
        iterations=total,
        residual=err,
        method="newton",
        target=target,
        restarts=attempt,
        iterates=None if iterates is None else np.array(iterates),
    )


_LEGACY = {"tol": "tol_m", "max_iter": "max_iter", "damping": "damping", "restarts": "restarts",
           "respect_limits": "respect_limits", "wrap": "wrap"}

_DEFAULT_OPTIONS = NewtonOptions()


@lru_cache(maxsize=64, typed=True)
def _cached_options(**fields) -> NewtonOptions:
    return NewtonOptions(**fields)


def _options(options: NewtonOptions | None, changes: dict) -> NewtonOptions:
    """``options`` (default: the defaults) with ``changes`` applied; validated, cached for the common calls."""
    if options is None:
        if not changes:
            return _DEFAULT_OPTIONS
        try:
            return _cached_options(**changes)  # a solver called in a loop with the same keywords
        except TypeError:  # an unhashable value: let NewtonOptions say what is wrong with it
            return NewtonOptions(**changes)
    if not isinstance(options, NewtonOptions):
        raise InvalidInput("options", options, "must be a NewtonOptions")
    return dataclasses.replace(options, **changes) if changes else options


def newton(
    model: pin.Model,
    data: pin.Data,
    frame: int,
    target,
    q0,
    *,
    options: NewtonOptions | None = None,
    tol: float | None = None,
    max_iter: int | None = None,
    damping: float | None = None,
    respect_limits: bool | None = None,
    wrap: bool | None = None,
    restarts: int | None = None,
    rng: np.random.Generator | None = None,
    record: bool = False,
) -> IKResult:
    """Solve FK(q)[frame] = target for q by damped Newton (LM) on Pinocchio data.

    Args:
        model, data: the Pinocchio model and a data of it.
        frame: frame index (e.g. ``Robot.frame_id``).
        target: desired frame position (3,) [m], world frame.
        q0: seed configuration (model.nq,) [rad].
        options: a :class:`NewtonOptions` (default: its defaults).
        tol, max_iter, damping, respect_limits, wrap, restarts: the same options one by
            one (``tol`` is :attr:`NewtonOptions.tol_m` [m]; default scaled with the arm,
            :func:`default_tol`); a keyword given overrides that field of ``options``.
        rng: generator for the restarts (default: seeded 0, so results are deterministic);
            used for every model, also those whose nq differs from nv.
        record: keep the iterates (of the last attempt) [rad].

    Returns:
        An :class:`IKResult` (method ``"newton"``); its status is
        :attr:`Status.CONVERGED` only when the residual met ``tol_m``, otherwise
        ``MAX_ITER`` (cap reached), ``STALLED`` (the step vanished before the residual
        did: a singularity or a joint limit it cannot leave) or ``JOINT_LIMIT``
        (``respect_limits`` and the answer sits on a limit without converging).
    """
    given = {"tol": tol, "max_iter": max_iter, "damping": damping, "respect_limits": respect_limits,
             "wrap": wrap, "restarts": restarts}
    options = _options(options, {_LEGACY[k]: v for k, v in given.items() if v is not None})
    _check_model(model)
    check_model_data(model, data)
    target = as_point(target, size=3, what="target")
    q = as_point(q0, size=model.nq, what="seed q0")
    frame = check_frame(model, frame)
    check_rng(rng)
    if record is not False and record is not True:
        record = _check_flag(record, "record")
    return newton_kernel(model, data, frame, target, q, options, rng=rng, record=record)


def _check_model(model) -> None:
    if not isinstance(model, pin.Model):
        raise InvalidInput("model", model, "must be a pinocchio.Model (e.g. rrrr_pin.load().model)")
