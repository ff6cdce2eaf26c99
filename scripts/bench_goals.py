"""Print the goal table and the machine of a saved benchmark run, ready for docs/PERFORMANCE.md.

    .venv/bin/rrrr-pin bench --quick --json docs/bench-quick.json
    .venv/bin/python scripts/bench_goals.py docs/bench-quick.json

Prints, from that one run: the machine line, the ratio table (``format_comparisons``: each goal
with its median, mean and verdict) in a ```text block, and the median / mean / p95 of the
rows the goals compare, and per arm which of rtb's ik_LM and our newton is faster. Nothing is
measured here.
"""

from __future__ import annotations

import argparse
import json

from rrrr_pin.bench.report import format_comparisons, from_json

ROWS = ("newton", "solve-newton", "rtb-ik_LM-ets@1e-10", "paper", "batch-newton@1000000",
        "newton-ur5", "rtb-ik_LM-ets-ur5@1e-10", "newton-panda", "rtb-ik_LM-ets-panda@1e-10")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("json", help="the file written by rrrr-pin bench --json")
    args = parser.parse_args()
    with open(args.json, encoding="utf-8") as handle:
        report = from_json(json.load(handle))
    m, noise = report.machine, report.noise
    print(f"Machine: {m.get('cpu')}, {m.get('cores')} cores; Python {m.get('python')}, numpy {m.get('numpy')}, "
          f"Pinocchio {m.get('pinocchio')}; run {m.get('date')}; calibration spread "
          f"{noise.get('calibration_spread', float('nan')):.0%}.")
    print()
    print("```text")
    print(format_comparisons(report))
    print("```")
    print()
    print("| row | median us | mean us | p95 us | success |")
    print("|---|---:|---:|---:|---:|")
    for name in ROWS:
        row = report.row(name)
        if row is not None:
            print(f"| `{name}` | {row.median_us:.3f} | {row.mean_us:.3f} | {row.p95_us:.3f} | {row.success_rate:.2%} |")
    print()
    print(where_rtb_is_faster(report))
    return 0


PAIRS = (("rtb-ik_LM-ets@1e-10", "newton", "the RRRR arm"), ("rtb-ik_LM-ets-ur5@1e-10", "newton-ur5", "UR5"),
         ("rtb-ik_LM-ets-panda@1e-10", "newton-panda", "Panda"))


def where_rtb_is_faster(report) -> str:
    """One sentence per arm: which of rtb's ik_LM (prebuilt ETS, 1e-10 m) and our newton has the lower median."""
    lines = []
    for peer, ours, arm in PAIRS:
        a, b = report.row(peer), report.row(ours)
        if a is None or b is None:
            continue
        faster, slower = (a, b) if a.median_us < b.median_us else (b, a)
        lines.append(f"- {arm}: `{faster.solver}` is faster in the median, {faster.median_us:.1f} against "
                     f"{slower.median_us:.1f} us ({slower.median_us / faster.median_us:.2f}x); mean "
                     f"{a.mean_us:.1f} (rtb) against {b.mean_us:.1f} us (ours), p95 {a.p95_us:.1f} against "
                     f"{b.p95_us:.1f} us; success {a.success_rate:.1%} (rtb) and {b.success_rate:.1%} (ours).")
    return "\n".join(lines)


if __name__ == "__main__":
    raise SystemExit(main())
