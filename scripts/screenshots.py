"""Make the README's viewer screenshots in headless Chromium: a solve, a path, a real arm.

    .venv/bin/python scripts/screenshots.py [--out docs] [--keep-html]

Writes ``view.png`` (the paper's target solved by Newton, all four branches, the iterates'
trail: what ``rrrr-pin view 1.5 -1 2.5 --all-branches --animate`` shows), ``view_path.png``
(the README's circle: ``rrrr-pin path circle 1.2 0.3 2.4 0.5 --normal 0.2 0.4 1 --steps 400
--html path.html``) and ``view_arm.png`` (the
OpenManipulator-X of robots/, min-norm, all branches). Each scene is built through the Python
API, exported as meshcat's static HTML page with the overlay, rendered in headless Chromium
(tests/browser.py: --headless --no-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader)
at the animation's last frame, and written atomically. Exits on its own.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

import browser  # noqa: E402

from rrrr_pin import path  # noqa: E402
from rrrr_pin.cli.view_cmd import scene_for  # noqa: E402
from rrrr_pin.io import write_atomic  # noqa: E402
from rrrr_pin.methods import solve  # noqa: E402
from rrrr_pin.robot.model import load  # noqa: E402
from rrrr_pin.viz import export_html, path_scene  # noqa: E402

ARM = ROOT / "robots" / "open_manipulator_x_description" / "urdf" / "open_manipulator_x.urdf"


def _solve_scene(robot, target, method):
    iterative = method in ("newton", "paper")
    result = solve(robot, target, method=method, record=iterative)
    return scene_for(robot, result, all_branches=True, animate=iterative)


def scenes() -> dict[str, tuple]:
    """PNG name -> (robot, scene)."""
    paper = load()
    circle = path.circle_path([1.2, 0.3, 2.4], 0.5, normal=(0.2, 0.4, 1.0), steps=400)
    arm = load(ARM, frame="end_effector_link")
    return {
        "view.png": (paper, _solve_scene(paper, [1.5, -1.0, 2.5], "newton")),
        "view_path.png": (paper, path_scene(path.solve_path(circle, paper.links))),
        "view_arm.png": (arm, _solve_scene(arm, [0.2, 0.1, 0.25], "min-norm")),
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "docs", help="folder of the PNGs (default docs/)")
    parser.add_argument("--keep-html", action="store_true", help="also keep each HTML page next to its PNG")
    args = parser.parse_args()
    why = browser.chromium_missing()
    if why:
        print(f"error: {why}", file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory() as tmp:
        for name, (robot, scene) in scenes().items():
            html = export_html(robot, scene)
            page = Path(tmp) / "view.html"
            page.write_text(html, encoding="utf-8")
            write_atomic(args.out / name, browser.render_html(page))
            if args.keep_html:
                write_atomic(args.out / name.replace(".png", ".html"), html)
            print(f"wrote {args.out / name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
