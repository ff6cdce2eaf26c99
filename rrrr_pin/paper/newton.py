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
  (:mod:`rrrr_pin.newton`) needs about 10.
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

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..checks import as_point, check_stop
from ..robot.model import check_frame

__all__ = [
    "PaperResult",
    "paper_newton",
    "PAPER_TOL",
    "predicted_iterations",
]

PAPER_TOL = 1e-6
"""The paper's convergence criterion on the step norm [deg]."""

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True)
class PaperResult:
    """Outcome of :func:`paper_newton` (degrees, as the paper).

    Attributes:
        q_deg: the final joint vector after the paper's +/-360 wrap [deg].
        iterations: iterations done (the paper's ``iter``).
        abs_err: the last step norm |q_next - q| [deg] (the paper's ``abs_err``).
        converged: True when the step-norm criterion was met before ``max_iter``.
            (This is the paper's notion; check ``position_error`` for the real one.)
        position_error: |FK(q_deg) - target| [m], from Pinocchio.
        normalizer_iterations: iterations at which ``qnext = qnext./360`` fired.
        iterates_deg: (k+1, 4) iterates before the final wrap, seed first [deg],
            when ``record=True``.
    """

    q_deg: np.ndarray
    iterations: int
    abs_err: float
    converged: bool
    position_error: float
    normalizer_iterations: tuple[int, ...]
    iterates_deg: np.ndarray | None = None


def paper_newton(
    model: pin.Model,
    data: pin.Data,
    frame: int,
    target,
    guess_deg,
    *,
    tol: float = PAPER_TOL,
    max_iter: int = 100_000,
    normalizer: bool = True,
    record: bool = False,
) -> PaperResult:
    """InvKin_Newton.m exactly, with X(q) and J(q) from Pinocchio.

    Args:
        model, data, frame: the Pinocchio model, a data of it, the endpoint frame index.
        target: the desired endpoint position P (3,) [m].
        guess_deg: the initial guess (4,) [deg].
        tol: stop when the step norm is below this [deg] (the paper: 1e-6).
        max_iter: a safety cap the MATLAB code does not have; reaching it gives
            ``converged=False``.
        normalizer: keep the paper's ``qnext./360`` line (True reproduces Table 2).
        record: keep the iterates.

    The caller checks reachability first (the paper's own "ERROR CHECK" is the outer
    sphere test of :func:`rrrr_pin.workspace.check_reachable`).
    """
    target = as_point(target, size=3, what="target")
    q = as_point(guess_deg, size=model.nq, what="guess").astype(float, copy=True)
    frame = check_frame(model, frame)
    check_stop(tol, max_iter, unit="deg")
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
    pin.forwardKinematics(model, data, np.deg2rad(q_final))
    error = float(np.linalg.norm(pin.updateFramePlacement(model, data, frame).translation - target))
    return PaperResult(
        q_deg=q_final,
        iterations=iterations,
        abs_err=step,
        converged=converged,
        position_error=error,
        normalizer_iterations=tuple(fired),
        iterates_deg=None if iterates is None else np.array(iterates),
    )


def predicted_iterations(initial_step_deg: float, *, tol: float = PAPER_TOL) -> float:
    """Iterations the pi/180-damped step needs to shrink a step of ``initial_step_deg`` below ``tol``.

    Each iteration multiplies the remaining error by about (1 - pi/180), and the
    step is pi/180 of the remaining error (in degrees, 180/pi times the radian error).
    """
    factor = 1.0 - math.pi / 180.0
    return math.log(tol / initial_step_deg) / math.log(factor)
