"""URDF of the RRRR arm, generated from its DH table with yourdfpy's model classes.

Frames follow the paper's Table 1 (standard DH): joint ``j{i}`` rotates link ``link{i}``
about the z axis of DH frame i-1, and the constant part of row i,
Tz(d_i) Tx(a_i) Rx(alpha_i), is the origin of the next joint. A fixed joint puts the
frame ``endpoint`` (the paper's red star) at the tip of the last link.

Geometry is primitives only (cylinders for links, spheres for joints), so the file
needs no ``package://`` paths and loads as it is in Pinocchio, yourdfpy, urdfdom,
MuJoCo, PyBullet and ikpy. Lengths in metres, angles in radians, masses in kg.
"""

from __future__ import annotations

import math
import re
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..errors import InvalidInput
from ..kinematics.dh import LinkLengths, dh_table

if TYPE_CHECKING:
    from yourdfpy import urdf as yu

__all__ = [
    "DEFAULT_URDF",
    "ENDPOINT_FRAME",
    "JOINT_NAMES",
    "LINK_COLOURS",
    "build_robot",
    "joint_limits",
    "urdf_string",
]

DEFAULT_URDF = Path(str(resources.files(__package__) / "data" / "rrrr.urdf"))
"""The URDF of the paper's arm (links 2, 1, 1, 0.5 m), package data inside ``rrrr_pin.robot``.

``robots/rrrr_description/urdf/rrrr.urdf`` in the repository is the same file (a test keeps them equal).
"""


def _yourdfpy():
    """yourdfpy's model classes, imported on first use (it pulls trimesh, about 0.7 s)."""
    from yourdfpy import urdf

    return urdf


ENDPOINT_FRAME = "endpoint"
JOINT_NAMES = ("j1", "j2", "j3", "j4")
LINK_COLOURS = {
    "base": (0.25, 0.25, 0.25, 1.0),
    "link1": (0.85, 0.33, 0.10, 1.0),
    "link2": (0.00, 0.45, 0.74, 1.0),
    "link3": (0.47, 0.67, 0.19, 1.0),
    "link4": (0.49, 0.18, 0.56, 1.0),
    "joint": (0.93, 0.69, 0.13, 1.0),
    "endpoint": (0.90, 0.10, 0.10, 1.0),
}
"""RGBA colours of the generated geometry, one per link (and one for the joint spheres)."""

DENSITY = 1000.0  # kg/m^3, for the solid-cylinder inertials
JOINT_LIMIT = math.pi  # rad; the paper's joints are unconstrained, URDF revolute needs limits
EFFORT = 50.0  # N m
VELOCITY = 2.0 * math.pi  # rad/s


def _origin(xyz=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0)) -> np.ndarray:
    """4x4 homogeneous matrix from a translation [m] and URDF roll-pitch-yaw [rad]."""
    cr, sr = math.cos(rpy[0]), math.sin(rpy[0])
    cp, sp = math.cos(rpy[1]), math.sin(rpy[1])
    cy, sy = math.cos(rpy[2]), math.sin(rpy[2])
    rot = np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )
    out = np.eye(4)
    out[:3, :3] = rot
    out[:3, 3] = xyz
    # Round the trigonometric noise (cos(pi/2) = 6e-17) so the XML stays readable.
    return np.round(out, 15) + 0.0


def _significant(value: float) -> float:
    """``value`` to 12 significant digits (keeps the XML short, and small inertias exact to 1e-12)."""
    return float(f"{value:.12g}")


def _massless() -> yu.Inertial:
    """An explicit zero inertial, for the frames that carry no body (base and endpoint).

    Without it PyBullet gives an inertial-less link 1 kg and unit inertia.
    """
    yu = _yourdfpy()
    return yu.Inertial(origin=_origin(), mass=0.0, inertia=np.zeros((3, 3)))


def _material(name: str) -> yu.Material:
    yu = _yourdfpy()
    return yu.Material(name=name, color=yu.Color(rgba=np.array(LINK_COLOURS[name])))


def _cylinder_link(name: str, length: float, radius: float, along: str) -> yu.Link:
    """A link whose solid cylinder spans [0, length] along its frame's x or z axis."""
    yu = _yourdfpy()
    if along == "z":
        origin = _origin(xyz=(0.0, 0.0, length / 2))
    else:  # along x: rotate the cylinder's z axis onto x
        origin = _origin(xyz=(length / 2, 0.0, 0.0), rpy=(0.0, math.pi / 2, 0.0))
    mass = _significant(DENSITY * math.pi * radius**2 * length)
    axial = _significant(0.5 * mass * radius**2)
    transverse = _significant(mass * (3.0 * radius**2 + length**2) / 12.0)
    if along == "z":
        inertia = np.diag([transverse, transverse, axial])
    else:
        inertia = np.diag([axial, transverse, transverse])
    geometry = yu.Geometry(cylinder=yu.Cylinder(radius=radius, length=length))
    joint_ball = yu.Geometry(sphere=yu.Sphere(radius=round(1.6 * radius, 9)))
    return yu.Link(
        name=name,
        inertial=yu.Inertial(origin=_origin(xyz=tuple(origin[:3, 3])), mass=mass, inertia=inertia),
        visuals=[
            yu.Visual(name=f"{name}_visual", origin=origin, geometry=geometry, material=_material(name)),
            yu.Visual(
                name=f"{name}_joint_visual", origin=_origin(), geometry=joint_ball,
                material=_material("joint"),
            ),
        ],
        collisions=[yu.Collision(name=f"{name}_collision", origin=origin, geometry=geometry)],
    )


def joint_limits(limits=None, velocity=None, *, turn: float = 2.0 * math.pi,
                 unit: str = "rad") -> tuple[tuple[tuple[float, float], ...], tuple[float, ...]]:
    """Checked joint limits: 4 (lower, upper) pairs [rad] (default +-pi) and 4 velocities [rad/s] (default 2 pi).

    ``velocity`` may also be one number for every joint. Raises :class:`InvalidInput` naming
    the bad value: not finite, lower >= upper, a range wider than a full turn (a revolute
    joint), a velocity not finite or not > 0. ``turn`` is the full turn in the unit of
    ``limits`` (2 pi rad; 360 to check degrees as the user typed them), ``unit`` its name in
    the messages.
    """
    if limits is None:
        pairs = ((-JOINT_LIMIT, JOINT_LIMIT),) * 4
    else:
        values = np.asarray(limits, dtype=float)
        if values.shape not in ((4, 2), (8,)):
            raise InvalidInput("joint limits", np.asarray(limits).tolist(), "must be 4 pairs LO HI, one per joint")
        values = values.reshape(4, 2)
        for k, (lo, hi) in enumerate(values):
            what = f"limits of j{k + 1}"
            if not (math.isfinite(lo) and math.isfinite(hi)):
                raise InvalidInput(what, [float(lo), float(hi)], "must be finite")
            if not lo < hi:
                raise InvalidInput(what, [float(lo), float(hi)], "must have lower < upper")
            if hi - lo > turn * (1.0 + 1e-12):
                raise InvalidInput(what, [float(lo), float(hi)],
                                   f"span {float(hi - lo):g} {unit}, more than a full turn ({turn:g} {unit}) "
                                   "of a revolute joint")
        pairs = tuple((float(lo), float(hi)) for lo, hi in values)
    if velocity is None:
        speeds = (VELOCITY,) * 4
    else:
        v = np.atleast_1d(np.asarray(velocity, dtype=float))
        if v.shape == (1,):
            v = np.repeat(v, 4)
        if v.shape != (4,):
            raise InvalidInput("joint velocity limits", v.tolist(), "must be 1 or 4 numbers, one per joint")
        for k, value in enumerate(v):
            if not (math.isfinite(value) and value > 0.0):
                raise InvalidInput(f"velocity limit of j{k + 1}", float(value), "must be finite and > 0")
        speeds = tuple(float(value) for value in v)
    return pairs, speeds


def build_robot(links: LinkLengths, *, name: str = "rrrr", limits=None, velocity=None) -> yu.Robot:
    """The arm as a yourdfpy :class:`~yourdfpy.urdf.Robot` for ``links`` [m].

    ``limits``: 4 (lower, upper) position limits [rad] (default +-pi, the paper's joints are
    free); ``velocity``: 1 or 4 velocity limits [rad/s] (default 2 pi); see :func:`joint_limits`.
    """
    pairs, speeds = joint_limits(limits, velocity)
    yu = _yourdfpy()
    rows = dh_table(links)
    radius = round(0.1 * min(links.as_tuple()), 9)  # m; thin enough for any link set
    base_height = round(0.2 * radius, 9)
    base = yu.Link(
        name="base_link",
        inertial=_massless(),
        visuals=[
            yu.Visual(
                name="base_visual",
                origin=_origin(xyz=(0.0, 0.0, round(base_height / 2, 9))),
                geometry=yu.Geometry(cylinder=yu.Cylinder(radius=round(4.0 * radius, 9), length=base_height)),
                material=_material("base"),
            )
        ],
    )
    robot_links = [base]
    robot_links.append(_cylinder_link("link1", rows[0].d, radius, along="z"))
    for i in (2, 3, 4):
        robot_links.append(_cylinder_link(f"link{i}", rows[i - 1].a, radius, along="x"))
    tip = yu.Link(
        name=ENDPOINT_FRAME,
        inertial=_massless(),
        visuals=[
            yu.Visual(
                name="endpoint_visual",
                origin=_origin(),
                geometry=yu.Geometry(sphere=yu.Sphere(radius=round(1.3 * radius, 9))),
                material=_material("endpoint"),
            )
        ],
    )
    robot_links.append(tip)

    parents = ("base_link", "link1", "link2", "link3")
    joints = []
    previous = None
    for i, (joint_name, parent) in enumerate(zip(JOINT_NAMES, parents, strict=True)):
        # The joint sits at DH frame i-1: the constant part of the previous row.
        if previous is None:
            origin = _origin()
        else:
            origin = _origin(xyz=(previous.a, 0.0, previous.d), rpy=(previous.alpha, 0.0, 0.0))
        joints.append(
            yu.Joint(
                name=joint_name,
                type="revolute",
                parent=parent,
                child=f"link{i + 1}",
                origin=origin,
                axis=np.array([0.0, 0.0, 1.0]),
                limit=yu.Limit(effort=EFFORT, velocity=speeds[i], lower=pairs[i][0], upper=pairs[i][1]),
            )
        )
        previous = rows[i]
    joints.append(
        yu.Joint(
            name="endpoint_joint",
            type="fixed",
            parent="link4",
            child=ENDPOINT_FRAME,
            origin=_origin(xyz=(rows[3].a, 0.0, 0.0)),
        )
    )
    materials = [_material(key) for key in LINK_COLOURS]
    return yu.Robot(name=name, links=robot_links, joints=joints, materials=materials)


_NEGATIVE_ZERO = re.compile(r"(?<![\w.])-0\.0(?=[\s\"])")


def urdf_string(links: LinkLengths, *, name: str = "rrrr", limits=None, velocity=None) -> str:
    """The URDF XML of the arm for ``links`` [m], as written by yourdfpy.

    ``limits`` (4 pairs [rad]) and ``velocity`` (1 or 4 [rad/s]) are the joints' limits
    (:func:`build_robot`). The text is deterministic (the same input gives the same bytes),
    starts with a comment naming the link lengths, and ends with a newline.
    """
    yu = _yourdfpy()
    from lxml import etree
    robot = build_robot(links, name=name, limits=limits, velocity=velocity)
    model = yu.URDF(robot=robot, build_scene_graph=False, load_meshes=False)
    # yourdfpy's own write_xml_string drops its keyword arguments, so serialise its tree here.
    root = model.write_xml().getroot()
    lengths = " ".join(repr(value) for value in links.as_tuple())
    root.addprevious(
        etree.Comment(
            f" RRRR arm generated by rrrr-pin from its DH table (paper Table 1); "
            f"link lengths a1 a2 a3 a4 = {lengths} m. Regenerate with the command rrrr-pin urdf. "
        )
    )
    xml = etree.tostring(root.getroottree(), pretty_print=True, xml_declaration=False, encoding="unicode")
    # yourdfpy writes rpy angles of 0 as "-0.0"; they are 0.
    xml = _NEGATIVE_ZERO.sub("0.0", xml)
    return '<?xml version="1.0" encoding="utf-8"?>\n' + xml
