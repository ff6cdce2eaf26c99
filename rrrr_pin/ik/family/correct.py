"""The final correction of a closed-form answer at a fixed pitch on a detected arm (axes parallel within a tolerance).

There the family is exact for the detected geometry, not for the robot: its answers miss the target by
up to the geometry's FK error (1.3e-6 m on the lateral-offset arm). Newton on the position alone
(:func:`rrrr_pin.ik.family.arms._polish`) would fix that but move the pitch the user asked for, so
at a pitch the correction is Gauss-Newton on the square system of the position (3 rows, Pinocchio's
FK and Jacobian) and the pitch (1 row, linear in the arm's joints). Angles [rad], lengths [m].
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from ...angles import wrap
from ...robot.model import Robot
from ..tolerance import arm_tolerances
from .branches import arm_of, identify

__all__ = ["correct_at_pitch", "CORRECTION_STEPS"]

CORRECTION_STEPS = 8
"""The most Gauss-Newton steps of the correction (it converges quadratically from 1e-6 m: two or three)."""


def _pitch_of(g, q4: np.ndarray) -> float:
    return identify(q4, g)[1]


def correct_at_pitch(robot: Robot, target: np.ndarray, q: np.ndarray, pitch: float, *, bound: float):
    """``q`` (nq,) [rad] moved to reach ``target`` (3,) [m] at the same ``pitch`` [rad]; (q, details or None).

    Only where the detected geometry's FK error is over ``bound`` [m per m of reach, at least 1 m]
    (elsewhere the closed form is exact already), and only the arm's four joints move (held joints
    stay where they are). Stops at the arm's default tolerance [m]; keeps ``q`` itself when the
    correction does not reduce the error (``details``: how far it moved, the error before and after).
    """
    arm = robot.arm
    q = np.asarray(q, dtype=float)
    model, data, frame = robot.model, robot.thread_data(), robot.frame_id
    if arm is None or arm.fk_error <= bound * max(1.0, arm.geometry.reach) or model.nq != model.nv:
        return q, None
    tol = arm_tolerances(model, frame)[1]
    index = list(robot.arm_q_index)
    g = arm_of(robot.arm.geometry)
    q4 = q[index]
    weights = np.array([wrap(_pitch_of(g, q4 + 1e-3 * e) - _pitch_of(g, q4)) / 1e-3 for e in np.eye(4)])

    def error(x):
        pin.forwardKinematics(model, data, x)
        return np.asarray(target, dtype=float) - pin.updateFramePlacement(model, data, frame).translation

    best, residual = np.array(q, dtype=float), error(q)
    before = start = float(np.linalg.norm(residual))
    x = best.copy()
    for _ in range(CORRECTION_STEPS):
        if start <= tol:
            break
        jacobian = pin.computeFrameJacobian(model, data, x, frame, pin.LOCAL_WORLD_ALIGNED)[:3, index]
        system = np.vstack([jacobian, weights])
        rhs = np.append(residual, wrap(pitch - _pitch_of(g, x[index])))
        x = x.copy()
        x[index] += np.linalg.lstsq(system, rhs, rcond=None)[0]
        residual = error(x)
        now = float(np.linalg.norm(residual))
        if not now < start:
            break
        best, start = x, now
    if start >= before:
        return q, None
    moved = float(np.linalg.norm(best - q))
    return best, {"correction_moved_rad": moved, "correction_error_before_m": before,
                  "correction_error_m": start if math.isfinite(start) else before}
