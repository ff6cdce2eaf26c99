"""The paper as printed: InvKin_Newton.m on Pinocchio data, and its Tables 2 and 3.

:func:`paper_newton` keeps every quirk of the MATLAB appendix, because Table 2 only
comes out as printed with them:

* **Degrees fed to a radian Jacobian.** ``q`` is in degrees and ``X(q)`` uses
  ``cosd``/``sind``, but ``J(q)`` is the derivative with respect to *radians*
  (dX/dq_rad). The update ``q - pinv(J) (X - P)`` therefore moves ``q`` by the radian
  Newton step read as degrees: a Newton step damped by the factor pi/180 ~ 1/57.3.
  The error then shrinks by about (1 - pi/180) per iteration, so from an error of
  order 1 m to the stop (step norm < 1e-6 deg) takes ln(1e-6 / (57.3 |dq|)) /
  ln(1 - pi/180) ~ 800 iterations: the paper's 765-906 (mean 833). A correct Newton
  (:mod:`rrrr_pin.ik.newton`) needs about 10.
* **The "normalizer"** ``qnext = qnext./360`` when any |angle| > 360 deg. It divides
  the whole vector (it does not wrap). From the singular seed [0, 0, 0, 0] the first
  pinv step is huge (about 1e4 deg), the normalizer fires once at iteration 2 and
  throws the iteration to another basin: that is why the two [0,0,0,0] rows of
  Table 2 come out as printed, and they do not without it.
* **The stop** is on the step norm (deg), not on the position residual; the reported
  ``abs_err`` is that last step norm.
* **The final wrap** adds or subtracts 360 deg once.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..checks import as_point, check_model_data, check_stop
from ..errors import InvalidInput
from ..ik.result import IKResult, Status
from ..robot.model import check_frame

__all__ = [
    "PaperOptions",
    "PaperResult",
    "paper_newton",
    "paper_kernel",
    "PAPER_TOL",
    "PAPER_MAX_ITER",
    "predicted_iterations",
]

PAPER_TOL = 1e-6
"""The paper's convergence criterion on the step norm [deg]."""
PAPER_MAX_ITER = 100_000
"""The iteration cap (a safety net the MATLAB code does not have)."""

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

PaperResult = IKResult
"""Deprecated alias: :func:`paper_newton` returns an :class:`~rrrr_pin.ik.result.IKResult`."""


@dataclass(frozen=True)
class PaperOptions:
    """Options of :func:`paper_newton` (validated when made: :class:`InvalidInput` names a bad one).

    Attributes:
        tol_deg: stop when the step norm is below this [deg] (the paper: 1e-6).
        max_iter: a safety cap the MATLAB code does not have; reaching it gives
            status ``MAX_ITER``.
        normalizer: keep the paper's ``qnext./360`` line (True reproduces Table 2).
    """

    tol_deg: float = PAPER_TOL
    max_iter: int = PAPER_MAX_ITER
    normalizer: bool = True

    def __post_init__(self) -> None:
        check_stop(self.tol_deg, self.max_iter, unit="deg")
        if not isinstance(self.normalizer, (bool, np.bool_)):
            raise InvalidInput("normalizer", self.normalizer, "must be True or False")
        object.__setattr__(self, "tol_deg", float(self.tol_deg))
        object.__setattr__(self, "max_iter", int(self.max_iter))
        object.__setattr__(self, "normalizer", bool(self.normalizer))


def paper_kernel(
    model: pin.Model,
    data: pin.Data,
    frame: int,
    target: np.ndarray,
    guess_deg: np.ndarray,
    options: PaperOptions,
    *,
    record: bool = False,
) -> IKResult:
    """:func:`paper_newton` on trusted inputs: nothing is checked again.

    For callers that validated at their own public boundary (:func:`rrrr_pin.solve`):
    ``frame`` a valid index, ``target`` a finite float array (3,) [m], ``guess_deg`` a
    finite float array (model.nq,) [deg] (not modified), ``options`` a :class:`PaperOptions`.
    """
    tol, max_iter, normalizer = options.tol_deg, options.max_iter, options.normalizer
    q = np.array(guess_deg, dtype=float)
    placement = data.oMf[frame]
    fired: list[int] = []
    iterates = [q.copy()] if record else None
    converged = False
    step = math.inf
    iterations = 0
    q_next = q
    while iterations < max_iter:
        jac = pin.computeFrameJacobian(model, data, np.deg2rad(q), frame, _LWA)[:3]  # d/d(rad)
        residual = placement.translation - target  # X(q) - P
        q_next = q - np.linalg.pinv(jac) @ residual  # radian step applied to degrees
        iterations += 1
        if normalizer and np.any(np.abs(q_next) > 360.0):
            q_next = q_next / 360.0
            fired.append(iterations)
        step = float(np.linalg.norm(q_next - q))
        if record:
            iterates.append(q_next.copy())
        if step < tol:
            converged = True
            break
        q = q_next
    q_final = q_next.copy()
    q_final[q_final < -180.0] += 360.0
    q_final[q_final > 180.0] -= 360.0  # elseif: a value just raised by 360 is <= 180 already
    q_rad = np.deg2rad(q_final)
    pin.forwardKinematics(model, data, q_rad)
    error = float(np.linalg.norm(pin.updateFramePlacement(model, data, frame).translation - target))
    iterates_deg = None if iterates is None else np.array(iterates)
    for frozen in (q_final, iterates_deg):  # the answer in degrees is read-only, as q is
        if frozen is not None:
            frozen.flags.writeable = False
    return IKResult(
        q=q_rad,
        status=Status.CONVERGED if converged else Status.MAX_ITER,
        iterations=iterations,
        residual=error,
        method="paper",
        target=target,
        iterates=None if iterates_deg is None else np.radians(iterates_deg),
        abs_err=step,
        details={"q_deg": q_final, "normalizer_iterations": tuple(fired), "iterates_deg": iterates_deg},
    )


def paper_newton(
    model: pin.Model,
    data: pin.Data,
    frame: int,
    target,
    guess_deg,
    *,
    options: PaperOptions | None = None,
    tol: float | None = None,
    max_iter: int | None = None,
    normalizer: bool | None = None,
    record: bool = False,
) -> IKResult:
    """InvKin_Newton.m exactly, with X(q) and J(q) from Pinocchio.

    Args:
        model, data, frame: the Pinocchio model, a data of it, the endpoint frame index.
        target: the desired endpoint position P (3,) [m].
        guess_deg: the initial guess (4,) [deg].
        options: a :class:`PaperOptions` (default: its defaults, the paper's settings).
        tol, max_iter, normalizer: the same options one by one (``tol`` is
            :attr:`PaperOptions.tol_deg` [deg]); a keyword given overrides that field.
        record: keep the iterates.

    Returns:
        An :class:`~rrrr_pin.ik.result.IKResult` with method ``"paper"``: ``q`` [rad],
        status ``CONVERGED`` when the step-norm criterion was met before ``max_iter``
        (the paper's notion; ``residual`` [m] is the real one), ``MAX_ITER`` otherwise;
        ``abs_err`` the last step norm |q_next - q| [deg] (the paper's ``abs_err``);
        ``iterates`` [rad] when recorded; and ``details``: ``q_deg`` (the final joint
        vector after the paper's +/-360 wrap [deg], the exact vector Table 2 prints),
        ``normalizer_iterations`` (iterations at which ``qnext = qnext./360`` fired) and
        ``iterates_deg`` ((k+1, 4) iterates before the final wrap, seed first [deg], or None).

    The caller checks reachability first (the paper's own "ERROR CHECK" is the outer
    sphere test of :func:`rrrr_pin.kinematics.workspace.check_reachable`).
    """
    given = {"tol_deg": tol, "max_iter": max_iter, "normalizer": normalizer}
    changes = {k: v for k, v in given.items() if v is not None}
    if options is None:
        options = PaperOptions(**changes)
    elif not isinstance(options, PaperOptions):
        raise InvalidInput("options", options, "must be a PaperOptions")
    elif changes:
        options = dataclasses.replace(options, **changes)
    if not isinstance(model, pin.Model):
        raise InvalidInput("model", type(model).__name__, "must be a pinocchio.Model")
    check_model_data(model, data)
    target = as_point(target, size=3, what="target")
    q = as_point(guess_deg, size=model.nq, what="guess")
    frame = check_frame(model, frame)
    return paper_kernel(model, data, frame, target, q, options, record=record)


def predicted_iterations(initial_step_deg: float, *, tol: float = PAPER_TOL) -> float:
    """Iterations the pi/180-damped step needs to shrink a step of ``initial_step_deg`` below ``tol``.

    Each iteration multiplies the remaining error by about (1 - pi/180), and the
    step is pi/180 of the remaining error (in degrees, 180/pi times the radian error).
    """
    factor = 1.0 - math.pi / 180.0
    return math.log(tol / initial_step_deg) / math.log(factor)
