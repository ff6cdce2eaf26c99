"""Joint limits on a path: which configurations are inside, and the in-limit member each point keeps.

:class:`PathLimits` is an arm's closed form (:class:`~rrrr_pin.kinematics.closed_form.ArmFamily`, in
its base frame, with its joint limits) and its four joints' names. :meth:`PathLimits.settle` is the
one rule every pitch policy applies at a point: a configuration inside the limits within the
joint-step threshold of the previous point is kept; otherwise the candidates are the member on its
branch at the in-limit pitch nearest its own (the path rides the limit: ``family.intervals``) and
the in-limit member nearest the previous point (``family.best``), and the one with the smaller joint
step is taken. Where even that step is over the threshold but a member without limits is within
it, the limits cut the path there: a ``limit`` break naming the joint. A point with no in-limit
member at all is left unsolved (a ``limit`` break for the run). Radians, metres; points in the
arm's base frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..angles import TAU, wrap_array
from ..kinematics.closed_form import ArmFamily
from ..kinematics.family_kernel import LIMIT_SLACK
from ..kinematics.planar import BRANCHES, fk_point
from .result import BreakKind, PathBreak

__all__ = ["PathLimits", "Settled", "settle_path", "limit_breaks"]

_INWARD = 1e-7
"""[rad] a pitch clamped into an in-limit interval stays this far inside its ends (or at its middle)."""


@dataclass(frozen=True)
class Settled:
    """One point after :meth:`PathLimits.settle`.

    ``q`` (4,) [rad] inside the limits (None: no in-limit member reaches the point), its ``branch``
    and ``pitch`` [rad]; ``changed``: not the configuration the policy gave; ``joint``: the joint
    whose limit cuts the path here (a ``limit`` break): ``(name, description)``, else None; ``step`` [rad]
    from the previous point.
    """

    q: np.ndarray | None
    branch: object
    pitch: float
    changed: bool
    joint: tuple[str, str] | None
    step: float


def _step(q, prev) -> float:
    return float(np.abs(wrap_array(np.asarray(q, dtype=float) - np.asarray(prev, dtype=float))).max())


@dataclass(frozen=True, eq=False)
class PathLimits:
    """An arm's closed form with its joint limits (base frame) and the four joints' ``names``."""

    family: ArmFamily
    names: tuple[str, ...] = ("q1", "q2", "q3", "q4")
    free: ArmFamily = field(init=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "free", self.family.without_limits())
        object.__setattr__(self, "names", tuple(str(n) for n in self.names))

    @property
    def bounded(self) -> np.ndarray:
        """(4,) bool: the joints whose limits are narrower than a turn."""
        return self.family.upper - self.family.lower < TAU - 1e-12

    def placed(self, q4):
        """``(q, inside)``: q4 (..., 4) [rad] by whole turns into the limits, and (..., 4) bool, each joint inside.

        A joint past its limit by at most the family's slack is clipped onto it.
        """
        q = np.asarray(q4, dtype=float)
        lo, hi, bounded = self.family.lower, self.family.upper, self.bounded
        base = np.where(bounded, lo, 0.0)
        r = q - TAU * np.floor((q - base + LIMIT_SLACK) / TAU)
        inside = r <= hi + LIMIT_SLACK
        r = np.where(inside, np.clip(r, np.where(bounded, lo, -np.inf), np.where(bounded, hi, np.inf)), r)
        return np.where(bounded, r, q), np.where(bounded, inside, True)

    def inside(self, q4) -> np.ndarray:
        """(...) bool: every joint of q4 (..., 4) [rad] inside its limits (within the family's slack)."""
        return self.placed(q4)[1].all(axis=-1)

    def reaches(self, q4, points) -> np.ndarray:
        """(...) bool: FK of q4 (..., 4) [rad] is within 1e-9 of the reach of the base-frame points (..., 3) [m]."""
        g = self.family.geometry
        miss = np.linalg.norm(g.fk(np.asarray(q4, dtype=float)) - np.asarray(points, dtype=float), axis=-1)
        return miss <= 1e-9 * max(1.0, g.reach)

    def inside_planar(self, t) -> np.ndarray:
        """:meth:`inside` for planar angles t (..., 4) [rad] (the smooth policy's nodes)."""
        g = self.family.geometry
        return self.inside((np.asarray(t, dtype=float) - np.asarray(g.offsets)) * np.asarray(g.signs))

    def worst_joint(self, q4) -> int:
        """The index of the joint of q4 (4,) [rad] farthest outside its limits (0 if all are inside)."""
        q = np.asarray(q4, dtype=float)
        lo, hi = self.family.lower, self.family.upper
        r = np.where(self.bounded, q - TAU * np.floor((q - np.where(self.bounded, lo, 0.0)) / TAU), 0.0)
        out = np.where(self.bounded, np.minimum(r - hi, lo + TAU - r), -np.inf)
        return int(np.argmax(out))

    def describe(self, j: int, q4=None) -> str:
        """``joint NAME (limits [LO, HI] deg[, at V deg])``: joint j's name and limits."""
        lo, hi = (math.degrees(float(v)) for v in (self.family.lower[j], self.family.upper[j]))
        at = "" if q4 is None else f", would be at {math.degrees(math.remainder(float(q4[j]), TAU)):.4g} deg"
        return f"joint {self.names[j]} (limits [{lo:.4g}, {hi:.4g}] deg{at})"

    def continuation(self, point, prev, branch, phi: float):
        """``(q4, pitch)``: the in-limit member of ``branch`` at the pitch nearest ``phi`` [rad], or None."""
        spans = self.family.intervals(point, seed4=prev).get(branch)
        if not spans:
            return None
        best = None
        for start, end in spans:
            x = start + (phi - start) % TAU  # phi in [start, start + 2 pi)
            inward = min(_INWARD, 0.5 * (end - start))
            if x <= end:
                option = (0.0, min(max(x, start + inward), end - inward))
            elif x - end <= start + TAU - x:
                option = (x - end, end - inward)
            else:
                option = (start + TAU - x, start + inward)
            if best is None or option[0] < best[0]:
                best = option
        pitch = best[1]
        q = self.family.members(point, pitch, seed4=prev).get(branch)
        if q is None:
            return None
        return self.placed(q)[0], float(np.arctan2(np.sin(pitch), np.cos(pitch)))

    def _kept(self, q, point, prev, threshold: float):
        """``(q4 placed, step)`` when q (4,) [rad] is inside, on ``point``, within ``threshold`` of prev; else None."""
        g, out, step = self.family.geometry, [], 0.0
        for j, (v, lo, hi) in enumerate(zip(q, self.family.lower, self.family.upper, strict=True)):
            v, lo, hi = float(v), float(lo), float(hi)
            if hi - lo < TAU - 1e-12:
                v -= TAU * math.floor((v - lo + LIMIT_SLACK) / TAU)
                if v > hi + LIMIT_SLACK:
                    return None
                v = min(max(v, lo), hi)
            out.append(v)
            step = max(step, abs(math.remainder(v - float(prev[j]), TAU)))
        if step > threshold:
            return None
        x, y, z = fk_point(g, out)
        miss = math.sqrt((x - float(point[0])) ** 2 + (y - float(point[1])) ** 2 + (z - float(point[2])) ** 2)
        return (np.array(out), step) if miss <= 1e-9 * max(1.0, g.reach) else None

    def settle(self, point, q, branch, phi: float, prev, threshold: float, *, only=None, hold=False) -> Settled:
        """The configuration that a point keeps (see the module); ``q`` (4,) [rad] or None, ``prev`` (4,) [rad].

        ``only``: the Branch the path is held on (the in-limit member nearest ``prev`` is then on it);
        ``hold``: ``phi`` is a held pitch (the ``constant`` policy): the in-limit pitch on the branch
        nearest it is kept while its step is within the threshold.
        """
        if q is not None:  # the common case in plain math: inside, on target, a small step
            fast = self._kept(q, point, prev, threshold)
            if fast is not None:
                return Settled(fast[0], branch, phi, False, None, fast[1])
        point = np.asarray(point, dtype=float)
        prev = np.asarray(prev, dtype=float)
        valid = q is not None and bool(self.inside(q)) and bool(self.reaches(q, point))
        if valid and _step(q, prev) <= threshold:
            return Settled(self.placed(q)[0], branch, phi, False, None, _step(q, prev))
        options = []
        if valid:
            options.append((_step(q, prev), self.placed(q)[0], branch, phi, False))
        held = None
        if q is not None and branch is not None:
            cont = self.continuation(point, prev, branch, phi)
            if cont is not None:
                held = (_step(cont[0], prev), cont[0], branch, cont[1], True)
                options.append(held)
        found = self.family.best(point, prev, branch=only)
        if found is not None:
            q_b = self.placed(found[0])[0]
            options.append((_step(q_b, prev), q_b, found[1], float(found[2]), True))
        free = self.free.best(point, prev, branch=only)
        if not options:
            j = 0 if free is None else self.worst_joint(free[0])
            why = (self.names[j], self.describe(j, None if free is None else free[0]))
            return Settled(None, None, math.nan, True, why, math.inf)
        step, q_new, branch_new, pitch, changed = min(options, key=lambda o: o[0])
        if hold and held is not None and held[0] <= threshold:  # a held pitch: the in-limit pitch nearest it
            step, q_new, branch_new, pitch, changed = held
        elif math.isinf(threshold) and found is not None:  # the first point: the in-limit member nearest the guess
            step, q_new, branch_new, pitch, changed = options[-1]
        joint = None
        if step > threshold and free is not None and _step(free[0], prev) <= threshold:
            j = self.worst_joint(free[0])
            joint = (self.names[j], self.describe(j, free[0]))
        return Settled(q_new, branch_new, pitch, changed, joint, step)


def settle_path(limits: PathLimits, points, q, branch, pitch, seed4, threshold: float, *, only=None):
    """Apply :meth:`PathLimits.settle` along a solved path (base-frame points (M, 3) [m], q (M, 4) [rad]).

    ``branch`` (M,) indices into BRANCHES, ``pitch`` (M,) [rad]; ``seed4`` (4,) [rad] is the
    previous configuration of the first point (its threshold is infinite); ``only``: a held Branch.
    Returns ``(q, branch, pitch, kept, joints)``: copies with the settled points, ``kept`` (M,) bool (False: no in-limit
    member, q NaN) and ``joints`` {index: (name, description)} where the limits cut the path.
    """
    q, branch, pitch = np.array(q, dtype=float), np.array(branch), np.array(pitch, dtype=float)
    m = len(q)
    kept = np.ones(m, dtype=bool)
    joints: dict[int, tuple[str, str]] = {}
    steps = np.zeros(m)
    if m > 1:
        steps[1:] = np.abs(wrap_array(np.diff(q, axis=0))).max(axis=1)
    suspect = np.flatnonzero(~limits.inside(q) | ~limits.reaches(q, points) | (steps > threshold))
    i = int(suspect[0]) if len(suspect) else None
    while i is not None:
        prior = i - 1 if i > 0 and kept[i - 1] else _last_kept(kept, i)
        prev = seed4 if prior is None else q[prior]
        done = limits.settle(points[i], q[i], BRANCHES[int(branch[i])], float(pitch[i]), prev,
                             math.inf if prior is None else threshold, only=only)
        moved = done.changed
        if done.q is None:
            kept[i], q[i], pitch[i] = False, np.nan, np.nan
            joints[i] = done.joint
        else:
            q[i], branch[i], pitch[i] = done.q, BRANCHES.index(done.branch), done.pitch
            if done.joint is not None:
                joints[i] = done.joint
        later = suspect[np.searchsorted(suspect, i, side="right"):]
        following = [int(later[0])] if len(later) else []
        if (moved or done.q is None) and i + 1 < m:
            following.append(i + 1)
        i = min(following) if following else None
    q[kept] = limits.placed(q[kept])[0]  # onto a limit what is past it by the slack only
    return q, branch, pitch, kept, joints


def _last_kept(kept: np.ndarray, i: int):
    """The last index before i that is kept, or None."""
    before = np.flatnonzero(kept[:i])
    return int(before[-1]) if len(before) else None


def limit_breaks(joints: dict[int, tuple[str, str]], kept: np.ndarray, index=None) -> list[PathBreak]:
    """The ``limit`` breaks: one per run of points with no in-limit member, one where the limits cut the path.

    ``joints`` {position: (name, description)}, ``kept`` (M,) bool; ``index`` (M,) maps positions to the path's
    point indices (default: themselves).
    """
    index = np.arange(len(kept)) if index is None else np.asarray(index)
    out = []
    edges = np.diff(np.r_[0, (~kept).astype(np.int8), 0])
    for a, b in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1, strict=True):
        first, stop = int(index[a]), int(index[b])
        out.append(PathBreak(first, BreakKind.LIMIT, f"point {first}: no configuration inside the joint limits "
                             f"reaches the target ({joints[int(a)][1]}); {b - a + 1} point(s) {first}..{stop} unsolved",
                             stop, joint=joints[int(a)][0]))
    for k, (name, text) in sorted(joints.items()):
        if kept[k]:
            i = int(index[k])
            out.append(PathBreak(i, BreakKind.LIMIT, f"point {i}: the path cannot go on inside the joint limits: "
                                 f"{text}; it jumps to the nearest configuration inside them", joint=name))
    return out
