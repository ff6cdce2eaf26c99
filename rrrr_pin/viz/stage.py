"""Where things stand in a scene: sizes, the floor, the camera's view, label anchors, coinciding geometry.

* :func:`scale` sizes marks from the arm; :func:`reach` is the arm's reach [m].
* :func:`floor` draws a disc of the workspace's radius at z = 0 with rings and spokes
  (meshcat's own 20 m grid is hidden), so that the arm stands on something.
* :func:`view_direction` looks across the arm's plane, from the side of the solution's
  azimuth, a little in front of it and above; the page fits the camera's distance to what is
  drawn (:mod:`rrrr_pin.viz.overlay`).
* :func:`coinciding` names the geometry of a ghost that lies exactly where already drawn
  geometry lies (same shape, same surface): it is skipped, so the surfaces do not z-fight.

Metres and radians; nothing here prints.
"""

from __future__ import annotations

import math

import meshcat.geometry as mg
import meshcat.transformations as mtf
import numpy as np
import pinocchio as pin

from ..checks import as_vector
from ..robot.model import Robot
from .marks import rgb_int

__all__ = ["scale", "reach", "joint_points", "geometry_points", "label_anchor", "elbow_geometry", "floor",
           "view_direction", "placed_shapes", "coinciding", "FLOOR_COLOUR", "FLOOR_LINES", "VIEW_ELEVATION",
           "VIEW_TURN", "PATH_ELEVATION"]

FLOOR_COLOUR = (0.86, 0.87, 0.89)
FLOOR_LINES = (0.62, 0.64, 0.68)
AXES_LENGTH = 0.5
"""Length [m] of meshcat's world axes (``/Axes``), drawn a quarter of the reach long."""
VIEW_ELEVATION = math.radians(22.0)
"""How far above the horizon [rad] the camera looks down."""
PATH_ELEVATION = math.radians(40.0)
"""The highest the camera rises [rad] to see a path's plane."""
VIEW_TURN = math.radians(35.0)
"""How far [rad] the camera turns from square-on to the arm's plane towards the arm's front."""


def joint_points(robot: Robot, q) -> np.ndarray:
    """World positions [m] of the base, every joint origin and the tool at ``q`` [rad] (Pinocchio FK)."""
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, as_vector(q, size=robot.model.nq, what="q"))
    return np.array([np.zeros(3), *(data.oMi[j].translation for j in range(1, robot.model.njoints)),
                     data.oMf[robot.frame_id].translation])


def reach(robot: Robot) -> float:
    """The arm's reach [m]: the length of its chain of joint origins to the tool (at neutral)."""
    steps = np.linalg.norm(np.diff(joint_points(robot, pin.neutral(robot.model)), axis=0), axis=1)
    return float(steps.sum()) if steps.sum() > 1e-9 else 1.0


def scale(robot: Robot) -> float:
    """A length [m] to size markers and labels by: the paper arm's shortest link, a ninth of another arm's reach."""
    if robot.links is not None:
        return min(robot.links.as_tuple())
    return reach(robot) / 9.0


def geometry_points(robot: Robot, q) -> np.ndarray:
    """The 8 corners [m] of every visual geometry's local bounding box, in the world, at ``q`` [rad].

    Round parts count with their radius, meshes (a gripper's fingers) with their whole extent:
    what the camera must keep in view, beyond the joint origins.
    """
    model, visual = robot.model, robot.visual_model
    data, geometry_data = model.createData(), visual.createData()
    pin.forwardKinematics(model, data, as_vector(q, size=model.nq, what="q"))
    pin.updateGeometryPlacements(model, data, visual, geometry_data)
    corners = []
    for i, geometry in enumerate(visual.geometryObjects):
        shape = geometry.geometry
        shape.computeLocalAABB()
        low, high = np.asarray(shape.aabb_local.min_), np.asarray(shape.aabb_local.max_)
        if not (np.all(np.isfinite(low)) and np.all(np.isfinite(high))):
            continue
        local = np.array([[(low, high)[k >> j & 1][j] for j in range(3)] for k in range(8)])  # scaled when loaded
        placement = geometry_data.oMg[i]
        corners.append(local @ placement.rotation.T + placement.translation)
    return np.vstack(corners) if corners else np.zeros((0, 3))


def _elbow(robot: Robot) -> int:
    """The joint id of the arm's elbow (its third joint), where the branches differ."""
    elbow = 3
    if robot.arm is not None and robot.links is None:
        elbow = robot.model.getJointId(robot.arm.names[2])
    return min(elbow, robot.model.njoints - 1)


def label_anchor(robot: Robot, q) -> np.ndarray:
    """Where a label points [m]: the elbow (the arm's third joint), where the branches differ."""
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, as_vector(q, size=robot.model.nq, what="q"))
    return data.oMi[_elbow(robot)].translation.copy()


def elbow_geometry(robot: Robot, names) -> tuple[str, np.ndarray] | None:
    """A geometry among ``names`` that moves with the elbow, and the elbow's position [m] in its frame.

    So that the page can follow the elbow through an animation (the geometry's node carries the
    animated transform); None when no drawn geometry hangs on the elbow joint.
    """
    elbow = _elbow(robot)
    for geometry in robot.visual_model.geometryObjects:
        if geometry.parentJoint == elbow and geometry.name in names:
            return geometry.name, geometry.placement.inverse().translation.copy()
    return None


def floor(vis, path: str, radius: float) -> None:
    """A floor disc of ``radius`` [m] under the base (top face 0.1 % of it below z = 0), rings and spokes.

    meshcat's 20 m grid is hidden and its world axes are scaled to ``radius / 4.4``.
    """
    thickness = 0.01 * radius
    disc = (mtf.translation_matrix([0.0, 0.0, -0.001 * radius - thickness / 2])
            @ mtf.rotation_matrix(math.pi / 2, [1, 0, 0]))
    vis[f"{path}/disc"].set_object(mg.Cylinder(thickness, radius),
                                   mg.MeshLambertMaterial(color=rgb_int(FLOOR_COLOUR), opacity=0.9))
    vis[f"{path}/disc"].set_transform(disc)
    starts, ends = [], []
    turn = np.linspace(0.0, 2 * math.pi, 73)
    for ring in (0.25, 0.5, 0.75, 1.0):
        circle = ring * radius * np.c_[np.cos(turn), np.sin(turn), np.zeros_like(turn)]
        starts.append(circle[:-1])
        ends.append(circle[1:])
    spokes = np.linspace(0.0, 2 * math.pi, 13)[:-1]
    starts.append(np.zeros((len(spokes), 3)))
    ends.append(radius * np.c_[np.cos(spokes), np.sin(spokes), np.zeros_like(spokes)])
    segments = np.empty((2 * sum(len(a) for a in starts), 3), dtype=np.float32)
    segments[0::2], segments[1::2] = np.vstack(starts), np.vstack(ends)
    segments[:, 2] = -5e-4 * radius
    vis[f"{path}/lines"].set_object(mg.LineSegments(mg.PointsGeometry(segments.T),
                                                    mg.LineBasicMaterial(color=rgb_int(FLOOR_LINES))))
    vis["/Grid"].set_property("visible", False)
    vis["/Axes"].set_transform(mtf.scale_matrix(0.25 * radius / 1.1 / AXES_LENGTH))


def view_direction(robot: Robot, q, *, path=None) -> np.ndarray:
    """Unit vector [-] from the scene's centre towards the camera, for the solid arm at ``q`` [rad].

    Square-on to the arm's vertical plane (the azimuth of its tool or elbow), on the side that
    shows the arm reaching to the right, turned :data:`VIEW_TURN` towards the arm's front and
    raised :data:`VIEW_ELEVATION`. With a planar ``path`` ((n, 3) [m]) the camera rises (up to
    :data:`PATH_ELEVATION`) to see the arm's plane and the path's plane equally well.
    """
    points = joint_points(robot, q)
    horizontal = points[:, :2]
    far = horizontal[np.argmax(np.linalg.norm(horizontal, axis=1))]
    azimuth = math.atan2(far[1], far[0]) if np.linalg.norm(far) > 1e-9 * reach(robot) else 0.0
    camera = azimuth - math.pi / 2 + VIEW_TURN
    normal = _plane_normal(path)

    def direction(elevation: float) -> np.ndarray:
        return np.array([math.cos(elevation) * math.cos(camera), math.cos(elevation) * math.sin(camera),
                         math.sin(elevation)])

    if normal is None:
        return direction(VIEW_ELEVATION)
    across = np.array([-math.sin(azimuth), math.cos(azimuth), 0.0])  # the arm plane's normal
    elevations = np.linspace(VIEW_ELEVATION, PATH_ELEVATION, 8)
    return direction(max(elevations, key=lambda e: abs(direction(e) @ normal) + abs(direction(e) @ across)))


def _plane_normal(path) -> np.ndarray | None:
    """The unit normal of a planar point set (n, 3) [m], or None (no path, too few points, a line)."""
    if path is None or len(path) < 3:
        return None
    centred = np.asarray(path, dtype=float) - np.mean(path, axis=0)
    _u, sizes, axes = np.linalg.svd(centred, full_matrices=False)
    if sizes[1] < 0.1 * sizes[0]:
        return None
    return axes[2]


def placed_shapes(robot: Robot, visual: pin.GeometryModel, q) -> dict[str, np.ndarray]:
    """Each geometry's shape in the world at ``q`` [rad], as points [m] that fix its surface.

    A sphere: its centre; a cylinder, capsule or cone: the two ends of its axis (sorted, the
    shape is symmetric about its axis); anything else: the 8 corners of its local bounding
    box (sorted).
    """
    model = robot.model
    data, geometry_data = model.createData(), visual.createData()
    pin.forwardKinematics(model, data, as_vector(q, size=model.nq, what="q"))
    pin.updateGeometryPlacements(model, data, visual, geometry_data)
    shapes = {}
    for i, geometry in enumerate(visual.geometryObjects):
        placement = geometry_data.oMg[i]
        shape = geometry.geometry
        kind = type(shape).__name__
        if kind == "Sphere":
            local = np.zeros((1, 3))
        elif kind in ("Cylinder", "Capsule", "Cone"):
            local = np.array([[0.0, 0.0, -shape.halfLength], [0.0, 0.0, shape.halfLength]])
        else:
            shape.computeLocalAABB()
            low, high = np.asarray(shape.aabb_local.min_), np.asarray(shape.aabb_local.max_)
            local = np.array([[(low, high)[i >> k & 1][k] for k in range(3)] for i in range(8)])
        world = local @ placement.rotation.T + placement.translation
        shapes[geometry.name] = world[np.lexsort(np.round(world, 9).T[::-1])]
    return shapes


def coinciding(shapes: dict[str, np.ndarray], drawn: list[dict[str, np.ndarray]], *, tolerance: float) -> set[str]:
    """Names whose shape (:func:`placed_shapes`) equals, within ``tolerance`` [m], one already ``drawn``."""
    same = set()
    for name, points in shapes.items():
        for other in drawn:
            if name in other and other[name].shape == points.shape and np.allclose(other[name], points,
                                                                                    atol=tolerance):
                same.add(name)
                break
    return same
