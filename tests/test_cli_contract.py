"""The CLI's error contract at its edges (a reliability review's findings).

Caps before allocation, no option abbreviations, a stdout that cannot be written, SIGTERM /
SIGHUP while writing, short temporary names, one JSON object per failure, nothing written
when anything fails, distinct outputs, xacro and mimic hints, ASCII-only numbers.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
import types
from pathlib import Path

import pytest
from arms import OPEN_MANIPULATOR_X

from rrrr_pin.cli import main
from rrrr_pin.errors import InvalidInput, InvalidURDF

TARGET = ("1.5", "-1", "2")
FAR = ("10", "0", "1", "20", "0", "1")  # a line wholly out of reach


def _cli(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def _one_error_line(err: str) -> str:
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    assert "Traceback" not in err
    return lines[0]


def _no_temporaries(folder: Path) -> None:
    assert [p.name for p in folder.iterdir() if p.name.endswith(".tmp")] == []


# ------------------------------------------------------------------ 1. caps before allocation


@pytest.mark.parametrize("argv", [
    ("path", "line", "1", "0", "1", "2", "0", "1", "--steps", "10000000000"),
    ("path", "circle", "1", "0", "1", "0.5", "--steps", "10000001"),
    ("reproduce", "--samples", "100000000000"),
    ("reproduce", "--samples", "10000001"),
])
def test_sizes_over_their_cap_are_bad_input_naming_the_cap(capsys, argv, tmp_path):
    code, out, err = _cli(capsys, *argv)
    assert code == 2 and out == ""
    assert "10,000,000" in _one_error_line(err)


def test_library_paths_refuse_absurd_steps():
    from rrrr_pin.cli.common import MAX_PATH_STEPS
    from rrrr_pin.path import circle_path, line_path, polyline_path
    from rrrr_pin.path.shapes import MAX_PATH_STEPS as LIBRARY_CAP

    assert MAX_PATH_STEPS == LIBRARY_CAP == 10_000_000
    with pytest.raises(InvalidInput, match="10,000,000"):
        line_path([0, 0, 0], [1, 0, 0], steps=10**10)
    with pytest.raises(InvalidInput, match="10,000,000"):
        circle_path([0, 0, 0], 1.0, steps=10**10)
    with pytest.raises(InvalidInput, match="10,000,000"):
        polyline_path([[0, 0, 0], [1, 0, 0]], spacing=1e-12)
    assert line_path([0, 0, 0], [1, 0, 0], steps=3).shape == (3, 3)


def test_batch_rows_over_the_cap_are_refused_while_read(capsys, tmp_path, monkeypatch):
    from rrrr_pin.cli import common, solve_cmd

    assert common.MAX_BATCH_ROWS == 10_000_000
    monkeypatch.setattr(solve_cmd, "MAX_BATCH_ROWS", 3)
    batch = tmp_path / "b.csv"
    batch.write_text("x,y,z\n" + "1.5,-1,2\n" * 3)
    code, _, err = _cli(capsys, "solve", "--batch", str(batch))
    assert code == 0, err
    batch.write_text("x,y,z\n" + "1.5,-1,2\n" * 4)
    code, out, err = _cli(capsys, "solve", "--batch", str(batch), "--json")
    assert code == 2
    assert "more than 3 data rows" in _one_error_line(err)
    assert json.loads(out)["error"]["type"] == "InvalidInput"


# ------------------------------------------------------------------ 2. no abbreviations


@pytest.mark.parametrize("argv", [
    ("solve", *TARGET, "--js"),
    ("path", "line", "1", "0", "1", "2", "0", "1", "--js"),
    ("path", "line", "1", "0", "1", "2", "0", "1", "--no-ch"),
    ("solve", *TARGET, "--meth", "closest"),
])
def test_abbreviated_options_are_usage_errors(capsys, argv):
    code, out, err = _cli(capsys, *argv)
    assert code == 2 and out == ""
    assert "unrecognized arguments" in _one_error_line(err)


def test_every_parser_refuses_abbreviations():
    import argparse

    from rrrr_pin.cli import build_parser

    seen = []

    def walk(parser):
        seen.append(parser)
        assert parser.allow_abbrev is False, parser.prog
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for child in action.choices.values():
                    walk(child)

    walk(build_parser())
    assert len(seen) > 8


# ------------------------------------------------------------------ 3. a stdout that cannot be written


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full")
@pytest.mark.parametrize("argv, also", [
    (("solve", *TARGET, "--json"), None),
    (("solve", *TARGET), None),
    (("solve", "1", "1", "nan", "--json"), "the error was: "),
    (("urdf",), None),
])
def test_a_full_stdout_is_one_line_and_exit_2(argv, also):
    with open("/dev/full", "w") as full:
        done = subprocess.run([sys.executable, "-m", "rrrr_pin", *argv], stdout=full, stderr=subprocess.PIPE,
                              text=True, timeout=120)
    line = _one_error_line(done.stderr)
    assert done.returncode == 2
    assert line.startswith("error: cannot write the output (No space left on device)")
    if also:
        assert also in line and "not a finite number" in line


# ------------------------------------------------------------------ 4. SIGTERM / SIGHUP while writing; short temp names

_SLOW_WRITE = textwrap.dedent("""
    import os, sys, time
    marker = sys.argv[2]

    def slow_fsync(fd):  # the temporary file is complete and open: the signal comes now
        open(marker, "w").close()
        time.sleep(60)

    os.fsync = slow_fsync
    from rrrr_pin.cli import main
    sys.exit(main(["path", "line", "1.5", "-1", "2", "1.5", "-0.5", "2", "--steps", "20", "--no-check",
                   "--csv", sys.argv[1]]))
""")


@pytest.mark.parametrize("signame, code", [("SIGTERM", 143), ("SIGHUP", 129)])
def test_a_signal_while_writing_leaves_no_temporary_file(tmp_path, signame, code):
    out, marker = tmp_path / "out" / "trajectory.csv", tmp_path / "writing"
    out.parent.mkdir()
    proc = subprocess.Popen([sys.executable, "-c", _SLOW_WRITE, str(out), str(marker)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 90
        while not marker.exists():
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "the child never started writing"
            time.sleep(0.05)
        assert [p.name for p in out.parent.iterdir()][0].endswith(".tmp")  # caught mid-write
        proc.send_signal(getattr(signal, signame))
        stdout, stderr = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == code, stderr
    assert stderr.splitlines()[-1] == f"error: terminated ({signame})" and "Traceback" not in stderr
    assert list(out.parent.iterdir()) == []  # neither the output nor its temporary file


def test_raise_on_termination_restores_the_handlers():
    from rrrr_pin.cli.common import raise_on_termination

    before = signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGHUP)
    with raise_on_termination():
        assert signal.getsignal(signal.SIGTERM) not in before[:1]
    assert (signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGHUP)) == before


def test_a_250_character_name_can_be_written(tmp_path):
    from rrrr_pin.io import write_atomic

    name = "a" * 246 + ".csv"
    assert len(name) == 250
    write_atomic(tmp_path / name, "x,y,z\n")
    assert (tmp_path / name).read_text() == "x,y,z\n"
    write_atomic(tmp_path / name, "again\n")  # replacing it too
    assert (tmp_path / name).read_text() == "again\n"
    assert [p.name for p in tmp_path.iterdir()] == [name]


def test_write_all_atomic_writes_none_when_one_fails(tmp_path):
    from rrrr_pin.io import write_all_atomic

    (tmp_path / "old.txt").write_text("old\n")
    if os.path.exists("/dev/full"):
        with pytest.raises(InvalidInput, match="/dev/full"):
            write_all_atomic([(tmp_path / "old.txt", "new\n"), (tmp_path / "b.txt", "b"), ("/dev/full", "x")])
    with pytest.raises(InvalidInput):
        write_all_atomic([(tmp_path / "old.txt", "new\n"), (tmp_path / "b.txt", 12)])
    assert (tmp_path / "old.txt").read_text() == "old\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["old.txt"]


# ------------------------------------------------------------------ 5. holes in the error contract


@pytest.mark.parametrize("port", ["70000", "0", "-1", "x"])
def test_path_port_is_checked_before_solving_one_json_object(capsys, port):
    code, out, err = _cli(capsys, "path", "line", "1.5", "-1", "2", "1.5", "-0.5", "2", "--view", "--port", port,
                          "--json")
    assert code == 2
    _one_error_line(err)
    assert len(out.splitlines()) == 1 and json.loads(out)["error"]["type"] == "UsageError"


@pytest.mark.parametrize("port", ["70000", "0"])
def test_view_and_path_share_the_port_type(capsys, port):
    code, out, err = _cli(capsys, "view", *TARGET, "--port", port)
    assert code == 2 and "1..65535" in _one_error_line(err)


def test_path_writes_nothing_when_the_html_has_nothing_to_show(capsys, tmp_path):
    csv_out, html = tmp_path / "t.csv", tmp_path / "t.html"
    code, out, err = _cli(capsys, "path", "line", *FAR, "--steps", "5", "--csv", str(csv_out), "--html", str(html),
                          "--json")
    assert code == 2
    assert "nothing to show" in _one_error_line(err)
    assert len(out.splitlines()) == 1 and "error" in json.loads(out)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full")
def test_reproduce_leaves_no_figure_when_its_json_cannot_be_written(capsys, tmp_path):
    figs = tmp_path / "figs"
    code, out, err = _cli(capsys, "reproduce", "--out", str(figs), "--repeats", "1", "--samples", "1000",
                          "--json", "/dev/full")
    assert code == 2 and out == ""
    assert "/dev/full" in err.splitlines()[-1] and err.splitlines()[-1].startswith("error: ")
    assert list(figs.iterdir()) == []


@pytest.mark.parametrize("change, why", [
    ({"status": "stalled"}, "stalled"),
    ({"validation": types.SimpleNamespace(ok=False)}, "not validated"),
])
def test_view_html_follows_the_rule_of_solve(capsys, tmp_path, monkeypatch, change, why):
    from rrrr_pin.cli import view_cmd

    real = view_cmd.solve

    def spoiled(*args, **kwargs):
        result = real(*args, **kwargs)
        return result.evolve(**change)

    monkeypatch.setattr(view_cmd, "solve", spoiled)
    html = tmp_path / "v.html"
    code, out, err = _cli(capsys, "view", *TARGET, "--html", str(html))
    assert code == 1
    line = _one_error_line(err)
    assert "did not solve the target" in line and why in line
    code, _, err = _cli(capsys, "view", *TARGET, "--html", str(html), "--method", "closest")
    assert code == 1 and "did not solve" in err


def test_view_html_of_a_solved_target_is_still_0(capsys, tmp_path):
    code, out, err = _cli(capsys, "view", *TARGET, "--html", str(tmp_path / "v.html"))
    assert code == 0 and err == "" and out.startswith("wrote ")


def _same_pairs(tmp_path):
    real = tmp_path / "a.png"
    link = tmp_path / "link.png"
    link.symlink_to(real)
    return str(real), str(link)


@pytest.mark.parametrize("options", [("--csv", "--plot"), ("--plot", "--html"), ("--csv", "--html")])
def test_path_outputs_must_be_different_files(capsys, tmp_path, options):
    real, link = _same_pairs(tmp_path)
    argv = ["path", "line", "1.5", "-1", "2", "1.5", "-0.5", "2", options[0], real, options[1], link]
    code, out, err = _cli(capsys, *argv)
    assert code == 2 and out == ""
    assert "is the same file as" in _one_error_line(err)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.png"]


def test_bench_outputs_must_be_different_files(capsys, tmp_path):
    real, link = _same_pairs(tmp_path)
    code, out, err = _cli(capsys, "bench", "--json", real, "--plot", link)
    assert code == 2 and out == ""
    assert "is the same file as --json" in _one_error_line(err)


# ------------------------------------------------------------------ 6. smaller


XACRO = """<?xml version="1.0"?>
<robot name="arm" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:property name="len" value="0.5"/>
  <link name="base"/>
</robot>
"""


@pytest.mark.parametrize("name, text", [
    ("arm.urdf", XACRO),
    ("arm.urdf.xacro", XACRO),
    ("arm.xacro", "<robot name='a'><link name='${x}'/><joint name='j' type='fixed'/></robot>"),
    ("arm.urdf", "<robot name='a'><xacro:include filename='x'/></robot>"),  # no namespace declared
])
def test_xacro_input_gets_the_hint_to_expand_it(tmp_path, capsys, name, text):
    from rrrr_pin.robot.model import load

    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(InvalidURDF, match=r"xacro FILE > FILE\.urdf"):
        load(path)
    code, _, err = _cli(capsys, "solve", *TARGET, "--urdf", str(path))
    assert code == 2 and "expand it with xacro first" in _one_error_line(err)


def test_mimic_joints_off_the_tool_chain_get_no_note(capsys):
    from rrrr_pin.cli.robot_args import mimic_joints, robot_notes
    from rrrr_pin.robot.model import load

    robot = load(OPEN_MANIPULATOR_X, frame="end_effector_link")
    assert mimic_joints(robot.xml) == ["gripper_sub"]  # the gripper, beside the tool: not solved, no note
    assert not any("mimic" in note for note in robot_notes(robot))
    assert not any("mimic" in note for note in robot_notes(load()))
    code, _, err = _cli(capsys, "solve", "0.2", "0", "0.2", "--urdf", str(OPEN_MANIPULATOR_X),
                        "--frame", "end_effector_link")
    assert "mimic" not in err  # tests/test_real_arms.py: a mimic joint on the chain gets the note


@pytest.mark.parametrize("text", ["\uff11", "\u0661", "\u22121", "1_0", "\uff11e3", "1\u00a0"])
def test_only_ascii_numbers_on_the_command_line(capsys, text):
    code, out, err = _cli(capsys, "solve", text, "-1", "2")
    assert code == 2 and out == ""
    assert "is not a number" in _one_error_line(err)


@pytest.mark.parametrize("argv", [("solve", *TARGET, "--max-iter", "\uff11\uff10"),
                                  ("reproduce", "--samples", "\u0661\u0660")])
def test_only_ascii_whole_numbers(capsys, argv):
    code, _, err = _cli(capsys, *argv)
    assert code == 2 and "is not a whole number" in _one_error_line(err)


def test_ascii_spellings_still_work(capsys):
    from rrrr_pin.cli.common import ascii_float

    for text, value in [("1", 1.0), ("-1e-3", -1e-3), ("+.5", 0.5), ("2.", 2.0), (" 3 ", 3.0), ("1E2", 100.0)]:
        assert ascii_float(text) == value
    code, _, err = _cli(capsys, "solve", "1.5", "-1e0", "+2.")
    assert code == 0, err
    code, _, err = _cli(capsys, "solve", "inf", "1", "1")
    assert code == 2 and "not a finite number" in err


def test_batch_cells_follow_the_ascii_rule(capsys, tmp_path):
    batch = tmp_path / "b.csv"
    batch.write_text("x,y,z\n1.5,-1,2\n\uff11.5,-1,2\n1.5,\u22121,2\n")
    code, out, err = _cli(capsys, "solve", "--batch", str(batch), "--json")
    assert code == 1
    lines = err.splitlines()
    assert len(lines) == 2 and all("is not a number" in line for line in lines)
    assert lines[0].startswith("error: line 3") and lines[1].startswith("error: line 4")
    assert [json.loads(row).get("line") for row in out.splitlines()] == [2, 3, 4]
