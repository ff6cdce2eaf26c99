"""Vectorised corrected Newton for many targets at once (numpy, no Python loop over targets).

The same damped Newton (Levenberg-Marquardt) step as :mod:`rrrr_pin.ik.newton`,
``dq = J^T (J J^T + lambda I)^-1 e`` with ``lambda = damping |e|^2``, on the closed-form
FK (eq. 1) and Jacobian (eq. 2) of the RRRR arm. Radians and metres. How it is fast:

* The Jacobian is the base yaw ``Rz(q1)`` times a planar one, ``J = Rz(q1) J'`` with
  rows radial ``(0, dr/dq2..4)``, tangential ``(r, 0, 0, 0)`` and vertical
  ``(0, dz/dq2..4)``; so ``J J^T + lambda I = Rz (J' J'^T + lambda I) Rz^T`` and the 3x3
  system splits into a 1x1 (tangential) and a 2x2 (radial, vertical) one, solved in the
  arm plane on the rotated residual ``Rz^T e``. Mathematically the same step as the
  single solver; only the rounding differs (~1e-16).
* The iterate is kept as the absolute link angles ``p = (q1, q2, q2+q3, q2+q3+q4)``, so
  FK needs exactly four (sin, cos) pairs and no addition theorems; they come from
  :func:`rrrr_pin.kinematics.fastmath.sincos_into` (numpy's float64 sin/cos are scalar here).
* Data are stored as rows (struct of arrays), every temporary is preallocated and
  written with ``out=``.
* A fixed number (:data:`CHUNK`) of slots is in flight: when a target converges (or
  reaches ``max_iter``) its answer is recorded and the next target takes its slot, so
  the arrays stay full and no per-iteration compaction is needed; only the last
  :data:`CHUNK` targets finish in a shrinking set.

Each target's result depends only on its own target and seed. Memory is linear in N.
"""

from __future__ import annotations

import math

import numpy as np

from ..checks import as_points, as_vector, check_damping, check_stop
from ..errors import InvalidInput
from ..kinematics.dh import LinkLengths
from ..kinematics.fastmath import sincos_into
from .loops import DEFAULT_MAX_ITER
from .result import IKBatchResult, Status
from .tolerance import DEFAULT_TOL, check_tol_for, effective_tol

__all__ = ["newton_batch", "CHUNK", "BOUND"]

BOUND = 1e6
"""rad: the absolute angles p are clipped to [-BOUND, BOUND] (sin and cos stay exact there)."""

CHUNK = 8192
"""Targets in flight at once: small enough that the per-iteration temporaries stay in cache."""

_TWO_PI_HI = 6.28318530717958623200e00  # 2 pi = hi + lo
_TWO_PI_LO = 2.44929359829470635445e-16


class _Slots:
    """State and preallocated temporaries of ``m`` targets in flight (rows of length m).

    ``state`` (10, m) holds the rows p (4 absolute angles [rad]), goal (tx, ty, tx,
    tz - a1 [m]), the target number and the iteration at which the slot took it.
    """

    def __init__(self, state: np.ndarray):
        m = state.shape[1]
        self.m = m
        self.state = state
        self.p = state[0:4]
        self.goal = state[4:8]
        self.start = state[9]
        self.cs = np.empty((2, 4, m))  # cos / sin of the four absolute angles
        self.scratch = np.empty((4, 4 * m))
        self.t = np.empty((3, 2, m))  # (r, z), a3 (c3, s3) + a4 (c4, s4), a4 (c4, s4)
        self.rot = np.empty((2, 2, m))  # (c1 tx, s1 ty), (c1 ty, s1 tx)
        self.e = np.empty((3, m))  # residual in the arm plane: radial, vertical, tangential
        self.e2 = np.empty((3, m))
        self.den = np.empty(m)
        self.sq = np.empty((3, 2, m))
        self.err2 = np.empty(m)
        self.lam = np.empty(m)
        self.s = np.empty((2, m))
        self.b = np.empty(m)
        self.det = np.empty(m)
        self.tmp = np.empty(m)
        self.cross = np.empty(m)
        self.y = np.empty((2, m))
        self.y2 = np.empty((2, m))
        self.dq = np.empty((3, m))
        self.dq3 = np.empty((3, m))
        # (tx, ty) and (ty, tx) as one (2, 2, m) view of goal rows 0-2.
        g = self.goal
        row, col = g.strides
        self.txy = np.lib.stride_tricks.as_strided(g, shape=(2, 2, m), strides=(row, row, col))

    def residual(self, links: LinkLengths) -> None:
        """FK (eq. 1) at p, the arm-plane residual e and err2 = |e|^2."""
        cs, t, e = self.cs, self.t, self.e
        sincos_into(self.p, cs[1], cs[0], self.scratch, precise=False)
        np.multiply(cs[:, 3], links.a4, out=t[2])
        np.multiply(cs[:, 2], links.a3, out=t[1])
        t[1] += t[2]
        np.multiply(cs[:, 1], links.a2, out=t[0])
        t[0] += t[1]
        np.multiply(cs[:, 0], self.txy, out=self.rot)  # broadcast (c1, s1) over both pairs
        rot = self.rot
        np.add(rot[0, 0], rot[0, 1], out=e[0])
        e[0] -= t[0, 0]  # radial: c1 tx + s1 ty - r
        np.subtract(self.goal[3], t[0, 1], out=e[1])  # vertical: tz - a1 - z
        np.subtract(rot[1, 0], rot[1, 1], out=e[2])  # tangential: c1 ty - s1 tx
        np.multiply(e, e, out=self.e2)
        np.add(self.e2[0], self.e2[1], out=self.err2)
        self.err2 += self.e2[2]

    def step(self, damping: float) -> None:
        """One LM step on p in place (the split 1x1 + 2x2 normal equations).

        With damping > 0 a step is at most 1 / (2 sqrt(damping)) rad long (the LM bound
        sigma / (sigma^2 + lambda) <= 1 / (2 sqrt(lambda)), lambda = damping |e|^2), so p
        stays bounded; only undamped steps are clipped to [-BOUND, BOUND].
        """
        t, sq, s, e, y, y2, dq = self.t, self.sq, self.s, self.e, self.y, self.y2, self.dq
        lam = np.multiply(self.err2, damping, out=self.lam)
        np.multiply(t, t, out=sq)
        np.add(sq[0], sq[1], out=s)
        s += sq[2]  # (sum of dz^2, sum of dr^2)
        s += lam  # (d, a): the 2x2 is [[a, -b], [-b, d]]
        # Tangential: y_t = e_t / (r^2 + lam); dq1 = r y_t.
        den = np.add(sq[0, 0], lam, out=self.den)
        np.maximum(den, 1e-300, out=den)
        np.divide(e[2], den, out=den)
        den *= t[0, 0]
        self.p[0] += den
        # det = (|dz|^2 + lam)(|dr|^2 + lam) - (dr.dz)^2, without the cancellation of that
        # difference (it loses all digits where dr || dz, a straight or folded arm): by
        # Lagrange's identity |dz|^2 |dr|^2 - (dr.dz)^2 = sum_{i<j} (dz_i dr_j - dz_j dr_i)^2, so
        # det = that sum + lam (s0 + s1 - lam), with s = (|dz|^2 + lam, |dr|^2 + lam).
        det = np.add(s[0], s[1], out=self.det)
        det -= lam
        det *= lam
        cross, tmp = self.cross, self.tmp
        for i, j in ((0, 1), (0, 2), (1, 2)):
            np.multiply(t[i, 0], t[j, 1], out=cross)
            cross -= np.multiply(t[j, 0], t[i, 1], out=tmp)
            cross *= cross
            det += cross
        b = np.multiply(t[:, 0], t[:, 1], out=sq[:, 0])
        b = np.add(b[0], b[1], out=self.b)
        b += sq[2, 0]  # b = -(dr . dz)
        np.maximum(det, 1e-300, out=det)
        np.divide(1.0, det, out=det)
        e2 = e[:2]  # (radial, vertical)
        np.multiply(s, e2, out=y)
        np.multiply(b, e2[::-1], out=y2)
        y += y2
        y *= det  # (y_radial, y_vertical)
        # dq2..4 = dz y_vertical - (-dr) y_radial; p accumulates them.
        np.multiply(t[:, 0], y[1], out=dq)
        np.multiply(t[:, 1], y[0], out=self.dq3)
        dq -= self.dq3
        dq[1] += dq[0]
        dq[2] += dq[1]
        self.p[1:] += dq
        if damping == 0.0:  # a near-singular Gauss-Newton step could run off to inf
            np.clip(self.p, -BOUND, BOUND, out=self.p)


_ROWS = 10  # rows of the slot state (see _Slots)
_OUT_ROWS = 6  # rows of the result: p (4), |e| [m], iterations


def _run(new: np.ndarray, links, tol, max_iter, damping) -> np.ndarray:
    """Stream all targets through CHUNK slots; returns the (6, N) result rows.

    ``new`` (10, N) holds every target's initial slot state (see :class:`_Slots`).
    """
    n = new.shape[1]
    m = min(CHUNK, n)
    out = np.empty((_OUT_ROWS, n))
    out_flat = out.reshape(-1)
    out_rows = (np.arange(_OUT_ROWS) * n)[:, None]
    slots = _Slots(new[:, :m].copy())
    state_rows = (np.arange(_ROWS) * m)[:, None]
    queued = m  # next target to enter
    tol2 = tol * tol
    it = 0
    while True:
        slots.residual(links)
        done = slots.err2 < tol2
        if it >= max_iter:
            done |= slots.start <= it - max_iter
        if not done.any():
            slots.step(damping)
            it += 1
            continue
        where = np.flatnonzero(done)
        k = len(where)
        got = slots.state.take(where, axis=1)
        record = np.empty((_OUT_ROWS, k))
        record[:4] = got[:4]
        np.sqrt(slots.err2.take(where), out=record[4])
        np.subtract(it, got[9], out=record[5])
        out_flat[got[8].astype(np.intp) + out_rows] = record
        fresh = min(k, n - queued)
        if fresh < k:  # the queue is empty: the set shrinks
            keep = ~done
            keep[where[:fresh]] = True
            if not keep.any():
                return out
        slots.step(damping)  # the finished slots' steps are overwritten now
        if fresh:
            block = new[:, queued : queued + fresh]
            block[9] = it + 1
            slots.state.reshape(-1)[where[:fresh] + state_rows] = block
            queued += fresh
        if fresh < k:
            slots = _Slots(slots.state.compress(keep, axis=1))
            state_rows = (np.arange(_ROWS) * slots.m)[:, None]
        it += 1


def _wrap(q: np.ndarray) -> None:
    """Wrap angles [rad] in place to (-pi, pi]: q - 2 pi rint(q / 2 pi), in cache-sized blocks.

    The package's one convention (:mod:`rrrr_pin.angles`), computed without trigonometry for speed.
    """
    flat = q.reshape(-1)
    k = np.empty(min(len(flat), 1 << 15))
    for lo in range(0, len(flat), len(k)):
        part = flat[lo : lo + len(k)]
        kk = k[: len(part)]
        np.multiply(part, 1.0 / (2.0 * math.pi), out=kk)
        np.rint(kk, out=kk)
        part -= kk * _TWO_PI_HI
        part -= kk * _TWO_PI_LO
        np.clip(part, -math.pi, math.pi, out=part)
        part[part == -math.pi] = math.pi


def newton_batch(
    targets,
    seeds,
    links: LinkLengths,
    *,
    tol: float | None = None,
    max_iter: int = DEFAULT_MAX_ITER,
    damping: float = 0.1,
) -> IKBatchResult:
    """Solve N position-IK problems of the RRRR arm at once.

    Args:
        targets: (N, 3) target positions [m].
        seeds: (N, 4) seeds [rad], or one (4,) seed for all.
        links: the arm's link lengths [m] (a LinkLengths or four numbers).
        tol: per-target residual tolerance [m]; None (default): scaled with the arm as the
            single solver's (:func:`rrrr_pin.ik.newton.default_tol` of a1 + a2 + a3 + a4:
            1e-10 m for the paper's arm), never below a few ulp of that size, refused above it.
        max_iter: iteration cap per target.
        damping: LM damping, lambda = damping * |e|^2 (as :func:`rrrr_pin.ik.newton.newton`).

    Returns:
        An :class:`IKBatchResult`: q (N, 4) wrapped to [-pi, pi] [rad], status
        ``CONVERGED`` (residual below ``tol``) or ``MAX_ITER`` per row, iterations,
        residual [m]; branch -1 and pitch NaN (not identified); no row errors.
    """
    if not isinstance(links, LinkLengths):
        links = LinkLengths.from_sequence(links)  # InvalidLinkLengths for None, a robot, ...
    targets = as_points(targets)  # (N, 3) only: a (2, 2, 3) stack is refused, not flattened
    n = len(targets)
    seeds = as_vector(seeds, size=4, what="seeds")
    if seeds.shape not in ((4,), (n, 4)):
        raise InvalidInput("seeds", seeds.shape, f"must be (4,) or ({n}, 4)")
    check_stop(DEFAULT_TOL if tol is None else tol, max_iter, unit="m")
    damping = check_damping(damping)
    size = links.a1 + links.reach  # the single solver's arm_size of the RRRR model
    check_tol_for(tol, size)
    tol = effective_tol(None if tol is None else float(tol), size)
    if n == 0:
        return _result(np.empty((0, 4)), np.empty(0), np.empty(0, np.int64), tol)
    try:
        return _solve_batch(targets, seeds, links, n, tol, max_iter, damping)
    except MemoryError:
        raise InvalidInput("targets", f"<{n} targets>", f"need about {n * (_ROWS + _OUT_ROWS + 8) * 8 / 2**30:.3g} "
                           "GiB of memory: solve them in smaller parts") from None


def _solve_batch(targets, seeds, links, n, tol, max_iter, damping) -> IKBatchResult:
    new = np.empty((_ROWS, n))
    seeds = seeds.reshape(-1, 4)
    new[0:2] = seeds[:, 0:2].T  # absolute angles (q1, q2, q2+q3, q2+q3+q4)
    np.add(seeds[:, 1:2].T, seeds[:, 2:3].T, out=new[2:3])
    np.add(new[2:3], seeds[:, 3:4].T, out=new[3:4])
    new[4:6] = targets[:, 0:2].T
    new[6] = targets[:, 0]
    np.subtract(targets[:, 2], links.a1, out=new[7])
    new[8] = np.arange(n, dtype=np.float64)
    new[9] = 0.0  # start iteration (the first CHUNK start at 0; the others are set on entry)
    seed_p = new[:4, :1] if len(seeds) == 1 else new[:4]
    if seed_p.max() > BOUND or seed_p.min() < -BOUND:  # keep the FK's sin/cos accurate: wrap huge seeds
        _wrap(new[:4])
    with np.errstate(all="ignore"):  # a diverging target may overflow; it ends unconverged
        out = _run(new, links, tol, int(max_iter), float(damping))
    del new
    p = out[:4]
    p[3] -= p[2]  # back to joint angles
    p[2] -= p[1]
    _wrap(p)
    q = p.T  # (N, 4), column-major: a C-order copy would cost a pass over 32 MB per million
    error = out[4].copy()
    iterations = out[5].astype(np.int64)
    return _result(q, error, iterations, tol)


def _result(q: np.ndarray, error: np.ndarray, iterations: np.ndarray, tol: float) -> IKBatchResult:
    n = len(error)
    status = np.empty(n, dtype=object)
    status.fill(Status.MAX_ITER)  # not np.full: it would store the member as a plain str
    status[error < tol] = Status.CONVERGED
    return IKBatchResult(q=q, status=status, iterations=iterations, residual=error,
                         branch=np.full(n, -1, dtype=np.int64), pitch=np.full(n, math.nan), errors=(None,) * n)
