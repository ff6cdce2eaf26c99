"""Loading the arm into Pinocchio, and the endpoint's position and Jacobian on its data.

Following Pinocchio, model and data are created once and passed explicitly to every
function; nothing here keeps hidden state. Radians and metres throughout.
"""

from __future__ import annotations

import contextlib
import os
import re
import tempfile
import threading
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin
from lxml import etree

from ..checks import as_vector
from ..errors import InvalidInput, InvalidLinkLengths, InvalidURDF, UnknownFrame
from ..kinematics.dh import PAPER_LINKS, LinkLengths, fk_position
from .urdf import DEFAULT_URDF, ENDPOINT_FRAME, urdf_string

__all__ = [
    "Robot",
    "load",
    "frame_id",
    "check_rrrr",
    "endpoint_position",
    "endpoint_jacobian",
    "links_from_model",
]


@dataclass(frozen=True)
class Robot:
    """What :func:`load` gives: the Pinocchio model, a data for it, geometry and the endpoint.

    Attributes:
        model: ``pinocchio.Model`` (nq = 4 for the RRRR arm).
        data: a ``pinocchio.Data`` of ``model``; make more with ``model.createData()``.
        visual_model, collision_model: ``pinocchio.GeometryModel`` of the URDF's geometry.
        frame_id: index of the ``endpoint`` frame in ``model.frames``.
        links: the link lengths read back from the model [m].
        source: where the URDF came from (a path, or ``"<generated>"``).
        xml: the URDF text.

    """

    model: pin.Model
    data: pin.Data
    visual_model: pin.GeometryModel
    collision_model: pin.GeometryModel
    frame_id: int
    links: LinkLengths
    source: str
    xml: str


def frame_id(model: pin.Model, name: str) -> int:
    """Index of frame ``name`` in ``model``; :class:`UnknownFrame` if it has none."""
    if not model.existFrame(name):
        raise UnknownFrame(name, [frame.name for frame in model.frames])
    return int(model.getFrameId(name))


def check_rrrr(model: pin.Model, source: str) -> None:
    """Raise :class:`InvalidURDF` unless ``model`` is a serial chain of exactly four revolute joints.

    Revolute joints are one-DOF rotations (Pinocchio ``RX/RY/RZ`` or unaligned
    revolute); continuous joints (nq = 2 per joint), prismatic and others are refused.
    """
    joints = [model.joints[i] for i in range(1, model.njoints)]
    kinds = [joint.shortname() for joint in joints]
    names = [model.names[i] for i in range(1, model.njoints)]
    revolute = {"JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned"}
    bad = [f"{name} ({kind})" for name, kind in zip(names, kinds, strict=True) if kind not in revolute]
    if bad:
        raise InvalidURDF(source, f"joints must all be revolute; not revolute: {', '.join(bad)}")
    if len(joints) != 4:
        raise InvalidURDF(source, f"needs exactly 4 revolute joints, found {len(joints)}: {names}")
    for i in range(2, model.njoints):
        if model.parents[i] != i - 1:
            parent = model.names[model.parents[i]]
            raise InvalidURDF(source, f"joints must form one chain; {model.names[i]} hangs from {parent}")


def links_from_model(model: pin.Model, endpoint: int) -> LinkLengths:
    """Read the link lengths [m] back from an RRRR model's joint placements.

    a1 is the height of joint 2 above joint 1, a2 and a3 the distances between joints
    2-3 and 3-4, a4 the distance from joint 4 to the endpoint frame.
    """
    # The placement of joint i+1 in joint i's frame (and of the endpoint in joint 4's) is
    # the vector between them, whatever the joint angles; its norm is the link length.
    offsets = [model.jointPlacements[i].translation for i in range(2, 5)]
    offsets.append(model.frames[endpoint].placement.translation)
    return LinkLengths(*(float(np.linalg.norm(offset)) for offset in offsets))


def _check_xml(xml: str, source: str) -> None:
    """Refuse text that is not well-formed XML with a <robot> root, before urdfdom sees it."""
    try:
        root = etree.fromstring(xml.encode("utf-8"), etree.XMLParser(resolve_entities=False, no_network=True))
    except etree.XMLSyntaxError as exc:
        raise InvalidURDF(source, f"is not well-formed XML ({exc})") from None
    if root.tag != "robot":
        raise InvalidURDF(source, f"is XML but not URDF: its root element is <{root.tag}>, not <robot>")


_STDERR_LOCK = threading.Lock()


@contextlib.contextmanager
def _captured_stderr(log: list[str]):
    """Collect what C++ code (urdfdom's console_bridge) writes to file descriptor 2 into ``log``.

    A library must not print; urdfdom explains a rejected file only there, so the
    lines are kept and the first error is put in the exception's message instead.
    """
    with _STDERR_LOCK, tempfile.TemporaryFile(mode="w+b") as sink:
        try:
            saved = os.dup(2)
        except OSError:  # no file descriptor 2 at all: nothing to capture
            yield
            return
        try:
            os.dup2(sink.fileno(), 2)
            yield
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            sink.seek(0)
            log.extend(sink.read().decode("utf-8", "replace").splitlines())


def _reason(exc: Exception, log: list[str]) -> str:
    """The most telling one-line reason: urdfdom's first ``Error:`` line, else the exception's."""
    for line in log:
        match = re.match(r"\s*Error:\s*(.+)", line)
        if match:
            return match.group(1).strip()
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


_PROBES = np.array(
    [[0.0, 0.0, 0.0, 0.0], [0.3, -0.7, 1.1, 0.4], [-2.0, 1.3, -0.6, 2.5], [1.0, 2.9, -2.2, -1.4]]
)
"""Joint angles [rad] at which a loaded arm must agree with the paper's FK (eq. 1)."""


def _check_kinematics(model: pin.Model, endpoint: int, links: LinkLengths, source: str) -> None:
    """Refuse an arm whose joint axes or offsets do not follow the DH table (Table 1).

    Four revolute joints with the right distances are not enough: the closed-form
    solvers (family, geometric) and the validation assume eq. 1 holds for this model.
    """
    data = model.createData()
    for q in _PROBES:
        pin.framesForwardKinematics(model, data, q)
        miss = float(np.linalg.norm(data.oMf[endpoint].translation - fk_position(q, links)))
        if miss > 1e-9 * links.reach:
            raise InvalidURDF(source, f"does not follow the paper's DH table (Table 1): at q = {q.tolist()} rad "
                              f"its endpoint is {miss:.3g} m from eq. 1 with links {list(links.as_tuple())} m")


def _build(xml: str, source: str, directory: str | None) -> Robot:
    _check_xml(xml, source)
    log: list[str] = []
    try:
        with _captured_stderr(log):
            model = pin.buildModelFromXML(xml)
    except (RuntimeError, ValueError) as exc:
        raise InvalidURDF(source, f"is not a valid URDF ({_reason(exc, log)})") from None
    check_rrrr(model, source)
    if not model.existFrame(ENDPOINT_FRAME):
        raise InvalidURDF(source, f"has no frame named {ENDPOINT_FRAME!r} (a link or fixed joint)")
    endpoint = int(model.getFrameId(ENDPOINT_FRAME))
    if model.frames[endpoint].parentJoint != model.njoints - 1:
        parent = model.names[model.frames[endpoint].parentJoint]
        raise InvalidURDF(source, f"frame {ENDPOINT_FRAME!r} must follow the last joint, not {parent}")
    try:
        links = links_from_model(model, endpoint)
    except InvalidLinkLengths as exc:
        raise InvalidURDF(source, f"does not give an RRRR arm: {exc}") from None
    _check_kinematics(model, endpoint, links, source)
    dirs = [directory] if directory else []
    log.clear()
    try:
        with _captured_stderr(log):
            visual = pin.buildGeomFromUrdfString(model, xml, pin.GeometryType.VISUAL, package_dirs=dirs)
            collision = pin.buildGeomFromUrdfString(model, xml, pin.GeometryType.COLLISION, package_dirs=dirs)
    except (RuntimeError, ValueError) as exc:
        raise InvalidURDF(source, f"geometry cannot be loaded ({_reason(exc, log)})") from None
    return Robot(
        model=model,
        data=model.createData(),
        visual_model=visual,
        collision_model=collision,
        frame_id=endpoint,
        links=links,
        source=source,
        xml=xml,
    )


def load(urdf: str | Path | None = None, *, links: LinkLengths | None = None) -> Robot:
    """Load the RRRR arm into Pinocchio.

    Args:
        urdf: path of a URDF file. Default: the committed ``robots/.../rrrr.urdf``
            (the paper's arm), unless ``links`` is given. Where that file is not
            installed (a wheel install), the paper's URDF is generated in memory.
        links: link lengths [m] (a LinkLengths or four numbers); the URDF is then
            generated in memory. Not with ``urdf``.

    Raises:
        InvalidURDF: a missing or unreadable file, malformed XML, joints other than
            four revolute ones in one chain, or no ``endpoint`` frame after the last joint.
        InvalidInput: both ``urdf`` and ``links`` given.

    """
    if urdf is not None and links is not None:
        raise InvalidInput("urdf", str(urdf), "cannot be given together with links; give one of them")
    if links is not None:
        if not isinstance(links, LinkLengths):
            links = LinkLengths.from_sequence(links)
        return _build(urdf_string(links), "<generated>", None)
    if urdf is None and not DEFAULT_URDF.is_file():
        return _build(urdf_string(PAPER_LINKS), "<generated>", None)
    path = Path(urdf) if urdf is not None else DEFAULT_URDF
    try:
        xml = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InvalidURDF(str(path), "does not exist") from None
    except IsADirectoryError:
        raise InvalidURDF(str(path), "is a directory") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InvalidURDF(str(path), f"cannot be read ({exc})") from None
    return _build(xml, str(path), str(path.parent))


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
