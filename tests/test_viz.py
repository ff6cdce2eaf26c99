"""The meshcat viewer: scenes checked in headless Chromium against closed-form FK (rrrr_pin.dh)."""

from __future__ import annotations

import os
import threading
from pathlib import Path

import browser
import numpy as np
import pytest

from rrrr_pin.errors import InvalidInput, ViewerError
from rrrr_pin.kinematics.dh import fk_position
from rrrr_pin.robot.model import load
from rrrr_pin.robot.urdf import LINK_COLOURS
from rrrr_pin.viz import (
    GHOST_OPACITY,
    GHOST_THINNING,
    MAX_FRAMES,
    PATH_COLOUR,
    Arm,
    Scene,
    draw,
    export_html,
    path_scene,
    serve,
    thin,
)
from rrrr_pin.viz.client import connect
from rrrr_pin.viz.server import THREAD_NAME, LoopbackServer

Q_A = np.radians([30.0, 20.0, -40.0, 60.0])
Q_B = np.radians([-100.0, 60.0, 30.0, -50.0])
ENDPOINT = "rrrr/arm/visuals/endpoint_0"
ARM_URDF = Path(__file__).resolve().parent.parent / "robots/open_manipulator_x_description/urdf/open_manipulator_x.urdf"


def _hex(rgb) -> int:
    r, g, b = (int(float(np.float32(c)) * 255) for c in rgb[:3])  # as Pinocchio converts
    return (r << 16) + (g << 8) + b


@pytest.fixture(scope="module")
def robot():
    return load()


@pytest.fixture(scope="module")
def chromium():
    browser.require_chromium()
    with browser.browser() as instance:
        yield instance


def _server_threads():
    return [t for t in threading.enumerate() if t.name == THREAD_NAME and t.is_alive()]


def _open_html(chromium, tmp_path, html: str):
    path = tmp_path / "scene.html"
    path.write_text(html, encoding="utf-8")
    page = chromium.new_page(viewport=browser.VIEWPORT)
    page.goto(path.resolve().as_uri(), wait_until="load", timeout=30_000)
    page.wait_for_function("() => window.viewer && window.viewer.scene", timeout=20_000)
    browser.wait_for_meshes(page, "rrrr/arm", 10)
    browser.wait_for_scene(page)
    return page


def _commands(html: str) -> list[dict]:
    """The scene commands an exported page holds."""
    import base64
    import re

    import umsgpack

    return [umsgpack.unpackb(base64.b64decode(blob)) for blob in
            re.findall(r'data:application/octet-binary;base64,([A-Za-z0-9+/=]+)"', html)]


def _info(html: str) -> dict:
    """The overlay's description an exported page holds."""
    import json

    (text,) = [c["value"] for c in _commands(html) if c.get("property") == "rrrr_info"]
    return json.loads(text)


def _arm_point(page, path: str) -> np.ndarray:
    """World position of a node, back in the arm's own frame [m]."""
    return np.array(browser.arm_point(page, path))


# ----------------------------------------------------------------------------- pure Python


def test_thin_keeps_first_last_and_bounds_count():
    assert thin(7, 100).tolist() == list(range(7))
    picked = thin(83_000, 100)
    assert len(picked) <= 100 and picked[0] == 0 and picked[-1] == 82_999
    assert np.all(np.diff(picked) > 0)
    gaps = np.diff(picked)
    assert gaps.max() - gaps.min() <= 1  # evenly spread


@pytest.mark.parametrize("bad", [[0.0, np.nan, 0.0, 0.0], "abcd", [[0.0, 1.0], [2.0, 3.0]]])
def test_scene_rejects_bad_configuration(bad):
    with pytest.raises(InvalidInput):
        Scene(Arm(bad))


def test_a_configuration_of_another_size_is_refused_when_drawn():
    """Scenes take any robot's q (nq values); drawing checks it against the robot."""
    with pytest.raises(InvalidInput, match="must have 4 values"):
        export_html(load(), Scene(Arm([0.0, 1.0, 2.0])))


def test_scene_rejects_bad_target_iterates_and_too_many_ghosts():
    with pytest.raises(InvalidInput, match="target"):
        Scene(Arm(Q_A), target=[1.0, np.inf, 0.0])
    with pytest.raises(InvalidInput, match="iterates"):
        Scene(Arm(Q_A), iterates=np.zeros((5, 3)))
    with pytest.raises(InvalidInput, match="ghosts"):
        Scene(Arm(Q_A), ghosts=tuple(Arm(Q_B) for _ in range(7)))


def test_scene_checks_its_paths_and_unreachable_points():
    line = np.array([[1.0, 0.0, 2.0], [1.2, 0.3, 2.1], [1.3, 0.5, 2.4]])
    scene = Scene(Arm(Q_A), paths=((line.tolist(), PATH_COLOUR),), unreachable=[])
    assert scene.paths[0][0].shape == (3, 3) and scene.paths[0][1] == PATH_COLOUR and scene.unreachable is None
    with pytest.raises(InvalidInput, match="path"):
        Scene(Arm(Q_A), paths=((line[:1], PATH_COLOUR),))  # one point is not a line
    with pytest.raises(InvalidInput, match="path"):
        Scene(Arm(Q_A), paths=((np.where(line > 2.3, np.nan, line), PATH_COLOUR),))
    with pytest.raises(InvalidInput, match="colour"):
        Scene(Arm(Q_A), paths=((line, (2.0, 0.0, 0.0)),))
    with pytest.raises(InvalidInput, match="unreachable"):
        Scene(Arm(Q_A), unreachable=np.zeros((2, 2)))


def test_path_scene_draws_the_path_and_its_unreachable_points(robot):
    import base64
    import re

    import umsgpack

    from rrrr_pin import path

    targets = path.line_path([1.0, 0.0, 2.5], [4.0, 0.0, 2.5], steps=20)
    solution = path.solve_path(targets, robot.links)
    scene = path_scene(solution)
    assert len(scene.iterates) == int(solution.reachable.sum())
    np.testing.assert_array_equal(scene.unreachable, targets[~solution.reachable])
    html = export_html(robot, scene)
    commands = [umsgpack.unpackb(base64.b64decode(blob)) for blob in
                re.findall(r'data:application/octet-binary;base64,([A-Za-z0-9+/=]+)"', html)]
    by_path = {c["path"]: c for c in commands if "path" in c}
    drawn = {}
    for name in ("line", "unreachable"):
        position = by_path[f"/meshcat/rrrr/path/{name}"]["object"]["geometries"][0]["data"]["attributes"]["position"]
        drawn[name] = np.frombuffer(position["array"].data, dtype=np.float32).reshape(-1, 3)
    np.testing.assert_allclose(drawn["line"], targets, atol=1e-6)
    np.testing.assert_allclose(drawn["unreachable"], targets[~solution.reachable], atol=1e-6)
    nothing = path.solve_path(path.line_path([4.0, 0.0, 2.5], [5.0, 0.0, 2.5], steps=3), robot.links)
    with pytest.raises(InvalidInput, match="out of reach"):
        path_scene(nothing)


def test_server_rejects_bad_port_and_busy_port():
    with pytest.raises(ViewerError, match="70000"):
        LoopbackServer(port=70000)
    with LoopbackServer() as first:
        with pytest.raises(ViewerError, match=f"port {first.port} on 127.0.0.1 is busy"):
            LoopbackServer(port=first.port)
    assert browser.listening_sockets(os.getpid()) == [] or all(
        port != first.port for _, port in browser.listening_sockets(os.getpid()))


def test_export_leaves_no_server_behind(robot):
    before = set(browser.listening_sockets(os.getpid()))
    html = export_html(robot, Scene(Arm(Q_A), target=fk_position(Q_A, robot.links)))
    assert "MeshCat.Viewer" in html and "handle_command_bytearray" in html
    assert _server_threads() == []
    assert set(browser.listening_sockets(os.getpid())) == before


def test_connect_to_closed_server_is_a_viewer_error():
    server = LoopbackServer()
    server.close()
    with pytest.raises(ViewerError, match="closed"):
        connect(server)


def _linear(q0, q1, share):
    return q0 + share * (q1 - q0)


def test_a_solve_animation_lasts_two_to_four_seconds_and_holds_each_iterate():
    from rrrr_pin.viz import END_HOLD, SOLVE_TIME, START_HOLD, timeline

    for count in (2, 6, 40, 1000):
        iterates = np.linspace(np.zeros(4), Q_A, count)
        line = timeline(Scene(Arm(Q_A), iterates=iterates), _linear)
        moving = line.arrivals[-1] - line.arrivals[0]
        assert SOLVE_TIME[0] - 1e-9 <= moving <= SOLVE_TIME[1] + 1e-9
        assert np.isclose(line.arrivals[0], START_HOLD) and np.isclose(line.duration, line.arrivals[-1] + END_HOLD)
        assert np.all(np.diff(line.keys) > 0) and np.allclose(line.keys * 1000, np.round(line.keys * 1000))
        for arrival, step in zip(line.arrivals, line.steps):  # each step is a keyframe, then held a while
            at = int(np.argmin(np.abs(line.keys - arrival)))
            np.testing.assert_allclose(line.poses[at], step, atol=1e-12)
            if at + 1 < len(line.keys) and len(line.steps) < 20:
                np.testing.assert_allclose(line.poses[at + 1], step, atol=1e-12)
                assert line.keys[at + 1] - line.keys[at] > 0.1


def test_a_timed_animation_plays_in_real_time_and_moves_in_joint_space():
    from rrrr_pin.viz import START_HOLD, SUB_RATE, timeline

    times = np.array([0.0, 0.5, 0.75, 2.0])
    iterates = np.array([Q_A, Q_B, Q_A, Q_B])
    line = timeline(Scene(Arm(Q_B), iterates=iterates, times=times, holds=False), _linear)
    np.testing.assert_allclose(line.arrivals, START_HOLD + times, atol=1e-12)
    # between 0.75 s and 2.0 s the arm passes through joint-space interpolated poses
    inside = (line.keys > START_HOLD + 0.75 + 1e-9) & (line.keys < START_HOLD + 2.0 - 1e-9)
    assert inside.sum() >= int(1.25 * SUB_RATE) - 2
    for key, pose in zip(line.keys[inside], line.poses[inside]):
        share = (key - START_HOLD - 0.75) / 1.25
        np.testing.assert_allclose(pose, Q_A + share * (Q_B - Q_A), atol=1e-2)
    with pytest.raises(InvalidInput, match="times"):
        Scene(Arm(Q_B), iterates=iterates, times=[0.0, 1.0, 1.0, 2.0])
    with pytest.raises(InvalidInput, match="times"):
        Scene(Arm(Q_B), iterates=iterates, times=[0.0, 1.0])


@pytest.mark.parametrize("span", [3600.0, 1e12])
def test_a_long_timed_animation_plays_faster_with_bounded_keyframes(span):
    """An hour (or 30,000 years) of trajectory plays in MAX_PLAY s, with at most MAX_KEYS keyframes between steps."""
    from rrrr_pin.viz import END_HOLD, MAX_KEYS, MAX_PLAY, START_HOLD, speedup, timeline

    count = 150
    times = span * np.linspace(0.0, 1.0, count) ** 2
    iterates = np.linspace(Q_A, Q_B, count)
    line = timeline(Scene(Arm(Q_B), iterates=iterates, times=times, holds=False, max_frames=count), _linear)
    assert line.speedup == pytest.approx(span / MAX_PLAY) and speedup(span) == line.speedup
    np.testing.assert_allclose(line.arrivals, START_HOLD + times[line.indices] * MAX_PLAY / span, atol=1e-9)
    assert line.duration == pytest.approx(START_HOLD + MAX_PLAY + END_HOLD, abs=1e-3)
    assert len(line.keys) <= MAX_KEYS + 2 * count + 2 and np.all(np.diff(line.keys) > 0)
    short = timeline(Scene(Arm(Q_B), iterates=iterates, times=times * 30.0 / span, holds=False,
                           max_frames=count), _linear)
    assert short.speedup == 1.0 and speedup(30.0) == 1.0  # up to MAX_PLAY: real time


def test_speed_scales_the_animation_not_its_holds():
    from rrrr_pin.viz import END_HOLD, SOLVE_TIME, START_HOLD, timeline

    times = np.array([0.0, 0.1, 0.3, 0.6])
    iterates = np.array([Q_A, Q_B, Q_A, Q_B])
    for speed in (0.01, 0.25, 1.0, 4.0, 100.0):
        line = timeline(Scene(Arm(Q_B), iterates=iterates, times=times, holds=False, speed=speed), _linear)
        np.testing.assert_allclose(line.arrivals, START_HOLD + times / speed, atol=1e-12)
        assert line.speedup == speed and line.duration == pytest.approx(START_HOLD + 0.6 / speed + END_HOLD,
                                                                        abs=1e-3)
    solve = [timeline(Scene(Arm(Q_B), iterates=iterates, speed=speed), _linear) for speed in (1.0, 0.5)]
    moving = [line.arrivals[-1] - line.arrivals[0] for line in solve]
    assert SOLVE_TIME[0] <= moving[0] <= SOLVE_TIME[1] and moving[1] == pytest.approx(2 * moving[0])
    for bad in (0.0, -1.0, np.nan, np.inf, 1e3, 1e-3, "fast"):
        with pytest.raises(InvalidInput, match="speed"):
            Scene(Arm(Q_B), iterates=iterates, speed=bad)


def test_the_target_is_small_beside_the_arm_and_the_trail_lies_over_the_path(robot):
    from rrrr_pin import path
    from rrrr_pin.viz import TARGET_SHARE
    from rrrr_pin.viz.stage import reach

    arm = load(ARM_URDF, frame="end_effector_link")
    for each in (robot, arm):
        q = np.zeros(each.model.nq)
        html = export_html(each, Scene(Arm(q), target=[0.1, 0.1, 0.1]))
        (sphere,) = [c for c in _commands(html) if c.get("path") == "/meshcat/rrrr/target"
                     and c.get("type") == "set_object"]
        radius = sphere["object"]["geometries"][0]["radius"]
        assert radius == pytest.approx(TARGET_SHARE * reach(each)) and radius <= 0.025 * reach(each)
        assert _info(html)["target"]["radius"] == pytest.approx(radius)
    assert TARGET_SHARE * reach(robot) <= 0.2 * min(robot.links.as_tuple())  # the paper arm: a fifth of a4
    targets = path.line_path([1.0, 0.0, 2.5], [2.0, 1.0, 2.0], steps=7)
    commands = _commands(export_html(robot, path_scene(path.solve_path(targets, robot.links))))
    lines = {c["path"]: c["object"] for c in commands if c.get("type") == "set_object"
             and c["path"] in ("/meshcat/rrrr/path/line", "/meshcat/rrrr/trail/line")}
    trail, planned = lines["/meshcat/rrrr/trail/line"], lines["/meshcat/rrrr/path/line"]
    assert trail["object"]["renderOrder"] > planned["object"]["renderOrder"] > 0  # after the arm, ghosts, floor
    assert planned["materials"][0]["depthWrite"] is False and trail["materials"][0]["transparent"]


def test_the_camera_keeps_every_part_of_the_arm_in_view():
    """The view points hold each part's whole box: the paper arm's endpoint ball, a real arm's gripper."""
    from rrrr_pin.viz.stage import geometry_points

    paper = load()
    points = geometry_points(paper, Q_A)
    tip = fk_position(Q_A, paper.links)
    ball = 0.13 * min(paper.links.as_tuple())  # the endpoint sphere's radius (rrrr_pin.robot.urdf)
    corners = points[np.abs(np.linalg.norm(points - tip, axis=1) - np.sqrt(3) * ball) < 1e-9]  # the ball's box
    assert len(corners) == 8 and np.allclose(corners.mean(axis=0), tip, atol=1e-12)
    arm = load(ARM_URDF, frame="end_effector_link")
    q = np.radians([28.0, -24.9, 10.3, 7.3])
    view = np.array(_info(export_html(arm, Scene(Arm(q), target=[0.2, 0.1, 0.25])))["view"]["points"])
    gripper = [i for i, g in enumerate(arm.visual_model.geometryObjects) if g.name.startswith("gripper")]
    assert gripper
    for corner in geometry_points(arm, q):
        assert np.min(np.linalg.norm(view - corner, axis=1)) < 1e-9


def test_ghost_parts_on_the_solid_arm_are_found_and_others_are_not(robot):
    from rrrr_pin.viz.stage import coinciding, placed_shapes

    chosen = placed_shapes(robot, robot.visual_model, Q_A)
    same_shoulder = Q_A + np.radians([0.0, 0.0, 25.0, -10.0])  # only link 3 on moves
    flipped = Q_A + np.radians([180.0, 0.0, 0.0, 0.0])  # the column turns about its own axis
    found = coinciding(placed_shapes(robot, robot.visual_model, same_shoulder), [chosen], tolerance=1e-9)
    assert {"link1_0", "link1_1", "link2_0", "link2_1", "link3_1"} <= found
    assert not found & {"link3_0", "link4_0", "link4_1", "endpoint_0"}
    found = coinciding(placed_shapes(robot, robot.visual_model, flipped), [chosen], tolerance=1e-9)
    assert {"link1_0", "link1_1", "link2_1"} <= found and "link2_0" not in found


def test_the_camera_looks_across_the_arm_plane(robot):
    from rrrr_pin.viz.stage import VIEW_ELEVATION, view_direction

    for q in (Q_A, Q_B):
        tool = fk_position(q, robot.links)
        across = np.cross([0.0, 0.0, 1.0], tool / np.linalg.norm(tool))
        across /= np.linalg.norm(across)
        view = view_direction(robot, q)
        assert np.isclose(np.linalg.norm(view), 1.0) and np.isclose(view[2], np.sin(VIEW_ELEVATION))
        assert abs(view @ across) > 0.7  # nearly square-on to the plane, not edge-on
    # a horizontal circle is not seen edge-on: the camera rises, still across the arm's plane
    turn = np.linspace(0.0, 2 * np.pi, 30)
    circle = np.c_[1.5 + 0.5 * np.cos(turn), 0.5 * np.sin(turn), np.full_like(turn, 2.0)]
    raised = view_direction(robot, Q_A, path=circle)
    assert raised[2] > np.sin(VIEW_ELEVATION) + 0.1
    line = np.linspace([1.0, 0.0, 2.0], [2.0, 0.5, 2.0], 10)  # a line has no plane: the default view
    np.testing.assert_allclose(view_direction(robot, Q_A, path=line), view_direction(robot, Q_A))


# ----------------------------------------------------------------------------- in the browser


def test_static_html_draws_the_arm_at_q(chromium, robot, tmp_path):
    target = fk_position(Q_A, robot.links)
    page = _open_html(chromium, tmp_path, export_html(robot, Scene(Arm(Q_A, "A"), target=target)))
    try:
        arm = [o for o in browser.scene_objects(page, "rrrr/arm/") if o["type"] == "Mesh"]
        assert len(arm) == len(robot.visual_model.geometryObjects)
        colours = {o["colour"] for o in arm}
        for name in ("link1", "link2", "link3", "link4", "endpoint"):
            assert _hex(LINK_COLOURS[name]) in colours, name
        assert all(o["visible"] and not o["transparent"] for o in arm)
        # The endpoint sphere sits where the closed-form FK puts it.
        np.testing.assert_allclose(_arm_point(page, ENDPOINT), target, atol=1e-5)
        np.testing.assert_allclose(_arm_point(page, "rrrr/target"), target, atol=1e-5)
        # The arm is really painted: hiding it changes many pixels.
        with_arm = browser.screenshot(page)
        page.evaluate("() => { const arm = window.viewer.scene_tree.find(['meshcat', 'rrrr', 'arm']);"
                      " arm.object.visible = false; window.viewer.set_dirty(); }")
        without_arm = browser.screenshot(page)
        assert browser.changed_pixels(with_arm, without_arm) > 2000
    finally:
        page.close()


def test_ghosts_are_transparent_labelled_and_placed(chromium, robot, tmp_path):
    ghosts = (Arm(Q_B, "other"), Arm(np.radians([10.0, 80.0, -90.0, 10.0]), "third"))
    page = _open_html(chromium, tmp_path, export_html(robot, Scene(Arm(Q_A), ghosts=ghosts)))
    try:
        for i, ghost in enumerate(ghosts):
            meshes = [o for o in browser.scene_objects(page, f"rrrr/ghost{i}/") if o["type"] == "Mesh"]
            assert meshes
            assert all(o["transparent"] and abs(o["opacity"] - GHOST_OPACITY) < 1e-6 for o in meshes)
            assert GHOST_OPACITY <= 0.5  # faint beside the opaque solid arm
            np.testing.assert_allclose(_arm_point(page, f"rrrr/ghost{i}/visuals/endpoint_0"),
                                       fk_position(ghost.q, robot.links), atol=1e-5)
        solid = [o for o in browser.scene_objects(page, "rrrr/arm/") if o["type"] == "Mesh"]
        assert solid and all(o["opacity"] == 1 and not o["transparent"] for o in solid)
        radii = page.evaluate("""() => { const out = {};
            window.viewer.scene.traverse((o) => { if (!o.isMesh || !o.geometry.parameters) return;
                let names = [], n = o; while (n) { if (n.name) names.unshift(n.name); n = n.parent; }
                const p = o.geometry.parameters; out[names.join('/')] = p.radiusTop || p.radius; });
            return out; }""")
        thin = [(name, r) for name, r in radii.items() if "rrrr/ghost" in name and r]
        assert thin
        for name, r in thin:  # a ghost's round parts are thinner than the solid arm's same part
            part = name.split("/visuals/")[1]
            assert r == pytest.approx(GHOST_THINNING * radii[f"{name.split('/ghost')[0]}/arm/visuals/{part}"],
                                      rel=1e-6), name
        swatches = page.evaluate("""() => [...document.querySelectorAll('#rrrr-overlay .rrrr-legend div')].map(
            (row) => { const s = row.querySelector('.rrrr-swatch'), r = s.getBoundingClientRect();
                return [row.textContent, Number(getComputedStyle(s).opacity), r.height]; })""")
        (solid_row,) = [row for row in swatches if row[0].startswith("solid arm")]
        ghost_rows = [row for row in swatches if row[0].startswith("ghost")]
        assert len(ghost_rows) == 2 and solid_row[1] == 1
        assert all(row[1] == pytest.approx(GHOST_OPACITY) and row[2] < solid_row[2] for row in ghost_rows)
        page.wait_for_function("() => document.querySelectorAll('#rrrr-overlay .rrrr-label').length > 0")
        labels = page.evaluate("() => [...document.querySelectorAll('#rrrr-overlay .rrrr-label')]"
                               ".map((e) => e.textContent)")
        assert sorted(labels) == sorted(g.label for g in ghosts)
    finally:
        page.close()


def test_animation_plays_the_iterates_thinned(chromium, robot, tmp_path):
    start, end = np.radians([-30.0, 0.0, -30.0, 60.0]), Q_A
    iterates = np.linspace(start, end, 1000)  # like a long paper-mode solve
    page = _open_html(chromium, tmp_path, export_html(robot, Scene(Arm(end), iterates=iterates)))
    try:
        steps = page.evaluate("() => window.rrrrOverlay.info.steps.length")
        assert steps <= MAX_FRAMES
        browser.seek(page, 0.0)
        np.testing.assert_allclose(_arm_point(page, ENDPOINT), fk_position(start, robot.links), atol=1e-4)
        np.testing.assert_allclose(_arm_point(page, "rrrr/trail/tip"), fk_position(start, robot.links),
                                   atol=1e-4)
        browser.seek(page, 1.0)
        np.testing.assert_allclose(_arm_point(page, ENDPOINT), fk_position(end, robot.links), atol=1e-4)
        trail = [o for o in browser.scene_objects(page, "rrrr/trail/") if o["type"] in ("Line", "Points")]
        assert len(trail) == 2
    finally:
        page.close()


def _wait_for_endpoint(page, expected) -> None:
    """Wait (20 s at most) until the solid arm's endpoint is at ``expected`` [m] (a live page streams its scene)."""
    page.wait_for_function(
        f"""(want) => {{ const p = ({browser.ARM_POINT_JS})({ENDPOINT!r});
            return p !== null && [0, 1, 2].every((i) => Math.abs(p[i] - want[i]) < 1e-5); }}""",
        arg=[float(v) for v in expected], timeout=20_000)


def test_live_server_updates_the_page_and_binds_loopback_only(chromium, robot):
    server, vis = serve(robot, Scene(Arm(Q_A)), port=0)
    try:
        listening = browser.listening_sockets(os.getpid())
        assert server.port in {port for _, port in listening}
        assert all(browser.is_loopback(address) for address, _ in listening), listening
        page = browser.open_viewer(chromium, server.web_url)
        _wait_for_endpoint(page, fk_position(Q_A, robot.links))
        first = browser.screenshot(page)
        draw(vis, robot, Scene(Arm(Q_B)))
        expected = fk_position(Q_B, robot.links)
        _wait_for_endpoint(page, expected)
        np.testing.assert_allclose(_arm_point(page, ENDPOINT), fk_position(Q_B, robot.links), atol=1e-5)
        second = browser.screenshot(page)
        assert browser.changed_pixels(first, second) > 2000
        page.close()
    finally:
        vis.window.close()
        server.close()
    assert not server.running and _server_threads() == []
    assert server.port not in {port for _, port in browser.listening_sockets(os.getpid())}
