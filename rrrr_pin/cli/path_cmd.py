"""``rrrr-pin path line|circle|csv ...``: a Cartesian path solved into a continuous joint trajectory.

Positions in metres, angles (``--guess``, ``--max-joint-step``, ``--pitch``, every
``*_deg`` field) in degrees, times in seconds. ``--json`` prints one object ``{"points":
[{"index", "target", "q_deg", "branch": {"shoulder", "elbow"}, "joint_step_deg",
"pitch_deg", "newton_deviation_deg"}, ...], "breaks": [{"index", "kind", "message"}, ...] (a
``singular`` break also ``joint_speed_deg_per_m``: deg/s of joint speed per m/s of tool speed; a
``limit`` break ``joint``, the joint's name),
...}`` (a contract: fields are added, never renamed; unreachable points have null q_deg,
branch and joint_step_deg). With ``--time`` each point also has ``t`` [s] and ``qd_deg``
[deg/s], and the object ``duration_s``, ``vmax_deg_s``, ``amax_deg_s2`` and ``time_stretch``
(1: toppra's time-optimal law; above 1: the law stretched by that factor so that the points,
where the joint path has kinks, keep the limits too -- no longer time-optimal); a path with a
``limit`` break is not timed (``time_refused`` says why). Exit 0 when every point is solved inside
the joint limits and the Newton cross-check agrees, 1 otherwise (an unreachable point, a ``limit``
break), 2 for bad input.
"""

from __future__ import annotations

import dataclasses
import io
import json
import math
import sys

from ..errors import InvalidInput
from ..io import check_output_path, write_all_atomic
from .common import (
    MAX_PATH_STEPS,
    Parser,
    UsageError,
    check_distinct_outputs,
    finite_float,
    no_negative_zero,
    output_file,
    positive_float,
    tcp_port,
    wait_for_stop,
    whole_number,
)
from .path_points import points_text, read_points_csv
from .path_timing import timed_path
from .robot_args import add_robot_options, limits_from_args, robot_from_args
from .view_args import add_speed_option

__all__ = ["register", "run", "path_object", "check_line"]

DEFAULT_STEPS = 100
COMPILED_POINTS = 500  # points from which path searches with the compiled closed form (it loads in ~0.4 s)
_steps = whole_number(2, meaning="points on the path", maximum=MAX_PATH_STEPS)


# Spelled here so that the parser and --help need neither numpy nor Pinocchio; tests hold them equal to
# rrrr_pin.path.result (PITCH_POLICIES, DEFAULT_PITCH_POLICY, DEFAULT_MAX_JOINT_STEP) and rrrr_pin.path.timing.
PITCH_POLICIES = ("smooth", "min-motion", "constant")
"""The ``--pitch-policy`` choices (:data:`rrrr_pin.path.result.PITCH_POLICIES`)."""
DEFAULT_PITCH_POLICY = "smooth"
"""The default ``--pitch-policy`` (:data:`rrrr_pin.path.result.DEFAULT_PITCH_POLICY`)."""
DEFAULT_MAX_JOINT_STEP_DEG = 10.0
"""[deg] the default ``--max-joint-step`` (:data:`rrrr_pin.path.result.DEFAULT_MAX_JOINT_STEP` in degrees)."""
DEFAULT_VMAX_DEG = 90.0
"""[deg/s] a joint's velocity limit where none is given (:data:`rrrr_pin.path.timing.DEFAULT_VMAX`)."""
DEFAULT_ACCEL_TIME = 0.5
"""[s] the default ``--amax`` reaches vmax in this time (:data:`rrrr_pin.path.timing.DEFAULT_ACCEL_TIME`)."""


def _common_options() -> Parser:
    common = Parser(add_help=False)
    add_robot_options(common)
    common.add_argument("--guess", nargs=4, type=finite_float, metavar=("Q1", "Q2", "Q3", "Q4"),
                        help="guess for the first point, degrees (default: the paper's -30 0 -30 60; a URDF "
                             "arm: its neutral configuration inside the limits)")
    common.add_argument("--pitch-policy", choices=PITCH_POLICIES, default=DEFAULT_PITCH_POLICY,
                        help="smooth: one pitch profile optimised over the whole path, away from the straight "
                             "or folded elbow (a singular passage the path forces is a 'singular' break); "
                             "min-motion: each point nearest the previous one; constant: hold the pitch "
                             f"q2+q3+q4 (default {DEFAULT_PITCH_POLICY})")
    common.add_argument("--branch", type=_branch, metavar="SHOULDER,ELBOW",
                        help="keep the whole path on this branch: front|back,up|down (or front/up)")
    common.add_argument("--pitch", type=finite_float, metavar="DEG",
                        help="constant policy: the pitch to hold, degrees (default: the first point's)")
    common.add_argument("--max-joint-step", type=positive_float, metavar="DEG",
                        default=DEFAULT_MAX_JOINT_STEP_DEG,
                        help=f"a joint step above this many degrees is reported as a jump "
                             f"(default {DEFAULT_MAX_JOINT_STEP_DEG:g})")
    common.add_argument("--no-check", action="store_true", help="skip the Newton cross-check of every point")
    common.add_argument("--time", action="store_true",
                        help="time-parametrise the joint path (toppra, time-optimal, from rest to rest) within "
                             "--vmax and --amax: each point gets t [s] and qd [deg/s]")
    common.add_argument("--vmax", nargs="+", type=positive_float, metavar="DEG_PER_S",
                        help="with --time: joint velocity limit, deg/s, one for all joints or one per joint "
                             f"(default: the URDF's velocity limits, 360 for a generated arm; where none, "
                             f"{DEFAULT_VMAX_DEG:g})")
    common.add_argument("--amax", nargs="+", type=positive_float, metavar="DEG_PER_S2",
                        help="with --time: joint acceleration limit, deg/s^2, one for all joints or one per joint "
                             f"(default: vmax / {DEFAULT_ACCEL_TIME:g} s, full speed in {DEFAULT_ACCEL_TIME:g} s)")
    common.add_argument("--json", action="store_true", help="print the trajectory as one JSON object")
    common.add_argument("--csv", metavar="FILE", type=output_file, dest="csv_out",
                        help="write the trajectory as CSV (atomically)")
    common.add_argument("--plot", metavar="FILE", type=output_file,
                        help="plot the joint angles along the path (.png/.svg/.pdf)")
    common.add_argument("--view", action="store_true",
                        help="animate the path in a live meshcat viewer on 127.0.0.1")
    common.add_argument("--html", metavar="FILE", type=output_file,
                        help="write the animated path as a self-contained HTML page")
    common.add_argument("--once", action="store_true",
                        help="with --view/--html: play the animation once, then stay on the last point "
                             "(default: loop)")
    add_speed_option(common)
    common.add_argument("--port", type=tcp_port, default=7000,
                        help="port of the live viewer on 127.0.0.1, 1..65535 (default 7000)")
    return common


def _branch(text: str):
    """``front,up`` / ``front/up`` -> a Branch (argparse type; a one-line error naming the text)."""
    import argparse

    from ..kinematics.planar import ELBOWS, SHOULDERS, Branch

    parts = text.replace("/", ",").split(",")
    if len(parts) != 2 or parts[0] not in SHOULDERS or parts[1] not in ELBOWS:
        raise argparse.ArgumentTypeError(f"{text!r} is not SHOULDER,ELBOW with SHOULDER front|back and "
                                         f"ELBOW up|down (e.g. front,up or front/up)")
    return Branch(parts[0], parts[1])


def _coordinates(parser, dest: str, names: tuple[str, ...], help_text: str) -> None:
    """Positional numbers NAME1 NAME2 ... gathered into ``args.<dest>`` (a list) after parsing.

    One positional per value, so that ``--help`` names each of them once.
    """
    for name in names:
        parser.add_argument(f"_{dest}_{name}", type=finite_float, metavar=name, help=f"{help_text}: {name}")
    parser.set_defaults(**{f"_{dest}_names": names})


def _gathered(args, dest: str) -> list[float]:
    return [getattr(args, f"_{dest}_{name}") for name in getattr(args, f"_{dest}_names")]


def register(sub) -> None:
    """Add the ``path`` sub-command and its ``line``, ``circle`` and ``csv`` shapes."""
    parser = sub.add_parser("path",
                            help="solve a Cartesian path (line, circle, CSV of points) into joint angles")
    shapes = parser.add_subparsers(dest="shape", metavar="SHAPE", parser_class=Parser)
    shapes.required = True
    common = _common_options()
    line = shapes.add_parser("line", parents=[common], help="a line segment X0 Y0 Z0 -> X1 Y1 Z1 [m]")
    _coordinates(line, "ends", ("X0", "Y0", "Z0", "X1", "Y1", "Z1"), "the ends [m]")
    line.add_argument("--steps", type=_steps, default=DEFAULT_STEPS,
                      help=f"points on the line (2..{MAX_PATH_STEPS:,}, default {DEFAULT_STEPS})")
    circle = shapes.add_parser("circle", parents=[common],
                               help="a closed circle: centre CX CY CZ [m], radius R [m]")
    _coordinates(circle, "circle", ("CX", "CY", "CZ", "R"), "the centre and the radius [m]")
    circle.add_argument("--normal", nargs=3, type=finite_float, default=[0.0, 0.0, 1.0],
                        metavar=("NX", "NY", "NZ"), help="normal of the circle's plane (default 0 0 1)")
    circle.add_argument("--steps", type=_steps, default=DEFAULT_STEPS,
                        help=f"points on the circle (2..{MAX_PATH_STEPS:,}, default {DEFAULT_STEPS})")
    points = shapes.add_parser("csv", parents=[common], help="the points of a CSV file with header x,y,z [m]")
    points.add_argument("file", metavar="FILE", help="CSV with header x,y,z ('-' = stdin)")
    for shape in (line, circle, points):
        shape.set_defaults(func=run)


def _targets(args):
    from .. import path as paths

    if args.shape == "line":
        return paths.line_path(_gathered(args, "ends")[:3], _gathered(args, "ends")[3:], steps=args.steps)
    if args.shape == "circle":
        return paths.circle_path(_gathered(args, "circle")[:3], _gathered(args, "circle")[3], normal=args.normal,
                                 steps=args.steps)
    source = "stdin" if args.file == "-" else args.file
    return read_points_csv(io.StringIO(points_text(args.file), newline=""), source)


def _deg(values) -> list[float]:
    return [math.degrees(float(v)) + 0.0 for v in values]  # + 0.0: no -0.0


def path_object(solution, check=None, timed=None) -> dict:
    """The JSON object of a solved path (a PathSolution, its CrossCheck and TimedPath; the CLI contract, degrees).

    With ``timed`` every point gains ``t`` [s] and ``qd_deg`` [deg/s] (null where unsolved)
    and the object ``duration_s``, ``vmax_deg_s`` and ``amax_deg_s2`` (per joint) and
    ``time_stretch`` (:attr:`rrrr_pin.path.TimedPath.stretch`).
    """
    from ..path.check import all_breaks

    points = []
    for i, target in enumerate(solution.targets):
        solved = bool(solution.reachable[i])
        branch = solution.branch[i]
        timing = {} if timed is None else {"t": float(timed.t[i]) if solved else None,
                                           "qd_deg": _deg(timed.qd[i]) if solved else None}
        points.append({
            "index": i,
            "target": [float(v) for v in target],
            "q_deg": _deg(solution.q[i]) if solved else None,
            "branch": {"shoulder": branch.shoulder, "elbow": branch.elbow} if solved else None,
            "joint_step_deg": math.degrees(solution.joint_step[i]) if solved else None,
            "pitch_deg": math.degrees(solution.pitch[i]) if solved else None,
            "newton_deviation_deg": None if check is None or not solved else math.degrees(check.deviation[i]),
            **timing,
        })
    return {
        "points": points,
        "breaks": [{"index": b.index, "kind": b.kind, "message": b.message,
                    **({"last_index": b.last_index} if b.last_index is not None else {}),
                    **({"joint_speed_deg_per_m": math.degrees(b.joint_speed)} if b.joint_speed is not None else {}),
                    **({"joint": b.joint} if b.joint is not None else {})}
                   for b in all_breaks(solution, check)],
        "pitch_policy": solution.policy,
        "held_pitch_deg": None if solution.held_pitch is None else math.degrees(solution.held_pitch),
        "max_joint_step_deg": math.degrees(solution.max_joint_step),
        "all_reachable": bool(solution.reachable.all()),
        "cross_check_agrees": None if check is None else check.all_agree,
        **({} if timed is None else {"duration_s": timed.duration, "vmax_deg_s": _deg(timed.vmax),
                                     "amax_deg_s2": _deg(timed.amax), "time_stretch": timed.stretch}),
    }


def check_line(check) -> str:
    """What the Newton cross-check (a CrossCheck) measured, in words and degrees.

    ``agrees at N of N points (largest deviation D deg at point I, within its bound B deg =
    the family's step + S deg)``, ``DISAGREES at K of N points (...)`` or ``not run: no
    point was solved``; S is :data:`rrrr_pin.path.AGREEMENT_SLACK`.
    """
    from ..path.check import AGREEMENT_SLACK

    checked = int(check.checked.sum())
    if checked == 0:
        return "not run: no point was solved"
    slack = f"the family's step + {math.degrees(AGREEMENT_SLACK):.3g} deg"
    bad = check.checked & ~check.agrees
    if not bad.any():
        head = f"agrees at {checked} of {checked} points"
        worst = check.worst()
        if worst is None:  # only the first point: judged by its distance from the guess
            return f"{head} (the family's answer is no farther from the guess than Newton's)"
        deviation, bound = _two_numbers(math.degrees(check.deviation[worst]), math.degrees(check.bound[worst]))
        return f"{head} (largest deviation {deviation} deg at point {worst}, within its bound {bound} deg = {slack})"
    head = f"DISAGREES at {int(bad.sum())} of {checked} points"
    worst = check.worst(bad)
    if worst is None:  # only the first point, or Newton did not converge: the breaks say which
        return f"{head} (see the cross-check breaks below)"
    deviation, bound = _two_numbers(math.degrees(check.deviation[worst]), math.degrees(check.bound[worst]))
    return f"{head} (largest deviation {deviation} deg at point {worst}, bound {bound} deg = {slack})"


def _two_numbers(a: float, b: float) -> tuple[str, str]:
    """``a`` and ``b`` to 3 significant digits, or more where 3 would print different numbers alike."""
    for digits in range(3, 13):
        texts = f"{a:.{digits}g}", f"{b:.{digits}g}"
        if texts[0] != texts[1] or a == b:
            break
    return texts


def _human(solution, check, breaks, timed=None, refused=None) -> str:
    solved = int(solution.reachable.sum())
    used = sorted({str(b) for b in solution.branch if b is not None})
    lines = [f"points          {len(solution.targets)} ({solved} solved)",
             f"pitch policy    {solution.policy}",
             f"max joint step  {math.degrees(solution.max_joint_step):.4g} deg",
             f"branches        {', '.join(used) or '-'}"]
    if check is not None:
        lines.append(f"newton check    {check_line(check)}")
    if timed is not None:
        lines.append(f"duration        {timed.duration:.4g} s (toppra, within vmax "
                     f"{' '.join(f'{v:.4g}' for v in _deg(timed.vmax))} deg/s, amax "
                     f"{' '.join(f'{v:.4g}' for v in _deg(timed.amax))} deg/s^2)")
        if timed.stretch > 1.0:
            lines.append(f"                stretched {timed.stretch:.4g}x so that the points keep the limits "
                         "(the joint path has kinks): not time-optimal")
    if refused:
        lines.append(f"duration        {refused}")
    lines.append(f"breaks          {len(breaks) or 'none'}")
    lines += [f"  [{b.kind}] {b.message}" for b in breaks]
    return no_negative_zero("\n".join(lines))


def _check_outputs(args) -> None:
    from ..path.plot import PLOT_FORMATS

    for name in ("csv_out", "plot", "html"):
        if getattr(args, name):
            check_output_path(getattr(args, name))
    check_distinct_outputs({"--csv": args.csv_out, "--plot": args.plot, "--html": args.html})
    suffixes = tuple(f".{fmt}" for fmt in PLOT_FORMATS)
    if args.plot and not args.plot.lower().endswith(suffixes):
        raise InvalidInput("--plot", args.plot, f"must end in one of {', '.join(suffixes)}")
    if args.pitch is not None and args.pitch_policy != "constant":
        raise InvalidInput("--pitch", args.pitch, "needs --pitch-policy constant")
    for name in ("vmax", "amax"):
        if getattr(args, name) is not None and not args.time:
            raise InvalidInput(f"--{name}", getattr(args, name), "needs --time")
    if args.once and not (args.view or args.html):
        raise UsageError("--once needs --view or --html (without them there is nothing to play)")


BAR_POINTS = 50_000
"""Points above which a path shows a spinner on a terminal (a few seconds of work)."""


def run(args) -> int:
    """Build the path, solve it, write/show what was asked; the exit code is the contract above."""
    import numpy as np

    from .. import path as paths
    from .progress import Progress, wanted

    _check_outputs(args)
    targets = _targets(args)
    from ..kinematics.closed_form import use_compiled

    use_compiled(len(targets) >= COMPILED_POINTS, load=False)  # a long path repays loading the compiled search
    robot = robot_from_args(args)
    with Progress(f"solving {len(targets):,} points", enabled=wanted(args) and len(targets) > BAR_POINTS) as bar:
        solution = paths.solve_robot_path(
            robot, targets, seed=None if args.guess is None else np.radians(args.guess),
            pitch_policy=args.pitch_policy,
            pitch=None if args.pitch is None else math.radians(math.remainder(args.pitch, 360.0)),  # exact in deg
            max_joint_step=math.radians(args.max_joint_step), branch=args.branch,
            respect_limits=limits_from_args(args))
        bar.describe("checking with Newton")
        check = None if args.no_check else paths.cross_check(solution, robot.model, robot.data, robot.frame_id)
        cut = next((b for b in solution.breaks if b.kind == "limit"), None)
        bar.describe("timing the path")
        timed = timed_path(args, robot, solution) if cut is None else None  # never timed across a limit break
    obj = path_object(solution, check, timed)
    if args.time and cut is not None:
        obj["time_refused"] = f"not timed: the path cannot be followed inside the joint limits (a limit break " \
                              f"at point {cut.index}, joint {cut.joint})"
    text = json.dumps(obj, allow_nan=False) if args.json else _human(solution, check, paths.all_breaks(solution, check),
                                                                     timed, obj.get("time_refused"))
    # Everything that can fail is made before anything is written: all outputs or none.
    scene = _scene(solution, timed, loop=not args.once, speed=args.speed) if args.html or args.view else None
    outputs = []
    if args.csv_out:
        outputs.append((args.csv_out, paths.trajectory_csv(solution, timed=timed)))
    if args.plot:
        bounds = None if paths.path_limits(robot, limits_from_args(args)) is None else (
            robot.model.lowerPositionLimit, robot.model.upperPositionLimit)
        outputs.append((args.plot, paths.plot_trajectory(solution, fmt=args.plot.rsplit(".", 1)[-1].lower(),
                                                         timed=timed, limits=bounds)))
    if args.html:
        from ..viz.scene import export_html

        outputs.append((args.html, export_html(robot, scene)))
    write_all_atomic(outputs)
    print(text)
    ok = obj["all_reachable"] and obj["cross_check_agrees"] is not False and cut is None
    if args.html:
        print(f"wrote {args.html}")
    if args.view:
        _serve(robot, scene, args)
    if not ok:  # with --json too (as solve does): the JSON object above says where, this line says that
        missing = np.nonzero(~solution.reachable)[0]
        why = (f"a limit break at point {cut.index} (joint {cut.joint}): the path cannot be followed inside the "
               "joint limits" if cut is not None else f"{len(missing)} point(s) out of reach, the first at index "
               f"{missing[0]}" if len(missing) else "the Newton cross-check disagrees")
        print(f"error: the path is not fully solved: {why}", file=sys.stderr)
    return 0 if ok else 1


def _scene(solution, timed=None, loop=True, speed=1.0):
    """The viewer's scene of the path (in real time with --time); InvalidInput when no point was solved."""
    import numpy as np

    from ..viz.scene import path_scene
    from ..viz.timeline import speedup

    times = None
    if timed is not None and np.all(np.diff(timed.t[solution.reachable]) > 0.0):  # a still path plays paced
        times = timed.t
    scene = path_scene(solution, times=times, loop=loop, speed=speed)
    fast = 1.0 if times is None else speedup(timed.duration)
    if fast > 1.0:  # a long trajectory plays faster than real time (rrrr_pin.viz.timeline.MAX_PLAY): say so
        rows = tuple((name, f"{timed.duration:.3g} s (played {fast:.3g}x faster)") if name == "duration"
                     else (name, value) for name, value in scene.panel)
        scene = dataclasses.replace(scene, panel=rows)
    return scene


def _serve(robot, scene, args) -> None:
    from ..viz.scene import serve

    server, vis = serve(robot, scene, port=args.port)
    try:
        print(f"meshcat viewer at {server.web_url} (Ctrl-C to stop)", flush=True)
        wait_for_stop()
    finally:
        vis.window.close()
        server.close()
