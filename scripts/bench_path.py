#!/usr/bin/env python3
"""Time per path point of rrrr_pin.path.solve_path (single thread), median over a few runs.

Usage: scripts/bench_path.py [--points N] [--runs R]. Prints one line per method.
"""

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from rrrr_pin import path  # noqa: E402
from rrrr_pin.ik import family  # noqa: E402
from rrrr_pin.kinematics.dh import PAPER_LINKS, fk_position  # noqa: E402
from rrrr_pin.robot.model import load  # noqa: E402


def per_point(fn, count: int, runs: int) -> float:
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times) / count * 1e6


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=10_000)
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args()
    targets = path.circle_path([1.2, 0.3, 2.4], 0.5, normal=[0.2, 0.4, 1.0], steps=args.points)
    for policy in path.PITCH_POLICIES:
        sol = path.solve_path(targets, PAPER_LINKS, pitch_policy=policy)
        err = np.abs(fk_position(sol.q, PAPER_LINKS) - targets).max()
        us = per_point(lambda p=policy: path.solve_path(targets, PAPER_LINKS, pitch_policy=p),
                       len(targets), args.runs)
        print(f"solve_path {policy:10s} {len(targets)}-point circle: {us:6.2f} us/point "
              f"(median of {args.runs}; max FK error {err:.1e} m; {len(sol.breaks)} breaks)")
    line = path.line_path([1.5, -1.0, 2.5], [-1.8, 0.5, 1.5], steps=2400)  # the paper's P1 -> P2
    for policy in path.PITCH_POLICIES:
        ms = per_point(lambda p=policy: path.solve_path(line, PAPER_LINKS, pitch_policy=p), 1, args.runs) / 1e3
        print(f"solve_path {policy:10s} P1 -> P2 line, 2400 points: {ms:8.1f} ms (median of {args.runs})")
    few = targets[:200]
    sol = path.solve_path(few, PAPER_LINKS)

    def scalar_closest():
        prev = sol.q[0]
        for t in few[1:]:
            prev = family.closest(t, prev, PAPER_LINKS).q

    print(f"baseline: scalar family.closest() chained over {len(few) - 1} points: "
          f"{per_point(scalar_closest, len(few) - 1, 3):8.2f} us/point")
    robot = load()
    check_us = per_point(lambda: path.cross_check(sol, robot.model, robot.data, robot.frame_id), len(few), 3)
    print(f"cross_check (Newton from the previous point) over {len(few)} points: {check_us:8.2f} us/point")
    return 0


if __name__ == "__main__":
    sys.exit(main())
