"""The arm in meshcat, on Pinocchio's ``MeshcatVisualizer``: a solve or a path as a 3-D scene.

A :class:`~rrrr_pin.viz.spec.Scene` says what to draw: the chosen configuration (solid, in the
URDF's link colours), a target marker, labelled semi-transparent ghosts of other solutions
(where a ghost's part lies exactly on a part already drawn, it is skipped: no z-fighting), the
iterates of a solve, played as a looping meshcat animation with the endpoint's trail
(:mod:`rrrr_pin.viz.timeline`), and optional polylines (a planned path) and red points (its
unreachable targets), on a floor disc at z = 0 (:mod:`rrrr_pin.viz.stage`). The page's overlay
(:mod:`rrrr_pin.viz.overlay`) frames the camera, shows the panel of numbers and the legend, and
places the labels. :func:`draw` puts it on any ``meshcat.Visualizer``; :func:`export_html`
gives the self-contained HTML page of it (through a short-lived loopback server, always
closed); :func:`serve` starts a live server on 127.0.0.1 (see :mod:`rrrr_pin.viz.server`).
:func:`path_scene` is the scene of a solved Cartesian path (:func:`rrrr_pin.path.solve_path`).

Radians, metres and seconds throughout; nothing here prints.
"""

from __future__ import annotations

import meshcat
import meshcat.geometry as mg
import meshcat.transformations as mtf
import numpy as np
import pinocchio as pin
from meshcat.animation import Animation
from pinocchio.visualize import MeshcatVisualizer

from ..angles import wrap_array
from ..checks import as_vector
from ..errors import InvalidInput
from ..robot.model import Robot, endpoint_position
from . import overlay, stage
from .client import connect
from .marks import ORDER_PATH, ORDER_TRAIL, polyline, rgb_int, sphere
from .server import LoopbackServer
from .spec import (
    GHOST_COLOURS,
    GHOST_OPACITY,
    GHOST_THINNING,
    PATH_COLOUR,
    TARGET_COLOUR,
    TARGET_SHARE,
    TRAIL_COLOUR,
    UNREACHABLE_COLOUR,
    UNREACHABLE_SIZE,
    Arm,
    Scene,
)
from .timeline import FRAME_RATE, Timeline, timeline

__all__ = ["ArmViewer", "draw", "export_html", "serve", "path_scene", "PATH_PACE", "PATH_TIME"]

ROOT = "rrrr"
PATH_PACE = 0.4
"""Seconds [s] per point of an untimed path, before it is fitted into :data:`PATH_TIME`."""
PATH_TIME = (3.0, 10.0)
"""Shortest and longest [s] an untimed path takes."""


def _hex(rgb) -> str:
    return f"#{rgb_int(rgb):06x}"


class ArmViewer:
    """The arm in a meshcat scene under ``/meshcat/rrrr/<name>``, placed with :meth:`display`.

    Args:
        vis: a ``meshcat.Visualizer`` (e.g. :func:`rrrr_pin.viz.client.connect`).
        robot: the arm from :func:`rrrr_pin.robot.model.load`.
        name: node name of this arm in the scene.
        tint: RGB [0..1] to draw every link in, or None for the URDF's link colours.
        opacity: 1 for solid, less for a ghost.
        base: draw the base plate (geometry fixed to the world).
        skip: names of geometry objects not to draw.
        thinning: share [0..1] of their radius the round parts (cylinders, spheres, capsules) keep.

    """

    def __init__(self, vis: meshcat.Visualizer, robot: Robot, *, name: str = "arm", tint=None,
                 opacity: float = 1.0, base: bool = True, skip=frozenset(), thinning: float = 1.0) -> None:
        visual = robot.visual_model.copy()
        drop = [g.name for g in visual.geometryObjects if (not base and g.parentJoint == 0) or g.name in skip]
        for geometry_name in drop:
            visual.removeGeometryObject(geometry_name)
        for geometry in visual.geometryObjects:
            rgb = geometry.meshColor[:3] if tint is None else np.asarray(tint, dtype=float)
            geometry.meshColor = np.array([*rgb, float(opacity)])
            if thinning != 1.0:  # a new shape: the copy shares its shapes with the robot's model
                geometry.geometry = _thinner(geometry.geometry, thinning)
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


def _thinner(shape, share: float):
    """``shape`` with ``share`` of its radius when it is round (a new object), else ``shape`` itself."""
    kind = type(shape)
    if kind.__name__ == "Sphere":
        return kind(share * shape.radius)
    if kind.__name__ in ("Cylinder", "Capsule"):
        return kind(share * shape.radius, 2.0 * shape.halfLength)
    return shape


def draw(vis: meshcat.Visualizer, robot: Robot, scene: Scene) -> dict[str, ArmViewer]:
    """Draw ``scene`` (replacing what was under ``/meshcat/rrrr``); returns the arms by name.

    The chosen arm is ``"arm"``, the ghosts ``"ghost0"``, ``"ghost1"`` ... The polylines of
    ``scene.paths`` go under ``rrrr/path/line``, ``rrrr/path/line1`` ..., the unreachable
    points under ``rrrr/path/unreachable``, the floor under ``rrrr/floor``, the overlay's
    description on ``rrrr/info`` (drawn last).
    """
    for arm in (scene.chosen, *scene.ghosts):
        as_vector(arm.q, size=robot.model.nq, what="q")
    vis[ROOT].delete()
    tolerance = 1e-6 * stage.reach(robot)
    drawn = [stage.placed_shapes(robot, robot.visual_model, scene.chosen.q)]
    arms = {}
    for i, ghost in enumerate(scene.ghosts):
        shapes = stage.placed_shapes(robot, robot.visual_model, ghost.q)
        skip = stage.coinciding(shapes, drawn, tolerance=tolerance)
        arm = ArmViewer(vis, robot, name=f"ghost{i}", tint=GHOST_COLOURS[i], opacity=GHOST_OPACITY, base=False,
                        skip=skip, thinning=GHOST_THINNING)
        arm.display(ghost.q)
        arms[f"ghost{i}"] = arm
        drawn.append(shapes)
    chosen = ArmViewer(vis, robot, name="arm")
    chosen.display(scene.chosen.q)
    arms["arm"] = chosen
    if scene.target is not None:
        sphere(vis, f"{ROOT}/target", scene.target, target_radius(robot), TARGET_COLOUR, opacity=0.4)
    for i, (points, rgb) in enumerate(scene.paths):  # under the trail: no depth written, drawn before it
        polyline(vis, f"{ROOT}/path/line{i or ''}", points, rgb, order=ORDER_PATH, depth_write=False)
    if scene.unreachable is not None:
        vis[f"{ROOT}/path/unreachable"].set_object(mg.Points(
            mg.PointsGeometry(scene.unreachable.T.astype(np.float32)),
            mg.PointsMaterial(size=UNREACHABLE_SIZE, color=rgb_int(UNREACHABLE_COLOUR))))
    line = _animate(vis, robot, chosen, scene) if scene.iterates is not None else None
    view = _view_points(robot, scene, line)
    stage.floor(vis, f"{ROOT}/floor", 1.1 * max(stage.reach(robot), float(np.linalg.norm(view[:, :2], axis=1).max())))
    overlay.publish(vis, _info(robot, scene, line, view, chosen.nodes))
    return arms


def _between(robot: Robot):
    """``between(q0, q1, s)``: the pose [rad] a share ``s`` of the way, revolute joints the short way round."""
    model = robot.model
    revolute = np.zeros(model.nv, dtype=bool)
    for joint in model.joints[1:]:
        if joint.shortname().startswith("JointModelR"):
            revolute[joint.idx_v:joint.idx_v + joint.nv] = True

    def between(q0, q1, share: float) -> np.ndarray:
        step = pin.difference(model, q0, q1)
        step[revolute] = wrap_array(step[revolute])
        return pin.integrate(model, q0, share * step)

    return between


def _animate(vis, robot: Robot, arm: ArmViewer, scene: Scene) -> Timeline:
    """The chosen arm through the (thinned) iterates to ``scene.chosen.q``; the trail (a solve's iterates: dots)."""
    line = timeline(scene, _between(robot))
    data = robot.model.createData()
    tips = np.array([endpoint_position(robot.model, data, q, robot.frame_id) for q in line.poses])
    steps = np.array([endpoint_position(robot.model, data, q, robot.frame_id) for q in line.steps])
    polyline(vis, f"{ROOT}/trail/line", tips, TRAIL_COLOUR, order=ORDER_TRAIL)  # over a planned path
    radius = 0.04 * stage.scale(robot)
    animation = Animation(default_framerate=FRAME_RATE)
    for key, q, tip in zip(line.keys, line.poses, tips):
        with animation.at_frame(vis, int(round(key * FRAME_RATE))) as frame:
            for node, matrix in arm.placements(q).items():
                frame[node].set_transform(matrix)
            frame[f"{ROOT}/trail/tip"].set_transform(mtf.translation_matrix(tip))
    vis[f"{ROOT}/trail/tip"].set_object(mg.Sphere(1.5 * radius), mg.MeshPhongMaterial(color=rgb_int(TRAIL_COLOUR)))
    # The animated nodes rest where the animation starts: the page may handle these transforms after
    # the animation (in no fixed order), and three.js skips writing a pose equal to the one it wrote last.
    vis[f"{ROOT}/trail/tip"].set_transform(mtf.translation_matrix(tips[0]))
    arm.display(line.poses[0])
    if scene.holds:  # a solve's iterates as dots (a path's points are its planned path already)
        colours = np.tile(np.array(TRAIL_COLOUR, dtype=np.float32)[:, None], (1, len(steps)))
        vis[f"{ROOT}/trail/points"].set_object(mg.Points(
            mg.PointsGeometry(steps.T.astype(np.float32), colours),
            mg.PointsMaterial(size=2.0 * radius, color=rgb_int(TRAIL_COLOUR))))
    vis.set_animation(animation, play=True, repetitions=float("inf") if scene.loop else 1)
    return line


def target_radius(robot: Robot) -> float:
    """The target sphere's radius [m]: :data:`TARGET_SHARE` of the arm's reach."""
    return TARGET_SHARE * stage.reach(robot)


def _view_points(robot: Robot, scene: Scene, line: Timeline | None) -> np.ndarray:
    """Every point [m] the camera must keep in view: the arms (joints and every part: tool, gripper), target, paths."""
    points = [np.vstack([stage.joint_points(robot, arm.q), stage.geometry_points(robot, arm.q)])
              for arm in (scene.chosen, *scene.ghosts)]
    if line is not None:
        points += [stage.geometry_points(robot, q) for q in line.steps]
    if scene.target is not None:
        points.append(scene.target + target_radius(robot) * np.vstack([np.eye(3), -np.eye(3)]))
    points += [path for path, _colour in scene.paths]
    if scene.unreachable is not None:
        points.append(scene.unreachable)
    return np.vstack(points)


def _step_lines(robot: Robot, scene: Scene, line: Timeline) -> list[dict]:
    """The panel's line for each step of the animation: when [s], which step, q [deg], error [m]."""
    data = robot.model.createData()
    out = []
    for k, (index, q, arrival) in enumerate(zip(line.indices, line.steps, line.arrivals)):
        name = f"{scene.step} {index + 1}/{len(scene.iterates)}" if index >= 0 else "solution"
        parts = [name]
        if line.times is not None:
            parts.append(f"t = {line.times[k] - line.times[0]:.2f} s")
        target = scene.step_targets[index] if scene.step_targets is not None and index >= 0 else scene.target
        if target is not None:
            error = np.linalg.norm(endpoint_position(robot.model, data, q, robot.frame_id) - target)
            parts.append(f"error {error:.3g} m")
        parts.append("q " + " ".join(f"{v:.1f}" for v in np.degrees(q)) + " deg")
        out.append({"t": float(arrival), "text": " · ".join(parts)})
    return out


def _speed_text(scene: Scene, line: Timeline) -> str:
    """The panel's speed: the ``--speed`` factor, and whether that is real time."""
    real = " (real time)" if line.times is not None and abs(line.speedup - 1.0) < 1e-12 else ""
    return f"{scene.speed:.3g}x{real}"


def _info(robot: Robot, scene: Scene, line: Timeline | None, view: np.ndarray, nodes: list[str]) -> dict:
    """The overlay's description of ``scene`` (:func:`rrrr_pin.viz.overlay.publish`).

    The solid arm's label follows its elbow through the animation: ``node`` (a scene node of
    the arm) and ``local`` (the elbow [m] in that node's frame) let the page read the animated
    transform; ``anchor`` [m] is the elbow in the final pose (the ghosts' only anchor).
    """
    chosen = scene.chosen.label or "solution"
    labels = [{"text": ghost.label, "colour": _hex(GHOST_COLOURS[i]), "anchor": stage.label_anchor(robot, ghost.q)}
              for i, ghost in enumerate(scene.ghosts) if ghost.label]
    if scene.chosen.label:
        label = {"text": scene.chosen.label, "colour": "#30343c", "anchor": stage.label_anchor(robot, scene.chosen.q)}
        by_name = {node.rsplit("/", 1)[-1]: node for node in nodes}
        follow = stage.elbow_geometry(robot, by_name)
        if follow is not None:
            label.update(node=by_name[follow[0]], local=[float(v) for v in follow[1]])
        labels.insert(0, label)
    legend = [{"colour": "#6f7a8c", "text": f"solid arm: {chosen}", "kind": "solid", "opacity": 1.0}]
    legend += [{"colour": _hex(GHOST_COLOURS[i]), "text": f"ghost: {ghost.label or f'solution {i + 1}'}",
                "kind": "ghost", "opacity": GHOST_OPACITY} for i, ghost in enumerate(scene.ghosts)]
    if scene.target is not None:
        legend.append({"colour": _hex(TARGET_COLOUR), "text": "target", "kind": "dot"})
    if line is not None:
        dots = f", {scene.step}s: dots" if scene.holds else ", the ball: now"
        legend.append({"colour": _hex(TRAIL_COLOUR), "text": f"endpoint trail{dots}", "kind": "line"})
    for _points, rgb in scene.paths:
        legend.append({"colour": _hex(rgb), "text": "planned path", "kind": "line"})
    if scene.unreachable is not None:
        legend.append({"colour": _hex(UNREACHABLE_COLOUR), "text": "unreachable points", "kind": "dot"})
    for label in labels:
        label["anchor"] = [float(v) for v in label["anchor"]]
    path = np.vstack([points for points, _rgb in scene.paths]) if scene.paths else None
    return {
        "title": scene.title or chosen,
        "rows": [list(row) for row in scene.panel] + ([] if line is None else [["speed", _speed_text(scene, line)]]),
        "speed": scene.speed,
        "steps": [] if line is None else _step_lines(robot, scene, line),
        "duration": None if line is None else line.duration,
        "labels": labels,
        "target": None if scene.target is None else {"centre": scene.target.tolist(),
                                                        "radius": target_radius(robot)},
        "legend": legend,
        "view": {"direction": stage.view_direction(robot, scene.chosen.q, path=path).tolist(), "points": view.tolist()},
    }


def export_html(robot: Robot, scene: Scene) -> str:
    """The self-contained HTML page of ``scene`` (meshcat's static export, with the overlay).

    Runs a loopback server only for the export and closes it before returning.
    """
    with LoopbackServer() as server:
        vis = connect(server)
        try:
            draw(vis, robot, scene)
            return overlay.inject(vis.static_html())
        finally:
            vis.window.close()


def serve(robot: Robot, scene: Scene, *, port: int = 0) -> tuple[LoopbackServer, meshcat.Visualizer]:
    """Start a live server on 127.0.0.1:``port`` (0: any free port) showing ``scene``, with the overlay.

    Returns the server (call ``close()`` when done; its ``web_url`` is the page) and the
    client visualizer (for further drawing). Raises :class:`~rrrr_pin.errors.ViewerError`
    for a busy port or a server that does not come up.
    """
    server = LoopbackServer(port=port, page_html=overlay.PAGE_HTML)
    try:
        vis = connect(server)
        draw(vis, robot, scene)
    except BaseException:
        server.close()
        raise
    return server, vis


def path_scene(solution, *, max_frames: int = 200, times=None, loop: bool = True, speed: float = 1.0) -> Scene:
    """The :class:`Scene` of a solved path (a :class:`rrrr_pin.path.PathSolution`).

    The arm plays through the solved points (joint angles [rad], thinned to ``max_frames``)
    with the endpoint's trail, the last solved point drawn solid; the planned path (every
    target [m]) is a blue polyline and its unreachable targets are red points. ``times``
    (N,) [s], one per path point and strictly increasing, plays the path in real time;
    without it each point takes :data:`PATH_PACE` s (3 to 10 s in all). ``loop=False``
    plays it once; ``speed`` [1] plays it that many times faster. Raises :class:`InvalidInput`
    when no point was solved (nothing to show).
    """
    reachable = np.asarray(solution.reachable, dtype=bool)
    solved = np.asarray(solution.q, dtype=float)[reachable]
    if len(solved) == 0:
        raise InvalidInput("path", "every point", "is out of reach; nothing to show")
    targets = np.asarray(solution.targets, dtype=float)
    if times is not None:
        times = np.asarray(times, dtype=float)
        if times.shape != (len(targets),):
            raise InvalidInput("times", times.shape, f"must have one time [s] per path point ({len(targets)})")
        times = times[reachable]
    count = len(solved)
    paths = ((targets, PATH_COLOUR),) if len(targets) >= 2 else ()
    rows = [("policy", f"{solution.policy} pitch"),
            ("points", f"{len(targets)} ({count} solved, {len(targets) - count} unreachable)"),
            ("breaks", str(len(solution.breaks)))]
    if times is not None:
        rows.append(("duration", f"{times[-1] - times[0]:.3g} s"))
    duration = float(np.clip(PATH_PACE * (count - 1), *PATH_TIME))
    return Scene(Arm(solved[-1], f"{solution.policy} path, last point"), iterates=solved, max_frames=max_frames,
                 paths=paths, unreachable=targets[~reachable], times=times, duration=duration, holds=False,
                 loop=loop, panel=tuple(rows), step="point", speed=speed, step_targets=targets[reachable],
                 title=f"Cartesian path ({solution.policy} pitch)")
