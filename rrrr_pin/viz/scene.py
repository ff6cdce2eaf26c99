"""The arm in meshcat, on Pinocchio's ``MeshcatVisualizer``: a solve as a 3-D scene.

A :class:`Scene` says what to draw: the chosen configuration (solid, in the URDF's link
colours), a target marker, labelled semi-transparent ghosts of other solutions, the
iterates of a solve, played as a meshcat animation with the endpoint's trail, and
optional polylines (a planned path) and red points (its unreachable targets).
:func:`draw` puts it on any ``meshcat.Visualizer``; :func:`export_html` gives the
self-contained HTML page of it (through a short-lived loopback server, always closed);
:func:`serve` starts a live server on 127.0.0.1 (see :mod:`rrrr_pin.viz.server`).
:func:`path_scene` is the scene of a solved Cartesian path (:func:`rrrr_pin.path.solve_path`).

Radians and metres throughout; nothing here prints.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import meshcat
import meshcat.geometry as mg
import meshcat.transformations as mtf
import numpy as np
import pinocchio as pin
from meshcat.animation import Animation
from pinocchio.visualize import MeshcatVisualizer

from ..checks import as_point, as_vector
from ..errors import InvalidInput
from ..robot.model import Robot, endpoint_position
from .client import connect
from .marks import label, rgb_int, sphere
from .server import LoopbackServer

__all__ = [
    "Arm",
    "Scene",
    "ArmViewer",
    "draw",
    "export_html",
    "serve",
    "thin",
    "path_scene",
    "MAX_FRAMES",
    "GHOST_COLOURS",
    "GHOST_OPACITY",
    "TARGET_COLOUR",
    "TRAIL_COLOUR",
    "PATH_COLOUR",
    "UNREACHABLE_COLOUR",
    "UNREACHABLE_SIZE",
]

MAX_FRAMES = 100
"""Most animation frames drawn for a solve; longer iterate lists are thinned evenly."""
GHOST_OPACITY = 0.3
GHOST_COLOURS = (
    (0.00, 0.75, 0.80),
    (0.85, 0.25, 0.65),
    (0.55, 0.45, 0.25),
    (0.45, 0.50, 0.65),
    (0.30, 0.80, 0.50),
    (0.95, 0.55, 0.45),
)
"""RGB tints of the ghosts, in order; chosen apart from :data:`rrrr_pin.robot.urdf.LINK_COLOURS`."""
TARGET_COLOUR = (0.10, 0.85, 0.10)
TRAIL_COLOUR = (0.95, 0.30, 0.00)
PATH_COLOUR = (0x30 / 255, 0x70 / 255, 0xD0 / 255)
"""RGB of a planned path's polyline (the default colour of :attr:`Scene.paths`)."""
UNREACHABLE_COLOUR = (0xE0 / 255, 0x20 / 255, 0x20 / 255)
"""RGB of the unreachable points (:attr:`Scene.unreachable`)."""
UNREACHABLE_SIZE = 0.05
"""Size [m] of an unreachable point."""
ROOT = "rrrr"


@dataclass(frozen=True)
class Arm:
    """One configuration to draw: the robot's joint angles ``q`` (nq,) [rad] and a short label."""

    q: np.ndarray
    label: str = ""

    def __post_init__(self) -> None:
        q = np.asarray(self.q) if not isinstance(self.q, (str, bytes)) else self.q
        object.__setattr__(self, "q", as_point(q, size=max(np.shape(q)[-1:] or (1,)), what="q"))
        object.__setattr__(self, "label", str(self.label))


@dataclass(frozen=True)
class Scene:
    """What to show.

    Attributes:
        chosen: the solution drawn solid, in the link colours.
        target: the target position (3,) [m] marked by a green sphere, or None.
        ghosts: other solutions, drawn semi-transparent and labelled (at most 6).
        iterates: (k, 4) joint angles [rad] of a solve, played as an animation of the
            chosen arm (thinned to ``max_frames``) with the endpoint's trail; or None.
        max_frames: most animation frames (>= 2).
        fps: animation frames per second.
        paths: polylines to draw, each ``(points, colour)``: points (n >= 2, 3) [m] and an
            RGB colour [0..1] (e.g. :data:`PATH_COLOUR`).
        unreachable: (m, 3) positions [m] drawn as red points (:data:`UNREACHABLE_COLOUR`),
            or None; an empty array is the same as None.

    """

    chosen: Arm
    target: np.ndarray | None = None
    ghosts: tuple[Arm, ...] = ()
    iterates: np.ndarray | None = None
    max_frames: int = MAX_FRAMES
    fps: float = 10.0
    title: str = field(default="")
    paths: tuple[tuple[np.ndarray, tuple[float, float, float]], ...] = ()
    unreachable: np.ndarray | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.chosen, Arm):
            object.__setattr__(self, "chosen", Arm(self.chosen))
        if self.target is not None:
            object.__setattr__(self, "target", as_vector(self.target, size=3, what="target"))
        ghosts = tuple(g if isinstance(g, Arm) else Arm(g) for g in self.ghosts)
        if len(ghosts) > len(GHOST_COLOURS):
            raise InvalidInput("ghosts", len(ghosts), f"are too many; at most {len(GHOST_COLOURS)}")
        object.__setattr__(self, "ghosts", ghosts)
        if self.iterates is not None:
            its = np.asarray(self.iterates, dtype=float)
            if its.ndim != 2 or its.shape[1] != len(self.chosen.q) or its.shape[0] < 1:
                raise InvalidInput("iterates", its.shape, f"must be a (k, {len(self.chosen.q)}) array of angles "
                                   "[rad], k >= 1")
            if not np.all(np.isfinite(its)):
                raise InvalidInput("iterates", "array", "contain NaN or inf")
            object.__setattr__(self, "iterates", its)
        if not isinstance(self.max_frames, int) or self.max_frames < 2:
            raise InvalidInput("max_frames", self.max_frames, "must be a whole number >= 2")
        if not (np.isfinite(self.fps) and self.fps > 0):
            raise InvalidInput("fps", self.fps, "must be a finite number > 0")
        object.__setattr__(self, "paths", tuple(_polyline(entry) for entry in self.paths))
        if self.unreachable is not None:
            points = _points(self.unreachable, "unreachable", minimum=0)
            object.__setattr__(self, "unreachable", points if len(points) else None)


def _points(value, what: str, *, minimum: int) -> np.ndarray:
    """``value`` as a finite (n, 3) float array [m], n >= ``minimum``; :class:`InvalidInput` otherwise."""
    try:
        points = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InvalidInput(what, value, "must be an (n, 3) array of positions [m]") from None
    if points.size == 0 and minimum == 0:
        return np.zeros((0, 3))
    if points.ndim != 2 or points.shape[1] != 3 or points.shape[0] < minimum:
        raise InvalidInput(what, points.shape, f"must be an (n, 3) array of positions [m], n >= {minimum}")
    if not np.all(np.isfinite(points)):
        raise InvalidInput(what, "array", "contains NaN or inf")
    return points


def _polyline(entry) -> tuple[np.ndarray, tuple[float, float, float]]:
    """One :attr:`Scene.paths` entry checked: ((n >= 2, 3) points [m], RGB colour [0..1])."""
    try:
        points, colour = entry
    except (TypeError, ValueError):
        raise InvalidInput("path", type(entry).__name__, "must be a pair (points (n, 3) [m], RGB colour)") from None
    try:
        rgb = tuple(float(c) for c in colour)
    except (TypeError, ValueError):
        raise InvalidInput("path colour", colour, "must be three numbers in [0, 1] (RGB)") from None
    if len(rgb) != 3 or not all(0.0 <= c <= 1.0 for c in rgb):
        raise InvalidInput("path colour", colour, "must be three numbers in [0, 1] (RGB)")
    return _points(points, "path", minimum=2), rgb


def thin(count: int, max_frames: int = MAX_FRAMES) -> np.ndarray:
    """Indices of at most ``max_frames`` evenly spread items of ``count``, first and last kept."""
    if count <= max_frames:
        return np.arange(count)
    return np.unique(np.round(np.linspace(0, count - 1, max_frames)).astype(int))


class ArmViewer:
    """The arm in a meshcat scene under ``/meshcat/rrrr/<name>``, placed with :meth:`display`.

    Args:
        vis: a ``meshcat.Visualizer`` (e.g. :func:`rrrr_pin.viz.client.connect`).
        robot: the arm from :func:`rrrr_pin.robot.model.load`.
        name: node name of this arm in the scene.
        tint: RGB [0..1] to draw every link in, or None for the URDF's link colours.
        opacity: 1 for solid, less for a ghost.
        base: draw the base plate (geometry fixed to the world).

    """

    def __init__(self, vis: meshcat.Visualizer, robot: Robot, *, name: str = "arm", tint=None,
                 opacity: float = 1.0, base: bool = True) -> None:
        visual = robot.visual_model.copy()
        for geometry in list(visual.geometryObjects):
            if not base and geometry.parentJoint == 0:
                visual.removeGeometryObject(geometry.name)
        for geometry in visual.geometryObjects:
            rgb = geometry.meshColor[:3] if tint is None else np.asarray(tint, dtype=float)
            geometry.meshColor = np.array([*rgb, float(opacity)])
        self.robot = robot
        self.path = f"{ROOT}/{name}"
        self.visualizer = MeshcatVisualizer(robot.model, None, visual, copy_models=False)
        self.visualizer.initViewer(viewer=vis)
        self.visualizer.loadViewerModel(rootNodeName=self.path)
        self.nodes = [self.visualizer.getViewerNodeName(g, pin.GeometryType.VISUAL)
                      for g in visual.geometryObjects]

    def display(self, q) -> None:
        """Place the arm at joint angles ``q`` (nq,) [rad]."""
        self.visualizer.display(as_vector(q, size=self.robot.model.nq, what="q"))

    def placements(self, q) -> dict[str, np.ndarray]:
        """The 4x4 world transform [m] of each of this arm's scene nodes at ``q`` [rad]."""
        model, vmodel, vdata = self.robot.model, self.visualizer.visual_model, self.visualizer.visual_data
        data = model.createData()
        pin.forwardKinematics(model, data, as_vector(q, size=model.nq, what="q"))
        pin.updateGeometryPlacements(model, data, vmodel, vdata)
        return {node: vdata.oMg[i].homogeneous.copy() for i, node in enumerate(self.nodes)}


def _joint_points(robot: Robot, q) -> np.ndarray:
    """World positions [m] of the base, every joint origin and the tool at ``q`` [rad] (Pinocchio FK)."""
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, as_vector(q, size=robot.model.nq, what="q"))
    return np.array([np.zeros(3), *(data.oMi[j].translation for j in range(1, robot.model.njoints)),
                     data.oMf[robot.frame_id].translation])


def _scale(robot: Robot) -> float:
    """A length [m] to size markers and labels by: the paper arm's shortest link, a ninth of another arm's reach."""
    if robot.links is not None:
        return min(robot.links.as_tuple())
    if robot.arm is not None:  # a real arm's links differ more in length: a ninth of its reach
        return robot.arm.geometry.reach / 9.0
    steps = np.linalg.norm(np.diff(_joint_points(robot, pin.neutral(robot.model)), axis=0), axis=1)
    return float(steps[steps > 1e-9].min()) if (steps > 1e-9).any() else 0.1


def _camera(vis, robot: Robot, scene: Scene) -> None:
    """Look at everything drawn from the front-right, a little above.

    The scene (the arm, grid and axes) is shifted by minus the centre of what is drawn,
    so world coordinates in the page are the arm's minus that offset.
    """
    points = [_joint_points(robot, arm.q) for arm in (scene.chosen, *scene.ghosts)]
    if scene.target is not None:
        points.append(scene.target[None, :])
    points += [line for line, _colour in scene.paths]
    if scene.unreachable is not None:
        points.append(scene.unreachable)
    points = np.vstack(points)
    low, high = points.min(axis=0), points.max(axis=0)
    centre = 0.5 * (low + high)
    distance = 0.9 * max(float(np.linalg.norm(high - low)), _scale(robot))
    # meshcat 0.3.2's orbit controls always aim at the world origin: move the scene instead.
    shift = mtf.translation_matrix(-centre)
    for path in (ROOT, "/Grid", "/Axes"):
        vis[path].set_transform(shift)
    # meshcat's camera sits in a y-up frame under /Cameras/default: (x, z, -y) of the world.
    direction = np.array([0.8, 0.6, 0.3])
    offset = distance * direction / np.linalg.norm(direction)
    vis["/Cameras/default/rotated/<object>"].set_property("position", [offset[0], offset[2], -offset[1]])


def _label_anchor(robot: Robot, q) -> np.ndarray:
    """Where a label goes [m]: a little above the elbow (the arm's third joint), where the branches differ."""
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, as_vector(q, size=robot.model.nq, what="q"))
    elbow = 3
    if robot.arm is not None and robot.links is None:
        elbow = robot.model.getJointId(robot.arm.names[2])
    return data.oMi[min(elbow, robot.model.njoints - 1)].translation + np.array([0.0, 0.0, 0.35 * _scale(robot)])


def draw(vis: meshcat.Visualizer, robot: Robot, scene: Scene) -> dict[str, ArmViewer]:
    """Draw ``scene`` (replacing what was under ``/meshcat/rrrr``); returns the arms by name.

    The chosen arm is ``"arm"``, the ghosts ``"ghost0"``, ``"ghost1"`` ... The polylines of
    ``scene.paths`` go under ``rrrr/path/line``, ``rrrr/path/line1`` ..., the unreachable
    points under ``rrrr/path/unreachable``.
    """
    vis[ROOT].delete()
    scale = _scale(robot)
    arms = {}
    for i, ghost in enumerate(scene.ghosts):
        rgb = GHOST_COLOURS[i]
        arm = ArmViewer(vis, robot, name=f"ghost{i}", tint=rgb, opacity=GHOST_OPACITY, base=False)
        arm.display(ghost.q)
        arms[f"ghost{i}"] = arm
        if ghost.label:
            lift = np.array([0.0, 0.0, 0.5 * scale * i])  # stagger labels of nearby elbows
            label(vis, f"{ROOT}/labels/ghost{i}", ghost.label, _label_anchor(robot, ghost.q) + lift, rgb,
                   height=0.3 * scale)
    chosen = ArmViewer(vis, robot, name="arm")
    chosen.display(scene.chosen.q)
    arms["arm"] = chosen
    if scene.chosen.label:
        label(vis, f"{ROOT}/labels/arm", scene.chosen.label, _label_anchor(robot, scene.chosen.q),
               (0.2, 0.2, 0.2), height=0.3 * scale)
    if scene.target is not None:
        sphere(vis, f"{ROOT}/target", scene.target, 0.3 * scale, TARGET_COLOUR, opacity=0.45)
    for i, (points, rgb) in enumerate(scene.paths):
        vis[f"{ROOT}/path/line{i or ''}"].set_object(mg.Line(
            mg.PointsGeometry(points.T.astype(np.float32)), mg.LineBasicMaterial(color=rgb_int(rgb), linewidth=2)))
    if scene.unreachable is not None:
        vis[f"{ROOT}/path/unreachable"].set_object(mg.Points(
            mg.PointsGeometry(scene.unreachable.T.astype(np.float32)),
            mg.PointsMaterial(size=UNREACHABLE_SIZE, color=rgb_int(UNREACHABLE_COLOUR))))
    if scene.iterates is not None:
        _animate(vis, robot, chosen, scene)
    _camera(vis, robot, scene)
    return arms


def _animate(vis, robot: Robot, arm: ArmViewer, scene: Scene) -> None:
    """The chosen arm through the (thinned) iterates, ending at ``scene.chosen.q``; the trail."""
    frames = scene.iterates[thin(len(scene.iterates), scene.max_frames - 1)]
    frames = np.vstack([frames, scene.chosen.q])
    data = robot.model.createData()
    trail = np.array([endpoint_position(robot.model, data, q, robot.frame_id) for q in frames])
    line = mg.Line(mg.PointsGeometry(trail.T.astype(np.float32)),
                   mg.LineBasicMaterial(color=rgb_int(TRAIL_COLOUR), linewidth=2))
    vis[f"{ROOT}/trail/line"].set_object(line)
    radius = 0.04 * _scale(robot)
    animation = Animation(default_framerate=scene.fps)
    for k, q in enumerate(frames):
        with animation.at_frame(vis, k) as frame:
            for node, matrix in arm.placements(q).items():
                frame[node].set_transform(matrix)
            frame[f"{ROOT}/trail/tip"].set_transform(mtf.translation_matrix(trail[k]))
    material = mg.MeshPhongMaterial(color=rgb_int(TRAIL_COLOUR))
    vis[f"{ROOT}/trail/tip"].set_object(mg.Sphere(1.5 * radius), material)
    vis[f"{ROOT}/trail/tip"].set_transform(mtf.translation_matrix(trail[-1]))
    colours = np.tile(np.array(TRAIL_COLOUR, dtype=np.float32)[:, None], (1, len(trail)))
    vis[f"{ROOT}/trail/points"].set_object(mg.Points(
        mg.PointsGeometry(trail.T.astype(np.float32), colours),
        mg.PointsMaterial(size=2.0 * radius, color=rgb_int(TRAIL_COLOUR))))
    vis.set_animation(animation, play=True, repetitions=1)


def export_html(robot: Robot, scene: Scene) -> str:
    """The self-contained HTML page of ``scene`` (meshcat's static export).

    Runs a loopback server only for the export and closes it before returning.
    """
    with LoopbackServer() as server:
        vis = connect(server)
        try:
            draw(vis, robot, scene)
            return vis.static_html()
        finally:
            vis.window.close()


def serve(robot: Robot, scene: Scene, *, port: int = 0) -> tuple[LoopbackServer, meshcat.Visualizer]:
    """Start a live server on 127.0.0.1:``port`` (0: any free port) showing ``scene``.

    Returns the server (call ``close()`` when done; its ``web_url`` is the page) and the
    client visualizer (for further drawing). Raises :class:`~rrrr_pin.errors.ViewerError`
    for a busy port or a server that does not come up.
    """
    server = LoopbackServer(port=port)
    try:
        vis = connect(server)
        draw(vis, robot, scene)
    except BaseException:
        server.close()
        raise
    return server, vis


def path_scene(solution, *, max_frames: int = 200) -> Scene:
    """The :class:`Scene` of a solved path (a :class:`rrrr_pin.path.PathSolution`).

    The arm plays through the solved points (joint angles [rad], thinned to
    ``max_frames``) with the endpoint's trail, the last solved point drawn solid; the
    planned path (every target [m]) is a blue polyline and its unreachable targets are
    red points. Raises :class:`InvalidInput` when no point was solved (nothing to show).
    """
    reachable = np.asarray(solution.reachable, dtype=bool)
    solved = np.asarray(solution.q, dtype=float)[reachable]
    if len(solved) == 0:
        raise InvalidInput("path", "every point", "is out of reach; nothing to show")
    targets = np.asarray(solution.targets, dtype=float)
    paths = ((targets, PATH_COLOUR),) if len(targets) >= 2 else ()
    return Scene(Arm(solved[-1], f"{solution.policy} path"), iterates=solved, max_frames=max_frames, fps=25.0,
                 paths=paths, unreachable=targets[~reachable])
