"""``rrrr-pin urdf [--links A1 A2 A3 A4] [--limits LO HI x4] [--velocity V ...] [-o FILE]``: write the arm's URDF.

``--limits`` gives each joint's position limits [deg] (default -180 180: the paper's joints
are free; a range is at most 360) and ``--velocity`` the velocity limits [deg/s] (one for
all joints or one per joint, at most :data:`MAX_VELOCITY`; default 360). A URDF with
limits makes every solve method keep to them (``rrrr-pin solve --urdf FILE``) and sets
``rrrr-pin path --time``'s default ``--vmax``.

With ``--urdf FILE [--frame NAME] [--lock JOINT=VALUE ...]`` it reads an arm's URDF instead
and prints the detected geometry as the paper's table: joints, axis signs, zero offsets
[deg], link lengths [m], the shoulder's position and the lateral offset [m], the limits
[deg]; or which structural test the chain fails.
"""

from __future__ import annotations

import sys

from ..errors import InvalidInput
from ..io import check_output_path, write_atomic
from .common import UsageError, finite_float, guarded_import, num, output_file
from .robot_args import add_robot_options, links_from_args, robot_from_args

MAX_VELOCITY = 1e6
"""[deg/s] the largest ``--velocity`` (so that ``path --time``'s limits stay finite in every unit)."""


def register(sub) -> None:
    """Add the ``urdf`` sub-command."""
    parser = sub.add_parser("urdf", help="write the URDF of the arm generated from its DH table")
    add_robot_options(parser)
    parser.add_argument("-o", "--output", metavar="FILE", type=output_file,
                        help="write here (atomically) instead of stdout")
    parser.add_argument("--limits", nargs=8, type=finite_float, metavar=("LO1", "HI1", "LO2", "HI2", "LO3", "HI3",
                                                                         "LO4", "HI4"),
                        help="joint position limits, degrees, a LO HI pair per joint (default -180 180 each)")
    parser.add_argument("--velocity", nargs="+", type=finite_float, metavar="DEG_PER_S",
                        help="joint velocity limits, deg/s: one for all joints or one per joint, each > 0 and "
                             f"at most {MAX_VELOCITY:g} (default 360)")
    parser.set_defaults(func=run)


def urdf_string(links, **limits) -> str:
    """:func:`rrrr_pin.robot.urdf.urdf_string` of ``links`` [m] (``limits``: its keywords), imported on first use."""
    from ..robot.urdf import urdf_string as generate

    return generate(links, **limits)


def _limits(args) -> dict:
    """The --limits/--velocity keywords of urdf_string, in radians (checked: a one-line error naming the value)."""
    import math

    from ..robot.urdf import joint_limits

    if args.limits is None and args.velocity is None:
        return {}
    options = {}
    if args.limits is not None:
        options["limits"] = [math.radians(v) for v in args.limits]
    if args.velocity is not None:
        if len(args.velocity) not in (1, 4):
            raise InvalidInput("--velocity", args.velocity, "must be 1 or 4 numbers (deg/s), one per joint")
        options["velocity"] = [math.radians(v) for v in args.velocity]
    if args.velocity is not None and max(args.velocity) > MAX_VELOCITY:
        raise InvalidInput("--velocity", args.velocity, f"must be at most {MAX_VELOCITY:g} deg/s")
    joint_limits(args.limits, args.velocity, turn=360.0, unit="deg")  # the checks on the degrees the user typed
    return options


def _vector(values) -> str:
    """Numbers to 6 digits, rounding noise (and -0) to 0."""
    return " ".join(f"{round(float(v), 12) + 0.0:.6g}" for v in values)


def geometry_table(robot) -> str:
    """The detected arm as text: the paper-style table of its joints and links (degrees, metres)."""
    import math

    arm = robot.require_arm()
    g = arm.geometry
    lines = [f"arm             {robot.source} -> frame {robot.frame_name!r}",
             f"base frame      origin {_vector(arm.origin)} m, z axis {_vector(arm.rotation[:, 2])}",
             f"shoulder        r0 = {g.r0:.6g} m, h0 = {g.h0:.6g} m; lateral offset {g.lateral:.6g} m",
             f"axes            parallel within {arm.axis_error:.3g} rad; closed-form FK error {arm.fk_error:.3g} m",
             "",
             f"{'joint':16s} {'sign':>5s} {'zero [deg]':>11s} {'link [m]':>10s} {'lower [deg]':>12s} "
             f"{'upper [deg]':>12s}"]
    lengths = (None, g.a2, g.a3, g.a4)
    for k, name in enumerate(arm.names):
        length = "-" if lengths[k] is None else f"{lengths[k]:.6g}"
        lines.append(f"{name:16s} {g.signs[k]:+5.0f} {num(math.degrees(g.offsets[k]), '11.4f')} {length:>10s} "
                     f"{num(math.degrees(arm.lower[k]), '12.4f')} {num(math.degrees(arm.upper[k]), '12.4f')}")
    for name in robot.held:
        lines.append(f"{name:16s} held at neutral by every method")
    for name, value in robot.locked.items():
        lines.append(f"{name:16s} locked at {num(value, 'g')}")
    return "\n".join(lines) + "\n"


def run(args) -> int:
    """Generate and write the URDF (or, with --urdf, print the detected geometry); 0 on success."""
    from ..kinematics.dh import PAPER_LINKS

    if getattr(args, "urdf", None) is not None:
        if args.limits is not None or args.velocity is not None:
            raise UsageError("--limits/--velocity apply to a generated arm, not to --urdf FILE")
        text = geometry_table(robot_from_args(args))
        if args.output:
            write_atomic(args.output, text)
        else:
            sys.stdout.write(text)
        return 0

    if getattr(args, "tool_offset", None) is not None:
        raise UsageError("--tool-offset does not change a generated URDF; give it to solve, fk, view or path")
    links = links_from_args(args) or PAPER_LINKS
    if args.output:
        check_output_path(args.output)
    limits = _limits(args)
    guarded_import("yourdfpy")  # trimesh swallows a Ctrl-C during its imports: exit at once instead
    xml = urdf_string(links, **limits)
    if args.output:
        write_atomic(args.output, xml)
    else:
        sys.stdout.write(xml)
    return 0
