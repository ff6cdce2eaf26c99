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
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from functools import lru_cache
from operator import mul

import numpy as np
import pinocchio as pin

from ..angles import wrap as wrap_angle
from ..checks import as_point, check_count, check_damping, check_stop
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
]

DEFAULT_TOL = 1e-10
"""Default position tolerance [m]."""
DEFAULT_MAX_ITER = 100
"""Default iteration cap."""
STALL_STEPS = 12
"""Steps without a 2% drop of the best squared residual after which an attempt is stalled."""

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def _check_flag(value, what: str) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise InvalidInput(what, value, "must be True or False")
    return bool(value)


@dataclass(frozen=True)
class NewtonOptions:
    """Options of :func:`newton` (validated when made: :class:`InvalidInput` names a bad one).

    Attributes:
        tol_m: stop when |FK(q) - target| < tol_m [m].
        max_iter: iteration cap per attempt.
        damping: lambda = damping * |e|^2 [1/m^2]; 0 gives plain Gauss-Newton.
        restarts: extra attempts from uniformly random configurations within the
            limits (or [-pi, pi] [rad]) when an attempt does not converge.
        respect_limits: project every iterate onto the model's position limits.
        wrap: wrap the answer's revolute angles to (-pi, pi] [rad] (where limits allow).
    """

    tol_m: float = DEFAULT_TOL
    max_iter: int = DEFAULT_MAX_ITER
    damping: float = 0.1
    restarts: int = 4
    respect_limits: bool = False
    wrap: bool = True

    def __post_init__(self) -> None:
        check_stop(self.tol_m, self.max_iter, unit="m")
        set_ = object.__setattr__
        set_(self, "tol_m", float(self.tol_m))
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


def _solve(model, data, frame, target, q, tol, max_iter, damping, lower, upper, record):
    """One LM run from ``q``; returns (q, status, iterations, error [m], iterates).

    Models with four coordinates (the RRRR arm) take the unrolled :func:`_solve4`, all
    others the generic :func:`_solve_generic`; both are the same iteration.
    """
    if model.nq == model.nv == 4:
        return _solve4(model, data, frame, target, q, tol, max_iter, damping, lower, upper, record)
    return _solve_generic(model, data, frame, target, q, tol, max_iter, damping, lower, upper, record)


def _solve_generic(model, data, frame, target, q, tol, max_iter, damping, lower, upper, record):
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
    for it in range(max_iter + 1):
        jac = compute(model, data, q, frame, _LWA)
        x, y, z = placement.translation.tolist()
        ex, ey, ez = tx - x, ty - y, tz - z
        err2 = ex * ex + ey * ey + ez * ez
        if err2 < tol2:
            return q, Status.CONVERGED, it, math.sqrt(err2), iterates
        if it == max_iter:
            break
        if progress.stalled(err2):
            return q, Status.STALLED, it, math.sqrt(err2), iterates
        j0, j1, j2 = jac[:3].tolist()
        lam = damping * err2
        # sum(..., lam) adds in the order _solve4 does (lam first): the two paths agree bit for bit.
        a00, a11, a22 = sum(map(mul, j0, j0), lam), sum(map(mul, j1, j1), lam), sum(map(mul, j2, j2), lam)
        a01, a02, a12 = sum(map(mul, j0, j1)), sum(map(mul, j0, j2)), sum(map(mul, j1, j2))
        det = a00 * (a11 * a22 - a12 * a12) + a01 * (a02 * a12 - a01 * a22) + a02 * (a01 * a12 - a02 * a11)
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
    return q, Status.MAX_ITER, max_iter, math.sqrt(err2), iterates


def _solve4(model, data, frame, target, q, tol, max_iter, damping, lower, upper, record):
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
    for it in range(max_iter + 1):
        jac = compute(model, data, q, frame, _LWA)
        x, y, z = placement.translation.tolist()
        ex, ey, ez = tx - x, ty - y, tz - z
        err2 = ex * ex + ey * ey + ez * ez
        if err2 < tol2:
            return q, Status.CONVERGED, it, math.sqrt(err2), iterates
        if it == max_iter:
            break
        if err2 < 0.98 * best:  # the stall test of _Progress, inlined
            best, since = err2, 0
        else:
            since += 1
            if since >= STALL_STEPS:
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
    return q, Status.MAX_ITER, max_iter, math.sqrt(err2), iterates


def random_configuration(model: pin.Model, rng: np.random.Generator) -> np.ndarray:
    """A configuration (model.nq,) drawn with ``rng`` only, uniformly per degree of freedom [rad or m].

    Each one-coordinate joint (revolute, prismatic) is drawn uniformly within its position
    limits intersected with [-pi, pi]; every other joint (a continuous revolute, whose
    coordinates are (cos, sin); a spherical or free joint) gets a tangent vector drawn
    uniformly in [-pi, pi] per velocity coordinate, mapped by ``pin.integrate`` from the
    neutral configuration (a continuous joint: (cos, sin) of a uniform angle).
    Unlike ``pin.randomConfiguration`` (Pinocchio's own generator) it is reproducible.
    """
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
    tol, max_iter, damping = options.tol_m, options.max_iter, options.damping
    q = np.array(q0, dtype=float)
    lower = upper = None
    if options.respect_limits:
        lower = np.asarray(model.lowerPositionLimit, dtype=float)
        upper = np.asarray(model.upperPositionLimit, dtype=float)
        q = np.clip(q, lower, upper)
    total = 0
    attempt = 0
    while True:
        q_end, status, its, err, iterates = _solve(
            model, data, frame, target, q, tol, max_iter, damping, lower, upper, record
        )
        total += its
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
            one (``tol`` is :attr:`NewtonOptions.tol_m` [m]); a keyword given overrides
            that field of ``options``.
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
    target = as_point(target, size=3, what="target")
    q = as_point(q0, size=model.nq, what="seed q0")
    frame = check_frame(model, frame)
    if rng is not None and not isinstance(rng, np.random.Generator):
        raise InvalidInput("rng", rng, "must be a numpy.random.Generator")
    return newton_kernel(model, data, frame, target, q, options, rng=rng, record=record)
