"""The paper's own arm in a Pinocchio model: four revolute joints in one chain that follow its DH table (Table 1).

:func:`paper_links` reads the link lengths [m] of such a model back from its joint
placements and checks it against eq. 1 at probe configurations; :func:`check_rrrr` and
:func:`links_from_model` are its steps. Radians and metres.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..errors import InvalidLinkLengths, InvalidURDF
from ..kinematics.dh import LinkLengths, fk_position

__all__ = ["check_rrrr", "links_from_model", "paper_links"]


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


def paper_links(model: pin.Model, frame: int, source: str) -> LinkLengths:
    """The link lengths [m] of a model that follows the paper's DH table; InvalidURDF saying why not."""
    check_rrrr(model, source)
    if model.frames[frame].parentJoint != model.njoints - 1:
        parent = model.names[model.frames[frame].parentJoint]
        raise InvalidURDF(source, f"frame {model.frames[frame].name!r} must follow the last joint, not {parent}")
    try:
        links = links_from_model(model, frame)
    except InvalidLinkLengths as exc:
        raise InvalidURDF(source, f"does not give an RRRR arm: {exc}") from None
    _check_kinematics(model, frame, links, source)
    return links
