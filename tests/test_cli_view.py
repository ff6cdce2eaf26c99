"""``rrrr-pin view``: the HTML export, the live server's life cycle and its errors."""

from __future__ import annotations

import os
import re
import signal
import socket
import subprocess
import sys
import time

import browser
import numpy as np
import pytest

from rrrr_pin.cli import main

TARGET = ["1.5", "-1", "2.5"]  # the paper's first test target [m]
ENDPOINT = "rrrr/arm/visuals/endpoint_0"


def _cli(*args, timeout=60):
    return subprocess.run([sys.executable, "-m", "rrrr_pin", *args], capture_output=True, text=True,
                          timeout=timeout)


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def _children(pid: int) -> list[int]:
    try:
        text = open(f"/proc/{pid}/task/{pid}/children").read()
    except OSError:
        return []
    return [int(v) for v in text.split()]


def test_html_export_shows_the_solved_arm_at_the_target(tmp_path):
    out = tmp_path / "scene.html"
    done = _cli("view", *TARGET, "--animate", "--html", str(out))
    assert done.returncode == 0, done.stderr
    assert out.is_file() and "MeshCat.Viewer" in out.read_text(encoding="utf-8")
    assert [p.name for p in tmp_path.iterdir()] == ["scene.html"]  # no temporary file left
    browser.require_chromium()
    with browser.browser() as instance:
        page = instance.new_page(viewport=browser.VIEWPORT)
        page.goto(out.resolve().as_uri(), wait_until="load", timeout=30_000)
        page.wait_for_function("() => window.viewer && window.viewer.scene", timeout=20_000)
        browser.wait_for_meshes(page, "rrrr/arm", 10)
        browser.wait_for_scene(page)
        browser.seek_end(page)
        # FK(IK(x)) = x, measured in the page: the solid arm's endpoint is on the target.
        np.testing.assert_allclose(browser.arm_point(page, ENDPOINT), [1.5, -1.0, 2.5], atol=1e-5)


def test_html_to_a_missing_folder_is_one_line_error(tmp_path, capsys):
    code = main(["view", *TARGET, "--html", str(tmp_path / "nope" / "scene.html")])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("error: ") and err.count("\n") == 1 and "nope" in err


def test_animate_needs_an_iterative_method(tmp_path, capsys):
    code = main(["view", *TARGET, "--method", "geometric", "--animate", "--html", str(tmp_path / "s.html")])
    err = capsys.readouterr().err
    assert code == 2 and "--animate" in err and err.count("\n") == 1
    assert not (tmp_path / "s.html").exists()


def test_once_needs_animate(tmp_path, capsys):
    code = main(["view", *TARGET, "--once", "--html", str(tmp_path / "v.html")])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("error: ") and err.count("\n") == 1 and "--once needs --animate" in err
    assert not (tmp_path / "v.html").exists()


def test_unreachable_target_is_one_line_error(tmp_path, capsys):
    code = main(["view", "9", "9", "9", "--html", str(tmp_path / "s.html")])
    err = capsys.readouterr().err
    assert code != 0 and err.startswith("error: ") and err.count("\n") == 1
    assert not (tmp_path / "s.html").exists()


def test_busy_port_is_one_line_error_and_nonzero_exit():
    with socket.socket() as holder:
        holder.bind(("127.0.0.1", 0))
        holder.listen()
        port = holder.getsockname()[1]
        done = _cli("view", *TARGET, "--port", str(port), timeout=30)
    assert done.returncode != 0
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and str(port) in lines[0], done.stderr


def _start_live(port: int) -> tuple[subprocess.Popen, str]:
    proc = subprocess.Popen([sys.executable, "-m", "rrrr_pin", "view", *TARGET, "--port", str(port)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        if "http://" in line:
            return proc, re.search(r"http://\S+", line).group(0)
        if proc.poll() is not None:
            break
    proc.kill()
    raise AssertionError(f"the viewer did not start: {proc.communicate()[1]}")


@pytest.mark.parametrize("stop", [signal.SIGINT, signal.SIGTERM])
def test_live_viewer_binds_loopback_and_stops_cleanly(stop):
    port = _free_port()
    proc, url = _start_live(port)
    try:
        assert url == f"http://127.0.0.1:{port}/static/"
        pids = [proc.pid, *_children(proc.pid)]
        listening = [entry for pid in pids for entry in browser.listening_sockets(pid)]
        assert port in {p for _, p in listening}
        assert all(browser.is_loopback(address) for address, _ in listening), listening
        if stop == signal.SIGINT:  # once per run: the page really serves the arm
            browser.require_chromium()
            with browser.browser() as instance:
                page = browser.open_viewer(instance, url)
                assert len(browser.scene_objects(page, "rrrr/arm/")) >= 10
                page.close()
        proc.send_signal(stop)
        out, err = proc.communicate(timeout=15)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 0, err
    assert "Traceback" not in err
    for pid in pids:  # no server process left
        assert not os.path.exists(f"/proc/{pid}") or open(f"/proc/{pid}/stat").read().split()[2] == "Z"
    with socket.socket() as probe:  # and the port is free again
        probe.bind(("127.0.0.1", port))


def test_all_branches_scene_has_one_ghost_per_other_branch():
    from rrrr_pin.cli.view_cmd import scene_for
    from rrrr_pin.kinematics.dh import fk_position
    from rrrr_pin.methods import solve
    from rrrr_pin.robot.model import load

    robot = load()
    result = solve(robot, [1.5, -1.0, 2.5])
    scene = scene_for(robot, result, all_branches=True)
    labels = [g.label for g in scene.ghosts]
    assert len(labels) == len(set(labels)) >= 3 and str(result.branch) not in labels
    for ghost in scene.ghosts:  # every ghost reaches the target too (closed-form FK)
        np.testing.assert_allclose(fk_position(ghost.q, robot.links), [1.5, -1.0, 2.5], atol=1e-8)


def _animation_options(html: str) -> dict:
    """The options of the page's set_animation command (decoded from the exported commands)."""
    import base64

    import umsgpack

    commands = [umsgpack.unpackb(base64.b64decode(blob)) for blob in
                re.findall(r'data:application/octet-binary;base64,([A-Za-z0-9+/=]+)"', html)]
    (animation,) = [c for c in commands if c.get("type") == "set_animation"]
    return animation["options"]


@pytest.mark.parametrize("once", [False, True])
def test_the_animation_loops_unless_once(tmp_path, once):
    out = tmp_path / "scene.html"
    code = main(["view", *TARGET, "--animate", *(["--once"] if once else []), "--html", str(out)])
    assert code == 0
    options = _animation_options(out.read_text(encoding="utf-8"))
    assert options["play"] is True
    assert options["repetitions"] == (1 if once else float("inf"))


def test_the_panel_rows_carry_the_solve():
    from rrrr_pin.cli.view_cmd import scene_for
    from rrrr_pin.methods import solve
    from rrrr_pin.robot.model import load

    robot = load()
    result = solve(robot, [1.5, -1.0, 2.5])
    rows = dict(scene_for(robot, result).panel)
    assert rows["method"] == result.method and rows["branch"] == str(result.branch)
    assert [float(v) for v in rows["q"].removesuffix(" deg").split()] == pytest.approx(np.degrees(result.q),
                                                                                      abs=5e-4)
    assert float(rows["position error"].removesuffix(" m")) == pytest.approx(result.position_error, rel=5e-3)
    assert float(rows["pitch"].removesuffix(" deg")) == pytest.approx(np.degrees(result.pitch), abs=5e-4)


@pytest.mark.parametrize("once", [False, True])
def test_a_path_animation_loops_unless_once(tmp_path, capsys, once):
    out = tmp_path / "path.html"
    code = main(["path", "line", "1", "0", "2.5", "2", "1", "2", "--steps", "7", *(["--once"] if once else []),
                 "--html", str(out)])
    assert code == 0, capsys.readouterr().err
    assert _animation_options(out.read_text(encoding="utf-8"))["repetitions"] == (1 if once else float("inf"))


@pytest.mark.parametrize("command", [["view", *TARGET, "--animate"], ["path", "line", "1", "0", "2.5", "2", "1", "2"]])
@pytest.mark.parametrize("bad", ["0", "-1", "nan", "inf", "1e3", "0.001", "fast"])
def test_a_bad_speed_is_one_line_error(tmp_path, capsys, command, bad):
    out = tmp_path / "s.html"
    code = main([*command, "--speed", bad, "--html", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("error: ") and err.count("\n") == 1 and "--speed" in err, err
    assert not out.exists()


def test_speed_scales_the_animation_clock_and_the_panel_says_it(tmp_path, capsys):
    """--speed 0.25 makes the path's motion four times longer (the holds unchanged); the panel says 0.25x."""
    import base64
    import json

    import umsgpack

    from rrrr_pin.cli.view_args import SPEED_RANGE
    from rrrr_pin.viz import END_HOLD, START_HOLD
    from rrrr_pin.viz.spec import SPEED_RANGE as SCENE_RANGE

    assert SPEED_RANGE == SCENE_RANGE
    infos = {}
    for speed in ("1", "0.25"):
        out = tmp_path / f"path{speed}.html"
        code = main(["path", "line", "1", "0", "2.5", "2", "1", "2", "--steps", "7", "--time", "--speed", speed,
                     "--html", str(out)])
        assert code == 0, capsys.readouterr().err
        commands = [umsgpack.unpackb(base64.b64decode(blob)) for blob in
                    re.findall(r'data:application/octet-binary;base64,([A-Za-z0-9+/=]+)"', out.read_text())]
        (info,) = [c["value"] for c in commands if c.get("property") == "rrrr_info"]
        infos[speed] = json.loads(info)
    fast, slow = infos["1"], infos["0.25"]
    motion = [fast["steps"][-1]["t"] - fast["steps"][0]["t"], slow["steps"][-1]["t"] - slow["steps"][0]["t"]]
    assert motion[1] == pytest.approx(4 * motion[0], abs=2e-3)
    assert slow["duration"] == pytest.approx(START_HOLD + motion[1] + END_HOLD, abs=2e-3)
    assert dict(map(tuple, fast["rows"]))["speed"] == "1x (real time)"
    assert dict(map(tuple, slow["rows"]))["speed"] == "0.25x" and slow["speed"] == 0.25
