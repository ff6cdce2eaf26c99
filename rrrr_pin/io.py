"""Atomic file output: write to a temporary file beside the target, then rename.

A failure at any point leaves either the old file or no file, never a partial one.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from .errors import InvalidInput

__all__ = ["write_atomic", "write_all_atomic", "check_output_path", "resolve_output"]


def resolve_output(path) -> Path:
    """The path written to: a symlink is followed (its target is replaced, not the link)."""
    path = Path(path)
    return Path(os.path.realpath(path)) if path.is_symlink() else path


def check_output_path(path) -> Path:
    """``path`` as a :class:`Path` whose folder exists and which is not a folder itself.

    Raises :class:`InvalidInput` naming the path otherwise (also for an empty name and
    for ``-``, which is not a file name here).
    """
    if str(path) in ("", "-"):
        raise InvalidInput("output path", str(path), "is not a file name")
    path = Path(path)
    if path.is_dir():
        raise InvalidInput("output path", str(path), "is a directory")
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise InvalidInput("output path", str(path), f"is in a missing directory ({parent})")
    if not os.access(parent, os.W_OK):
        raise InvalidInput("output path", str(path), f"is in a directory that cannot be written ({parent})")
    return path


TEMP_PREFIX = ".rrrr-"
"""Temporary files are ``.rrrr-XXXXXXXX.tmp`` beside the target: short, so that any name the file
system takes (255 bytes) can be written (a name-based prefix would take 14 characters of it)."""


def write_atomic(path, data: str | bytes) -> Path:
    """Write ``data`` to ``path`` atomically and return the path.

    Text is written as UTF-8; an existing file keeps its permission bits. A symlink is
    followed (its target is replaced); a device or FIFO is written into, never replaced. Raises
    :class:`InvalidInput` for a path that cannot be written (a folder, a missing or
    read-only folder); no temporary file is left behind, also on Ctrl-C or any other
    exception (``BaseException``) while writing.
    """
    return write_all_atomic([(path, data)])[0]


def _payload(data) -> bytes:
    if not isinstance(data, (str, bytes, bytearray)):
        raise InvalidInput("data", type(data).__name__, "must be str or bytes")
    return data.encode("utf-8") if isinstance(data, str) else bytes(data)


def _stage(path: Path, payload: bytes) -> str:
    """Write ``payload`` to a new temporary file beside ``path`` (synced, with its mode); its name."""
    try:
        mode = path.stat().st_mode & 0o7777  # keep the mode of the file being replaced
    except OSError:
        mode = 0o644
    try:
        fd, tmp = tempfile.mkstemp(prefix=TEMP_PREFIX, suffix=".tmp", dir=path.parent)
    except OSError as exc:
        raise InvalidInput("output path", str(path), f"cannot be written ({exc.strerror})") from None
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(payload)
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(tmp, mode)
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        raise InvalidInput("output path", str(path), f"cannot be written ({exc.strerror})") from None
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return tmp


def write_all_atomic(items) -> list[Path]:
    """Write several files, all or none: ``items`` is a list of ``(path, data)``; the paths written.

    Every regular file is first written in full to its temporary file; devices and FIFOs
    (written into, never replaced) come next; only then are the temporary files renamed over
    their targets. A failure before the renames (a full disk, an unwritable device, Ctrl-C,
    SIGTERM raised as an exception) removes every temporary file and leaves every target as
    it was. Raises :class:`InvalidInput` naming the path that failed.
    """
    jobs = [(check_output_path(resolve_output(path)), _payload(data)) for path, data in items]
    staged: list[tuple[str, Path]] = []
    try:
        for path, payload in jobs:
            if not (path.exists() and not path.is_file()):
                staged.append((_stage(path, payload), path))
        for path, payload in jobs:
            if path.exists() and not path.is_file():  # a device or a FIFO: write into it, never replace it
                try:
                    with open(path, "wb") as handle:
                        handle.write(payload)
                except OSError as exc:
                    raise InvalidInput("output path", str(path), f"cannot be written ({exc.strerror})") from None
        while staged:
            tmp, path = staged[0]
            try:
                os.replace(tmp, path)
            except OSError as exc:
                raise InvalidInput("output path", str(path), f"cannot be written ({exc.strerror})") from None
            staged.pop(0)
    finally:
        for tmp, _ in staged:
            Path(tmp).unlink(missing_ok=True)
    return [path for path, _ in jobs]
