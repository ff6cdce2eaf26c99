"""``rrrr-pin bench [--quick] [--json FILE]``: time every solver and its peers in one run."""

from __future__ import annotations

import json
import sys

from ..errors import InvalidInput
from ..io import check_output_path, write_atomic
from ._common import output_file, seed_int

__all__ = ["register", "run", "format_table"]


def register(sub) -> None:
    """Add the ``bench`` sub-command."""
    parser = sub.add_parser("bench", help="benchmark the solvers against the paper's method and the peers")
    parser.add_argument("--quick", action="store_true", help="fewer targets (every row kept); under a minute")
    parser.add_argument("--json", metavar="FILE", type=output_file,
                        help="also write the results as JSON (atomically)")
    parser.add_argument("--seed", type=seed_int, default=0, help="seed of the random targets (default 0)")
    parser.add_argument("--plot", metavar="PNG", type=output_file,
                        help="also plot time per target against batch size (atomically)")
    parser.set_defaults(func=run)


def format_table(report) -> str:
    """The report as a text table with ratios to the paper's method and to the fastest peer."""
    paper = report.row("paper")
    peer_rows = [r for r in report.rows if r.solver.startswith(("rtb-ik_LM", "ikpy"))]
    fastest = min(peer_rows, key=lambda r: r.median_us) if peer_rows else None
    head = (f"{'solver':22s} {'n':>9s} {'median us':>11s} {'p95 us':>10s} {'success':>8s} "
            f"{'max err m':>10s} {'x paper':>9s} {'x ' + (fastest.solver if fastest else 'peer'):>12s}")
    lines = [head, "-" * len(head)]
    for r in report.rows:
        vs_paper = f"{paper.median_us / r.median_us:9.0f}" if paper else f"{'-':>9s}"
        vs_peer = f"{fastest.median_us / r.median_us:12.2f}" if fastest else f"{'-':>12s}"
        lines.append(f"{r.solver:22s} {r.n:9d} {r.median_us:11.3f} {r.p95_us:10.3f} {r.success_rate:8.2%} "
                     f"{r.max_error_m:10.1e} {vs_paper} {vs_peer}")
    lines.append("")
    lines.append("x paper / x peer: how many times faster than the paper's method / the fastest peer (medians).")
    lines.append("success: FK error within the row's bound (1e-10 m ours and rtb-ik_LM@1e-10, 1e-5 m paper, "
                 "1e-6 m the other peers).")
    noise = report.noise
    lines.append(
        f"noise: the same 2,000 Newton solves took {noise['start']:.1f} us (start) and {noise['end']:.1f} us (end) "
        f"per solve, a spread of {noise['calibration_spread']:.0%}; ratios within one run are more reliable "
        f"than absolute figures."
    )
    for key, value in noise.items():
        if key.endswith("_within_1e-10"):
            lines.append(f"{key.removesuffix('_within_1e-10')}: {value:.1%} of its answers are within 1e-10 m.")
    m = report.machine
    lines.append(f"machine: {m['cpu']}, {m['cores']} cores, Python {m['python']}, numpy {m['numpy']}, "
                 f"pinocchio {m['pinocchio']}, {m['date']}")
    return "\n".join(lines)


def batch_plot(report) -> bytes:
    """PNG: time per target [us] against batch size N for the batch rows, log-log."""
    from io import BytesIO

    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 4.2), dpi=120)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    for prefix, label in (("batch-family@", "closed-form family at a pitch (4 branches)"),
                          ("batch-newton@", "corrected Newton, from q = 0")):
        rows = sorted((r for r in report.rows if r.solver.startswith(prefix)), key=lambda r: r.n)
        ax.plot([r.n for r in rows], [r.median_us for r in rows], "o-", label=label)
    for name, style in (("newton", "--"), ("rtb-ik_LM", ":")):
        row = report.row(name)
        if row is not None:
            ax.axhline(row.median_us, linestyle=style, color="grey")
            ax.annotate(f"{name} (single) {row.median_us:.0f} us", (1, row.median_us), fontsize=8,
                        xytext=(2, 3), textcoords="offset points")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("batch size N (targets per call)")
    ax.set_ylabel("time per target [us], median")
    ax.set_title("rrrr-pin batch solvers: time per target against batch size")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    buffer = BytesIO()
    fig.savefig(buffer, format="png")
    return buffer.getvalue()


def run(args) -> int:
    """Run the benchmark, print the table, optionally write JSON and the plot."""
    from ..bench.suite import run as run_bench

    for option in (args.json, args.plot):
        if option:
            check_output_path(option)
    if args.plot and not args.plot.lower().endswith(".png"):
        raise InvalidInput("--plot", args.plot, "must end in .png")
    report = run_bench(quick=args.quick, seed=args.seed, progress=lambda m: print(f"... {m}", file=sys.stderr))
    print(format_table(report))
    if args.json:
        payload = {"machine": report.machine, "noise": report.noise,
                   "results": [r.as_json() for r in report.rows]}
        write_atomic(args.json, json.dumps(payload, indent=2, allow_nan=False) + "\n")
    if args.plot:
        write_atomic(args.plot, batch_plot(report))
    return 0
