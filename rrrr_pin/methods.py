"""One entry point for every IK method of the RRRR arm, a registry of the methods, one result type.

Methods (``METHODS``, in this order; :data:`REGISTRY` maps each name to its :class:`Method`):

* ``newton`` (default): the corrected damped Newton-pinv on Pinocchio data
  (:mod:`rrrr_pin.ik.newton`), validated against the closed-form family.
  Options: :class:`~rrrr_pin.ik.newton.NewtonOptions`.
* ``paper``: InvKin_Newton.m as printed (:mod:`rrrr_pin.paper`), degrees and all.
  Options: :class:`~rrrr_pin.paper.newton.PaperOptions`.
* ``geometric``: InvKin_Geometric.m as printed (last link horizontal, elbow up).
* ``closest``: the closed-form family member closest to the guess.
* ``min-norm``: the closed-form family member of least joint-vector norm.

Every method returns an :class:`~rrrr_pin.ik.result.IKResult` (a closed form is converged only within the arm's
tolerance: else ``inexact``). Radians and metres in and out (``q_deg`` is a convenience); the paper method's guess
may be given in degrees (``guess_deg``) so that its inputs are bit-exact.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import lru_cache
from types import MappingProxyType

import numpy as np
import pinocchio as pin

from .checks import as_point, as_vector, target_rows
from .errors import InvalidInput, RrrrPinError
from .ik import family
from .ik.batch import newton_batch
from .ik.family.arms import (
    closest_on,
    in_limits_many_on,
    min_norm_on,
    reachable_target,
    reported_branch,
    task_space_on,
    validate_answer,
)
from .ik.family.class_newton import newton_on
from .ik.newton import NewtonOptions
from .ik.result import IKResult, Status
from .ik.tolerance import arm_tolerances
from .paper import geometric
from .paper.newton import PaperOptions, paper_kernel
from .paper.tables import PAPER_GUESS, PAPER_GUESS_DEG
from .robot.model import Robot

__all__ = [
    "METHODS",
    "REGISTRY",
    "Method",
    "solve",
    "solve_all",
]


@dataclass(frozen=True)
class Method:
    """One entry of :data:`REGISTRY`.

    Attributes:
        name: the method's name (as in :data:`METHODS` and ``--method``).
        run: ``run(robot, target [m], seed [rad], seed_deg [deg], options, record) -> IKResult``
            on inputs :func:`solve` has already checked (no family validation yet); :func:`solve`
            passes ``seed_deg`` to the ``paper`` method only (None to the others, which do not read it).
        options: the method's options type (None: the method takes none).
        iterative: the method iterates (it reports iterations and can record iterates).
        validate_tol: the joint [rad] and position [m] tolerance its answers are validated to.
        summary: one line for help texts.
        as_printed: the paper's own method, reported as printed (no ``inexact`` status for its closed form).
    """

    name: str
    run: Callable[..., IKResult]
    options: type | None
    iterative: bool
    validate_tol: float
    summary: str
    as_printed: bool = False

    def make_options(self, options=None, *, tol=None, max_iter=None, respect_limits=None, limits_default=False):
        """:meth:`build_options`, cached when no options object is given (the common call)."""
        if options is None:
            if tol is None and max_iter is None and respect_limits is None and type(limits_default) is bool:
                key = (self.name, self.options, limits_default)  # the plainest call: a dict look-up
                found = _PLAIN.get(key)
                if found is None:
                    found = _PLAIN[key] = self.build_options(None, limits_default=limits_default)
                return found
            return _default_options(self, tol, max_iter, respect_limits, limits_default)
        return self.build_options(options, tol=tol, max_iter=max_iter, respect_limits=respect_limits,
                                  limits_default=limits_default)

    def build_options(self, options=None, *, tol=None, max_iter=None, respect_limits=None, limits_default=False):
        """The options to run with: ``options`` (or the defaults) with the old keywords applied.

        ``tol`` is ``tol_m`` [m] for ``newton`` and ``tol_deg`` [deg] for ``paper`` (an
        options object says which unambiguously); ``max_iter`` the iteration cap;
        ``respect_limits`` applies to ``newton``, ``closest`` and ``min-norm`` (True elsewhere
        raises); when neither it nor ``options`` is given, ``limits_default`` (the robot's)
        is used. Methods without a tolerance ignore ``tol`` and ``max_iter``, as they always did.
        Raises :class:`InvalidInput` for an options object of another method or a bad value.
        """
        if self.options is None:
            if options is not None:
                raise InvalidInput("options", options, f"are not taken by the {self.name} method")
            if respect_limits:
                raise InvalidInput("respect_limits", respect_limits, "applies to the newton method only")
            return None
        if options is None:
            options = self.options()
            if respect_limits is None and "respect_limits" in {f.name for f in dataclasses.fields(self.options)}:
                respect_limits = limits_default
        elif not isinstance(options, self.options):
            raise InvalidInput("options", options, f"must be a {self.options.__name__} for the {self.name} method")
        fields = {f.name for f in dataclasses.fields(self.options)}
        changes = {}
        if "max_iter" in fields:
            changes = {"tol_m" if "tol_m" in fields else "tol_deg": tol, "max_iter": max_iter}
        if "respect_limits" in fields:
            changes["respect_limits"] = respect_limits
        elif respect_limits:
            raise InvalidInput("respect_limits", respect_limits, "applies to newton, closest and min-norm only")
        changes = {k: v for k, v in changes.items() if v is not None}
        return dataclasses.replace(options, **changes) if changes else options


_PLAIN: dict = {}  # (method name, options type, limits_default) -> its default options (frozen: shared by threads)


@lru_cache(maxsize=256)
def _default_options(spec: Method, tol, max_iter, respect_limits, limits_default):
    """:meth:`Method.build_options` without an options object, cached (options are frozen)."""
    return spec.build_options(None, tol=tol, max_iter=max_iter, respect_limits=respect_limits,
                              limits_default=limits_default)


def _run_newton(robot, target, seed, seed_deg, options, record) -> IKResult:
    # held joints (a wrist roll) stay at neutral; on a URDF arm of the class a failed attempt restarts from
    # the closed-form member nearest the seed (rrrr_pin.ik.family.class_newton)
    return newton_on(robot, target, seed, options, record=record)


def _paper_arm_only(robot: Robot, method: str) -> None:
    if robot.links is None:
        raise InvalidInput("method", method, "is the paper's own method for its RRRR arm; use newton, closest or "
                           "min-norm for this robot")


def _run_paper(robot, target, seed, seed_deg, options, record) -> IKResult:
    _paper_arm_only(robot, "paper")
    return paper_kernel(robot.model, robot.thread_data(), robot.frame_id, target, seed_deg, options, record=record)


def _closed_form(method: str, q, target, solution=None) -> IKResult:
    """An unvalidated closed-form answer (``residual`` NaN: :func:`_finish` measures it) from a family member."""
    facts = {} if solution is None else dict(branch=solution.branch, pitch=solution.pitch, distance=solution.distance,
                                             details=getattr(solution, "details", None))
    return IKResult(q=np.asarray(q, dtype=float), status=Status.CONVERGED, iterations=None, residual=float("nan"),
                    method=method, target=target, **facts)


def _run_geometric(robot, target, seed, seed_deg, options, record) -> IKResult:
    _paper_arm_only(robot, "geometric")
    return _closed_form("geometric", geometric.paper_geometric(target, robot.links), target)


@dataclass(frozen=True)
class FamilyOptions:
    """Options of the closed-form family methods (``closest``, ``min-norm``).

    Attributes:
        respect_limits: answer only with members inside the URDF's joint limits (the
            default for a URDF arm; the paper's arm has +-pi, where every member is inside).
    """

    respect_limits: bool = True


def _run_closest(robot, target, seed, seed_deg, options, record) -> IKResult:
    found = closest_on(robot, target, seed, limits=options.respect_limits)
    return _closed_form("closest", found.q, target, found)


def _run_min_norm(robot, target, seed, seed_deg, options, record) -> IKResult:
    found = min_norm_on(robot, target, limits=options.respect_limits)
    return _closed_form("min-norm", found.q, target, found)


REGISTRY: Mapping[str, Method] = MappingProxyType({
    m.name: m
    for m in (
        Method("newton", _run_newton, NewtonOptions, True, 1e-9, "corrected damped Newton (LM) on Pinocchio"),
        # The paper's answers are only as exact as its 1e-6 deg step stop allows.
        Method("paper", _run_paper, PaperOptions, True, 1e-5, "InvKin_Newton.m as printed (degrees)", True),
        Method("geometric", _run_geometric, None, False, 1e-9, "InvKin_Geometric.m (one branch)", True),
        Method("closest", _run_closest, FamilyOptions, False, 1e-9, "the family member nearest the guess"),
        Method("min-norm", _run_min_norm, FamilyOptions, False, 1e-9, "the family member of least norm"),
    )
})
"""Method name -> :class:`Method`, in the order of :data:`METHODS`."""

METHODS = tuple(REGISTRY)
"""The method names: ``("newton", "paper", "geometric", "closest", "min-norm")``."""


def _method(method: str) -> Method:
    spec = REGISTRY.get(method) if isinstance(method, str) else None
    if spec is None:
        raise InvalidInput("method", method, f"is not one of {', '.join(METHODS)}")
    return spec


def _finish(robot: Robot, spec: Method, result: IKResult, check: bool, asked=None) -> IKResult:
    """Pinocchio's FK error of the answer [m] and the family's verdict on it (``check``); ``asked``: ``branch=``."""
    q = result.q
    changes = {}
    if math.isnan(result.residual):  # closed forms (iterative methods measured theirs): converged only within tol
        pin.forwardKinematics(robot.model, data := robot.thread_data(), q)
        position = pin.updateFramePlacement(robot.model, data, robot.frame_id).translation
        changes["residual"] = error = float(np.linalg.norm(position - result.target))
        if not spec.as_printed and result.status is Status.CONVERGED and not error <= arm_tolerances(
                robot.model, robot.frame_id)[1]:
            changes["status"] = Status.INEXACT
    if check:
        verdict = validate_answer(robot, q, result.target, tol=spec.validate_tol)
        if verdict is not None:
            branch = verdict.branch if asked is None else reported_branch(robot, q, result.target, verdict, asked)
            changes.update(validation=verdict, branch=branch, pitch=verdict.pitch)
    return result.evolve(**changes) if changes else result


def solve(
    robot: Robot,
    target,
    *,
    method: str = "newton",
    guess=None,
    guess_deg=None,
    options=None,
    record: bool = False,
    check: bool = True,
    tol: float | None = None,
    max_iter: int | None = None,
    respect_limits: bool | None = None,
    pitch: float | None = None,
    branch=None,
) -> IKResult:
    """Solve the position IK of ``robot``'s endpoint for ``target`` [m] with ``method``.

    Args:
        robot: from :func:`rrrr_pin.robot.model.load`.
        target: (3,) [m].
        method: one of :data:`METHODS`.
        guess: seed (4,) [rad] for ``newton``, ``paper`` and ``closest``
            (default: :data:`PAPER_GUESS`). Not with ``guess_deg``.
        guess_deg: the same seed in degrees.
        options: the method's options, :class:`~rrrr_pin.ik.newton.NewtonOptions` or
            :class:`~rrrr_pin.paper.newton.PaperOptions` (the unambiguous way to set them).
        record: keep the iterates [rad] of iterative methods.
        check: validate the answer against the closed-form family (sets ``validation``,
            ``branch`` and ``pitch``).
        tol: older shorthand: ``newton``: residual tolerance ``tol_m`` [m] (default 1e-10);
            ``paper``: step-norm tolerance ``tol_deg`` [deg] (default 1e-6).
        max_iter: older shorthand for the options' iteration cap (default 100 for
            ``newton``, 100000 for ``paper``).
        respect_limits: older shorthand: ``newton`` keeps iterates inside the URDF's joint limits.
        pitch: fix the redundancy: the last link's pitch t2 + t3 + t4 [rad] (``identify``'s), the
            answer being the exact closed-form member there; ``branch``: ``"front,up"``/``"front/up"``
            or a Branch. ``newton``, ``closest``, ``min-norm`` only: see
            :func:`rrrr_pin.ik.family.arms.task_space_on` (an infeasible pitch: InvalidInput with the windows).

    Returns:
        An :class:`~rrrr_pin.ik.result.IKResult`; its ``residual`` is Pinocchio's
        |FK(q) - target| [m] at the returned q.

    Raises:
        Unreachable: the target is outside the workspace.
        NoSolution: ``geometric``'s branch has no solution for this target.
        InvalidInput: an unknown method, a malformed target or guess, bad options.
    """
    spec = _method(method)
    robot = _robot(robot)
    opts = spec.make_options(options, tol=tol, max_iter=max_iter, respect_limits=respect_limits,
                             limits_default=robot.respect_limits)
    if guess is not None and guess_deg is not None:
        raise InvalidInput("guess", (guess, guess_deg), "give guess (rad) or guess_deg, not both")
    target = reachable_target(robot, target)
    nq = robot.model.nq
    if guess_deg is not None:
        seed_deg = as_point(guess_deg, size=nq, what="guess")
        seed = np.radians(seed_deg)
    else:
        seed = default_guess(robot) if guess is None else as_point(guess, size=nq, what="guess")
        seed_deg = None  # the paper's method alone reads it
        if spec.name == "paper":
            seed_deg = np.array(PAPER_GUESS_DEG) if guess is None and robot.links is not None else np.degrees(seed)
    if pitch is not None or branch is not None:
        limits = bool(getattr(opts, "respect_limits", False))
        return _finish(robot, spec, task_space_on(robot, method, target, seed, limits=limits, pitch=pitch,
                       branch=branch, tol=spec.validate_tol,
                       newton=lambda s: spec.run(robot, target, s, np.degrees(s), opts, record)), check, branch)
    return _finish(robot, spec, spec.run(robot, target, seed, seed_deg, opts, record), check)


def _robot(robot) -> Robot:  # the one check of the robot argument
    if not isinstance(robot, Robot):
        raise InvalidInput("robot", type(robot).__name__, "must be a rrrr_pin.Robot (from rrrr_pin.load)")
    return robot


def default_guess(robot: Robot) -> np.ndarray:
    """The default seed [rad]: the paper driver's guess for the paper's arm, else the neutral q inside the limits."""
    if robot.links is not None:
        return np.array(PAPER_GUESS)
    q = pin.neutral(robot.model)
    return np.clip(q, robot.model.lowerPositionLimit, robot.model.upperPositionLimit)


def solve_all(
    robot: Robot,
    targets,
    *,
    method: str = "newton",
    guesses_deg=None,
    options=None,
    check: bool = True,
    tol: float | None = None,
    max_iter: int | None = None,
    respect_limits: bool | None = None,
) -> list[IKResult | RrrrPinError]:
    """Solve many targets; one entry per target: its :class:`IKResult`, or the error it raised.

    ``newton`` runs the vectorised :func:`rrrr_pin.ik.batch.newton_batch` on the paper's arm (what it
    does not converge goes to the single solver); ``closest`` and ``min-norm`` run the family's batch
    searches (inside the joint limits: the arm's closed form, ``robot.family.best_many``); the rest go
    one by one. A bad target does not stop the others. ``targets`` (N, 3) [m]; ``guesses_deg`` (N, nq)
    or (nq,) seeds [deg] (default: the paper's guess, or the arm's neutral q); the rest as :func:`solve`.
    """
    spec = _method(method)
    robot = _robot(robot)
    opts = spec.make_options(options, tol=tol, max_iter=max_iter, respect_limits=respect_limits,
                             limits_default=robot.respect_limits)
    rows = target_rows(targets)
    n = len(rows)
    nq = robot.model.nq
    default = PAPER_GUESS_DEG if robot.links is not None else np.degrees(default_guess(robot))
    guesses = as_vector(default if guesses_deg is None else guesses_deg, size=nq, what="guesses")
    if guesses.shape not in ((nq,), (n, nq)):
        raise InvalidInput("guesses", guesses.shape, f"must have shape ({nq},) or ({n}, {nq})")
    guesses = np.broadcast_to(guesses, (n, nq))
    points = np.full((n, 3), np.nan)
    out: list = [None] * n
    reachable = []
    for i, row in enumerate(rows):  # each target on its own: a bad one does not stop the others
        try:
            points[i] = reachable_target(robot, row)
            reachable.append(i)
        except RrrrPinError as exc:
            out[i] = exc
    idx = np.array(reachable, dtype=int)
    links = robot.links
    if method in ("closest", "min-norm") and opts.respect_limits and robot.family is not None and len(idx):
        seeds = np.zeros((len(idx), nq)) if method == "min-norm" else np.radians(guesses[idx])
        for i, found in zip(idx, in_limits_many_on(robot, points[idx], seeds), strict=True):
            out[i] = found if isinstance(found, RrrrPinError) else _finish(
                robot, spec, _closed_form(method, found.q, points[i], found), check)
        idx = idx[:0]
    elif links is not None and method == "newton" and not opts.respect_limits and len(idx):  # (another arm: 1 by 1)
        batch = newton_batch(points[idx], np.radians(guesses[idx]), links,
                             tol=opts.tol_m, max_iter=opts.max_iter, damping=opts.damping)
        for k, i in enumerate(idx):
            if batch.status[k] is Status.CONVERGED:
                row = IKResult(q=batch.q[k], status=Status.CONVERGED, iterations=int(batch.iterations[k]),
                               residual=float(batch.residual[k]), method=method, target=points[i])
                out[i] = _finish(robot, spec, row, check)
        idx = np.array([i for i in idx if out[i] is None], dtype=int)
    elif links is not None and method in ("closest", "min-norm") and len(idx):
        found = (family.closest_batch(points[idx], np.radians(guesses[idx]), links) if method == "closest"
                 else family.min_norm_batch(points[idx], links))
        for k, i in enumerate(idx):
            b = int(found.branch[k])
            row = IKResult(q=found.q[k], status=Status.CONVERGED, iterations=None, residual=float("nan"),
                           method=method, target=points[i], branch=family.BRANCHES[b] if b >= 0 else None,
                           pitch=float(found.pitch[k]) if b >= 0 else None, distance=float(found.distance[k]))
            out[i] = _finish(robot, spec, row, check)
        idx = idx[:0]
    for i in idx:  # one by one, on the inputs checked above
        seed_deg = np.array(guesses[i])
        try:
            result = spec.run(robot, points[i], np.radians(seed_deg), seed_deg, opts, False)
            out[i] = _finish(robot, spec, result, check)
        except RrrrPinError as exc:
            out[i] = exc
    return out
