"""Make one viewer screenshot: a target solved, all four branches, rendered headless (any arm, any target).

    .venv/bin/python scripts/view.py [--html docs/view.html] [--png docs/view.png] [X Y Z]
    .venv/bin/python scripts/view.py --urdf robots/open_manipulator_x_description/urdf/open_manipulator_x.urdf \
        --frame end_effector_link --method min-norm --png docs/view_arm.png 0.2 0.1 0.25

Builds the scene through the Python API (what ``rrrr-pin view X Y Z --all-branches
--animate`` shows), exports meshcat's static HTML, and renders it in headless Chromium
(tests/browser.py; Debian's ``chromium`` package) at the animation's last frame.
Exits on its own. The README's three screenshots are made by scripts/screenshots.py.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

import browser  # noqa: E402

from rrrr_pin.cli.view_cmd import scene_for  # noqa: E402
from rrrr_pin.io import write_atomic  # noqa: E402
from rrrr_pin.methods import solve  # noqa: E402
from rrrr_pin.robot.model import load  # noqa: E402
from rrrr_pin.viz import export_html  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("xyz", nargs="*", type=float, default=[1.5, -1.0, 2.5], help="target [m]")
    parser.add_argument("--html", type=Path, help="also keep the HTML scene here")
    parser.add_argument("--png", type=Path, default=ROOT / "docs" / "view.png", help="screenshot path")
    parser.add_argument("--urdf", help="another arm's URDF (default: the paper's arm)")
    parser.add_argument("--frame", help="its tool frame")
    parser.add_argument("--method", default="newton", help="IK method (default newton)")
    args = parser.parse_args()
    why = browser.chromium_missing()
    if why:
        print(f"error: {why}", file=sys.stderr)
        return 2
    robot = load(args.urdf, frame=args.frame) if args.urdf else load()
    iterative = args.method in ("newton", "paper")
    result = solve(robot, args.xyz, method=args.method, record=iterative)
    html = export_html(robot, scene_for(robot, result, all_branches=True, animate=iterative))
    with tempfile.TemporaryDirectory() as tmp:
        page = Path(tmp) / "view.html"
        page.write_text(html, encoding="utf-8")
        png = browser.render_html(page)
    write_atomic(args.png, png)
    if args.html:
        write_atomic(args.html, html)
    print(f"wrote {args.png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
