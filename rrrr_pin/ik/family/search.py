"""Searching the closed-form family: the member nearest a seed, and the least-norm member.

The objective ``||wrap(q - seed)||^2`` [rad^2] is searched over every branch's whole pitch
window by the arm's closed form (:class:`~rrrr_pin.kinematics.closed_form.ArmFamily` without
joint limits: each joint measured the short way round): the one search of the package, its
compiled kernel once loaded, its numpy twin before. Answers at a window end (straight or
folded elbow), where the closed form's square root keeps half the digits, are polished by
Gauss-Newton on the closed-form FK. Re-exported by :mod:`rrrr_pin.ik.family`, whose branch
conventions apply.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ...angles import difference, wrap, wrap_array
from ...checks import as_point, as_points, as_xyz, per_target
from ...errors import InvalidInput
from ...kinematics.closed_form import ArmFamily, Member
from ...kinematics.planar import BRANCHES, ArmGeometry, Branch, fk_point
from ...kinematics.workspace import reachable_xyz, workspace_of
from .branches import arm_of

__all__ = ["FamilySolution", "FamilyBatch", "family_for", "closest", "min_norm", "closest_batch", "min_norm_batch"]

FamilySolution = Member
"""A member chosen by :func:`closest` or :func:`min_norm` (q (4,) [rad] each in (-pi, pi], its branch, its pitch
q2 + q3 + q4 [rad] in (-pi, pi], its distance ||wrap(q - seed)|| [rad]): the one member type, :class:`Member`."""


@dataclass(frozen=True)
class FamilyBatch:
    """Batch results of :func:`closest_batch` / :func:`min_norm_batch`.

    Attributes: q (N, 4) [rad]; branch (N,) int index into :data:`BRANCHES` (-1 if
    not ok); pitch (N,) [rad]; distance (N,) [rad]; ok (N,) bool (False: the target
    is unreachable and its row is NaN).
    """

    q: np.ndarray
    branch: np.ndarray
    pitch: np.ndarray
    distance: np.ndarray
    ok: np.ndarray


@lru_cache(maxsize=64)
def family_for(arm: ArmGeometry) -> ArmFamily:
    """The (cached) closed form of ``arm`` without joint limits: the search of :func:`closest` and the rest."""
    return ArmFamily(arm)


def _closest_many(arm: ArmGeometry, points, seeds, branch_ids) -> FamilyBatch:
    """Search every reachable target; ``seeds`` (N, 4) are joint angles [rad]."""
    n = len(points)
    q, branch = np.full((n, 4), np.nan), np.full(n, -1)
    pitch, distance = np.full(n, np.nan), np.full(n, np.nan)
    ok = workspace_of(arm).shoulder_masks(points)[:, [b // 2 for b in branch_ids]].any(axis=1)
    index = np.nonzero(ok)[0]
    if len(branch_ids) != 4:  # one branch: one target at a time (rare: the CLI's --branch on many rows)
        for i in index:
            found = _search(arm, points[i], wrap_array(seeds[i]).tolist(), branch_ids)
            q[i], branch[i], pitch[i], distance[i] = found.q, BRANCHES.index(found.branch), found.pitch, found.distance
        return FamilyBatch(q, branch, pitch, distance, ok)
    found = family_for(arm).best_many(points[index], wrap_array(seeds[index]))
    miss = np.linalg.norm(arm.fk(found.q) - points[index], axis=1)
    for k in np.flatnonzero(miss > POLISH_TOL * arm.reach):  # at a window end: polished as one target would be
        i = index[k]
        again = _finish(arm, wrap_array(found.q[k]).tolist(), int(found.branch[k]), points[i], wrap_array(seeds[i]))
        found.q[k], found.pitch[k], found.distance[k] = again.q, again.pitch, again.distance
    q[index], branch[index], pitch[index], distance[index] = wrap_array(found.q), found.branch, found.pitch, \
        found.distance
    return FamilyBatch(q, branch, pitch, distance, ok & (branch >= 0))


def _branch_ids(branch) -> tuple[int, ...]:
    if branch is None:
        return tuple(range(4))
    if not isinstance(branch, Branch):
        raise InvalidInput("branch", branch, "must be a rrrr_pin.kinematics.planar.Branch or None")
    return (BRANCHES.index(branch),)


POLISH_TOL = 1e-14
"""Relative FK residual (of the reach) above which a family member is polished by Gauss-Newton."""


def _polish(arm: ArmGeometry, q: np.ndarray, point: np.ndarray) -> np.ndarray:
    """At most three minimum-norm Gauss-Newton steps on the closed-form FK from ``q`` [rad].

    At a window end (straight or folded elbow) the closed form's square root keeps only
    half the digits (an FK error of ~1e-8 m); the steps restore full precision while
    moving q by about as much (the least joint change that does it).
    """
    for _ in range(3):
        residual = point - arm.fk(q)
        if np.linalg.norm(residual) <= POLISH_TOL * arm.reach:
            break
        q = q + np.linalg.lstsq(arm.jacobian(q), residual, rcond=1e-12)[0]
    return wrap_array(q)


def _miss(arm: ArmGeometry, q, point) -> float:
    """FK residual [m] of joint angles ``q`` (4 floats) [rad] at the target ``point`` (3 floats) [m]."""
    x, y, z = fk_point(arm, q)
    return math.sqrt((x - point[0]) ** 2 + (y - point[1]) ** 2 + (z - point[2]) ** 2)


def _finish(arm: ArmGeometry, q, b, point, seed) -> FamilySolution:
    """The solution of joint angles ``q`` (4 floats) [rad], polished at a window end (plain math otherwise)."""
    if _miss(arm, q, point) > POLISH_TOL * arm.reach:
        q = _polish(arm, np.array(q, dtype=float), np.asarray(point)).tolist()
    distance = math.sqrt(sum(difference(a, s) ** 2 for a, s in zip(q, seed, strict=True)))
    _, t2, t3, t4 = arm.planar_angles(q)
    return FamilySolution(np.array(q, dtype=float), BRANCHES[b], wrap(t2 + t3 + t4), distance)


def _search(arm: ArmGeometry, point, seed: list[float], branch_ids) -> FamilySolution:
    """The closed form's search for one target (``seed``: joint angles [rad], each in (-pi, pi]), polished."""
    fam = family_for(arm)
    only = BRANCHES[branch_ids[0]] if len(branch_ids) == 1 else None
    found = fam.best(np.asarray(point, dtype=float), np.asarray(seed, dtype=float), branch=only)
    if found is None:  # no member on that branch: the best of all (the caller sees the branch differ)
        found = fam.best(np.asarray(point, dtype=float), np.asarray(seed, dtype=float))
    q4, branch, _, _ = found
    return _finish(arm, wrap_array(q4).tolist(), BRANCHES.index(branch), point, seed)


def _seed(seed) -> list[float]:
    return [wrap(a) for a in as_point(seed, size=4, what="seed").tolist()]


def closest(target, seed, arm, *, branch: Branch | None = None) -> FamilySolution:
    """The family member nearest ``seed`` (4,) [rad] in ||wrap(q - seed)||, for ``target`` [m].

    ``arm``: an ArmGeometry or the paper's LinkLengths. Searches every branch (or only
    ``branch``) over its whole pitch window, window ends included. Raises
    :class:`~rrrr_pin.errors.Unreachable` outside the workspace.
    """
    arm = arm_of(arm)
    return _search(arm, reachable_xyz(as_xyz(target), arm), _seed(seed), _branch_ids(branch))


def min_norm(target, arm) -> FamilySolution:
    """The family member of least ||q|| [rad] (angles wrapped to (-pi, pi]) for ``target`` [m]."""
    arm = arm_of(arm)
    return _search(arm, reachable_xyz(as_xyz(target), arm), [0.0] * 4, (0, 1, 2, 3))


def closest_batch(targets, seeds, arm, *, branch: Branch | None = None) -> FamilyBatch:
    """Vectorised :func:`closest`: targets (N, 3) [m], seeds (4,) or (N, 4) [rad]."""
    arm = arm_of(arm)
    points = as_points(targets)
    seeds = np.ascontiguousarray(per_target(seeds, len(points), 4, "seeds"))
    return _closest_many(arm, points, seeds, _branch_ids(branch))


def min_norm_batch(targets, arm) -> FamilyBatch:
    """Vectorised :func:`min_norm`: targets (N, 3) [m]."""
    arm = arm_of(arm)
    points = as_points(targets)
    return _closest_many(arm, points, np.zeros((len(points), 4)), tuple(range(4)))
