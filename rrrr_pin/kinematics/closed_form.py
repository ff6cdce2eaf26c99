"""The closed form of one arm of the class as one object: its members, its in-limit pitch set, its best member.

:class:`ArmFamily` is an immutable description of a base-yaw + three-parallel-pitch arm (the
paper's included): the planar geometry with its joint zeros and signs, the base frame in the
world, the four joints' limits and where they sit in the robot's ``q``. Its operations:
:meth:`~ArmFamily.members` (the in-limit members at one pitch); :meth:`~ArmFamily.intervals`
(the in-limit pitch set of each branch, **computed**: the pitches where joint 3 meets a limit
fix the wrist distance, so ``cos(phi - psi)`` follows; where joint 2 does, the wrist lies on
two circles; where joint 4 does, links 3 and 4 are one rigid link and the elbow lies on two
circles; those cuts, the windows' ends and the wrap points split the circle of pitches into
pieces wholly inside or wholly outside the limits, and one sample inside each decides it);
:meth:`~ArmFamily.best` / :meth:`~ArmFamily.best_many` (the in-limit member nearest a seed,
``||q - seed||``; the seed 0 gives the least norm: samples on every in-limit piece, the
seed's own pitch among them, then the best local minima refined by Illinois regula falsi on
the objective's pitch derivative; a seed that is an answer comes back as it is).

Two engines, tested equal: the numpy stage (:mod:`.family_stage`, vectorised over targets)
and the scalar kernel (:mod:`.family_kernel`, one target per call; compiled by numba, one
source). Radians and metres; points in the arm's base frame unless a method says "world".
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..angles import TAU, wrap
from ..jit import compiled as _compiled
from .family_best import best_member as _registered  # noqa: F401  (its kernels, registered for compiling)
from .family_kernel import FIXED_PITCHES, LIMIT_SLACK, SLOTS, TRIES, rep_joint
from .family_stage import local_minima, minima_only, pieces_of, refine_many, stage
from .planar import BRANCHES, ArmGeometry, Branch, base_solve, fk_point, solve_pair

__all__ = ["ArmFamily", "Member", "SearchResult", "COMPILE_ROWS", "use_compiled"]

COMPILE_ROWS = 256  # rows from which best_many loads the compiled kernel by default (~0.4 s once per process)
_ELBOW_SHOULDER = ((0, 0), (1, 0), (1, 1), (0, 1))  # branch index -> (elbow index, shoulder index): SLOTS inverted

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
    _arrays: tuple = field(init=False, repr=False)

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
            values = (lo, hi) if bounded else ()  # a joint of a turn or more: cut opposite the seed (per target)
            cuts.append(tuple(g.signs[j] * v + g.offsets[j] for v in dict.fromkeys(values)))
        set_(self, "_limits", tuple(limits))
        set_(self, "_cuts", tuple(cuts))
        a2, a3, a4, hi2, lo2, i4, i2, w2_max, w2_min = g.constants
        consts = np.array([a2, a3, a4, g.r0, g.h0, g.lateral, *g.signs, *g.offsets, w2_max, w2_min, hi2, lo2, i4, i2])
        lim = np.array([[1.0 if b else 0.0, lo, hi] for b, lo, hi in limits])
        cutv = np.full((3, 3), np.nan)
        for j in range(3):
            cutv[j, :len(cuts[j + 1])] = cuts[j + 1]
        for value in (consts, lim, cutv):
            value.flags.writeable = False
        set_(self, "_arrays", (consts, lim, cutv, FIXED_PITCHES))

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
        """Joint j's angle ``q`` [rad] moved by whole turns into its limits: (value, inside) (the kernel rep_joint)."""
        bounded, lo, hi = self._limits[j]
        return rep_joint(1.0 if bounded else 0.0, lo, hi, q)

    def gap_array(self, j: int, q, seed):
        """Joint j's distance q - seed [rad] as the search measures it: plain, or the short way round (a wide joint)."""
        return q - seed if self._limits[j][0] else np.mod(q - seed + math.pi, TAU) - math.pi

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
                    out[BRANCHES[SLOTS[s][e]]] = np.array(q)
        return {b: out[b] for b in BRANCHES if b in out}

    def intervals(self, point, *, seed4=None) -> dict[Branch, list[tuple[float, float]]]:
        """Branch -> its in-limit pitch intervals ``[(start, end), ...]`` [rad] for a base-frame point [m].

        ``start`` is in [-pi, pi) ... any real; ``end >= start``; an interval may run past pi (the
        pitch is an angle). Every pitch strictly inside an interval gives an in-limit member;
        no pitch outside one does (the ends are the limits, the windows' ends and, for the
        full circle, +-pi themselves).
        """
        seeds = np.zeros((1, 4)) if seed4 is None else np.asarray(seed4, dtype=float).reshape(1, 4)
        spans = pieces_of(stage(self, np.asarray(point, dtype=float).reshape(1, 3), seeds))
        return {BRANCHES[b]: spans[b] for b in range(4) if spans[b]}

    def _seed_answer(self, point, seed4):
        """``(seed4, branch, pitch, 0.0)`` when the seed itself reaches ``point`` [m] inside the limits, else None.

        Near a straight or folded elbow the kernel resolves the elbow to ~sqrt(rounding) only; a
        seed that is already an answer is returned as it is, exactly.
        """
        g = self.geometry
        x, y, z = fk_point(g, seed4.tolist())
        px, py, pz = float(point[0]), float(point[1]), float(point[2])
        if not math.sqrt((x - px) ** 2 + (y - py) ** 2 + (z - pz) ** 2) <= 1e-12 * max(1.0, g.reach):
            return None
        if not bool(self.within_limits(seed4, slack=0.0)):
            return None
        t1, t2, t3, t4 = g.planar_angles(seed4)
        front = base_solve(g, float(point[0]), float(point[1]), float(point[2]), False, t1)
        shoulder = 0 if front is None or abs(math.remainder(t1 - front[0], TAU)) <= 1e-6 else 1
        if front is not None and shoulder == 1:
            back = base_solve(g, float(point[0]), float(point[1]), float(point[2]), True, t1)
            if back is None or abs(math.remainder(t1 - back[0], TAU)) > 1e-6:
                return None
        elbow = 0 if math.sin(t3) <= 0.0 else 1
        return seed4.copy(), BRANCHES[SLOTS[shoulder][elbow]], wrap(t2 + t3 + t4), 0.0

    def best(self, point, seed4, *, branch: Branch | None = None, compiled: bool | None = None):
        """The in-limit member nearest ``seed4`` (4,) [rad] for a base-frame ``point`` [m], or None.

        Returns ``(q4 (4,) [rad], Branch, pitch [rad] in (-pi, pi], distance [rad])``; with
        ``branch``, that branch's best member only. None when no member is inside the limits.
        ``compiled``: run the compiled kernel (:func:`best_member`, numba) or its numpy twin;
        None (the default): the compiled one once it is loaded in this process
        (:func:`use_compiled`), the numpy one before (no compiler at start-up).
        """
        seed4 = np.asarray(seed4, dtype=float)
        itself = self._seed_answer(point, seed4)
        if itself is not None and (branch is None or itself[1] == branch):
            return itself
        only = -1 if branch is None else BRANCHES.index(branch)
        kernels = _kernels(compiled)
        if kernels is not None:
            out = np.empty(8)
            c, lim, cutv, fixed = self._arrays
            kernels.best_member(c, lim, cutv, fixed, float(point[0]), float(point[1]), float(point[2]),
                                float(seed4[0]), float(seed4[1]), float(seed4[2]), float(seed4[3]), only, out)
            if not out[7]:
                return None
            return out[:4].copy(), BRANCHES[int(out[4])], wrap(float(out[5])), math.sqrt(out[6])
        st = stage(self, np.asarray(point, dtype=float).reshape(1, 3), seed4.reshape(1, 4))
        f = st.f[:, :, 0]  # (2 elbows, 2 shoulders, S)
        if only >= 0:
            keep = np.full(f.shape, np.inf)
            e, sh = _ELBOW_SHOULDER[only]
            keep[e, sh] = f[e, sh]
            f = keep
        order = local_minima(f)
        if not order:
            return None
        e, sh, k = (np.array(v) for v in zip(*order))  # refined together, as best_many refines its rows
        value, q, phi = refine_many(self, st, e, sh, np.zeros(len(order), dtype=int), k, np.tile(seed4, (len(e), 1)))
        i = int(np.argmin(value))
        return q[i].copy(), BRANCHES[SLOTS[int(sh[i])][int(e[i])]], wrap(float(phi[i])), math.sqrt(float(value[i]))

    def best_many(self, points, seeds, *, compiled: bool | None = None) -> SearchResult:
        """:meth:`best` for many base-frame points (N, 3) [m] and seeds (N, 4) [rad].

        ``compiled``: the compiled kernel over the rows (:func:`best_members`), or the numpy
        twin (vectorised over the rows); None: compiled where numba is installed and the batch
        is large enough to repay loading it (:data:`COMPILE_ROWS` rows).
        """
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        seeds = np.ascontiguousarray(np.broadcast_to(np.asarray(seeds, dtype=float), (len(points), 4)))
        n = len(points)
        kernels = _kernels(compiled if compiled is not None or n < COMPILE_ROWS else True)
        if kernels is not None:
            out = np.empty((n, 8))
            c, lim, cutv, fixed = self._arrays
            kernels.best_members(c, lim, cutv, fixed, np.ascontiguousarray(points), seeds, -1, out)
            found = out[:, 7] > 0.0
            q = np.where(found[:, None], out[:, :4], np.nan)
            pitch = np.where(found, np.arctan2(np.sin(out[:, 5]), np.cos(out[:, 5])), np.nan)
            return self._seeds_kept(points, seeds, SearchResult(
                q, np.where(found, out[:, 4], -1).astype(int), pitch, np.where(found, np.sqrt(out[:, 6]), np.inf)))
        q = np.full((n, 4), np.nan)
        branch = np.full(n, -1)
        pitch = np.full(n, np.nan)
        dist = np.full(n, np.inf)
        for start in range(0, n, 4096):
            sl = slice(start, min(start + 4096, n))
            st = stage(self, points[sl], seeds[sl])
            f = st.f  # (2, 2, N, S)
            m, width = f.shape[2], f.shape[-1]
            flat = np.moveaxis(minima_only(f), 2, 0).reshape(m, -1)
            ranks = np.argsort(flat, axis=1, kind="stable")[:, :TRIES]
            rows = np.arange(m)
            found = np.isfinite(flat[rows, ranks[:, 0]])
            val = np.full(m, np.inf)
            qq = np.full((m, 4), np.nan)
            phi = np.full(m, np.nan)
            e = np.zeros(m, dtype=int)
            s = np.zeros(m, dtype=int)
            floor = self.gap_array(0, st.r1, seeds[sl][:, 0]) ** 2  # (2, N): what the base joint alone costs
            for r in range(ranks.shape[1]):
                fr = flat[rows, ranks[:, r]]
                go = np.isfinite(fr)
                if not go.any():
                    break
                _, sr_all, _ = np.unravel_index(ranks[:, r], (2, 2, width))
                go &= (r == 0) | (floor[sr_all, rows] < val)  # a shoulder that cannot do better: skipped
                idx = np.flatnonzero(go)
                er, sr, kr = np.unravel_index(ranks[idx, r], (2, 2, width))
                v, qv, pv = refine_many(self, st, er, sr, idx, kr, seeds[sl][idx])
                better = v < val[idx]
                take = idx[better]
                val[take], qq[take], phi[take] = v[better], qv[better], pv[better]
                e[take], s[take] = er[better], sr[better]
            slot = np.where(s == 0, np.where(e == 0, 0, 1), np.where(e == 0, 3, 2))
            q[sl] = np.where(found[:, None], qq, np.nan)
            branch[sl] = np.where(found, slot, -1)
            pitch[sl] = np.where(found, np.arctan2(np.sin(phi), np.cos(phi)), np.nan)
            dist[sl] = np.where(found, np.sqrt(val), np.inf)
        return self._seeds_kept(points, seeds, SearchResult(q, branch, pitch, dist))

    def _seeds_kept(self, points, seeds, found: SearchResult) -> SearchResult:
        """``found`` with every row whose seed itself reaches its point inside the limits replaced by the seed."""
        g = self.geometry
        close = np.linalg.norm(g.fk(seeds) - points, axis=-1) <= 1e-12 * max(1.0, g.reach)
        rows = np.flatnonzero(close & self.within_limits(seeds, slack=0.0) & (found.distance > 0.0))
        for i in rows:
            itself = self._seed_answer(points[i], seeds[i])
            if itself is not None:
                found.q[i], found.branch[i] = itself[0], BRANCHES.index(itself[1])
                found.pitch[i], found.distance[i] = itself[2], 0.0
        return found


# ----------------------------------------------------------------------------- compiled or not


def use_compiled(on: bool = True, *, load: bool = True) -> bool:
    """Whether :meth:`ArmFamily.best` runs the compiled kernel (``on``, the default) or its numpy twin; True if it will.

    The compiled kernel (numba) is compiled once per machine (cached on disk) and loads in
    ~0.3-0.5 s once per process, at the first search, or now with ``load`` (a servo loop calls
    this before its first cycle). A one-shot command sets ``on=False``: the numpy twin needs
    no compiler. Without numba installed the numpy twin is used and this returns False.
    """
    _STATE["wanted"] = bool(on)
    if on and load:
        kernels = _compiled()
        if kernels is None:
            return False
        c, lim, cutv, fixed = _PROBE._arrays
        kernels.best_member(c, lim, cutv, fixed, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1, np.empty(8))
        kernels.best_members(c, lim, cutv, fixed, np.ones((1, 3)), np.zeros((1, 4)), -1, np.empty((1, 8)))
    return bool(on) and _compiled() is not None


_STATE: dict[str, bool] = {"wanted": True}


def _kernels(asked: bool | None):
    """The compiled kernels to run with: ``asked`` True/False, or None for the process's choice (use_compiled)."""
    if asked is None:
        asked = _STATE["wanted"]
    return _compiled() if asked else None


_PROBE = ArmFamily(ArmGeometry(1.0, 1.0, 0.5, 0.0, 2.0, 0.0))
"""An arm to load the compiled kernel with (use_compiled)."""
