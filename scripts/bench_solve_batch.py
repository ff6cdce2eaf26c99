#!/usr/bin/env python3
"""Wall time and peak memory of ``rrrr-pin solve --batch FILE --json`` on big CSVs of reachable targets.

Writes CSVs (header ``x,y,z``) of uniformly sampled reachable targets of the paper's arm,
1e6 rows (and 1e7 with ``--with-1e7``), then runs ``rrrr-pin solve --batch FILE --json``
on each as a subprocess, its stdout sent to /dev/null, and prints the wall time [s], the
child's peak resident set size [MB] (GNU ``/usr/bin/time``'s ``%M``; see :func:`run_batch`) and
its exit code (0: every target solved, 1: one was not). For comparison, measured in this
process in the same run, after the runs: the vectorised Newton kernel's own time on the
smallest CSV's targets (:func:`rrrr_pin.ik.batch.newton_batch` from the paper's guess, what
``solve --batch`` runs for newton) and the time to parse that CSV
(:class:`rrrr_pin.cli.batch_read.BatchFile`, no solving); the ratios wall / kernel, wall /
(kernel + parse) and the peak RSS of the largest over the smallest file are printed. Extra arguments after ``--`` go to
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


TIME = Path("/usr/bin/time")


def run_batch(csv: Path, extra: list[str]) -> dict:
    """Run ``rrrr-pin solve --batch csv --json [extra]`` with stdout to /dev/null; wall time, peak RSS, exit code.

    The peak RSS comes from GNU ``/usr/bin/time -f %M`` when it is there: a child started by
    this (large) Python process through vfork/posix_spawn inherits this process's RSS high-water
    mark in its own ``ru_maxrss`` (Linux records the old memory's peak at exec), so ``os.wait4``
    alone would report the bench's memory, not the solver's. ``/usr/bin/time`` is small, and
    the solver it starts reports its own peak.
    """
    argv = [*_command(), "solve", "--batch", str(csv), "--json", *extra]
    with tempfile.NamedTemporaryFile("r", suffix=".time") as report:
        wrapped = [str(TIME), "-f", "%M %U %S", "-o", report.name, *argv] if TIME.is_file() else argv
        start = time.perf_counter()
        with open(os.devnull, "wb") as sink:
            child = subprocess.Popen(wrapped, stdout=sink, stderr=subprocess.PIPE)
            stderr = child.stderr.read()  # drained while it runs: a full pipe would block the child
            child.stderr.close()
            _, status, usage = os.wait4(child.pid, 0)
        wall = time.perf_counter() - start
        child.returncode = os.waitstatus_to_exitcode(status)  # reaped by wait4: tell Popen
        timed = report.read().split() if TIME.is_file() else []
    if len(timed) >= 3:
        peak_mb, user, system, how = int(timed[-3]) / 1024, float(timed[-2]), float(timed[-1]), "/usr/bin/time %M"
    else:
        peak_mb, user, system, how = usage.ru_maxrss / 1024, usage.ru_utime, usage.ru_stime, "wait4 ru_maxrss"
    return {
        "command": " ".join(argv[:1] + ["solve", "--batch", csv.name, "--json", *extra]) + " > /dev/null",
        "wall_s": wall,
        "peak_rss_mb": peak_mb,
        "peak_rss_from": how,
        "user_s": user,
        "sys_s": system,
        "exit_code": child.returncode,
        "stderr_tail": stderr.decode(errors="replace").strip().splitlines()[-3:],
    }


def reference(csv: Path) -> dict:
    """The kernel's own time [s] on the CSV's targets and the time [s] to parse the CSV (in this process)."""
    from rrrr_pin.cli.batch_read import BatchFile
    from rrrr_pin.ik.batch import newton_batch
    from rrrr_pin.paper.tables import PAPER_GUESS
    from rrrr_pin.robot.model import load

    start = time.perf_counter()
    batch = BatchFile(str(csv)).open(10**9)
    blocks = [values for _, values, _ in batch.rows()]
    batch.close()
    parse = time.perf_counter() - start
    targets = np.concatenate(blocks)[:, :3]
    start = time.perf_counter()
    out = newton_batch(targets, np.array(PAPER_GUESS), load().links)
    kernel = time.perf_counter() - start
    return {"rows": len(targets), "parse_s": parse, "kernel_s": kernel,
            "kernel_us_per_target": kernel / len(targets) * 1e6, "kernel_converged": int(np.count_nonzero(out.success))}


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
        first = results[0]  # after every run: this process's memory must not grow before a child starts
        if first["rows"] <= 1_000_000 and not extra:
            ref = reference(folder / f"targets-{first['rows']}.csv")
            first["reference"] = ref
            wall, kernel, parse = first["wall_s"], ref["kernel_s"], ref["parse_s"]
            print(f"{first['rows']:>10,} rows  kernel {kernel:6.2f} s ({ref['kernel_us_per_target']:.2f} us/row)  "
                  f"parse {parse:.2f} s  wall / kernel = {wall / kernel:.2f}  "
                  f"wall / (kernel + parse) = {wall / (kernel + parse):.2f}", flush=True)
        if len(results) > 1:
            print(f"peak RSS {results[-1]['rows']:,} / {first['rows']:,} rows = "
                  f"{results[-1]['peak_rss_mb'] / first['peak_rss_mb']:.2f}", flush=True)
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
