"""``rrrr-pin bench``'s ``solve --batch`` rows: the command itself, in-process, on the paper's arm and real arms.

``cli-batch-newton@N`` and ``cli-batch-min-norm@N`` (the paper's arm) and ``cli-batch-ARM@N`` (min-norm
inside the limits of each arm of :data:`rrrr_pin.bench.real_arms.REAL_ARMS`): rows from a CSV to a
discarded output, per row [us], timed once after the compiled kernel is loaded.
"""

from __future__ import annotations

import contextlib
import io
import os
import tempfile
import time

import numpy as np

from ..bench.real_arms import REAL_ARMS, arm_cases, real_arm
from ..robot.model import load

__all__ = ["cli_batch_rows"]


def cli_batch_rows(row, rows_n: int, seed: int, say) -> list:
    """``rrrr-pin solve --batch`` per row [us], in-process: the paper arm (newton, min-norm) and each real arm."""
    from importlib import import_module

    main = import_module("rrrr_pin.cli").main  # the command itself (the facade is this package: a late look-up)

    out = []
    jobs = [("cli-batch-newton", None, "newton"), ("cli-batch-min-norm", None, "min-norm")]
    jobs += [(f"cli-batch-{name}", name, "min-norm") for name in REAL_ARMS]
    for label, name, method in jobs:
        if name is None:
            from ..kinematics.workspace import sample_reachable
            robot = load()
            targets = sample_reachable(rows_n, robot.links, rng=np.random.default_rng(seed))
            extra = []
        else:
            robot, path, frame = real_arm(name)
            targets, _ = arm_cases(robot, rows_n, seed + 2, name)
            extra = ["--urdf", str(path), "--frame", frame]
            extra += [a for k, v in REAL_ARMS[name][2].items() for a in ("--lock", f"{k}={v}")]
        say(f"{label}: rrrr-pin solve --batch of {rows_n:,} rows")
        with tempfile.TemporaryDirectory() as tmp:
            source = os.path.join(tmp, "targets.csv")
            np.savetxt(source, targets, delimiter=",", fmt="%.17g", header="x,y,z", comments="")
            sink = io.StringIO()
            start = time.perf_counter()
            with contextlib.redirect_stdout(sink), contextlib.redirect_stderr(io.StringIO()):
                code = main(["solve", "--batch", source, "--method", method, *extra])
            per = (time.perf_counter() - start) / rows_n * 1e6
        ok = code == 0 and sink.getvalue().count("\n") >= rows_n
        out.append(row(f"{label}@{rows_n}", np.array([per]), np.zeros(rows_n) if ok else np.full(rows_n, np.inf),
                       1e-9, f"rrrr-pin solve --batch --method {method} in-process, per row (exit {code}), timed once",
                       n=rows_n))
    return out
