"""The viewer as a roboticist sees it, in headless Chromium: labels, camera, animation, panel, z-fighting.

Every measurement is taken in the page, with the page's own camera (``window.viewer.camera``)
and the DOM's own boxes; the numbers on screen are checked against what ``rrrr-pin solve
--json`` prints.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import browser
import numpy as np
import pytest

from rrrr_pin.cli.view_cmd import scene_for
from rrrr_pin.methods import solve
from rrrr_pin.robot.model import load
from rrrr_pin.viz import Arm, Scene, export_html, path_scene, serve

ROOT = Path(__file__).resolve().parent.parent
ARM_URDF = ROOT / "robots" / "open_manipulator_x_description" / "urdf" / "open_manipulator_x.urdf"
ENDPOINT = "rrrr/arm/visuals/endpoint_0"

# Each view of the issue: the demo, the min-norm view, custom links, a real arm.
VIEWS = {
    "demo": (None, {}, [1.5, -1.0, 2.5], "newton"),
    "min-norm": (None, {}, [1.5, -1.0, 2.5], "min-norm"),
    "links": (None, {"links": (1.0, 0.8, 0.6, 0.3)}, [0.5, 0.3, 0.9], "newton"),
    "arm": (ARM_URDF, {"frame": "end_effector_link"}, [0.2, 0.1, 0.25], "min-norm"),
}

PROJECT_JS = """([points, world]) => { const v = window.viewer, cam = v.camera; cam.updateMatrixWorld();
    const m = world ? new cam.matrixWorld.constructor() : v.scene_tree.find(['meshcat']).object.matrixWorld;
    const V = cam.position.constructor;
    const w = v.dom_element.offsetWidth, h = v.dom_element.offsetHeight;
    return points.map((p) => { const q = new V(p[0], p[1], p[2]).applyMatrix4(m).project(cam);
        return [(q.x + 1) / 2 * w, (1 - q.y) / 2 * h, q.z]; }); }"""

TARGET_BOX_JS = """([c, r]) => { const v = window.viewer, cam = v.camera; cam.updateMatrixWorld();
    const m = v.scene_tree.find(['meshcat']).object.matrixWorld, V = cam.position.constructor;
    const w = v.dom_element.offsetWidth, h = v.dom_element.offsetHeight;
    const centre = new V(...c).applyMatrix4(m), up = new V(0, 1, 0).applyQuaternion(cam.getWorldQuaternion(
        cam.quaternion.clone()));
    const a = centre.clone().project(cam), b = centre.clone().add(up.multiplyScalar(r)).project(cam);
    const x = (a.x + 1) / 2 * w, y = (1 - a.y) / 2 * h, R = Math.hypot((b.x + 1) / 2 * w - x, (1 - b.y) / 2 * h - y);
    return [x - R, y - R, x + R, y + R]; }"""

LABELS_JS = """() => [...document.querySelectorAll('#rrrr-overlay .rrrr-label')].map((e) => {
    const r = e.getBoundingClientRect(); return {text: e.textContent, box: [r.left, r.top, r.right, r.bottom]}; })"""

CORNERS_JS = """(prefix) => { const out = [];
    window.viewer.scene.traverse((o) => { if (!o.isMesh) return;
        let names = [], n = o; while (n) { if (n.name) names.unshift(n.name); n = n.parent; }
        const name = names.join('/'); if (!name.includes(prefix)) return;
        const g = o.geometry; g.computeBoundingBox(); const b = g.boundingBox, V = b.min.constructor; const c = [];
        for (let i = 0; i < 8; i++) c.push(new V(i & 1 ? b.max.x : b.min.x, i & 2 ? b.max.y : b.min.y,
            i & 4 ? b.max.z : b.min.z).applyMatrix4(o.matrixWorld).toArray());
        out.push({name, corners: c}); });
    return out; }"""


@pytest.fixture(scope="module")
def chromium():
    browser.require_chromium()
    with browser.browser() as instance:
        yield instance


def _robot(view):
    urdf, options, _target, _method = VIEWS[view]
    return load(urdf, **options) if urdf else load(**options)


def _solve_scene(view, *, loop=True):
    robot = _robot(view)
    _urdf, _options, target, method = VIEWS[view]
    iterative = method == "newton"
    result = solve(robot, target, method=method, record=iterative)
    return robot, result, scene_for(robot, result, all_branches=True, animate=iterative, loop=loop)


def _open(chromium, tmp_path, html: str, name: str = "scene.html"):
    path = tmp_path / name
    path.write_text(html, encoding="utf-8")
    page = chromium.new_page(viewport=browser.VIEWPORT)
    page.goto(path.resolve().as_uri(), wait_until="load", timeout=30_000)
    browser.wait_for_scene(page)
    page.evaluate("() => window.viewer.animator.pause()")  # software rendering: no frames while measuring
    browser.rendered(page)
    return page


def _hit(a, b) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def _inside(points, viewport=browser.VIEWPORT) -> bool:
    points = np.asarray(points)
    return bool(np.all((points[:, 0] >= 0) & (points[:, 0] <= viewport["width"]) & (points[:, 1] >= 0)
                       & (points[:, 1] <= viewport["height"]) & (points[:, 2] < 1)))


def _trail(page) -> np.ndarray:
    """The trail line's points [m] as the page holds them (its geometry, in the arm's frame)."""
    return np.array(page.evaluate("""() => { let out = [];
        window.viewer.scene.traverse((o) => { if (!o.isLine) return;
            let names = [], n = o; while (n) { if (n.name) names.unshift(n.name); n = n.parent; }
            if (!names.join('/').includes('rrrr/trail') && !names.join('/').includes('rrrr/path')) return;
            const a = o.geometry.attributes.position.array;
            for (let i = 0; i < a.length; i += 3) out.push([a[i], a[i + 1], a[i + 2]]); });
        return out; }""") or np.zeros((0, 3))).reshape(-1, 3)


@pytest.mark.parametrize("view", list(VIEWS))
def test_labels_clear_each_other_and_the_target_and_the_scene_is_in_view(chromium, tmp_path, view):
    robot, result, scene = _solve_scene(view)
    page = _open(chromium, tmp_path, export_html(robot, scene))
    try:
        browser.seek_end(page)
        labels = page.evaluate(LABELS_JS)
        expected = [scene.chosen.label, *(g.label for g in scene.ghosts)]
        assert sorted(label["text"] for label in labels) == sorted(expected)
        target = page.evaluate(TARGET_BOX_JS, [list(result.target), page.evaluate(
            "() => window.rrrrOverlay.info.target.radius")])
        for i, a in enumerate(labels):
            assert not _hit(a["box"], target), (a["text"], "covers the target")
            assert 0 <= a["box"][0] and a["box"][2] <= browser.VIEWPORT["width"], a
            for b in labels[i + 1:]:
                assert not _hit(a["box"], b["box"]), (a["text"], b["text"])
        # the arm and ghosts (every mesh), the target and the trail project inside the window
        meshes = [o["world"] for o in browser.scene_objects(page, "rrrr/") if o["type"] == "Mesh"
                  and "/floor/" not in o["name"]]
        assert len(meshes) > 5 and _inside(page.evaluate(PROJECT_JS, [meshes, True]))
        # every corner of every part of the solid arm (a real arm's gripper too) is inside the window
        parts = page.evaluate(CORNERS_JS, "rrrr/arm/")
        corners = [c for part in parts for c in part["corners"]]
        assert len(parts) == len(robot.visual_model.geometryObjects) and _inside(page.evaluate(PROJECT_JS,
                                                                                               [corners, True]))
        points = np.vstack([[result.target], _trail(page)])
        assert _inside(page.evaluate(PROJECT_JS, [points.tolist(), False]))
        # square-on to the arm's plane, not edge-on: the camera looks along its normal more than along it
        look, tool = page.evaluate("""() => { const v = window.viewer, c = v.camera, d = c.position.clone();
            c.getWorldDirection(d); const inv = v.scene_tree.find(['meshcat']).object.matrixWorld.clone().invert();
            let far = null;
            v.scene_tree.find(['meshcat', 'rrrr', 'arm']).object.traverse((o) => { if (!o.isMesh) return;
                const p = c.position.clone(); o.getWorldPosition(p); p.applyMatrix4(inv);
                if (far === null || Math.hypot(p.x, p.y) > Math.hypot(far[0], far[1])) far = p.toArray(); });
            return [d.transformDirection(inv).toArray(), far]; }""")
        normal = np.cross([0.0, 0.0, 1.0], tool) / np.linalg.norm(np.asarray(tool)[:2])
        assert abs(np.asarray(look) @ normal) > 0.6, look
        _no_ghost_on_the_solid_arm(page)
    finally:
        page.close()


def _no_ghost_on_the_solid_arm(page) -> None:
    """No ghost part has the same world box as the same part of the solid arm (their surfaces would z-fight)."""
    boxes = page.evaluate(CORNERS_JS, "rrrr/")
    solid = {b["name"].rsplit("/", 1)[-1]: np.sort(np.round(b["corners"], 6), axis=0)
             for b in boxes if "rrrr/arm/" in b["name"]}
    ghosts = [b for b in boxes if "rrrr/ghost" in b["name"]]
    assert ghosts
    for ghost in ghosts:
        part = ghost["name"].rsplit("/", 1)[-1]
        if part in solid:
            corners = np.sort(np.round(ghost["corners"], 6), axis=0)
            assert not np.allclose(corners, solid[part], atol=1e-6), ghost["name"]


def _endpoint_at(page, seconds: float) -> np.ndarray:
    browser.show_time(page, seconds)
    return np.array(browser.arm_point(page, ENDPOINT))


def test_the_solve_animation_moves_slowly_and_loops(chromium, tmp_path):
    robot, result, scene = _solve_scene("demo")
    page = _open(chromium, tmp_path, export_html(robot, scene))
    try:
        duration = page.evaluate("() => window.viewer.animator.duration")
        assert 2.0 <= duration <= 6.0
        early, later = _endpoint_at(page, 0.5), _endpoint_at(page, 1.5)
        final = _endpoint_at(page, duration)
        assert np.linalg.norm(early - later) > 1e-3 and np.linalg.norm(later - final) > 1e-3
        # meshcat's own controls: play, at 4x (its timeScale), past the end: it starts over
        page.evaluate("() => { const a = window.viewer.animator; a.mixer.timeScale = 4; a.reset(); a.play(); }")
        seen, deadline = [], time.monotonic() + 20
        while time.monotonic() < deadline:
            state = page.evaluate("() => { const a = window.viewer.animator, x = a.actions[0];"
                                  " return [x._loopCount, x.time, a.playing]; }")
            seen.append((*state, browser.arm_point(page, ENDPOINT)))
            if state[0] >= 1 and state[1] < 0.5 * duration:
                break
            time.sleep(0.05)
        loops, t, playing, point = seen[-1]
        assert loops >= 1 and playing, seen[-3:]
        assert np.linalg.norm(np.array(point) - final) > 1e-3  # replaying, not stuck on the solution
        page.evaluate("() => window.viewer.animator.pause()")  # pause holds the pose, frame after frame
        held = page.evaluate("() => [window.viewer.animator.actions[0].time, window.rrrrOverlay.frame]")
        page.wait_for_function("(f) => window.rrrrOverlay.frame >= f + 10", arg=held[1], timeout=20_000)
        assert page.evaluate("() => window.viewer.animator.actions[0].time") == held[0]
    finally:
        page.close()


def test_once_plays_once_and_stays_on_the_solution(chromium, tmp_path):
    robot, result, scene = _solve_scene("demo", loop=False)
    page = _open(chromium, tmp_path, export_html(robot, scene))
    try:
        assert page.evaluate("() => window.viewer.animator.actions[0].repetitions") == 1
        page.evaluate("() => { const a = window.viewer.animator; a.mixer.timeScale = 8; a.reset(); a.play(); }")
        page.wait_for_function("() => !window.viewer.animator.playing", timeout=20_000)
        browser.rendered(page)
        np.testing.assert_allclose(browser.arm_point(page, ENDPOINT), result.target, atol=1e-6)
    finally:
        page.close()


def test_the_panel_shows_what_solve_json_prints(chromium, tmp_path, capsys):
    from rrrr_pin.cli import main

    target = ["1.5", "-1", "2.5"]
    assert main(["solve", *target, "--json"]) == 0
    printed = json.loads(capsys.readouterr().out)
    out = tmp_path / "view.html"
    assert main(["view", *target, "--animate", "--html", str(out)]) == 0
    page = chromium.new_page(viewport=browser.VIEWPORT)
    try:
        page.goto(out.resolve().as_uri(), wait_until="load", timeout=30_000)
        browser.wait_for_scene(page)
        browser.seek_end(page)
        text = page.inner_text("#rrrr-overlay .rrrr-panel")
        for value in printed["q_deg"]:
            assert f"{value:.3f}" in text, (value, text)
        assert f"{printed['position_error']:.3g} m" in text
        assert printed["method"] in text and f"{printed['pitch_deg']:.3f}" in text
        assert f"{printed['branch']['shoulder']}/{printed['branch']['elbow']}" in text
        step = page.inner_text("#rrrr-overlay .rrrr-step")
        assert "solution" in step or f"{printed['iterations'] + 1}/" in step, step
        legend = page.inner_text("#rrrr-overlay .rrrr-legend")
        assert "target" in legend and "trail" in legend
    finally:
        page.close()


def test_a_timed_path_plays_in_real_time_with_its_point_on_the_panel(chromium, tmp_path):
    from rrrr_pin import path

    robot = load()
    targets = path.line_path([1.0, 0.0, 2.5], [2.0, 1.0, 2.0], steps=7)
    solution = path.solve_path(targets, robot.links)
    times = np.array([0.0, 0.2, 0.5, 0.9, 1.4, 2.0, 2.7])
    page = _open(chromium, tmp_path, export_html(robot, path_scene(solution, times=times)))
    try:
        steps = page.evaluate("() => window.rrrrOverlay.info.steps.map((s) => s.t)")
        np.testing.assert_allclose(np.diff(steps), np.diff(times), atol=1e-9)
        for k in (0, 3, 6):  # each time sought, then a frame drawn at that time: the arm and panel of that point
            browser.show_time(page, steps[k])
            np.testing.assert_allclose(browser.arm_point(page, ENDPOINT), targets[k], atol=1e-6)
            assert f"point {k + 1}/7" in page.inner_text("#rrrr-overlay .rrrr-step")
            assert f"t = {times[k]:.2f} s" in page.inner_text("#rrrr-overlay .rrrr-step")
        legend = page.inner_text("#rrrr-overlay .rrrr-legend")
        assert "planned path" in legend and "trail" in legend
        assert _inside(page.evaluate(PROJECT_JS, [targets.tolist(), False]))
        # the trail is drawn after the planned path, which writes no depth: on it, not z-fighting with it
        lines = page.evaluate("""() => { const out = {};
            window.viewer.scene.traverse((o) => { if (!o.isLine) return;
                let names = [], n = o; while (n) { if (n.name) names.unshift(n.name); n = n.parent; }
                out[names.join('/')] = [o.renderOrder, o.material.depthWrite, o.material.transparent]; });
            return out; }""")
        trail = next(v for k, v in lines.items() if "rrrr/trail/line" in k)
        planned = next(v for k, v in lines.items() if "rrrr/path/line" in k)
        assert trail[0] > planned[0] > 0 and planned[1] is False and trail[2] and planned[2]
    finally:
        page.close()


def test_the_solid_arms_label_follows_the_animation(chromium, tmp_path):
    """At each time sought, the solid arm's label points at its elbow in that frame (Pinocchio FK), not the end's."""
    from rrrr_pin.viz import timeline
    from rrrr_pin.viz.scene import _between
    from rrrr_pin.viz.stage import label_anchor

    robot, result, scene = _solve_scene("demo")
    line = timeline(scene, _between(robot))
    page = _open(chromium, tmp_path, export_html(robot, scene))
    try:
        seen = []
        for key in (0, len(line.keys) // 3, len(line.keys) - 1):
            browser.show_time(page, float(line.keys[key]))
            dot = page.evaluate("() => { const c = document.querySelector('#rrrr-overlay svg circle');"
                                " return [Number(c.getAttribute('cx')), Number(c.getAttribute('cy'))]; }")
            (elbow,) = page.evaluate(PROJECT_JS, [[label_anchor(robot, line.poses[key]).tolist()], False])
            np.testing.assert_allclose(dot, elbow[:2], atol=0.5)
            seen.append(dot)
        assert np.linalg.norm(np.subtract(seen[0], seen[-1])) > 10  # it moved with the arm
        assert page.evaluate("() => document.querySelector('#rrrr-overlay .rrrr-label').textContent") == \
            scene.chosen.label
    finally:
        page.close()


def test_a_slowed_timed_path_plays_slower_and_says_so(chromium, tmp_path):
    from rrrr_pin import path
    from rrrr_pin.viz import END_HOLD, START_HOLD

    robot = load()
    targets = path.line_path([1.0, 0.0, 2.5], [2.0, 1.0, 2.0], steps=7)
    times = np.linspace(0.0, 0.6, 7)  # 0.6 s: too fast to follow at real time
    scene = path_scene(path.solve_path(targets, robot.links), times=times, speed=0.25)
    page = _open(chromium, tmp_path, export_html(robot, scene))
    try:
        duration = page.evaluate("() => window.viewer.animator.duration")
        assert duration == pytest.approx(START_HOLD + 0.6 / 0.25 + END_HOLD, abs=2e-3)
        steps = page.evaluate("() => window.rrrrOverlay.info.steps.map((s) => s.t)")
        np.testing.assert_allclose(np.diff(steps), np.diff(times) / 0.25, atol=2e-3)
        browser.show_time(page, steps[3])
        np.testing.assert_allclose(browser.arm_point(page, ENDPOINT), targets[3], atol=1e-6)
        panel = page.inner_text("#rrrr-overlay .rrrr-panel")
        assert "0.25x" in panel and f"t = {times[3]:.2f} s" in panel  # the path's own time, at a quarter speed
    finally:
        page.close()


def test_the_live_page_has_the_overlay_and_root_redirects_to_it(chromium):
    robot = load()
    result = solve(robot, [1.5, -1.0, 2.5])
    server, vis = serve(robot, scene_for(robot, result, all_branches=True), port=0)
    try:
        page = chromium.new_page(viewport=browser.VIEWPORT)
        page.goto(f"http://127.0.0.1:{server.port}/", wait_until="load", timeout=20_000)
        assert page.url == server.web_url
        page.wait_for_function("() => window.rrrrOverlay && window.rrrrOverlay.fitted > 0", timeout=20_000)
        assert f"{np.degrees(result.q[0]):.3f}" in page.inner_text("#rrrr-overlay .rrrr-panel")
        page.wait_for_function("() => document.querySelectorAll('#rrrr-overlay .rrrr-label').length === 4",
                               timeout=20_000)
        # a new scene on the live server: the panel follows
        other = solve(robot, [1.0, 0.5, 2.0])
        vis_scene = Scene(Arm(other.q, "second"), target=other.target, title="second scene")
        from rrrr_pin.viz import draw

        draw(vis, robot, vis_scene)
        page.wait_for_function("() => document.querySelector('#rrrr-overlay h1').textContent === 'second scene'",
                               timeout=20_000)
        page.close()
    finally:
        vis.window.close()
        server.close()
