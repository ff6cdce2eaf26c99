#!/usr/bin/env python3
"""Speed of the family searches: single ``closest`` / ``min_norm`` and the batch twins, one run.

Prints the median [us] of single :func:`rrrr_pin.ik.family.closest` (random seeds in
[-pi, pi)) and :func:`rrrr_pin.ik.family.min_norm` calls on the paper's arm, and the
wall time per target [us] of :func:`closest_batch` / :func:`min_norm_batch` at each N,
with the success rate (target answered and FK(q) within 1e-10 m of it). Targets are
uniform in the workspace volume (``sample_reachable``). Wall times on a shared machine are
noisy: the process CPU time is printed beside them; compare figures of one run.

Usage: ``python scripts/bench_family.py [--sizes 10000 100000 1000000] [--single 300]``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from rrrr_pin.ik import family  # noqa: E402
from rrrr_pin.kinematics.dh import PAPER_LINKS, fk_position  # noqa: E402
from rrrr_pin.kinematics.workspace import sample_reachable  # noqa: E402

ACCURACY = 1e-10
"""FK residual [m] counted as a success."""


def _single(count: int, rng: np.random.Generator) -> None:
    targets = sample_reachable(count, PAPER_LINKS, rng=rng)
    seeds = rng.uniform(-np.pi, np.pi, (count, 4))
    for name, call in (("closest", lambda i: family.closest(targets[i], seeds[i], PAPER_LINKS)),
                       ("min-norm", lambda i: family.min_norm(targets[i], PAPER_LINKS))):
        for i in range(min(count, 20)):  # warm-up
            call(i)
        times, cpu, good = [], [], 0
        for i in range(count):
            start, start_cpu = time.perf_counter(), time.process_time()
            found = call(i)
            times.append(time.perf_counter() - start)
            cpu.append(time.process_time() - start_cpu)
            good += np.linalg.norm(fk_position(found.q, PAPER_LINKS) - targets[i]) <= ACCURACY
        times = np.array(times) * 1e6
        print(f"{name:>10} single: median {np.median(times):8.1f} us  p90 {np.percentile(times, 90):8.1f} us  "
              f"(CPU median {np.median(cpu) * 1e6:.1f} us)  success {good / count:.4f}  ({count} targets)")


def _batch(sizes: list[int], rng: np.random.Generator) -> None:
    big = sample_reachable(max(sizes), PAPER_LINKS, rng=rng)
    seeds = rng.uniform(-np.pi, np.pi, (len(big), 4))
    for n in sorted(sizes):
        for name, call in (("batch-min-norm", lambda k: family.min_norm_batch(big[:k], PAPER_LINKS)),
                           ("batch-closest", lambda k: family.closest_batch(big[:k], seeds[:k], PAPER_LINKS))):
            start, start_cpu = time.perf_counter(), time.process_time()
            out = call(n)
            wall, cpu = time.perf_counter() - start, time.process_time() - start_cpu
            err = np.linalg.norm(fk_position(out.q, PAPER_LINKS) - big[:n], axis=1)
            success = float(np.mean(out.ok & (err <= ACCURACY)))
            print(f"{name}@{n}: {wall / n * 1e6:8.3f} us/target  ({wall:.2f} s; CPU {cpu / n * 1e6:.3f} us/target)  "
                  f"success {success:.6f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="*", default=[10_000, 100_000, 1_000_000],
                        help="batch sizes N (targets)")
    parser.add_argument("--single", type=int, default=300, help="targets timed one by one")
    parser.add_argument("--seed", type=int, default=0, help="random seed")
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    if args.single:
        _single(args.single, rng)
    if args.sizes:
        _batch(args.sizes, rng)


if __name__ == "__main__":
    main()
