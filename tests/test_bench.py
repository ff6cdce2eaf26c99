"""The benchmark harness: every row is there, measured on answers checked by FK (no timing asserts)."""

import json

import pytest

from rrrr_pin.bench import run
from rrrr_pin.cli import main
from rrrr_pin.cli.bench_cmd import batch_plot, format_table


@pytest.fixture(scope="module")
def report():
    return run(targets=40, batch_sizes=(1, 100), with_peers=False)


def test_every_solver_row_is_present(report):
    names = [r.solver for r in report.rows]
    for required in ("paper", "newton", "geometric", "closest", "min-norm", "family-at-pitch",
                     "batch-family@1", "batch-family@100", "batch-newton@1", "batch-newton@100",
                     "batch-min-norm@100", "batch-closest@100"):
        assert required in names


def test_success_and_errors_are_judged_by_fk(report):
    for name in ("newton", "closest", "min-norm", "batch-newton@100", "batch-min-norm@100"):
        row = report.row(name)
        assert row.success_rate == 1.0 and row.max_error_m <= 1e-10, row
    paper = report.row("paper")
    assert paper.success_rate == 1.0 and 1e-8 < paper.max_error_m <= 1e-5  # its 1e-6 deg step stop
    geometric = report.row("geometric")
    assert 0.5 < geometric.success_rate < 1.0  # one branch of the family: not every target
    for row in report.rows:
        assert row.median_us > 0 and row.p95_us >= row.median_us * 0.999 or row.n == 1


def test_table_and_json_and_plot(report, tmp_path):
    table = format_table(report)
    assert "x paper" in table and "noise:" in table and "machine:" in table
    png = batch_plot(report)
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 5_000
    obj = {"results": [r.as_json() for r in report.rows]}
    text = json.dumps(obj, allow_nan=False)
    row = json.loads(text)["results"][0]
    assert {"solver", "n", "median_us", "p95_us", "success_rate", "max_error_m"} <= set(row)


def test_cli_refuses_a_bad_json_path_before_running(capsys, tmp_path):
    code = main(["bench", "--quick", "--json", str(tmp_path / "missing" / "b.json")])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("error: ") and "missing" in err
