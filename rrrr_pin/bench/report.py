"""The benchmark's report: a :class:`~rrrr_pin.bench.BenchReport` as text tables and a plot.

Pure functions of a report: nothing here prints or writes a file. Times in microseconds,
errors in metres; matplotlib is imported only inside :func:`batch_plot`.

:func:`format_table` prints every row (median, mean, p95), then :func:`comparisons`: the
ratios the project's goals are stated in (``solve-newton`` <= 1.5x ``newton``, rtb's
``ik_LM`` >= 2x ``newton``, ...), each with its measured value and whether it is met.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .real_arms import REAL_ARMS
from .suite import ARMS, BenchReport, BenchRow

__all__ = ["Comparison", "comparisons", "format_table", "format_comparisons", "batch_plot", "from_json"]

BIG_BATCH = 1_000_000


@dataclass(frozen=True)
class Comparison:
    """One line of the ratio table: a measured value, and the goal it is held to (if any).

    ``kind`` is ``"ratio"`` (``value`` = time of ``a`` / time of ``b``, medians; ``mean``
    the same of the means), ``"us"`` (``value`` = the median time [us], ``mean`` the
    mean) or ``"fraction"`` (a success rate; ``mean`` is None). ``value`` is None when a
    row is missing (a peer not installed, a batch size not run). ``at_most`` / ``at_least``
    is the goal's bound (None: no goal, the line is information).
    """

    label: str
    kind: str
    value: float | None
    mean: float | None = None
    at_most: float | None = None
    at_least: float | None = None
    faster: tuple[str, str] | None = None  # (a, b) of a ratio a / b, to say which is faster

    @property
    def has_goal(self) -> bool:
        """A bound is set."""
        return self.at_most is not None or self.at_least is not None

    @property
    def met(self) -> bool | None:
        """The goal is met (None: no goal or not measured)."""
        if not self.has_goal or self.value is None:
            return None
        if self.at_most is not None and self.value > self.at_most:
            return False
        return not (self.at_least is not None and self.value < self.at_least)

    def goal_text(self) -> str:
        """The goal, e.g. ``<= 1.5x`` (``-`` for none)."""
        if not self.has_goal:
            return "-"
        op, bound = ("<=", self.at_most) if self.at_most is not None else (">=", self.at_least)
        return f"{op} {_format(self.kind, bound)}"

    def verdict(self) -> str:
        """``met``, ``missed by ...`` (a factor for times and ratios, points for success), or a note."""
        if self.value is None:
            return "not measured"
        if not self.has_goal:
            if self.kind == "ratio" and self.faster and self.value > 0:
                a, b = self.faster
                return f"{b} {self.value:.2f}x faster" if self.value >= 1 else f"{a} {1 / self.value:.2f}x faster"
            return ""
        if self.met:
            return "met"
        if self.kind == "fraction":
            bound = self.at_least if self.at_least is not None else self.at_most
            return f"missed by {abs(bound - self.value) * 100:.2f} points"
        if self.at_most is not None and self.value > self.at_most:
            return f"missed by {self.value / self.at_most:.2f}x (over)"
        return f"missed by {self.at_least / self.value:.2f}x (short)" if self.value > 0 else "missed"

    def as_json(self) -> dict:
        """The line as a JSON object (non-finite numbers as null)."""
        def clean(v):
            return None if isinstance(v, float) and not math.isfinite(v) else v

        return {"label": self.label, "kind": self.kind, "value": clean(self.value), "mean": clean(self.mean),
                "goal": None if not self.has_goal else self.goal_text(), "met": self.met, "verdict": self.verdict()}


def _format(kind: str, value: float | None) -> str:
    if value is None:
        return "-"
    if kind == "fraction":
        return f"{value:.2%}"
    if kind == "ratio":
        return f"{value:.0f}x" if value >= 100 else f"{value:.2f}x"
    return f"{value:.3f} us" if value < 10 else f"{value:.1f} us"


def _ratio(report: BenchReport, a: str, b: str, **goal) -> Comparison:
    ra, rb = report.row(a), report.row(b)
    label = f"{a} / {b}"
    if ra is None or rb is None:
        return Comparison(label, "ratio", None, **goal)
    return Comparison(label, "ratio", ra.median_us / rb.median_us, ra.mean_us / rb.mean_us, faster=(a, b), **goal)


def _time(report: BenchReport, name: str, unit: str = "us", **goal) -> Comparison:
    row = report.row(name)
    label = f"{name} [{unit}]"
    return Comparison(label, "us", None if row is None else row.median_us, None if row is None else row.mean_us,
                      **goal)


def _success(report: BenchReport, name: str, **goal) -> Comparison:
    row = report.row(name)
    return Comparison(f"{name} success", "fraction", None if row is None else row.success_rate, **goal)


def comparisons(report: BenchReport) -> list[Comparison]:
    """The ratio table: what the issue's goals compare, each with its bound (if it has one)."""
    big_min_norm, big_newton = f"batch-min-norm@{BIG_BATCH}", f"batch-newton@{BIG_BATCH}"
    lines = [
        _ratio(report, "solve-newton", "newton", at_most=1.5),
        _ratio(report, "rtb-ik_LM-ets@1e-10", "newton", at_least=2.0),
        _ratio(report, "paper", "newton", at_least=1000.0),
        _time(report, "closest", at_most=20.0),
        _time(report, "min-norm", at_most=20.0),
        _time(report, big_min_norm, "us/target", at_most=1.0),
        _success(report, big_min_norm, at_least=1.0),
        _time(report, big_newton, "us/target", at_most=1.0),
        _success(report, big_newton),
        _ratio(report, "rtb-ik_LM@1e-10", "newton"),
    ]
    lines += [_ratio(report, f"rtb-ik_LM-ets-{arm}@1e-10", f"newton-{arm}") for arm in ARMS]
    for arm in REAL_ARMS:  # issue 20: the exact answers inside the limits, no slower than newton
        lines += [_ratio(report, f"solve-closest-{arm}", f"solve-newton-{arm}", at_most=1.0),
                  _ratio(report, f"solve-min-norm-{arm}", f"solve-newton-{arm}", at_most=1.0),
                  _ratio(report, f"family-closest-{arm}", f"family-closest-{arm}-nolimits", at_most=1.5),
                  _ratio(report, f"family-min-norm-{arm}", f"family-min-norm-{arm}-nolimits", at_most=1.5),
                  _ratio(report, f"solve-newton-{arm}", "solve-newton", at_most=1.0),
                  _ratio(report, f"rtb-ik_LM-ets-{arm}@1e-10", f"solve-newton-{arm}"),
                  _ratio(report, f"cli-batch-{arm}@10000", "cli-batch-newton@10000", at_most=2.0)]
    return lines


def from_json(payload: dict) -> BenchReport:
    """The report of a ``rrrr-pin bench --json`` file's object (nulls read back as inf / NaN).

    So that the tables (:func:`format_table`, :func:`format_comparisons`) can be printed
    again from one saved run, e.g. for docs/PERFORMANCE.md (``scripts/bench_goals.py``).
    """
    def row(obj: dict) -> BenchRow:
        values = {k: obj.get(k) for k in BenchRow.__dataclass_fields__}
        for key in ("median_us", "mean_us", "p95_us", "max_error_m"):
            values[key] = math.inf if values[key] is None else float(values[key])
        values["note"] = values["note"] or ""
        return BenchRow(**values)

    return BenchReport(machine=payload.get("machine", {}), rows=tuple(row(r) for r in payload["results"]),
                       noise=payload.get("noise", {}))


def format_comparisons(report: BenchReport) -> str:
    """The ratio table as text: comparison, median, mean, goal, verdict."""
    lines_in = comparisons(report)
    width = max(len(c.label) for c in lines_in)
    head = f"{'comparison':{width}s} {'median':>10s} {'mean':>10s} {'goal':>10s}  verdict"
    lines = [head, "-" * (len(head) + 24)]
    for c in lines_in:
        mean = _format(c.kind, c.mean) if c.kind != "fraction" else ""
        lines.append(f"{c.label:{width}s} {_format(c.kind, c.value):>10s} {mean:>10s} {c.goal_text():>10s}  "
                     f"{c.verdict()}")
    lines.append("goals are judged on the medians (batch rows: the median time per target of their timed calls); "
                 "a ratio a / b > 1 means b is faster.")
    return "\n".join(lines)


def _is_arm_row(row: BenchRow) -> bool:
    return any(f"-{arm}" in row.solver for arm in ARMS)


def format_table(report: BenchReport) -> str:
    """The report as text: every row (times in us, errors in m), the ratio table, the noise and the machine."""
    paper = report.row("paper")
    peer_rows = [r for r in report.rows if r.solver.startswith(("rtb-ik_LM", "ikpy")) and not _is_arm_row(r)]
    fastest = min(peer_rows, key=lambda r: r.median_us) if peer_rows else None
    width = max([26, *(len(r.solver) for r in report.rows)])
    peer_head = "x " + (fastest.solver if fastest else "peer")
    head = (f"{'solver':{width}s} {'n':>9s} {'median us':>11s} {'mean us':>11s} {'p95 us':>11s} {'success':>8s} "
            f"{'max err m':>10s} {'x paper':>9s} {peer_head:>{max(12, len(peer_head))}s}")
    lines = [head, "-" * len(head)]
    for r in report.rows:
        arm = _is_arm_row(r)  # another arm: the RRRR rows' ratios do not apply
        vs_paper = f"{paper.median_us / r.median_us:9.0f}" if paper and not arm else f"{'-':>9s}"
        vs_peer = (f"{fastest.median_us / r.median_us:{max(12, len(peer_head))}.2f}" if fastest and not arm
                   else f"{'-':>{max(12, len(peer_head))}s}")
        lines.append(f"{r.solver:{width}s} {r.n:9d} {r.median_us:11.3f} {r.mean_us:11.3f} {r.p95_us:11.3f} "
                     f"{r.success_rate:8.2%} {r.max_error_m:10.1e} {vs_paper} {vs_peer}")
    lines.append("")
    lines.append("x paper / x peer: how many times faster than the paper's method / the fastest peer on the RRRR arm "
                 "(medians; '-' for the UR5 and Panda rows).")
    lines.append("success: FK error within the row's bound (1e-10 m ours and the rtb @1e-10 rows, 1e-5 m paper, "
                 "1e-6 m the other peers); UR5 and Panda judged by Pinocchio's FK.")
    lines.append("batch-at-pitch: success = some branch exists at pitch 0, not full coverage of the workspace.")
    lines.append("")
    lines.append(format_comparisons(report))
    lines.append("")
    noise = report.noise
    if {"start", "end", "calibration_spread"} <= set(noise):
        lines.append(
            f"noise: the same 2,000 Newton solves took {noise['start']:.1f} us (start) and {noise['end']:.1f} us "
            f"(end) per solve, a spread of {noise['calibration_spread']:.0%}; ratios within one run are more "
            f"reliable than absolute figures."
        )
    for key, value in noise.items():
        if key.endswith("_within_1e-10"):
            lines.append(f"{key.removesuffix('_within_1e-10')}: {value:.1%} of its answers are within 1e-10 m.")
        elif key.endswith("_within_limits"):
            lines.append(f"{key.removesuffix('_within_limits')}: {value:.1%} of its answers are within the "
                         f"URDF's joint limits.")
    if "solve-newton_validated" in noise:
        lines.append(f"solve-newton: {noise['solve-newton_validated']:.1%} of its answers validated by the family.")
    m = report.machine
    if m:
        lines.append(f"machine: {m['cpu']}, {m['cores']} cores, Python {m['python']}, numpy {m['numpy']}, "
                     f"pinocchio {m['pinocchio']}, {m['date']}")
    return "\n".join(lines)


def batch_plot(report: BenchReport) -> bytes:
    """PNG: time per target [us] against batch size N for the batch rows, log-log."""
    from io import BytesIO

    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 4.2), dpi=120)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    for prefix, label in (("batch-at-pitch@", "closed-form family at pitch 0 (4 branches; not full coverage)"),
                          ("batch-newton@", "corrected Newton, from q = 0"),
                          ("batch-min-norm@", "family search: least norm"),
                          ("batch-closest@", "family search: closest to a random seed")):
        rows = sorted((r for r in report.rows if r.solver.startswith(prefix)), key=lambda r: r.n)
        if rows:
            ax.plot([r.n for r in rows], [r.median_us for r in rows], "o-", label=label)
    for name, style, dy in (("newton", "--", 3), ("rtb-ik_LM-ets@1e-10", ":", -10)):  # labels above / below
        row = report.row(name)
        if row is not None:
            ax.axhline(row.median_us, linestyle=style, color="grey")
            ax.annotate(f"{name} (single) {row.median_us:.0f} us", (1, row.median_us), fontsize=8,
                        xytext=(2, dy), textcoords="offset points")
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
