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
