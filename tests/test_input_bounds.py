"""Bounded inputs (issue 24): URDF joints counted before Pinocchio, batch and points files capped, devices refused,
long rows in linear time, an oversized Markdown report refused before it is read.
"""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from rrrr_pin.cli import main

RRRR_PIN = Path(sys.executable).parent / "rrrr-pin"


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def _one_error_line(err: str) -> str:
    lines = err.strip("\n").splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "Traceback" not in err, err
    return lines[0]


def chain_urdf(joints: int) -> str:
    """A serial chain of ``joints`` revolute joints, 1 cm apart (written independently of the package)."""
    parts = ['<?xml version="1.0"?>', '<robot name="chain">', '<link name="l0"/>']
    for i in range(1, joints + 1):
        parts.append(f'<link name="l{i}"/><joint name="j{i}" type="revolute"><parent link="l{i - 1}"/>'
                     f'<child link="l{i}"/><origin xyz="0 0 0.01"/><axis xyz="0 1 0"/>'
                     f'<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>')
    parts.append('<link name="endpoint"/><joint name="tool" type="fixed">'
                 f'<parent link="l{joints}"/><child link="endpoint"/></joint>')
    parts.append("</robot>")
    return "\n".join(parts) + "\n"


# ------------------------------------------------------------------------------------------- C1 URDF joints


def test_a_10000_joint_chain_is_refused_before_pinocchio_parses_it(tmp_path):
    urdf = tmp_path / "long.urdf"
    urdf.write_text(chain_urdf(10_000))
    done = subprocess.run([str(RRRR_PIN), "solve", "1", "1", "1", "--urdf", str(urdf)], capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 2, (done.returncode, done.stderr)  # not -11 (SIGSEGV in the recursive parser)
    line = _one_error_line(done.stderr)
    assert "10,001 joints" in line and "1,024" in line and str(urdf) in line


def test_the_joint_caps_are_the_documented_constants_and_a_chain_at_them_loads(tmp_path):
    from rrrr_pin.errors import InvalidURDF
    from rrrr_pin.robot.model import load
    from rrrr_pin.robot.parse import MAX_MOVING_JOINTS, MAX_URDF_JOINTS

    assert (MAX_URDF_JOINTS, MAX_MOVING_JOINTS) == (1024, 100)
    errors = (Path(__file__).parent.parent / "docs" / "ERRORS.md").read_text()
    assert "1,024 joints" in errors and "100 joints that move" in errors
    at = tmp_path / "at.urdf"
    at.write_text(chain_urdf(MAX_MOVING_JOINTS))  # + the fixed tool joint
    assert load(urdf=at).model.nq == MAX_MOVING_JOINTS
    over = tmp_path / "over.urdf"
    over.write_text(chain_urdf(MAX_MOVING_JOINTS + 1))
    with pytest.raises(InvalidURDF) as info:
        load(urdf=over)
    assert info.value.source == str(over) and f"{MAX_MOVING_JOINTS + 1} joints that move" in info.value.why


def test_a_chain_at_the_cap_loads_in_bounded_memory(tmp_path):
    """A chain of MAX_MOVING_JOINTS joints: the load's peak memory stays under 1 GB (a 250-joint one took 2 GB+)."""
    import subprocess
    import sys

    from rrrr_pin.robot.parse import MAX_MOVING_JOINTS

    at = tmp_path / "at.urdf"
    at.write_text(chain_urdf(MAX_MOVING_JOINTS))
    code = (f"import resource, rrrr_pin; rrrr_pin.load(urdf={str(at)!r}); "
            "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert int(done.stdout.split()[-1]) < 1024 * 1024  # kB


# ------------------------------------------------------------------------------------------- C2 batch, points


@pytest.mark.parametrize("argv", [
    ("solve", "--batch", "/dev/zero"),
    ("path", "csv", "/dev/zero"),
])
def test_a_device_is_refused_before_anything_is_read(argv):
    start = time.monotonic()
    done = subprocess.run([str(RRRR_PIN), *argv], capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and done.stdout == ""
    line = _one_error_line(done.stderr)
    assert "/dev/zero" in line and "not a regular file" in line
    assert time.monotonic() - start < 30


@pytest.mark.parametrize("argv, needle", [
    (("solve", "--batch", "{dir}"), "is a directory"),
    (("path", "csv", "{dir}"), "is a directory"),
])
def test_a_folder_is_refused(capsys, tmp_path, argv, needle):
    code, out, err = run(capsys, *(a.format(dir=tmp_path) for a in argv))
    assert code == 2 and needle in _one_error_line(err)


def test_the_batch_byte_cap_holds_for_a_file_and_for_stdin(capsys, tmp_path, monkeypatch):
    from rrrr_pin.cli import batch_read

    rows = "x,y,z\n" + "1.5,-1,2.5\n" * 20
    monkeypatch.setattr(batch_read, "MAX_BATCH_BYTES", len(rows) - 1)
    path = tmp_path / "b.csv"
    path.write_text(rows)
    code, out, err = run(capsys, "solve", "--batch", str(path))
    assert code == 2 and out == "" and f"over the cap of {len(rows) - 1:,} bytes" in _one_error_line(err)
    monkeypatch.setattr(sys, "stdin", _TextStdin(rows))
    code, out, err = run(capsys, "solve", "--batch", "-")
    assert code == 2 and out == "" and "<stdin>" in _one_error_line(err)
    monkeypatch.setattr(batch_read, "MAX_BATCH_BYTES", len(rows))
    monkeypatch.setattr(sys, "stdin", _TextStdin(rows))
    code, out, err = run(capsys, "solve", "--batch", "-")
    assert code == 0 and out.count("(ok,") == 20, err


def test_the_batch_byte_cap_holds_for_a_fifo(capsys, tmp_path, monkeypatch):
    import os
    import threading

    from rrrr_pin.cli import batch_read

    assert batch_read.MAX_BATCH_BYTES == 2 << 30
    assert "2 GiB" in (Path(__file__).parent.parent / "docs" / "ERRORS.md").read_text()
    rows = "x,y,z\n" + "1.5,-1,2.5\n" * 20
    fifo = tmp_path / "rows.fifo"
    os.mkfifo(fifo)
    for cap, expected in ((len(rows) - 1, 2), (len(rows), 0)):
        monkeypatch.setattr(batch_read, "MAX_BATCH_BYTES", cap)

        def feed():
            with open(fifo, "w") as handle:
                try:
                    handle.write(rows)
                except BrokenPipeError:  # the reader stopped at the cap
                    pass

        writer = threading.Thread(target=feed)
        writer.start()
        try:
            code, out, err = run(capsys, "solve", "--batch", str(fifo))
        finally:
            writer.join(timeout=60)
        assert code == expected, err
        if expected:
            assert out == "" and "over the cap" in _one_error_line(err)
        else:
            assert out.count("(ok,") == 20


class _TextStdin:
    """A text stdin without a byte buffer (as pytest's capture gives one)."""

    def __init__(self, text: str) -> None:
        self.text = text

    def read(self, size: int = -1) -> str:
        out, self.text = (self.text, "") if size < 0 else (self.text[:size], self.text[size:])
        return out


def test_a_long_row_is_refused_in_linear_time(capsys, tmp_path, monkeypatch):
    """One row of 16 MB read in 256-byte blocks: gathering it by copying it again per block takes about a minute."""
    from rrrr_pin.cli import batch_read

    monkeypatch.setattr(batch_read, "BLOCK", 256)
    path = tmp_path / "long.csv"
    path.write_text("x,y,z\n" + "1" * 16_000_000 + "\n1.5,-1,2.5\n")
    start = time.monotonic()
    code, out, err = run(capsys, "solve", "--batch", str(path))
    assert time.monotonic() - start < 20
    assert code == 1 and out.count("(ok,") == 1
    assert _one_error_line(err) == "error: line 2: the row is longer than 131072 characters (16000000)"


def test_the_points_file_byte_cap_and_a_long_field(capsys, tmp_path, monkeypatch):
    from rrrr_pin.cli import path_points

    path = tmp_path / "p.csv"
    path.write_text("x,y,z\n" + "1" * 200_000 + ",1,1\n")
    code, out, err = run(capsys, "path", "csv", str(path))
    assert code == 2 and "line 2" in _one_error_line(err)  # the csv module's field limit: bad input, not exit 3
    rows = "x,y,z\n1.5,-1,2.5\n1.5,-1,2.4\n"
    path.write_text(rows)
    monkeypatch.setattr(path_points, "MAX_POINTS_BYTES", len(rows) - 1)
    code, out, err = run(capsys, "path", "csv", str(path), "--no-check")
    assert code == 2 and f"over the cap of {len(rows) - 1:,} bytes" in _one_error_line(err)
    monkeypatch.setattr(sys, "stdin", _TextStdin(rows))
    code, out, err = run(capsys, "path", "csv", "-", "--no-check")
    assert code == 2 and "'stdin'" in _one_error_line(err)
    monkeypatch.setattr(path_points, "MAX_POINTS_BYTES", len(rows))
    code, out, err = run(capsys, "path", "csv", str(path), "--no-check")
    assert code == 0 and "2 (2 solved)" in out, err


def test_points_from_process_substitution_and_with_a_byte_order_mark(tmp_path):
    done = subprocess.run(["bash", "-c", f"{RRRR_PIN} path csv --no-check <(printf 'x,y,z\\n1.5,-1,2.5\\n')"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and "1 (1 solved)" in done.stdout, done.stderr
    bom = tmp_path / "bom.csv"
    bom.write_bytes(b"\xef\xbb\xbfx,y,z\n1.5,-1,2.5\n")
    done = subprocess.run([str(RRRR_PIN), "path", "csv", "--no-check", str(bom)], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0 and "1 (1 solved)" in done.stdout, done.stderr


def test_a_blocked_fifo_batch_still_stops_on_ctrl_c(tmp_path):
    import os

    fifo = tmp_path / "never.fifo"
    os.mkfifo(fifo)
    proc = subprocess.Popen([str(RRRR_PIN), "solve", "--batch", str(fifo)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    time.sleep(1.5)
    assert proc.poll() is None  # waiting for a writer
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and err == "error: interrupted\n"


# ------------------------------------------------------------------------------------------- C2 --markdown


def test_an_oversized_markdown_report_is_refused_before_it_is_read(capsys, tmp_path, monkeypatch):
    from rrrr_pin.cli import reproduce_cmd

    assert reproduce_cmd.MAX_MARKDOWN_BYTES == 16 << 20
    report = tmp_path / "report.md"
    with open(report, "wb") as handle:
        handle.truncate(reproduce_cmd.MAX_MARKDOWN_BYTES + 1)  # sparse: no disk used

    def no_read(*args, **kwargs):
        raise AssertionError("the oversized file was read")

    monkeypatch.setattr(Path, "read_bytes", no_read)
    out_dir = tmp_path / "figs"
    code, out, err = run(capsys, "reproduce", "--markdown", str(report), "--out", str(out_dir))
    assert code == 2 and out == ""
    line = _one_error_line(err)
    assert str(report) in line and "16,777,216 bytes" in line
    assert not out_dir.exists() and report.stat().st_size == reproduce_cmd.MAX_MARKDOWN_BYTES + 1
