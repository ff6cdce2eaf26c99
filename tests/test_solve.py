"""The solve() entry point: every method reaches the target, and is validated by the family."""

import math

import numpy as np
import pytest

from rrrr_pin.errors import InvalidInput, NoSolution, Unreachable
from rrrr_pin.kinematics.dh import LinkLengths, fk_position
from rrrr_pin.kinematics.workspace import sample_reachable
from rrrr_pin.methods import METHODS, solve
from rrrr_pin.paper import TABLE2, TABLE3
from rrrr_pin.paper.tables import PAPER_GUESS
from rrrr_pin.robot import model as rmodel


@pytest.fixture(scope="module")
def robot():
    return rmodel.load()


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("target", [(1.5, -1.0, 2.5), (-1.8, 0.5, 1.5)], ids=["P1", "P2"])
def test_every_method_solves_the_paper_targets(robot, method, target):
    result = solve(robot, target, method=method)
    assert result.converged and result.validated
    tol = 5e-6 if method == "paper" else 1e-10
    assert np.linalg.norm(fk_position(result.q) - np.array(target)) < tol
    assert result.position_error < tol
    assert result.q_deg == pytest.approx(np.degrees(result.q))


def test_paper_method_matches_table2_through_solve(robot):
    for row in TABLE2:
        result = solve(robot, row.target, method="paper", guess_deg=row.guess_deg)
        assert result.iterations == row.iterations
        assert [f"{v:.4f}" for v in result.q_deg] == [f"{v:.4f}" for v in row.q_deg]


def test_geometric_method_matches_table3(robot):
    for row in TABLE3:
        result = solve(robot, row.target, method="geometric")
        assert [f"{v:.4f}" for v in result.q_deg] == [f"{v:.4f}" for v in row.q_deg]
        assert result.pitch == pytest.approx(0.0, abs=1e-12)  # last link horizontal


def test_min_norm_beats_every_paper_answer(robot):
    for row in TABLE2:
        best = solve(robot, row.target, method="min-norm")
        assert np.linalg.norm(best.q_deg) <= row.norm + 1e-9


def test_closest_is_no_farther_from_the_guess_than_newton(robot):
    rng = np.random.default_rng(5)
    for target in sample_reachable(50, robot.links, rng=rng):
        guess = rng.uniform(-math.pi, math.pi, 4)
        near = solve(robot, target, method="closest", guess=guess)
        newton = solve(robot, target, method="newton", guess=guess)
        d_near = np.linalg.norm(np.arctan2(np.sin(near.q - guess), np.cos(near.q - guess)))
        d_newton = np.linalg.norm(np.arctan2(np.sin(newton.q - guess), np.cos(newton.q - guess)))
        assert d_near <= d_newton + 1e-9


def test_newton_answers_are_validated_on_random_targets():
    links = LinkLengths(0.3, 0.7, 0.45, 0.2)
    robot = rmodel.load(links=links)
    rng = np.random.default_rng(9)
    for target in sample_reachable(300, links, rng=rng):
        result = solve(robot, target, guess=rng.uniform(-math.pi, math.pi, 4))
        assert result.converged and result.validated, (target, result.validation)
        assert result.validation.joint_difference < 1e-9


def test_default_guess_is_the_papers():
    assert np.degrees(PAPER_GUESS) == pytest.approx([-30, 0, -30, 60])


def test_unreachable_target_raises_with_distance_and_bounds(robot):
    with pytest.raises(Unreachable) as info:
        solve(robot, (3.0, 0.0, 2.0))
    assert info.value.distance == pytest.approx(3.0) and info.value.r_max == pytest.approx(2.5)
    assert "3" in str(info.value) and "2.5" in str(info.value)


def test_geometric_off_its_branch_raises_no_solution(robot):
    # Straight up above the shoulder: the last link cannot be horizontal there.
    with pytest.raises(NoSolution):
        solve(robot, (0.0, 0.0, 4.45), method="geometric")


@pytest.mark.parametrize(
    "kwargs",
    [
        {"method": "bogus"},
        {"guess": (0.0, 0.0, 0.0)},
        {"guess": (0.0, math.nan, 0.0, 0.0)},
        {"guess": (0, 0, 0, 0), "guess_deg": (0, 0, 0, 0)},
        {"tol": -1.0},
        {"max_iter": 0},
    ],
)
def test_bad_arguments_raise_invalid_input(robot, kwargs):
    with pytest.raises(InvalidInput):
        solve(robot, (1.5, -1.0, 2.5), **kwargs)
