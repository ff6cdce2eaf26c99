"""Reading a URDF into Pinocchio safely: bounded input, XML checks, urdfdom's messages kept.

A library must not print, and a bad file must give one clear error: the text is read only
from a regular file of at most :data:`MAX_URDF_BYTES`, checked to be well-formed XML with a
``<robot>`` root (entities not resolved, no network) and at most :data:`MAX_URDF_JOINTS` joints
(:data:`MAX_MOVING_JOINTS` that move)
before urdfdom sees it, and what urdfdom writes to stderr is captured and its first error put in
the exception's message.
"""

from __future__ import annotations

import contextlib
import math
import os
import re
import stat
import tempfile
import threading
from pathlib import Path

import pinocchio as pin
from lxml import etree

from ..errors import InvalidURDF, RrrrPinError

__all__ = ["MAX_URDF_BYTES", "MAX_URDF_JOINTS", "MAX_MOVING_JOINTS", "MAX_URDF_OFFSET", "check_offsets",
           "read_urdf", "check_xml", "captured_stderr", "reason", "build_model",
           "refused_by_pinocchio", "continuous_as_revolute"]

MAX_URDF_BYTES = 16 * 1024 * 1024
"""The largest URDF file read [bytes] (the largest published robot descriptions are under 2 MB)."""

MAX_URDF_JOINTS = 1024
"""The most ``<joint>`` elements a URDF may have, fixed ones included. Counted in the XML before Pinocchio parses
it: its parser recurses once per joint of a chain and overflows the stack on a long one (4,000 joints)."""
MAX_MOVING_JOINTS = 100
"""The most joints that move (not ``fixed``) a URDF may have (humanoids with hands have under 100): a Pinocchio
Data grows with their cube (20 MB at 64, 140 MB at 128, 1 GB at 250), and loading makes a few."""


MAX_URDF_OFFSET = 1e150
"""The largest distance a joint or frame origin may lie from its parent [m]: squares of such distances stay finite.

Beyond it the solvers' arithmetic overflows (1e300 m: the SVD of the Jacobian fails). Arms of 1e6 m are solved."""


def read_urdf(path: Path) -> str:
    """The text of the URDF file ``path``: a regular, readable UTF-8 file of at most MAX_URDF_BYTES.

    Raises :class:`InvalidURDF` naming the path and the reason (missing, a directory, a
    device or FIFO such as /dev/zero, too large, unreadable, not UTF-8, or an empty name).
    """
    if str(path) in ("", "."):
        raise InvalidURDF(repr(str(path)), "is not a file name")
    try:
        info = path.stat()
    except FileNotFoundError:
        raise InvalidURDF(str(path), "does not exist") from None
    except OSError as exc:
        raise InvalidURDF(str(path), f"cannot be read ({exc.strerror})") from None
    if stat.S_ISDIR(info.st_mode):
        raise InvalidURDF(str(path), "is a directory")
    if not stat.S_ISREG(info.st_mode):
        raise InvalidURDF(str(path), "is not a regular file (a device, FIFO or socket)")
    if info.st_size > MAX_URDF_BYTES:
        raise InvalidURDF(str(path), f"is {info.st_size} bytes, over the {MAX_URDF_BYTES} byte limit")
    try:
        with open(path, "rb") as handle:
            data = handle.read(MAX_URDF_BYTES + 1)
    except OSError as exc:
        raise InvalidURDF(str(path), f"cannot be read ({exc.strerror})") from None
    if len(data) > MAX_URDF_BYTES:
        raise InvalidURDF(str(path), f"is over the {MAX_URDF_BYTES} byte limit")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InvalidURDF(str(path), f"cannot be read ({exc})") from None


XACRO_HINT = "expand it with xacro first (xacro FILE > FILE.urdf)"
"""What the message of a refused xacro file adds."""


def _looks_like_xacro(xml: str, source: str) -> bool:
    return str(source).lower().endswith(".xacro") or "xmlns:xacro" in xml or "<xacro:" in xml


def _hint(xml: str, source: str) -> str:
    return f"; it looks like xacro: {XACRO_HINT}" if _looks_like_xacro(xml, source) else ""


def check_xml(xml: str, source: str) -> None:
    """Refuse text that is not well-formed XML with a <robot> root, before urdfdom sees it.

    A xacro file (``<xacro:...>`` elements, or a ``.xacro`` name that fails) is refused with
    the hint to expand it first.
    """
    try:
        root = etree.fromstring(xml.encode("utf-8"), etree.XMLParser(resolve_entities=False, no_network=True))
    except etree.XMLSyntaxError as exc:
        raise InvalidURDF(source, f"is not well-formed XML ({exc}){_hint(xml, source)}") from None
    if root.tag != "robot":
        raise InvalidURDF(source, f"is XML but not URDF: its root element is <{root.tag}>, not <robot>"
                                  f"{_hint(xml, source)}")
    xacro = sorted({etree.QName(el).localname for el in root.iter()
                    if isinstance(el.tag, str) and "xacro" in (etree.QName(el).namespace or "")})
    if xacro:
        shown = ", ".join(f"<xacro:{name}>" for name in xacro[:3])
        raise InvalidURDF(source, f"is a xacro file, not URDF (it has {shown} elements): {XACRO_HINT}")
    joints = list(root.iterchildren("joint"))
    if len(joints) > MAX_URDF_JOINTS:
        raise InvalidURDF(source, f"has {len(joints):,} joints, over the cap of {MAX_URDF_JOINTS:,}")
    moving = sum(1 for joint in joints if joint.get("type") != "fixed")
    if moving > MAX_MOVING_JOINTS:
        raise InvalidURDF(source, f"has {moving:,} joints that move, over the cap of {MAX_MOVING_JOINTS} (the memory "
                          "of a Pinocchio Data grows with their cube)")


_STDERR_LOCK = threading.Lock()


@contextlib.contextmanager
def captured_stderr(log: list[str]):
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


def reason(exc: Exception, log: list[str]) -> str:
    """The most telling one-line reason: urdfdom's first ``Error:`` line, else the exception's."""
    for line in log:
        match = re.match(r"\s*Error:\s*(.+)", line)
        if match:
            return match.group(1).strip()
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__




def build_model(xml: str, source: str) -> pin.Model:
    """The Pinocchio model of URDF text ``xml``; :class:`InvalidURDF` with urdfdom's reason otherwise."""
    check_xml(xml, source)
    log: list[str] = []
    try:
        with captured_stderr(log):
            model = pin.buildModelFromXML(xml)
    except (RuntimeError, ValueError, IndexError) as exc:
        raise InvalidURDF(source, f"is not a valid URDF ({reason(exc, log)}){_hint(xml, source)}") from None
    check_offsets(model, source)
    return model


def check_offsets(model: pin.Model, source: str) -> None:
    """Refuse a model whose joint or frame origins are not finite or over :data:`MAX_URDF_OFFSET` [m] away."""
    placed = [(f"joint {name!r}", placement) for name, placement in zip(model.names, model.jointPlacements)]
    placed += [(f"frame {frame.name!r}", frame.placement) for frame in model.frames]
    for what, placement in placed:
        offset = [float(v) for v in placement.translation]
        size = math.sqrt(sum(v * v for v in offset)) if all(math.isfinite(v) for v in offset) else math.inf
        if not size <= MAX_URDF_OFFSET:
            shown = ", ".join(f"{v:g}" for v in offset)
            raise InvalidURDF(source, f"has {what} at [{shown}] m from its parent, over the cap of "
                                      f"{MAX_URDF_OFFSET:g} m (or not finite)")


@contextlib.contextmanager
def refused_by_pinocchio(source: str):
    """What Pinocchio raises on a model it parsed (RuntimeError, ValueError, IndexError) as :class:`InvalidURDF`.

    rrrr-pin's own errors (some of which are ValueErrors) pass unchanged.
    """
    try:
        yield
    except RrrrPinError:
        raise
    except (RuntimeError, ValueError, IndexError) as exc:
        raise InvalidURDF(source, f"cannot be loaded by Pinocchio ({reason(exc, [])})") from None


def continuous_as_revolute(xml: str) -> str:
    """URDF text whose ``continuous`` joints are ``revolute`` ones limited to [-pi, pi] rad (one turn).

    Pinocchio gives a continuous joint two coordinates (cos, sin); as a revolute joint of one
    full turn it has one angle [rad], like every other joint: it is printed, given to ``fk``,
    locked and detected as one angle, and every configuration of the joint is still reachable.
    Text that is not well-formed is returned unchanged (:func:`build_model` says why).
    """
    if "continuous" not in xml:
        return xml
    try:
        root = etree.fromstring(xml.encode("utf-8"), etree.XMLParser(resolve_entities=False, no_network=True))
    except (etree.XMLSyntaxError, ValueError):
        return xml
    changed = False
    for joint in root.iter("joint"):
        if joint.get("type") != "continuous" or joint.getparent() is not root:
            continue
        joint.set("type", "revolute")
        limit = joint.find("limit")
        if limit is None:
            limit = etree.SubElement(joint, "limit")
        limit.set("lower", repr(-math.pi))
        limit.set("upper", repr(math.pi))
        for needed in ("effort", "velocity"):
            if limit.get(needed) is None:
                limit.set(needed, "0")
        changed = True
    return etree.tostring(root, encoding="unicode") if changed else xml
