"""One entry point for every IK method of the RRRR arm, with a uniform result.

Methods (``METHODS``):

* ``newton`` (default): the corrected damped Newton-pinv on Pinocchio data
  (:mod:`rrrr_pin.newton`), validated against the closed-form family.
* ``paper``: InvKin_Newton.m as printed (:mod:`rrrr_pin.paper`), degrees and all.
* ``geometric``: InvKin_Geometric.m as printed (last link horizontal, elbow up).
* ``closest``: the closed-form family member closest to the guess.
* ``min-norm``: the closed-form family member of least joint-vector norm.

Radians and metres in and out (``q_deg`` is a convenience); the paper method's guess
may be given in degrees (``guess_deg``) so that its inputs are bit-exact.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import family, geometric, newton, paper
from .dh import as_vector
from .errors import InvalidInput
from .model import Robot, endpoint_position
from .validate import Validation, validate
from .workspace import check_reachable

__all__ = ["METHODS", "PAPER_GUESS", "SolveResult", "solve"]

METHODS = ("newton", "paper", "geometric", "closest", "min-norm")
PAPER_GUESS_DEG = (-30.0, 0.0, -30.0, 60.0)
PAPER_GUESS = tuple(math.radians(v) for v in PAPER_GUESS_DEG)
"""The paper driver's initial guess [-30, 0, -30, 60] deg, in radians."""


@dataclass(frozen=True)
class SolveResult:
    """What :func:`solve` returns.

    Attributes:
        method: the method name.
        target: the target (3,) [m].
        q: the answer (4,) [rad].
        converged: the answer reaches the target (Newton: residual below tol; paper:
            its step criterion met; closed forms: always True when they return).
        status: ``converged`` or the solver's reason for stopping.
        iterations: iterations (None for closed forms).
        abs_err: the paper method's last step norm [deg] (None otherwise).
        position_error: |FK(q) - target| from Pinocchio [m].
        branch, pitch: the family branch and pitch [rad] of q (None if not validated).
        validated: the family reproduces q at that branch and pitch (None: not checked).
        validation: the full :class:`~rrrr_pin.validate.Validation` (or None).
        iterates: (k+1, 4) iterates [rad] when ``record=True`` for iterative methods.
    """

    method: str
    target: np.ndarray
    q: np.ndarray
    converged: bool
    status: str
    iterations: int | None
    abs_err: float | None
    position_error: float
    branch: family.Branch | None
    pitch: float | None
    validated: bool | None
    validation: Validation | None = None
    iterates: np.ndarray | None = None

    @property
    def q_deg(self) -> np.ndarray:
        """The answer in degrees."""
        return np.degrees(self.q)


def solve(
    robot: Robot,
    target,
    *,
    method: str = "newton",
    guess=None,
    guess_deg=None,
    tol: float | None = None,
    max_iter: int | None = None,
    respect_limits: bool = False,
    record: bool = False,
    check: bool = True,
) -> SolveResult:
    """Solve the position IK of ``robot``'s endpoint for ``target`` [m] with ``method``.

    Args:
        robot: from :func:`rrrr_pin.model.load`.
        target: (3,) [m].
        method: one of :data:`METHODS`.
        guess: seed (4,) [rad] for ``newton``, ``paper`` and ``closest``
            (default: :data:`PAPER_GUESS`). Not with ``guess_deg``.
        guess_deg: the same seed in degrees.
        tol: ``newton``: residual tolerance [m] (default 1e-10); ``paper``: step-norm
            tolerance [deg] (default 1e-6).
        max_iter: iteration cap (default 100 for ``newton``, 100000 for ``paper``).
        respect_limits: ``newton`` keeps iterates inside the URDF's joint limits.
        record: keep the iterates of iterative methods.
        check: validate the answer against the closed-form family.

    Raises:
        Unreachable: the target is outside the workspace.
        NoSolution: ``geometric``'s branch has no solution for this target.
        InvalidInput: an unknown method, a malformed target or guess, bad tol/max_iter.
    """
    if method not in METHODS:
        raise InvalidInput("method", method, f"is not one of {', '.join(METHODS)}")
    if guess is not None and guess_deg is not None:
        raise InvalidInput("guess", (guess, guess_deg), "give guess (rad) or guess_deg, not both")
    links = robot.links
    target = check_reachable(target, links)
    if guess_deg is not None:
        seed_deg = as_vector(guess_deg, size=4, what="guess").astype(float)
        seed = np.radians(seed_deg)
    else:
        seed = as_vector(PAPER_GUESS if guess is None else guess, size=4, what="guess").astype(float)
        seed_deg = np.degrees(seed) if guess is not None else np.array(PAPER_GUESS_DEG)
    if seed.shape != (4,):
        raise InvalidInput("guess", seed.tolist(), "must be one vector of 4 angles")
    model, data, frame = robot.model, robot.data, robot.frame_id
    iterations = abs_err = iterates = None
    status = "converged"
    if method == "newton":
        result = newton.newton(
            model, data, frame, target, seed,
            tol=newton.DEFAULT_TOL if tol is None else tol,
            max_iter=newton.DEFAULT_MAX_ITER if max_iter is None else max_iter,
            respect_limits=respect_limits, record=record,
        )
        q, converged, status, iterations = result.q, result.converged, result.status, result.iterations
        iterates = result.iterates
    elif method == "paper":
        result = paper.paper_newton(
            model, data, frame, target, seed_deg,
            tol=paper.PAPER_TOL if tol is None else tol,
            max_iter=100_000 if max_iter is None else max_iter, record=record,
        )
        q, converged = np.radians(result.q_deg), result.converged
        status = "converged" if converged else "max_iter"
        iterations, abs_err = result.iterations, result.abs_err
        iterates = None if result.iterates_deg is None else np.radians(result.iterates_deg)
    elif method == "geometric":
        q, converged = geometric.paper_geometric(target, links), True
    elif method == "closest":
        q, converged = family.closest(target, seed, links).q, True
    else:
        q, converged = family.min_norm(target, links).q, True
    position_error = float(np.linalg.norm(endpoint_position(model, data, q, frame) - target))
    # The paper's answers are only as exact as its 1e-6 deg step stop allows.
    loose = method == "paper"
    verdict = validate(q, target, links, q_tol=1e-5 if loose else 1e-9, p_tol=1e-5 if loose else 1e-9) if check else None
    return SolveResult(
        method=method,
        target=target,
        q=np.asarray(q, dtype=float),
        converged=bool(converged),
        status=status,
        iterations=iterations,
        abs_err=abs_err,
        position_error=position_error,
        branch=None if verdict is None else verdict.branch,
        pitch=None if verdict is None else verdict.pitch,
        validated=None if verdict is None else verdict.ok,
        validation=verdict,
        iterates=iterates,
    )
