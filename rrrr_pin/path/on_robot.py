"""Paths of any loaded robot: the paper's arm directly, a detected arm through its base frame.

For a detected arm (:attr:`rrrr_pin.robot.model.Robot.arm`) the targets [m] are moved into
the arm's base frame, solved there by :func:`~rrrr_pin.path.solver.solve_path` on its
geometry, and the answer is returned in the world (targets) and in the robot's joints
(held joints at neutral), so the Newton cross-check and the viewer take it as they take the
paper arm's. The path solver keeps to the family's branches, not to joint limits: check
:attr:`PathSolution.q` against the limits where they matter.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..checks import as_points
from ..ik.family.arms import to_robot_q
from ..robot.model import Robot
from .result import PathSolution
from .solver import solve_path

__all__ = ["solve_robot_path"]


def solve_robot_path(robot: Robot, targets, *, seed=None, **options) -> PathSolution:
    """:func:`solve_path` for ``robot`` (targets (N, 3) [m] in the world; ``seed`` (nq,) [rad] or None).

    Raises the robot's :class:`~rrrr_pin.errors.OutsideArmClass` when it has no closed form.
    """
    if robot.links is not None:
        return solve_path(targets, robot.links, seed=seed, **options)
    arm = robot.require_arm()
    points = as_points(targets)
    seed4 = None if seed is None else np.asarray(seed, dtype=float)[list(robot.arm_q_index)]
    if seed4 is None:
        seed4 = np.clip(np.zeros(4), arm.lower, arm.upper)
    found = solve_path((points - arm.origin) @ arm.rotation, arm.geometry, seed=seed4, **options)
    q = np.full((len(points), robot.model.nq), np.nan)
    solved = found.reachable
    if np.any(solved):  # none reachable: every row stays NaN
        q[solved] = [to_robot_q(robot, row) for row in found.q[solved]]
    return dataclasses.replace(found, targets=points, q=q, seed=to_robot_q(robot, found.seed))
