"""How the benchmark times a solver: one call per case, several solvers alternately, whole batches.

Times in microseconds, from ``time.perf_counter_ns``; warm-up calls are never timed.
Nothing here prints.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

__all__ = ["SLOW_BATCH_S", "WARMUP_TARGETS", "ALTERNATE_CHUNK", "time_each", "time_alternating", "repeat_batch"]

SLOW_BATCH_S = 10.0  # s: a batch call slower than this is timed once, not repeated
WARMUP_TARGETS = 1_000  # a batch solver is warmed up on at most this many targets (untimed)
ALTERNATE_CHUNK = 100  # cases per turn when solvers whose ratio is a goal are timed alternately


def time_each(fn: Callable, cases, *, warmup: int = 20):
    """Call ``fn(*case)`` for each case; return (answers, times in us). Warm-up calls are untimed."""
    for case in cases[:warmup]:
        fn(*case)
    clock = time.perf_counter_ns
    answers, times = [], np.empty(len(cases))
    for i, case in enumerate(cases):
        start = clock()
        answers.append(fn(*case))
        times[i] = (clock() - start) / 1e3
    return answers, times


def time_alternating(fns: dict, cases, *, chunk: int = ALTERNATE_CHUNK, warmup: int = 20):
    """Time several solvers on the same cases, in alternating chunks of ``chunk`` cases.

    ``fns`` maps a name to ``fn(*case)``. Each solver is warmed up on the first ``warmup``
    cases (untimed), then the cases are taken ``chunk`` at a time and every solver times that
    chunk in turn: each stays warm within its chunk, and a change of the machine's load during
    the run affects all of them alike, so their ratios are measured under the same conditions.
    Returns {name: (answers, times in us)}.
    """
    for fn in fns.values():
        for case in cases[:warmup]:
            fn(*case)
    clock = time.perf_counter_ns
    out = {name: ([], np.empty(len(cases))) for name in fns}
    for lo in range(0, len(cases), chunk):
        part = cases[lo : lo + chunk]
        for name, fn in fns.items():
            answers, times = out[name]
            for i, case in enumerate(part, lo):
                start = clock()
                answers.append(fn(*case))
                times[i] = (clock() - start) / 1e3
    return out


def repeat_batch(fn: Callable[[int], object], n: int, repeats: int, *, slow_s: float = SLOW_BATCH_S):
    """Time ``fn(n)`` (a whole batch of the first n targets) up to ``repeats`` times.

    ``fn(k)`` solves the first k targets. It is warmed up (untimed) on at most
    :data:`WARMUP_TARGETS` of them; a call slower than ``slow_s`` ends the repeats (a
    batch of a million targets that takes minutes is timed once). Returns the last
    answer and the per-target time [us] of each timed call.
    """
    fn(min(n, WARMUP_TARGETS))
    out, per_target = None, []
    for _ in range(repeats):
        start = time.perf_counter_ns()
        out = fn(n)
        elapsed = (time.perf_counter_ns() - start) / 1e3
        per_target.append(elapsed / n)
        if elapsed > slow_s * 1e6:
            break
    return out, np.array(per_target)
