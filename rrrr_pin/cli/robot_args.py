"""The CLI's arm options: ``--links`` or ``--urdf`` with ``--frame``, ``--lock``, ``--tool-offset``, limits.

``--package-dir`` too; ``--tool-offset DX DY DZ`` is the solved point's offset from the tool frame [m].

Cheap to import: the robot is loaded (and numpy, Pinocchio imported) only in :func:`robot_from_args`.
"""

from __future__ import annotations

import argparse
import math
from typing import TYPE_CHECKING

from .common import UsageError, finite_float, guarded_import

if TYPE_CHECKING:
    from ..kinematics.dh import LinkLengths

__all__ = [
    "add_robot_options",
    "lock_item",
    "links_from_args",
    "limits_from_args",
    "robot_from_args",
    "robot_notes",
    "mimic_joints",
]


def add_robot_options(parser: argparse.ArgumentParser) -> None:
    """Which arm: ``--links A1 A2 A3 A4`` [m] or ``--urdf FILE`` (with ``--frame``, ``--lock``, ...)."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--links", nargs=4, type=finite_float, metavar=("A1", "A2", "A3", "A4"),
                       help="the paper's arm with these link lengths in metres (default: 2 1 1 0.5)")
    group.add_argument("--urdf", metavar="FILE",
                       help="any arm's URDF; the chain from its root to --frame is solved")
    parser.add_argument("--frame", metavar="NAME",
                        help="with --urdf: the tool frame (default: 'endpoint')")
    parser.add_argument("--lock", action="append", default=[], type=lock_item, metavar="JOINT=VALUE",
                        help="with --urdf: hold a joint (degrees for revolute, metres for prismatic); repeatable")
    parser.add_argument("--package-dir", action="append", default=[], metavar="DIR", dest="package_dirs",
                        help="with --urdf: a folder where package:// mesh paths are looked up; repeatable")
    parser.add_argument("--tool-offset", nargs=3, type=finite_float, metavar=("DX", "DY", "DZ"),
                        help="solve for the point at this offset from the tool frame, in metres in the tool "
                             "frame (e.g. a gripper's fingertips 0 0 0.05)")
    parser.add_argument("--ignore-limits", action="store_true",
                        help="solve without the URDF's joint limits (respected by default)")


def lock_item(text: str) -> tuple[str, float]:
    """An argparse type: ``JOINT=VALUE`` (a joint name and a finite number)."""
    name, sep, value = text.partition("=")
    if not sep or not name.strip():
        raise argparse.ArgumentTypeError(f"{text[:60]!r} is not JOINT=VALUE")
    return name.strip(), finite_float(value.strip())


def links_from_args(args) -> LinkLengths | None:
    """The ``--links`` option [m] as :class:`~rrrr_pin.kinematics.dh.LinkLengths`, or None when not given."""
    if getattr(args, "links", None) is None:
        return None
    from ..kinematics.dh import LinkLengths

    return LinkLengths.from_sequence(args.links)


def limits_from_args(args) -> bool | None:
    """``--respect-limits`` -> True, ``--ignore-limits`` -> False, neither -> None (the robot's default)."""
    if getattr(args, "ignore_limits", False):
        if getattr(args, "respect_limits", False):
            raise UsageError("--respect-limits and --ignore-limits cannot be given together")
        return False
    return True if getattr(args, "respect_limits", False) else None


def _lock_si(urdf: str, locks) -> dict[str, float]:
    """``--lock`` values in SI: degrees -> radians for revolute joints, metres as they are for prismatic ones."""
    from ..robot.parse import build_model, read_urdf

    if not locks:
        return {}
    from pathlib import Path

    model = build_model(read_urdf(Path(urdf)), urdf)
    out = {}
    for name, value in locks:
        prismatic = model.existJointName(name) and model.joints[model.getJointId(name)].shortname().startswith(
            ("JointModelP", "JointModelPrismatic"))
        out[name] = value if prismatic else math.radians(value)
    return out


def robot_from_args(args):
    """Load the arm that ``--links`` / ``--urdf`` (``--frame``, ``--lock``, ``--package-dir``) name."""
    from ..errors import InvalidInput
    from ..robot.model import load
    from ..robot.urdf import DEFAULT_URDF

    links = links_from_args(args)
    urdf = getattr(args, "urdf", None)
    if urdf is None:
        for option, given in (("--frame", getattr(args, "frame", None)), ("--lock", getattr(args, "lock", None)),
                              ("--package-dir", getattr(args, "package_dirs", None))):
            if given and not (option == "--frame" and given == "endpoint"):
                raise InvalidInput(option, given, "applies to an arm given with --urdf")
    if links is not None or (urdf is None and not DEFAULT_URDF.is_file()):
        guarded_import("yourdfpy")  # the URDF is generated with yourdfpy
    offset = getattr(args, "tool_offset", None)
    if links is not None:
        return load(links=links, tool_offset=offset)
    if urdf is None:
        return load(tool_offset=offset)
    return load(urdf, frame=getattr(args, "frame", None), lock=_lock_si(urdf, getattr(args, "lock", [])),
                package_dirs=getattr(args, "package_dirs", []), tool_offset=offset)


def robot_notes(robot) -> list[str]:
    """The lines the CLI says about a loaded arm: locked and held joints, drawn geometry (stderr)."""
    notes = []
    if robot.locked:
        notes.append("locked: " + ", ".join(f"{name}={value:g}" for name, value in robot.locked.items()))
    if any(getattr(robot, "tool_offset", ())):
        notes.append("tool offset: " + " ".join(f"{v:g}" for v in robot.tool_offset) + " m in the tool frame "
                     f"(solved point: frame {robot.frame_name!r})")
    if robot.held:
        notes.append("held at neutral by every method: " + ", ".join(robot.held))
    if robot.geometry_note:
        notes.append(robot.geometry_note)
    root = _urdf_root(getattr(robot, "xml", None))
    solved = set(getattr(robot, "joint_names", ()))
    mimic = [name for name in mimic_joints(root) if name in solved]  # the solved chain's only: a gripper's need none
    if mimic:
        notes.append("mimic joints are treated as independent joints: " + ", ".join(mimic))
    continuous = [] if root is None else [el.get("name") for el in root.iter("joint")
                                          if el.get("type") == "continuous" and el.get("name") in solved]
    if continuous:
        notes.append("continuous joints are one angle each, in [-180, 180] deg: " + ", ".join(continuous))
    if root is not None and robot.links is None:
        name = robot.frame_name
        if any(el.get("name") == name for el in root.iter("link")) and any(
                el.get("name") == name for el in root.iter("joint")):
            notes.append(f"--frame {name} is the link {name!r}; the joint of that name is another frame")
    return notes


def _urdf_root(xml):
    """The parsed URDF text (an lxml element), or None."""
    if not xml:
        return None
    from lxml import etree

    try:
        return etree.fromstring(xml.encode("utf-8"), etree.XMLParser(resolve_entities=False, no_network=True))
    except etree.XMLSyntaxError:
        return None


def mimic_joints(xml) -> list[str]:
    """The names of the URDF's joints that have a ``<mimic>`` child (Pinocchio moves them independently).

    ``xml``: the URDF text, or its parsed root element.
    """
    root = _urdf_root(xml) if isinstance(xml, str) or xml is None else xml
    if root is None:
        return []
    return [joint.get("name", "?") for joint in root.iter("joint") if joint.find("mimic") is not None]
