"""rrrr_pin.integrations.lerobot.RobotKinematics against Pinocchio's FK on the same URDF file.

Truth is Pinocchio on the file itself (every movable joint, nothing locked), not the closed form.
"""

from __future__ import annotations

import logging
import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rrrr_pin.errors import InvalidInput
from rrrr_pin.integrations.lerobot import RobotKinematics

ROOT = Path(__file__).resolve().parent.parent
SO101 = ROOT / "robots/so101_like_description/urdf/so101_like.urdf"
FRAME = "gripper_frame_link"
NAMES = ["shoulder_pan", "shoulder_lift", "elbow_flex", "wrist_flex", "wrist_roll", "gripper_joint"]


@pytest.fixture(scope="module")
def kin():
    return RobotKinematics(str(SO101))


@pytest.fixture(scope="module")
def truth():
    """Pinocchio's model of the file, its data, the tool frame, and the limits [deg] in NAMES' order."""
    model = pin.buildModelFromUrdf(str(SO101))
    data = model.createData()
    idx = [model.joints[model.getJointId(n)].idx_q for n in NAMES]
    lo = np.degrees(model.lowerPositionLimit[idx])
    hi = np.degrees(model.upperPositionLimit[idx])
    return model, data, model.getFrameId(FRAME), idx, lo, hi


def _fk(truth, deg) -> pin.SE3:
    model, data, frame, idx, _, _ = truth
    q = pin.neutral(model)
    q[idx] = np.radians(np.asarray(deg, dtype=float)[:len(idx)])
    pin.framesForwardKinematics(model, data, q)
    return data.oMf[frame].copy()


def _in_limits(truth, deg, slack=1e-7) -> bool:
    _, _, _, _, lo, hi = truth
    return bool(np.all(deg[:5] >= lo[:5] - slack) and np.all(deg[:5] <= hi[:5] + slack))


def _angle(a, b) -> float:
    return math.acos(max(-1.0, min(1.0, (np.trace(a.T @ b) - 1.0) / 2.0)))


def _random_case(truth, seed, spread=10.0):
    """A random in-limit configuration [deg] (its gripper at 20) and a current one perturbed from it."""
    _, _, _, _, lo, hi = truth
    rng = np.random.default_rng(seed)
    q = rng.uniform(lo, hi)
    q[5] = 20.0
    current = q.copy()
    current[:5] += rng.normal(0.0, spread, 5)
    return q, current


def test_joint_names_default_to_the_movable_joints_in_order(kin):
    assert kin.joint_names == NAMES


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_forward_kinematics_is_pinocchios(kin, truth, seed):
    q, _ = _random_case(truth, seed)
    assert np.abs(kin.forward_kinematics(q) - _fk(truth, q).homogeneous).max() <= 1e-12


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from([0.0, 0.01, 1.0]))
def test_one_call_reaches_the_position_inside_the_limits(kin, truth, seed, weight):
    q, current = _random_case(truth, seed)
    target = _fk(truth, q).homogeneous
    out = kin.inverse_kinematics(current, target, orientation_weight=weight)
    assert out.shape == current.shape
    assert np.linalg.norm(_fk(truth, out).translation - target[:3, 3]) <= 1e-9
    assert _in_limits(truth, out)
    assert out[5] == current[5]  # the gripper passes through


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_an_achievable_orientation_is_matched(kin, truth, seed):
    q, current = _random_case(truth, seed)
    target = _fk(truth, q).homogeneous
    out = kin.inverse_kinematics(current, target, orientation_weight=0.01)
    reached = _fk(truth, out)
    assert np.linalg.norm(reached.translation - target[:3, 3]) <= 1e-9
    assert _angle(reached.rotation, target[:3, :3]) <= 1e-6


@settings(max_examples=20, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_without_orientation_the_roll_stays_and_the_nearest_member_is_taken(kin, truth, seed):
    q, current = _random_case(truth, seed, spread=2.0)
    current[4] = q[4]  # the roll where the target was made: the target's own q is a member
    target = _fk(truth, q).homogeneous
    out = kin.inverse_kinematics(current, target, orientation_weight=0.0)
    assert out[4] == pytest.approx(current[4], abs=1e-12)
    assert np.linalg.norm(_fk(truth, out).translation - target[:3, 3]) <= 1e-9
    # the target's own configuration is an in-limit member: the answer is no farther from the current joints
    assert np.linalg.norm(out[:4] - current[:4]) <= np.linalg.norm(q[:4] - current[:4]) + 1e-6


def _brute_nearest(truth, target, roll_deg, n=13):
    """The smallest distance [m] from ``target`` of Pinocchio's tool point over a grid of in-limit q (roll held)."""
    model, data, frame, idx, lo, hi = truth
    axes = [np.linspace(lo[j], hi[j], n) for j in range(4)]
    best = np.inf
    q = pin.neutral(model)
    q[idx[4]] = math.radians(roll_deg)
    for a in axes[0]:
        for b in axes[1]:
            for c in axes[2]:
                for d in axes[3]:
                    q[idx[:4]] = np.radians([a, b, c, d])
                    pin.framesForwardKinematics(model, data, q)
                    best = min(best, float(np.linalg.norm(data.oMf[frame].translation - target)))
    return best


@pytest.mark.parametrize("target", [(0.6, 0.1, 0.2), (0.0, 0.0, -0.3), (0.2, 0.3, 0.45)])
def test_out_of_reach_saturates_at_the_nearest_reachable_point_and_logs_once(truth, target, caplog):
    kin = RobotKinematics(str(SO101))
    pose = np.eye(4)
    pose[:3, 3] = target
    current = np.array([5.0, -10.0, 20.0, 30.0, 15.0, 40.0])
    with caplog.at_level(logging.WARNING, logger="rrrr_pin.integrations.lerobot"):
        out = kin.inverse_kinematics(current, pose, orientation_weight=0.0)
        again = kin.inverse_kinematics(current, pose, orientation_weight=0.0)
    assert len([r for r in caplog.records if "out of reach" in r.getMessage()]) == 1
    np.testing.assert_allclose(again, out, atol=1e-9)
    assert _in_limits(truth, out)
    assert out[4] == pytest.approx(15.0) and out[5] == 40.0
    mine = float(np.linalg.norm(_fk(truth, out).translation - np.array(target)))
    assert mine <= _brute_nearest(truth, np.array(target), out[4]) + 1e-6
    # locally too: no in-limit neighbour of the answer is nearer
    rng = np.random.default_rng(0)
    _, _, _, _, lo, hi = truth
    for _ in range(200):
        near = out.copy()
        near[:4] = np.clip(out[:4] + rng.normal(0.0, 0.5, 4), lo[:4], hi[:4])
        assert mine <= float(np.linalg.norm(_fk(truth, near).translation - np.array(target))) + 1e-9


def test_called_as_lerobots_processors_call_it(truth):
    positional = RobotKinematics(str(SO101), FRAME, NAMES)
    keyword = RobotKinematics(urdf_path=str(SO101), target_frame_name=FRAME, joint_names=NAMES)
    default = RobotKinematics(SO101)
    q, current = _random_case(truth, 7)
    for kin in (positional, keyword, default):
        for dtype in (np.float32, np.float64):
            cur = current.astype(dtype)
            pose = kin.forward_kinematics(cur)
            assert isinstance(pose, np.ndarray) and pose.shape == (4, 4)
            target = kin.forward_kinematics(q.astype(dtype)).astype(dtype)
            a = kin.inverse_kinematics(cur, target)
            b = kin.inverse_kinematics(current_joint_pos=cur, desired_ee_pose=target, position_weight=1.0,
                                       orientation_weight=0.01)
            c = kin.inverse_kinematics(cur.tolist(), target.tolist(), 1.0, 0.0)
            for out in (a, b, c):
                assert out.ndim == 1 and len(out) == len(cur)
                assert out[5] == cur[5]
                assert np.linalg.norm(kin.forward_kinematics(out)[:3, 3] - target[:3, 3].astype(float)) <= 1e-9
    five = RobotKinematics(str(SO101), FRAME, NAMES[:5])  # the gripper outside joint_names: passed through too
    out = five.inverse_kinematics(list(current), _fk(truth, q).homogeneous)
    assert len(out) == 6 and out[5] == current[5]
    assert np.linalg.norm(_fk(truth, out).translation - _fk(truth, q).translation) <= 1e-9


def test_bad_inputs_name_the_value(kin):
    with pytest.raises(InvalidInput, match="current_joint_pos"):
        kin.inverse_kinematics([1.0, 2.0], np.eye(4))
    with pytest.raises(InvalidInput, match="desired_ee_pose"):
        kin.inverse_kinematics(np.zeros(6), np.eye(3))
    with pytest.raises(InvalidInput, match="orientation_weight"):
        kin.inverse_kinematics(np.zeros(6), np.eye(4), orientation_weight=-1.0)
    with pytest.raises(InvalidInput, match="no_such_joint"):
        RobotKinematics(str(SO101), FRAME, ["no_such_joint"])


def test_importing_it_needs_neither_lerobot_nor_placo():
    import subprocess
    import sys
    code = ("import sys\nimport rrrr_pin.integrations.lerobot\n"
            "assert not {'lerobot', 'placo'} & {m.split('.')[0] for m in sys.modules}\nprint('ok')")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and done.stdout.strip() == "ok", done.stderr


@settings(max_examples=20, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_a_far_current_roll_still_reaches_an_in_limit_target_exactly(kin, truth, seed):
    q, current = _random_case(truth, seed)
    current[4] = -current[4]  # the held roll moves the tool point by up to 16 mm: the target's own roll must be found
    target = _fk(truth, q).homogeneous
    out = kin.inverse_kinematics(current, target)
    assert np.linalg.norm(_fk(truth, out).translation - target[:3, 3]) <= 1e-9
    assert _angle(_fk(truth, out).rotation, target[:3, :3]) <= 1e-6
