"""Joints of a full Pinocchio model by name: a revolute joint's axis, an angle written into q (continuous too)."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from ..errors import InvalidInput

__all__ = ["joint_axis", "set_angle"]


def joint_axis(model: pin.Model, j: int) -> np.ndarray:
    """Joint ``j``'s rotation axis in its own frame (a revolute joint: RX, RY, RZ, unaligned or unbounded)."""
    kind = model.joints[j].shortname()
    for letter, axis in (("X", (1.0, 0.0, 0.0)), ("Y", (0.0, 1.0, 0.0)), ("Z", (0.0, 0.0, 1.0))):
        if kind.endswith(letter):
            return np.array(axis)
    data = model.createData()
    q = pin.neutral(model)
    pin.computeJointJacobians(model, data, q)
    column = pin.getJointJacobian(model, data, j, pin.ReferenceFrame.WORLD)[3:, model.joints[j].idx_v]
    return data.oMi[j].rotation.T @ column


def set_angle(model: pin.Model, q: np.ndarray, name: str, value: float) -> None:
    """Joint ``name``'s angle [rad] into the full model's ``q`` (a continuous joint as its cos and sin)."""
    if not model.existJointName(name):
        raise InvalidInput("joint name", name, "is not a joint of the URDF")
    joint = model.joints[model.getJointId(name)]
    if joint.nq == 1:
        q[joint.idx_q] = value
    elif joint.nq == 2:
        q[joint.idx_q], q[joint.idx_q + 1] = math.cos(value), math.sin(value)
