"""An arm of the class with an optional wrist roll after its four joints: exact position, nearest orientation.

The SO-100/101 arms carry a wrist roll between the three pitch joints and the tool frame, and
lerobot's tool frame (``gripper_frame_link``) sits a few millimetres off the roll axis, so the roll
moves it. For a fixed roll the chain is of the class: :class:`RollArm` builds the arm's closed form
(:class:`~rrrr_pin.kinematics.closed_form.ArmFamily`) for any roll value from the tool point's
circle about the roll axis (three Pinocchio placements at construction, no reload per call).

Orientation on this class: in the base frame the tool's rotation is
``Rot(k, t1) @ Rot(n, pitch) @ Rot(a, roll) @ M`` (``k`` the base axis, ``n`` the pitch axis, ``a``
the roll axis and ``M`` the tool's rotation where every planar angle and the roll are 0; read
from Pinocchio at construction and checked there at random configurations). For a desired
rotation the pitch is the angle of the desired roll axis projected on the arm plane (clamped into
the in-limit pitch intervals) and the roll the best angle about the roll axis for the rest
(clamped into its limits). The roll moves the tool point, so roll and position are solved
together: a fixed point on the roll (secant steps), the position exact at every step.

Radians and metres; points and rotations in the world unless a name says "base".
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..angles import TAU
from ..errors import OutsideArmClass
from ..kinematics.closed_form import ArmFamily
from ..kinematics.planar import BRANCHES, base_solve
from ..robot.detect import chain_joints, find_frame
from ..robot.model import load
from .joints import joint_axis, set_angle
from .nearest import nearest_reachable

__all__ = ["RollArm", "PoseAnswer", "best_angle", "rotation_angle"]

ROLL_TOL = 1e-12
"""rad: the roll's fixed point is reached when a step moves it by less than this."""
ROLL_STEPS = 12
"""At most this many steps of the roll's fixed point (secant steps converge in 3-5)."""
TIE = 1e-9
"""rad: orientation errors this close are equal; the member nearest the current joints is then taken."""
_CACHE = 64
"""Families kept per arm (by roll value): a held roll reuses its family."""


@dataclass(frozen=True)
class PoseAnswer:
    """One answer: the four arm joints q4 (4,) [rad], the roll [rad] (0 without one), and whether it saturated.

    ``distance`` is the tool point's distance from the target [m] (0 up to rounding unless saturated).
    """

    q4: np.ndarray
    roll: float
    saturated: bool
    distance: float


def rotation_angle(a: np.ndarray, b: np.ndarray) -> float:
    """The angle [rad] of the rotation between two rotation matrices (3, 3)."""
    c = (float(np.trace(a.T @ b)) - 1.0) / 2.0
    return math.acos(max(-1.0, min(1.0, c)))


def best_angle(axis: np.ndarray, s: np.ndarray) -> float:
    """The angle [rad] of the rotation about the unit ``axis`` nearest the rotation ``s`` (3, 3).

    ``trace(Rot(axis, x).T @ s) = a.s.a + cos x (trace s - a.s.a) + sin x (a . vee(s - s.T))``: its maximum.
    """
    w = np.array([s[2, 1] - s[1, 2], s[0, 2] - s[2, 0], s[1, 0] - s[0, 1]])
    return math.atan2(float(axis @ w), float(np.trace(s) - axis @ s @ axis))


def _clamp_angle(x: float, lo: float, hi: float) -> float:
    """The angle in [lo, hi] [rad] nearest ``x`` on the circle (``x`` itself, moved by turns, where it is inside)."""
    r = lo + (x - lo) % TAU
    if r <= hi:
        return r
    return hi if r - hi <= lo + TAU - r else lo


def _rot(axis: np.ndarray, angle: float) -> np.ndarray:
    return pin.exp3(axis * angle)


class RollArm:
    """A base-yaw + three-parallel-pitch arm with at most one wrist roll after it, from a URDF.

    Args:
        urdf: path of the URDF file. frame: the tool frame.

    Attributes:
        model: the file's full Pinocchio model (every movable joint); frame_id: the tool frame in it.
        arm_joints: the four arm joints' names; roll_joint: the roll's name, or None.
        roll_lower, roll_upper: the roll's limits [rad] (+-inf: none or no roll).

    Raises:
        OutsideArmClass: the chain to ``frame`` is not four joints of the class and at most one roll.
        InvalidURDF, UnknownFrame: as :func:`rrrr_pin.load`.

    """

    def __init__(self, urdf: str, frame: str) -> None:
        first = load(urdf, frame=frame)  # checks the file and the frame, and names what is wrong
        model = pin.buildModelFromXML(first.xml)
        self.model, self.data = model, model.createData()
        self.frame_id = find_frame(model, frame)
        chain = chain_joints(model, self.frame_id)
        chain = [j for j in chain if model.joints[j].nv > 0]
        if len(chain) not in (4, 5):
            raise OutsideArmClass("four joints and a roll", f"the chain to {frame!r} has {len(chain)} moving joints "
                                  "(" + ", ".join(model.names[j] for j in chain) + "); four arm joints and at most "
                                  "one wrist roll are needed")
        self.arm_joints = tuple(model.names[j] for j in chain[:4])
        self.roll_joint = model.names[chain[4]] if len(chain) == 5 else None
        self.roll_lower, self.roll_upper = -math.inf, math.inf
        lock = {}
        if self.roll_joint is not None:
            j = chain[4]
            if model.joints[j].nq != 1 and model.joints[j].shortname() not in ("JointModelRUBX", "JointModelRUBY",
                                                                                  "JointModelRUBZ"):
                raise OutsideArmClass("a revolute wrist roll", f"joint {self.roll_joint!r} is not revolute")
            if model.joints[j].nq == 1:
                self.roll_lower = float(model.lowerPositionLimit[model.joints[j].idx_q])
                self.roll_upper = float(model.upperPositionLimit[model.joints[j].idx_q])
            lock = {self.roll_joint: 0.0 if self.roll_lower <= 0.0 <= self.roll_upper else self.roll_lower}
        robot = load(urdf, frame=frame, lock=lock) if lock else first
        family = robot.family
        if family is None:
            raise robot.arm_error or OutsideArmClass("structure", "no arm was detected")
        self._ref = family
        self._families: dict[float, ArmFamily] = {}
        self._calibrate(chain)

    # ------------------------------------------------------------------------- Pinocchio at a configuration

    def full_q(self, q4, roll: float = 0.0) -> np.ndarray:
        """The full model's q for the arm's four angles ``q4`` [rad] and the roll [rad] (the other joints at 0)."""
        q = pin.neutral(self.model)
        names = self.arm_joints + ((self.roll_joint,) if self.roll_joint else ())
        values = list(q4) + ([roll] if self.roll_joint else [])
        for name, value in zip(names, values, strict=True):
            set_angle(self.model, q, name, float(value))
        return q

    def pose(self, q: np.ndarray) -> pin.SE3:
        """The tool frame's placement in the world for the full model's ``q``."""
        pin.framesForwardKinematics(self.model, self.data, q)
        return self.data.oMf[self.frame_id].copy()

    def _calibrate(self, chain: list[int]) -> None:
        """The tool point's circle about the roll axis and the orientation model, checked against Pinocchio."""
        ref, m, d = self._ref, self.model, self.data
        rb = ref.rotation
        points = [self.pose(self.full_q(np.zeros(4), r)).translation for r in (0.0, math.pi / 2, math.pi)]
        self._centre = (points[0] + points[2]) / 2.0
        self._cos, self._sin = points[0] - self._centre, points[1] - self._centre
        pin.framesForwardKinematics(m, d, self.full_q(np.zeros(4), 0.0))
        self._wrist = (d.oMi[chain[3]].translation - ref.origin) @ rb
        g = ref.geometry
        zero4 = -np.array(g.offsets) / np.array(g.signs)  # every planar angle 0
        place = self.pose(self.full_q(zero4, 0.0))
        self._m0 = rb.T @ place.rotation
        if self.roll_joint is not None:
            axis = joint_axis(m, chain[4])
            self._roll_axis = rb.T @ (d.oMi[chain[4]].rotation @ axis)
            self._roll_axis /= np.linalg.norm(self._roll_axis)
        else:
            self._roll_axis = None
        rng = np.random.default_rng(0)
        probes = [(rng.uniform(-math.pi, math.pi, 4), float(rng.uniform(-math.pi, math.pi))) for _ in range(4)]
        for kz in (1.0, -1.0):
            for kn in (1.0, -1.0):
                self._k, self._n = np.array([0.0, 0.0, kz]), np.array([0.0, kn, 0.0])
                worst = max(rotation_angle(self.base_rotation(q4, r), rb.T @ self.pose(self.full_q(q4, r)).rotation)
                            for q4, r in probes)
                if worst <= 1e-8:
                    return
        raise OutsideArmClass("orientation model", "the tool's rotation is not Rot(z, t1) Rot(y, pitch) Rot(roll) M "
                              "on this chain (the roll axis is not after the pitch joints)")

    # ------------------------------------------------------------------------- the closed form at a roll

    def family(self, roll: float) -> ArmFamily:
        """The arm's closed form with the roll held at ``roll`` [rad] (cached per value)."""
        if self.roll_joint is None:
            return self._ref
        fam = self._families.get(roll)
        if fam is not None:
            return fam
        ref, g = self._ref, self._ref.geometry
        tool = (self._centre + self._cos * math.cos(roll) + self._sin * math.sin(roll) - ref.origin) @ ref.rotation
        dx, dz = tool[0] - self._wrist[0], tool[2] - self._wrist[2]
        o = g.offsets
        geometry = dataclasses.replace(g, a4=math.hypot(dx, dz), lateral=float(tool[1]),
                                       offsets=(o[0], o[1], o[2], math.atan2(dz, dx) - o[1] - o[2]))
        fam = ArmFamily(geometry, ref.rotation, ref.origin, ref.lower, ref.upper, ref.q_index, ref.neutral)
        if len(self._families) >= _CACHE:
            self._families.pop(next(iter(self._families)))
        self._families[roll] = fam
        return fam

    def base_rotation(self, q4, roll: float) -> np.ndarray:
        """The tool's rotation (3, 3) in the base frame from the orientation model."""
        t1, t2, t3, t4 = self._ref.geometry.planar_angles(np.asarray(q4, dtype=float))
        r = _rot(self._k, t1) @ _rot(self._n, t2 + t3 + t4)
        if self._roll_axis is not None:
            r = r @ _rot(self._roll_axis, roll)
        return r @ self._m0

    def clamp_roll(self, roll: float) -> float:
        """``roll`` [rad] moved into the roll's limits (the nearest angle on the circle)."""
        if self.roll_joint is None:
            return 0.0
        if self.roll_upper - self.roll_lower >= TAU:
            return float(roll)
        return _clamp_angle(float(roll), self.roll_lower, self.roll_upper)

    # ------------------------------------------------------------------------- solving

    def solve(self, point, rotation, seed4, roll: float, *, free_roll: bool = True) -> PoseAnswer:
        """The in-limit answer for the world ``point`` (3,) [m], nearest ``seed4`` (4,) [rad].

        ``rotation`` (3, 3) world: the pitch and roll whose orientation is nearest it; None: the roll
        held at ``roll`` [rad] (clamped into its limits) and the member nearest the seed; ``free_roll`` False
        holds the roll with a rotation too (only the pitch follows it). A point
        out of reach or outside the limits gives the nearest reachable point's answer (``saturated``).
        """
        point = np.asarray(point, dtype=float)
        seed4 = np.asarray(seed4, dtype=float)
        roll = self.clamp_roll(roll)
        if rotation is None:
            fam = self.family(roll)
            found = fam.best(fam.to_base(point), seed4)
            if found is not None:
                return PoseAnswer(found[0], roll, False, self._miss(fam, found[0], point))
            return self._saturated(point, seed4, roll)
        target = self._ref.rotation.T @ np.asarray(rotation, dtype=float)
        found = []
        for start in [roll] + (self._roll_guesses(point, target) if free_roll else []):
            answer = self._fixed_point(point, target, seed4, start, free_roll)
            if answer is not None:
                q4, held = answer
                found.append((rotation_angle(self.base_rotation(q4, held), target), float(np.linalg.norm(q4 - seed4)),
                              q4, held))
                if found[-1][0] <= TIE:  # exact: the held roll's fixed point is the answer
                    break
        if not found:
            return self._saturated(point, seed4, roll)
        least = min(f[0] for f in found)
        _, _, q4, held = min((f for f in found if f[0] <= least + TIE), key=lambda f: f[1])
        return PoseAnswer(q4, held, False, self._miss(self.family(held), q4, point))

    def _fixed_point(self, point, target, seed4, roll: float, free_roll: bool):
        """The roll's fixed point from ``roll`` [rad] (secant steps): (q4, roll) with the position exact, or None."""
        answer = self._oriented(point, target, seed4, roll, free_roll)
        if answer is None:
            return None
        x, h = roll, answer[1] - roll  # x = F(x), F(x) the roll asked for with x held
        before = None
        for _ in range(ROLL_STEPS):
            if abs(h) <= ROLL_TOL:
                break
            nxt = x + h
            if before is not None and h != before[1]:
                secant = x - h * (x - before[0]) / (h - before[1])
                if abs(secant - x) <= 2.0 * abs(h) + 1e-12:  # a wild secant step: the plain one
                    nxt = secant
            nxt = self.clamp_roll(nxt)
            step = self._oriented(point, target, seed4, nxt, free_roll)
            if step is None:
                break
            before, x, answer = (x, h), nxt, step
            h = step[1] - x
        return answer[0], answer[2]

    def _oriented(self, point, target, seed4, roll: float, free_roll: bool = True):
        """With the roll held at ``roll``: (q4, the roll the orientation asks for, roll) of the best member, or None.

        Each shoulder's pitch and roll from the orientation alone bound its branches' error from below;
        a branch without a member there is clamped into its in-limit pitch set (computed only when
        that bound could beat the best member found).
        """
        fam = self.family(roll)
        g = fam.geometry
        p = fam.to_base(point)
        shift = g.offsets[3] - self._ref.geometry.offsets[3]  # the family's pitch minus the orientation model's
        seed_t1 = g.signs[0] * float(seed4[0]) + g.offsets[0]
        best, missing = None, []

        def consider(q4, pitch, rest):
            nonlocal best
            wanted = roll
            if self._roll_axis is not None and free_roll:
                wanted = self.clamp_roll(best_angle(self._roll_axis, _rot(self._n, pitch - shift).T @ rest))
            error = rotation_angle(self.base_rotation(q4, wanted), target)
            gap = float(np.linalg.norm(q4 - seed4))
            if best is None or error < best[0] - TIE or (error <= best[0] + TIE and gap < best[1]):
                best = (error, gap, q4, wanted)

        for back in (False, True):
            plane = base_solve(g, float(p[0]), float(p[1]), float(p[2]), back, seed_t1)
            if plane is None:
                continue
            rest = _rot(self._k, plane[0]).T @ target @ self._m0.T  # Rot(n, pitch) Rot(a, roll), wanted
            if self._roll_axis is None:
                phi = best_angle(self._n, rest)
                bound = rotation_angle(_rot(self._n, phi), rest)
            else:  # the pitch turns the roll axis about n: its angle in the arm plane
                phi = _plane_angle(self._n, rest @ self._roll_axis) - _plane_angle(self._n, self._roll_axis)
                turn = _rot(self._n, phi)
                bound = rotation_angle(turn @ _rot(self._roll_axis, best_angle(self._roll_axis, turn.T @ rest)), rest)
                if not free_roll:
                    bound = 0.0
            phi += shift
            at = fam.members(p, phi, seed4=seed4)
            for branch in BRANCHES:
                if (branch.shoulder == "back") != back:
                    continue
                if branch in at:
                    consider(at[branch], phi, rest)
                else:
                    missing.append((bound, branch, phi, rest))
        spans = None
        for bound, branch, phi, rest in missing:
            if best is not None and bound >= best[0] - TIE:
                continue
            if spans is None:
                spans = fam.intervals(p, seed4=seed4)
            q4, pitch = self._at_interval(fam, p, phi, spans.get(branch, ()), branch, seed4)
            if q4 is not None:
                consider(q4, pitch, rest)
        if best is None:
            return None
        return best[2], best[3], roll

    def _roll_guesses(self, point, target) -> list[float]:
        """The rolls [rad] the orientation asks for with the base turned towards the point (either shoulder)."""
        if self._roll_axis is None:
            return []
        p = self._ref.to_base(point)
        out = []
        for t1 in (math.atan2(p[1], p[0]), math.atan2(-p[1], -p[0])):
            rest = _rot(self._k, t1).T @ target @ self._m0.T
            phi = _plane_angle(self._n, rest @ self._roll_axis) - _plane_angle(self._n, self._roll_axis)
            out.append(self.clamp_roll(best_angle(self._roll_axis, _rot(self._n, phi).T @ rest)))
        return out

    @staticmethod
    def _at_interval(fam: ArmFamily, p, phi: float, spans, branch, seed4):
        """The member of ``branch`` at the in-limit pitch nearest ``phi`` [rad]: (q4, pitch), or (None, None)."""
        best = None
        for lo, hi in spans:
            x = _clamp_angle(phi, lo, hi)
            gap = abs(math.remainder(x - phi, TAU))
            if best is None or gap < best[0]:
                best = (gap, x, lo, hi)
        if best is None:
            return None, None
        _, x, lo, hi = best
        for nudge in (0.0, 1e-9, 1e-7, 1e-5):
            y = min(max(x, lo + nudge), hi - nudge) if hi - lo > 2.0 * nudge else (lo + hi) / 2.0
            q4 = fam.members(p, y, seed4=seed4).get(branch)
            if q4 is not None:
                return q4, y
        return None, None

    def _saturated(self, point, seed4, roll: float) -> PoseAnswer:
        """The answer for the in-limit reachable point nearest ``point`` [m], the roll held at ``roll`` [rad]."""
        fam = self.family(roll)
        q4 = nearest_reachable(fam, fam.to_base(point), seed4)
        return PoseAnswer(q4, roll, True, self._miss(fam, q4, point))

    @staticmethod
    def _miss(fam: ArmFamily, q4, point) -> float:
        return float(np.linalg.norm(fam.to_world(fam.geometry.fk(q4)) - point))


def _plane_angle(n: np.ndarray, v: np.ndarray) -> float:
    """The angle [rad] of ``v`` in the base frame's x-z plane, positive about ``n`` (the pitch axis, +-y)."""
    return math.atan2(-n[1] * v[2], v[0])
