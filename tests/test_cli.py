"""The ``rrrr-pin`` command itself: ``--version``, its sub-commands, and ``reproduce --markdown`` keeping reports."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import rrrr_pin
from rrrr_pin.cli import COMMANDS, build_parser, main
from rrrr_pin.errors import InvalidInput
from rrrr_pin.paper.report import MARKERS, splice_markdown

RRRR_PIN = Path(sys.executable).parent / "rrrr-pin"
BEGIN, END = MARKERS


def test_version_in_process(capsys):
    assert main(["--version"]) == 0
    out, err = capsys.readouterr()
    assert out == f"rrrr-pin {rrrr_pin.__version__}\n" and err == ""
    assert rrrr_pin.__version__ == "0.2.0"


def test_version_of_the_installed_command():
    done = subprocess.run([str(RRRR_PIN), "--version"], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout == "rrrr-pin 0.2.0\n" and done.stderr == ""


def test_help_names_every_command_and_the_version_option(capsys):
    assert main(["--help"]) == 0
    out, _ = capsys.readouterr()
    assert "--version" in out
    for name in COMMANDS:
        assert name in out
    assert build_parser().prog == "rrrr-pin"


# ------------------------------------------------------------- reproduce --markdown: never lose a report


def test_splice_replaces_only_between_the_markers():
    old = f"# Title\nprose\n{BEGIN}\nstale\n{END}\nafter\n"
    assert splice_markdown(old, "new\n") == f"# Title\nprose\n{BEGIN}\nnew\n{END}\nafter\n"
    assert splice_markdown(old, "new") == f"# Title\nprose\n{BEGIN}\nnew\n{END}\nafter\n"
    crlf = old.replace("\n", "\r\n")
    assert splice_markdown(crlf, "new\n") == f"# Title\r\nprose\r\n{BEGIN}\r\nnew\n{END}\r\nafter\r\n"


@pytest.mark.parametrize("text, reason", [
    ("# no markers at all\n", "no line"),
    (f"{BEGIN}\nonly the begin\n", "no line"),
    (f"only the end\n{END}\n", "no line"),
    (f"{BEGIN}\na\n{END}\n{BEGIN}\nb\n{END}\n", "2 lines"),
    (f"{BEGIN}\na\n{BEGIN}\nb\n{END}\n", "2 lines"),
    (f"{END}\nreversed\n{BEGIN}\n", "before"),
    (f"inline {BEGIN} and {END} are not marker lines\n", "no line"),
])
def test_splice_refuses_what_it_cannot_tell(text, reason):
    with pytest.raises(InvalidInput) as info:
        splice_markdown(text, "new\n", source="REPORT.md")
    assert "REPORT.md" in str(info.value) and reason in str(info.value)


def _reproduce(tmp_path, capsys, *extra):
    code = main(["reproduce", "--out", str(tmp_path / "figs"), "--repeats", "1", "--samples", "1000", *extra])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("content", [
    b"# hand-written, no markers\n",
    f"{BEGIN}\nonly one marker\n".encode(),
    f"{BEGIN}\n{END}\n{BEGIN}\n{END}\n".encode(),
    b"\xff\xfe not UTF-8 \x80\n",
])
def test_markdown_file_without_clear_markers_is_refused_untouched(tmp_path, capsys, content):
    report = tmp_path / "REPORT.md"
    report.write_bytes(content)
    code, out, err = _reproduce(tmp_path, capsys, "--markdown", str(report))
    assert code == 2 and err.startswith("error: ") and err.count("\n") == 1 and "REPORT.md" in err
    assert "Traceback" not in err and out == ""
    assert report.read_bytes() == content
    assert sorted(p.name for p in tmp_path.iterdir()) == ["REPORT.md"]  # nothing made, not even the folder


def test_json_and_markdown_naming_one_file_are_refused_before_any_work(tmp_path, capsys):
    target = tmp_path / "same.txt"
    link = tmp_path / "link.txt"
    link.symlink_to(target)
    for json_name, markdown_name in ((target, target), (target, link), (tmp_path / "." / "same.txt", target)):
        code, out, err = _reproduce(tmp_path, capsys, "--json", str(json_name), "--markdown", str(markdown_name))
        assert code == 2 and err.startswith("error: ") and "same file" in err and err.count("\n") == 1
    assert not target.exists() and not (tmp_path / "figs").exists()
