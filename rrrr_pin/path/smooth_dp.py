"""Stage 1 of the ``"smooth"`` pitch policy: the pitch grid and the dynamic programme over it.

:func:`dp_profile` runs over the stages of :mod:`rrrr_pin.path.smooth`: :data:`GRID` pitch nodes per
shoulder placed across each stage's window, four branches, moves of at most :data:`BAND` nodes on a
branch and shoulder switches at the same node; where windows are full, grids matched by pitch
(:func:`grid_rolls`). On an arm with joint limits a node outside them costs :data:`LIMIT_NODE_COST`
and the DP may jump to any node for :data:`LIMIT_JUMP_COST` (where the limits cut the way on), so it
keeps inside wherever a way inside exists. Radians, metres.
"""

from __future__ import annotations

import math

import numpy as np

from ..angles import difference_array
from ..kinematics.planar import BRANCHES, ArmGeometry, solve_array

__all__ = ["GRID", "BAND", "SINGULARITY_WEIGHT", "SIN_FLOOR", "SWITCH_COST", "LIMIT_NODE_COST", "LIMIT_JUMP_COST",
           "START_WEIGHT", "node_pitch", "sin2", "planar_angles", "full_window", "grid_rolls", "dp_profile"]

GRID = 48
"""Pitch nodes per shoulder window in the DP (both window sides together)."""
BAND = 4
"""A DP transition on a branch moves at most this many nodes."""
SINGULARITY_WEIGHT = 0.05
"""[rad^2/m^2] weight of the penalty 1 / (sin^2 t3 + SIN_FLOOR^2) per metre of path."""
SIN_FLOOR = 1e-2
"""Floor of |sin t3| in the penalty (dimensionless): the penalty stays finite at a forced singularity."""
SWITCH_COST = 1e-4
"""[rad^2] added to a DP transition between branches (ties stay on the branch)."""
LIMIT_NODE_COST = 1e8
"""[rad^2] added to a DP node outside the joint limits (an arm with limits): taken only where no way inside exists."""
LIMIT_JUMP_COST = 1e6
"""[rad^2] a DP move to any node of any branch (an arm with limits only: where the limits cut the way on)."""
START_WEIGHT = 1e3
"""[1] weight of the squared pitch distance [rad^2] of the first stage's nodes from a given start pitch."""


def node_pitch(psi, A, B, u):
    """Pitch [rad] at window fraction u in [0, 1): u < 1/2 on the side psi + [B, A], else psi - [A, B]."""
    up = u < 0.5
    v = np.where(up, 2.0 * u, 2.0 * u - 1.0)
    delta = np.where(up, B + (A - B) * v, -A + (A - B) * v)
    return psi + delta


def sin2(arm: ArmGeometry, X, Z, phi, derivative: bool = False):
    """sin^2 t3 at pitch phi (and its d/dphi), from the wrist distance (smooth in phi)."""
    a2, a3, a4 = arm.a2, arm.a3, arm.a4
    hi2, lo2 = (a2 + a3) ** 2, (a2 - a3) ** 2
    c, s = np.cos(phi), np.sin(phi)
    wx, wz = X - a4 * c, Z - a4 * s
    w2 = wx * wx + wz * wz
    k = 1.0 / (2.0 * a2 * a3) ** 2
    u, v = hi2 - w2, w2 - lo2
    value = np.maximum(u * v * k, 0.0)
    if not derivative:
        return value
    return value, k * (u - v) * 2.0 * a4 * (wx * s - wz * c)


def planar_angles(arm, t1, X, Z, phi, sign, derivative=False):
    """Planar angles (..., 4) [rad] at pitch phi; with ``derivative`` also d t / d phi (..., 4)."""
    out = solve_array(arm, X, Z, phi, sign, derivative=derivative)
    t = np.stack(np.broadcast_arrays(t1, out[0], out[1], out[2]), axis=-1)
    if not derivative:
        return t, out[3]
    d2, d3 = np.nan_to_num(out[4], nan=0.0, posinf=0.0, neginf=0.0), np.nan_to_num(out[5], nan=0.0,
                                                                                     posinf=0.0, neginf=0.0)
    d = np.stack([np.zeros_like(d2), d2, d3, 1.0 - d2 - d3], axis=-1)
    return t, out[3], d


def full_window(A, B):
    """Where a pitch window is the whole circle (A = pi, B = 0: near the shoulder): any pitch is valid there."""
    return (A >= math.pi) & (B <= 0.0)


def grid_rolls(psi_to, psi_from, full):
    """Node shifts aligning two full windows' grids by pitch: node k at psi_to meets node k + roll at psi_from.

    A full window's node k sits at pitch psi + 2 pi u_k, and psi = atan2(Z, X) turns by up to pi
    in one step where the path passes (near) the shoulder, d = |(X, Z)| = 0; 0 unless both are full.
    """
    r = np.rint(difference_array(psi_to, psi_from) * (GRID / (2.0 * math.pi))).astype(int)
    return np.where(full, r, 0)


def dp_profile(arm, planes, h, w, allowed, start, *, inside=None, start_pitch=None):
    """The DP of stage 1 over the stages' points: (branch index (S,), window fraction (S,)).

    Between two stages whose windows are both full the grids are aligned by pitch (:func:`grid_rolls`),
    on a branch and across the base axis, so a path through the shoulder point itself keeps its pitch.
    ``allowed``, ``start``: (4,) bool, the branches the path and its first stage may take; ``inside``:
    planar angles (..., 4) [rad] -> bool (...), whether they are inside the joint limits (None: no
    limits); ``start_pitch`` [rad]: the first stage's nodes pay :data:`START_WEIGHT` times their
    squared pitch distance from it.
    """
    t1, X, Z, ok, psi, A, B = planes
    S, G = len(h), GRID
    g = np.arange(G)
    u = (g + 0.5) / G
    nb = len(BRANCHES)
    shoulder = np.array([0 if b.shoulder == "front" else 1 for b in BRANCHES])
    sign = np.array([b.sign for b in BRANCHES])
    phi = node_pitch(psi[:, shoulder, None], A[:, shoulder, None], B[:, shoulder, None], u)  # (S, 4, G)
    t, _ = planar_angles(arm, t1[:, shoulder, None], X[:, shoulder, None], Z[:, shoulder, None], phi,
                   sign[None, :, None])  # (S, 4, G, 4)
    node = SINGULARITY_WEIGHT * w[:, None, None] / (sin2(arm, X[:, shoulder, None], Z[:, shoulder, None], phi)
                                                    + SIN_FLOOR ** 2)
    usable = ok[:, shoulder][:, :, None] & allowed[None, :, None]
    node = np.where(usable, node, np.inf)
    if inside is not None:
        node = node + np.where(inside(t), 0.0, LIMIT_NODE_COST)
    # between branches: the other shoulder with the same sign of sin t3 (the same planar arm; through the
    # base axis)
    mirror = np.array([next(c for c, o in enumerate(BRANCHES) if o.shoulder != b.shoulder and o.sign == b.sign)
                       for b in BRANCHES])
    full = full_window(A, B)
    r_along = grid_rolls(psi[1:, shoulder], psi[:-1, shoulder], full[1:, shoulder] & full[:-1, shoulder])  # (S-1, b)
    r_across = grid_rolls(psi[1:, shoulder], psi[:-1, shoulder[mirror]],
                          full[1:, shoulder] & full[:-1, shoulder[mirror]])
    offsets = np.arange(-BAND, BAND + 1)
    inv_h = 1.0 / h[1:, None, None]
    base = difference_array(t[1:, :, 0, 0], t[:-1, :, 0, 0]) ** 2  # (S-1, b): t1 is the same at every node
    along = np.empty((S - 1, nb, G, len(offsets)))
    rolled = np.nonzero(r_along.any(axis=1))[0]  # the few stages near the shoulder
    for j, o in enumerate(offsets):  # node k fed by node k - o + roll
        d = difference_array(t[1:, :, :, 1:], np.roll(t[:-1, :, :, 1:], o, axis=2))
        if len(rolled):
            src = (g[None, None, :] - o + r_along[rolled, :, None]) % G
            d[rolled] = difference_array(t[rolled + 1, :, :, 1:],
                                         np.take_along_axis(t[rolled, :, :, 1:], src[..., None], axis=2))
        along[..., j] = (np.einsum("sbgj,sbgj->sbg", d, d) + base[:, :, None]) * inv_h
    d = difference_array(t[1:], t[:-1, mirror])  # (S-1, b, G, 4): into b at node k from its mirror's node k
    rolled = np.nonzero(r_across.any(axis=1))[0]
    if len(rolled):  # ... + roll
        src = (g[None, None, :] + r_across[rolled, :, None]) % G
        d[rolled] = difference_array(t[rolled + 1], np.take_along_axis(t[rolled][:, mirror], src[..., None], axis=2))
    across = np.einsum("sbgj,sbgj->sbg", d, d) * inv_h + SWITCH_COST
    fixed = (g[:, None] - offsets[None, :]) % G  # (G, O): the source nodes without a roll
    cost = node[0] + np.where(start[:, None], 0.0, np.inf)
    if start_pitch is not None:
        cost = cost + START_WEIGHT * difference_array(phi[0], start_pitch) ** 2
    back = np.empty((S - 1, nb, G), dtype=np.int16)
    sources = np.zeros(S - 1, dtype=int)  # the node a jump (code len(offsets) + 1) comes from
    rows = np.arange(nb)[:, None, None]
    for i in range(S - 1):
        if r_along[i].any():
            cand = cost[rows, (fixed[None] + r_along[i][:, None, None]) % G] + along[i]  # (b, G, O)
        else:
            cand = cost[:, fixed] + along[i]
        j, best = cand.argmin(axis=2), cand.min(axis=2)
        bx = cost[mirror] if not r_across[i].any() else cost[mirror[:, None], (g[None, :] + r_across[i][:, None]) % G]
        bx = bx + across[i]  # (b, G)
        use = bx < best
        back[i] = np.where(use, len(offsets), j)
        best = np.where(use, bx, best)
        if inside is not None:  # a jump to anywhere, where the limits cut the way on
            sources[i] = int(np.argmin(cost))
            far = cost.flat[sources[i]] + LIMIT_JUMP_COST < best
            back[i] = np.where(far, len(offsets) + 1, back[i])
            best = np.where(far, cost.flat[sources[i]] + LIMIT_JUMP_COST, best)
        cost = best + node[i + 1]
    b, k = np.unravel_index(int(np.argmin(cost)), cost.shape)
    bs, ks = np.empty(S, dtype=int), np.empty(S, dtype=int)
    bs[-1], ks[-1] = b, k
    for i in range(S - 2, -1, -1):
        code = int(back[i, b, k])
        if code < len(offsets):
            k = int((k - offsets[code] + r_along[i, b]) % G)
        elif code > len(offsets):
            b, k = (int(v) for v in np.unravel_index(sources[i], (nb, G)))
        else:
            k = int((k + r_across[i, b]) % G)
            b = int(mirror[b])
        bs[i], ks[i] = b, k
    return bs, u[ks]
