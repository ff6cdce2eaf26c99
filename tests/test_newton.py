"""The corrected Newton (LM) solver: success, speed in iterations, honesty, generality."""

import math

import numpy as np
import pinocchio as pin
import pytest

from rrrr_pin.errors import InvalidInput
from rrrr_pin.ik.newton import newton, wrap_angles
from rrrr_pin.kinematics.dh import PAPER_LINKS, LinkLengths, fk_position
from rrrr_pin.robot import model as rmodel
from rrrr_pin.robot.erd import load_arm

OTHER_LINKS = LinkLengths(0.3, 0.7, 0.45, 0.2)


def _targets(links, n, seed):
    rng = np.random.default_rng(seed)
    return fk_position(rng.uniform(-math.pi, math.pi, (n, 4)), links), rng


@pytest.mark.parametrize("links", [PAPER_LINKS, OTHER_LINKS], ids=["paper", "other"])
@pytest.mark.parametrize("seeds", ["zero", "random"])
def test_all_of_10000_random_targets_solved(links, seeds):
    robot = rmodel.load(links=links)
    targets, rng = _targets(links, 10_000, 7)
    q0 = np.zeros((len(targets), 4)) if seeds == "zero" else rng.uniform(-math.pi, math.pi, (len(targets), 4))
    iterations, worst = [], 0.0
    for target, seed in zip(targets, q0):
        result = newton(robot.model, robot.data, robot.frame_id, target, seed)
        assert result.converged, (target, seed, result.status)
        # Independent truth: the closed-form eq. 1, not Pinocchio.
        worst = max(worst, float(np.linalg.norm(fk_position(result.q, links) - target)))
        iterations.append(result.iterations)
    assert worst < 1e-10
    assert np.median(iterations) <= 10
    assert np.percentile(iterations, 95) <= 20


def test_singular_seed_converges_quadratically():
    robot = rmodel.load()
    target = np.array([1.5, -1.0, 2.5])
    result = newton(robot.model, robot.data, robot.frame_id, target, np.zeros(4), record=True, restarts=0)
    assert result.converged and result.restarts == 0
    errors = np.linalg.norm(fk_position(result.iterates) - target, axis=1)
    tail = errors[errors > 1e-13][-3:]
    # Quadratic convergence: each error is at most ~C * previous^2.
    assert tail[-1] < 10 * tail[-2] ** 2 + 1e-15


def test_answers_are_wrapped_not_divided():
    robot = rmodel.load()
    target = np.array([-1.8, 0.5, 1.5])
    result = newton(robot.model, robot.data, robot.frame_id, target, np.array([9.0, -8.0, 7.5, 20.0]))
    assert result.converged
    assert np.all(result.q > -math.pi) and np.all(result.q <= math.pi)
    assert np.linalg.norm(fk_position(result.q) - target) < 1e-10


def test_wrap_angles_uses_atan2():
    robot = rmodel.load()
    q = np.array([3 * math.pi / 2, -7.0, 0.5, 2 * math.pi + 0.1])
    wrapped = wrap_angles(q, robot.model)
    assert np.allclose(np.cos(wrapped), np.cos(q)) and np.allclose(np.sin(wrapped), np.sin(q))
    assert np.all(np.abs(wrapped) <= math.pi)


def test_iteration_cap_reported_honestly():
    robot = rmodel.load()
    result = newton(robot.model, robot.data, robot.frame_id, (1.5, -1.0, 2.5), np.zeros(4), max_iter=2, restarts=0)
    assert not result.converged and result.status == "max_iter" and result.iterations == 2
    assert result.position_error == pytest.approx(
        np.linalg.norm(fk_position(result.q) - np.array([1.5, -1.0, 2.5])), rel=1e-9
    )


def test_unreachable_target_is_not_reported_as_solved():
    robot = rmodel.load()
    result = newton(robot.model, robot.data, robot.frame_id, (5.0, 0.0, 2.0), np.zeros(4), restarts=2)
    assert not result.converged
    assert result.status in {"stalled", "max_iter"}
    assert result.position_error > 2.0  # 5 m away vs a 2.5 m reach


def test_joint_limits_respected_when_asked():
    robot = rmodel.load()
    model = robot.model.copy()
    model.lowerPositionLimit = np.full(4, -1.0)
    model.upperPositionLimit = np.full(4, 1.0)
    data = model.createData()
    rng = np.random.default_rng(3)
    for q_true in rng.uniform(-0.9, 0.9, (50, 4)):
        target = fk_position(q_true)
        result = newton(model, data, robot.frame_id, target, np.zeros(4), respect_limits=True, record=True)
        assert np.all(result.iterates >= -1.0 - 1e-15) and np.all(result.iterates <= 1.0 + 1e-15)
        if result.converged:
            assert np.linalg.norm(fk_position(result.q) - target) < 1e-10
        else:
            assert result.status in {"joint_limit", "stalled", "max_iter"}


def test_limit_blocked_target_gets_joint_limit_status():
    robot = rmodel.load()
    model = robot.model.copy()
    model.lowerPositionLimit = np.array([-0.1, -0.1, -0.1, -0.1])
    model.upperPositionLimit = np.array([0.1, 0.1, 0.1, 0.1])
    data = model.createData()
    # Behind the arm: needs q1 near pi, far outside [-0.1, 0.1].
    result = newton(model, data, robot.frame_id, (-2.0, 0.3, 2.0), np.zeros(4), respect_limits=True, restarts=1)
    assert not result.converged and result.status == "joint_limit"


def test_deterministic():
    robot = rmodel.load()
    a = newton(robot.model, robot.data, robot.frame_id, (0.1, 0.05, 2.1), np.zeros(4))
    b = newton(robot.model, robot.data, robot.frame_id, (0.1, 0.05, 2.1), np.zeros(4))
    assert np.array_equal(a.q, b.q) and a.iterations == b.iterations


@pytest.mark.parametrize(
    "kwargs", [{"tol": 0.0}, {"tol": -1e-3}, {"tol": math.inf}, {"max_iter": 0}, {"max_iter": -3}, {"max_iter": 2.5}]
)
def test_bad_options_raise(kwargs):
    robot = rmodel.load()
    with pytest.raises(InvalidInput):
        newton(robot.model, robot.data, robot.frame_id, (1.5, -1.0, 2.5), np.zeros(4), **kwargs)


@pytest.mark.parametrize("target", [(1.0, math.nan, 2.0), (1.0, 2.0), ("a", "b", "c"), (math.inf, 0, 0)])
def test_bad_target_raises(target):
    robot = rmodel.load()
    with pytest.raises(InvalidInput):
        newton(robot.model, robot.data, robot.frame_id, target, np.zeros(4))


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_generic_arms_from_example_robot_data(name):
    arm = load_arm(name)
    model, data, fid = arm.model, arm.data, arm.frame_id
    check = model.createData()
    rng = np.random.default_rng(11)  # not pin.randomConfiguration: its C++ generator is not seeded here
    lower, upper = model.lowerPositionLimit, model.upperPositionLimit
    for _ in range(1000):
        q_true = rng.uniform(lower, upper)
        pin.framesForwardKinematics(model, check, q_true)
        target = check.oMf[fid].translation.copy()
        result = newton(model, data, fid, target, pin.neutral(model), respect_limits=True, restarts=50)
        assert result.converged
        pin.framesForwardKinematics(model, check, result.q)
        assert np.linalg.norm(check.oMf[fid].translation - target) < 1e-10
        assert np.all(result.q >= model.lowerPositionLimit) and np.all(result.q <= model.upperPositionLimit)
