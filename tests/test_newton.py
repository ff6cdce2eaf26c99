"""The corrected Newton (LM) solver: success, speed in iterations, honesty, generality."""

import math

import numpy as np
import pinocchio as pin
import pytest

from rrrr_pin.errors import InvalidInput
from rrrr_pin.ik.loops import lm_four as _solve4
from rrrr_pin.ik.loops import lm_generic as _solve_generic
from rrrr_pin.ik.newton import NewtonOptions, newton, random_configuration, wrap_angles
from rrrr_pin.ik.result import IKResult, Status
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
        assert result.status is Status.CONVERGED and result.success, (target, seed, result.status)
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
    assert isinstance(result, IKResult) and result.method == "newton" and np.array_equal(result.target, target)
    assert result.converged and result.restarts == 0
    assert result.iterates.shape == (result.iterations + 1, 4)
    errors = np.linalg.norm(fk_position(result.iterates, PAPER_LINKS) - target, axis=1)
    tail = errors[errors > 1e-13][-3:]
    # Quadratic convergence: each error is at most ~C * previous^2.
    assert tail[-1] < 10 * tail[-2] ** 2 + 1e-15


def test_answers_are_wrapped_not_divided():
    robot = rmodel.load()
    target = np.array([-1.8, 0.5, 1.5])
    result = newton(robot.model, robot.data, robot.frame_id, target, np.array([9.0, -8.0, 7.5, 20.0]))
    assert result.converged
    assert np.all(result.q > -math.pi) and np.all(result.q <= math.pi)
    assert np.linalg.norm(fk_position(result.q, PAPER_LINKS) - target) < 1e-10


def test_wrap_angles_uses_atan2():
    robot = rmodel.load()
    q = np.array([3 * math.pi / 2, -7.0, 0.5, 2 * math.pi + 0.1])
    wrapped = wrap_angles(q, robot.model)
    assert np.allclose(np.cos(wrapped), np.cos(q)) and np.allclose(np.sin(wrapped), np.sin(q))
    assert np.all(np.abs(wrapped) <= math.pi)


def test_iteration_cap_reported_honestly():
    robot = rmodel.load()
    result = newton(robot.model, robot.data, robot.frame_id, (1.5, -1.0, 2.5), np.zeros(4), max_iter=2, restarts=0)
    assert not result.converged and result.status is Status.MAX_ITER and result.iterations == 2
    assert result.residual == result.position_error
    assert result.position_error == pytest.approx(
        np.linalg.norm(fk_position(result.q, PAPER_LINKS) - np.array([1.5, -1.0, 2.5])), rel=1e-9
    )


def test_unreachable_target_is_not_reported_as_solved():
    robot = rmodel.load()
    result = newton(robot.model, robot.data, robot.frame_id, (5.0, 0.0, 2.0), np.zeros(4), restarts=2)
    assert not result.converged
    assert result.status in {Status.STALLED, Status.MAX_ITER}
    assert result.position_error > 2.0  # 5 m away vs a 2.5 m reach


def test_joint_limits_respected_when_asked():
    robot = rmodel.load()
    model = robot.model.copy()
    model.lowerPositionLimit = np.full(4, -1.0)
    model.upperPositionLimit = np.full(4, 1.0)
    data = model.createData()
    rng = np.random.default_rng(3)
    for q_true in rng.uniform(-0.9, 0.9, (50, 4)):
        target = fk_position(q_true, PAPER_LINKS)
        result = newton(model, data, robot.frame_id, target, np.zeros(4), respect_limits=True, record=True)
        assert np.all(result.iterates >= -1.0 - 1e-15) and np.all(result.iterates <= 1.0 + 1e-15)
        if result.converged:
            assert np.linalg.norm(fk_position(result.q, PAPER_LINKS) - target) < 1e-10
        else:
            assert result.status in {Status.JOINT_LIMIT, Status.STALLED, Status.MAX_ITER}


def test_limit_blocked_target_gets_joint_limit_status():
    robot = rmodel.load()
    model = robot.model.copy()
    model.lowerPositionLimit = np.array([-0.1, -0.1, -0.1, -0.1])
    model.upperPositionLimit = np.array([0.1, 0.1, 0.1, 0.1])
    data = model.createData()
    # Behind the arm: needs q1 near pi, far outside [-0.1, 0.1].
    result = newton(model, data, robot.frame_id, (-2.0, 0.3, 2.0), np.zeros(4), respect_limits=True, restarts=1)
    assert not result.converged and result.status is Status.JOINT_LIMIT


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


@pytest.mark.parametrize(
    "fields",
    [{"tol_m": 0.0}, {"tol_m": math.nan}, {"max_iter": 0}, {"damping": -0.1}, {"restarts": -1},
     {"restarts": 1.5}, {"respect_limits": "yes"}, {"wrap": None}],
)
def test_bad_newton_options_raise_when_made(fields):
    with pytest.raises(InvalidInput):
        NewtonOptions(**fields)


def test_options_object_equals_the_keywords():
    robot = rmodel.load()
    args = (robot.model, robot.data, robot.frame_id, (1.5, -1.0, 2.5), np.zeros(4))
    by_keywords = newton(*args, tol=1e-6, max_iter=7, damping=0.5, restarts=0)
    by_options = newton(*args, options=NewtonOptions(tol_m=1e-6, max_iter=7, damping=0.5, restarts=0))
    assert np.array_equal(by_keywords.q, by_options.q)
    assert (by_keywords.status, by_keywords.iterations) == (by_options.status, by_options.iterations)
    # A keyword overrides the same field of the options object.
    capped = newton(*args, options=NewtonOptions(restarts=0), max_iter=1)
    assert capped.status is Status.MAX_ITER and capped.iterations == 1
    with pytest.raises(InvalidInput):
        newton(*args, options={"tol_m": 1e-6})


def test_unrolled_loop_equals_the_generic_loop():
    """_solve4 (the RRRR arm's unrolled loop) and _solve_generic are the same iteration.

    Random targets and seeds, some out of reach (stalled), some capped (max_iter), some
    undamped, some within limits, some next to the base axis (the least-squares step).
    """
    robot = rmodel.load()
    model, data, frame = robot.model, robot.data, robot.frame_id
    rng = np.random.default_rng(2024)
    n = 240
    targets = fk_position(rng.uniform(-math.pi, math.pi, (n, 4)), PAPER_LINKS)
    targets[:20] *= 3.0  # mostly out of reach
    targets[20:30] = [(1e-9 * (k + 1), 0.0, 3.0) for k in range(10)]  # next to the base axis
    seeds = rng.uniform(-math.pi, math.pi, (n, 4))
    seeds[30:50] = 0.0  # the singular stretched arm
    seen = set()
    for i in range(n):
        lower = upper = None
        seed = seeds[i]
        if i % 5 == 0:
            lower, upper = np.full(4, -1.0), np.full(4, 1.0)
            seed = np.clip(seed, lower, upper)
        max_iter = 3 if i % 11 == 0 else 100
        damping = 0.0 if i % 7 == 0 else 0.1
        args = (model, data, frame, targets[i], seed.copy(), 1e-10, max_iter, damping, lower, upper, True)
        q4, status4, its4, err4, iterates4 = _solve4(*args)
        qg, status_g, its_g, err_g, iterates_g = _solve_generic(*args)
        assert status4 is status_g and its4 == its_g, i
        assert np.max(np.abs(q4 - qg)) <= 1e-12, i
        assert err4 == pytest.approx(err_g, rel=1e-9, abs=1e-15)
        assert np.allclose(iterates4, iterates_g, rtol=0, atol=1e-12)
        seen.add(status4)
    assert seen == {Status.CONVERGED, Status.STALLED, Status.MAX_ITER}


CONTINUOUS_URDF = """<?xml version="1.0"?>
<robot name="yaw_pitch_pitch">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="tip"/>
  <joint name="yaw" type="continuous">
    <parent link="base"/><child link="l1"/><origin xyz="0 0 0.5"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="shoulder" type="revolute">
    <parent link="l1"/><child link="l2"/><axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="1" velocity="1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="l2"/><child link="l3"/><origin xyz="1.0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="1" velocity="1"/>
  </joint>
  <joint name="wrist" type="fixed"><parent link="l3"/><child link="tip"/><origin xyz="0.8 0 0"/></joint>
</robot>
"""


def test_restarts_honour_rng_on_a_model_with_a_continuous_joint():
    model = pin.buildModelFromXML(CONTINUOUS_URDF)
    assert (model.nq, model.nv) == (4, 3)  # the continuous yaw is (cos, sin)
    data, frame = model.createData(), model.getFrameId("tip")
    # Stretched along +x, a target behind at shoulder height: J^T e = 0, the first attempt stalls.
    target = np.array([-1.2, 0.0, 0.5])
    first = newton(model, data, frame, target, pin.neutral(model), restarts=0)
    assert first.status is Status.STALLED
    runs = [newton(model, data, frame, target, pin.neutral(model), rng=np.random.default_rng(7)) for _ in range(3)]
    for result in runs:
        assert result.converged and result.restarts >= 1
        assert np.array_equal(result.q, runs[0].q) and result.iterations == runs[0].iterations
        pin.framesForwardKinematics(model, data, result.q)
        assert np.linalg.norm(data.oMf[frame].translation - target) < 1e-10
        assert math.hypot(result.q[0], result.q[1]) == pytest.approx(1.0, abs=1e-12)  # still on the circle
    # The draw itself: rng only, within the limits, (cos, sin) of a uniform angle for the continuous joint.
    draws = [random_configuration(model, np.random.default_rng(3)) for _ in range(2)]
    assert np.array_equal(draws[0], draws[1])
    many = np.array([random_configuration(model, np.random.default_rng(k)) for k in range(200)])
    assert np.allclose(np.hypot(many[:, 0], many[:, 1]), 1.0)
    assert np.all(np.abs(many[:, 2:]) <= 3.14159)
    assert many[:, 0].min() < -0.9 and many[:, 0].max() > 0.9  # the angle covers the circle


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


def test_wrap_angles_keeps_in_range_angles_exactly_and_wraps_the_others():
    robot = rmodel.load()
    q = np.array([math.pi, -math.pi + 1e-12, 0.1 + 2 * math.pi, -4.0])
    wrapped = wrap_angles(q, robot.model)
    assert wrapped[0] == math.pi and wrapped[1] == q[1]  # already in (-pi, pi]: untouched
    assert wrapped[2] == pytest.approx(0.1, abs=1e-15) and wrapped[3] == pytest.approx(2 * math.pi - 4.0, abs=1e-15)


def test_trusted_result_equals_the_checked_constructor():
    q, target = np.array([0.1, 0.2, 0.3, 0.4]), np.array([1.0, 0.0, 2.0])
    fast = IKResult.trusted(q=q, status=Status.CONVERGED, iterations=3, residual=1e-11, method="newton",
                            target=target, restarts=1)
    slow = IKResult(q=q, status=Status.CONVERGED, iterations=3, residual=1e-11, method="newton", target=target,
                    restarts=1)
    assert fast.__dict__.keys() == slow.__dict__.keys()
    assert all(fast.__dict__[k] is slow.__dict__[k] for k in slow.__dict__)
    assert fast.converged and fast.evolve(pitch=0.5).pitch == 0.5
    with pytest.raises(TypeError):
        IKResult.trusted(q=q, status=Status.CONVERGED, iterations=3)  # residual missing
    with pytest.raises(TypeError):
        IKResult.trusted(q=q, status=Status.CONVERGED, iterations=3, residual=0.0, colour="red")
    with pytest.raises(TypeError):
        fast.evolve(colour="red")
