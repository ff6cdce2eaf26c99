"""The closed forms on a loaded :class:`~rrrr_pin.robot.model.Robot`: the paper's arm or any detected arm.

The paper's arm (``robot.links``) takes the family directly (its limits are +-pi, so every
member is inside them). Another arm of the class (``robot.arm``) takes the family in its
base frame, inside its joint limits when ``limits`` (:mod:`.limited`), mapped to the
robot's joints (held joints at neutral). Where the detected axes are parallel only within
the detection tolerance, the closed-form answer is polished by Newton on the full model
and the distance it moved is reported. Targets [m] in the world, angles [rad].
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ...checks import as_point
from ...ik.newton import NewtonOptions, newton_kernel
from ...ik.result import Validation
from ...kinematics.planar import Branch
from ...kinematics.workspace import check_reachable, workspace_of
from ...robot.model import Robot
from .limited import closest_in_limits, min_norm_in_limits
from .search import closest, min_norm
from .validate import validate

__all__ = ["ClosedForm", "reachable_target", "to_robot_q", "closest_on", "min_norm_on", "validate_on",
           "POLISH_BOUND"]

POLISH_BOUND = 1e-12
"""Relative FK error (of the reach) of a detected geometry above which answers are polished by Newton."""


class ClosedForm:
    """A closed-form answer on a robot: q (robot.model.nq,) [rad], branch, pitch [rad], distance [rad], details."""

    __slots__ = ("q", "branch", "pitch", "distance", "details")

    def __init__(self, q: np.ndarray, branch: Branch, pitch: float, distance: float, details: dict | None) -> None:
        self.q, self.branch, self.pitch, self.distance, self.details = q, branch, pitch, distance, details


def reachable_target(robot: Robot, target) -> np.ndarray:
    """The target (3,) [m] checked: in the workspace for a closed-form arm, finite for any other."""
    if robot.links is not None:
        return check_reachable(target, robot.links)
    point = as_point(target, size=3, what="target")
    if robot.arm is not None:
        workspace_of(robot.arm.geometry).check(*robot.arm.to_base(point).tolist())
    return point


def to_robot_q(robot: Robot, q4: np.ndarray) -> np.ndarray:
    """The robot's q (nq,) [rad] for the arm's four joint angles ``q4`` [rad] (held joints at neutral)."""
    if robot.model.nq == 4 and robot.arm_q_index == (0, 1, 2, 3):
        return np.asarray(q4, dtype=float)
    q = pin.neutral(robot.model)
    q[list(robot.arm_q_index)] = q4
    return q


def _polish(robot: Robot, target: np.ndarray, q: np.ndarray, limits: bool):
    """Newton on the full model from a closed-form answer; (q, details with the distance moved [rad])."""
    arm = robot.arm
    if arm.fk_error <= POLISH_BOUND * max(1.0, arm.geometry.reach):
        return q, None
    options = NewtonOptions(restarts=0, respect_limits=limits)
    polished = newton_kernel(robot.model, robot.thread_data(), robot.frame_id, target, q, options)
    moved = float(np.linalg.norm(polished.q - q))
    return polished.q, {"polish_moved_rad": moved, "polish_status": str(polished.status)}


def _on_arm(robot: Robot, target: np.ndarray, seed4, limits: bool, least: bool) -> ClosedForm:
    arm = robot.require_arm()
    if limits:
        found = min_norm_in_limits(arm, target) if least else closest_in_limits(arm, target, seed4)
    else:
        point = arm.to_base(target)
        found = min_norm(point, arm.geometry) if least else closest(point, seed4, arm.geometry)
    q, details = _polish(robot, target, to_robot_q(robot, found.q), limits)
    return ClosedForm(q, found.branch, found.pitch, found.distance, details)


def closest_on(robot: Robot, target: np.ndarray, seed: np.ndarray, *, limits: bool) -> ClosedForm:
    """The family member nearest the robot's ``seed`` (nq,) [rad], inside the joint limits when ``limits``."""
    if robot.links is not None:
        found = closest(target, seed, robot.links)
        return ClosedForm(found.q, found.branch, found.pitch, found.distance, None)
    robot.require_arm()  # before indexing the seed with the arm's joints
    return _on_arm(robot, target, np.asarray(seed)[list(robot.arm_q_index)], limits, least=False)


def min_norm_on(robot: Robot, target: np.ndarray, *, limits: bool) -> ClosedForm:
    """The family member of least ||q||, inside the joint limits when ``limits``."""
    if robot.links is not None:
        found = min_norm(target, robot.links)
        return ClosedForm(found.q, found.branch, found.pitch, found.distance, None)
    return _on_arm(robot, target, None, limits, least=True)


def validate_on(robot: Robot, q: np.ndarray, target: np.ndarray, *, tol: float) -> Validation | None:
    """The family's verdict on the robot's answer ``q`` [rad] (None for an arm outside the class).

    For a detected arm the four arm joints are judged in its base frame, with the
    tolerance widened by what the detected geometry's own FK error allows.
    """
    if robot.links is not None:
        return validate(q, target, robot.links, q_tol=tol, p_tol=tol)
    arm = robot.arm
    if arm is None:
        return None
    slack = arm.fk_error / max(arm.geometry.reach, 1e-300)
    q4 = np.asarray(q, dtype=float)[list(robot.arm_q_index)]
    scale = min(arm.geometry.a2, arm.geometry.a3, arm.geometry.a4)
    return validate(q4, arm.to_base(target), arm.geometry, q_tol=tol + 10.0 * arm.fk_error / scale,
                     p_tol=tol + 2.0 * slack)
