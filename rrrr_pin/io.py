"""Atomic file output: write to a temporary file beside the target, then rename.

A failure at any point leaves either the old file or no file, never a partial one.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from .errors import InvalidInput

__all__ = ["write_atomic", "check_output_path"]


def _resolve(path) -> Path:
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


def write_atomic(path, data: str | bytes) -> Path:
    """Write ``data`` to ``path`` atomically and return the path.

    Text is written as UTF-8; an existing file keeps its permission bits. A symlink is
    followed (its target is replaced); a device or FIFO is written into, never replaced. Raises
    :class:`InvalidInput` for a path that cannot be written (a folder, a missing or
    read-only folder); no temporary file is left behind.
    """
    path = check_output_path(_resolve(path))
    if not isinstance(data, (str, bytes, bytearray)):
        raise InvalidInput("data", type(data).__name__, "must be str or bytes")
    payload = data.encode("utf-8") if isinstance(data, str) else bytes(data)
    if path.exists() and not path.is_file():  # a device or a FIFO: write into it, never replace it
        try:
            with open(path, "wb") as handle:
                handle.write(payload)
        except OSError as exc:
            raise InvalidInput("output path", str(path), f"cannot be written ({exc.strerror})") from None
        return path
    try:
        mode = path.stat().st_mode & 0o7777  # keep the mode of the file being replaced
    except OSError:
        mode = 0o644
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as exc:
        raise InvalidInput("output path", str(path), f"cannot be written ({exc.strerror})") from None
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(payload)
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        raise InvalidInput("output path", str(path), f"cannot be written ({exc.strerror})") from None
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path
