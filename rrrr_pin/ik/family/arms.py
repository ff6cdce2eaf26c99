"""The closed forms on a loaded :class:`~rrrr_pin.robot.model.Robot`: the paper's arm or any detected arm.

Also the task-space choices of :func:`rrrr_pin.methods.solve`: the member at a given pitch
(:func:`at_pitch_on`), the search restricted to one branch (:func:`on_branch_on`).

The paper's arm (``robot.links``) takes the family directly (its limits are +-pi, so every
member is inside them). Another arm of the class (``robot.arm``) takes the family in its
base frame, inside its joint limits when ``limits`` (:mod:`.limited`), mapped to the
robot's joints (held joints at neutral). Where the detected axes are parallel only within
the detection tolerance, the closed-form answer is polished by Newton on the full model
and the distance it moved is reported. Targets [m] in the world, angles [rad].
"""

from __future__ import annotations

import math

import numpy as np

from ...angles import wrap
from ...checks import as_point, as_scalar
from ...errors import InvalidInput, NoSolution
from ...ik.newton import NewtonOptions, newton_kernel
from ...ik.result import IKResult, Status, Validation
from ...kinematics.closed_form import Member
from ...kinematics.planar import BRANCHES, ELBOWS, SHOULDERS, Branch
from ...kinematics.workspace import check_reachable, workspace_of
from ...robot.model import Robot
from .branches import arm_of, identify, pitch_windows, solutions_at_pitch
from .correct import correct_at_pitch
from .limited import outside_limits
from .search import closest, min_norm
from .validate import angle_distance, certify_batch, validate, validate_checked

__all__ = ["ClosedForm", "reachable_target", "to_robot_q", "closest_on", "min_norm_on", "in_limits_many_on",
           "validate_on", "validate_answer", "certify_batch_on", "as_branch", "at_pitch_on", "on_branch_on",
           "lies_on_branch",
           "reported_branch", "task_space_on",
           "TASK_SPACE_METHODS", "POLISH_BOUND", "exact_closed_form"]

POLISH_BOUND = 1e-11
"""FK error of a detected geometry [m per m of reach, at least 1 m] above which answers are polished by Newton
(a tenth of the solvers' 1e-10 m: below it the closed form is as exact as Newton would make it)."""

ClosedForm = Member
"""A closed-form answer on a robot (q: the robot's nq [rad]): the one family-member type, :class:`Member`."""


def reachable_target(robot: Robot, target) -> np.ndarray:
    """The target (3,) [m] checked: in the workspace for a closed-form arm, finite for any other."""
    if robot.links is not None:
        return check_reachable(target, robot.links)
    point = as_point(target, size=3, what="target")
    if robot.arm is not None:
        workspace_of(robot.arm.geometry).check(*robot.arm.to_base(point).tolist())
    return point


def to_robot_q(robot: Robot, q4: np.ndarray) -> np.ndarray:
    """The robot's q (nq,) [rad] for the arm's four joint angles ``q4`` [rad] (held joints at neutral)."""
    return np.asarray(q4, dtype=float) if robot.model.nq == 4 else robot.family.robot_q(q4)


def exact_closed_form(robot: Robot) -> bool:
    """Whether the detected geometry's FK error is below :data:`POLISH_BOUND`: its answers need no polish."""
    return robot.arm.fk_error <= POLISH_BOUND * max(1.0, robot.arm.geometry.reach)


def _polish(robot: Robot, target: np.ndarray, q: np.ndarray, limits: bool):
    """Newton on the full model from a closed-form answer; (q, details with the distance moved [rad])."""
    if exact_closed_form(robot):
        return q, None
    options = NewtonOptions(restarts=0, respect_limits=limits)
    chain = robot.solver  # without the held joints (a wrist roll): they stay exactly at neutral
    if chain is None:
        polished = newton_kernel(robot.model, robot.thread_data(), robot.frame_id, target, q, options)
    else:
        polished = newton_kernel(chain.model, chain.thread_data(), chain.frame_id, target, chain.restrict(q), options)
        polished = polished.evolve(q=chain.expand(polished.q))
    moved = float(np.linalg.norm(polished.q - q))
    return polished.q, {"polish_moved_rad": moved, "polish_status": str(polished.status)}


def _in_limits(robot: Robot, target: np.ndarray, seed4, branch: Branch | None = None):
    """The in-limit member nearest ``seed4`` (the arm's four joints) [rad] from the robot's family; else NoSolution."""
    family = robot.family
    found = family.best(family.to_base(target), seed4, branch=branch)
    if found is None:
        raise outside_limits(target, robot.arm.names, family.lower, family.upper, branch)
    return found


def _on_arm(robot: Robot, target: np.ndarray, seed4, limits: bool, least: bool) -> ClosedForm:
    arm = robot.require_arm()
    if limits:
        q4, branch, pitch, distance = _in_limits(robot, target, np.zeros(4) if least else seed4)
        q, details = _polish(robot, target, robot.family.robot_q(q4), limits)
        return ClosedForm(q, branch, pitch, distance, details)
    point = arm.to_base(target)
    found = min_norm(point, arm.geometry) if least else closest(point, seed4, arm.geometry)
    q, details = _polish(robot, target, to_robot_q(robot, found.q), limits)
    return ClosedForm(q, found.branch, found.pitch, found.distance, details)


def in_limits_many_on(robot: Robot, targets: np.ndarray, seeds: np.ndarray) -> list:
    """The in-limit member nearest each seed, for many checked targets (N, 3) [m] and seeds (N, nq) [rad] at once.

    One entry per target: a :class:`ClosedForm` (polished where the detected geometry asks for
    it), or the :class:`NoSolution` that :func:`closest_on` would raise. The vectorised engine
    (:meth:`~rrrr_pin.kinematics.closed_form.ArmFamily.best_many`), the same answers as one by one.
    """
    family = robot.family
    found = family.best_many(family.to_base(targets), family.arm_q(seeds))
    out: list = []
    for k, target in enumerate(targets):
        b = int(found.branch[k])
        if b < 0:
            try:
                _in_limits(robot, target, family.arm_q(seeds[k]))
            except NoSolution as exc:
                out.append(exc)
                continue
        q, details = _polish(robot, target, family.robot_q(found.q[k]), True)
        out.append(ClosedForm(q, BRANCHES[b], float(found.pitch[k]), float(found.distance[k]), details))
    return out


def closest_on(robot: Robot, target: np.ndarray, seed: np.ndarray, *, limits: bool) -> ClosedForm:
    """The family member nearest the robot's ``seed`` (nq,) [rad], inside the joint limits when ``limits``."""
    if robot.links is not None and not limits:
        found = closest(target, seed, robot.links)
        return ClosedForm(found.q, found.branch, found.pitch, found.distance, None)
    robot.require_arm()  # before indexing the seed with the arm's joints
    return _on_arm(robot, target, np.asarray(seed)[list(robot.arm_q_index)], limits, least=False)


def min_norm_on(robot: Robot, target: np.ndarray, *, limits: bool) -> ClosedForm:
    """The family member of least ||q||, inside the joint limits when ``limits``."""
    if robot.links is not None and not limits:
        found = min_norm(target, robot.links)
        return ClosedForm(found.q, found.branch, found.pitch, found.distance, None)
    return _on_arm(robot, target, None, limits, least=True)


def validate_on(robot: Robot, q: np.ndarray, target: np.ndarray, *, tol: float) -> Validation | None:
    """The family's verdict on the robot's answer ``q`` [rad] (None for an arm outside the class).

    For a detected arm the four arm joints are judged in its base frame, with the
    tolerance widened by what the detected geometry's own FK error allows.
    """
    if robot.links is not None:
        return validate(q, target, robot.links, q_tol=tol, p_tol=tol)
    arm = robot.arm
    if arm is None:
        return None
    slack = arm.fk_error / max(arm.geometry.reach, 1e-300)
    q4 = np.asarray(q, dtype=float)[list(robot.arm_q_index)]
    scale = min(arm.geometry.a2, arm.geometry.a3, arm.geometry.a4)
    return validate(q4, arm.to_base(target), arm.geometry, q_tol=tol + 10.0 * arm.fk_error / scale,
                     p_tol=tol + 2.0 * slack)


_FLOAT64 = np.dtype(np.float64)


def validate_answer(robot: Robot, q: np.ndarray, target: np.ndarray, *, tol: float) -> Validation | None:
    """:func:`validate_on` for a solver's own answer ``q`` [rad] to a checked ``target`` (3,) [m]: the same verdict.

    On the paper's arm a finite float q (4,) is judged without the boundary checks
    (:func:`~rrrr_pin.ik.family.validate.validate_checked`), on the geometry the Robot carries
    (``robot.arm.geometry``, the paper arm's own); anything else goes to :func:`validate_on`.
    """
    if robot.links is not None and type(q) is np.ndarray and q.dtype is _FLOAT64 and q.shape == (4,):
        a, b, c, d = q.tolist()
        if math.isfinite(a + b + c + d):  # all finite (finite ones whose sum overflows: validate_on, same verdict)
            return validate_checked(q, target, robot.arm.geometry, q_tol=tol, p_tol=tol)
    return validate_on(robot, q, target, tol=tol)


def certify_batch_on(robot: Robot, q: np.ndarray, targets: np.ndarray, *, tol: float):
    """:func:`~rrrr_pin.ik.family.validate.certify_batch` on a robot: the paper's arm only (others: all False).

    ``q`` (N, 4) [rad], ``targets`` (N, 3) [m], already checked; returns ``(ok, branch, pitch)``.
    """
    n = len(q)
    if robot.links is None or n == 0:
        return np.zeros(n, dtype=bool), np.full(n, -1), np.full(n, np.nan)
    return certify_batch(q, targets, robot.links, tol=tol)



# ----------------------------------------------------------------------------- task-space options


def as_branch(value) -> Branch | None:
    """A :class:`Branch` from ``value``: a Branch, ``"front,up"``, ``"front/up"`` or ``("front", "up")``; None passes.

    The shoulder comes first (front|back), then the elbow (up|down); case and spaces are ignored.
    """
    if value is None or isinstance(value, Branch):
        return value
    parts = None
    if isinstance(value, str):
        text = value.strip().lower()
        for sep in (",", "/"):
            if sep in text:
                parts = [p.strip() for p in text.split(sep)]
                break
    elif isinstance(value, (tuple, list)) and all(isinstance(p, str) for p in value):
        parts = [p.strip().lower() for p in value]
    if parts is None or len(parts) != 2 or parts[0] not in SHOULDERS or parts[1] not in ELBOWS:
        raise InvalidInput("branch", value, f"must be shoulder,elbow with shoulder {'|'.join(SHOULDERS)} and "
                           f"elbow {'|'.join(ELBOWS)} (e.g. 'front,up' or 'front/up')")
    return Branch(parts[0], parts[1])


def _arm_index(robot: Robot) -> list[int]:
    return list(range(4)) if robot.links is not None else list(robot.arm_q_index)


def _members(robot: Robot, target: np.ndarray, pitch: float, seed: np.ndarray, limits: bool) -> dict:
    """Branch -> the robot's q (nq,) [rad] of each family member at ``pitch`` [rad] (inside the limits if asked).

    The paper's arm without limits takes the family directly; with limits (a URDF of the
    paper's arm with joint limits, too) only the members inside them count (:mod:`.limited`).
    """
    if robot.links is not None and not limits:
        return solutions_at_pitch(target, pitch, robot.links, seed=seed)
    arm = robot.require_arm()
    seed4 = np.asarray(seed, dtype=float)[_arm_index(robot)]
    family = robot.family
    found = (family.members(family.to_base(target), pitch, seed4=seed4) if limits
             else solutions_at_pitch(arm.to_base(target), pitch, arm.geometry, seed=seed4))
    return {b: to_robot_q(robot, q) for b, q in found.items()}


def _distance(robot: Robot, q: np.ndarray, seed: np.ndarray, limits: bool) -> float:
    """||q - seed|| over the arm's joints [rad]: wrapped, or plain where limits make the joint values absolute."""
    idx = _arm_index(robot)
    d = q[idx] - seed[idx] if limits else angle_distance(q[idx], seed[idx])
    return float(np.linalg.norm(d))


def _windows_text(robot: Robot, target: np.ndarray, shoulders, limits: bool) -> str:
    """The pitch windows [deg] of each shoulder in ``shoulders`` (and, with limits, the sampled ones inside them)."""
    if robot.links is not None:
        geometry, point = robot.links, target
    else:
        geometry, point = robot.arm.geometry, robot.arm.to_base(target)
    parts = []
    for shoulder in shoulders:
        spans = pitch_windows(point, geometry, shoulder=shoulder)
        parts.append(f"{shoulder} shoulder " + (", ".join(
            f"[{math.degrees(a):.6g}, {math.degrees(b):.6g}]" for a, b in spans) or "none"))
    text = "; ".join(parts) + " deg"
    if limits:  # the joint limits cut the windows: the in-limit set, computed
        family = robot.family
        spans = family.intervals(family.to_base(target))
        runs = [f"[{math.degrees(wrap(lo)):.6g}, {math.degrees(wrap(lo) + hi - lo):.6g}] ({b})"
                for b, pieces in spans.items() if b.shoulder in shoulders for lo, hi in pieces if hi > lo]
        text += f" (ignoring the joint limits); inside them {', '.join(runs) or 'none'} deg"
    return text


def at_pitch_on(robot: Robot, target: np.ndarray, pitch: float, seed: np.ndarray, *, limits: bool,
                branch: Branch | None = None, least: bool = False) -> ClosedForm:
    """The family member at pitch ``pitch`` [rad]: on ``branch``, else the one nearest ``seed`` (``least``: q = 0).

    ``target`` [m] is checked already; ``seed`` (nq,) [rad]; ``limits``: only members inside
    the joint limits (any arm with them, the paper's arm from a URDF with limits too). The
    answer is the closed form, corrected at that pitch on a detected arm (:mod:`.correct`).
    Raises :class:`InvalidInput` naming the pitch [deg] and the feasible windows [deg] (inside
    the limits too) when no member (on ``branch``) exists there.
    """
    pitch = as_scalar(pitch, what="pitch")
    if robot.links is None or limits:
        robot.require_arm()
    found = _members(robot, target, pitch, seed, limits)
    if branch is not None:
        found = {b: q for b, q in found.items() if b == branch}
    if not found:
        where = f" on branch {branch}" if branch is not None else ""
        inside = " inside the joint limits" if limits else ""
        shoulders = [branch.shoulder] if branch is not None else list(SHOULDERS)
        raise InvalidInput("pitch", f"{math.degrees(pitch):.6g} deg", f"({pitch:.9g} rad) has no solution{where}"
                           f"{inside} for target {[float(v) for v in target]}; feasible pitch windows: "
                           f"{_windows_text(robot, target, shoulders, limits)}")
    origin = np.zeros_like(seed) if least else seed
    branch, q = min(found.items(), key=lambda item: (_distance(robot, item[1], origin, limits),
                                                        BRANCHES.index(item[0])))
    q, details = correct_at_pitch(robot, target, q, pitch, bound=POLISH_BOUND)  # a detected arm's final correction
    return ClosedForm(q, branch, float(wrap(pitch)), _distance(robot, q, origin, limits), details)


def _on_branch_in_limits(robot: Robot, target, origin, branch: Branch) -> ClosedForm | None:
    """The in-limit member of ``branch`` nearest ``origin`` (nq,) [rad] (None: there is none)."""
    family = robot.family
    found = family.best(family.to_base(target), family.arm_q(origin), branch=branch)
    if found is None:
        return None
    q4, found_branch, pitch, distance = found
    q, details = _polish(robot, target, family.robot_q(q4), True)  # the final correction, as every closed form's
    return ClosedForm(q, found_branch, pitch, distance, details)


def on_branch_on(robot: Robot, target: np.ndarray, seed: np.ndarray, branch: Branch, *, limits: bool,
                 least: bool = False) -> ClosedForm:
    """The member of ``branch`` nearest ``seed`` (nq,) [rad] (``least``: nearest q = 0), inside the limits if asked.

    ``limits`` applies to any arm with limits (the paper's arm from a URDF with limits too).
    Raises :class:`NoSolution` when that branch has no member for the target [m] (inside the limits).
    """
    origin = np.zeros_like(seed) if least else seed
    found = None
    if robot.links is not None and not limits:
        hit = closest(target, origin, robot.links, branch=branch)
        if hit.branch == branch:
            found = ClosedForm(hit.q, hit.branch, hit.pitch, hit.distance, None)
    elif limits:
        robot.require_arm()
        found = _on_branch_in_limits(robot, target, origin, branch)
    else:
        arm = robot.require_arm()
        hit = closest(arm.to_base(target), origin[_arm_index(robot)], arm.geometry, branch=branch)
        if hit.branch == branch:
            q, details = _polish(robot, target, to_robot_q(robot, hit.q), False)
            found = ClosedForm(q, hit.branch, hit.pitch, hit.distance, details)
    if found is None:
        inside = " inside the joint limits" if limits else ""
        raise NoSolution(f"target {[float(v) for v in target]} has no solution on branch {branch}{inside}",
                         target=target)
    return found


def lies_on_branch(robot: Robot, q: np.ndarray, target: np.ndarray, branch, *, tol: float) -> bool:
    """Whether the answer ``q`` (nq,) [rad] to ``target`` [m] is also ``branch``'s member at its pitch (to ``tol`` rad).

    Where branches meet, an answer is on both: the elbow straight or folded (both elbows),
    the target on the base axis (both shoulders); a validator labels it one way only. Such a
    q is singular, its joints resolved to ~sqrt(rounding) only: ``tol`` is widened by that.
    """
    arm = robot.arm
    if arm is None:
        return False
    q4 = np.asarray(q, dtype=float)[_arm_index(robot)]
    geometry, point = (robot.links, target) if robot.links is not None else (arm.geometry, arm.to_base(target))
    g = arm_of(geometry)
    member = solutions_at_pitch(point, identify(q4, g)[1], g, seed=q4).get(as_branch(branch))
    resolution = 10.0 * math.sqrt(1e-15 * g.reach / min(g.a2, g.a3, g.a4))  # as validate's singular tolerance
    return member is not None and float(np.max(np.abs(angle_distance(member, q4)))) <= tol + resolution


def reported_branch(robot: Robot, q: np.ndarray, target: np.ndarray, verdict: Validation, asked) -> Branch:
    """``asked`` (``branch=``, any spelling) where the answer ``q`` [rad] lies on it too, else ``verdict``'s branch."""
    asked = as_branch(asked)
    if asked is None or asked == verdict.branch or not verdict.ok:
        return verdict.branch
    return asked if lies_on_branch(robot, q, target, asked, tol=verdict.joint_tolerance) else verdict.branch


TASK_SPACE_METHODS = ("newton", "closest", "min-norm")
"""The methods that take ``pitch`` and ``branch`` (:func:`task_space_on`)."""


def task_space_on(robot: Robot, method: str, target: np.ndarray, seed: np.ndarray, *, limits: bool, pitch=None,
                  branch=None, newton=None, tol: float = 1e-9) -> IKResult:
    """``method``'s answer with the redundancy fixed by ``pitch`` [rad] and/or restricted to ``branch``.

    With ``pitch``: the exact closed-form member at that pitch (:func:`at_pitch_on`) on
    ``branch`` if given, else among the branches there the one nearest ``seed`` (``newton``,
    ``closest``) or of least norm (``min-norm``); not iterated or polished, so its pitch is
    ``pitch`` to rounding. With ``branch`` only: ``closest`` and ``min-norm`` search that
    branch only (:func:`on_branch_on`); ``newton`` (``newton(seed) -> IKResult``) keeps its
    own answer when that is on the branch (validated to ``tol``), else starts again from
    the branch's member nearest ``seed`` (converged there at once). Unvalidated results
    (``residual`` NaN for closed forms): :func:`rrrr_pin.methods.solve` finishes them.
    Raises :class:`InvalidInput` for another method, a bad branch or an infeasible pitch,
    :class:`NoSolution` when the branch has no member.
    """
    if method not in TASK_SPACE_METHODS:
        what, value, unit = ("pitch", pitch, "") if pitch is not None else ("branch", branch, "")
        if pitch is not None and isinstance(pitch, (int, float, np.floating)) and math.isfinite(pitch):
            value, unit = f"{math.degrees(pitch):.6g} deg", f"({float(pitch):.9g} rad) "
        raise InvalidInput(what, value, f"{unit}applies to the methods {', '.join(TASK_SPACE_METHODS)} only")
    branch = as_branch(branch)
    least = method == "min-norm"
    if pitch is not None:
        found = at_pitch_on(robot, target, pitch, seed, limits=limits, branch=branch, least=least)
    elif method == "newton":
        first = newton(seed)
        verdict = validate_on(robot, first.q, target, tol=tol) if first.converged else None
        if verdict is not None and verdict.ok and (verdict.branch == branch or lies_on_branch(
                robot, first.q, target, branch, tol=verdict.joint_tolerance)):
            return first
        return newton(on_branch_on(robot, target, seed, branch, limits=limits).q)
    else:
        found = on_branch_on(robot, target, seed, branch, limits=limits, least=least)
    return IKResult(q=np.asarray(found.q, dtype=float), status=Status.CONVERGED, iterations=None,
                    residual=float("nan"), method=method, target=target, branch=found.branch, pitch=found.pitch,
                    distance=found.distance, details=found.details)
