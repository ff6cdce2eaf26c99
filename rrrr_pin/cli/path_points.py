"""``rrrr-pin path csv``'s points file: read with a byte cap (a regular file, a pipe or a FIFO), then parsed.

Positions [m]; errors are :class:`~rrrr_pin.errors.InvalidInput` naming the file and line.
"""

from __future__ import annotations

import csv
import errno
import math
import os
import stat
import sys

from ..errors import InvalidInput, shorten
from .common import MAX_PATH_STEPS, ascii_float

__all__ = ["read_points_csv", "points_text", "MAX_POINTS_BYTES"]


MAX_POINTS_BYTES = 1 << 29
"""Bytes of a ``path csv`` points file (or of stdin) above which it is refused (512 MiB)."""


def points_text(name: str) -> str:
    """The text of the points file ``name`` (``-``: stdin): a regular file, pipe or FIFO of at most MAX_POINTS_BYTES."""
    source = "stdin" if name == "-" else name
    too_large = f"is over the cap of {MAX_POINTS_BYTES:,} bytes"
    try:
        if name == "-":
            if sys.stdin is None:  # started with stdin closed (`<&-`)
                raise OSError(errno.EBADF, "standard input is closed")
            stream = getattr(sys.stdin, "buffer", None)
            data = (sys.stdin.read(MAX_POINTS_BYTES + 1).encode("utf-8", "surrogatepass") if stream is None
                    else stream.read(MAX_POINTS_BYTES + 1))
        else:
            info = os.stat(name)
            if stat.S_ISDIR(info.st_mode):
                raise InvalidInput("points file", name, "is a directory")
            if not (stat.S_ISREG(info.st_mode) or stat.S_ISFIFO(info.st_mode)):
                raise InvalidInput("points file", name, "is not a regular file, a pipe or a FIFO (a device?)")
            if info.st_size > MAX_POINTS_BYTES:
                raise InvalidInput("points file", name, too_large)
            with open(name, "rb") as handle:
                data = handle.read(MAX_POINTS_BYTES + 1)
    except OSError as exc:
        raise InvalidInput("points file", source, f"cannot be read ({exc.strerror})") from None
    if len(data) > MAX_POINTS_BYTES:
        raise InvalidInput("points file", source, too_large)
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InvalidInput("points file", source, f"is not UTF-8 text (byte 0x{data[exc.start]:02x} at offset "
                           f"{exc.start})") from None


def read_points_csv(handle, source: str = "points file"):
    """Targets (N >= 1, 3) [m] from a CSV text handle with the header ``x,y,z``.

    Blank lines are skipped. Raises :class:`InvalidInput` naming ``source`` (and the line)
    for an empty file, a missing header, a row that is not 3 finite numbers, or no rows.
    """
    reader = csv.reader(handle)
    try:
        header = next(reader, None)
    except csv.Error as exc:
        raise InvalidInput("points file", source, f"has an unreadable header ({exc})") from None
    if header is None:
        raise InvalidInput("points file", source, "is empty (it needs a header x,y,z)")
    if [h.strip().lower() for h in header] != ["x", "y", "z"]:
        raise InvalidInput("points file", source, f"must start with the header x,y,z, got {shorten(header)}")
    rows = []
    while True:
        try:
            row = next(reader, None)
        except csv.Error as exc:  # a field over the csv module's limit (131,072 characters), a bad quote
            raise InvalidInput("points file", source, f"has a bad row at line {reader.line_num} ({exc})") from None
        if row is None:
            break
        if not any(cell.strip() for cell in row):
            continue
        where = f"{source} line {reader.line_num}"
        if len(rows) >= MAX_PATH_STEPS:
            raise InvalidInput("points file", source, f"has more than {MAX_PATH_STEPS:,} points (the cap)")
        if len(row) != 3:
            raise InvalidInput(where, row, f"must have 3 values x,y,z, got {len(row)}")
        try:
            values = [ascii_float(cell) for cell in row]
        except ValueError:
            raise InvalidInput(where, row, "is not 3 numbers") from None
        if not all(math.isfinite(v) for v in values):
            raise InvalidInput(where, row, "has NaN or infinite entries")
        rows.append(values)
    if not rows:
        raise InvalidInput("points file", source, "has a header but no rows")
    import numpy as np

    return np.array(rows)
