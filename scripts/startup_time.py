#!/usr/bin/env python3
"""Start-up cost of rrrr-pin against ``import pinocchio``: medians of interleaved fresh processes.

Runs each command RUNS times (default 5), interleaved (a, b, c, d, a, b, c, d, ...) so that
a change of machine load hits every command alike, each in a fresh process from a folder
outside the checkout, and prints each median wall time [s] and its difference to
``import pinocchio``. Usage: ``python scripts/startup_time.py [RUNS]``.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

PYTHON = sys.executable
RRRR_PIN = str(Path(PYTHON).parent / "rrrr-pin")
COMMANDS = {
    "import pinocchio": [PYTHON, "-c", "import pinocchio"],
    "import rrrr_pin": [PYTHON, "-c", "import rrrr_pin"],
    "import rrrr_pin; rrrr_pin.load": [PYTHON, "-c", "import rrrr_pin; rrrr_pin.load"],
    "rrrr-pin solve 1.5 -1 2.5": [RRRR_PIN, "solve", "1.5", "-1", "2.5"],
}
BASELINE = "import pinocchio"


def _time(argv: list[str], cwd: str) -> float:
    start = time.perf_counter()
    done = subprocess.run(argv, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    elapsed = time.perf_counter() - start
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(argv)} failed ({done.returncode}): {done.stderr.strip()}")
    return elapsed


def main() -> int:
    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    env_note = os.environ.get("PYTHONPATH", "")
    times: dict[str, list[float]] = {name: [] for name in COMMANDS}
    with tempfile.TemporaryDirectory() as cwd:
        for argv in COMMANDS.values():  # one warm-up each (file cache), not counted
            _time(argv, cwd)
        for _ in range(runs):
            for name, argv in COMMANDS.items():
                times[name].append(_time(argv, cwd))
    medians = {name: statistics.median(values) for name, values in times.items()}
    base = medians[BASELINE]
    print(f"median of {runs} interleaved runs (fresh processes), python {sys.version.split()[0]}"
          + (f", PYTHONPATH={env_note}" if env_note else ""))
    width = max(map(len, COMMANDS))
    for name, median in medians.items():
        diff = "" if name == BASELINE else f"  ({median - base:+.3f} s vs {BASELINE})"
        print(f"  {name:{width}s}  {median:.3f} s{diff}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
