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

from dataclasses import dataclass

import numpy as np

from . import paper
from .checks import as_point, as_vector
from .errors import InvalidInput, RrrrPinError
from .ik import family
from .ik.batch import newton_batch
from .ik.family import Validation, validate
from .ik.newton import DEFAULT_MAX_ITER, DEFAULT_TOL, newton
from .kinematics.workspace import check_reachable
from .paper import geometric
from .paper.tables import PAPER_GUESS, PAPER_GUESS_DEG
from .robot.model import Robot, endpoint_position

__all__ = [
    "METHODS",
    "SolveResult",
    "solve",
    "solve_all",
]

METHODS = ("newton", "paper", "geometric", "closest", "min-norm")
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
        result = newton(
            model, data, frame, target, seed,
            tol=DEFAULT_TOL if tol is None else tol,
            max_iter=DEFAULT_MAX_ITER if max_iter is None else max_iter,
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
    return _result(robot, method, target, q, converged, status, iterations, abs_err, iterates, check)


def _result(robot, method, target, q, converged, status, iterations, abs_err, iterates, check) -> SolveResult:
    """The uniform result: Pinocchio's FK error and the family's verdict on ``q``."""
    q = np.asarray(q, dtype=float)
    position_error = float(np.linalg.norm(endpoint_position(robot.model, robot.data, q, robot.frame_id) - target))
    # The paper's answers are only as exact as its 1e-6 deg step stop allows.
    tol = 1e-5 if method == "paper" else 1e-9
    verdict = validate(q, target, robot.links, q_tol=tol, p_tol=tol) if check else None
    return SolveResult(
        method=method,
        target=target,
        q=q,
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


def solve_all(
    robot: Robot,
    targets,
    *,
    method: str = "newton",
    guesses_deg=None,
    tol: float | None = None,
    max_iter: int | None = None,
    respect_limits: bool = False,
    check: bool = True,
) -> list[SolveResult | RrrrPinError]:
    """Solve many targets; one entry per target: its result, or the error it raised.

    ``newton`` runs the vectorised :func:`rrrr_pin.batch.newton_batch` (targets it does
    not converge are retried by the single solver with its restarts); ``closest`` and
    ``min-norm`` run the family's batch searches; ``paper`` and ``geometric`` go one by
    one. A bad target does not stop the others.

    Args:
        targets: (N, 3) [m].
        guesses_deg: (N, 4) or (4,) seeds [deg] (default: the paper's guess).
        Other arguments as :func:`solve`.
    """
    if method not in METHODS:
        raise InvalidInput("method", method, f"is not one of {', '.join(METHODS)}")
    rows = list(targets)
    n = len(rows)
    guesses = as_vector(PAPER_GUESS_DEG if guesses_deg is None else guesses_deg, size=4, what="guesses")
    if guesses.shape not in ((4,), (n, 4)):
        raise InvalidInput("guesses", guesses.shape, f"must have shape (4,) or ({n}, 4)")
    guesses = np.broadcast_to(guesses, (n, 4))
    points = np.full((n, 3), np.nan)
    out: list = [None] * n
    reachable = []
    for i, row in enumerate(rows):  # each target on its own: a bad one does not stop the others
        try:
            points[i] = check_reachable(as_point(row, size=3, what="target"), robot.links)
            reachable.append(i)
        except RrrrPinError as exc:
            out[i] = exc
    idx = np.array(reachable, dtype=int)
    links = robot.links
    if method == "newton" and not respect_limits and len(idx):
        batch = newton_batch(points[idx], np.radians(guesses[idx]), links,
                             tol=DEFAULT_TOL if tol is None else tol,
                             max_iter=DEFAULT_MAX_ITER if max_iter is None else max_iter)
        for k, i in enumerate(idx):
            if batch.converged[k]:
                out[i] = _result(robot, method, points[i], batch.q[k], True, "converged",
                                 int(batch.iterations[k]), None, None, check)
        idx = np.array([i for i in idx if out[i] is None], dtype=int)
    elif method in ("closest", "min-norm") and len(idx):
        found = (family.closest_batch(points[idx], np.radians(guesses[idx]), links) if method == "closest"
                 else family.min_norm_batch(points[idx], links))
        for k, i in enumerate(idx):
            out[i] = _result(robot, method, points[i], found.q[k], True, "converged", None, None, None, check)
        idx = idx[:0]
    for i in idx:
        try:
            out[i] = solve(robot, points[i], method=method, guess_deg=guesses[i], tol=tol, max_iter=max_iter,
                           respect_limits=respect_limits, check=check)
        except RrrrPinError as exc:
            out[i] = exc
    return out
