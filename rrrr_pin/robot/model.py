"""Loading the arm into Pinocchio, and the endpoint's position and Jacobian on its data.

Following Pinocchio, model and data are created once and passed explicitly to every
function; nothing here keeps hidden state. Radians and metres throughout.
"""

from __future__ import annotations

import math
import os
import threading
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..checks import as_vector
from ..errors import InvalidInput, InvalidURDF, OutsideArmClass, UnknownFrame
from ..kinematics.closed_form import ArmFamily
from ..kinematics.dh import PAPER_LINKS, LinkLengths
from ..kinematics.planar import geometry_of
from .detect import DetectedArm, SolverChain, arm_chain, detect_arm, find_frame, reduce_chain, reduced_model
from .drawn import drawn_geometry, mesh_dirs
from .paper_arm import check_rrrr, links_from_model, paper_links  # noqa: F401  (the first two: their old home)
from .parse import build_model, captured_stderr, continuous_as_revolute, read_urdf, reason, refused_by_pinocchio
from .tool import add_tool_point, check_tool_offset
from .urdf import DEFAULT_URDF, ENDPOINT_FRAME, urdf_string

__all__ = [
    "Robot",
    "load",
    "frame_id",
    "endpoint_position",
    "endpoint_jacobian",
]


@dataclass(frozen=True, repr=False)
class Robot:
    """What :func:`load` gives: the Pinocchio model, a data for it, geometry, the tool frame and the arm.

    Attributes:
        model: ``pinocchio.Model`` of the chain from the root to the tool frame (locked joints
            and joints off that chain removed; nq = 4 for the paper's arm).
        data: a ``pinocchio.Data`` of ``model`` for the caller's own use. The solvers do not
            use it: each thread gets its own (:meth:`thread_data`), so threads may share a Robot.
        visual_model, collision_model: ``pinocchio.GeometryModel`` of the URDF's geometry;
            where its meshes do not resolve, links drawn from the joint origins (and no
            collision geometry; see ``geometry_note``).
        frame_id: index of the tool frame in ``model.frames``.
        links: the paper arm's link lengths [m], or None for another arm.
        source: where the URDF came from (a path, or ``"<generated>"``).
        xml: the URDF text.
        arm: the detected base-yaw + three-parallel-pitch structure (the closed forms need
            it), or None; arm_error: why not (an OutsideArmClass), or None.
        arm_q_index: where the arm's four joints are in ``q``.
        joint_names: the solved joints, in the order of ``q``.
        locked: joints held at a given value (name -> rad or m).
        held: joints of the chain held at neutral (e.g. a wrist roll): by the closed forms, and by the
            iterative solvers, which run on ``solver`` (the chain without them; None when none are held).
        geometry_note: one line when meshes could not be loaded (links are then drawn).
        respect_limits: whether solvers keep to the joint limits by default.
        tool_offset: the solved point's offset from the named tool frame (3,) [m, in that frame]; the tool
            frame (``frame_id``) is then that point's, ``<frame>+offset`` (:mod:`rrrr_pin.robot.tool`).

    """

    model: pin.Model
    data: pin.Data
    visual_model: pin.GeometryModel
    collision_model: pin.GeometryModel
    frame_id: int
    links: LinkLengths | None
    source: str
    xml: str
    arm: DetectedArm | None = None
    arm_error: OutsideArmClass | None = None
    arm_q_index: tuple[int, ...] = (0, 1, 2, 3)
    joint_names: tuple[str, ...] = ()
    locked: Mapping[str, float] = field(default_factory=dict)
    held: tuple[str, ...] = ()
    solver: SolverChain | None = None
    geometry_note: str | None = None
    respect_limits: bool = False
    tool_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_local", threading.local())

    def __getstate__(self) -> dict:
        """Everything but the per-thread Data (``pickle`` and ``copy.deepcopy``: Pinocchio 3+ pickles the rest)."""
        state = dict(self.__dict__)
        state.pop("_local", None)
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        object.__setattr__(self, "_local", threading.local())  # each copy makes its threads' Data afresh

    def thread_data(self) -> pin.Data:
        """The calling thread's own ``pinocchio.Data`` of ``model`` (made on first use)."""
        local = self._local
        data = getattr(local, "data", None)
        if data is None:
            data = local.data = self.model.createData()
        return data

    @property
    def frame_name(self) -> str:
        """The tool frame's name."""
        return self.model.frames[self.frame_id].name

    @cached_property
    def family(self) -> ArmFamily | None:
        """The closed form of the arm (:class:`~rrrr_pin.kinematics.closed_form.ArmFamily`), None outside the class.

        Its limits are the URDF's (the paper's generated arm: +-pi); its other joints keep the
        model's neutral configuration.
        """
        arm = self.arm
        if arm is None:
            return None
        return ArmFamily(arm.geometry, arm.rotation, arm.origin, arm.lower, arm.upper, q_index=self.arm_q_index,
                         neutral=pin.neutral(self.model))

    def require_arm(self) -> DetectedArm:
        """The detected arm; raises its :class:`OutsideArmClass` when the chain is not of the class."""
        if self.arm is None:
            raise self.arm_error or OutsideArmClass("structure", "no arm was detected")
        return self.arm

    def __repr__(self) -> str:
        """One line: where the URDF came from, nq, the tool frame and the link lengths [m] or the arm."""
        if self.links is not None:
            links = ", ".join(repr(float(v)) for v in self.links.as_tuple())
            shape = f"links=LinkLengths({links})"
        else:
            shape = "arm=" + ("detected" if self.arm is not None else "outside the closed-form class")
        return f"Robot(source={self.source!r}, nq={self.model.nq}, frame={self.frame_name!r}, {shape})"


def frame_id(model: pin.Model, name: str) -> int:
    """Index of frame ``name`` in ``model`` (the link's where a link and a joint share it); UnknownFrame if none."""
    if not model.existFrame(name):
        raise UnknownFrame(name, [frame.name for frame in model.frames])
    return find_frame(model, name)


def _geometry(model: pin.Model, xml: str, source: str, dirs: list[str], *, strict: bool):
    """(visual, collision, note): the URDF's geometry models; where meshes do not resolve, empty ones and a note.

    ``strict`` (the paper's generated arm, primitives only) raises :class:`InvalidURDF` instead.
    """
    log: list[str] = []
    try:
        with captured_stderr(log):
            visual = pin.buildGeomFromUrdfString(model, xml, pin.GeometryType.VISUAL, package_dirs=dirs)
            collision = pin.buildGeomFromUrdfString(model, xml, pin.GeometryType.COLLISION, package_dirs=dirs)
        return visual, collision, None
    except (RuntimeError, ValueError) as exc:
        if strict:
            raise InvalidURDF(source, f"geometry cannot be loaded ({reason(exc, log)})") from None
        note = f"the URDF's geometry cannot be loaded ({reason(exc, log)}); the links are drawn from the joint origins"
        return pin.GeometryModel(), pin.GeometryModel(), " ".join(note.split())


def _paper_arm(model: pin.Model, links: LinkLengths) -> DetectedArm:
    """The paper's arm as a detected arm: its own geometry, the world as its base frame."""
    return DetectedArm(geometry_of(links), np.eye(3), np.zeros(3), (1, 2, 3, 4), (0, 1, 2, 3),
                       tuple(model.names[1:5]), model.lowerPositionLimit.copy(), model.upperPositionLimit.copy(),
                       0.0, 0.0)


def _check_limits(model: pin.Model, source: str) -> None:
    for j in range(1, model.njoints):
        joint = model.joints[j]
        for i in range(joint.idx_q, joint.idx_q + joint.nq):
            lo, hi = float(model.lowerPositionLimit[i]), float(model.upperPositionLimit[i])
            if lo > hi:
                raise InvalidURDF(source, f"joint {model.names[j]} has its lower limit {lo:g} above its upper "
                                  f"limit {hi:g}")


def _locks(model: pin.Model, lock, source: str) -> dict[int, float]:
    """Joint index -> value [rad or m] of ``lock`` (joint name -> value), checked."""
    out = {}
    for name, value in dict(lock or {}).items():
        # "universe" is Pinocchio's joint 0 (the world), not a joint of the file: it has nothing to lock
        if not isinstance(name, str) or not model.existJointName(name) or model.getJointId(name) == 0:
            names = ", ".join(model.names[1:])
            raise InvalidInput("locked joint", name, f"is not a joint of {source}; its joints: {names}")
        j = model.getJointId(name)
        joint = model.joints[j]
        if joint.nq != 1:
            raise InvalidInput("locked joint", name, f"has {joint.nq} coordinates; only one-coordinate joints lock")
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) or not (
                math.isfinite(value)):
            raise InvalidInput(f"lock value of {name}", value, "must be a finite number (rad or m)")
        lo, hi = float(model.lowerPositionLimit[joint.idx_q]), float(model.upperPositionLimit[joint.idx_q])
        if not lo - 1e-12 <= value <= hi + 1e-12:
            raise InvalidInput(f"lock value of {name}", value, f"is outside its limits [{lo:g}, {hi:g}]")
        out[j] = float(value)
    return out


def _arm_of(full: pin.Model, reduced: pin.Model, frame_name: str, lock: dict[int, float]):
    """(arm, error, q index in ``reduced``, held names): the structure of the chain, mapped into ``reduced``."""
    try:
        chain, held = arm_chain(full, frame_name, lock)
        arm = detect_arm(chain, find_frame(chain, frame_name))
    except OutsideArmClass as exc:
        return None, exc, (), ()
    index = tuple(reduced.joints[reduced.getJointId(name)].idx_q for name in arm.names)
    return arm, None, index, held


def _narrower_than_a_turn(model: pin.Model) -> bool:
    """Whether any joint's position limits [rad] are narrower than (-pi, pi] (the generated arms' default)."""
    return bool(np.any(model.lowerPositionLimit > -math.pi + 1e-9)
                or np.any(model.upperPositionLimit < math.pi - 1e-9))


def _general(xml: str, source: str, dirs: list[str], frame_name: str | None, lock, offset=None) -> Robot:
    """Any URDF: the chain to ``frame_name`` (the link where a link and a joint share it; default ``endpoint``).

    ``offset`` (3,) [m, in that frame]: the solved point is that far from it (None: the frame itself).
    """
    with refused_by_pinocchio(source):
        return _general_robot(xml, source, dirs, frame_name, lock, offset)


def _general_robot(xml: str, source: str, dirs: list[str], frame_name: str | None, lock, offset) -> Robot:
    """:func:`_general` (continuous joints as revolute ones of one turn) before Pinocchio's refusals are translated."""
    full = build_model(continuous_as_revolute(xml), source)
    _check_limits(full, source)
    if frame_name is None:
        if not full.existFrame(ENDPOINT_FRAME):
            raise InvalidURDF(source, f"has no frame named {ENDPOINT_FRAME!r}: name the tool frame "
                              f"(frame=... in Python, --frame NAME on the command line)")
        frame_name = ENDPOINT_FRAME
    if not full.existFrame(frame_name):
        raise UnknownFrame(frame_name, [f.name for f in full.frames])
    locks = _locks(full, lock, source)
    if offset is not None:  # the offset point as the tool frame, before reduction and detection
        frame_name = add_tool_point(full, find_frame(full, frame_name), offset)
    visual, collision, note = _geometry(full, xml, source, mesh_dirs(xml, dirs), strict=False)
    reduced, locked = reduce_chain(full, frame_name, locks)
    q_ref = pin.neutral(full)
    for j, value in locks.items():
        q_ref[full.joints[j].idx_q] = value
    _, (visual, collision) = reduced_model(full, locked, q_ref, [visual, collision])
    frame = find_frame(reduced, frame_name)
    if note is not None:
        visual = drawn_geometry(reduced, frame)
    names = tuple(reduced.names[1:])
    locked_names = {full.names[j]: v for j, v in locks.items()}
    try:
        links = paper_links(reduced, frame, source)
    except InvalidURDF:
        links = None
    if links is not None:
        return Robot(reduced, reduced.createData(), visual, collision, frame, links, source, xml,
                     arm=_paper_arm(reduced, links), joint_names=names, locked=locked_names, geometry_note=note,
                     respect_limits=_narrower_than_a_turn(reduced), tool_offset=offset or (0.0, 0.0, 0.0))
    arm, error, index, held = _arm_of(full, reduced, frame_name, locks)
    return Robot(reduced, reduced.createData(), visual, collision, frame, None, source, xml, arm=arm,
                 arm_error=error, arm_q_index=index or (0, 1, 2, 3), joint_names=names, locked=locked_names,
                 held=held, solver=SolverChain.without(reduced, frame, [reduced.getJointId(name) for name in held]),
                 geometry_note=note, respect_limits=True, tool_offset=offset or (0.0, 0.0, 0.0))


def _build(xml: str, source: str, directory: str | None) -> Robot:
    """The paper's arm from URDF text that must follow its DH table (the generated and default files)."""
    model = build_model(xml, source)
    if not model.existFrame(ENDPOINT_FRAME):
        raise InvalidURDF(source, f"has no frame named {ENDPOINT_FRAME!r} (a link or fixed joint)")
    endpoint = int(model.getFrameId(ENDPOINT_FRAME))
    links = paper_links(model, endpoint, source)
    visual, collision, _ = _geometry(model, xml, source, [directory] if directory else [], strict=True)
    return Robot(model, model.createData(), visual, collision, endpoint, links, source, xml,
                 arm=_paper_arm(model, links), joint_names=tuple(model.names[1:]))


def _package_dirs(package_dirs) -> tuple[str, ...]:
    """``package_dirs`` (one folder or an iterable of them, each a str or os.PathLike) as a tuple of str."""
    if isinstance(package_dirs, (str, os.PathLike)):
        package_dirs = (package_dirs,)
    try:
        dirs = tuple(package_dirs)
    except TypeError:
        raise InvalidInput("package_dirs", package_dirs, "must be a folder or a list of folders") from None
    for d in dirs:
        if not isinstance(d, (str, os.PathLike)):
            raise InvalidInput("package dir", d, "must be a folder (str or os.PathLike)")
    return tuple(os.fspath(d) for d in dirs)


def load(urdf: str | Path | None = None, *, links: LinkLengths | None = None, frame: str | None = None,
         lock: Mapping[str, float] | None = None, package_dirs=(), tool_offset=None) -> Robot:
    """Load an arm into Pinocchio.

    Args:
        urdf: path of a URDF file. Default: the paper's arm (package data), unless ``links``
            is given.
        links: the paper arm's link lengths [m] (a LinkLengths or four numbers); its URDF is
            then generated in memory. Not with ``urdf``.
        frame: the tool frame (default ``"endpoint"``, the paper arm's). With a URDF, the
            chain from the root to this frame is what is solved.
        lock: joints to hold, name -> value [rad for revolute, m for prismatic]. Joints off the
            chain to the frame need no lock (they are held at their neutral value).
        package_dirs: folders where ``package://`` mesh paths are looked up (besides the
            URDF's own folder): one folder or a list of them.
        tool_offset: (dx, dy, dz) [m] in the tool frame: the point at that offset from ``frame`` is what
            reaches the target (and what ``fk`` reports); every method solves for it. The paper's arm
            with an offset is loaded as a URDF arm (its own methods ``paper``/``geometric`` do not apply).

    Returns:
        A :class:`Robot`. Arms of the base-yaw + three-parallel-pitch class get ``arm`` (the
        closed forms); others get ``arm_error`` and are solved by ``newton`` only.

    Raises:
        InvalidURDF: a missing, unreadable, oversized or malformed file, or a frame-less one.
        UnknownFrame: ``frame`` is not in the URDF.
        InvalidInput: both ``urdf`` and ``links``; a bad lock (not a mapping, a joint the file does not
            have, ``"universe"``, a value outside the joint's limits); a ``frame`` that is not a str; a
            ``package_dirs`` that is not folders; a ``tool_offset`` that is not three finite numbers
            or is over 10 m long.

    """
    if urdf is not None and links is not None:
        raise InvalidInput("urdf", str(urdf), "cannot be given together with links; give one of them")
    if urdf is not None and not isinstance(urdf, (str, Path)):
        raise InvalidInput("urdf", urdf, "must be a path (str or pathlib.Path)")
    if frame is not None and not isinstance(frame, str):
        raise InvalidInput("frame", frame, "must be a frame name (str)")
    if lock is not None and not isinstance(lock, Mapping):
        raise InvalidInput("lock", lock, "must be a mapping joint name -> value (e.g. {'j2': 0.0}) [rad or m]")
    package_dirs = _package_dirs(package_dirs)
    offset = None if tool_offset is None else check_tool_offset(tool_offset)
    if offset is not None and not any(offset):
        offset = None  # no offset: the frame itself, exactly as without
    if links is not None or urdf is None:
        if lock:
            raise InvalidInput("lock", dict(lock), "applies to a URDF given as urdf=")
        if frame not in (None, ENDPOINT_FRAME):
            raise InvalidInput("frame", frame, f"must be {ENDPOINT_FRAME!r} for the paper's arm")
        if links is not None:
            if not isinstance(links, LinkLengths):
                links = LinkLengths.from_sequence(links)
            if offset is not None:
                return _general(urdf_string(links), "<generated>", [], ENDPOINT_FRAME, None, offset)
            return _build(urdf_string(links), "<generated>", None)
        if offset is not None:
            xml = read_urdf(DEFAULT_URDF) if DEFAULT_URDF.is_file() else urdf_string(PAPER_LINKS)
            return _general(xml, str(DEFAULT_URDF), [str(DEFAULT_URDF.parent)], ENDPOINT_FRAME, None, offset)
        if not DEFAULT_URDF.is_file():
            return _build(urdf_string(PAPER_LINKS), "<generated>", None)
        return _build(read_urdf(DEFAULT_URDF), str(DEFAULT_URDF), str(DEFAULT_URDF.parent))
    path = Path(urdf)
    xml = read_urdf(path)
    dirs = [str(path.parent), *(str(d) for d in package_dirs)]
    return _general(xml, str(path), dirs, frame, lock, offset)


def _joint_vector(model: pin.Model, q) -> np.ndarray:
    q = as_vector(q, size=model.nq, what="q")
    if q.ndim != 1:
        why = f"must be one configuration of {model.nq} angles, got shape {q.shape}"
        raise InvalidInput("q", q.tolist(), why)
    return q


def check_frame(model: pin.Model, frame: int) -> int:
    """``frame`` as a valid frame index of ``model``; :class:`UnknownFrame` otherwise."""
    if isinstance(frame, bool) or not isinstance(frame, (int, np.integer)) or not 0 <= frame < model.nframes:
        raise UnknownFrame(repr(frame), [frame.name for frame in model.frames])
    return int(frame)


def endpoint_position(model: pin.Model, data: pin.Data, q, frame: int) -> np.ndarray:
    """World position [m] of frame ``frame`` at joint angles ``q`` [rad] (a copy, shape (3,)).

    ``q`` must be one configuration, shape (nq,); ``frame`` an index from :func:`frame_id`.
    """
    q = _joint_vector(model, q)
    frame = check_frame(model, frame)
    pin.forwardKinematics(model, data, q)
    return pin.updateFramePlacement(model, data, frame).translation.copy()


def endpoint_jacobian(model: pin.Model, data: pin.Data, q, frame: int) -> np.ndarray:
    """Translational Jacobian [m/rad] of frame ``frame`` at ``q`` [rad], LOCAL_WORLD_ALIGNED, (3, nv)."""
    q = _joint_vector(model, q)
    frame = check_frame(model, frame)
    jac = pin.computeFrameJacobian(model, data, q, frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    return jac[:3, :].copy()
