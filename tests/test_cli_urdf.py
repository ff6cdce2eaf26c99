"""``rrrr-pin urdf``: prints or writes the generated URDF; bad input is one ``error:`` line."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from lxml import etree

from rrrr_pin.cli import main
from rrrr_pin.kinematics.dh import PAPER_LINKS, LinkLengths
from rrrr_pin.robot.model import load
from rrrr_pin.robot.urdf import urdf_string

RRRR_PIN = Path(sys.executable).parent / "rrrr-pin"


def test_prints_the_papers_urdf(capsys):
    assert main(["urdf"]) == 0
    out, err = capsys.readouterr()
    assert out == urdf_string(PAPER_LINKS)
    assert err == ""


def test_links_option(capsys):
    assert main(["urdf", "--links", "1.2", "0.4", "0.9", "0.3"]) == 0
    out, _ = capsys.readouterr()
    assert out == urdf_string(LinkLengths(1.2, 0.4, 0.9, 0.3))


def test_output_file_loads_with_those_links(tmp_path, capsys):
    target = tmp_path / "arm.urdf"
    assert main(["urdf", "--links", "0.3", "0.7", "0.45", "0.2", "-o", str(target)]) == 0
    out, err = capsys.readouterr()
    assert out == "" and err == ""
    assert target.read_text(encoding="utf-8") == urdf_string(LinkLengths(0.3, 0.7, 0.45, 0.2))
    assert load(target).links.as_tuple() == pytest.approx((0.3, 0.7, 0.45, 0.2), abs=1e-12)
    assert main(["urdf", "--output", str(target)]) == 0  # replaces it
    assert target.read_text(encoding="utf-8") == urdf_string(PAPER_LINKS)


BAD = {
    "nan": (["--links", "nan", "1", "1", "0.5"], "'nan'"),
    "inf": (["--links", "2", "inf", "1", "0.5"], "'inf'"),
    "negative": (["--links", "2", "-1", "1", "0.5"], "-1"),
    "zero": (["--links", "2", "1", "1", "0"], "a4"),
    "non-numeric": (["--links", "2", "one", "1", "0.5"], "'one'"),
    "three-values": (["--links", "2", "1", "1"], "--links"),
    "missing-dir": (["-o", "{tmp}/missing/arm.urdf"], "missing directory"),
    "directory": (["-o", "{tmp}"], "is a directory"),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_input_is_one_error_line(case, tmp_path, capsys):
    args, shown = BAD[case]
    args = [a.replace("{tmp}", str(tmp_path)) for a in args]
    target = tmp_path / "arm.urdf"
    if "-o" not in args:
        args += ["-o", str(target)]
    before = sorted(tmp_path.rglob("*"))
    code = main(["urdf", *args])
    out, err = capsys.readouterr()
    assert code != 0
    assert out == ""
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    assert shown in lines[0]
    assert "Traceback" not in err
    assert sorted(tmp_path.rglob("*")) == before  # nothing written, no temp file


def test_real_command_line(tmp_path):
    assert RRRR_PIN.is_file(), RRRR_PIN
    result = subprocess.run([str(RRRR_PIN), "urdf"], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert result.stdout == urdf_string(PAPER_LINKS)
    etree.fromstring(result.stdout.encode())
    bad = subprocess.run(
        [str(RRRR_PIN), "urdf", "--links", "2", "1", "1", "-0.5", "-o", str(tmp_path / "x.urdf")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert bad.returncode != 0
    assert bad.stdout == ""
    assert bad.stderr.count("\n") == 1 and bad.stderr.startswith("error: ") and "-0.5" in bad.stderr
    assert list(tmp_path.iterdir()) == []


LIMITS_DEG = ["-90", "90", "-10", "120", "-150", "0", "-100", "100"]


def _limited(tmp_path, capsys):
    target = tmp_path / "limited.urdf"
    assert main(["urdf", "--limits", *LIMITS_DEG, "--velocity", "45", "-o", str(target)]) == 0
    capsys.readouterr()
    return target


def test_limits_and_velocity_options(tmp_path, capsys):
    import numpy as np

    robot = load(_limited(tmp_path, capsys))
    lo, hi = np.radians([float(v) for v in LIMITS_DEG[0::2]]), np.radians([float(v) for v in LIMITS_DEG[1::2]])
    np.testing.assert_allclose(robot.model.lowerPositionLimit, lo, rtol=0, atol=1e-15)
    np.testing.assert_allclose(robot.model.upperPositionLimit, hi, rtol=0, atol=1e-15)
    np.testing.assert_allclose(robot.model.velocityLimit, np.radians([45] * 4), rtol=0, atol=1e-15)


@pytest.mark.parametrize("argv, needle", [
    (["--limits", "10", "-10", "0", "1", "0", "1", "0", "1"], "j1"),
    (["--limits", "0", "1", "0", "1", "0", "1", "0"], "--limits"),
    (["--velocity", "1", "2"], "--velocity"),
    (["--velocity", "0"], "j1"),
    (["--limits", "nan", "1", "0", "1", "0", "1", "0", "1"], "nan"),
    (["--limits", "0", "1", "-1000", "1000", "0", "1", "0", "1"], "j2 [-1000.0, 1000.0] span 2000 deg"),
    (["--velocity", "1e308"], "--velocity [1e+308] must be at most"),
])
def test_bad_limits_are_one_line_errors(tmp_path, capsys, argv, needle):
    target = tmp_path / "x.urdf"
    code = main(["urdf", *argv, "-o", str(target)])
    _, err = capsys.readouterr()
    assert code == 2 and err.startswith("error: ") and err.count("\n") == 1 and needle in err, err
    assert not target.exists()


def test_limits_do_not_apply_to_a_read_urdf(tmp_path, capsys):
    urdf = _limited(tmp_path, capsys)
    code = main(["urdf", "--urdf", str(urdf), "--velocity", "10"])
    _, err = capsys.readouterr()
    assert code == 2 and err == "error: --limits/--velocity apply to a generated arm, not to --urdf FILE\n"


def test_a_full_turn_of_limits_is_accepted(tmp_path, capsys):
    import numpy as np

    target = tmp_path / "full.urdf"
    code = main(["urdf", "--limits", *["-180", "180"] * 3, "0", "360", "-o", str(target)])
    assert code == 0, capsys.readouterr().err
    np.testing.assert_allclose(load(target).model.upperPositionLimit, np.radians([180, 180, 180, 360]))


def test_the_largest_velocity_and_a_huge_hand_written_one_keep_path_time_sane(tmp_path, capsys):
    """A URDF velocity so large that its degrees overflow: path --time is a one-line error, not a crash."""
    import json
    import re

    big = tmp_path / "big.urdf"
    assert main(["urdf", "--velocity", "1e6", "-o", str(big)]) == 0
    line = ["path", "line", "1.5", "-1", "2.5", "-1.8", "0.5", "1.5", "--time", "--json"]
    code, (out, err) = main([*line, "--urdf", str(big)]), capsys.readouterr()
    assert code == 0, err
    assert json.loads(out)["vmax_deg_s"] == pytest.approx([1e6] * 4)
    huge = tmp_path / "huge.urdf"
    huge.write_text(re.sub(r'velocity="[^"]*"', 'velocity="1e308"', big.read_text()), encoding="utf-8")
    code, (out, err) = main([*line, "--urdf", str(huge)]), capsys.readouterr()
    assert code == 2 and err.count("\n") == 1 and "velocity limit" in err and "finite" in err, err
    assert json.loads(out)["error"]["type"] == "InvalidInput"


TARGET = [1.5, 0.5, 2.5]  # min-norm and closest's unlimited answers break these limits


def _inside(robot, q) -> bool:
    import numpy as np

    model = robot.model
    return bool(np.all(q >= model.lowerPositionLimit - 1e-9) and np.all(q <= model.upperPositionLimit + 1e-9))


def test_newton_keeps_the_generated_limits(tmp_path, capsys):
    from rrrr_pin.methods import solve

    robot = load(_limited(tmp_path, capsys))
    result = solve(robot, TARGET, method="newton", guess_deg=[0, 30, -60, 0], respect_limits=True)
    assert result.converged and _inside(robot, result.q)


@pytest.mark.parametrize("method", ["closest", "min-norm"])
def test_every_method_keeps_the_generated_limits(tmp_path, capsys, method):
    from rrrr_pin.methods import solve

    robot = load(_limited(tmp_path, capsys))
    unlimited = solve(load(), TARGET, method=method, guess_deg=[0, 0, 30, 0])
    assert not _inside(robot, unlimited.q)  # without limits the answer is outside them
    result = solve(robot, TARGET, method=method, guess_deg=[0, 0, 30, 0])
    assert _inside(robot, result.q)
