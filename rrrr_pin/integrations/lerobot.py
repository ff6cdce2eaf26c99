"""A drop-in for lerobot's ``RobotKinematics`` (``lerobot.model.kinematics``): exact IK in one call.

lerobot's class runs one step of placo's weighted QP per call; on the SO-100/101 arms (a base yaw,
three parallel pitch joints and a wrist roll) this one solves the position in closed form::

    from rrrr_pin.integrations.lerobot import RobotKinematics   # instead of lerobot.model.kinematics

    kin = RobotKinematics("so101.urdf", "gripper_frame_link", joint_names)
    pose = kin.forward_kinematics(joint_pos_deg)                 # 4x4, metres
    joint_pos_deg = kin.inverse_kinematics(joint_pos_deg, pose, position_weight=1.0, orientation_weight=0.01)

Degrees at this interface (lerobot's convention), radians and metres inside. The position is
reached exactly by the in-limit member nearest the current joints; with ``orientation_weight > 0``
the pitch and the wrist roll are those whose orientation is nearest the desired one (an achievable
orientation exactly); with 0 the roll stays where it is. A target out of reach or outside the
limits gives the answer for the nearest reachable point inside them, logged once per instance.
Joints off the tool's chain (the gripper) and entries past ``joint_names`` pass through unchanged.
Needs neither lerobot nor placo.
"""

from __future__ import annotations

import logging
import math

import numpy as np
import pinocchio as pin

from ..errors import InvalidInput
from ..kinematics.closed_form import use_compiled
from .so_arm import RollArm

__all__ = ["RobotKinematics"]

logger = logging.getLogger(__name__)


def _vector(what: str, value, *, at_least: int) -> np.ndarray:
    """A finite 1-D float64 array of at least ``at_least`` entries, or InvalidInput naming ``value``."""
    try:
        out = np.array(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise InvalidInput(what, value, "must be a sequence of numbers [deg]") from None
    if out.size < at_least:
        raise InvalidInput(what, value, f"has {out.size} entries; the {at_least} joints need one each [deg]")
    if not np.all(np.isfinite(out[:at_least])):
        raise InvalidInput(what, value, "must be finite [deg]")
    return out


def _weight(what: str, value) -> float:
    try:
        w = float(value)
    except (TypeError, ValueError):
        raise InvalidInput(what, value, "must be a number >= 0") from None
    if not (math.isfinite(w) and w >= 0.0):
        raise InvalidInput(what, value, "must be a finite number >= 0")
    return w


class RobotKinematics:
    """lerobot's ``RobotKinematics`` on rrrr-pin's closed form (same constructor, same methods, degrees).

    Args:
        urdf_path: the arm's URDF file.
        target_frame_name: the tool frame (lerobot's default ``"gripper_frame_link"``).
        joint_names: the joints the joint vectors list, in order; None: the URDF's movable joints in
            Pinocchio's order (the arm first, the gripper last on the SO arms).

    Raises:
        InvalidURDF, UnknownFrame: the file or the frame. OutsideArmClass: the chain to the frame is not a
        base yaw + three parallel pitch joints (+ at most one wrist roll). InvalidInput: a joint name the
        file does not have, or one of the arm's four joints missing from ``joint_names``.

    """

    def __init__(self, urdf_path, target_frame_name: str = "gripper_frame_link", joint_names=None) -> None:
        self.urdf_path = str(urdf_path)
        self.target_frame_name = target_frame_name
        self._arm = arm = RollArm(self.urdf_path, target_frame_name)
        model = arm.model
        movable = [model.names[j] for j in range(1, model.njoints) if model.joints[j].nv > 0]
        self.joint_names = list(movable if joint_names is None else joint_names)
        for name in self.joint_names:
            if not isinstance(name, str) or name not in movable:
                raise InvalidInput("joint name", name, f"is not a movable joint of {self.urdf_path} ({movable})")
        missing = [n for n in arm.arm_joints if n not in self.joint_names]
        if missing:
            raise InvalidInput("joint_names", self.joint_names, f"lacks the arm's joints {missing}")
        self._arm_at = [self.joint_names.index(n) for n in arm.arm_joints]
        roll = arm.roll_joint
        self._roll_at = self.joint_names.index(roll) if roll in self.joint_names else None
        self._slots = [(int(model.joints[model.getJointId(n)].idx_q), int(model.joints[model.getJointId(n)].nq))
                       for n in self.joint_names]
        self._q0 = pin.neutral(model)
        self._warned = False
        self.compiled = use_compiled()  # ~0.4 s once per process: every call after it is the compiled kernel

    def _full_q(self, rad: np.ndarray) -> np.ndarray:
        q = self._q0.copy()
        for (i, nq), value in zip(self._slots, rad, strict=True):
            if nq == 1:
                q[i] = value
            else:
                q[i], q[i + 1] = math.cos(value), math.sin(value)
        return q

    def forward_kinematics(self, joint_pos_deg) -> np.ndarray:
        """The tool frame's pose (4, 4) in the URDF's root frame [m] for the joints ``joint_pos_deg`` [deg].

        Entries past ``joint_names`` are ignored; joints not listed stay at 0.
        """
        n = len(self.joint_names)
        rad = np.deg2rad(_vector("joint_pos_deg", joint_pos_deg, at_least=n)[:n])
        return self._arm.pose(self._full_q(rad)).homogeneous

    def inverse_kinematics(self, current_joint_pos, desired_ee_pose, position_weight: float = 1.0,
                           orientation_weight: float = 0.01) -> np.ndarray:
        """Joint positions [deg] (a float64 copy of ``current_joint_pos`` with the arm's joints solved).

        Args:
            current_joint_pos: the joints now [deg], in ``joint_names``' order (further entries pass through).
            desired_ee_pose: the tool frame's wanted pose (4, 4) [m]: its position is reached exactly.
            position_weight: accepted for lerobot's signature (>= 0): the position is always reached exactly.
            orientation_weight: > 0: the orientation nearest the desired one among the reachable ones;
                0: the wrist roll stays where it is and the member nearest the current joints is taken.

        """
        n = len(self.joint_names)
        current = _vector("current_joint_pos", current_joint_pos, at_least=n)
        try:
            pose = np.array(desired_ee_pose, dtype=float)
        except (TypeError, ValueError):
            raise InvalidInput("desired_ee_pose", desired_ee_pose, "must be a 4x4 pose matrix [m]") from None
        if pose.shape != (4, 4) or not np.all(np.isfinite(pose)):
            raise InvalidInput("desired_ee_pose", desired_ee_pose, "must be a finite 4x4 pose matrix [m]")
        _weight("position_weight", position_weight)
        oriented = _weight("orientation_weight", orientation_weight) > 0.0
        rad = np.deg2rad(current[:n])
        seed4 = rad[self._arm_at]
        roll = float(rad[self._roll_at]) if self._roll_at is not None else 0.0
        rotation = _orthonormal(pose[:3, :3]) if oriented else None
        answer = self._arm.solve(pose[:3, 3], rotation, seed4, roll, free_roll=self._roll_at is not None)
        if answer.saturated and not self._warned:
            self._warned = True
            logger.warning("target %s m is out of reach or outside the joint limits of %s: answering for the nearest "
                           "reachable point inside them (%.4g m away); further saturations are not logged",
                           np.array2string(pose[:3, 3], precision=4), self.urdf_path, answer.distance)
        out = current.copy()
        out[self._arm_at] = np.rad2deg(answer.q4)
        if self._roll_at is not None:
            out[self._roll_at] = math.degrees(answer.roll)
        return out


def _orthonormal(r: np.ndarray) -> np.ndarray:
    """The rotation nearest ``r`` (3, 3) (a pose built in float32 is not quite orthonormal)."""
    u, _, vt = np.linalg.svd(r)
    out = u @ vt
    if np.linalg.det(out) < 0.0:
        out = u @ np.diag([1.0, 1.0, -1.0]) @ vt
    return out
