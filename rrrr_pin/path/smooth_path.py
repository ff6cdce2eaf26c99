"""The ``"smooth"`` policy's answer as a :class:`PathSolution`: the profile's joints and its breaks.

:func:`solve_smooth` runs :func:`rrrr_pin.path.smooth.smooth_profile` over the reachable
points and reports, besides ``"unreachable"`` runs, a ``"branch"`` break where the profile
switches branch (through the base axis), a ``"jump"`` where a joint step is over the
threshold, and a ``"singular"`` break where the path forces the elbow straight or folded
(|sin q3| < :data:`SINGULAR_SIN`: the target on the workspace boundary), with the joint
speed it needs there [deg/s per m/s of tool speed]. Radians, metres.
"""

from __future__ import annotations

import math

import numpy as np

from ..angles import wrap_array
from ..ik import family
from ..ik.family.branches import joints, joints_array
from ..kinematics.planar import BRANCHES, ArmGeometry
from .limits import limit_breaks, settle_path
from .result import BREAK_KINDS, BreakKind, PathBreak, PathSolution, unreachable_break
from .smooth import SmoothProfile, smooth_profile

__all__ = ["SINGULAR_SIN", "solve_smooth"]

SINGULAR_SIN = 0.02
"""|sin t3| below this at a point of the smooth profile is a ``"singular"`` break (the path forces it)."""


def _runs(mask: np.ndarray):
    """(start, stop) of each run of True in ``mask`` (stop inclusive)."""
    edges = np.diff(np.r_[0, mask.astype(np.int8), 0])
    return list(zip(np.nonzero(edges == 1)[0], np.nonzero(edges == -1)[0] - 1, strict=True))


def _breaks(idx, profile, q, step, h, threshold):
    """The branch, jump and singular breaks of the profile over the solved points idx (indices into the path)."""
    out = []
    for k in np.nonzero(profile.branch[1:] != profile.branch[:-1])[0] + 1:
        a, b = BRANCHES[profile.branch[k - 1]], BRANCHES[profile.branch[k]]
        out.append(PathBreak(int(idx[k]), BreakKind.BRANCH, f"point {idx[k]}: branch {a} -> {b} (on the smooth "
                             f"profile; a joint moves {math.degrees(step[k]):.4g} deg)"))
    for k in np.nonzero(step > threshold)[0]:
        out.append(PathBreak(int(idx[k]), BreakKind.JUMP, f"point {idx[k]}: a joint moves "
                             f"{math.degrees(step[k]):.4g} deg, over the {math.degrees(threshold):.4g} deg threshold"))
    speed = np.zeros(len(idx))  # [rad/m] the largest joint rate next to each point
    if len(idx) > 1:
        rate = np.abs(wrap_array(np.diff(q, axis=0))).max(axis=1) / h[1:]
        speed[1:] = rate
        speed[:-1] = np.maximum(speed[:-1], rate)
    for start, stop in _runs(profile.sin_t3 < SINGULAR_SIN):
        k = start + int(np.argmin(profile.sin_t3[start:stop + 1]))
        out.append(PathBreak(int(idx[k]), BreakKind.SINGULAR,
                             f"point {idx[k]}: the path forces a singular configuration (|sin q3| = "
                             f"{profile.sin_t3[k]:.2g}: the elbow straight or folded, the target on the workspace "
                             f"boundary); it needs a joint speed of {math.degrees(speed[k]):.4g} deg/s per m/s of "
                             f"tool speed", int(idx[stop]) if stop > start else None, float(speed[k])))
    return out


def solve_smooth(points: np.ndarray, arm: ArmGeometry, *, seed, seed_t, workspace, max_joint_step: float,
                 branch=None, limits=None) -> PathSolution:
    """The ``"smooth"`` policy of :func:`rrrr_pin.path.solve_path` (checked inputs; targets (N, 3) [m]).

    The first point's branch is the family member's nearest the guess ``seed_t`` (planar
    angles [rad]) unless ``branch`` (a Branch) holds the whole path. With ``limits`` (a
    :class:`~rrrr_pin.path.limits.PathLimits`) the first point is the in-limit member nearest
    the guess ``seed`` (joint angles [rad]), the profile keeps inside the limits, and where it
    cannot, :func:`~rrrr_pin.path.limits.settle_path` decides (``limit`` breaks).
    """
    n = len(points)
    shoulders = workspace.shoulder_masks(points)
    reach = shoulders.any(axis=1)
    breaks = [unreachable_break(workspace, points, int(a), int(b)) for a, b in _runs(~reach)]
    q_out, pitch_out, step_out = np.full((n, 4), np.nan), np.full(n, np.nan), np.full(n, np.nan)
    branches: list = [None] * n
    idx = np.nonzero(reach)[0]
    if len(idx):
        sub = points[idx]
        only = None if branch is None else BRANCHES.index(branch)
        start = None if limits is None else limits.family.best(sub[0], seed, branch=branch)
        if start is not None:
            first = start[1]
        else:
            first = family.closest(sub[0], joints(arm, *seed_t), arm).branch if only is None else branch
        profile = smooth_profile(arm, sub, seed_t=seed_t, start_branches=[BRANCHES.index(first)],
                                 workspace=workspace, branch=only,
                                 limits=None if limits is None else limits.inside_planar,
                                 start_pitch=None if start is None else float(start[2]))
        q = joints_array(arm, profile.t.copy())
        if limits is not None:
            q, bi, pitch, kept, cut = settle_path(limits, sub, q, profile.branch, profile.pitch, seed,
                                                  max_joint_step, only=branch)
            breaks += limit_breaks(cut, kept, idx)
            g = arm
            sin_t3 = np.abs(np.sin(g.signs[2] * q[kept, 2] + g.offsets[2]))
            idx, sub, q = idx[kept], sub[kept], q[kept]
            profile = SmoothProfile(profile.t[kept], bi[kept].astype(int), pitch[kept], sin_t3)
        step = np.zeros(len(idx))
        h = np.zeros(len(idx))
        if len(idx) > 1:
            step[1:] = np.abs(wrap_array(np.diff(q, axis=0))).max(axis=1)
            h[1:] = np.maximum(np.linalg.norm(np.diff(sub, axis=0), axis=1), 1e-12)
        breaks += _breaks(idx, profile, q, step, h, max_joint_step)
        q_out[idx], pitch_out[idx], step_out[idx] = q, profile.pitch, step
        for k, i in enumerate(idx):
            branches[i] = BRANCHES[profile.branch[k]]
    breaks.sort(key=lambda b: (b.index, BREAK_KINDS.index(b.kind)))
    return PathSolution(points, q_out, tuple(branches), pitch_out, step_out, tuple(breaks), "smooth", None, seed,
                        branch)
