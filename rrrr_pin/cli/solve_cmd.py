"""``rrrr-pin solve X Y Z`` and ``rrrr-pin solve --batch FILE``: IK on the command line.

Angles on the command line and in ``q_deg`` are degrees; positions are metres.
``--json`` prints one object per target with the fields ``method``, ``target``,
``q_deg``, ``q_rad``, ``iterations``, ``abs_err``, ``position_error``, ``converged``,
``status``, ``branch``, ``pitch_deg``, ``validated`` (and ``line`` in a batch), made by
:func:`rrrr_pin.ik.result.to_json` (a stable contract: fields are added, never renamed).
Exit 0 when every target is solved, 1 when one is not, 2 for bad input.
"""

from __future__ import annotations

import math
import sys
from typing import TYPE_CHECKING

from ..errors import InvalidInput
from .batch_stream import result_json, run_stream
from .common import MAX_BATCH_ROWS, METHOD_NAMES, finite_float, num, positive_float, positive_int, print_json
from .robot_args import add_robot_options, limits_from_args, robot_from_args, robot_notes

if TYPE_CHECKING:
    from ..ik.result import IKResult

__all__ = ["register", "run"]


def solve(robot, target, **options) -> IKResult:
    """:func:`rrrr_pin.methods.solve`, imported on first use (the parser and ``--help`` need no numpy)."""
    from ..methods import solve as solve_target

    return solve_target(robot, target, **options)


def register(sub) -> None:
    """Add the ``solve`` sub-command."""
    parser = sub.add_parser("solve", help="solve the IK of a target position (x y z in metres)")
    parser.add_argument("xyz", nargs="*", type=finite_float, metavar="X Y Z", help="target position [m]")
    parser.add_argument("--batch", metavar="FILE",
                        help="CSV with header x,y,z (and optionally q1,q2,q3,q4 guesses in degrees); '-' = stdin")
    parser.add_argument("--method", choices=METHOD_NAMES, default="newton", help="IK method (default: newton)")
    parser.add_argument("--guess", nargs=4, type=finite_float, metavar=("Q1", "Q2", "Q3", "Q4"),
                        help="initial guess in degrees (default: the paper's -30 0 -30 60; a URDF arm: "
                             "its neutral configuration inside the limits)")
    parser.add_argument("--pitch", type=finite_float, metavar="DEG",
                        help="newton, closest, min-norm: solve at this pitch of the last link in degrees "
                             "(modulo 360) "
                             "(the arm-plane angle sum t2+t3+t4 that pitch_deg reports; the paper's arm: "
                             "q2+q3+q4; 0 = horizontal, > 0 = the tool above the wrist): "
                             "the exact closed-form member there, on --branch if given, else the branch nearest "
                             "the guess (min-norm: of least norm); an infeasible pitch is refused with the "
                             "feasible pitch windows")
    parser.add_argument("--branch", metavar="SHOULDER,ELBOW",
                        help="newton, closest, min-norm: keep to one branch, front|back,up|down (e.g. front,up or "
                             "front/up): closest and min-norm search that branch only; newton keeps its answer when "
                             "it is on the branch, else starts from the branch's member nearest the guess")
    add_robot_options(parser)
    parser.add_argument("--tol", type=positive_float,
                        help="newton: position tolerance in metres (default 1e-10 for an arm of 1-10 m such as the "
                             "paper's, else scaled with the arm's size); "
                             "paper: step tolerance in degrees (default 1e-6)")
    parser.add_argument("--max-iter", type=positive_int,
                        help="iteration cap (paper: 100000; newton: 100 per attempt, with up to 4 restarts "
                             "from random seeds when an attempt stalls)")
    parser.add_argument("--respect-limits", action="store_true",
                        help="newton, closest, min-norm: keep to the URDF's joint limits (the default for a URDF "
                             "arm other than the paper's)")
    parser.add_argument("--json", action="store_true", help="print one JSON object per target")
    parser.set_defaults(func=run)


LIMITED = ("newton", "closest", "min-norm")
"""The methods that keep to joint limits (``--respect-limits`` / ``--ignore-limits``)."""


def _limits(args) -> bool | None:
    limits = limits_from_args(args)
    if limits is not None and args.method not in LIMITED:
        flag = "--respect-limits" if limits else "--ignore-limits"
        raise InvalidInput(flag, args.method, f"applies to --method {', '.join(LIMITED)} only")
    return limits


def _solve_one(robot, args, target, guess_deg) -> IKResult:
    # reduced by a turn in degrees first (exact): radians of a huge angle would lose it to rounding
    pitch = None if args.pitch is None else math.radians(math.remainder(args.pitch, 360.0))
    return solve(robot, target, method=args.method, guess_deg=guess_deg, tol=args.tol, max_iter=args.max_iter,
                 respect_limits=_limits(args), pitch=pitch, branch=args.branch)


def _human(result: IKResult) -> str:
    q = " ".join(num(v, "10.4f") for v in result.q_deg)
    lines = [
        f"method          {result.method}",
        f"target [m]      {' '.join(num(v, 'g') for v in result.target)}",
        f"q [deg]         {q}",
        f"|q| [deg]       {math.sqrt(sum(v * v for v in result.q_deg)):.2f}",
        f"converged       {result.converged} ({result.status.value})",
        f"position error  {result.position_error:.3e} m",
    ]
    if result.iterations is not None:
        lines.append(f"iterations      {result.iterations}")
    if result.abs_err is not None:
        lines.append(f"abs_err         {result.abs_err:.4e} deg (last step norm)")
    if result.branch is not None:
        lines.append(f"branch          shoulder {result.branch.shoulder}, elbow {result.branch.elbow}; "
                     f"pitch {num(math.degrees(result.pitch), '.4f')} deg")
        lines.append(f"validated       {result.validated} (closed-form family at that branch and pitch)")
    return "\n".join(lines)


def _report(result: IKResult, args, robot) -> int:
    if args.json:
        print_json(result_json(result, robot))
    else:
        print(_human(result))
    ok = result.converged and result.validated is not False
    if not ok:  # with --json too (as in a batch): the JSON object above says why, this line says that
        print(f"error: {result.method} did not solve the target ({result.status.value}, "
              f"position error {result.position_error:.3e} m)", file=sys.stderr)
    return 0 if ok else 1


def run(args) -> int:
    """Solve one target or a batch; the exit code is the contract above."""
    _limits(args)
    if args.batch is not None:
        if args.xyz:
            raise InvalidInput("targets", args.xyz, "cannot be given together with --batch")
        for flag, value in (("--pitch", args.pitch), ("--branch", args.branch)):
            if value is not None:
                raise InvalidInput(flag, value, "applies to a single target X Y Z, not to --batch")
        return _run_batch(args)
    if len(args.xyz) != 3:
        raise InvalidInput("target", args.xyz, f"must be 3 numbers X Y Z in metres, got {len(args.xyz)}")
    from ..kinematics.closed_form import use_compiled

    use_compiled(False)  # one target: the closed form's numpy twin (no compiler to load for one search)
    robot = robot_from_args(args)
    for note in robot_notes(robot):
        print(f"note: {note}", file=sys.stderr)
    result = _solve_one(robot, args, args.xyz, args.guess)  # errors: main() prints them (and the JSON object)
    return _report(result, args, robot)


def _run_batch(args) -> int:
    robot = robot_from_args(args)
    for note in robot_notes(robot):
        print(f"note: {note}", file=sys.stderr)
    return run_stream(args, robot, cap=MAX_BATCH_ROWS, limits=_limits(args))  # read, solved, written in blocks
