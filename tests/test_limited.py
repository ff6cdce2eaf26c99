"""The family of a detected arm inside its joint limits, against Newton from many seeds (independent truth)."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from arms import LATERAL_ARM, OPEN_MANIPULATOR_X, random_arm_urdf

from rrrr_pin.errors import NoSolution
from rrrr_pin.ik.family.limited import closest_in_limits, members_in_limits, min_norm_in_limits
from rrrr_pin.ik.newton import newton
from rrrr_pin.robot.detect import arm_chain, detect_arm

SEEDS = 200


def _arm(model, frame):
    reduced, _ = arm_chain(model, frame)
    fid = reduced.getFrameId(frame)
    return reduced, fid, detect_arm(reduced, fid)


def _fk(model, data, fid, q):
    pin.framesForwardKinematics(model, data, np.asarray(q, dtype=float))
    return data.oMf[fid].translation.copy()


def _cases():
    yield "open_manipulator_x", pin.buildModelFromUrdf(str(OPEN_MANIPULATOR_X)), "end_effector_link"
    yield "lateral_arm", pin.buildModelFromUrdf(str(LATERAL_ARM)), "tool"
    for seed in range(8):
        xml, frame = random_arm_urdf(np.random.default_rng(100 + seed), with_extras=seed % 2 == 0)
        yield f"random{seed}", pin.buildModelFromXML(xml), frame


CASES = list(_cases())


@pytest.mark.parametrize(("name", "model", "frame"), CASES, ids=[c[0] for c in CASES])
def test_family_in_limits_against_newton_from_many_seeds(name, model, frame):
    reduced, fid, arm = _arm(model, frame)
    data = reduced.createData()
    rng = np.random.default_rng(7)
    tol = 1e-10 if arm.axis_error < 1e-9 else 20 * arm.fk_error  # rpy written to 4 decimals: not exactly parallel
    for _ in range(3):
        q_true = rng.uniform(arm.lower, arm.upper)
        target = _fk(reduced, data, fid, q_true)
        least = min_norm_in_limits(arm, target)
        seed = rng.uniform(arm.lower, arm.upper)
        near = closest_in_limits(arm, target, seed)
        for found in (least, near):
            assert arm.within_limits(found.q)
            assert np.linalg.norm(_fk(reduced, data, fid, found.q) - target) < tol
        for branch, q in members_in_limits(arm, target, least.pitch).items():
            assert arm.within_limits(q), branch
            assert np.linalg.norm(_fk(reduced, data, fid, q) - target) < tol
        for s in rng.uniform(arm.lower, arm.upper, (SEEDS, 4)):
            result = newton(reduced, data, fid, target, s, respect_limits=True, restarts=0, wrap=False)
            if not result.converged or not arm.within_limits(result.q):
                continue
            assert np.linalg.norm(least.q) <= np.linalg.norm(result.q) + 1e-6
        for _ in range(20):  # closest: no farther from its seed than any in-limit Newton answer from that seed
            result = newton(reduced, data, fid, target, seed + rng.normal(0, 0.3, 4), respect_limits=True, restarts=0,
                            wrap=False)
            if result.converged and arm.within_limits(result.q):
                assert near.distance <= np.linalg.norm(result.q - seed) + 1e-6
        mine = np.linalg.norm(q_true - seed)
        assert near.distance <= mine + 1e-6  # the configuration that made the target is one candidate


def test_a_target_reachable_only_outside_the_limits_says_so():
    """Some targets of configurations far outside the limits have no in-limit member; Newton confirms."""
    model = pin.buildModelFromUrdf(str(OPEN_MANIPULATOR_X))
    reduced, fid, arm = _arm(model, "end_effector_link")
    data = reduced.createData()
    rng = np.random.default_rng(11)
    refused = 0
    for _ in range(150):
        q = rng.uniform(-math.pi, math.pi, 4)
        target = _fk(reduced, data, fid, q)
        try:
            min_norm_in_limits(arm, target)
        except NoSolution as exc:
            assert "only outside the joint limits" in str(exc) and "joint2 [-1.5, 1.5]" in str(exc)
            refused += 1
            for s in rng.uniform(arm.lower, arm.upper, (SEEDS, 4)):
                result = newton(reduced, data, fid, target, s, respect_limits=True, restarts=0, wrap=False)
                assert not (result.converged and arm.within_limits(result.q))
    assert refused >= 3
