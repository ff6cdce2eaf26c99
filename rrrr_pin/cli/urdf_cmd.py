"""``rrrr-pin urdf [--links A1 A2 A3 A4] [-o FILE]``: write the arm's URDF."""

from __future__ import annotations

import sys

from ..io import check_output_path, write_atomic
from ._common import finite_float, guarded_import, links_from_args, output_file


def register(sub) -> None:
    """Add the ``urdf`` sub-command."""
    parser = sub.add_parser("urdf", help="write the URDF of the arm generated from its DH table")
    parser.add_argument("--links", nargs=4, type=finite_float, metavar=("A1", "A2", "A3", "A4"),
                        help="link lengths in metres (default: the paper's 2 1 1 0.5)")
    parser.add_argument("-o", "--output", metavar="FILE", type=output_file,
                        help="write here (atomically) instead of stdout")
    parser.set_defaults(func=run)


def urdf_string(links) -> str:
    """:func:`rrrr_pin.robot.urdf.urdf_string` of ``links`` [m], imported on first use."""
    from ..robot.urdf import urdf_string as generate

    return generate(links)


def run(args) -> int:
    """Generate and write the URDF; 0 on success."""
    from ..kinematics.dh import PAPER_LINKS

    links = links_from_args(args) or PAPER_LINKS
    if args.output:
        check_output_path(args.output)
    guarded_import("yourdfpy")  # trimesh swallows a Ctrl-C during its imports: exit at once instead
    xml = urdf_string(links)
    if args.output:
        write_atomic(args.output, xml)
    else:
        sys.stdout.write(xml)
    return 0
