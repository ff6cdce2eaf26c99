"""The closed-form solution family of the position IK, at a pitch, one target or many.

Three equations, four joints: the solutions form a one-parameter family. The
parameter is the last link's pitch ``phi = t2 + t3 + t4`` [rad] in the arm plane
(wrapped to (-pi, pi]); for the paper's arm ``phi = q2 + q3 + q4``. Everything is computed
by the one planar kernel, :mod:`rrrr_pin.kinematics.planar`, for any
:class:`~rrrr_pin.kinematics.planar.ArmGeometry`; the paper's
:class:`~rrrr_pin.kinematics.dh.LinkLengths` may be passed wherever an arm is asked for.

Branch convention (:class:`~rrrr_pin.kinematics.planar.Branch`):

* shoulder ``"front"``: the target at a positive radial coordinate of the arm plane
  (paper's arm: q1 = atan2(y, x)); ``"back"``: at a negative one (q1 = atan2(y, x) + pi,
  the arm leans over the base axis).
* elbow, front shoulder: ``"up"`` <=> t3 <= 0 (the paper's branch, theta3 = -(pi - beta)),
  ``"down"`` <=> t3 >= 0; back shoulder: the mirror, ``"up"`` <=> t3 >= 0.
* both elbows of a shoulder exist on the same pitch windows and coincide at their ends
  (straight or fully folded elbow).
* on the base axis (x = y = 0, no lateral offset) q1 is free: every branch uses the
  seed's q1 when one is given, else 0; front and back are then the same configurations.

Every angle is wrapped to (-pi, pi] (:mod:`rrrr_pin.angles`).
"""

from __future__ import annotations

import math

import numpy as np

from ...angles import wrap, wrap_array
from ...checks import as_point, as_points, as_scalar, as_xyz, per_target
from ...errors import InvalidInput, NoSolution
from ...kinematics.dh import LinkLengths
from ...kinematics.planar import (
    BRANCHES,
    ELBOW_SIGNS,
    SHOULDERS,
    ArmGeometry,
    Branch,
    base_solve,
    base_solve_array,
    geometry_of,
    solve_array,
    solve_pair,
    windows,
)
from ...kinematics.workspace import reachable_xyz, workspace_of

__all__ = [
    "arm_of",
    "joints",
    "joints_array",
    "plane",
    "window_intervals",
    "solve_at_pitch",
    "member_at_pitch",
    "solutions_at_pitch",
    "pitch_windows",
    "identify",
    "solve_at_pitch_batch",
]

CHUNK = 1 << 14
"""Targets per block of the vectorised at-pitch solve."""


def arm_of(arm) -> ArmGeometry:
    """The :class:`ArmGeometry` of ``arm`` (an ArmGeometry, or the paper's LinkLengths [m])."""
    if isinstance(arm, ArmGeometry):
        return arm
    if isinstance(arm, LinkLengths):
        return geometry_of(arm)
    raise InvalidInput("arm", arm, "must be an ArmGeometry or LinkLengths")


def _fix(angle: float) -> float:
    return math.pi if angle == -math.pi else angle


def joints(arm: ArmGeometry, t1: float, t2: float, t3: float, t4: float) -> tuple[float, float, float, float]:
    """Joint angles q [rad], each in (-pi, pi], of planar angles t [rad] (atan2 outputs)."""
    if arm.identity_joints:
        return _fix(t1), _fix(t2), _fix(t3), _fix(t4)
    return tuple(wrap(v) for v in arm.joint_angles((t1, t2, t3, t4)))


def joints_array(arm: ArmGeometry, t: np.ndarray) -> np.ndarray:
    """:func:`joints` for an array (..., 4) of planar angles [rad], in place when possible."""
    if arm.identity_joints:
        t[t == -np.pi] = np.pi
        return t
    return wrap_array((t - np.asarray(arm.offsets)) * np.asarray(arm.signs))


def plane(arm: ArmGeometry, point, shoulder: str, t1_axis: float):
    """(t1 [rad], X [m], Z [m]) of the target about the shoulder, or None where that shoulder cannot face it."""
    x, y, z = point
    return base_solve(arm, x, y, z, shoulder == "back", t1_axis)


def _wrap_interval(lo: float, hi: float) -> list[tuple[float, float]]:
    width = hi - lo
    start = wrap(lo)
    if start == math.pi and width > 0.0:
        start = -math.pi
    end = start + width
    if end <= math.pi:
        return [(start, end)]
    return [(start, math.pi), (-math.pi, end - 2.0 * math.pi)]


def window_intervals(arm: ArmGeometry, X: float, Z: float) -> list[tuple[float, float]]:
    """Sorted pitch intervals [rad] in [-pi, pi] where a shoulder's branches exist, for (X, Z) [m]."""
    psi, big, small = windows(arm, X, Z)
    if small == 0.0 and big == math.pi:
        return [(-math.pi, math.pi)]
    if small == 0.0:
        pieces = _wrap_interval(psi - big, psi + big)
    elif big == math.pi:
        pieces = _wrap_interval(psi + small, psi + 2.0 * math.pi - small)
    else:
        pieces = _wrap_interval(psi + small, psi + big) + _wrap_interval(psi - big, psi - small)
    return sorted(pieces)


def _check_shoulder(shoulder: str) -> None:
    if shoulder not in SHOULDERS:
        raise InvalidInput("shoulder", shoulder, "must be 'front' or 'back'")


def pitch_windows(target, arm, *, shoulder: str) -> list[tuple[float, float]]:
    """Sorted intervals [rad] of pitch phi in [-pi, pi] where ``shoulder``'s branches exist.

    ``[(-pi, pi)]`` is the whole circle; an interval (p, p) is a single pitch (a target on
    the workspace boundary); [] when that shoulder cannot reach the target. Raises
    :class:`~rrrr_pin.errors.Unreachable` outside the workspace.
    """
    _check_shoulder(shoulder)
    arm = arm_of(arm)
    point = reachable_xyz(as_xyz(target), arm)
    found = plane(arm, point, shoulder, 0.0)
    if found is None or not workspace_of(arm).in_range(found[1], found[2]):
        return []
    return window_intervals(arm, found[1], found[2])


def _q1_axis(seed, arm: ArmGeometry) -> float:
    if seed is None:
        return 0.0
    return wrap(arm.planar_angles(as_point(seed, size=4, what="seed").tolist())[0])


def _format_windows(windows: list[tuple[float, float]]) -> str:
    return ", ".join(f"[{math.degrees(a):.6g}, {math.degrees(b):.6g}] deg" for a, b in windows) or "no pitch"


def _member(arm: ArmGeometry, point, branch: Branch, phi: float, t1_axis: float):
    """q (4 floats) [rad] of ``branch`` at pitch ``phi``, or None where it has no member there."""
    found = plane(arm, point, branch.shoulder, t1_axis)
    if found is None:
        return None
    t1, X, Z = found
    inside, minus, plus, _ = solve_pair(arm, X, Z, phi)
    if not inside or not workspace_of(arm).in_range(X, Z):
        return None
    t2, t3, t4, _, _ = plus if branch.sign > 0 else minus
    return joints(arm, t1, t2, t3, t4)


def solve_at_pitch(target, pitch: float, arm, *, branch: Branch, seed=None) -> np.ndarray:
    """Joint angles q (4,) [rad] reaching ``target`` [m] on ``branch`` with pitch ``pitch`` [rad].

    ``arm``: an ArmGeometry or the paper's LinkLengths. ``seed`` (4,) [rad] is optional;
    only its q1 is used, for a target on the base axis where q1 is free. Raises
    :class:`~rrrr_pin.errors.Unreachable` outside the workspace and :class:`NoSolution`
    when the branch has no solution at that pitch.
    """
    if not isinstance(branch, Branch):
        raise InvalidInput("branch", branch, "must be a rrrr_pin.kinematics.planar.Branch")
    arm = arm_of(arm)
    return member_at_pitch(arm, reachable_xyz(as_xyz(target), arm), as_scalar(pitch, what="pitch"), branch=branch,
                           seed=seed)


def member_at_pitch(arm: ArmGeometry, point, phi: float, *, branch: Branch, seed=None) -> np.ndarray:
    """:func:`solve_at_pitch` on inputs checked at the public boundary: a reachable point [m], a pitch [rad]."""
    q = _member(arm, point, branch, phi, _q1_axis(seed, arm))
    if q is None:
        found = plane(arm, point, branch.shoulder, 0.0)
        spans = [] if found is None else window_intervals(arm, found[1], found[2])
        raise NoSolution(
            f"target {list(point)} has no solution on branch {branch} at pitch "
            f"{math.degrees(phi):.6g} deg ({phi:.9g} rad); that branch exists for pitch in "
            f"{_format_windows(spans)}",
            target=point,
            pitch=phi,
        )
    return np.array(q)


def solutions_at_pitch(target, pitch: float, arm, *, seed=None) -> dict[Branch, np.ndarray]:
    """The branches that exist at pitch ``pitch`` [rad], each with its q (4,) [rad]."""
    arm = arm_of(arm)
    point = reachable_xyz(as_xyz(target), arm)
    phi = as_scalar(pitch, what="pitch")
    t1_axis = _q1_axis(seed, arm)
    found = {}
    for branch in BRANCHES:
        q = _member(arm, point, branch, phi, t1_axis)
        if q is not None:
            found[branch] = np.array(q)
    return found


def identify(q, arm) -> tuple[Branch, float]:
    """The branch and the pitch [rad] of a configuration ``q`` (4,) [rad].

    Front/back is the sign of the tool's radial coordinate in the arm plane (a tool on
    the base axis counts as front); the elbow follows the module's convention.
    """
    arm = arm_of(arm)
    q = as_point(q, size=4, what="q")
    _, t2, t3, t4 = arm.planar_angles(q.tolist())
    phi = wrap(t2 + t3 + t4)
    r = arm.r0 + arm.a2 * math.cos(t2) + arm.a3 * math.cos(t2 + t3) + arm.a4 * math.cos(phi)
    shoulder = "back" if r < -1e-12 * arm.reach else "front"
    t3 = wrap(t3)
    up = t3 <= 0.0 if shoulder == "front" else t3 >= 0.0
    return Branch(shoulder, "up" if up else "down"), phi


def _block(arm: ArmGeometry, points, phi, t1_axis, out, valid) -> None:
    """All four branches at pitch phi for a block of targets, into out (n, 4, 4) and valid (n, 4)."""
    x, y, z = points[:, 0], points[:, 1], points[:, 2]
    workspace = workspace_of(arm)
    for shoulder in (0, 1):
        t1, X, Z, ok = base_solve_array(arm, x, y, z, shoulder == 1, t1_axis)
        ok &= workspace.in_range(X, Z)
        signs = ELBOW_SIGNS[2 * shoulder: 2 * shoulder + 2, None]  # (2, 1): both elbows at once
        t2, t3, t4, inside = solve_array(arm, X, Z, phi, signs)
        for k, b in enumerate((2 * shoulder, 2 * shoulder + 1)):
            out[:, b, 0] = t1
            out[:, b, 1] = t2[k]
            out[:, b, 2] = t3[k]
            out[:, b, 3] = t4[k]
            valid[:, b] = np.broadcast_to(inside, t2.shape)[k] & ok


def solve_at_pitch_batch(targets, pitch, arm, *, seeds=None) -> tuple[np.ndarray, np.ndarray]:
    """All four branches at a pitch for many targets, vectorised.

    Args:
        targets: (N, 3) [m].
        pitch: scalar or (N,) [rad].
        arm: an ArmGeometry or the paper's LinkLengths [m].
        seeds: optional (4,) or (N, 4) [rad]; only q1 is used, on the base axis.

    Returns:
        ``(q, valid)``: q (N, 4, 4) [rad], axis 1 indexing :data:`BRANCHES` (NaN where
        a branch does not exist or the target is unreachable), valid (N, 4) bool.

    """
    arm = arm_of(arm)
    points = as_points(targets)
    n = len(points)
    phi = per_target(pitch, n, None, "pitch")
    t1_axis = np.zeros(n)
    if seeds is not None:
        t1_axis = wrap_array(per_target(seeds, n, 4, "seeds")[:, 0] * arm.signs[0] + arm.offsets[0])
    q = np.empty((n, 4, 4))
    valid = np.empty((n, 4), dtype=bool)
    for start in range(0, n, CHUNK):
        part = slice(start, min(start + CHUNK, n))
        _block(arm, points[part], phi[part], t1_axis[part], q[part], valid[part])
    q = joints_array(arm, q)
    if not valid.all():
        q[~valid] = np.nan
    return q, valid
