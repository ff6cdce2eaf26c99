"""The paper's InvKin_Newton.m on Pinocchio data reproduces Table 2 as printed."""

import math

import numpy as np
import pytest

from rrrr_pin.errors import InvalidInput
from rrrr_pin.ik.result import IKResult, Status
from rrrr_pin.kinematics.dh import PAPER_LINKS, fk_position
from rrrr_pin.paper import TABLE2, paper_newton, predicted_iterations
from rrrr_pin.paper.newton import PaperOptions
from rrrr_pin.robot import model as rmodel


@pytest.fixture(scope="module")
def robot():
    return rmodel.load()


@pytest.fixture(scope="module")
def runs(robot):
    return [paper_newton(robot.model, robot.data, robot.frame_id, row.target, row.guess_deg) for row in TABLE2]


@pytest.mark.parametrize("index", range(len(TABLE2)))
def test_table2_row_reproduced_to_printed_precision(runs, index):
    row, result = TABLE2[index], runs[index]
    assert isinstance(result, IKResult) and result.method == "paper"
    assert result.status is Status.CONVERGED and result.converged
    assert result.iterations == row.iterations
    q_deg = result.details["q_deg"]  # the paper's degree vector itself; q is it in radians
    assert np.array_equal(result.q, np.radians(q_deg)) and result.q_deg is q_deg
    # q_f printed to 4 decimals; np.round and the printed value agree exactly.
    assert [f"{v:.4f}" for v in q_deg] == [f"{v:.4f}" for v in row.q_deg]
    assert f"{np.linalg.norm(q_deg):.2f}" == f"{row.norm:.2f}"
    assert f"{result.abs_err:.4e}" == f"{row.abs_err:.4e}"
    # The answer is a real IK solution to the accuracy the step-norm stop allows.
    assert np.linalg.norm(fk_position(np.radians(q_deg), PAPER_LINKS) - np.array(row.target)) < 5e-6
    error = np.linalg.norm(fk_position(result.q, PAPER_LINKS) - np.array(row.target))
    assert result.residual == pytest.approx(error, abs=1e-12)


def test_table2_mean_iterations_is_833(runs):
    assert math.floor(np.mean([r.iterations for r in runs]) + 0.5) == 833  # 832.5, printed 833


def test_normalizer_fires_only_from_the_singular_seed(runs):
    for row, result in zip(TABLE2, runs):
        if row.guess_deg == (0.0, 0.0, 0.0, 0.0):
            assert result.details["normalizer_iterations"] == (2,)
        else:
            assert result.details["normalizer_iterations"] == ()


def test_without_the_normalizer_the_zero_rows_differ(robot):
    for row in TABLE2:
        if row.guess_deg != (0.0, 0.0, 0.0, 0.0):
            continue
        result = paper_newton(robot.model, robot.data, robot.frame_id, row.target, row.guess_deg, normalizer=False)
        printed = np.array(row.q_deg)
        assert result.details["normalizer_iterations"] == ()
        assert result.iterations != row.iterations or np.max(np.abs(result.details["q_deg"] - printed)) > 1e-3


def test_step_is_newton_damped_by_pi_over_180(robot):
    """Mid-run the residual shrinks by (1 - pi/180) per iteration: the radian step read as degrees."""
    row = TABLE2[0]
    result = paper_newton(robot.model, robot.data, robot.frame_id, row.target, row.guess_deg, record=True)
    iterates_deg = result.details["iterates_deg"]
    assert np.array_equal(result.iterates, np.radians(iterates_deg))
    errors = np.linalg.norm(fk_position(np.radians(iterates_deg), PAPER_LINKS) - np.array(row.target), axis=1)
    ratios = errors[301:500] / errors[300:499]
    assert np.allclose(ratios, 1 - math.pi / 180, atol=2e-4)


def test_predicted_iteration_count_matches_observed(robot):
    for row in TABLE2:
        result = paper_newton(robot.model, robot.data, robot.frame_id, row.target, row.guess_deg, record=True)
        it = result.details["iterates_deg"]
        # After the transient (normalizer, large steps), the geometric decay predicts the rest.
        k = 200
        first = np.linalg.norm(it[k + 1] - it[k])
        predicted = k + 1 + predicted_iterations(first)
        assert abs(predicted - result.iterations) / result.iterations < 0.01


def test_iteration_cap_is_honest(robot):
    row = TABLE2[0]
    result = paper_newton(robot.model, robot.data, robot.frame_id, row.target, row.guess_deg, max_iter=50)
    assert not result.converged and result.status is Status.MAX_ITER and result.iterations == 50
    assert result.position_error > 1e-3
    assert result.details["iterates_deg"] is None and result.iterates is None


def test_options_object_equals_the_keywords(robot):
    row = TABLE2[3]
    args = (robot.model, robot.data, robot.frame_id, row.target, row.guess_deg)
    by_keywords = paper_newton(*args, tol=1e-5, max_iter=700)
    by_options = paper_newton(*args, options=PaperOptions(tol_deg=1e-5, max_iter=700))
    assert np.array_equal(by_keywords.details["q_deg"], by_options.details["q_deg"])
    assert by_keywords.iterations == by_options.iterations and by_keywords.status is by_options.status
    # A keyword overrides the same field of the options object.
    capped = paper_newton(*args, options=PaperOptions(max_iter=700), max_iter=5)
    assert capped.iterations == 5 and capped.status is Status.MAX_ITER


@pytest.mark.parametrize("kwargs", [{"tol": 0.0}, {"tol": -1.0}, {"tol": math.nan}, {"max_iter": 0}])
def test_bad_options_raise(robot, kwargs):
    with pytest.raises(InvalidInput):
        paper_newton(robot.model, robot.data, robot.frame_id, (1.5, -1, 2.5), (0, 0, 0, 0), **kwargs)


@pytest.mark.parametrize(
    "fields", [{"tol_deg": 0.0}, {"tol_deg": math.inf}, {"max_iter": 0}, {"max_iter": 1.5}, {"normalizer": "yes"}]
)
def test_bad_paper_options_raise_when_made(fields):
    with pytest.raises(InvalidInput):
        PaperOptions(**fields)


def test_options_of_another_type_raise(robot):
    with pytest.raises(InvalidInput):
        paper_newton(robot.model, robot.data, robot.frame_id, (1.5, -1, 2.5), (0, 0, 0, 0), options={"tol_deg": 1})


@pytest.mark.parametrize("target", [(1.5, math.nan, 2.5), (1.5, -1), "abc"])
def test_bad_target_raises(robot, target):
    with pytest.raises(InvalidInput):
        paper_newton(robot.model, robot.data, robot.frame_id, target, (0, 0, 0, 0))
