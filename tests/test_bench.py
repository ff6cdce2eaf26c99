"""The benchmark harness: every row is there, measured on answers checked by FK (no timing asserts)."""

import json
import math

import numpy as np
import pytest

from rrrr_pin.bench import (
    BenchReport,
    BenchRow,
    batch_plot,
    comparisons,
    format_comparisons,
    format_table,
    from_json,
    run,
    suite,
    timing,
)
from rrrr_pin.cli import main


@pytest.fixture(scope="module")
def report():
    return run(targets=40, batch_sizes=(1, 100), with_peers=False, arm_targets=15)


def test_every_solver_row_is_present(report):
    names = [r.solver for r in report.rows]
    required = ["paper", "newton", "solve-newton", "geometric", "closest", "min-norm", "family-at-pitch",
                "newton-ur5", "newton-panda"]
    for n in (1, 100):
        required += [f"batch-at-pitch@{n}", f"batch-newton@{n}", f"batch-min-norm@{n}", f"batch-closest@{n}"]
    for name in required:
        assert name in names, name
    assert not any(name.startswith("batch-family@") for name in names)  # renamed batch-at-pitch
    assert len(names) == len(set(names))


def test_success_and_errors_are_judged_by_fk(report):
    for name in ("newton", "solve-newton", "closest", "min-norm", "batch-newton@100", "batch-min-norm@100",
                 "batch-closest@100"):
        row = report.row(name)
        assert row.success_rate == 1.0 and row.max_error_m <= 1e-10, row
    paper = report.row("paper")
    assert paper.success_rate == 1.0 and 1e-8 < paper.max_error_m <= 1e-5  # its 1e-6 deg step stop
    geometric = report.row("geometric")
    assert 0.5 < geometric.success_rate < 1.0  # one branch of the family: not every target
    at_pitch = report.row("batch-at-pitch@100")
    assert 0.5 < at_pitch.success_rate < 1.0 and "some branch exists" in at_pitch.note  # not full coverage
    for name in ("newton-ur5", "newton-panda"):
        row = report.row(name)
        assert row.n == 15 and row.success_rate >= 0.9 and row.max_error_m <= 1e-10, row
        assert report.noise[f"{name}_within_limits"] == 1.0  # respect_limits=True
    assert report.noise["solve-newton_validated"] == 1.0
    for row in report.rows:
        assert 0.0 <= row.success_rate <= 1.0


def test_row_statistics_are_computed_from_the_times():
    times = [1.0, 2.0, 3.0, 4.0, 100.0]
    errors = [0.0, 1e-11, 1e-9, math.inf, 5e-11]
    row = suite._row("x", times, errors, 1e-10, "note")
    assert row.median_us == 3.0 and row.mean_us == 22.0
    assert row.p95_us == pytest.approx(80.8)  # linear interpolation between 4 and 100
    assert row.n == 5 and row.success_rate == 0.6 and row.max_error_m == 5e-11
    assert suite._row("y", [7.0], [math.inf], 1e-10, n=1000).n == 1000
    assert suite._row("y", [7.0], [math.inf], 1e-10).max_error_m == math.inf


def test_repeat_batch_warms_up_small_and_stops_after_a_slow_call():
    calls = []

    def fn(k):
        calls.append(k)
        return k

    out, per = timing.repeat_batch(fn, 5_000, 3)
    assert calls == [timing.WARMUP_TARGETS, 5_000, 5_000, 5_000] and out == 5_000 and len(per) == 3
    calls.clear()
    out, per = timing.repeat_batch(fn, 5_000, 3, slow_s=0.0)  # every call is "slow": timed once
    assert calls == [timing.WARMUP_TARGETS, 5_000] and len(per) == 1 and per[0] > 0


def test_alternating_timing_takes_every_case_in_turns_of_a_chunk():
    log = []

    def solver(name):
        def fn(x):
            log.append((name, x))
            return (name, x)
        return fn

    cases = [(i,) for i in range(7)]
    out = timing.time_alternating({"a": solver("a"), "b": solver("b")}, cases, chunk=3, warmup=2)
    # Warm-up (untimed) first, then a's chunk, b's chunk, and so on; the last chunk is short.
    assert log == ([("a", 0), ("a", 1), ("b", 0), ("b", 1)] + [("a", i) for i in (0, 1, 2)]
                   + [("b", i) for i in (0, 1, 2)] + [("a", i) for i in (3, 4, 5)] + [("b", i) for i in (3, 4, 5)]
                   + [("a", 6), ("b", 6)])
    for name in "ab":
        answers, times = out[name]
        assert answers == [(name, i) for i in range(7)]  # in case order, one per case
        assert times.shape == (7,) and np.all(times >= 0)


def test_the_goal_rows_are_timed_alternately(report):
    """newton and solve-newton (and rtb's ETS row, when installed) are measured in the same turns."""
    assert "alternately" in report.row("newton").note


def _synthetic(**medians) -> BenchReport:
    rows = []
    for name, value in medians.items():
        median, success = value if isinstance(value, tuple) else (value, 1.0)
        rows.append(BenchRow(name, 10, median, 2 * median, 3 * median, success, 1e-11, 1e-10))
    return BenchReport(machine={}, rows=tuple(rows))


def test_comparisons_judge_each_goal_with_its_measured_value():
    report = _synthetic(**{"newton": 10.0, "solve-newton": 20.0, "rtb-ik_LM-ets@1e-10": 25.0, "paper": 5_000.0,
                           "closest": 15.0, "min-norm": 40.0, "batch-min-norm@1000000": (0.5, 0.99),
                           "newton-ur5": 100.0, "rtb-ik_LM-ets-ur5@1e-10": 50.0})
    by_label = {c.label: c for c in comparisons(report)}
    solve = by_label["solve-newton / newton"]
    assert solve.value == 2.0 and solve.mean == 2.0 and solve.met is False
    assert solve.verdict() == "missed by 1.33x (over)"
    rtb = by_label["rtb-ik_LM-ets@1e-10 / newton"]
    assert rtb.value == 2.5 and rtb.met is True and rtb.verdict() == "met"
    paper = by_label["paper / newton"]
    assert paper.value == 500.0 and paper.verdict() == "missed by 2.00x (short)"
    assert by_label["closest [us]"].met is True and by_label["min-norm [us]"].verdict() == "missed by 2.00x (over)"
    assert by_label["batch-min-norm@1000000 [us/target]"].met is True
    success = by_label["batch-min-norm@1000000 success"]
    assert success.met is False and success.verdict() == "missed by 1.00 points"
    missing = by_label["batch-newton@1000000 [us/target]"]
    assert missing.value is None and missing.met is None and missing.verdict() == "not measured"
    ur5 = by_label["rtb-ik_LM-ets-ur5@1e-10 / newton-ur5"]
    assert ur5.value == 0.5 and not ur5.has_goal and ur5.verdict() == "rtb-ik_LM-ets-ur5@1e-10 2.00x faster"
    text = format_comparisons(report)
    assert "solve-newton / newton" in text and "missed by 1.33x" in text and "not measured" in text
    obj = json.loads(json.dumps([c.as_json() for c in comparisons(report)], allow_nan=False))
    assert obj[0] == {"label": "solve-newton / newton", "kind": "ratio", "value": 2.0, "mean": 2.0,
                      "goal": "<= 1.50x", "met": False, "verdict": "missed by 1.33x (over)"}


def test_table_and_json_and_plot(report):
    table = format_table(report)
    for text in ("mean us", "p95 us", "x paper", "comparison", "solve-newton / newton", "noise:", "machine:",
                 "within the URDF's joint limits"):
        assert text in table, text
    newton = report.row("newton")
    line = next(line for line in table.splitlines() if line.startswith("newton "))
    assert f"{newton.mean_us:.3f}" in line and f"{newton.p95_us:.3f}" in line
    png = batch_plot(report)
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 5_000
    obj = {"results": [r.as_json() for r in report.rows]}
    text = json.dumps(obj, allow_nan=False)
    row = json.loads(text)["results"][0]
    assert {"solver", "n", "median_us", "mean_us", "p95_us", "success_rate", "max_error_m", "accuracy_m",
            "note"} <= set(row)
    assert np.isfinite(row["mean_us"])


def test_cli_refuses_a_bad_json_path_before_running(capsys, tmp_path):
    code = main(["bench", "--quick", "--json", str(tmp_path / "missing" / "b.json")])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("error: ") and "missing" in err


def test_a_saved_run_reads_back_to_the_same_tables(report):
    """What scripts/bench_goals.py prints for docs/PERFORMANCE.md is the run's own table."""
    payload = json.loads(json.dumps({"machine": report.machine, "noise": report.noise,
                                     "results": [r.as_json() for r in report.rows]}, allow_nan=False))
    again = from_json(payload)
    assert [r.solver for r in again.rows] == [r.solver for r in report.rows]
    assert format_comparisons(again) == format_comparisons(report)
    assert format_table(again) == format_table(report)
