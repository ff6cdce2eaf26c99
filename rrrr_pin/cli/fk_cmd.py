"""``rrrr-pin fk Q1 Q2 Q3 Q4 [--links ... | --urdf ... --frame ...] [--json]``: forward kinematics.

The tool's position and every joint origin [m] from Pinocchio at the given joint angles
[deg] (metres for prismatic joints); for the paper's arm the closed-form eq. 1 beside it.
``--json`` prints ``{"q_deg", "joint_names", "position", "joints": [{"name", "position"}],
"eq1_position" (the paper's arm) or null, "eq1_difference", "tool_offset_m"}``; with ``--tool-offset`` the
tool's position is that of the offset point.
"""

from __future__ import annotations

import math

from .common import finite_float, num, print_json
from .robot_args import add_robot_options, robot_from_args

__all__ = ["register", "run"]


def register(sub) -> None:
    """Add the ``fk`` sub-command."""
    parser = sub.add_parser("fk", help="forward kinematics: the tool and joint positions at joint angles (deg)")
    parser.add_argument("q", nargs="+", type=finite_float, metavar="Q",
                        help="joint angles in degrees (metres for prismatic joints), in the order of the joints")
    add_robot_options(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=run)


def run(args) -> int:
    """Compute and print the FK; 0 on success."""
    import numpy as np
    import pinocchio as pin

    from ..checks import as_point
    from ..kinematics.dh import fk_position

    robot = robot_from_args(args)
    model = robot.model
    prismatic = [model.joints[j].shortname().startswith(("JointModelP", "JointModelPrismatic"))
                 for j in range(1, model.njoints)]
    values = as_point(args.q, size=model.nq, what="joint angles")
    q = np.array([v if p else math.radians(v) for v, p in zip(values, prismatic, strict=True)])
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    tool = data.oMf[robot.frame_id].translation.copy()
    joints = [(model.names[j], data.oMi[j].translation.copy()) for j in range(1, model.njoints)]
    closed = fk_position(q, robot.links) if robot.links is not None else None
    difference = None if closed is None else float(np.linalg.norm(closed - tool))
    if args.json:
        print_json({"q_deg": [float(v) for v in values], "joint_names": list(robot.joint_names),
                    "position": tool.tolist(), "joints": [{"name": n, "position": p.tolist()} for n, p in joints],
                    "eq1_position": None if closed is None else closed.tolist(), "eq1_difference": difference,
                    "tool_offset_m": [float(v) for v in robot.tool_offset]})
        return 0
    lines = [f"{'tool [m]':16s}{' '.join(num(v, '12.6f') for v in tool)}   (frame {robot.frame_name!r})"]
    lines += [f"{name:16s}{' '.join(num(v, '12.6f') for v in p)}" for name, p in joints]
    if closed is not None:
        values = " ".join(num(v, "12.6f") for v in closed)
        lines.append(f"{'eq. 1 [m]':16s}{values}   (|difference| {difference:.2e} m)")
    print("\n".join(lines))
    return 0
