"""``rrrr-pin path``: the JSON contract, exit codes, CSV in and out, the plot, the HTML scene, errors."""

import base64
import csv
import json
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import umsgpack

from rrrr_pin.cli import main
from rrrr_pin.kinematics.dh import PAPER_LINKS, fk_position
from rrrr_pin.kinematics.workspace import reachable_mask

ROOT = Path(__file__).resolve().parents[1]
CIRCLE = ["circle", "1.2", "0.3", "2.4", "0.4", "--steps", "40"]


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def one_line_error(code, err):
    return code == 2 and err.startswith("error: ") and err.count("\n") == 1


def test_json_contract(capsys):
    code, out, err = run(capsys, "path", *CIRCLE, "--normal", "0", "1", "1", "--json")
    assert code == 0, err
    obj = json.loads(out)
    assert len(obj["points"]) == 40 and obj["breaks"] == []
    for i, point in enumerate(obj["points"]):
        assert {"index", "target", "q_deg", "branch", "joint_step_deg"} <= set(point)
        assert point["index"] == i
        assert set(point["branch"]) == {"shoulder", "elbow"}
        q = np.radians(point["q_deg"])
        assert np.linalg.norm(fk_position(q, PAPER_LINKS) - point["target"]) < 1e-10
    steps = [p["joint_step_deg"] for p in obj["points"]]
    assert steps[0] == 0 and max(steps) == pytest.approx(obj["max_joint_step_deg"])


def test_unreachable_point_exits_non_zero_and_is_named(capsys):
    code, out, err = run(capsys, "path", "line", "1", "0", "2.5", "4", "0", "2.5", "--steps", "20", "--json")
    assert code == 1
    obj = json.loads(out)
    targets = np.array([p["target"] for p in obj["points"]])
    first = int(np.argmin(reachable_mask(targets, PAPER_LINKS)))
    unreachable = [b for b in obj["breaks"] if b["kind"] == "unreachable"]
    assert unreachable[0]["index"] == first and str(first) in unreachable[0]["message"]
    assert obj["points"][first]["q_deg"] is None and obj["points"][first]["branch"] is None
    code, out, err = run(capsys, "path", "line", "1", "0", "2.5", "4", "0", "2.5", "--steps", "20")
    assert code == 1 and err.startswith("error: ") and f"index {first}" in err


def test_csv_in_and_out(tmp_path, capsys):
    src = tmp_path / "points.csv"
    pts = [[1.0, 0.5, 2.2], [1.05, 0.52, 2.25], [1.1, 0.55, 2.3], [1.12, 0.6, 2.35]]
    src.write_text("x,y,z\n" + "".join(f"{x},{y},{z}\n" for x, y, z in pts) + "\n", encoding="utf-8")
    out_csv = tmp_path / "traj.csv"
    code, out, err = run(capsys, "path", "csv", str(src), "--csv", str(out_csv), "--json")
    assert code == 0, err
    obj = json.loads(out)
    rows = list(csv.DictReader(out_csv.open(encoding="utf-8")))
    assert len(rows) == 4 and sorted(p.name for p in tmp_path.iterdir()) == ["points.csv", "traj.csv"]
    for row, point, target in zip(rows, obj["points"], pts, strict=False):
        q = np.radians([float(row[f"q{k}_deg"]) for k in range(1, 5)])
        assert np.linalg.norm(fk_position(q, PAPER_LINKS) - target) < 1e-10
        assert [float(row[k]) for k in "xyz"] == target
        assert row["shoulder"] == point["branch"]["shoulder"]


@pytest.mark.parametrize("text, needle", [
    ("", "empty"),
    ("1,2,3\n", "header"),
    ("x,y,z\n", "no rows"),
    ("x,y,z\n1,0,2\n1,0\n", "line 3"),
    ("x,y,z\n1,0,2\n1,zero,2\n", "line 3"),
    ("x,y,z\n1,0,nan\n", "line 2"),
])
def test_bad_csv_is_one_line_error(tmp_path, capsys, text, needle):
    src = tmp_path / "bad.csv"
    src.write_text(text, encoding="utf-8")
    code, out, err = run(capsys, "path", "csv", str(src), "--csv", str(tmp_path / "out.csv"))
    assert one_line_error(code, err) and needle in err
    assert not (tmp_path / "out.csv").exists()


def test_missing_csv_is_one_line_error(tmp_path, capsys):
    code, _, err = run(capsys, "path", "csv", str(tmp_path / "nope.csv"))
    assert one_line_error(code, err) and "nope.csv" in err


@pytest.mark.parametrize("argv", [
    ["circle", "1", "0", "2", "0"],
    ["circle", "1", "0", "2", "0.3", "--normal", "0", "0", "0"],
    ["circle", "1", "0", "2", "0.3", "--steps", "1"],
    ["line", "1", "0", "2", "1", "1", "2", "--steps", "0"],
    ["line", "1", "0", "nan", "1", "1", "2"],
    ["line", "1", "0", "2", "1", "1"],
    ["line", "1", "0", "2", "1", "1", "2", "--max-joint-step", "-3"],
    ["line", "1", "0", "2", "1", "1", "2", "--pitch", "10"],
    ["line", "1", "0", "2", "1", "1", "2", "--plot", "plot.bmp"],
    ["line", "1", "0", "2", "1", "1", "2", "--vmax", "90"],
    ["line", "1", "0", "2", "1", "1", "2", "--amax", "90"],
    ["line", "1", "0", "2", "1", "1", "2", "--time", "--vmax", "0"],
    ["line", "1", "0", "2", "1", "1", "2", "--time", "--vmax", "1", "2"],
    ["line", "1", "0", "2", "1", "1", "2", "--branch", "front"],
    ["line", "1", "0", "2", "1", "1", "2", "--branch", "front,left"],
    ["line", "1", "0", "2", "1", "1", "2", "--pitch-policy", "fastest"],
])
def test_bad_arguments_are_one_line_errors(capsys, argv):
    code, out, err = run(capsys, "path", *argv)
    assert one_line_error(code, err), err


def test_plot_is_a_png(tmp_path, capsys):
    out = tmp_path / "joints.png"
    code, _, err = run(capsys, "path", *CIRCLE, "--plot", str(out))
    assert code == 0, err
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert [p.name for p in tmp_path.iterdir()] == ["joints.png"]


def test_html_scene_animates_the_path(tmp_path):
    out = tmp_path / "path.html"
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "path.py"), *CIRCLE, "--html", str(out)],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    html = out.read_text(encoding="utf-8")
    assert [p.name for p in tmp_path.iterdir()] == ["path.html"]
    commands = [umsgpack.unpackb(base64.b64decode(blob)) for blob in
                re.findall(r'data:application/octet-binary;base64,([A-Za-z0-9+/=]+)"', html)]
    by_path = {c["path"]: c for c in commands if "path" in c}
    assert "/meshcat/rrrr/trail/line" in by_path and any(c["type"] == "set_animation" for c in commands)
    line = by_path["/meshcat/rrrr/path/line"]["object"]["geometries"][0]["data"]["attributes"]["position"]
    drawn = np.frombuffer(line["array"].data, dtype=np.float32).reshape(-1, 3)
    from rrrr_pin.path import circle_path
    np.testing.assert_allclose(drawn, circle_path([1.2, 0.3, 2.4], 0.4, steps=40), atol=1e-6)


def test_constant_policy_holds_the_given_pitch(capsys):
    code, out, err = run(capsys, "path", "circle", "1.2", "0.3", "2.4", "0.3", "--steps", "30",
                         "--pitch-policy", "constant", "--pitch", "20", "--json")
    assert code == 0, err
    obj = json.loads(out)
    for point in obj["points"]:
        assert point["pitch_deg"] == pytest.approx(20.0, abs=1e-9)
        assert math.remainder(sum(point["q_deg"][1:]) - 20.0, 360.0) == pytest.approx(0.0, abs=1e-9)


def _check_line(out):
    (line,) = [ln for ln in out.splitlines() if ln.startswith("newton check")]
    return line


def test_newton_check_says_what_it_measured_and_its_bound(capsys):
    code, out, err = run(capsys, "path", *CIRCLE)
    assert code == 0, err
    line = _check_line(out)
    match = re.fullmatch(r"newton check    agrees at 40 of 40 points \(largest deviation (\S+) deg at point (\d+),"
                         r" within its bound (\S+) deg = the family's step \+ 5\.73e-06 deg\)", line)
    assert match, line
    deviation, index, bound = float(match[1]), int(match[2]), float(match[3])
    assert deviation <= bound
    code, out, _ = run(capsys, "path", *CIRCLE, "--json")
    points = json.loads(out)["points"]
    later = [p["newton_deviation_deg"] for p in points[1:]]
    assert index == 1 + int(np.argmax(later))
    assert deviation == pytest.approx(max(later), rel=5e-3)


def test_newton_check_is_not_run_when_no_point_is_solved(capsys):
    code, out, err = run(capsys, "path", "line", "4", "0", "2.5", "5", "0", "2.5", "--steps", "5")
    assert code == 1
    assert _check_line(out) == "newton check    not run: no point was solved"
    assert "agrees" not in out


def test_a_large_newton_deviation_is_not_called_agreement(capsys, monkeypatch):
    import rrrr_pin.path as paths

    solve = paths.solve_robot_path

    def tampered(*args, **kwargs):  # point 17 moved 0.3 rad (17 deg) off the family's answer
        sol = solve(*args, **kwargs)
        q = sol.q.copy()
        q[17, 1] += 0.3
        return paths.PathSolution(sol.targets, q, sol.branch, sol.pitch, sol.joint_step, sol.breaks,
                                  sol.policy, sol.held_pitch, sol.seed)

    monkeypatch.setattr(paths, "solve_robot_path", tampered)
    argv = ["path", "line", "1.2", "-0.6", "2.4", "1.0", "0.4", "2.2", "--steps", "40"]
    code, out, err = run(capsys, *argv)
    line = _check_line(out)
    assert code == 1 and "the Newton cross-check disagrees" in err
    assert "agrees" not in line
    match = re.fullmatch(r"newton check    DISAGREES at (\d+) of 40 points \(largest deviation (\S+) deg at point 17,"
                         r" bound (\S+) deg = the family's step \+ 5\.73e-06 deg\)", line)
    assert match, line
    assert int(match[1]) >= 1 and float(match[2]) > 10 and float(match[2]) > float(match[3])
    code, out, _ = run(capsys, *argv, "--json")
    assert code == 1 and json.loads(out)["cross_check_agrees"] is False


P1_P2 = ["line", "1.5", "-1", "2.5", "-1.8", "0.5", "1.5"]


def test_smooth_is_the_default_policy_and_min_motion_stays(capsys):
    code, out, err = run(capsys, "path", *P1_P2, "--steps", "1200", "--json")
    assert code == 0, err
    smooth = json.loads(out)
    assert smooth["pitch_policy"] == "smooth" and smooth["breaks"] == [] and smooth["cross_check_agrees"]
    code, out, _ = run(capsys, "path", *P1_P2, "--steps", "1200", "--json", "--pitch-policy", "min-motion")
    greedy = json.loads(out)
    assert greedy["pitch_policy"] == "min-motion"
    assert smooth["max_joint_step_deg"] < greedy["max_joint_step_deg"] / 5  # 0.6 deg against 6.6 deg


@pytest.mark.parametrize("text", ["back,down", "back/down"])
def test_branch_keeps_the_path_on_it(capsys, text):
    for policy in ("smooth", "min-motion", "constant"):
        code, out, err = run(capsys, "path", *CIRCLE, "--branch", text, "--pitch-policy", policy, "--json")
        assert code == 0, err
        assert {(p["branch"]["shoulder"], p["branch"]["elbow"]) for p in json.loads(out)["points"]} == {("back",
                                                                                                          "down")}


def test_time_adds_t_qd_and_the_duration(tmp_path, capsys):
    out_csv, out_png = tmp_path / "traj.csv", tmp_path / "timed.png"
    code, out, err = run(capsys, "path", *P1_P2, "--steps", "200", "--time", "--vmax", "90", "--amax", "180",
                         "--json", "--csv", str(out_csv), "--plot", str(out_png))
    assert code == 0, err
    obj = json.loads(out)
    t = np.array([p["t"] for p in obj["points"]])
    qd = np.array([p["qd_deg"] for p in obj["points"]])
    q = np.unwrap(np.radians([p["q_deg"] for p in obj["points"]]), axis=0)
    assert t[0] == 0 and np.all(np.diff(t) > 0) and obj["duration_s"] == pytest.approx(t[-1])
    assert obj["vmax_deg_s"] == [90.0] * 4 and obj["amax_deg_s2"] == [180.0] * 4
    assert np.abs(np.degrees(np.diff(q, axis=0)) / np.diff(t)[:, None]).max() <= 90 * 1.02
    assert np.abs(qd).max() <= 90 * 1.02
    rows = list(csv.DictReader(out_csv.open(encoding="utf-8")))
    np.testing.assert_allclose([float(r["t"]) for r in rows], t, rtol=0, atol=0)
    np.testing.assert_allclose([[float(r[f"qd{k}_deg"]) for k in range(1, 5)] for r in rows], qd, rtol=0, atol=0)
    assert out_png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    code, out, _ = run(capsys, "path", *P1_P2, "--steps", "200", "--time")
    assert code == 0 and re.search(r"^duration        \S+ s \(toppra, within vmax 360 360 360 360 deg/s", out, re.M)
    code, out, _ = run(capsys, "path", *P1_P2, "--steps", "200", "--json")
    assert "duration_s" not in json.loads(out) and "t" not in json.loads(out)["points"][0]


def test_time_defaults_to_the_urdf_velocity_limits(tmp_path, capsys):
    urdf = tmp_path / "arm.urdf"
    code, _, err = run(capsys, "urdf", "--velocity", "45", "30", "60", "90", "-o", str(urdf))
    assert code == 0, err
    code, out, err = run(capsys, "path", *CIRCLE, "--urdf", str(urdf), "--time", "--json")
    assert code == 0, err
    obj = json.loads(out)
    np.testing.assert_allclose(obj["vmax_deg_s"], [45, 30, 60, 90])
    np.testing.assert_allclose(obj["amax_deg_s2"], [90, 60, 120, 180])  # vmax / 0.5 s
    qd = np.array([p["qd_deg"] for p in obj["points"]])
    assert np.all(np.abs(qd) <= 1.02 * np.array([45, 30, 60, 90]))


def _animation_end_ms(html: str) -> float:
    commands = [umsgpack.unpackb(base64.b64decode(blob)) for blob in
                re.findall(r'data:application/octet-binary;base64,([A-Za-z0-9+/=]+)"', html)]
    animation = next(c for c in commands if c.get("type") == "set_animation")
    return max(k["time"] for a in animation["animations"] for track in a["clip"]["tracks"] for k in track["keys"])


def test_a_timed_path_animates_in_real_time(tmp_path, capsys):
    ends, durations = [], []
    for vmax in ("90", "45"):
        out = tmp_path / f"path{vmax}.html"
        code, text, err = run(capsys, "path", *P1_P2, "--steps", "100", "--time", "--vmax", vmax, "--json",
                              "--html", str(out))
        assert code == 0, err
        durations.append(json.loads(text.split("\nwrote ")[0])["duration_s"])
        ends.append(_animation_end_ms(out.read_text(encoding="utf-8")))
    assert durations[1] > 1.5 * durations[0]
    assert ends[1] - ends[0] == pytest.approx(1000 * (durations[1] - durations[0]), abs=50)


def _panel(html: str) -> dict:
    commands = [umsgpack.unpackb(base64.b64decode(blob)) for blob in
                re.findall(r'data:application/octet-binary;base64,([A-Za-z0-9+/=]+)"', html)]
    return json.loads(next(c["value"] for c in commands if c.get("property") == "rrrr_info"))


def test_a_very_slow_trajectory_plays_faster_on_a_bounded_page(tmp_path, capsys):
    """A trajectory of 1e5 years: the page plays it in at most a minute, says so, and stays small."""
    from rrrr_pin.viz import END_HOLD, MAX_PLAY, START_HOLD

    out = tmp_path / "slow.html"
    code, text, err = run(capsys, "path", *P1_P2, "--time", "--vmax", "1e-10", "--no-check", "--json",
                          "--html", str(out))
    assert code == 0, err
    duration = json.loads(text.split("\nwrote ")[0])["duration_s"]
    html = out.read_text(encoding="utf-8")
    assert _animation_end_ms(html) <= 1000 * (START_HOLD + MAX_PLAY + END_HOLD) + 1
    assert len(html) < 10_000_000
    rows = dict(_panel(html)["rows"])
    assert f"played {duration / MAX_PLAY:.3g}x faster" in rows["duration"]


def test_time_keeps_the_limits_at_the_points_of_a_kinked_path(capsys):
    """The constant pitch bends the joint path: the law is stretched until the points keep amax."""
    code, out, err = run(capsys, "path", *P1_P2, "--steps", "50", "--pitch-policy", "constant", "--time",
                         "--json", "--no-check")
    assert code == 0, err
    obj = json.loads(out)
    q = np.unwrap(np.radians([p["q_deg"] for p in obj["points"]]), axis=0)
    t = np.array([p["t"] for p in obj["points"]])
    v = np.diff(q, axis=0) / np.diff(t)[:, None]
    a = np.diff(v, axis=0) / np.diff(0.5 * (t[1:] + t[:-1]))[:, None]
    assert (np.abs(a) / np.radians(obj["amax_deg_s2"])).max() <= 1.01
    assert (np.abs(v) / np.radians(obj["vmax_deg_s"])).max() <= 1.01
    assert obj["time_stretch"] > 1.0
    code, out, _ = run(capsys, "path", *P1_P2, "--steps", "50", "--pitch-policy", "constant", "--time", "--no-check")
    assert code == 0 and f"stretched {obj['time_stretch']:.4g}x" in out
    code, out, _ = run(capsys, "path", *P1_P2, "--steps", "50", "--time", "--json", "--no-check")
    assert json.loads(out)["time_stretch"] == 1.0  # smooth pitch: toppra's time-optimal law as it is


@pytest.mark.parametrize("argv, needle", [
    (["--vmax", "1e308"], "--amax (default vmax / 0.5 s)"),  # 2e308 deg/s^2 is not a float
    (["--vmax", "1", "2", "3"], "--vmax [1.0, 2.0, 3.0] must be one number or 4"),  # in the units typed
    (["--amax", "1", "2"], "--amax [1.0, 2.0] must be one number or 4"),
])
def test_limits_are_checked_in_degrees_and_nothing_is_written(tmp_path, capsys, argv, needle):
    table = tmp_path / "a.csv"
    code, out, err = run(capsys, "path", *P1_P2, "--steps", "50", "--time", *argv, "--csv", str(table), "--json")
    assert one_line_error(code, err) and needle in err, err
    assert json.loads(out)["error"]["type"] == "InvalidInput" and "0.0174" not in err
    assert not table.exists()


def test_a_tiny_amax_is_kept_and_printed_with_its_digits(capsys):
    code, out, err = run(capsys, "path", *P1_P2, "--time", "--amax", "1e-300", "--no-check", "--json")
    assert code == 0, err
    obj = json.loads(out)
    assert obj["amax_deg_s2"] == pytest.approx([1e-300] * 4, rel=1e-12)
    assert math.isfinite(obj["duration_s"]) and obj["duration_s"] > 1e150  # 2 sqrt(angle / amax) and more
    code, out, err = run(capsys, "path", *P1_P2, "--time", "--amax", "1e-300", "--no-check")
    assert code == 0 and "amax 1e-300 1e-300 1e-300 1e-300 deg/s^2" in out, err


@pytest.mark.parametrize("pitch", [1e20, 1e308, -7.5e15 + 0.5])
def test_a_huge_pitch_is_reduced_in_degrees(capsys, pitch):
    code, out, _ = run(capsys, "path", *P1_P2, "--pitch-policy", "constant", "--pitch", repr(pitch), "--json",
                       "--no-check")
    assert code in (0, 1)
    assert json.loads(out)["held_pitch_deg"] == pytest.approx(math.remainder(pitch, 360.0), abs=1e-9)


def test_once_needs_view_or_html(capsys):
    code, _, err = run(capsys, "path", *P1_P2, "--once", "--no-check")
    assert one_line_error(code, err) and "--once needs --view or --html" in err


def test_timed_outputs_have_no_negative_zero(tmp_path, capsys):
    table = tmp_path / "t.csv"
    code, out, err = run(capsys, "path", *P1_P2, "--steps", "20", "--time", "--json", "--csv", str(table),
                         "--no-check")
    assert code == 0, err
    points = json.loads(out)["points"]
    rest = [v for p in (points[0], points[-1]) for v in p["qd_deg"]]
    assert rest == [0.0] * 8 and not np.signbit(rest).any()
    rows = list(csv.DictReader(table.open(encoding="utf-8")))
    cells = [row[f"qd{k}_deg"] for row in (rows[0], rows[-1]) for k in range(1, 5)]
    assert not any(cell.startswith("-") for cell in cells), cells


def test_a_line_through_the_shoulder_point_is_one_branch_break(capsys):
    """(1, -1, a1) -> (-1, 1, a1) passes the shoulder point itself: q1 stays, the shoulder switches once."""
    code, out, err = run(capsys, "path", "line", "1", "-1", "2", "-1", "1", "2", "--steps", "101", "--json")
    assert code == 0, err
    obj = json.loads(out)
    assert [b["kind"] for b in obj["breaks"]] == ["branch"] and obj["cross_check_agrees"]
    q1 = np.unwrap(np.radians([p["q_deg"][0] for p in obj["points"]]))
    assert np.ptp(q1) < 1e-9 and obj["max_joint_step_deg"] < 10.0


def test_a_singular_break_reports_the_joint_speed_it_needs(capsys):
    """A circle tangent to the reach (2.5 m from the shoulder at (2.5, 0, 2)): one ``singular`` break whose
    ``joint_speed_deg_per_m`` is the points' own largest joint rate there (deg per m of path)."""
    code, out, _ = run(capsys, "path", "circle", "1.6", "0", "2", "0.9", "--normal", "0", "1", "0",
                       "--steps", "240", "--json", "--no-check")
    doc = json.loads(out)
    singular = [b for b in doc["breaks"] if b["kind"] == "singular"]
    assert code == 0 and len(singular) == 1, doc["breaks"]
    k = singular[0]["index"]
    assert np.allclose(doc["points"][k]["target"], [2.5, 0.0, 2.0], atol=0.03)
    q = np.radians([p["q_deg"] for p in doc["points"]])
    x = np.array([p["target"] for p in doc["points"]])
    rates = [np.degrees(np.abs((q[j + 1] - q[j] + np.pi) % (2 * np.pi) - np.pi).max()) / np.linalg.norm(x[j + 1] - x[j])
             for j in (k - 1, k)]
    assert singular[0]["joint_speed_deg_per_m"] == pytest.approx(max(rates), rel=1e-6)
