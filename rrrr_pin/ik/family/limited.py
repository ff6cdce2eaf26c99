"""The closed-form family of a detected arm, inside its joint limits (the DetectedArm-level calls).

For an arm found by :func:`rrrr_pin.robot.detect.detect_arm` (targets in the world, the
geometry in its base frame) the family members are the kernel's at each pitch; only those
inside the joint limits are answers. The search is the arm's closed form
(:class:`~rrrr_pin.kinematics.closed_form.ArmFamily`): the in-limit pitch set computed
(the pitches where a joint meets a limit are closed-form), and only that set searched. A
target reachable only outside the limits raises :class:`~rrrr_pin.errors.NoSolution`
saying so. Radians and metres; a :class:`~rrrr_pin.robot.model.Robot` carries its own
family (``robot.family``), which the solvers use.
"""

from __future__ import annotations

import numpy as np

from ...errors import NoSolution
from ...kinematics.closed_form import ArmFamily, Member
from ...kinematics.planar import Branch
from ...kinematics.workspace import workspace_of
from ...robot.detect import DetectedArm

__all__ = ["LimitedSolution", "family_of", "members_in_limits", "closest_in_limits", "min_norm_in_limits",
           "outside_limits"]

LimitedSolution = Member
"""A family member inside the limits (q: the arm's four joints [rad]); the one member type, :class:`Member`."""


def family_of(arm: DetectedArm) -> ArmFamily:
    """The closed form (:class:`ArmFamily`) of a detected arm, its four joints alone."""
    return ArmFamily(arm.geometry, arm.rotation, arm.origin, arm.lower, arm.upper)


def outside_limits(target, names, lower, upper, branch=None) -> NoSolution:
    """The :class:`NoSolution` of a reachable ``target`` [m] with no member inside the limits [rad] (on ``branch``)."""
    limits = ", ".join(f"{n} [{lo:.4g}, {hi:.4g}]" for n, lo, hi in zip(names, lower, upper, strict=True))
    where = "" if branch is None else f" on branch {branch}"
    return NoSolution(f"target {[float(v) for v in target]} is reachable, but{where} only outside the joint limits "
                      f"({limits} rad)", target=target)


def _search(arm: DetectedArm, target, seed) -> Member:
    family = family_of(arm)
    point = family.to_base(target)
    workspace_of(arm.geometry).check(*point)
    found = family.best(point, seed)
    if found is None:
        raise outside_limits(target, arm.names, arm.lower, arm.upper)
    q4, branch, pitch, distance = found
    return Member(q4, branch, pitch, distance)


def members_in_limits(arm: DetectedArm, target, pitch: float, *, seed=None) -> dict[Branch, np.ndarray]:
    """The branches with a member inside the limits at pitch ``pitch`` [rad], each with q (4,) [rad]."""
    seed = np.zeros(4) if seed is None else np.asarray(seed, dtype=float)
    family = family_of(arm)
    point = family.to_base(np.asarray(target, dtype=float))
    workspace_of(arm.geometry).check(*point)
    return family.members(point, pitch, seed4=seed)


def closest_in_limits(arm: DetectedArm, target, seed) -> Member:
    """The in-limit family member nearest ``seed`` (4,) [rad] for the world ``target`` [m]."""
    return _search(arm, np.asarray(target, dtype=float), np.asarray(seed, dtype=float))


def min_norm_in_limits(arm: DetectedArm, target) -> Member:
    """The in-limit family member of least ||q|| [rad] for the world ``target`` [m]."""
    return _search(arm, np.asarray(target, dtype=float), np.zeros(4))
