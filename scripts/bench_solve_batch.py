#!/usr/bin/env python3
"""Wall time and peak memory of ``rrrr-pin solve --batch FILE --json`` on big CSVs of reachable targets.

Writes CSVs (header ``x,y,z``) of uniformly sampled reachable targets of the paper's arm,
1e6 rows (and 1e7 with ``--with-1e7``), then runs ``rrrr-pin solve --batch FILE --json``
on each as a subprocess, its stdout sent to /dev/null, and prints the wall time [s], the
child's peak resident set size [MB] (``ru_maxrss`` of that child, from ``os.wait4``) and
its exit code (0: every target solved, 1: one was not). Extra arguments after ``--`` go to
``rrrr-pin solve`` (e.g. ``-- --method min-norm``).

Usage: ``python scripts/bench_solve_batch.py [--rows N ...] [--with-1e7] [--dir DIR] [--json FILE] [-- ARGS]``.
The CSVs are kept in DIR (default: a temporary folder, removed at the end) and reused
when they already hold the requested number of rows.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

RRRR_PIN = Path(sys.executable).parent / "rrrr-pin"
CHUNK = 1_000_000  # rows sampled and written at a time (bounded memory for 1e7)


def _command() -> list[str]:
    """The ``rrrr-pin`` console script next to this Python, else ``python -m rrrr_pin``."""
    return [str(RRRR_PIN)] if RRRR_PIN.is_file() else [sys.executable, "-m", "rrrr_pin"]


def write_targets(path: Path, rows: int, *, seed: int = 0) -> Path:
    """Write ``rows`` reachable targets [m] to ``path`` as CSV with header x,y,z (reused if already complete)."""
    from rrrr_pin.kinematics.workspace import sample_reachable
    from rrrr_pin.robot.model import load

    if path.is_file():
        with path.open("rb") as handle:
            if sum(1 for _ in handle) == rows + 1:
                return path
    links = load().links
    rng = np.random.default_rng(seed)
    part = path.with_suffix(".part")
    with part.open("w", encoding="utf-8") as handle:
        handle.write("x,y,z\n")
        left = rows
        while left:
            n = min(left, CHUNK)
            np.savetxt(handle, sample_reachable(n, links, rng=rng), fmt="%.17g", delimiter=",")
            left -= n
    part.replace(path)
    return path


def run_batch(csv: Path, extra: list[str]) -> dict:
    """Run ``rrrr-pin solve --batch csv --json [extra]`` with stdout to /dev/null; wall time, peak RSS, exit code."""
    argv = [*_command(), "solve", "--batch", str(csv), "--json", *extra]
    start = time.perf_counter()
    with open(os.devnull, "wb") as sink:
        child = subprocess.Popen(argv, stdout=sink, stderr=subprocess.PIPE)
        stderr = child.stderr.read()  # drained while it runs: a full pipe would block the child
        child.stderr.close()
        _, status, usage = os.wait4(child.pid, 0)  # this child's own resource usage
    wall = time.perf_counter() - start
    child.returncode = os.waitstatus_to_exitcode(status)  # reaped by wait4: tell Popen
    return {
        "command": " ".join(argv[:1] + ["solve", "--batch", csv.name, "--json", *extra]) + " > /dev/null",
        "wall_s": wall,
        "peak_rss_mb": usage.ru_maxrss / 1024,  # Linux: kilobytes
        "user_s": usage.ru_utime,
        "sys_s": usage.ru_stime,
        "exit_code": child.returncode,
        "stderr_tail": stderr.decode(errors="replace").strip().splitlines()[-3:],
    }


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    extra: list[str] = []
    if "--" in argv:
        cut = argv.index("--")
        argv, extra = argv[:cut], argv[cut + 1 :]
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rows", type=int, nargs="+", default=[1_000_000], help="row counts (default 1000000)")
    parser.add_argument("--with-1e7", action="store_true", help="also 10,000,000 rows")
    parser.add_argument("--dir", type=Path, help="keep the CSVs here (default: a temporary folder)")
    parser.add_argument("--json", type=Path, help="also write the figures as JSON")
    args = parser.parse_args(argv)
    sizes = sorted(set(args.rows) | ({10_000_000} if args.with_1e7 else set()))
    folder = args.dir or Path(tempfile.mkdtemp(prefix="rrrr-pin-batch-"))
    folder.mkdir(parents=True, exist_ok=True)
    results = []
    try:
        for rows in sizes:
            start = time.perf_counter()
            csv = write_targets(folder / f"targets-{rows}.csv", rows)
            made = time.perf_counter() - start
            print(f"{rows:,} rows: CSV {csv.stat().st_size / 1e6:.0f} MB ready in {made:.1f} s; solving ...",
                  file=sys.stderr, flush=True)
            result = {"rows": rows, **run_batch(csv, extra)}
            results.append(result)
            print(f"{rows:>10,} rows  wall {result['wall_s']:8.1f} s  ({result['wall_s'] / rows * 1e6:7.1f} us/row)  "
                  f"peak RSS {result['peak_rss_mb']:8.0f} MB  user {result['user_s']:.1f} s  "
                  f"exit {result['exit_code']}", flush=True)
            if result["exit_code"] not in (0, 1):
                print("  stderr: " + " | ".join(result["stderr_tail"]), flush=True)
    finally:
        if args.dir is None:
            shutil.rmtree(folder, ignore_errors=True)
    if args.json:
        payload = {"machine": {"platform": platform.platform(), "cores": os.cpu_count(),
                               "python": platform.python_version()}, "results": results}
        args.json.write_text(json.dumps(payload, indent=2) + "\n", encoding="utf-8")
    return 0 if all(r["exit_code"] in (0, 1) for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
