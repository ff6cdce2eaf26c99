"""Newton honours the class (issue 21): on URDF arms of the class it solves every FK(in-limit q) target.

Truth is Pinocchio's FK on the file itself (the full model, every joint the robot does not solve at
neutral), not rrrr-pin's reduced model: the answer must reach the target inside the file's limits,
with the held wrist roll exactly at neutral, from the default guess.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from arms import OPEN_MANIPULATOR_X, random_arm_urdf
from hypothesis import given, settings
from hypothesis import strategies as st

import rrrr_pin
from rrrr_pin.cli import main
from rrrr_pin.ik.family.class_newton import _settled
from rrrr_pin.ik.newton import NewtonOptions, newton_tol
from rrrr_pin.ik.result import IKResult, Status
from rrrr_pin.methods import solve

DATA = Path(__file__).resolve().parent / "data"
PX100 = DATA / "px100_like.urdf"
PX100_FRAME = "px100/ee_gripper_link"
REVIEWERS_TARGET = (-0.08346, -0.05827, -0.10699)


def _file_position(full: pin.Model, robot, q: np.ndarray, frame: str) -> np.ndarray:
    """Pinocchio's FK of the file's own model at the robot's answer ``q`` (locked joints at their value, the rest
    at neutral) [m]."""
    q_full = pin.neutral(full)
    for name, value in [*robot.locked.items(), *zip(robot.joint_names, q, strict=True)]:
        q_full[full.joints[full.getJointId(name)].idx_q] = value
    data = full.createData()
    pin.framesForwardKinematics(full, data, q_full)
    return data.oMf[full.getFrameId(frame)].translation.copy()


def _targets(full: pin.Model, robot, frame: str, rng: np.random.Generator, n: int):
    """``n`` targets FK(q) of random q inside the file's limits, held joints at neutral [m]."""
    lo = np.array([full.lowerPositionLimit[full.joints[full.getJointId(j)].idx_q] for j in robot.joint_names])
    hi = np.array([full.upperPositionLimit[full.joints[full.getJointId(j)].idx_q] for j in robot.joint_names])
    for _ in range(n):
        q = rng.uniform(np.maximum(lo, -math.pi), np.minimum(hi, math.pi))
        q[[k for k, name in enumerate(robot.joint_names) if name in robot.held]] = 0.0
        yield _file_position(full, robot, q, frame)


def _assert_solved(full, robot, frame, target, result):
    assert result.converged and result.status is Status.CONVERGED and result.validated, (target, result.status)
    assert np.linalg.norm(_file_position(full, robot, result.q, frame) - target) < 1e-9
    for name, value in zip(robot.joint_names, result.q, strict=True):
        j = full.joints[full.getJointId(name)]
        assert full.lowerPositionLimit[j.idx_q] - 1e-12 <= value <= full.upperPositionLimit[j.idx_q] + 1e-12, name
        if name in robot.held:
            assert value == 0.0, name  # held exactly at neutral


@settings(max_examples=20)
@given(st.integers(0, 2**32 - 1))
def test_newton_from_neutral_solves_every_in_limit_target_of_random_arms_with_a_wrist_roll(seed):
    rng = np.random.default_rng(seed)
    xml, frame = random_arm_urdf(rng, with_extras=True)
    full = pin.buildModelFromXML(xml)
    path = Path(f"/tmp/rrrr_newton_class_{seed}.urdf")
    path.write_text(xml)
    try:
        robot = rrrr_pin.load(path, frame=frame)
    finally:
        path.unlink()
    assert robot.family is not None and robot.held == ("roll_joint",)
    for target in _targets(full, robot, frame, rng, 5):
        _assert_solved(full, robot, frame, target, solve(robot, target))


@pytest.mark.parametrize(("path", "frame"), [(OPEN_MANIPULATOR_X, "end_effector_link"), (PX100, PX100_FRAME)],
                         ids=["open_manipulator_x", "px100_like"])
def test_newton_from_neutral_solves_every_in_limit_target_of_real_arms(path, frame):
    full = pin.buildModelFromUrdf(str(path))
    robot = rrrr_pin.load(path, frame=frame)
    rng = np.random.default_rng(21)
    for target in _targets(full, robot, frame, rng, 60):
        _assert_solved(full, robot, frame, target, solve(robot, target))


def test_the_reviewers_px100_target_is_solved(capsys):
    code = main(["solve", *map(str, REVIEWERS_TARGET), "--urdf", str(PX100), "--frame", PX100_FRAME, "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0 and out["converged"] and out["status"] == "converged" and out["validated"]
    full = pin.buildModelFromUrdf(str(PX100))
    robot = rrrr_pin.load(PX100, frame=PX100_FRAME)
    assert np.linalg.norm(_file_position(full, robot, np.array(out["q_rad"]), PX100_FRAME) - REVIEWERS_TARGET) < 1e-9


def test_the_restart_is_from_the_member_nearest_the_guess():
    robot = rrrr_pin.load(PX100, frame=PX100_FRAME)
    target = np.array(REVIEWERS_TARGET)
    plain = solve(robot, target, options=NewtonOptions(restarts=0, respect_limits=True))
    assert not plain.converged  # from neutral, Newton alone ends on a limit: the case of the issue
    result = solve(robot, target)
    family = robot.family
    q4, *_ = family.best(family.to_base(target), family.arm_q(np.zeros(4)))
    assert result.restarts >= 1 and np.linalg.norm(result.q - family.robot_q(q4)) < 1e-6


def test_a_target_reachable_only_outside_the_limits_still_fails_honestly():
    robot = rrrr_pin.load(PX100, frame=PX100_FRAME)
    full = pin.buildModelFromUrdf(str(PX100))
    family, rng = robot.family, np.random.default_rng(3)
    for _ in range(200):  # FK of q with the shoulder or elbow past a limit, until no in-limit member is left
        q = rng.uniform(-math.pi, math.pi, 4)
        target = _file_position(full, robot, q, PX100_FRAME)
        if family.best(family.to_base(target), np.zeros(4)) is None:
            break
    else:
        pytest.fail("no target reachable only outside the limits found")
    result = solve(robot, target)
    assert not result.converged and result.status is not Status.CONVERGED and result.position_error > 1e-6
    assert np.all(result.q >= full.lowerPositionLimit[:4] - 1e-12) and np.all(result.q <= full.upperPositionLimit[:4])


def test_an_answer_within_the_tolerance_is_converged_whatever_the_loop_said():
    robot = rrrr_pin.load(PX100, frame=PX100_FRAME)
    options = NewtonOptions(respect_limits=True)
    tol = newton_tol(robot.model, robot.frame_id, options)
    q = np.zeros(4)

    def result(residual, status, q=q):
        return IKResult(q=q, status=status, iterations=3, residual=residual, method="newton", target=np.zeros(3))

    assert _settled(robot.model, robot.frame_id, result(0.5 * tol, Status.STALLED), options).status is Status.CONVERGED
    assert _settled(robot.model, robot.frame_id, result(2 * tol, Status.STALLED), options).status is Status.STALLED
    outside = np.array([0.0, -3.0, 0.0, 0.0])  # below the shoulder's lower limit
    settled = _settled(robot.model, robot.frame_id, result(0.5 * tol, Status.JOINT_LIMIT, outside), options)
    assert settled.status is Status.JOINT_LIMIT


def test_arms_outside_the_class_keep_the_random_restarts():
    robot = rrrr_pin.load(PX100, frame=PX100_FRAME, lock={"waist": 0.3})  # three joints: outside the class
    assert robot.family is None
    target = _file_position(pin.buildModelFromUrdf(str(PX100)), robot, np.array([0.4, -0.5, 0.6]), PX100_FRAME)
    result = solve(robot, target)
    assert result.converged and result.position_error < 1e-9
