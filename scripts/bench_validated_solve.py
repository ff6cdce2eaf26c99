"""The single-solve goals in one process: bare newton(), validated solve(), rtb's ik_LM on a prebuilt ETS, the paper.

    .venv/bin/python scripts/bench_validated_solve.py [--targets 2000] [--repeats 3] [--paper 20]

Each repeat times, alternately in chunks of 100 cases as ``rrrr-pin bench`` does
(:func:`rrrr_pin.bench.timing.time_alternating`), on the same random reachable targets and
seeds (half from q = 0, half random), the medians [us] of ``newton``, ``rrrr_pin.solve`` (validated),
roboticstoolbox's ``ets.ik_LM`` at 1e-10 m (when installed: the benchmark's
``rtb-ik_LM-ets@1e-10`` row) and the paper's method (``--paper`` targets, its ~800
iterations take ~20 ms each), and prints their ratios against newton (the performance
issue's goals: solve / newton <= 1.5, rtb / newton >= 2, paper / newton >= 1000).
"""

from __future__ import annotations

import argparse
import math
import time
import warnings

import numpy as np

import rrrr_pin
from rrrr_pin import paper
from rrrr_pin.bench import peers
from rrrr_pin.bench.timing import time_alternating
from rrrr_pin.ik.newton import newton
from rrrr_pin.kinematics.workspace import sample_reachable
from rrrr_pin.robot.urdf import DEFAULT_URDF


def _median_us(fn, cases) -> float:
    times = []
    clock = time.perf_counter_ns
    for case in cases:
        start = clock()
        fn(*case)
        times.append(clock() - start)
    return float(np.median(times)) / 1e3


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--targets", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--paper", type=int, default=20, help="targets of the paper's method (0: skip it)")
    args = parser.parse_args()
    robot = rrrr_pin.load()
    model, data, frame = robot.model, robot.data, robot.frame_id
    rng = np.random.default_rng(0)
    targets = sample_reachable(args.targets, robot.links, rng=rng)
    half = len(targets) // 2
    seeds = np.vstack([np.zeros((half, 4)), rng.uniform(-math.pi, math.pi, (len(targets) - half, 4))])
    cases = list(zip(targets, seeds))
    rows = {
        "newton": lambda t, s: newton(model, data, frame, t, s),
        "solve-newton": lambda t, s: rrrr_pin.solve(robot, t, guess=s),
    }
    if peers.has_rtb():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            rows["rtb-ik_LM-ets@1e-10"] = peers.rtb_ik_lm_ets(DEFAULT_URDF, "endpoint").solve
    guess = np.array([-30.0, 0.0, -30.0, 60.0])
    paper_cases = [(t, guess) for t in targets[: args.paper]]
    for _ in range(args.repeats):
        medians = {name: float(np.median(times)) for name, (_, times) in time_alternating(rows, cases).items()}
        if paper_cases:
            medians["paper"] = _median_us(lambda t, g: paper.paper_newton(model, data, frame, t, g), paper_cases)
        bare = medians["newton"]
        print("   ".join(f"{name} {value:.1f} us" for name, value in medians.items()))
        print("   ".join(f"{name} / newton {value / bare:.2f}" for name, value in medians.items() if name != "newton"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
