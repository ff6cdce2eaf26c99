"""Median time of a bare newton() against a validated rrrr_pin.solve() on the same targets, in one process.

    .venv/bin/python scripts/bench_validated_solve.py [--targets 2000] [--repeats 3]

Prints each repeat's medians [us] and their ratio (the performance issue's goal: <= 1.5).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import rrrr_pin
from rrrr_pin.ik.newton import newton
from rrrr_pin.kinematics.dh import PAPER_LINKS
from rrrr_pin.kinematics.workspace import sample_reachable


def _median_us(fn, targets) -> float:
    times = []
    for t in targets:
        start = time.perf_counter()
        fn(t)
        times.append(time.perf_counter() - start)
    return 1e6 * float(np.median(times))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--targets", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    robot = rrrr_pin.load()
    targets = sample_reachable(args.targets, PAPER_LINKS, rng=np.random.default_rng(0))
    seed = np.radians([-30.0, 0.0, -30.0, 60.0])
    for _ in range(args.repeats):
        bare = _median_us(lambda t: newton(robot.model, robot.data, robot.frame_id, t, seed), targets)
        validated = _median_us(lambda t: rrrr_pin.solve(robot, t), targets)
        print(f"newton {bare:.1f} us   solve (validated) {validated:.1f} us   ratio {validated / bare:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
