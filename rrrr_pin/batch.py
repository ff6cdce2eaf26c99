"""Vectorised corrected Newton for many targets at once (numpy, no Python loop over targets).

The same damped Newton (Levenberg-Marquardt) step as :mod:`rrrr_pin.newton`, on the
closed-form FK (eq. 1) and Jacobian (eq. 2) of the RRRR arm evaluated for all active
targets in one go; each target stops on its own residual, and the converged ones
leave the active set (so late iterations cost only what is left). Memory grows
linearly in N. Radians and metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .dh import LinkLengths, as_vector
from .errors import InvalidInput
from .newton import DEFAULT_MAX_ITER, DEFAULT_TOL

__all__ = ["BatchNewtonResult", "newton_batch"]


@dataclass(frozen=True)
class BatchNewtonResult:
    """Per-target outcome of :func:`newton_batch` (arrays of length N).

    Attributes:
        q: (N, 4) answers, wrapped to (-pi, pi] [rad].
        converged: (N,) residual below tol.
        iterations: (N,) Newton steps each target took.
        position_error: (N,) |FK(q) - target| [m] (eq. 1).
    """

    q: np.ndarray
    converged: np.ndarray
    iterations: np.ndarray
    position_error: np.ndarray


def _fk_jac(q: np.ndarray, links: LinkLengths):
    """Eq. 1 and the 3x4 entries of eq. 2 for (n, 4) angles [rad], as column arrays."""
    a2, a3, a4 = links.a2, links.a3, links.a4
    c = np.cos(q)
    s = np.sin(q)
    c1, s1 = c[:, 0], s[:, 0]
    c2, s2 = c[:, 1], s[:, 1]
    # Angle sums by the addition theorems: 4 sin/cos pairs instead of 8.
    c23 = c2 * c[:, 2] - s2 * s[:, 2]
    s23 = s2 * c[:, 2] + c2 * s[:, 2]
    c234 = c23 * c[:, 3] - s23 * s[:, 3]
    s234 = s23 * c[:, 3] + c23 * s[:, 3]
    t4c, t4s = a4 * c234, a4 * s234
    t3c, t3s = a3 * c23 + t4c, a3 * s23 + t4s
    r = a2 * c2 + t3c
    z = a2 * s2 + t3s
    x = c1 * r
    y = s1 * r
    # dr/dq2..4 = -(a2 s2 + t3s), -t3s, -t4s ; dz/dq2..4 = r, t3c, t4c
    dr = (-z, -t3s, -t4s)
    dz = (r, t3c, t4c)
    return x, y, z + links.a1, c1, s1, dr, dz


def _newton_chunk(q, targets, links, tol, max_iter, damping):
    """Solve one chunk in place; returns (q, iterations, error)."""
    n = len(targets)
    iterations = np.zeros(n, dtype=np.int64)
    error = np.full(n, np.inf)
    active = np.arange(n)
    qa, ta = q, targets
    tol2 = tol * tol
    for it in range(max_iter + 1):
        x, y, z, c1, s1, dr, dz = _fk_jac(qa, links)
        ex = ta[:, 0] - x
        ey = ta[:, 1] - y
        ez = ta[:, 2] - z
        err2 = ex * ex + ey * ey + ez * ez
        done = err2 < tol2
        if it == max_iter:
            done[:] = True
        if done.any():
            idx = active[done]
            q[idx] = qa[done]
            error[idx] = np.sqrt(err2[done])
            iterations[idx] = it
            keep = ~done
            if not keep.any():
                break
            active, qa, ta = active[keep], qa[keep], ta[keep]
            ex, ey, ez, err2, c1, s1 = ex[keep], ey[keep], ez[keep], err2[keep], c1[keep], s1[keep]
            x, y = x[keep], y[keep]
            dr = tuple(v[keep] for v in dr)
            dz = tuple(v[keep] for v in dz)
        _step(qa, x, y, c1, s1, dr, dz, ex, ey, ez, damping * err2)
        np.clip(qa, -BOUND, BOUND, out=qa)  # a near-singular step cannot run off to inf
    return q, iterations, error


def _step(qa, x, y, c1, s1, dr, dz, ex, ey, ez, lam):
    """One LM step in place: dq = J^T (J J^T + lam I)^-1 e, the 3x3 solved by its adjugate."""
    # J rows: jx = (-y, c1 dr2, c1 dr3, c1 dr4), jy = (x, s1 dr...), jz = (0, dz2, dz3, dz4)
    sdr2 = dr[0] * dr[0] + dr[1] * dr[1] + dr[2] * dr[2]
    sdz2 = dz[0] * dz[0] + dz[1] * dz[1] + dz[2] * dz[2]
    sdrdz = dr[0] * dz[0] + dr[1] * dz[1] + dr[2] * dz[2]
    a00 = y * y + c1 * c1 * sdr2 + lam
    a11 = x * x + s1 * s1 * sdr2 + lam
    a01 = c1 * s1 * sdr2 - x * y
    a02 = c1 * sdrdz
    a12 = s1 * sdrdz
    a22 = sdz2 + lam
    c00 = a11 * a22 - a12 * a12
    c01 = a02 * a12 - a01 * a22
    c02 = a01 * a12 - a02 * a11
    c11 = a00 * a22 - a02 * a02
    c12 = a01 * a02 - a00 * a12
    c22 = a00 * a11 - a01 * a01
    det = a00 * c00 + a01 * c01 + a02 * c02
    inv = 1.0 / np.maximum(det, 1e-300)
    y0 = (c00 * ex + c01 * ey + c02 * ez) * inv
    y1 = (c01 * ex + c11 * ey + c12 * ez) * inv
    y2 = (c02 * ex + c12 * ey + c22 * ez) * inv
    qa[:, 0] += x * y1 - y * y0
    common = c1 * y0 + s1 * y1
    qa[:, 1] += common * dr[0] + dz[0] * y2
    qa[:, 2] += common * dr[1] + dz[1] * y2
    qa[:, 3] += common * dr[2] + dz[2] * y2


BOUND = 1e6
"""rad: iterates are clipped to [-BOUND, BOUND] (cos and sin stay exact enough there)."""

CHUNK = 4096
"""Targets per chunk: small enough that a chunk's temporaries stay in the CPU cache."""


def newton_batch(
    targets,
    seeds,
    links: LinkLengths,
    *,
    tol: float = DEFAULT_TOL,
    max_iter: int = DEFAULT_MAX_ITER,
    damping: float = 0.1,
) -> BatchNewtonResult:
    """Solve N position-IK problems of the RRRR arm at once.

    Args:
        targets: (N, 3) target positions [m].
        seeds: (N, 4) seeds [rad], or one (4,) seed for all.
        links: the arm's link lengths [m].
        tol: per-target residual tolerance [m].
        max_iter: iteration cap per target.
        damping: LM damping, lambda = damping * |e|^2 (as :func:`rrrr_pin.newton.newton`).
    """
    targets = as_vector(targets, size=3, what="targets").reshape(-1, 3)
    n = len(targets)
    seeds = as_vector(seeds, size=4, what="seeds")
    q = np.broadcast_to(seeds, (n, 4)).astype(float, copy=True) if seeds.ndim == 1 else seeds.astype(float, copy=True)
    if q.shape != (n, 4):
        raise InvalidInput("seeds", seeds.shape, f"must be (4,) or ({n}, 4)")
    if not (math.isfinite(tol) and tol > 0):
        raise InvalidInput("tolerance", tol, "must be a finite number > 0 m")
    if isinstance(max_iter, bool) or not isinstance(max_iter, (int, np.integer)) or max_iter <= 0:
        raise InvalidInput("iteration cap", max_iter, "must be a whole number > 0")
    iterations = np.empty(n, dtype=np.int64)
    error = np.empty(n)
    for lo in range(0, n, CHUNK):
        hi = min(lo + CHUNK, n)
        _, iterations[lo:hi], error[lo:hi] = _newton_chunk(q[lo:hi], targets[lo:hi], links, tol, max_iter, damping)
    q = np.arctan2(np.sin(q), np.cos(q))
    return BatchNewtonResult(q=q, converged=error < tol, iterations=iterations, position_error=error)
