"""The ``"smooth"`` pitch policy: one pitch profile optimised over the whole path.

The arm is redundant for a position task: at each target every branch exists on a pitch
window ``B <= |phi - psi| <= A`` (:func:`rrrr_pin.kinematics.planar.windows_array`), and
at the window's ends the elbow is straight or folded, where d q / d phi is unbounded. A
point-by-point choice (min-motion) slides onto those ends and leaves them with a kink.
:func:`smooth_profile` instead minimises, over the whole path,

    sum_i ||wrap(t_i - t_(i-1))||^2 / h_i  +  SINGULARITY_WEIGHT * sum_i w_i / (sin^2 t3_i + SIN_FLOOR^2)

(the joint motion, a discrete integral of |dq/ds|^2 [rad^2/m], plus a penalty near the
straight/folded elbow; ``h_i`` [m] the Cartesian step into point i, ``w_i`` [m] the path
length a point stands for), in two stages:

1. dynamic programming over a grid of :data:`GRID` pitch nodes per shoulder placed across
   each point's window (node k sits at the same fraction of the window at every point, so
   the grid follows the window), four branches, transitions within :data:`BAND` nodes on a
   branch and between branches at the same node (a shoulder switch through the base axis);
   where a window is the whole circle (near the shoulder, whose centre psi = atan2(Z, X) turns
   by up to pi in one stage: by pi on a path through the shoulder point) consecutive grids
   are matched by pitch instead, and the points there start from the stages' pitch;
2. refinement of the pitches by Levenberg-Marquardt on the same cost (the normal equations
   are tridiagonal: one banded solve per iteration), keeping each pitch inside its window.

Everything is vectorised over the points with :func:`~rrrr_pin.kinematics.planar.solve_array`.
The DP runs on stages evenly spaced along the path, their number set by the path's length
alone, so the same path sampled at any number of points takes the same profile (the grid
position is interpolated to the points; a branch switch goes where its joint step is least);
the refinement then runs on the points themselves. Radians, metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..angles import difference_array, wrap_array
from ..kinematics.planar import BRANCHES, ArmGeometry, base_solve_array, windows_array
from .smooth_dp import SIN_FLOOR, SINGULARITY_WEIGHT, dp_profile, full_window, node_pitch, planar_angles, sin2

__all__ = ["STAGES", "STAGE_LENGTH", "MAX_STAGES",
           "SmoothProfile", "smooth_profile"]

STAGES = 256
"""The fewest DP stages (evenly spaced along the path, whatever its number of points)."""
STAGE_LENGTH = 0.01
"""[m] the longest DP stage spacing on a path longer than STAGES * STAGE_LENGTH."""
MAX_STAGES = 4096
"""The most DP stages."""
_ITERATIONS = 40


@dataclass(frozen=True)
class SmoothProfile:
    """The smooth policy's answer for the solved points (M of them).

    Attributes:
        t: (M, 4) planar angles [rad]; branch: (M,) int indices into BRANCHES;
        pitch: (M,) [rad] wrapped; sin_t3: (M,) |sin t3| (0 = straight or folded elbow).

    """

    t: np.ndarray
    branch: np.ndarray
    pitch: np.ndarray
    sin_t3: np.ndarray


def _fill_axis(t1: np.ndarray, fallback: float) -> np.ndarray:
    """Replace the NaN (free t1, a target on the base axis) by the previous finite value (else the next)."""
    bad = np.isnan(t1)
    if not bad.any():
        return t1
    if bad.all():
        return np.full_like(t1, fallback)
    index = np.where(~bad, np.arange(len(t1)), 0)
    np.maximum.accumulate(index, out=index)
    first = int(np.argmax(~bad))
    out = t1[index]
    out[:first] = t1[first]
    return out


def _planes(arm: ArmGeometry, points: np.ndarray, t1_seed: float, shoulder_ok: np.ndarray):
    """Per shoulder (front, back): t1, X, Z, ok, each (M, 2), and the windows psi, A, B (M, 2)."""
    cols = [base_solve_array(arm, points[:, 0], points[:, 1], points[:, 2], back, np.nan) for back in (False, True)]
    t1 = np.stack([_fill_axis(np.asarray(c[0], dtype=float), t1_seed + (math.pi if k else 0.0))
                   for k, c in enumerate(cols)], axis=1)
    X = np.stack([c[1] for c in cols], axis=1)
    Z = np.stack([np.broadcast_to(c[2], X[:, 0].shape) for c in cols], axis=1)
    ok = np.stack([np.broadcast_to(c[3], X[:, 0].shape) for c in cols], axis=1) & shoulder_ok
    psi, A, B = windows_array(arm, X, Z)
    return t1, X, Z, ok, psi, A, B


def _cost(arm, planes_b, phi, sign, h, w, limits=None):
    """Total cost and where each point is valid (in its window; inside ``limits``, t -> bool) at pitches phi."""
    t1, X, Z = planes_b
    t, inside = planar_angles(arm, t1, X, Z, phi, sign)
    inside = inside if limits is None else inside & limits(t)
    d = difference_array(t[1:], t[:-1])
    motion = np.einsum("ij,ij->i", d, d) / h[1:]
    s2 = sin2(arm, X, Z, phi)
    penalty = SINGULARITY_WEIGHT * w / (s2 + SIN_FLOOR ** 2)
    return float(motion.sum() + penalty.sum()), inside


def _refine(arm, planes_b, phi, sign, h, w, limits=None, pinned=False):
    """Stage 2: Levenberg-Marquardt on the pitches (tridiagonal normal equations); ``pinned``: hold the first."""
    from scipy.linalg import solve_banded

    t1, X, Z = planes_b
    m = len(phi)
    total, inside = _cost(arm, planes_b, phi, sign, h, w, limits)
    held = ~inside  # points the profile starts off their window (or its limits) stay put, and so does a pinned start
    held[0] |= pinned
    mu = 1e-3
    for _ in range(_ITERATIONS):
        t, inside, dt = planar_angles(arm, t1, X, Z, phi, sign, derivative=True)
        r = difference_array(t[1:], t[:-1]) / np.sqrt(h[1:, None])  # (m-1, 4) motion residuals
        ja, jb = -dt[:-1] / np.sqrt(h[1:, None]), dt[1:] / np.sqrt(h[1:, None])  # d r_i / d phi_(i-1), phi_i
        s2, ds2 = sin2(arm, X, Z, phi, derivative=True)
        root = np.sqrt(SINGULARITY_WEIGHT * w)
        p = root / np.sqrt(s2 + SIN_FLOOR ** 2)
        jp = -0.5 * root * (s2 + SIN_FLOOR ** 2) ** -1.5 * ds2
        diag = jp * jp
        diag[:-1] += np.einsum("ij,ij->i", ja, ja)
        diag[1:] += np.einsum("ij,ij->i", jb, jb)
        off = np.einsum("ij,ij->i", ja, jb)  # H[i-1, i]
        grad = jp * p
        grad[:-1] += np.einsum("ij,ij->i", ja, r)
        grad[1:] += np.einsum("ij,ij->i", jb, r)
        improved = False
        for _ in range(12):
            band = np.zeros((3, m))
            band[0, 1:], band[1], band[2, :-1] = off, diag * (1.0 + mu) + 1e-12, off
            step = solve_banded((1, 1), band, -grad)
            step = np.where(held, 0.0, np.clip(step, -0.2, 0.2))  # [rad]: at most 0.2 per iteration
            trial = phi + step
            new_total, ok = _cost(arm, planes_b, trial, sign, h, w, limits)
            ok |= held
            if not ok.all():  # a pitch left its window or the limits: keep those points where they were
                trial = np.where(ok, trial, phi)
                new_total, ok = _cost(arm, planes_b, trial, sign, h, w, limits)
                ok |= held
            if ok.all() and new_total < total:
                decrease = total - new_total
                phi, total, mu, improved = trial, new_total, max(mu / 3.0, 1e-9), True
                break
            mu *= 4.0
        if not improved or decrease <= 1e-12 * max(total, 1.0):
            break
    return phi


def _lengths(points: np.ndarray):
    """(h, w): the step into each point and the path length each point stands for [m] (w = 1 for one point)."""
    h = np.zeros(len(points))
    if len(points) > 1:
        h[1:] = np.maximum(np.linalg.norm(np.diff(points, axis=0), axis=1), 1e-12)
    w = np.zeros(len(points))
    w[1:] += 0.5 * h[1:]
    w[:-1] += 0.5 * h[1:]
    return h, (w if len(points) > 1 else np.ones(1))


def _stages(points: np.ndarray, s: np.ndarray) -> np.ndarray:
    """The DP's stage positions [m] along the path (arc lengths ``s`` of the points).

    Evenly spaced and set by the path's length alone, so the same path at any number of
    points gets the same DP.
    """
    count = 1 if s[-1] <= 0.0 else int(min(MAX_STAGES, max(STAGES, math.ceil(s[-1] / STAGE_LENGTH)))) + 1
    return np.linspace(0.0, s[-1], count)


def _at(points: np.ndarray, s: np.ndarray, where: np.ndarray) -> np.ndarray:
    """The polyline ``points`` at the arc lengths ``where`` [m]."""
    return np.stack([np.interp(where, s, points[:, k]) for k in range(3)], axis=1)


def _start_pitch(psi, A, B, u, absolute):
    """A point's pitch [rad] before the refinement.

    At the interpolated window fraction ``u``, or, where its window is full (near the shoulder,
    where the grid turns with psi), the stages' pitch interpolated (``absolute``).
    """
    return np.where(full_window(A, B), absolute, node_pitch(psi, A, B, u))


def _branch_of(arm, planes, s, stage_s, bs, u, absolute):
    """The branch index of each point: its stage's.

    Where the DP switches between two stages, the split (among the points between them)
    with the smallest joint step.
    """
    k = np.clip(np.searchsorted(stage_s, s, side="right") - 1, 0, len(stage_s) - 1)
    bi = bs[k].copy()
    t1, X, Z, _, psi, A, B = planes
    for stage in np.nonzero(bs[1:] != bs[:-1])[0]:
        inside = np.nonzero(k == stage)[0]
        if len(inside) == 0:
            continue
        lo, hi = int(inside[0]), int(inside[-1]) + 1  # the points of the interval; hi takes the new branch
        rows = np.arange(max(lo - 1, 0), min(hi + 1, len(s)))
        cand = []
        for b in (bs[stage], bs[stage + 1]):
            sh = 0 if BRANCHES[b].shoulder == "front" else 1
            phi = _start_pitch(psi[rows, sh], A[rows, sh], B[rows, sh], u[rows], absolute[rows])
            cand.append(planar_angles(arm, t1[rows, sh], X[rows, sh], Z[rows, sh], phi, BRANCHES[b].sign)[0])
        best, split = math.inf, hi
        for p in range(lo, hi + 1):  # points rows < p on the old branch
            cut = int(np.searchsorted(rows, p))
            t = np.concatenate([cand[0][:cut], cand[1][cut:]])
            step = float(np.abs(difference_array(t[1:], t[:-1])).max()) if len(t) > 1 else 0.0
            if step < best:
                best, split = step, p
        bi[lo:split], bi[split:hi] = bs[stage], bs[stage + 1]
    return bi


def smooth_profile(arm: ArmGeometry, points: np.ndarray, *, seed_t, start_branches, workspace,
                   branch=None, limits=None, start_pitch=None) -> SmoothProfile:
    """The smooth profile through the reachable ``points`` (M >= 1, 3) [m] in the arm's base frame.

    ``seed_t`` (4,) are the planar angles [rad] of the guess (t1 for a start on the base
    axis); ``start_branches`` the indices into BRANCHES the first point may take;
    ``branch`` (an index) restricts the whole path to one branch; ``workspace`` is the
    arm's :class:`~rrrr_pin.kinematics.workspace.Workspace`. The DP runs on stages evenly
    spaced along the path (:data:`STAGES` at least, one per :data:`STAGE_LENGTH`, at most
    :data:`MAX_STAGES`); the refinement on the points themselves. ``limits``: planar angles
    (..., 4) [rad] -> bool (...), inside the joint limits (None: none); the DP and the refinement
    keep inside them where they can. ``start_pitch`` [rad]: the first point's pitch, held.
    """
    m = len(points)
    h, w = _lengths(points)
    s = np.cumsum(h)
    planes = _planes(arm, points, float(seed_t[0]), workspace.shoulder_masks(points))
    allowed = np.ones(len(BRANCHES), dtype=bool) if branch is None else np.arange(len(BRANCHES)) == branch
    start = np.zeros(len(BRANCHES), dtype=bool)
    start[list(start_branches)] = True
    start &= allowed
    if not start.any():
        start = allowed.copy()
    stage_s = _stages(points, s)
    stage_points = _at(points, s, stage_s)
    ok = workspace.shoulder_masks(stage_points)
    ok[~ok.any(axis=1)] = True  # a stage off the workspace (a chord across a gap): let the DP through
    hs, ws = _lengths(stage_points)
    stage_planes = _planes(arm, stage_points, float(seed_t[0]), ok)
    bs, us = dp_profile(arm, stage_planes, hs, ws, allowed, start, inside=limits, start_pitch=start_pitch)
    u = np.interp(s, stage_s, np.unwrap(us * 2 * np.pi) / (2 * np.pi)) % 1.0
    col = np.array([0 if BRANCHES[b].shoulder == "front" else 1 for b in bs])
    psi_s, A_s, B_s = (x[np.arange(len(bs)), col] for x in stage_planes[4:])
    absolute = np.interp(s, stage_s, np.unwrap(node_pitch(psi_s, A_s, B_s, us)))
    bi = _branch_of(arm, planes, s, stage_s, bs, u, absolute)
    t1, X, Z, _, psi, A, B = planes
    shoulder = np.array([0 if BRANCHES[b].shoulder == "front" else 1 for b in bi])
    rows = np.arange(m)
    sign = np.array([BRANCHES[b].sign for b in bi])
    planes_b = (t1[rows, shoulder], X[rows, shoulder], Z[rows, shoulder])
    phi = _start_pitch(psi[rows, shoulder], A[rows, shoulder], B[rows, shoulder], u, absolute)
    if start_pitch is not None:
        phi[0] = start_pitch
    if m > 1:
        phi = _refine(arm, planes_b, phi, sign, h, w, limits, pinned=start_pitch is not None)
    t, _ = planar_angles(arm, *planes_b, phi, sign)
    return SmoothProfile(t, bi, wrap_array(phi), np.sqrt(sin2(arm, planes_b[1], planes_b[2], phi)))
