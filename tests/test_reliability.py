"""Findings of the reliability review: tolerances that scale with the arm, typed errors for
API misuse, batch-CSV details and the smaller message fixes. Each test failed before its fix.
"""

from __future__ import annotations

import io
import json
import math
import sys

import numpy as np
import pinocchio as pin
import pytest

import rrrr_pin
from rrrr_pin.checks import as_xyz, check_model_data, target_rows
from rrrr_pin.cli import main
from rrrr_pin.errors import InvalidInput, RrrrPinError, Unreachable
from rrrr_pin.ik import family
from rrrr_pin.ik.batch import newton_batch
from rrrr_pin.ik.newton import newton, random_configuration
from rrrr_pin.ik.tolerance import DEFAULT_TOL, FLOOR_ULPS, arm_size, default_tol, effective_tol
from rrrr_pin.kinematics.dh import LinkLengths, fk_position
from rrrr_pin.methods import solve, solve_all
from rrrr_pin.paper import paper_newton

P = [1.5, -1.0, 2.5]
BIG = 10**400


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def robot():
    return rrrr_pin.load()


def _targets(links: LinkLengths, n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return fk_position(rng.uniform(-math.pi, math.pi, (n, 4)), links)


# --- 1. tolerances scale with the arm -------------------------------------------------------------


def test_the_paper_arm_keeps_exactly_1e_10_m(robot):
    size = arm_size(robot.model, robot.frame_id)
    assert size == pytest.approx(4.5)  # a1 + a2 + a3 + a4
    assert default_tol(size) == DEFAULT_TOL == 1e-10
    assert effective_tol(None, size) == 1e-10
    result = newton(robot.model, robot.data, robot.frame_id, P, np.zeros(4))
    assert result.converged and result.residual < 1e-10


def test_default_tolerance_is_relative_for_tiny_and_huge_arms():
    assert default_tol(4e-6) == pytest.approx(4e-16)  # 1e-10 of the size
    assert default_tol(4e6) == pytest.approx(4e-5)  # 1e-11 of the size
    assert default_tol(1.0) == default_tol(10.0) == 1e-10  # continuous at the band's ends
    assert effective_tol(1e-30, 4e6) == FLOOR_ULPS * math.ulp(4e6)  # never below the resolution


@pytest.mark.parametrize("scale", [1e6, 1e-6])
def test_newton_solves_huge_and_tiny_arms_to_a_relative_tolerance(scale):
    links = LinkLengths(scale, scale, scale, scale)
    arm = rrrr_pin.load(links=links)
    for target in _targets(links, 20, seed=3):
        result = rrrr_pin.solve(arm, target)
        assert result.converged, result.status  # 1e6: stalled at 1e-10 m before
        assert result.residual <= 2e-10 * 4 * scale  # 1e-6: 1e-5 relative was "converged" before
        assert result.validated, result.validation


def test_batch_newton_uses_the_same_relative_rule():
    links = LinkLengths(1e6, 1e6, 1e6, 1e6)
    targets = _targets(links, 200, seed=4)
    out = newton_batch(targets, np.zeros(4), links)
    assert all(s is rrrr_pin.Status.CONVERGED for s in out.status)  # the 1e-10 m cap was below resolution
    tiny = LinkLengths(1e-6, 1e-6, 1e-6, 1e-6)
    out = newton_batch(_targets(tiny, 50, seed=5), np.zeros(4), tiny)
    assert np.all(out.residual[out.status == rrrr_pin.Status.CONVERGED] < 4e-16)
    with pytest.raises(InvalidInput, match="larger than the arm's size"):
        newton_batch(targets[:2], np.zeros(4), LinkLengths(2, 1, 1, 0.5), tol=1e300)


def test_the_reviewed_outer_shell_example_is_solved(capsys):
    code, out, err = run(capsys, "solve", "2.01", "0", "1", "--links", "1", "1", "1", "0.01")
    assert code == 0, out + err
    assert "validated       True" in out


def test_outer_shell_of_a_short_last_link_for_random_directions():
    links = LinkLengths(1, 1, 1, 0.01)
    arm = rrrr_pin.load(links=links)
    rng = np.random.default_rng(0)
    for _ in range(12):
        d = rng.standard_normal(3)
        target = np.array([0.0, 0.0, 1.0]) + links.reach * d / np.linalg.norm(d)
        result = rrrr_pin.solve(arm, target)
        assert result.converged and result.residual < 1e-10
        # the polish brings the arm to stretched; validated is checked in test_shells.py with a fold bound
        assert result.validation.joint_difference < 3e-6


def test_arm_size_is_cached_per_model_and_cheap(robot):
    import timeit

    arm_size(robot.model, robot.frame_id)
    per_call = timeit.timeit(lambda: arm_size(robot.model, robot.frame_id), number=20000) / 20000
    assert per_call < 1e-6
    other = rrrr_pin.load(links=[1, 1, 1, 1])
    assert arm_size(other.model, other.frame_id) == pytest.approx(4.0)


def test_a_tolerance_above_the_arm_is_refused(robot, capsys):
    with pytest.raises(InvalidInput, match="larger than the arm's size"):
        newton(robot.model, robot.data, robot.frame_id, P, np.zeros(4), tol=1e300)
    with pytest.raises(InvalidInput, match="larger than the arm's size"):
        rrrr_pin.solve(robot, P, tol=1e300)
    code, _, err = run(capsys, "solve", "1.5", "-1", "2.5", "--tol", "1e300")
    assert code == 2 and err.count("\n") == 1 and "larger than the arm's size" in err
    code, _, err = run(capsys, "solve", "1.5", "-1", "2.5", "--method", "paper", "--tol", "1000")
    assert "larger than" not in err  # paper's --tol is a step in degrees, not a distance


def test_max_iter_still_caps_an_attempt(robot):
    result = newton(robot.model, robot.data, robot.frame_id, P, np.zeros(4), max_iter=1, restarts=0)
    assert not result.converged and result.iterations == 1


# --- 2. API misuse raises typed errors ------------------------------------------------------------


def _other_data():
    return pin.buildSampleModelManipulator().createData()


MISUSE = {
    "newton-other-data": (lambda r: newton(r.model, _other_data(), r.frame_id, P, np.zeros(4)), "data"),
    "newton-data-None": (lambda r: newton(r.model, None, r.frame_id, P, np.zeros(4)), "data"),
    "newton-model-None": (lambda r: newton(None, r.data, r.frame_id, P, np.zeros(4)), "model"),
    "newton-big-int": (lambda r: newton(r.model, r.data, r.frame_id, [BIG, 0, 1], np.zeros(4)), "too large"),
    "newton-masked": (lambda r: newton(r.model, r.data, r.frame_id, np.ma.masked_array(P, mask=[1, 0, 0]),
                                       np.zeros(4)), "masked"),
    "newton-record": (lambda r: newton(r.model, r.data, r.frame_id, P, np.zeros(4), record="yes"), "record"),
    "newton-rng": (lambda r: newton(r.model, r.data, r.frame_id, [9, 9, 9], np.zeros(4), rng=1), "rng"),
    "random-configuration-rng": (lambda r: random_configuration(r.model, 1), "rng"),
    "batch-3d": (lambda r: newton_batch(np.zeros((2, 2, 3)) + P, np.zeros(4), r.links), "shape"),
    "batch-links-None": (lambda r: newton_batch([P], np.zeros(4), None), "link lengths"),
    "batch-big-int": (lambda r: newton_batch([[BIG, 0, 1]], np.zeros(4), r.links), "too large"),
    "batch-masked": (lambda r: newton_batch(np.ma.masked_array([P], mask=[[1, 0, 0]]), np.zeros(4), r.links),
                     "masked"),
    "batch-too-many": (lambda r: newton_batch(np.broadcast_to(np.array(P), (10**12, 3)), np.zeros(4), r.links),
                       "memory"),
    "closest-big-int": (lambda r: family.closest([BIG, 0, 1], np.zeros(4), r.links), "too large"),
    "closest-masked": (lambda r: family.closest(np.ma.masked_array(P, mask=[1, 0, 0]), np.zeros(4), r.links),
                       "masked"),
    "min-norm-big-int": (lambda r: family.min_norm([BIG, 0, 1], r.links), "too large"),
    "at-pitch-big-int": (lambda r: family.solve_at_pitch([BIG, 0, 1], 0.0, r.links, branch=family.BRANCHES[0]),
                         "too large"),
    "windows-big-int": (lambda r: family.pitch_windows([BIG, 0, 1], r.links, shoulder="front"), "too large"),
    "paper-other-data": (lambda r: paper_newton(r.model, _other_data(), r.frame_id, P, [0, 0, 0, 0]), "data"),
    "solve-big-int": (lambda r: solve(r, [BIG, 0, 1]), "too large"),
    "solve-all-not-rows": (lambda r: solve_all(r, 5), "targets"),
    "solve-all-stack": (lambda r: solve_all(r, np.zeros((2, 2, 3))), "shape (N, 3)"),
    "paper-no-model": (lambda r: paper_newton(None, r.data, r.frame_id, P, [0, 0, 0, 0]), "model"),
}


@pytest.mark.parametrize("name", sorted(MISUSE))
def test_misuse_raises_a_typed_error_naming_the_value(robot, name):
    call, needle = MISUSE[name]
    with pytest.raises(RrrrPinError) as info:
        call(robot)
    assert needle in str(info.value) and "\n" not in str(info.value)


def test_boundary_checks():
    assert as_xyz([1, 2.0, 3]) == (1.0, 2.0, 3.0)
    with pytest.raises(InvalidInput, match="too large"):
        as_xyz((BIG, 0, 0))
    with pytest.raises(InvalidInput, match="masked"):
        as_xyz(np.ma.masked_array(P, mask=[0, 1, 0]))
    assert as_xyz(np.ma.masked_array(P, mask=[0, 0, 0])) == tuple(P)  # nothing masked: fine
    with pytest.raises(InvalidInput, match="shape"):
        target_rows(np.zeros((2, 2, 3)))
    with pytest.raises(InvalidInput, match="sequence"):
        target_rows(5)
    model = rrrr_pin.load().model
    check_model_data(model, model.createData())
    with pytest.raises(InvalidInput, match="not a Data of this model"):
        check_model_data(model, _other_data())


def test_a_huge_number_given_as_text_is_shortened():
    message = str(InvalidInput("target", "1" * 5000, "is not a finite number"))
    assert len(message) < 100 and "5000 characters" in message
    assert "limited.urdf" in str(InvalidInput("urdf", "/tmp/" + "a" * 80 + "/limited.urdf", "x"))  # paths stay whole


def test_unreachable_at_1e308_does_not_say_inf(capsys):
    message = str(Unreachable([1e308, 0, 1], math.inf, 0.0, 2.5))
    assert "inf m" not in message and "beyond any reach" in message
    code, _, err = run(capsys, "solve", "1e308", "0", "1")
    assert code == 2 and "inf m" not in err


# --- 3. batch CSV details --------------------------------------------------------------------------


def _batch(tmp_path, capsys, text: bytes, *extra):
    path = tmp_path / "batch.csv"
    path.write_bytes(text)
    return run(capsys, "solve", "--batch", str(path), *extra)


def _stdin(monkeypatch, capsys, text: bytes, *extra):
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(text), encoding="utf-8"))
    return run(capsys, "solve", "--batch", "-", *extra)


def test_an_overlong_field_is_one_bad_row(tmp_path, capsys):
    text = b"x,y,z\n1.5,-1,2.5\n" + b"1" * 200_000 + b",0,1\n1.5,-1,2.5\n"
    code, out, err = _batch(tmp_path, capsys, text)
    assert code == 1  # was 3: the csv module's field limit stopped every row
    assert out.splitlines()[0].startswith("2:") and out.splitlines()[1].startswith("4:")
    assert err.count("\n") == 1 and "line 3:" in err and len(err) < 200


def test_a_quoted_field_spanning_lines_is_reported_where_the_row_starts(tmp_path, capsys):
    code, out, err = _batch(tmp_path, capsys, b'x,y,z\n"1.5\n,",-1,2.5\n1.5,-1,2.5\n')
    assert code == 1 and "line 2:" in err and "line 3" not in err
    assert out.startswith("4:")


def test_an_unterminated_quote_is_named(tmp_path, capsys):
    code, out, err = _batch(tmp_path, capsys, b'x,y,z\n1.5,-1,2.5\n"1.5,-1,2.5\n1.5,-1,2.5\n1,1,1\n')
    assert code == 1 and out.startswith("2:")
    assert err.count("\n") == 1 and "unterminated quote starting at line 3" in err


def test_a_truncated_last_row(tmp_path, capsys):
    code, out, err = _batch(tmp_path, capsys, b"x,y,z\n1.5,-1,2.5\n1.5,-1")
    assert code == 1 and "line 3: expected 3 values, got 2" in err
    code, out, err = _batch(tmp_path, capsys, b"x,y,z\n1.5,-1,2.")
    assert code == 0 and out.startswith("2: 1.5 -1 2 ")  # a cut that is still a number: documented


def test_a_bom_is_accepted_on_stdin_too(tmp_path, monkeypatch, capsys):
    text = "\ufeffx,y,z\n1.5,-1,2.5\n".encode()
    assert _batch(tmp_path, capsys, text)[0] == 0
    code, out, err = _stdin(monkeypatch, capsys, text)
    assert code == 0, err


def test_non_utf8_is_the_same_bad_input_on_a_file_and_on_stdin(tmp_path, monkeypatch, capsys):
    text = b"x,y,z\n1.5,-1,\xff\n"
    code_file, _, err_file = _batch(tmp_path, capsys, text)
    code_stdin, _, err_stdin = _stdin(monkeypatch, capsys, text)
    assert code_file == code_stdin == 2
    assert err_file.replace(str(tmp_path / "batch.csv"), "X") == err_stdin.replace("<stdin>", "X")
    assert "is not UTF-8 text" in err_stdin


def test_a_header_only_batch_prints_the_json_error(tmp_path, capsys):
    code, out, err = _batch(tmp_path, capsys, b"x,y,z\n", "--json")
    assert code == 2 and json.loads(out)["error"]["type"] == "InvalidInput"
    assert err.startswith("error: ") and err.count("\n") == 1


def test_an_unsolved_single_target_with_json_prints_the_error_line(capsys):
    code, out, err = run(capsys, "solve", "1.5", "-1", "2.5", "--max-iter", "1", "--json")
    assert code == 1 and json.loads(out)["converged"] is False
    assert err.startswith("error: newton did not solve the target") and err.count("\n") == 1


def test_a_long_cell_is_shortened_in_the_row_error(tmp_path, capsys):
    code, _, err = _batch(tmp_path, capsys, b"x,y,z\n" + b"9" * 5000 + b",0,1\n")
    assert code == 1 and "line 2:" in err and len(err) < 200
