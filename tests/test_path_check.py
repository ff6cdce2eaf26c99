"""path_check.cross_check: the corrected Newton re-solves every point of a path and agrees."""

import numpy as np
import pytest

from rrrr_pin import path
from rrrr_pin.kinematics.dh import PAPER_LINKS, fk_position
from rrrr_pin.path import cross_check
from rrrr_pin.robot.model import load

L = PAPER_LINKS


@pytest.fixture(scope="module")
def robot():
    return load()


@pytest.mark.parametrize("policy", path.PITCH_POLICIES)
def test_newton_cross_check_agrees_at_every_point(robot, policy):
    pts = path.circle_path([0.9, -0.8, 2.6], 0.4, normal=[0.3, 1.0, 0.5], steps=120)
    sol = path.solve_path(pts, L, pitch_policy=policy)
    check = cross_check(sol, robot.model, robot.data, robot.frame_id)
    assert check.agrees.all() and check.converged.all() and check.breaks == ()
    assert np.abs(fk_position(check.q, L) - pts).max() < 1e-10


def test_newton_lands_within_second_order_of_min_motion(robot):
    """Newton from the previous point lands O(h^2) from the nearest member: halving h quarters it."""
    worst = []
    for steps in (101, 201):
        pts = path.circle_path([0.9, -0.8, 2.6], 0.4, normal=[0.3, 1.0, 0.5], steps=steps)
        sol = path.solve_path(pts, L, pitch_policy="min-motion")
        check = cross_check(sol, robot.model, robot.data, robot.frame_id)
        worst.append(check.deviation[1:].max())
        assert np.all(check.deviation[1:] < 0.2 * sol.joint_step[1:] + 1e-9)
    assert worst[1] / worst[0] < 0.35


def test_a_wrong_family_answer_is_caught(robot):
    pts = path.line_path([1.2, -0.6, 2.4], [1.0, 0.4, 2.2], steps=40)
    sol = path.solve_path(pts, L)
    broken = sol.q.copy()
    broken[17, 1] += 0.3  # not a solution of point 17 any more, and far from Newton's answer
    tampered = path.PathSolution(sol.targets, broken, sol.branch, sol.pitch, sol.joint_step, sol.breaks,
                                 sol.policy, sol.held_pitch, sol.seed)
    check = cross_check(tampered, robot.model, robot.data, robot.frame_id)
    assert not check.agrees[17] and any(b.index == 17 and b.kind == "cross-check" for b in check.breaks)


def _wrapped_norm(a, b):
    d = np.asarray(a) - np.asarray(b)
    return np.linalg.norm(np.arctan2(np.sin(d), np.cos(d)), axis=-1)


def test_the_bound_is_the_family_step_plus_the_named_slack(robot):
    assert path.AGREEMENT_SLACK == 1e-7
    pts = path.line_path([1.2, -0.6, 2.4], [1.0, 0.4, 2.2], steps=40)
    sol = path.solve_path(pts, L)
    check = cross_check(sol, robot.model, robot.data, robot.frame_id)
    steps = _wrapped_norm(sol.q[1:], sol.q[:-1])
    np.testing.assert_allclose(check.bound[1:], steps + path.AGREEMENT_SLACK, rtol=0, atol=1e-15)
    assert check.bound[0] == np.inf and check.checked.all() and check.all_agree
    assert np.array_equal(check.agrees[1:], check.converged[1:] & (check.deviation[1:] <= check.bound[1:]))
    worst = check.worst()
    assert worst == 1 + int(np.argmax(check.deviation[1:]))


def test_a_large_deviation_is_a_disagreement_beyond_its_bound(robot):
    pts = path.line_path([1.2, -0.6, 2.4], [1.0, 0.4, 2.2], steps=40)
    sol = path.solve_path(pts, L)
    broken = sol.q.copy()
    broken[17, 1] += 0.3
    tampered = path.PathSolution(sol.targets, broken, sol.branch, sol.pitch, sol.joint_step, sol.breaks,
                                 sol.policy, sol.held_pitch, sol.seed)
    check = cross_check(tampered, robot.model, robot.data, robot.frame_id)
    assert not check.all_agree
    assert check.worst(~check.agrees) == 17
    assert check.deviation[17] > check.bound[17] > 0.0


def test_nothing_is_checked_when_no_point_is_solved(robot):
    pts = path.line_path([4.0, 0.0, 2.5], [5.0, 0.0, 2.5], steps=5)
    sol = path.solve_path(pts, L)
    check = cross_check(sol, robot.model, robot.data, robot.frame_id)
    assert not sol.reachable.any() and not check.checked.any()
    assert check.worst() is None and check.breaks == ()
    assert np.isnan(check.bound).all() and np.isnan(check.deviation).all()
