#!/usr/bin/env python3
"""Make the figures of docs/PATHS.md and print the figures they show.

* docs/path_policies.png: the smooth and the min-motion pitch policy side by side on the paper's
  P1 -> P2 line (joint angles, |sin q3| = the distance from the straight elbow, and the largest
  joint step against the number of points);
* docs/path_timed.png: the timed trajectory q(t), qd(t) of that line (toppra, --vmax 90 --amax 180);
* docs/path_joints.png: the joint plot of a line through the base axis (`rrrr-pin path ... --plot`).

Usage: scripts/path_figures.py [--out DIR] (default: docs/ of the checkout).
"""

import argparse
import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from rrrr_pin import path  # noqa: E402
from rrrr_pin.io import write_atomic  # noqa: E402
from rrrr_pin.kinematics.dh import PAPER_LINKS as L  # noqa: E402

P1, P2 = [1.5, -1.0, 2.5], [-1.8, 0.5, 1.5]
POLICIES = (("smooth", "-", "smooth (default)"), ("min-motion", "--", "min-motion"))
STEPS = (300, 600, 1200, 2400)


def _policies_figure(fmt: str = "png") -> bytes:
    import io

    from matplotlib.figure import Figure

    pts = path.line_path(P1, P2, steps=1200)
    sols = {p: path.solve_path(pts, L, pitch_policy=p) for p, _, _ in POLICIES}
    fraction = np.linspace(0.0, 1.0, len(pts))
    fig = Figure(figsize=(11.0, 7.0), layout="constrained")
    grid = fig.add_gridspec(2, 2, height_ratios=(3, 2))
    angles, sines, steps = fig.add_subplot(grid[0, :]), fig.add_subplot(grid[1, 0]), fig.add_subplot(grid[1, 1])
    for policy, style, label in POLICIES:
        q = np.degrees(np.unwrap(sols[policy].q, axis=0))
        for k in range(4):
            angles.plot(fraction, q[:, k], style, color=f"C{k}", lw=1.4,
                        label=f"q{k + 1} {label}" if policy == "smooth" or k == 0 else None)
        sines.plot(fraction, np.abs(np.sin(sols[policy].q[:, 2])), style, color="k", lw=1.2, label=label)
        largest = [math.degrees(path.solve_path(path.line_path(P1, P2, steps=n), L, pitch_policy=policy)
                                .max_joint_step) for n in STEPS]
        steps.loglog(STEPS, largest, style + "o", color="k", lw=1.2, label=label)
        for n, v in zip(STEPS, largest, strict=True):
            steps.annotate(f"{v:.2f}", (n, v), textcoords="offset points", xytext=(4, 4), fontsize=7)
    angles.set_title("the paper's P1 -> P2 line, 1200 points: joint angles (solid: smooth, dashed: min-motion)")
    angles.set_ylabel("joint angle [deg], unwrapped")
    angles.set_xlabel("fraction of the path")
    angles.legend(fontsize=7, ncols=5, loc="upper left")
    angles.grid(alpha=0.3)
    sines.set_title("|sin q3|: 0 is the straight elbow (a pitch window's end)", fontsize=9)
    sines.set_xlabel("fraction of the path")
    sines.set_ylim(0.0, 1.05)
    sines.legend(fontsize=8)
    sines.grid(alpha=0.3)
    steps.loglog(STEPS, [2.4 * STEPS[0] / n for n in STEPS], ":", color="gray", lw=1.0, label="slope -1 (smooth)")
    steps.set_title("largest joint step [deg] against the number of points", fontsize=9)
    steps.set_xlabel("points on the path")
    steps.legend(fontsize=8)
    steps.grid(alpha=0.3, which="both")
    out = io.BytesIO()
    fig.savefig(out, format=fmt, dpi=100)
    return out.getvalue()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parents[1] / "docs")
    args = parser.parse_args()
    print("largest joint step [deg] on the P1 -> P2 line (rrrr-pin path line 1.5 -1 2.5 -1.8 0.5 1.5 --steps N):")
    for policy, _, _ in POLICIES:
        row = []
        for n in STEPS:
            sol = path.solve_path(path.line_path(P1, P2, steps=n), L, pitch_policy=policy)
            row.append(f"{n}: {math.degrees(sol.max_joint_step):.3f} ({len(sol.breaks)} breaks)")
        print(f"  {policy:10s} " + ", ".join(row))
    circle = path.circle_path([1.6, 0.0, L.a1], 0.86, normal=[0.0, 1.0, 0.0], steps=100)
    margin = L.reach - np.linalg.norm(circle - [0.0, 0.0, L.a1], axis=1).max()
    print(f"largest joint step [deg] on the circle 1.6 0 2 0.86 --normal 0 1 0 ({margin:.3f} m inside the reach):")
    for policy, _, _ in POLICIES:
        row = []
        for n in STEPS:
            sol = path.solve_path(path.circle_path([1.6, 0.0, L.a1], 0.86, normal=[0.0, 1.0, 0.0], steps=n), L,
                                  pitch_policy=policy)
            row.append(f"{n}: {math.degrees(sol.max_joint_step):.3f} ({len(sol.breaks)} breaks)")
        print(f"  {policy:10s} " + ", ".join(row))
    pts = path.line_path(P1, P2, steps=2400)
    times = []
    for _ in range(5):
        start = time.perf_counter()
        path.solve_path(pts, L)
        times.append(time.perf_counter() - start)
    print(f"smooth solve of the 2400-point line: median {sorted(times)[2]:.3f} s of 5 runs")
    write_atomic(args.out / "path_policies.png", _policies_figure())
    sol = path.solve_path(path.line_path(P1, P2, steps=300), L)
    timed = path.time_path(sol, vmax=math.radians(90.0), amax=math.radians(180.0))
    print(f"timed P1 -> P2 (300 points, vmax 90 deg/s, amax 180 deg/s^2): {timed.duration:.3f} s")
    write_atomic(args.out / "path_timed.png", path.plot_trajectory(sol, timed=timed))
    axis = path.solve_path(path.line_path([-1.2, 0.0, 2.5], [1.2, 0.0, 2.5], steps=121), L)
    print(f"line through the base axis (121 points): breaks {[(b.index, str(b.kind)) for b in axis.breaks]}, "
          f"largest joint step {math.degrees(axis.max_joint_step):.3f} deg")
    write_atomic(args.out / "path_joints.png", path.plot_trajectory(axis))
    print(f"wrote {args.out / 'path_policies.png'}, {args.out / 'path_timed.png'}, {args.out / 'path_joints.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
