"""Geometry drawn from a model's joint origins, for a URDF whose meshes do not resolve.

Each joint gets a sphere at its origin and a cylinder to the origin of the next joint on
its chain (or to the frames that hang from it, the tool among them), in one colour per
link; so the arm can be viewed from its kinematics alone. Metres. :func:`mesh_dirs` says where the
``package://`` meshes are looked up first.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin

__all__ = ["drawn_geometry", "mesh_dirs"]

_COLOURS = ((0.85, 0.33, 0.10), (0.00, 0.45, 0.74), (0.47, 0.67, 0.19), (0.49, 0.18, 0.56), (0.93, 0.69, 0.13),
            (0.30, 0.75, 0.93))


def _segment(name: str, joint: int, start: np.ndarray, end: np.ndarray, radius: float, rgb) -> pin.GeometryObject:
    """A cylinder [m] from ``start`` to ``end`` (both in joint ``joint``'s frame)."""
    axis = end - start
    length = float(np.linalg.norm(axis))
    z = axis / length
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    rotation = np.column_stack([x, np.cross(z, x), z])
    obj = pin.GeometryObject(name, joint, pin.SE3(rotation, 0.5 * (start + end)), coal.Cylinder(radius, length))
    obj.meshColor = np.array([*rgb, 1.0])
    return obj


def drawn_geometry(model: pin.Model, frame: int) -> pin.GeometryModel:
    """A visual GeometryModel of spheres and cylinders through the joint origins of ``model`` [m]."""
    geometry = pin.GeometryModel()
    children: dict[int, list[np.ndarray]] = {j: [] for j in range(model.njoints)}
    for j in range(1, model.njoints):
        children[model.parents[j]].append(model.jointPlacements[j].translation.copy())
    children[model.frames[frame].parentJoint].append(model.frames[frame].placement.translation.copy())
    lengths = [float(np.linalg.norm(v)) for ends in children.values() for v in ends if np.linalg.norm(v) > 0]
    radius = 0.08 * min(lengths) if lengths else 0.01
    for j in range(model.njoints):
        rgb = _COLOURS[j % len(_COLOURS)]
        if j > 0:
            ball = pin.GeometryObject(f"drawn_joint{j}", j, pin.SE3.Identity(), coal.Sphere(1.6 * radius))
            ball.meshColor = np.array([0.93, 0.69, 0.13, 1.0])
            geometry.addGeometryObject(ball)
        for k, end in enumerate(children[j]):
            if np.linalg.norm(end) > 1e-9:
                geometry.addGeometryObject(_segment(f"drawn_link{j}_{k}", j, np.zeros(3), end, radius, rgb))
    tip = pin.GeometryObject("drawn_tool", model.frames[frame].parentJoint, model.frames[frame].placement,
                             coal.Sphere(1.3 * radius))
    tip.meshColor = np.array([0.90, 0.10, 0.10, 1.0])
    geometry.addGeometryObject(tip)
    return geometry


def mesh_dirs(xml: str, dirs: list[str]) -> list[str]:
    """``dirs``, then the parent of each of them (or of their two nearest ancestors) named as a package the URDF uses.

    Pinocchio looks ``package://NAME/x.stl`` up as ``DIR/NAME/x.stl``: a user who names the
    package's own folder (``--package-dir .../NAME``) means its parent, and a URDF in
    ``NAME/urdf/`` (the ROS layout) finds its meshes in ``NAME/meshes/``.
    """
    packages = set(re.findall(r"package://([^/\s\"'<>]+)/", xml))
    found = []
    for folder in (Path(os.path.abspath(d)) for d in dirs if d):
        found += [str(up.parent) for up in (folder, *folder.parents)[:3] if up.name in packages]
    return [*dirs, *(d for d in dict.fromkeys(found) if d not in dirs)]
