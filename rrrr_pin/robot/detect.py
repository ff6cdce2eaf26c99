"""Structure detection: whether a Pinocchio chain is a base-yaw + three-parallel-pitch arm, and which one.

:func:`detect_arm` reads a model whose chain to the tool frame has exactly four revolute
joints (reduce it first with :func:`reduce_chain`) at its neutral configuration: each
joint's axis in the world (``oMi.rotation`` times the joint's own axis) and a point on it
(``oMi.translation``). The class (what the closed-form family needs) is:

1. joint 1's axis is the base axis;
2. joints 2, 3 and 4 turn about parallel axes (within ``angle_tol`` [rad]);
3. those axes are perpendicular to the base axis (within ``angle_tol``).

Each test that fails raises :class:`~rrrr_pin.errors.OutsideArmClass` naming it and the
angle. The geometry (:class:`~rrrr_pin.kinematics.planar.ArmGeometry`) is then read in a
base frame whose z is the base axis (pointing up where it is near vertical) and whose x,
at q1 = 0, is the arm plane's radial direction towards the tool: the shoulder position
(r0, h0), the lateral offset of the chain, the link vectors (their lengths a2..a4 and
directions, which become the joint zero offsets) and each joint's axis sign. Finally the
closed-form FK of that geometry is compared with Pinocchio's at random configurations;
the largest difference is kept (``fk_error`` [m]): it is what axes that are parallel only
to within the tolerance cost, and what the polish by Newton on the full model removes.
Radians and metres throughout.
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..errors import InvalidInput, OutsideArmClass
from ..kinematics.planar import ArmGeometry

__all__ = ["ANGLE_TOL", "DetectedArm", "SolverChain", "detect_arm", "chain_joints", "find_frame", "reduced_model",
           "reduce_chain", "arm_chain"]

ANGLE_TOL = 1e-3
"""rad: how far from parallel (or perpendicular) detected axes may be (URDFs write pi/2 as 1.5708)."""

_REVOLUTE = ("JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned")
_KINDS = (("RUB", "continuous, as cos and sin"), ("RevoluteUnbounded", "continuous, as cos and sin"),
          ("Planar", "planar"), ("P", "prismatic"), ("FreeFlyer", "free-floating"), ("Spherical", "spherical"))
"""What a URDF calls the Pinocchio joint kinds outside the class (by the prefix after ``JointModel``)."""


@dataclass(frozen=True)
class DetectedArm:
    """A detected arm: its geometry, its base frame in the world, and its four joints.

    Attributes:
        geometry: the closed-form geometry in the base frame.
        rotation: world <- base rotation (3, 3); origin: the base frame's origin in the world [m].
        joint_ids: the four Pinocchio joint indices; q_index: their indices in q.
        names: the four joint names.
        lower, upper: their position limits (4,) [rad] (+-inf where the URDF gives none).
        axis_error: the largest deviation [rad] from parallel / perpendicular found.
        fk_error: the largest |closed-form FK - Pinocchio FK| [m] over the probe configurations.

    """

    geometry: ArmGeometry
    rotation: np.ndarray
    origin: np.ndarray
    joint_ids: tuple[int, ...]
    q_index: tuple[int, ...]
    names: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    axis_error: float
    fk_error: float

    def to_base(self, point) -> np.ndarray:
        """A world point [m] in the base frame."""
        return self.rotation.T @ (np.asarray(point, dtype=float) - self.origin)

    def to_world(self, point) -> np.ndarray:
        """A base-frame point (..., 3) [m] in the world."""
        return np.asarray(point, dtype=float) @ self.rotation.T + self.origin

    def within_limits(self, q, *, slack: float = 1e-9) -> np.ndarray:
        """Whether joint angles (..., 4) [rad] are inside the limits (with ``slack`` [rad])."""
        q = np.asarray(q, dtype=float)
        return np.all((q >= self.lower - slack) & (q <= self.upper + slack), axis=-1)


def chain_joints(model: pin.Model, frame: int) -> list[int]:
    """Joint indices (root first) on the chain from the root to frame ``frame``."""
    joints, j = [], model.frames[frame].parentJoint
    while j > 0:
        joints.append(j)
        j = model.parents[j]
    return joints[::-1]


def find_frame(model: pin.Model, name: str) -> int:
    """Index of the frame ``name``: the link's (BODY frame) where a link and a joint share the name, else the first."""
    if model.existFrame(name, pin.FrameType.BODY):
        return int(model.getFrameId(name, pin.FrameType.BODY))
    return int(model.getFrameId(name))


_RENAMED = " ({kind})"
"""What is appended to a joint or fixed-joint frame's name that a link (or an earlier frame) also has."""


def _unique_copy(model: pin.Model) -> tuple[pin.Model, dict[int, str]]:
    """A copy of ``model`` whose frame names are unique: (copy, joint index -> its original name); or ``model``.

    URDFs such as the SO-100's name a link and a joint alike ("gripper"); Pinocchio's
    ``buildReducedModel`` then refuses the model ("Several frames match the filter"). The
    link keeps its name; the other frames of that name (and the joints they belong to, whose
    names Pinocchio looks frames up by) get `` (joint)`` / `` (fixed_joint)`` appended.
    """
    taken = {frame.name for frame in model.frames}
    if len(taken) == model.nframes and all(model.names[f.parentJoint] == f.name for f in model.frames
                                           if f.type == pin.FrameType.JOINT and f.parentJoint > 0):
        return model, {}  # nothing to rename (the common case): no copy
    copy = model.copy()
    keep: dict[str, int] = {}  # name -> the frame that keeps it: the universe, else the first link, else the first
    for i, frame in enumerate(model.frames):
        first = keep.get(frame.name)
        if first is None or (frame.type == pin.FrameType.BODY and model.frames[first].type != pin.FrameType.BODY
                             and first != 0):
            keep[frame.name] = i
    for i, frame in enumerate(model.frames):
        if keep[frame.name] != i:
            new = base = frame.name + _RENAMED.format(kind=str(frame.type).rsplit(".", 1)[-1].lower())
            count = 2
            while new in taken:
                new, count = f"{base} {count}", count + 1
            taken.add(new)
            changed = copy.frames[i]
            changed.name = new
            copy.frames[i] = changed
    renamed: dict[int, str] = {}
    for frame in copy.frames:  # a joint is named as its joint frame (Pinocchio looks it up so)
        j = frame.parentJoint
        if frame.type == pin.FrameType.JOINT and j > 0 and copy.names[j] != frame.name:
            renamed[j] = copy.names[j]
            copy.names[j] = frame.name
    return copy, renamed


def reduced_model(model: pin.Model, locked, q_ref: np.ndarray, geometries=None):
    """``pinocchio.buildReducedModel`` that also takes models where a link and a joint share a name.

    The reduction runs on a copy with unique frame names (see :func:`_unique_copy`); the free
    joints get their own names back, the frames keep the unique ones (the link keeps its
    name, so a tool frame named after it is the link). Returns what ``buildReducedModel``
    does: the model, or (model, geometry models) when ``geometries`` (a list) is given.
    """
    work, renamed = _unique_copy(model)
    out = (pin.buildReducedModel(work, list(locked), q_ref) if geometries is None
           else pin.buildReducedModel(work, list(geometries), list(locked), q_ref))
    reduced = out if geometries is None else out[0]
    if renamed:
        original = {work.names[j]: name for j, name in renamed.items()}
        for j in range(1, reduced.njoints):
            if reduced.names[j] in original:
                reduced.names[j] = original[reduced.names[j]]
    return out


def reduce_chain(model: pin.Model, frame_name: str, lock: dict[int, float] | None = None, *, keep: int | None = None):
    """The model reduced to the chain to ``frame_name``: (model, locked joint indices of the input model).

    Joints off the chain are locked at their neutral value, those in ``lock`` (joint index ->
    value [rad or m]) at that value, and with ``keep`` only the first ``keep`` unlocked
    revolute joints of the chain stay free (the rest at neutral).
    """
    lock = dict(lock or {})
    frame = find_frame(model, frame_name)
    chain = chain_joints(model, frame)
    q_ref = pin.neutral(model)
    for j, value in lock.items():
        q_ref[model.joints[j].idx_q] = value
    free = [j for j in chain if j not in lock]
    if not free:
        raise InvalidInput("frame", frame_name, "has no joint between it and the root that is not locked: nothing "
                           "moves it; name a frame further along the arm")
    if keep is not None:
        free = free[:keep]
    locked = [j for j in range(1, model.njoints) if j not in free]
    return reduced_model(model, locked, q_ref), locked


def arm_chain(model: pin.Model, frame_name: str, lock: dict[int, float] | None = None):
    """The arm's chain for the closed form: (reduced model, names of the chain joints held at neutral).

    The first four unlocked joints of the chain to the frame stay free. A further unlocked
    joint of the chain is held at its neutral value only when that does not lose a
    position degree of freedom: it must not move the tool point (a wrist roll about an axis
    through the tool, a joint past the tool's own link). Otherwise :class:`OutsideArmClass`
    names it (lock it to use the closed form).
    """
    lock = dict(lock or {})
    frame = find_frame(model, frame_name)
    free = [j for j in chain_joints(model, frame) if j not in lock]
    held = free[4:]
    if held:
        data = model.createData()
        q = pin.neutral(model)
        for j, value in lock.items():
            q[model.joints[j].idx_q] = value
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        tool = data.oMf[frame].translation
        for j in held:
            jac = pin.getFrameJacobian(model, data, frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            lever = float(np.linalg.norm(jac[:3, model.joints[j].idx_v]))
            if lever > 1e-9 * max(1.0, float(np.linalg.norm(tool - data.oMi[j].translation))):
                raise OutsideArmClass("four joints that move the tool",
                                      f"joint {model.names[j]} (the chain's joint {len(free[:4]) + held.index(j) + 1}) "
                                      f"also moves the tool ({lever:.3g} m/rad); the closed form solves four "
                                      f"joints: lock it (--lock {model.names[j]}=VALUE)")
    reduced, _ = reduce_chain(model, frame_name, lock, keep=4)
    return reduced, tuple(model.names[j] for j in held)


@dataclass(frozen=True, repr=False)
class SolverChain:
    """A model without its held joints: what the iterative solvers run on, so those joints never move.

    Attributes:
        model: the chain with the held joints locked at their neutral value.
        frame_id: the tool frame in ``model``.
        q_index: where ``model``'s coordinates are in the full model's q, shape (model.nq,).
        q_fixed: a full q with the held joints at neutral (the other entries are overwritten).

    """

    model: pin.Model
    frame_id: int
    q_index: np.ndarray
    q_fixed: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "_local", threading.local())

    def thread_data(self) -> pin.Data:
        """The calling thread's own ``pinocchio.Data`` of ``model`` (made on first use)."""
        data = getattr(self._local, "data", None)
        if data is None:
            data = self._local.data = self.model.createData()
        return data

    def restrict(self, q) -> np.ndarray:
        """The chain's coordinates of full configurations ``q`` (..., nq_full)."""
        return np.asarray(q, dtype=float)[..., self.q_index]

    def expand(self, q) -> np.ndarray:
        """Full configurations (..., nq_full) from the chain's ``q`` (..., model.nq): held joints at neutral."""
        q = np.asarray(q, dtype=float)
        out = np.broadcast_to(self.q_fixed, q.shape[:-1] + self.q_fixed.shape).copy()
        out[..., self.q_index] = q
        return out

    @classmethod
    def without(cls, model: pin.Model, frame: int, held) -> SolverChain | None:
        """``model`` with the joints ``held`` (indices) locked at neutral, mapped to ``model``'s q; None if none."""
        held = sorted(int(j) for j in held)
        if not held:
            return None
        q_fixed = pin.neutral(model)
        reduced = reduced_model(model, held, q_fixed)
        index = []
        for j in range(1, reduced.njoints):
            joint = model.joints[model.getJointId(reduced.names[j])]
            index.extend(range(joint.idx_q, joint.idx_q + joint.nq))
        return cls(reduced, find_frame(reduced, model.frames[frame].name), np.array(index, dtype=int), q_fixed)


def _kind(shortname: str) -> str:
    short = shortname.removeprefix("JointModel")
    return next((kind for prefix, kind in _KINDS if short.startswith(prefix)), short)


def _axis(model: pin.Model, data: pin.Data, j: int) -> np.ndarray:
    """Joint ``j``'s axis (unit, world) at the configuration of ``data``."""
    jac = pin.getJointJacobian(model, data, j, pin.ReferenceFrame.LOCAL)
    local = jac[3:, model.joints[j].idx_v]
    return data.oMi[j].rotation @ (local / np.linalg.norm(local))


def _angle(a: np.ndarray, b: np.ndarray) -> float:
    """Angle [rad] between two unit vectors, sign-blind (0 when parallel or antiparallel)."""
    return math.atan2(float(np.linalg.norm(np.cross(a, b))), abs(float(a @ b)))


def detect_arm(model: pin.Model, frame: int, *, angle_tol: float = ANGLE_TOL) -> DetectedArm:
    """Detect the base-yaw + three-parallel-pitch structure of ``model``'s chain to ``frame``.

    ``model`` must have exactly four one-DOF revolute joints, forming the chain to the
    frame (see :func:`reduce_chain`). Raises :class:`OutsideArmClass` naming the failed test.
    """
    joints = chain_joints(model, frame)
    kinds = [model.joints[j].shortname() for j in joints]
    names = tuple(model.names[j] for j in joints)
    if len(joints) != 4 or model.nq != 4 or any(k not in _REVOLUTE for k in kinds):
        described = ", ".join(f"{n} ({k.removeprefix('JointModel')})" for n, k in zip(names, kinds, strict=True))
        odd = [f"{n} is {_kind(k)} ({model.joints[j].nq} coordinate{'s' * (model.joints[j].nq != 1)})"
               for j, n, k in zip(joints, names, kinds, strict=True) if k not in _REVOLUTE]
        found = f"{len(joints)} joints" if len(joints) != 4 or not odd else "four joints, not all revolute"
        raise OutsideArmClass("four revolute joints", f"the chain to the tool frame has {found} ({described or 'none'})"
                              f"{'; ' + ', '.join(odd) if odd else ''}; the closed form needs four revolute "
                              f"(one-angle) joints")
    data = model.createData()
    q0 = pin.neutral(model)
    pin.computeJointJacobians(model, data, q0)
    pin.updateFramePlacements(model, data)
    axes = [_axis(model, data, j) for j in joints]
    points = [data.oMi[j].translation.copy() for j in joints]
    tool = data.oMf[frame].translation.copy()
    error = 0.0
    for k in (2, 3):
        off = _angle(axes[k], axes[1])
        error = max(error, off)
        if off > angle_tol:
            raise OutsideArmClass("parallel pitch axes", f"joint {k + 1}'s axis ({names[k]}) is {off:.3g} rad from "
                                  f"joint 2's ({names[1]}); parallel within {angle_tol:g} rad is needed")
    for k in (1, 2, 3):
        off = abs(math.pi / 2 - _angle(axes[k], axes[0]))
        error = max(error, off)
        if off > angle_tol:
            raise OutsideArmClass("pitch axes perpendicular to the base axis",
                                  f"joint {k + 1}'s axis ({names[k]}) is {math.pi / 2 - off:.3g} rad from the base "
                                  f"axis ({names[0]}); perpendicular within {angle_tol:g} rad is needed")
    z = axes[0] * (1.0 if axes[0][2] >= 0.0 else -1.0)  # the base axis, up where it can be
    s1 = 1.0 if axes[0] @ z > 0.0 else -1.0
    n = axes[1] - (axes[1] @ z) * z  # the pitch direction, made exactly perpendicular
    n /= np.linalg.norm(n)
    origin = points[0]  # on the base axis: joint 1's origin
    u = np.cross(z, n)
    reach_points = (points[1], points[2], points[3], tool)
    radial = [(p - origin) @ u for p in reach_points]
    if radial[-1] < 0.0 or (radial[-1] == 0.0 and next((r for r in radial[::-1] if r != 0.0), 0.0) < 0.0):
        n, u = -n, -u  # x towards the tool at q = 0: the arm's "front"
    signs = [s1] + [1.0 if axes[k] @ n > 0.0 else -1.0 for k in (1, 2, 3)]
    y = np.cross(z, u)
    rotation = np.column_stack([u, y, z])
    plane = [((p - origin) @ u, (p - origin) @ z) for p in reach_points]
    vectors = [(plane[k + 1][0] - plane[k][0], plane[k + 1][1] - plane[k][1]) for k in range(3)]
    lengths = [math.hypot(*v) for v in vectors]
    if min(lengths) <= 1e-9 * max(max(lengths), 1e-300):
        which = ("shoulder to elbow", "elbow to wrist", "wrist to tool")[int(np.argmin(lengths))]
        raise OutsideArmClass("three links", f"the {which} link has no length in the arm plane "
                              f"({min(lengths):.3g} m); the closed form needs three links")
    beta = [math.atan2(v[1], v[0]) for v in vectors]
    geometry = ArmGeometry(
        lengths[0], lengths[1], lengths[2], r0=plane[0][0], h0=plane[0][1], lateral=float((tool - origin) @ y),
        signs=tuple(signs), offsets=(0.0, beta[0], beta[1] - beta[0], beta[2] - beta[1]))
    idx = tuple(model.joints[j].idx_q for j in joints)
    lower = np.array([model.lowerPositionLimit[i] for i in idx])
    upper = np.array([model.upperPositionLimit[i] for i in idx])
    detected = DetectedArm(geometry, rotation, origin, tuple(joints), idx, names, lower, upper, error, 0.0)
    return _with_fk_error(model, data, frame, detected)


def _with_fk_error(model, data, frame: int, arm: DetectedArm) -> DetectedArm:
    """``arm`` with its fk_error: the largest closed-form vs Pinocchio FK difference at probe q [m]."""
    rng = np.random.default_rng(0)
    worst = 0.0
    for q in rng.uniform(-math.pi, math.pi, (16, 4)):
        full = pin.neutral(model)
        full[list(arm.q_index)] = q
        pin.framesForwardKinematics(model, data, full)
        mine = arm.to_world(arm.geometry.fk(q))
        worst = max(worst, float(np.linalg.norm(mine - data.oMf[frame].translation)))
    bound = 1e-9 * max(1.0, arm.geometry.reach) + 10.0 * arm.axis_error * arm.geometry.reach
    if worst > bound:
        raise OutsideArmClass("closed-form FK", f"the detected geometry misses Pinocchio's FK by {worst:.3g} m "
                              f"(allowed {bound:.3g} m); the chain is not a base-yaw + parallel-pitch arm")
    return DetectedArm(**{**arm.__dict__, "fk_error": worst})
