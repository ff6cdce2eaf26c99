"""Searching the closed-form family: the member nearest a seed, and the least-norm member.

The objective ``f(phi) = ||wrap(q(phi) - seed)||^2`` [rad^2] is searched per branch over
the branch's pitch window, window ends included. The ``*_batch`` path is the vectorised
sweep of :mod:`rrrr_pin.ik.family.sweep` (a fixed grid per window piece, then secant
steps on df/dphi, all targets at once); the targets it is unsure of are swept again on a
denser grid (:data:`DENSE_SAMPLES`) and any still unsure are searched one by one.
:func:`closest` and :func:`min_norm` (one target) run the adaptive scalar ``math`` search
of :mod:`rrrr_pin.ik.family.scalar`, which agrees with it. Re-exported by
:mod:`rrrr_pin.ik.family`, whose branch conventions apply.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...angles import difference, difference_array, wrap, wrap_array
from ...checks import as_point, as_points, as_xyz, per_target
from ...errors import InvalidInput
from ...kinematics.planar import BRANCHES, ArmGeometry, Branch, fk_point
from ...kinematics.workspace import reachable_xyz, workspace_of
from .branches import arm_of, joints, joints_array
from .scalar import closest_scalar
from .sweep import sweep

__all__ = ["FamilySolution", "FamilyBatch", "closest", "min_norm", "closest_batch", "min_norm_batch"]

DENSE_SAMPLES = 64
"""Grid samples per window piece of the second sweep, for the targets the first is unsure of."""


@dataclass(frozen=True)
class FamilySolution:
    """A family member chosen by :func:`closest` or :func:`min_norm`.

    Attributes:
        q: joint angles (4,) [rad], each in (-pi, pi].
        branch: its :class:`Branch`.
        pitch: its pitch q2 + q3 + q4 [rad], in (-pi, pi].
        distance: ||wrap(q - seed)|| [rad] (for :func:`min_norm`, ||q||).

    """

    q: np.ndarray
    branch: Branch
    pitch: float
    distance: float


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


def _closest_many(arm: ArmGeometry, points, seeds, branch_ids) -> FamilyBatch:
    """Search every reachable target; ``seeds`` (N, 4) are joint angles [rad].

    The vectorised sweep answers most targets; those it is unsure of are swept again on a
    denser grid, and any still unsure are searched one by one (the adaptive scalar search).
    """
    n = len(points)
    q, branch = np.full((n, 4), np.nan), np.full(n, -1)
    pitch, distance = np.full(n, np.nan), np.full(n, np.nan)
    ok = workspace_of(arm).shoulder_masks(points)[:, [b // 2 for b in branch_ids]].any(axis=1)
    seeds_t = _planar_seeds(arm, seeds)
    index = np.nonzero(ok)[0]
    t, found, phi, unsure = sweep(arm, points[index], seeds_t[index], branch_ids)
    redo = np.nonzero(unsure)[0]
    if redo.size:
        again = sweep(arm, points[index[redo]], seeds_t[index[redo]], branch_ids, samples=DENSE_SAMPLES)
        t[redo], found[redo], phi[redo] = again[:3]
        in_range = workspace_of(arm).in_range
        for i in redo[again[3]]:
            k = index[i]
            angles, found[i], phi[i], _ = closest_scalar(arm, points[k], seeds_t[k].tolist(), branch_ids, in_range)
            t[i] = angles
    q[index], branch[index], pitch[index] = t, found, wrap_array(phi)
    distance[index] = np.sqrt((difference_array(t, seeds_t[index]) ** 2).sum(axis=1))
    q[index] = joints_array(arm, q[index])
    return FamilyBatch(q, branch, pitch, distance, ok)


def _planar_seeds(arm: ArmGeometry, seeds: np.ndarray) -> np.ndarray:
    """Seeds (N, 4) [rad] as planar angles wrapped to (-pi, pi] (the search's coordinates)."""
    return wrap_array(seeds * np.asarray(arm.signs) + np.asarray(arm.offsets))


def _branch_ids(branch) -> tuple[int, ...]:
    if branch is None:
        return tuple(range(4))
    if not isinstance(branch, Branch):
        raise InvalidInput("branch", branch, "must be a rrrr_pin.kinematics.planar.Branch or None")
    return (BRANCHES.index(branch),)


POLISH_TOL = 1e-14
"""Relative FK residual (of the reach) above which a family member is polished by Gauss-Newton."""
TRUST = 1e-9
"""Relative FK residual above which the scalar search's answer is replaced by the vectorised one's."""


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
    """The scalar search, checked: an answer that misses the target is redone vectorised.

    ``seed``: joint angles [rad], each in (-pi, pi].
    """
    seed_t = [wrap(v) for v in arm.planar_angles(seed)]
    t, b, _, _ = closest_scalar(arm, point, seed_t, branch_ids, workspace_of(arm).in_range)
    q = list(joints(arm, *t))
    if _miss(arm, q, point) > TRUST * arm.reach:
        found = _closest_many(arm, np.array([point], dtype=float), np.array([seed], dtype=float), branch_ids)
        q, b = found.q[0].tolist(), int(found.branch[0])
    return _finish(arm, q, b, point, seed)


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
