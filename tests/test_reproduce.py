"""``rrrr-pin reproduce`` reproduces Tables 2 and 3 and shows what the paper got wrong.

The command runs once (module fixture); every check below recomputes its truth
independently: the printed tables (rrrr_pin.paper), closed-form FK, a brute-force
scan of the solution family, an independent Monte Carlo of the geometric branch.
"""

import contextlib
import io
import json
import math

import numpy as np
import pytest

from rrrr_pin.cli import main
from rrrr_pin.errors import NoSolution
from rrrr_pin.ik.family import solve_at_pitch_batch
from rrrr_pin.kinematics.dh import PAPER_LINKS, fk_position
from rrrr_pin.paper import PAPER_TARGETS, TABLE2, TABLE3
from rrrr_pin.paper.geometric import paper_geometric


def _run(argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    return code, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    folder = tmp_path_factory.mktemp("reproduction")
    argv = ["reproduce", "--out", str(folder / "figs"), "--json", str(folder / "figs" / "r.json"),
            "--markdown", str(folder / "tables.md"), "--repeats", "1", "--samples", "40000"]
    code, stdout, stderr = _run(argv)
    assert code == 0, stderr
    data = json.loads((folder / "figs" / "r.json").read_text())
    return {"stdout": stdout, "stderr": stderr, "json": data, "folder": folder,
            "markdown": (folder / "tables.md").read_text()}


def _newton(report, row):
    (case,) = [c for c in report["json"]["newton"]
               if c["paper_row"]["test"] == row.test and c["paper_row"]["simulation"] == row.simulation]
    return case


@pytest.mark.parametrize("row", TABLE2, ids=lambda r: f"test{r.test}-sim{r.simulation}")
def test_table2_cells_match_the_printed_precision(report, row):
    case = _newton(report, row)
    ours = case["paper"]
    q_deg = ours["details"]["q_deg"]  # the paper's own degree vector
    assert ours["method"] == "paper" and ours["status"] == "converged"
    assert np.allclose(np.radians(q_deg), ours["q"], rtol=0, atol=1e-15)
    assert [f"{v:.4f}" for v in q_deg] == [f"{v:.4f}" for v in row.q_deg]
    assert f"{np.linalg.norm(q_deg):.2f}" == f"{row.norm:.2f}"
    assert ours["iterations"] == row.iterations
    assert f"{ours['abs_err']:.4e}" == f"{row.abs_err:.4e}"
    # The report's own verdicts agree with ours, and the answer is a real IK solution.
    assert all(check["matches"] for check in case["checks"])
    assert np.linalg.norm(fk_position(np.radians(q_deg), PAPER_LINKS) - np.array(row.target)) < 5e-6


@pytest.mark.parametrize("row", TABLE3, ids=lambda r: f"test{r.test}")
def test_table3_cells_match_the_printed_precision(report, row):
    (case,) = [c for c in report["json"]["geometric"] if c["paper_row"]["test"] == row.test]
    assert [f"{v:.4f}" for v in case["q_deg"]] == [f"{v:.4f}" for v in row.q_deg]
    assert f"{np.linalg.norm(case['q_deg']):.2f}" == f"{row.norm:.2f}"
    assert all(check["matches"] for check in case["checks"])
    assert np.linalg.norm(fk_position(np.radians(case["q_deg"]), PAPER_LINKS) - np.array(row.target)) < 1e-12


def test_report_counts_every_printed_cell(report):
    cells = 4 * len(TABLE2) + 2 * len(TABLE3)
    assert report["json"]["cells"] == cells
    assert report["json"]["cells_matched"] == cells
    assert f"{cells} of {cells} printed cells" in report["stdout"]
    assert f"{cells} of {cells} printed cells" in report["markdown"]


@pytest.mark.parametrize("row", TABLE2, ids=lambda r: f"test{r.test}-sim{r.simulation}")
def test_corrected_newton_needs_a_twentieth_of_the_iterations(report, row):
    corrected = _newton(report, row)["corrected"]
    assert corrected["status"] == "converged"
    assert 20 * corrected["iterations"] <= row.iterations
    assert np.linalg.norm(fk_position(corrected["q"], PAPER_LINKS) - np.array(row.target)) < 1e-9


def _brute_min_norm(target, n=20000):
    """Least ||wrap(q)|| [rad] over a dense pitch grid of all four branches (FK-checked)."""
    pitch = np.linspace(-math.pi, math.pi, n)
    q, valid = solve_at_pitch_batch(np.tile(target, (n, 1)), pitch, PAPER_LINKS)
    q = q[valid]
    assert np.allclose(fk_position(q, PAPER_LINKS), target, atol=1e-9)
    return float(np.min(np.linalg.norm(q, axis=1)))


@pytest.mark.parametrize("index", range(len(PAPER_TARGETS)))
def test_true_least_norm_is_the_family_minimum_and_beats_the_paper(report, index):
    least = report["json"]["least_norm"][index]
    target = np.array(least["target"])
    assert np.allclose(target, PAPER_TARGETS[index])
    q = np.array(least["true"]["q"])
    assert np.linalg.norm(fk_position(q, PAPER_LINKS) - target) < 1e-9
    brute = math.degrees(_brute_min_norm(target))
    assert brute - 0.05 <= math.degrees(np.linalg.norm(q)) <= brute + 1e-6
    # The paper's "least norm" (its Simulation 2 row) is not the least.
    claim = next(r.norm for r in TABLE2 if r.target == PAPER_TARGETS[index] and r.simulation == 2)
    assert least["paper_claim_deg"] == claim
    assert math.degrees(np.linalg.norm(q)) < claim


def test_least_norm_gap_is_large_for_the_second_target(report):
    p2 = report["json"]["least_norm"][1]
    assert p2["paper_claim_deg"] - math.degrees(np.linalg.norm(p2["true"]["q"])) > 40.0


def test_normalizer_fires_at_iteration_2_on_zero_seeds_and_changes_their_rows(report):
    for row in TABLE2:
        case = _newton(report, row)
        if row.guess_deg == (0.0, 0.0, 0.0, 0.0):
            assert case["paper"]["details"]["normalizer_iterations"] == [2]
            bare = case["without_normalizer"]
            bare_deg = bare["details"]["q_deg"]
            printed = [f"{v:.4f}" for v in row.q_deg]
            assert [f"{v:.4f}" for v in bare_deg] != printed or bare["iterations"] != row.iterations
            assert bare["details"]["normalizer_iterations"] == []
            # Without it the iteration still lands on a solution, just not the printed one.
            assert np.linalg.norm(fk_position(np.radians(bare_deg), PAPER_LINKS) - np.array(row.target)) < 5e-6
        else:
            assert case["paper"]["details"]["normalizer_iterations"] == []


def test_predicted_iterations_track_the_observed_ones(report):
    for row in TABLE2:
        case = _newton(report, row)
        assert abs(case["predicted_late"] - row.iterations) / row.iterations < 0.01
        assert abs(case["predicted_early"] - row.iterations) / row.iterations < 0.15


def test_geometric_coverage_agrees_with_an_independent_monte_carlo(report):
    coverage = report["json"]["coverage"]
    rng = np.random.default_rng(12345)
    box = rng.uniform([-2.5, -2.5, -0.5], [2.5, 2.5, 4.5], size=(12000, 3))
    inside = box[np.linalg.norm(box - [0.0, 0.0, 2.0], axis=1) <= 2.5][:4000]
    solved = 0
    for point in inside:
        try:
            q = paper_geometric(point, PAPER_LINKS)
        except NoSolution:
            continue
        assert np.linalg.norm(fk_position(q, PAPER_LINKS) - point) < 1e-9
        solved += 1
    assert abs(coverage["share"] - solved / len(inside)) < 0.03
    assert 0.8 < coverage["share"] < 0.9


def test_named_unsolvable_target_is_reachable_and_unsolved(report):
    example = np.array(report["json"]["coverage"]["example"])
    assert np.linalg.norm(example - [0.0, 0.0, 2.0]) <= 2.5
    with pytest.raises(NoSolution):
        paper_geometric(example, PAPER_LINKS)
    assert "[" + ", ".join(f"{v:.4f}" for v in example) + "] m" in report["stdout"]


def test_progress_goes_to_stderr_and_tables_to_stdout(report):
    assert "Table 2 case 1/6" in report["stderr"]
    assert "Table 2 case" not in report["stdout"]
    assert "this machine" in report["stdout"]
    for header in ("Table 2", "Table 3", "corrected Newton", "Least norm", "/360 normalizer", "coverage"):
        assert header.lower() in report["markdown"].lower()
    assert "](figs/convergence.png)" in report["markdown"]


def test_out_path_that_is_a_file_is_refused_in_one_line(tmp_path):
    blocker = tmp_path / "file.txt"
    blocker.write_text("keep me")
    code, stdout, stderr = _run(["reproduce", "--out", str(blocker)])
    assert code == 2
    assert stderr.startswith("error: ") and stderr.count("\n") == 1 and "file.txt" in stderr
    assert "Traceback" not in stderr and stdout == ""
    assert blocker.read_text() == "keep me"


def test_json_path_that_is_a_folder_is_refused_before_any_work(tmp_path):
    code, stdout, stderr = _run(["reproduce", "--out", str(tmp_path / "o"), "--json", str(tmp_path)])
    assert code == 2 and stderr.startswith("error: ") and stderr.count("\n") == 1
    assert not (tmp_path / "o").exists()  # refused before the folder is made


@pytest.mark.parametrize("option", ["--repeats", "--samples"])
def test_non_positive_counts_are_refused(tmp_path, option):
    code, _, stderr = _run(["reproduce", "--out", str(tmp_path), option, "0"])
    assert code == 2 and stderr.startswith("error: ") and "'0'" in stderr


def test_markdown_tables_are_well_formed(report):
    table = []
    for line in report["markdown"].splitlines() + [""]:
        if line.startswith("|"):
            table.append(line.replace("\\|", ""))
            continue
        if table:
            assert len({row.count("|") for row in table}) == 1, table[0]
            assert set(table[1].replace("|", "").split()) == {"---"}
            table = []


def test_markdown_into_a_marked_report_keeps_its_prose(report, tmp_path):
    document = tmp_path / "REPORT.md"
    document.write_text(
        "# Prose before\n<!-- reproduce:begin -->\nstale\n<!-- reproduce:end -->\nprose after\n")
    argv = ["reproduce", "--out", str(tmp_path / "f"), "--markdown", str(document), "--repeats", "1",
            "--samples", "1000"]
    code, _, _ = _run(argv)
    text = document.read_text()
    assert code == 0
    assert text.startswith("# Prose before\n<!-- reproduce:begin -->\n") and text.endswith(
        "<!-- reproduce:end -->\nprose after\n")
    assert "stale" not in text and "### Table 2" in text
