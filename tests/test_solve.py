"""The solve() entry point: every method reaches the target, and is validated by the family."""

import math

import numpy as np
import pytest

from rrrr_pin.errors import InvalidInput, NoSolution, Unreachable
from rrrr_pin.ik.newton import NewtonOptions
from rrrr_pin.ik.result import IKResult, Status, to_json
from rrrr_pin.kinematics.dh import PAPER_LINKS, LinkLengths, fk_position
from rrrr_pin.kinematics.workspace import sample_reachable
from rrrr_pin.methods import METHODS, REGISTRY, FamilyOptions, solve, solve_all
from rrrr_pin.paper import TABLE2, TABLE3, paper_newton
from rrrr_pin.paper.newton import PaperOptions
from rrrr_pin.paper.tables import PAPER_GUESS
from rrrr_pin.robot import model as rmodel


@pytest.fixture(scope="module")
def robot():
    return rmodel.load()


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("target", [(1.5, -1.0, 2.5), (-1.8, 0.5, 1.5)], ids=["P1", "P2"])
def test_every_method_solves_the_paper_targets(robot, method, target):
    result = solve(robot, target, method=method)
    assert isinstance(result, IKResult) and result.method == method
    assert result.status is Status.CONVERGED and result.converged and result.validated
    assert result.validation.ok and result.branch == result.validation.branch
    assert (result.iterations is None) == (not REGISTRY[method].iterative)
    tol = 5e-6 if method == "paper" else 1e-10
    assert np.linalg.norm(fk_position(result.q, PAPER_LINKS) - np.array(target)) < tol
    assert result.position_error < tol
    assert result.q_deg == pytest.approx(np.degrees(result.q))


def test_paper_method_matches_table2_through_solve(robot):
    for row in TABLE2:
        result = solve(robot, row.target, method="paper", guess_deg=row.guess_deg)
        assert result.iterations == row.iterations
        assert [f"{v:.4f}" for v in result.q_deg] == [f"{v:.4f}" for v in row.q_deg]
        # The degree vector itself, bit for bit as the paper's iteration left it.
        raw = paper_newton(robot.model, robot.data, robot.frame_id, row.target, row.guess_deg)
        assert np.array_equal(result.details["q_deg"], raw.details["q_deg"]) and np.array_equal(result.q, raw.q)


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


def test_registry_lists_the_methods_in_order():
    assert METHODS == ("newton", "paper", "geometric", "closest", "min-norm")
    assert tuple(REGISTRY) == METHODS
    assert REGISTRY["newton"].options is NewtonOptions and REGISTRY["paper"].options is PaperOptions
    assert [m for m in METHODS if REGISTRY[m].iterative] == ["newton", "paper"]
    assert REGISTRY["geometric"].options is None
    assert all(REGISTRY[m].options is FamilyOptions for m in ("closest", "min-norm"))


def test_options_objects_equal_the_old_keywords(robot):
    target = (1.5, -1.0, 2.5)
    old = solve(robot, target, tol=1e-6, max_iter=3)
    new = solve(robot, target, options=NewtonOptions(tol_m=1e-6, max_iter=3))
    assert np.array_equal(old.q, new.q) and (old.status, old.iterations) == (new.status, new.iterations)
    # tol is metres for newton, degrees for paper: the options objects say which.
    old = solve(robot, target, method="paper", tol=1e-3, max_iter=500)
    new = solve(robot, target, method="paper", options=PaperOptions(tol_deg=1e-3, max_iter=500))
    assert np.array_equal(old.q, new.q) and old.iterations == new.iterations and old.abs_err == new.abs_err
    with pytest.raises(InvalidInput):
        solve(robot, target, method="paper", options=NewtonOptions())
    with pytest.raises(InvalidInput):
        solve(robot, target, method="closest", options=NewtonOptions())
    with pytest.raises(InvalidInput):
        solve(robot, target, method="paper", respect_limits=True)


def test_check_false_skips_the_validation(robot):
    result = solve(robot, (1.5, -1.0, 2.5), check=False)
    assert result.validation is None and result.validated is None and result.branch is None
    near = solve(robot, (1.5, -1.0, 2.5), method="closest", check=False)
    assert near.validated is None and near.branch is not None and near.distance is not None


def test_solve_all_equals_solve_row_by_row(robot):
    rng = np.random.default_rng(3)
    targets = [*sample_reachable(6, robot.links, rng=rng), (9.0, 0.0, 0.0), (1.0, math.nan, 2.0)]
    for method in METHODS:
        results = solve_all(robot, targets, method=method)
        assert isinstance(results[-2], Unreachable) and isinstance(results[-1], InvalidInput)
        for target, result in zip(targets[:-2], results[:-2], strict=True):
            try:
                single = solve(robot, target, method=method)
            except NoSolution:
                assert method == "geometric" and isinstance(result, NoSolution)
                continue
            assert isinstance(result, IKResult) and result.method == method
            assert result.status is Status.CONVERGED and result.validated
            assert np.linalg.norm(fk_position(result.q, PAPER_LINKS) - target) < (5e-6 if method == "paper" else 1e-10)
            assert to_json(result).keys() == to_json(single).keys()
            if method != "newton":  # newton's batch and single paths agree only to rounding
                assert np.allclose(result.q, single.q, rtol=0, atol=1e-9)


def test_to_json_is_the_cli_contract(robot):
    result = solve(robot, (1.5, -1.0, 2.5), method="paper")
    obj = to_json(result)
    assert list(obj) == ["method", "target", "q_deg", "q_rad", "iterations", "abs_err", "position_error",
                         "converged", "status", "branch", "pitch_deg", "validated"]
    assert type(obj["status"]) is str and obj["status"] == "converged"
    assert obj["q_deg"] == [float(v) for v in np.degrees(result.q)]
    assert obj["position_error"] == result.residual and obj["abs_err"] == result.abs_err
    assert obj["branch"] == {"shoulder": result.branch.shoulder, "elbow": result.branch.elbow}
    assert obj["pitch_deg"] == math.degrees(result.pitch) and obj["validated"] is True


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
