"""The closed form of one arm of the class as one object: its members, its in-limit pitch set, its best member.

:class:`ArmFamily` is an immutable description of a base-yaw + three-parallel-pitch arm
(the paper's arm included): the planar geometry with its joint zeros and signs
(:class:`~rrrr_pin.kinematics.planar.ArmGeometry`), the base frame in the world, the joint
limits of its four joints and where those joints sit in the robot's ``q``. Its operations:

* :meth:`ArmFamily.members` - the members at one pitch, inside the limits;
* :meth:`ArmFamily.intervals` - the in-limit pitch set of each branch, **computed**: on a
  branch every joint angle is a smooth function of the pitch ``phi``, and the pitches
  where joint j meets a limit L are closed-form: joint 3 (``t3 = T``) fixes the wrist
  distance, so ``cos(phi - psi)`` follows; joint 2 (``t2 = T``) fixes the elbow, so the
  wrist is on the intersection of two circles (about the elbow, radius a3; about the
  target, radius a4); joint 4 (``t4 = T``) makes links 3 and 4 one rigid link, a 2R
  problem whose elbow is again a circle-circle intersection. Those pitches, the windows'
  ends (straight and folded elbow) and the wrap points cut the circle into pieces on
  which each branch is wholly inside or wholly outside the limits; one evaluation inside
  each piece decides it;
* :meth:`ArmFamily.best` / :meth:`ArmFamily.best_many` - the member of least distance to a
  seed (``||q - seed||``, plain: a real joint does not pass through its limits; the seed 0
  gives the least-norm member), searched only inside that set: samples on every in-limit
  piece, then the best one refined by safeguarded regula falsi (Illinois) on the
  objective's pitch derivative, from the kernel's dt/dphi. The seed's own pitch is always
  a sample, so a seed that is itself an answer is returned as it is.

One vectorised stage (:func:`_stage`) serves one target and many; the refinement has a
scalar twin (:func:`_refine_scalar`, for one target) and an array twin
(:func:`_refine_array`, for many), tested equal. Radians and metres; targets in the arm's
base frame unless a method says "world". Inputs are trusted here (checked once by callers).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..angles import TAU, wrap
from .planar import (
    BRANCHES,
    ArmGeometry,
    Branch,
    base_solve,
    base_solve_array,
    solve_both_array,
    solve_pair,
    windows_array,
)

__all__ = ["ArmFamily", "Member", "SearchResult", "LIMIT_SLACK"]

LIMIT_SLACK = 1e-9
"""rad: a joint this far past its limit still counts as inside (a joint exactly on its limit is inside)."""
_GRID = 12
"""Fixed cuts over the circle of pitches (besides the computed ones): the samples' spacing is at most 2 pi / 36."""
_PER_PIECE = 3
"""Samples per piece between consecutive cuts (its start and two inner points)."""
_EDGE = 1e-12
"""rad: slack on the pitch windows' ends when telling a sample inside a window."""
# (shoulder, elbow index) -> index in BRANCHES; elbow index 0 is the elbow of sin(t3) < 0.
_SLOT = ((0, 1), (3, 2))
_TRIES = 4
"""Local minima of the samples refined per target (the best first)."""
_WORTH = 1.25
"""A further local minimum is refined when its sampled objective is within this factor of the best refined one."""


@dataclass(frozen=True)
class Member:
    """One member of an arm's family: the robot's q (nq,) [rad], its branch, pitch [rad] and distance [rad].

    ``distance`` is ``||q4 - seed4||`` over the arm's four joints [rad] (the search's metric);
    ``details`` carries extra facts (e.g. how far a polish moved it), or None.
    """

    q: np.ndarray
    branch: Branch
    pitch: float
    distance: float
    details: dict | None = None


@dataclass(frozen=True)
class SearchResult:
    """:meth:`ArmFamily.best_many`'s answer: q4 (N, 4) [rad], branch index (N,) (-1: none), pitch (N,), distance."""

    q: np.ndarray
    branch: np.ndarray
    pitch: np.ndarray
    distance: np.ndarray


def _circle_hits(cx, cz, r1, px, pz, r2):
    """The two intersections of circle (c, r1) with circle (p, r2) (arrays): (x1, z1, x2, z2, ok)."""
    dx, dz = px - cx, pz - cz
    d2 = dx * dx + dz * dz
    with np.errstate(divide="ignore", invalid="ignore"):
        a = (r1 * r1 - r2 * r2 + d2) / (2.0 * d2)
        h2 = r1 * r1 / d2 - a * a
        ok = (d2 > 0.0) & (h2 >= -1e-15)
        h = np.sqrt(np.maximum(h2, 0.0))
    mx, mz = cx + a * dx, cz + a * dz
    return mx - h * dz, mz + h * dx, mx + h * dz, mz - h * dx, ok


@dataclass(frozen=True, eq=False)
class ArmFamily:
    """The closed form of one arm: geometry, base frame, joint limits and where its joints are in ``q``.

    Attributes:
        geometry: the planar geometry in the base frame, with the joint zeros and signs.
        rotation: world <- base rotation (3, 3); origin: the base frame's origin [m].
        lower, upper: the four joints' limits (4,) [rad] (+-inf: none).
        q_index: where the four joints are in the robot's q.
        neutral: the robot's q (nq,) [rad] that the other joints keep (held at neutral).

    """

    geometry: ArmGeometry
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    origin: np.ndarray = field(default_factory=lambda: np.zeros(3))
    lower: np.ndarray = field(default_factory=lambda: np.full(4, -np.inf))
    upper: np.ndarray = field(default_factory=lambda: np.full(4, np.inf))
    q_index: tuple[int, ...] = (0, 1, 2, 3)
    neutral: np.ndarray = field(default_factory=lambda: np.zeros(4))
    _cuts: tuple = field(init=False, repr=False)
    _limits: tuple = field(init=False, repr=False)

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        for name in ("rotation", "origin", "lower", "upper", "neutral"):
            value = np.array(getattr(self, name), dtype=float)
            value.flags.writeable = False
            set_(self, name, value)
        g = self.geometry
        limits, cuts = [], []
        for j in range(4):
            lo, hi = float(self.lower[j]), float(self.upper[j])
            bounded = hi - lo < TAU - 1e-12
            limits.append((bounded, lo, hi))
            values = (lo, hi) if bounded else tuple(v for v in (math.pi, lo, hi) if math.isfinite(v))
            cuts.append(tuple(g.signs[j] * v + g.offsets[j] for v in dict.fromkeys(values)))
        set_(self, "_limits", tuple(limits))
        set_(self, "_cuts", tuple(cuts))

    # ------------------------------------------------------------------------- frames and joints

    def without_limits(self) -> ArmFamily:
        """The same arm with no joint limits."""
        return ArmFamily(self.geometry, self.rotation, self.origin, np.full(4, -np.inf), np.full(4, np.inf),
                         self.q_index, self.neutral)

    @property
    def has_limits(self) -> bool:
        """Whether any of the four joints has a limit narrower than a turn."""
        return any(bounded for bounded, _, _ in self._limits)

    def to_base(self, point) -> np.ndarray:
        """World point(s) (..., 3) [m] in the base frame."""
        return (np.asarray(point, dtype=float) - self.origin) @ self.rotation

    def to_world(self, point) -> np.ndarray:
        """Base-frame point(s) (..., 3) [m] in the world."""
        return np.asarray(point, dtype=float) @ self.rotation.T + self.origin

    def robot_q(self, q4) -> np.ndarray:
        """The robot's q (nq,) [rad] for the four joint angles ``q4`` [rad] (the other joints at neutral)."""
        q = self.neutral.copy()
        q[list(self.q_index)] = q4
        return q

    def arm_q(self, q) -> np.ndarray:
        """The four arm joints (4,) [rad] of a robot configuration ``q`` (nq,) [rad] (or of (..., nq))."""
        return np.asarray(q, dtype=float)[..., list(self.q_index)]

    def within_limits(self, q4, *, slack: float = LIMIT_SLACK) -> np.ndarray:
        """Whether four-joint angles (..., 4) [rad] are inside the limits."""
        q4 = np.asarray(q4, dtype=float)
        return np.all((q4 >= self.lower - slack) & (q4 <= self.upper + slack), axis=-1)

    def _rep(self, j: int, q: float):
        """Joint j's angle ``q`` [rad] moved by whole turns into its limits: (value, inside); q itself where it is."""
        bounded, lo, hi = self._limits[j]
        if bounded:
            r = q - TAU * math.floor((q - lo + LIMIT_SLACK) / TAU)
            return r, r <= hi + LIMIT_SLACK
        r = q - TAU * math.floor((q + math.pi) / TAU)
        if r < lo - LIMIT_SLACK:
            r += TAU
        elif r > hi + LIMIT_SLACK:
            r -= TAU
        return r, lo - LIMIT_SLACK <= r <= hi + LIMIT_SLACK

    def _rep_array(self, j: int, q):
        """:meth:`_rep` for arrays (the same arithmetic)."""
        bounded, lo, hi = self._limits[j]
        if bounded:
            r = q - TAU * np.floor((q - lo + LIMIT_SLACK) / TAU)
            return r, r <= hi + LIMIT_SLACK
        r = q - TAU * np.floor((q + math.pi) / TAU)
        if lo > -math.pi:
            r = np.where(r < lo - LIMIT_SLACK, r + TAU, r)
        if hi < math.pi:
            r = np.where(r > hi + LIMIT_SLACK, r - TAU, r)
        return r, (r >= lo - LIMIT_SLACK) & (r <= hi + LIMIT_SLACK)

    def _seed_t1(self, seed4) -> float:
        g = self.geometry
        return wrap(g.signs[0] * float(seed4[0]) + g.offsets[0])

    # ------------------------------------------------------------------------- members at a pitch

    def members(self, point, phi: float, *, seed4=None) -> dict[Branch, np.ndarray]:
        """Branch -> q4 (4,) [rad] of every member at pitch ``phi`` [rad] inside the limits (base-frame point [m]).

        ``seed4`` (4,) [rad] gives the base angle where it is free (a target on the base axis).
        """
        g = self.geometry
        seed4 = np.zeros(4) if seed4 is None else seed4
        out = {}
        for s in (0, 1):
            plane = base_solve(g, float(point[0]), float(point[1]), float(point[2]), s == 1, self._seed_t1(seed4))
            if plane is None:
                continue
            t1, X, Z = plane
            r1, in1 = self._rep(0, g.signs[0] * (t1 - g.offsets[0]))
            inside, minus, plus, _ = solve_pair(g, X, Z, phi)
            if not (in1 and inside):
                continue
            for e, (t2, t3, t4, _, _) in enumerate((minus, plus)):
                q, ok = [r1], True
                for j, t in ((1, t2), (2, t3), (3, t4)):
                    r, inj = self._rep(j, g.signs[j] * (t - g.offsets[j]))
                    ok &= bool(inj)
                    q.append(r)
                if ok:
                    out[BRANCHES[_SLOT[s][e]]] = np.array(q)
        return {b: out[b] for b in BRANCHES if b in out}

    # ------------------------------------------------------------------------- the in-limit set

    def intervals(self, point, *, seed4=None) -> dict[Branch, list[tuple[float, float]]]:
        """Branch -> its in-limit pitch intervals ``[(start, end), ...]`` [rad] for a base-frame point [m].

        ``start`` is in [-pi, pi) ... any real; ``end >= start``; an interval may run past pi (the
        pitch is an angle). Every pitch strictly inside an interval gives an in-limit member;
        no pitch outside one does (the ends are the limits, the windows' ends and, for the
        full circle, +-pi themselves).
        """
        seeds = np.zeros((1, 4)) if seed4 is None else np.asarray(seed4, dtype=float).reshape(1, 4)
        st = _stage(self, np.asarray(point, dtype=float).reshape(1, 3), seeds)
        out = {}
        for s in (0, 1):
            u, cuts = st.u[s, 0], st.cuts[s, 0]
            for e in (0, 1):
                spans: list[tuple[float, float]] = []
                for i in np.flatnonzero(st.piece_in[e, s, 0]):
                    a, b = float(cuts[i]), float(cuts[i + 1])
                    if spans and spans[-1][1] == a:
                        spans[-1] = (spans[-1][0], b)
                    else:
                        spans.append((a, b))
                if len(spans) > 1 and spans[0][0] == -math.pi and spans[-1][1] == math.pi:
                    spans[0] = (spans[-1][0], spans[0][1] + TAU)  # one interval through u = +-pi
                    spans.pop()
                psi = float(st.psi[s, 0])
                if spans:
                    out[BRANCHES[_SLOT[s][e]]] = [(a + psi, b + psi) for a, b in spans]
            del u
        return {b: out[b] for b in BRANCHES if b in out}

    # ------------------------------------------------------------------------- the best member

    def best(self, point, seed4, *, branch: Branch | None = None):
        """The in-limit member nearest ``seed4`` (4,) [rad] for a base-frame ``point`` [m], or None.

        Returns ``(q4 (4,) [rad], Branch, pitch [rad] in (-pi, pi], distance [rad])``; with
        ``branch``, that branch's best member only. None when no member is inside the limits.
        """
        seed4 = np.asarray(seed4, dtype=float)
        st = _stage(self, np.asarray(point, dtype=float).reshape(1, 3), seed4.reshape(1, 4))
        f = st.f[:, :, 0]  # (2 elbows, 2 shoulders, S)
        if branch is not None:
            b = BRANCHES.index(branch)
            s, e = (0, 0 if b == 0 else 1) if b < 2 else (1, 1 if b == 2 else 0)
            keep = np.full(f.shape, np.inf)
            keep[e, s] = f[e, s]
            f = keep
        order = _local_minima(f)[:_TRIES]
        if not order:
            return None
        e, sh, k = (np.array(v) for v in zip(*order))
        lo, hi = _bracket(st, e, sh, np.zeros(len(order), dtype=int), k)
        seed = seed4.tolist()
        best = None
        for i, (ei, si, ki) in enumerate(order):
            if best is not None and f[ei, si, ki] > _WORTH * best[0] + 1e-6:
                break
            found = _refine_scalar(self, st, ei, si, ki, float(lo[i]), float(hi[i]), seed)
            if best is None or found[0] < best[0]:
                best = found
        value, q4, b, phi = best
        return np.array(q4), BRANCHES[b], wrap(phi), math.sqrt(value)

    def best_many(self, points, seeds) -> SearchResult:
        """:meth:`best` for many base-frame points (N, 3) [m] and seeds (N, 4) [rad], vectorised."""
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        seeds = np.broadcast_to(np.asarray(seeds, dtype=float), (len(points), 4))
        n = len(points)
        q = np.full((n, 4), np.nan)
        branch = np.full(n, -1)
        pitch = np.full(n, np.nan)
        dist = np.full(n, np.inf)
        for start in range(0, n, 4096):
            sl = slice(start, min(start + 4096, n))
            st = _stage(self, points[sl], seeds[sl])
            f = st.f  # (2, 2, N, S)
            m, width = f.shape[2], f.shape[-1]
            flat = np.moveaxis(_minima_only(f), 2, 0).reshape(m, -1)
            ranks = np.argsort(flat, axis=1, kind="stable")[:, :_TRIES]
            rows = np.arange(m)
            found = np.isfinite(flat[rows, ranks[:, 0]])
            val = np.full(m, np.inf)
            qq = np.full((m, 4), np.nan)
            phi = np.full(m, np.nan)
            e = np.zeros(m, dtype=int)
            s = np.zeros(m, dtype=int)
            for r in range(ranks.shape[1]):
                fr = flat[rows, ranks[:, r]]
                go = np.isfinite(fr) & ((r == 0) | (fr <= _WORTH * val + 1e-6))
                if not go.any():
                    break
                idx = np.flatnonzero(go)
                er, sr, kr = np.unravel_index(ranks[idx, r], (2, 2, width))
                v, qv, pv = _refine_array(self, st, er, sr, idx, kr, seeds[sl][idx])
                better = v < val[idx]
                take = idx[better]
                val[take], qq[take], phi[take] = v[better], qv[better], pv[better]
                e[take], s[take] = er[better], sr[better]
            slot = np.where(s == 0, np.where(e == 0, 0, 1), np.where(e == 0, 3, 2))
            q[sl] = np.where(found[:, None], qq, np.nan)
            branch[sl] = np.where(found, slot, -1)
            pitch[sl] = np.where(found, np.arctan2(np.sin(phi), np.cos(phi)), np.nan)
            dist[sl] = np.where(found, np.sqrt(val), np.inf)
        return SearchResult(q, branch, pitch, dist)


def _minima_only(f: np.ndarray) -> np.ndarray:
    """The sampled objective (..., S) with every sample that is not a local minimum set to inf."""
    left = np.concatenate([np.full(f.shape[:-1] + (1,), np.inf), f[..., :-1]], axis=-1)
    right = np.concatenate([f[..., 1:], np.full(f.shape[:-1] + (1,), np.inf)], axis=-1)
    return np.where((f <= left) & (f <= right), f, np.inf)


def _local_minima(f: np.ndarray) -> list[tuple[int, int, int]]:
    """(elbow, shoulder, sample) of the finite local minima of one target's sampled objective (2, 2, S), best first.

    The order is :func:`_minima_only`'s flattened stable sort, as :meth:`ArmFamily.best_many` ranks them.
    """
    flat = _minima_only(f).ravel()
    idx = np.argsort(flat, kind="stable")[:_TRIES]
    idx = idx[np.isfinite(flat[idx])]
    return [tuple(int(v) for v in np.unravel_index(i, f.shape)) for i in idx]


# ----------------------------------------------------------------------------- the vectorised stage


@dataclass(frozen=True)
class _Stage:
    """One target set's cut circle: per shoulder (2, N) and per elbow, shoulder, target, sample (2, 2, N, S)."""

    t1: np.ndarray
    X: np.ndarray
    Z: np.ndarray
    r1: np.ndarray
    psi: np.ndarray
    cuts: np.ndarray  # (2, N, M) u of the cuts, sorted
    u: np.ndarray  # (2, N, S) the samples' u = phi - psi
    piece_in: np.ndarray  # (2, 2, N, M - 1): pieces of positive length inside the limits
    run_in: np.ndarray  # (2, 2, N, M - 1): the same, zero-length pieces counted in (a run goes on through them)
    f: np.ndarray  # (2, 2, N, S) the objective at the samples (inf outside)
    df: np.ndarray  # (2, 2, N, S) its pitch derivative (NaN at the windows' ends)
    wraps: np.ndarray  # (2, N): the window covers u = +-pi (the circle closes there)


def _cut_points(fam: ArmFamily, X, Z, psi, A, B, seed_phi):
    """(..., M) the pitch cuts about psi, u = phi - psi in [-pi, pi], sorted (see the module docstring)."""
    g = fam.geometry
    a2, a3, a4 = g.a2, g.a3, g.a4
    shape = X.shape
    fixed = np.broadcast_to(np.linspace(-math.pi, math.pi, _GRID + 1)[:, None, None], (_GRID + 1,) + shape)
    d2 = X * X + Z * Z
    t2, t3, t4 = (np.array(c).reshape(-1, 1, 1) for c in fam._cuts[1:])
    w2 = a2 * a2 + a3 * a3 + 2.0 * a2 * a3 * np.cos(t3)  # joint 3: the wrist distance
    with np.errstate(divide="ignore", invalid="ignore"):
        c = (d2 + a4 * a4 - w2) / (2.0 * a4 * np.sqrt(d2))
    u3 = np.where(np.abs(c) <= 1.0, np.arccos(np.clip(c, -1.0, 1.0)), np.nan)
    # joint 2: the elbow fixed, the wrist on two circles; joint 4: links 3 and 4 one rigid link, the elbow on two
    vx, vz = a3 + a4 * np.cos(t4), a4 * np.sin(t4)
    k2, k4 = len(t2), len(t4)
    cx = np.concatenate([np.broadcast_to(a2 * np.cos(t2), (k2, 1, 1)), np.zeros((k4, 1, 1))])
    cz = np.concatenate([np.broadcast_to(a2 * np.sin(t2), (k2, 1, 1)), np.zeros((k4, 1, 1))])
    r1 = np.concatenate([np.full((k2, 1, 1), a3), np.full((k4, 1, 1), a2)])
    r2 = np.concatenate([np.full((k2, 1, 1), a4), np.hypot(vx, vz)])
    x1, z1, x2, z2, ok = _circle_hits(cx, cz, r1, X, Z, r2)
    shift = np.concatenate([np.zeros((k2, 1, 1)), t4 - np.arctan2(vz, vx)])  # joint 4: phi = angle(P - E) - delta + T
    hits = np.concatenate([np.arctan2(Z - z1, X - x1), np.arctan2(Z - z2, X - x2)]) + np.concatenate([shift, shift])
    hits = np.where(np.concatenate([ok, ok]), np.mod(hits - psi + math.pi, TAU) - math.pi, np.nan)
    seed_u = np.mod(seed_phi - psi + math.pi, TAU) - math.pi
    cuts = np.concatenate([fixed, np.stack([-A, -B, B, A, seed_u + 0.0 * A]), u3, -u3, hits])
    cuts.sort(axis=0)  # NaN (no such cut) last
    return np.moveaxis(np.where(np.isnan(cuts), math.pi, cuts), 0, -1)


def _stage(fam: ArmFamily, points: np.ndarray, seeds: np.ndarray) -> _Stage:
    """Cut, sample and classify the circle of pitches of both shoulders for ``points`` (N, 3) [m]."""
    g = fam.geometry
    x, y, z = points[:, 0], points[:, 1], points[:, 2]
    t1_axis = np.arctan2(np.sin(g.signs[0] * seeds[:, 0] + g.offsets[0]), np.cos(g.signs[0] * seeds[:, 0]
                                                                               + g.offsets[0]))
    front = base_solve_array(g, x, y, z, False, t1_axis)
    back = base_solve_array(g, x, y, z, True, t1_axis)
    t1 = np.stack([front[0], back[0]])
    X = np.stack([front[1], back[1]])
    Z = np.stack([front[2], back[2]])
    ok = np.stack([front[3], back[3]])
    r1, in1 = fam._rep_array(0, g.signs[0] * (t1 - g.offsets[0]))
    psi, A, B = windows_array(g, X, Z)
    seed_phi = sum(g.signs[j] * seeds[:, j] + g.offsets[j] for j in (1, 2, 3))
    cuts = _cut_points(fam, X, Z, psi, A, B, seed_phi)
    a, b = cuts[..., :-1], cuts[..., 1:]
    frac = np.arange(_PER_PIECE) / _PER_PIECE
    u = (a[..., None] + (b - a)[..., None] * frac).reshape(a.shape[:-1] + (-1,))
    u = np.concatenate([u, cuts[..., -1:]], axis=-1)
    phi = psi[..., None] + u
    t2, t3, t4, dt2, dt3 = solve_both_array(g, X[..., None], Z[..., None], phi)
    wx, wz = X[..., None] - g.a4 * np.cos(phi), Z[..., None] - g.a4 * np.sin(phi)
    w2 = wx * wx + wz * wz
    w2_max, w2_min = g.constants[7], g.constants[8]
    inside = (w2 <= w2_max) & (w2 >= w2_min) & (ok & in1)[..., None]
    s2, s3, s4 = g.signs[1:]
    o2, o3, o4 = g.offsets[1:]
    r2, i2 = fam._rep_array(1, s2 * (t2 - o2))
    r3, i3 = fam._rep_array(2, s3 * (t3 - o3))
    r4, i4 = fam._rep_array(3, s4 * (t4 - o4))
    member = inside & i2 & i3 & i4
    sd = seeds.T[:, None, :, None]  # (4, 1, N, 1)
    f = (r1[..., None] - sd[0]) ** 2 + (r2 - sd[1]) ** 2 + (r3 - sd[2]) ** 2 + (r4 - sd[3]) ** 2
    f = np.where(member, f, np.inf)
    with np.errstate(invalid="ignore"):
        df = 2.0 * ((r2 - sd[1]) * s2 * dt2 + (r3 - sd[2]) * s3 * dt3 + (r4 - sd[3]) * s4 * (1.0 - dt2 - dt3))
    classified = member[..., 1:-1:_PER_PIECE]
    wraps = A >= math.pi - _EDGE
    return _Stage(t1, X, Z, r1, psi, cuts, u, classified & (b > a), classified | (b <= a), f, df, wraps)


# ----------------------------------------------------------------------------- refinement (scalar and array twins)


def _bracket(st: _Stage, e, s, n, k):
    """The u [rad] of the nearest distinct samples on each side of sample k that the in-limit set reaches: (lo, hi).

    Arrays (one entry per target ``n``). A side that leaves the set stays at sample k; where the
    window covers the whole circle the samples run on through u = +-pi.
    """
    u = st.u[s, n]
    last = u.shape[-1] - 1
    run = st.run_in[e, s, n]
    rows = np.arange(len(n))
    uk = u[rows, k]
    closes = st.wraps[s, n]
    nxt = np.sum(u <= uk[:, None], axis=1)  # the first sample beyond u_k
    prv = np.sum(u < uk[:, None], axis=1) - 1  # the last sample before it
    wrap_r = (nxt > last) & closes
    nxt_w = np.where(wrap_r, np.sum(u <= u[:, :1], axis=1), nxt)
    hi_ok = (nxt <= last) | wrap_r
    seg_r = np.where(wrap_r, nxt_w - 1, np.minimum(nxt, last) - 1)
    hi_ok &= run[rows, np.clip(seg_r, 0, last - 1) // _PER_PIECE]
    hi = np.where(hi_ok, u[rows, np.clip(nxt_w, 0, last)] + np.where(wrap_r, TAU, 0.0), uk)
    wrap_l = (prv < 0) & closes
    prv_w = np.where(wrap_l, np.sum(u < u[:, -1:], axis=1) - 1, prv)
    lo_ok = (prv >= 0) | wrap_l
    lo_ok &= run[rows, np.clip(prv_w, 0, last - 1) // _PER_PIECE]
    lo = np.where(lo_ok, u[rows, np.clip(prv_w, 0, last)] - np.where(wrap_l, TAU, 0.0), uk)
    return lo, hi


def _scalar_eval(fam: ArmFamily, X: float, Z: float, phi: float, e: int, r1: float, seed):
    """(objective, d objective / d phi, q4) of elbow ``e`` at pitch ``phi`` [rad], or None outside the limits."""
    g = fam.geometry
    inside, minus, plus, _ = solve_pair(g, X, Z, phi)
    if not inside:
        return None
    t2, t3, t4, dt2, dt3 = plus if e else minus
    q, f, df = [r1], (r1 - seed[0]) ** 2, 0.0
    for j, t, dt in ((1, t2, dt2), (2, t3, dt3), (3, t4, 1.0 - dt2 - dt3)):
        r, ok = fam._rep(j, g.signs[j] * (t - g.offsets[j]))
        if not ok:
            return None
        q.append(r)
        f += (r - seed[j]) ** 2
        df += 2.0 * (r - seed[j]) * g.signs[j] * dt
    return f, df, q


_PITCH_TOL = 1e-11
"""rad: the refinement stops when its bracket is this narrow (the objective is then exact to ~1e-22 rad^2)."""


def _refine_scalar(fam: ArmFamily, st: _Stage, e: int, s: int, k: int, lo: float, hi: float, seed):
    """(objective, q4, branch index, phi [rad]) of the best member between samples lo..hi about sample k (u [rad]).

    From the sample's derivative (the stage's), the side where the objective falls; there,
    where the derivative changes sign, Illinois regula falsi on it. One target.
    """
    X, Z, r1, psi = float(st.X[s, 0]), float(st.Z[s, 0]), float(st.r1[s, 0]), float(st.psi[s, 0])
    uk, fk, gk = float(st.u[s, 0, k]), float(st.f[e, s, 0, k]), float(st.df[e, s, 0, k])

    def at(u):
        return _scalar_eval(fam, X, Z, psi + u, e, r1, seed)

    def slope(u, towards):
        found = at(u)
        if found is None or not math.isfinite(found[1]):  # a window end: a hair inside
            u = u + 1e-9 * (towards - u)
            found = at(u)
        return u, (found[1] if found is not None and math.isfinite(found[1]) else math.nan)

    best_f, best_u = fk, uk
    sides = ((uk, hi),) if gk < 0.0 else ((lo, uk),) if gk > 0.0 else () if gk == 0.0 else ((lo, uk), (uk, hi))
    for a, b in sides:
        if not b > a:
            continue
        a, ga = (a, gk) if a == uk and math.isfinite(gk) else slope(a, b)
        b, gb = (b, gk) if b == uk and math.isfinite(gk) else slope(b, a)
        if not ga < 0.0 < gb:
            continue
        side = 0
        x = a
        for _ in range(80):
            x = b - gb * (b - a) / (gb - ga)
            if not a < x < b:
                x = 0.5 * (a + b)
            gx = at(x)
            gx = gx[1] if gx is not None else math.nan
            if not math.isfinite(gx):
                x = 0.5 * (a + b)
                gx = at(x)
                gx = gx[1] if gx is not None else math.nan
                if not math.isfinite(gx):
                    break
            if gx == 0.0:
                break
            if gx < 0.0:
                a, ga = x, gx
                if side == -1:
                    gb *= 0.5
                side = -1
            else:
                b, gb = x, gx
                if side == 1:
                    ga *= 0.5
                side = 1
            if b - a <= _PITCH_TOL:
                break
        found = at(x)
        if found is not None and found[0] < best_f:
            best_f, best_u = found[0], x
    found = at(best_u)
    q = found[2] if found is not None else [r1, *_staged_q(fam, st, e, s, k)]
    return best_f, q, _SLOT[s][e], psi + best_u


def _staged_q(fam: ArmFamily, st: _Stage, e: int, s: int, k: int):
    """Joints 2-4 [rad] of sample k as the stage computed them (a boundary sample the scalar kernel rounds out)."""
    g = fam.geometry
    phi = float(st.psi[s, 0] + st.u[s, 0, k])
    t2, t3, t4, _, _ = solve_both_array(g, st.X[s, 0], st.Z[s, 0], phi)
    return [float(fam._rep_array(j, g.signs[j] * (float(t[e]) - g.offsets[j]))[0])
            for j, t in ((1, t2), (2, t3), (3, t4))]


def _array_eval(fam: ArmFamily, X, Z, phi, sign, r1, seeds):
    """(objective, derivative, q (N, 4), inside) of the elbows of ``sign`` at pitches ``phi`` (N,) [rad]."""
    g = fam.geometry
    t2, t3, t4, dt2, dt3 = solve_both_array(g, X, Z, phi, sign)
    wx, wz = X - g.a4 * np.cos(phi), Z - g.a4 * np.sin(phi)
    w2 = wx * wx + wz * wz
    ok = (w2 <= g.constants[7]) & (w2 >= g.constants[8])
    q, f, df = [r1], (r1 - seeds[:, 0]) ** 2, 0.0
    for j, t, dt in ((1, t2, dt2), (2, t3, dt3), (3, t4, 1.0 - dt2 - dt3)):
        r, inj = fam._rep_array(j, g.signs[j] * (t - g.offsets[j]))
        ok &= inj
        q.append(r)
        f = f + (r - seeds[:, j]) ** 2
        with np.errstate(invalid="ignore"):
            df = df + 2.0 * (r - seeds[:, j]) * g.signs[j] * dt
    return f, np.where(ok, df, np.nan), np.stack(q, axis=-1), ok


def _refine_array(fam: ArmFamily, st: _Stage, e, s, n, k, seeds):
    """:func:`_refine_scalar` for many targets ``n`` at once: (objective, q4 (len, 4), phi [rad]); the same steps."""
    X, Z, r1, psi = st.X[s, n], st.Z[s, n], st.r1[s, n], st.psi[s, n]
    sign = np.where(e == 0, -1.0, 1.0)
    uk, fk, gk = st.u[s, n, k], st.f[e, s, n, k], st.df[e, s, n, k]
    lo, hi = _bracket(st, e, s, n, k)

    def at(u):
        return _array_eval(fam, X, Z, psi + u, sign, r1, seeds)

    def slope(u, towards):
        _, g, _, _ = at(u)
        bad = ~np.isfinite(g)
        if bad.any():
            u2 = u + 1e-9 * (towards - u)
            _, g2, _, _ = at(u2)
            u, g = np.where(bad, u2, u), np.where(bad, g2, g)
        return u, g

    best_f, best_u = fk.copy(), uk.copy()
    finite = np.isfinite(gk)
    right = (gk < 0.0) | ~finite
    left = (gk > 0.0) | ~finite
    for a, b, use in ((lo, uk, left), (uk, hi, right)):
        use = use & (b > a)
        if not use.any():
            continue
        sa, ga = slope(a, b)
        sb, gb = slope(b, a)
        at_k_a, at_k_b = (a == uk) & finite, (b == uk) & finite
        a, ga = np.where(at_k_a, a, sa), np.where(at_k_a, gk, ga)
        b, gb = np.where(at_k_b, b, sb), np.where(at_k_b, gk, gb)
        live = use & (ga < 0.0) & (gb > 0.0)
        run = live.copy()
        x = a.copy()
        side = np.zeros(len(n), dtype=int)
        for _ in range(80):
            if not live.any():
                break
            with np.errstate(divide="ignore", invalid="ignore"):
                cand = b - gb * (b - a) / (gb - ga)
            cand = np.where((cand > a) & (cand < b), cand, 0.5 * (a + b))
            _, gx, _, _ = at(cand)
            bad = ~np.isfinite(gx)
            if bad.any():
                mid = 0.5 * (a + b)
                _, gm, _, _ = at(mid)
                cand, gx = np.where(bad, mid, cand), np.where(bad, gm, gx)
                live = live & np.isfinite(gx)
            x = np.where(live, cand, x)
            neg, pos = live & (gx < 0.0), live & (gx > 0.0)
            gb = np.where(neg & (side == -1), 0.5 * gb, gb)
            ga = np.where(pos & (side == 1), 0.5 * ga, ga)
            a, ga = np.where(neg, cand, a), np.where(neg, gx, ga)
            b, gb = np.where(pos, cand, b), np.where(pos, gx, gb)
            side = np.where(neg, -1, np.where(pos, 1, side))
            live = live & (gx != 0.0) & (b - a > _PITCH_TOL)
        f, _, _, ok = at(x)
        better = run & ok & (f < best_f)
        best_f, best_u = np.where(better, f, best_f), np.where(better, x, best_u)
    _, _, q, ok = at(best_u)
    if not ok.all():  # a boundary sample the kernel's twin rounds outside: the staged values (as the scalar twin)
        g = fam.geometry
        t2, t3, t4, _, _ = solve_both_array(g, X, Z, psi + best_u, sign)
        staged = np.stack([r1] + [fam._rep_array(j, g.signs[j] * (t - g.offsets[j]))[0]
                                  for j, t in ((1, t2), (2, t3), (3, t4))], axis=-1)
        q = np.where(ok[:, None], q, staged)
    return best_f, q, psi + best_u
