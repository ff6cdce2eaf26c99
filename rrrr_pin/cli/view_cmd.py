"""``rrrr-pin view X Y Z``: solve a target and show the arm in meshcat, live or as HTML.

With ``--html FILE`` the scene is written as one self-contained HTML page (atomically) and
the command exits; no server is left running. Without it a meshcat server is started on
127.0.0.1 only, its URL printed, and it serves until Ctrl-C (SIGINT) or SIGTERM.
Positions in metres, the guess in degrees.
"""

from __future__ import annotations

import math
import sys
from typing import TYPE_CHECKING

from ..errors import InvalidInput, NoSolution
from ..io import check_output_path, write_atomic
from .common import ITERATIVE_METHODS, METHOD_NAMES, UsageError, finite_float, num, output_file, tcp_port, wait_for_stop
from .robot_args import add_robot_options, limits_from_args, robot_from_args, robot_notes
from .view_args import add_speed_option

if TYPE_CHECKING:
    from ..ik.result import IKResult

__all__ = ["register", "run", "scene_for", "panel_rows"]

DEFAULT_PORT = 7000
ITERATIVE = ITERATIVE_METHODS


def solve(robot, target, **options) -> IKResult:
    """:func:`rrrr_pin.methods.solve`, imported on first use (the parser and ``--help`` need no numpy)."""
    from ..methods import solve as solve_target

    return solve_target(robot, target, **options)


def register(sub) -> None:
    """Add the ``view`` sub-command."""
    parser = sub.add_parser("view", help="show a solve in meshcat (live on 127.0.0.1, or --html FILE)")
    for axis in "xyz":
        parser.add_argument(axis, type=finite_float, metavar=axis.upper(), help=f"target {axis} [m]")
    parser.add_argument("--method", choices=METHOD_NAMES, default="newton", help="IK method (default: newton)")
    parser.add_argument("--guess", nargs=4, type=finite_float, metavar=("Q1", "Q2", "Q3", "Q4"),
                        help="initial guess in degrees (default: the paper's -30 0 -30 60; a URDF arm: "
                             "its neutral configuration inside the limits)")
    add_robot_options(parser)
    parser.add_argument("--all-branches", action="store_true",
                        help="also show the closest solution on each of the four branches, as ghosts")
    parser.add_argument("--animate", action="store_true",
                        help="play the solver's iterates (newton or paper; paper thinned to 100 frames)")
    parser.add_argument("--once", action="store_true",
                        help="with --animate: play the animation once, then stay on the solution (default: loop)")
    add_speed_option(parser)
    parser.add_argument("--html", metavar="FILE", type=output_file,
                        help="write a self-contained HTML scene here and exit")
    parser.add_argument("--port", type=tcp_port, default=DEFAULT_PORT,
                        help=f"port of the live viewer on 127.0.0.1 (default {DEFAULT_PORT})")
    parser.set_defaults(func=run)


def _why(result: IKResult) -> str:
    status = result.status.value
    return f"{status}, not validated" if result.converged and result.validated is False else status


def _label(result: IKResult) -> str:
    branch = "" if result.branch is None else f" {result.branch}"
    return f"{result.method}{branch}"


def panel_rows(result: IKResult) -> tuple[tuple[str, str], ...]:
    """The viewer panel's rows for a solve: method, target [m], q [deg], position error [m], branch, pitch [deg]."""
    import numpy as np

    target = ", ".join(num(v, ".4g") for v in result.target)
    rows = [("method", result.method), ("target", f"({target}) m"),
            ("q", " ".join(num(v, ".3f") for v in np.degrees(result.q)) + " deg"),
            ("position error", f"{result.position_error:.3g} m"),
            ("branch", "-" if result.branch is None else str(result.branch)),
            ("pitch", "-" if result.pitch is None else f"{num(math.degrees(result.pitch), '.3f')} deg"),
            ("status", _why(result))]
    if result.iterations is not None:
        rows.append(("iterations", str(result.iterations)))
    return tuple(rows)


def scene_for(robot, result: IKResult, *, all_branches: bool = False, animate: bool = False, loop: bool = True,
              speed: float = 1.0):
    """The :class:`~rrrr_pin.viz.Scene` of a solve: the answer, the target, ghosts, iterates, the panel's rows.

    ``speed`` [1] plays the iterates that many times faster.
    """
    import numpy as np

    from ..ik import family
    from ..ik.family.arms import to_robot_q
    from ..viz.spec import Arm, Scene

    ghosts = []
    if all_branches:
        arm = robot.require_arm()
        target = result.target if robot.links is not None else arm.to_base(result.target)
        seed = np.asarray(result.q, dtype=float)[list(robot.arm_q_index)]
        for branch in family.BRANCHES:
            try:
                member = family.closest(target, seed, robot.links or arm.geometry, branch=branch)
            except NoSolution:
                continue  # no member of this branch reaches the target
            q = to_robot_q(robot, member.q)
            if result.branch == branch and np.allclose(q, result.q, atol=1e-6):
                continue  # the chosen arm is drawn solid
            ghosts.append(Arm(q, str(branch)))
    iterates = None
    if animate:
        if result.iterates is None:
            need = " or ".join(ITERATIVE)
            raise InvalidInput("--animate", result.method, f"needs an iterative method ({need})")
        iterates = result.iterates
    return Scene(Arm(result.q, _label(result)), target=result.target, ghosts=tuple(ghosts), iterates=iterates,
                 loop=loop, panel=panel_rows(result), title=f"{_label(result)} IK", speed=speed)


def run(args) -> int:
    """Solve, then export or serve the scene; 0 on success."""
    import numpy as np

    from ..kinematics.closed_form import use_compiled
    from ..viz.scene import export_html, serve

    use_compiled(False)  # a few searches: the closed form's numpy twin (no compiler to load)
    if args.once and not args.animate:
        raise UsageError("--once needs --animate (without it there is nothing to play)")
    if args.html:
        check_output_path(args.html)
    robot = robot_from_args(args)
    for note in robot_notes(robot):
        print(f"note: {note}", file=sys.stderr)
    guess = None if args.guess is None else [math.radians(v) for v in args.guess]
    limits = limits_from_args(args)
    if args.method == "paper" and args.guess is not None:
        result = solve(robot, (args.x, args.y, args.z), method="paper", guess_deg=args.guess, record=args.animate)
    else:
        result = solve(robot, (args.x, args.y, args.z), method=args.method, guess=guess, record=args.animate,
                       respect_limits=limits if args.method in ("newton", "closest", "min-norm") else None)
    scene = scene_for(robot, result, all_branches=args.all_branches, animate=args.animate, loop=not args.once,
                      speed=args.speed)
    q_deg = " ".join(num(v, ".6g") for v in np.degrees(result.q))
    summary = f"{_label(result)}: q = [{q_deg}] deg, position error {result.position_error:.3g} m"
    if args.html:
        write_atomic(args.html, export_html(robot, scene))
        print(f"wrote {args.html} ({summary})")
        ok = result.converged and result.validated is not False  # the rule of `solve`
        if not ok:
            print(f"error: {result.method} did not solve the target ({_why(result)}, "
                  f"position error {result.position_error:.3e} m)", file=sys.stderr)
        return 0 if ok else 1
    server, vis = serve(robot, scene, port=args.port)
    try:
        print(summary)
        print(f"meshcat viewer at {server.web_url} (Ctrl-C to stop)", flush=True)
        wait_for_stop()
    finally:
        vis.window.close()
        server.close()
    print("viewer stopped", file=sys.stderr)
    return 0
