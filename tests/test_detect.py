"""Structure detection on real and random arms of the class, and refusals of arms outside it."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from arms import LATERAL_ARM, OPEN_MANIPULATOR_X, random_arm_urdf

from rrrr_pin.errors import OutsideArmClass
from rrrr_pin.robot.detect import arm_chain, detect_arm, reduce_chain
from rrrr_pin.robot.erd import load_arm
from rrrr_pin.robot.urdf import DEFAULT_URDF


def _detect(model, frame, lock=None):
    reduced, _ = arm_chain(model, frame, lock)
    return reduced, detect_arm(reduced, reduced.getFrameId(frame))


def _fk_agrees(reduced, arm, frame, n=200, seed=0):
    data = reduced.createData()
    fid = reduced.getFrameId(frame)
    rng = np.random.default_rng(seed)
    worst = 0.0
    for q in rng.uniform(-math.pi, math.pi, (n, 4)):
        pin.framesForwardKinematics(reduced, data, q)
        worst = max(worst, float(np.linalg.norm(arm.to_world(arm.geometry.fk(q)) - data.oMf[fid].translation)))
    return worst


def test_the_paper_arm_is_its_own_geometry():
    model = pin.buildModelFromUrdf(str(DEFAULT_URDF))
    reduced, arm = _detect(model, "endpoint")
    g = arm.geometry
    assert (g.a2, g.a3, g.a4, g.r0, g.h0, g.lateral) == pytest.approx((1.0, 1.0, 0.5, 0.0, 2.0, 0.0), abs=1e-12)
    assert g.identity_joints
    assert _fk_agrees(reduced, arm, "endpoint") < 1e-12


def test_open_manipulator_x_published_figures():
    model = pin.buildModelFromUrdf(str(OPEN_MANIPULATOR_X))
    reduced, arm = _detect(model, "end_effector_link")
    g = arm.geometry
    assert arm.names == ("joint1", "joint2", "joint3", "joint4")
    assert g.a2 == pytest.approx(math.hypot(0.024, 0.128)) and g.a3 == pytest.approx(0.124)
    assert g.a4 == pytest.approx(0.126) and g.h0 == pytest.approx(0.0595) and g.lateral == pytest.approx(0.0)
    np.testing.assert_allclose(arm.lower, [-math.pi, -1.5, -1.5, -1.7])
    np.testing.assert_allclose(arm.upper, [math.pi, 1.5, 1.4, 1.97])
    assert _fk_agrees(reduced, arm, "end_effector_link") < 1e-12


def test_lateral_offset_and_a_base_axis_down():
    model = pin.buildModelFromUrdf(str(LATERAL_ARM))
    reduced, arm = _detect(model, "tool")
    assert arm.geometry.lateral == pytest.approx(0.045) and arm.geometry.signs[0] == -1.0
    assert arm.axis_error < 1e-5  # the file writes pi/2 as 1.5708
    assert _fk_agrees(reduced, arm, "tool") < 1e-5 * arm.geometry.reach


@pytest.mark.parametrize("seed", range(40))
def test_random_arms_of_the_class(seed):
    rng = np.random.default_rng(seed)
    xml, frame = random_arm_urdf(rng, with_extras=seed % 2 == 1)
    model = pin.buildModelFromXML(xml)
    reduced, arm = _detect(model, frame)
    assert arm.axis_error < 1e-9
    assert _fk_agrees(reduced, arm, frame) < 1e-10


@pytest.mark.parametrize("tilt", [0.01, 0.31])
def test_a_tilted_third_axis_is_refused_naming_the_test(tilt):
    xml, frame = random_arm_urdf(np.random.default_rng(5), tilt=tilt)
    with pytest.raises(OutsideArmClass) as info:
        _detect(pin.buildModelFromXML(xml), frame)
    assert info.value.test == "parallel pitch axes"
    assert f"joint 3's axis (j3) is {tilt:.3g} rad from joint 2's" in str(info.value)


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_six_and_seven_joint_arms_are_refused(name):
    arm = load_arm(name)
    frame = arm.model.frames[arm.frame_id].name
    reduced, _ = reduce_chain(arm.model, frame)
    with pytest.raises(OutsideArmClass) as info:
        detect_arm(reduced, reduced.getFrameId(frame))
    assert info.value.test == "four revolute joints"
    with pytest.raises(OutsideArmClass) as info:  # holding the joints after the fourth would lose reach
        arm_chain(arm.model, frame)
    assert info.value.test == "four joints that move the tool" and "--lock" in str(info.value)


def test_ur5_with_its_wrist_locked_is_of_the_class():
    """UR5's first four joints (pan, lift, elbow, wrist 1) are base yaw + three parallel pitch joints."""
    arm = load_arm("ur5")
    lock = {arm.model.getJointId("wrist_2_joint"): 0.0, arm.model.getJointId("wrist_3_joint"): 0.0}
    reduced, detected = _detect(arm.model, "tool0", lock)
    assert detected.names[0] == "shoulder_pan_joint" and detected.axis_error < 1e-9
    assert _fk_agrees(reduced, detected, "tool0") < 1e-10
