"""rrrr_pin.io: atomic writes that leave either the old file or the new one, never a temp file."""

from __future__ import annotations

import os
import stat
import subprocess
from pathlib import Path

import pytest

from rrrr_pin import io as rio
from rrrr_pin.errors import InvalidInput
from rrrr_pin.io import check_output_path, write_atomic


def leftovers(folder: Path, name: str) -> list[str]:
    return [p.name for p in folder.iterdir() if p.name.startswith((f".{name}.", ".rrrr-"))]


def test_writes_text_and_bytes(tmp_path):
    text_path = write_atomic(tmp_path / "a.txt", "héllo\n")
    assert text_path == tmp_path / "a.txt"
    assert text_path.read_bytes() == "héllo\n".encode()
    write_atomic(tmp_path / "b.bin", b"\x00\x01")
    assert (tmp_path / "b.bin").read_bytes() == b"\x00\x01"
    assert stat.S_IMODE((tmp_path / "a.txt").stat().st_mode) == 0o644
    assert leftovers(tmp_path, "a.txt") == [] and leftovers(tmp_path, "b.bin") == []


def test_replaces_and_keeps_the_mode(tmp_path):
    path = tmp_path / "out.urdf"
    path.write_text("old")
    path.chmod(0o600)
    inode = path.stat().st_ino
    write_atomic(str(path), "new")
    assert path.read_text() == "new"
    assert path.stat().st_ino != inode  # a new file renamed over the old one, not rewritten in place
    assert stat.S_IMODE(path.stat().st_mode) == 0o600


def test_relative_path_in_the_working_directory(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    write_atomic("plain.txt", "x")
    assert (tmp_path / "plain.txt").read_text() == "x"


def test_refuses_a_directory(tmp_path):
    with pytest.raises(InvalidInput, match="is a directory") as info:
        write_atomic(tmp_path, "x")
    assert str(tmp_path) in str(info.value)


def test_refuses_a_missing_directory(tmp_path):
    target = tmp_path / "missing" / "out.urdf"
    with pytest.raises(InvalidInput, match="missing directory") as info:
        write_atomic(target, "x")
    assert str(target) in str(info.value)
    assert not (tmp_path / "missing").exists()


def _lock(folder: Path, locked: bool) -> None:
    """Make ``folder`` unwritable (or writable again), also for root (who ignores mode bits)."""
    if os.geteuid() == 0:
        subprocess.run(["chattr", "+i" if locked else "-i", str(folder)], check=True)
    else:
        folder.chmod(0o555 if locked else 0o755)


def test_refuses_an_unwritable_directory(tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir()
    _lock(locked, True)
    try:
        with pytest.raises(OSError):  # the folder really is unwritable
            (locked / "probe").touch()
        with pytest.raises(InvalidInput, match="cannot be written") as info:
            write_atomic(locked / "out.txt", "x")
        assert str(locked / "out.txt") in str(info.value)
        assert list(locked.iterdir()) == []
    finally:
        _lock(locked, False)


def test_creation_failure_is_invalid_input(tmp_path):
    # /proc refuses new files even for root, whatever os.access says
    with pytest.raises(InvalidInput, match="cannot be written") as info:
        write_atomic("/proc/rrrr-pin-test.urdf", "x")
    assert "/proc/rrrr-pin-test.urdf" in str(info.value)
    assert not Path("/proc/rrrr-pin-test.urdf").exists()


def test_failure_while_writing_leaves_old_file_and_no_temp(tmp_path, monkeypatch):
    path = tmp_path / "out.urdf"
    path.write_text("old")

    def broken_replace(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(rio.os, "replace", broken_replace)
    with pytest.raises(InvalidInput, match="No space left on device"):
        write_atomic(path, "new")
    assert path.read_text() == "old"
    assert leftovers(tmp_path, "out.urdf") == []


def test_interrupt_while_writing_leaves_no_temp(tmp_path, monkeypatch):
    path = tmp_path / "fresh.urdf"

    def interrupted(fd):
        raise KeyboardInterrupt

    monkeypatch.setattr(rio.os, "fsync", interrupted)
    with pytest.raises(KeyboardInterrupt):
        write_atomic(path, "new")
    assert not path.exists()
    assert leftovers(tmp_path, "fresh.urdf") == []


def test_refuses_data_that_is_not_text(tmp_path):
    with pytest.raises(InvalidInput, match="must be str or bytes"):
        write_atomic(tmp_path / "n.txt", 12)
    assert list(tmp_path.iterdir()) == []


def test_check_output_path(tmp_path):
    assert check_output_path(tmp_path / "x.urdf") == tmp_path / "x.urdf"
    assert not (tmp_path / "x.urdf").exists()
    with pytest.raises(InvalidInput, match="is a directory"):
        check_output_path(tmp_path)
    with pytest.raises(InvalidInput, match="missing directory"):
        check_output_path(tmp_path / "a" / "b.urdf")
