"""Paths of any loaded robot: the paper's arm directly, a detected arm through its base frame.

For a detected arm (:attr:`rrrr_pin.robot.model.Robot.arm`) the targets [m] are moved into
the arm's base frame, solved there by :func:`~rrrr_pin.path.solver.solve_path` on its
geometry, and the answer is returned in the world (targets) and in the robot's joints
(held joints at neutral), so the Newton cross-check and the viewer take it as they take the
paper arm's. On an arm whose joints have limits (every URDF arm, and the paper's arm written
with ``rrrr-pin urdf --limits``) the path keeps inside them (:class:`~rrrr_pin.path.limits.PathLimits`,
``"limit"`` breaks where it cannot) unless ``respect_limits=False``; it starts from the in-limit
member nearest the guess (default: :func:`rrrr_pin.methods.default_guess`, the neutral configuration).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..checks import as_points
from ..ik.family.arms import to_robot_q
from ..robot.model import Robot
from .limits import PathLimits
from .result import PathSolution
from .solver import solve_path

__all__ = ["solve_robot_path", "path_limits"]


def path_limits(robot: Robot, respect_limits: bool | None = None) -> PathLimits | None:
    """The joint limits a path of ``robot`` keeps (None: none; ``respect_limits`` None: the robot's default)."""
    family = robot.family
    wanted = robot.respect_limits if respect_limits is None else bool(respect_limits)
    if not wanted or family is None or not family.has_limits:
        return None
    model = robot.model
    by_q = {model.joints[j].idx_q: model.names[j] for j in range(1, model.njoints)}
    return PathLimits(family, tuple(by_q.get(i, f"q{k + 1}") for k, i in enumerate(family.q_index)))


def solve_robot_path(robot: Robot, targets, *, seed=None, respect_limits: bool | None = None,
                     **options) -> PathSolution:
    """:func:`solve_path` for ``robot`` (targets (N, 3) [m] in the world; ``seed`` (nq,) [rad] or None).

    ``respect_limits``: keep inside the joint limits (None, the default: the robot's own choice,
    :attr:`~rrrr_pin.robot.model.Robot.respect_limits`: True for every URDF arm with limits).
    Raises the robot's :class:`~rrrr_pin.errors.OutsideArmClass` when it has no closed form.
    """
    from ..methods import default_guess

    limits = path_limits(robot, respect_limits)
    if robot.links is not None and limits is None:
        return solve_path(targets, robot.links, seed=seed, **options)
    arm = robot.require_arm()
    points = as_points(targets)
    seed_q = default_guess(robot) if seed is None else np.asarray(seed, dtype=float)
    seed4 = seed_q[list(robot.arm_q_index)]
    if limits is None:
        seed4 = np.clip(seed4, arm.lower, arm.upper)
    found = solve_path((points - arm.origin) @ arm.rotation, arm.geometry, seed=seed4, limits=limits, **options)
    if robot.links is not None:
        return dataclasses.replace(found, targets=points)
    q = np.full((len(points), robot.model.nq), np.nan)
    solved = found.reachable
    if np.any(solved):  # none reachable: every row stays NaN
        q[solved] = [to_robot_q(robot, row) for row in found.q[solved]]
    return dataclasses.replace(found, targets=points, q=q, seed=to_robot_q(robot, found.seed))
