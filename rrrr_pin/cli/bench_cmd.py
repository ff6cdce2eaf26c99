"""``rrrr-pin bench [--quick] [--json FILE] [--plot PNG]``: time every solver and its peers in one run.

The JSON has ``machine``, ``noise``, ``results`` (one object per row: ``solver``, ``n``,
``median_us``, ``mean_us``, ``p95_us``, ``success_rate``, ``max_error_m``, ``accuracy_m``,
``note``) and ``comparisons`` (the ratio table: ``label``, ``kind``, ``value``, ``mean``,
``goal``, ``met``, ``verdict``). Fields are added, never renamed.
"""

from __future__ import annotations

import json
import sys

from ..errors import InvalidInput
from ..io import check_output_path, write_all_atomic
from .common import check_distinct_outputs, output_file, seed_int

__all__ = ["register", "run"]


def register(sub) -> None:
    """Add the ``bench`` sub-command."""
    parser = sub.add_parser("bench", help="benchmark the solvers against the paper's method and the peers")
    parser.add_argument("--quick", action="store_true",
                        help="fewer single-solve and arm targets (every row kept; the batch rows keep their "
                             "sizes, N = 1e6 included)")
    parser.add_argument("--json", metavar="FILE", type=output_file,
                        help="also write the results as JSON (atomically)")
    parser.add_argument("--seed", type=seed_int, default=0, help="seed of the random targets (default 0)")
    parser.add_argument("--plot", metavar="PNG", type=output_file,
                        help="also plot time per target against batch size (atomically)")
    parser.set_defaults(func=run)


def run(args) -> int:
    """Run the benchmark, print the table, optionally write JSON and the plot."""
    from ..bench.report import batch_plot, comparisons, format_table
    from ..bench.suite import run as run_bench

    for option in (args.json, args.plot):
        if option:
            check_output_path(option)
    check_distinct_outputs({"--json": args.json, "--plot": args.plot})
    if args.plot and not args.plot.lower().endswith(".png"):
        raise InvalidInput("--plot", args.plot, "must end in .png")
    from .bench_batch import cli_batch_rows
    from .progress import Progress, wanted

    with Progress("benchmarking", enabled=wanted()) as bar:  # a terminal: a spinner; else the stage lines
        report = run_bench(quick=args.quick, seed=args.seed,
                           progress=bar.describe if bar.enabled else lambda m: print(f"... {m}", file=sys.stderr),
                           extra=lambda row, say: cli_batch_rows(row, 10_000, args.seed, say))
    print(format_table(report))
    outputs = []
    if args.json:
        payload = {"machine": report.machine, "noise": report.noise,
                   "results": [r.as_json() for r in report.rows],
                   "comparisons": [c.as_json() for c in comparisons(report)]}
        outputs.append((args.json, json.dumps(payload, indent=2, allow_nan=False) + "\n"))
    if args.plot:
        outputs.append((args.plot, batch_plot(report)))
    write_all_atomic(outputs)  # both or neither
    return 0
