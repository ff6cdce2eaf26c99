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
not converge (when ``restarts`` > 0), and after any that ends at a near-singular
Jacobian, :func:`rrrr_pin.ik.polish.polish_shell` continues from where it stopped: Newton with the second-order
term (saddle-free), the plain and doubled Gauss-Newton steps, and a fold step that uses J
where the residual no longer resolves the joints. Random restarts follow as before.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import pinocchio as pin

from ..angles import wrap as wrap_angle
from ..checks import as_point, check_count, check_damping, check_flag, check_model_data, check_rng, check_stop
from ..errors import InvalidInput
from ..robot.model import check_frame
from .loops import DEFAULT_MAX_ITER, lm_attempt
from .polish import POLISH_STEPS, polish_shell
from .result import IKResult, Status
from .tolerance import DEFAULT_TOL, arm_tolerances, check_tol_for

__all__ = ["NewtonOptions", "newton", "newton_kernel", "newton_tol", "random_configuration", "wrap_angles"]


_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_CONVERGED = Status.CONVERGED


_check_flag = check_flag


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

    A coordinate already in (-pi, pi] is kept exactly; one outside is left as it is when
    its wrapped value would leave the model's limits (read only then).
    """
    out = (q if type(q) is np.ndarray and q.dtype == np.float64 else np.array(q, dtype=float)).tolist()
    outside = [i for i in _revolute_indices(model) if not -math.pi < out[i] <= math.pi]
    if outside:
        lower, upper = model.lowerPositionLimit.tolist(), model.upperPositionLimit.tolist()
        for i in outside:
            wrapped = wrap_angle(out[i])
            if lower[i] - 1e-12 <= wrapped <= upper[i] + 1e-12:
                out[i] = wrapped
    return np.array(out)


def _wrapped(q: np.ndarray, model: pin.Model) -> np.ndarray:
    """:func:`wrap_angles` of the solver's own answer ``q`` (float (nq,)): ``q`` itself when nothing is to wrap."""
    values = q.tolist()
    if all(-math.pi < values[i] <= math.pi for i in _revolute_indices(model)):
        return q
    return wrap_angles(q, model)


def random_configuration(model: pin.Model, rng: np.random.Generator) -> np.ndarray:
    """A configuration (model.nq,) drawn with ``rng`` only, uniformly per degree of freedom [rad or m].

    Each one-coordinate joint (revolute, prismatic) is drawn uniformly within its position
    limits intersected with [-pi, pi] (within the limits themselves where they lie wholly outside
    it); every other joint (a continuous revolute, whose
    coordinates are (cos, sin); a spherical or free joint) gets a tangent vector drawn
    uniformly in [-pi, pi] per velocity coordinate, mapped by ``pin.integrate`` from the
    neutral configuration (a continuous joint: (cos, sin) of a uniform angle).
    Unlike ``pin.randomConfiguration`` (Pinocchio's own generator) it is reproducible.
    Raises :class:`InvalidInput` unless ``rng`` is a ``numpy.random.Generator``.
    """
    _check_model(model)
    if rng is None or check_rng(rng) is None:
        raise InvalidInput("rng", rng, "must be a numpy.random.Generator (np.random.default_rng(seed))")
    limit_lo = np.asarray(model.lowerPositionLimit, dtype=float)
    limit_hi = np.asarray(model.upperPositionLimit, dtype=float)
    lower = np.maximum(np.where(np.isfinite(limit_lo), limit_lo, -math.pi), -math.pi)
    upper = np.minimum(np.where(np.isfinite(limit_hi), limit_hi, math.pi), math.pi)
    empty = lower > upper  # limits wholly outside [-pi, pi]: draw within the limits themselves (2 pi wide at most)
    if np.any(empty):
        lower = np.where(empty, np.where(np.isfinite(limit_lo), limit_lo, limit_hi - 2 * math.pi), lower)
        upper = np.where(empty, np.where(np.isfinite(limit_hi), np.minimum(limit_hi, lower + 2 * math.pi),
                                         lower + 2 * math.pi), upper)
    if model.nq == model.nv:
        return rng.uniform(lower, upper)
    lo, hi = np.full(model.nv, -math.pi), np.full(model.nv, math.pi)
    for joint in model.joints[1:]:
        if joint.nq == joint.nv:
            iq, iv, n = joint.idx_q, joint.idx_v, joint.nq
            lo[iv : iv + n], hi[iv : iv + n] = lower[iq : iq + n], upper[iq : iq + n]
    return pin.integrate(model, pin.neutral(model), rng.uniform(lo, hi))


def _tolerances(model: pin.Model, frame: int, options: NewtonOptions) -> tuple[float, float]:
    """(tolerance, floor) [m] of a solve on the chain to ``frame`` with ``options`` (checked against the size)."""
    size, tol, floor = arm_tolerances(model, frame)
    if options.tol_m is not None:
        check_tol_for(options.tol_m, size)
        tol = max(options.tol_m, floor)
    return tol, floor


def newton_tol(model: pin.Model, frame: int, options: NewtonOptions) -> float:
    """The residual [m] below which :func:`newton_kernel` calls an answer converged (``tol_m`` or the arm's default)."""
    return _tolerances(model, frame, options)[0]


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
    tol, floor = _tolerances(model, frame, options)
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
        q_end, status, its, err, iterates = lm_attempt(
            model, data, frame, target, q, tol, max_iter, damping, lower, upper, record, state
        )
        ill = state[0]
        total += its
        converged = status is _CONVERGED
        if (converged and ill) or (not converged and (ill or not polished) and options.restarts > 0):
            # A stall or a fold (a shell: J singular, the residual radial and second order in
            # the joints): the second-order polish from here (at most max_iter steps), down to the
            # floating-point floor when LM converged at a
            # near-singular Jacobian. After the first unconverged attempt, and after any that ends
            # at a near-singular Jacobian (a restart that reached the fold: the first polish may
            # have been spent on a stall elsewhere); only where restarts are allowed (it is not
            # counted as one); then the random restarts as before.
            polished = True
            noise2 = floor * floor
            q_pol, err2, extra = polish_shell(model, data, frame, target, q_end, tol2, noise2, lower, upper,
                                            min(POLISH_STEPS, max_iter))
            total += extra
            if err2 < err * err:
                q_end, err = q_pol, math.sqrt(err2)
                if record:
                    iterates.append(q_pol.copy())
            if err2 < tol2:
                status = _CONVERGED
        if status is _CONVERGED or attempt >= options.restarts:
            break
        attempt += 1
        rng = rng if rng is not None else np.random.default_rng(0)
        q = random_configuration(model, rng)
    if options.wrap:
        q_end = _wrapped(q_end, model)
    if options.respect_limits and status is not _CONVERGED:
        on_limit = np.any(np.isclose(q_end, lower) | np.isclose(q_end, upper))
        status = Status.JOINT_LIMIT if on_limit else status
    return IKResult.trusted(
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
    if (options is None and tol is None and max_iter is None and damping is None and respect_limits is None
            and wrap is None and restarts is None):
        options = _DEFAULT_OPTIONS  # the common call, without building the changes
    else:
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
