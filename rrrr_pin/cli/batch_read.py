"""Reading a batch CSV (``rrrr-pin solve --batch FILE``) in blocks of rows, in flat memory.

The file (or stdin, first copied to a temporary file) is read in blocks of :data:`BLOCK`
bytes cut at line ends, never inside a quoted field. :meth:`BatchFile.open` first checks
what must fail before any output: that the file is UTF-8 text, its header, and that it has
at most ``cap`` data rows. A block of plain numeric lines (no quote, the right number of
ASCII numbers on every line: the common case) is checked by a character screen and a
per-line cell count and converted in one go by numpy; any other block goes row by row
through the CSV rules of ``docs/ERRORS.md`` (quotes, blank lines, bad cells, overlong rows),
with their messages. A quoted field left open runs to the end of the file (held in memory,
as the csv module would). Positions [m] and guesses [deg] as the file gives them.
"""

from __future__ import annotations

import csv
import errno
import math
import os
import stat
import sys
import tempfile

from ..errors import InvalidInput, shorten
from .common import ascii_float

__all__ = ["BLOCK", "MAX_ROW", "MAX_BATCH_BYTES", "BatchFile"]

BLOCK = 1 << 20
"""Bytes read at a time (cut at the last line end): about 16,000 rows of three numbers."""

MAX_ROW = 131_072
"""Characters in one CSV row above which the row is refused (the csv module's own field limit)."""

MAX_BATCH_BYTES = 2 << 30
"""Bytes of a batch file (or of stdin, a pipe or a FIFO) above which it is refused (2 GiB: 10,000,000 rows
of seven full-precision numbers fit)."""

_PLAIN = str.maketrans("", "", "0123456789+-.eE, \t\r\n")
"""Deletes every character a plain block may hold: what is left over sends the block the row-by-row way."""


def _cell(text: str) -> float:
    """One CSV cell as a finite ASCII number; ValueError with the cell shortened to ~40 characters."""
    try:
        value = ascii_float(text)
    except ValueError:
        raise ValueError(f"{shorten(text)!r} is not a number") from None
    if not math.isfinite(value):
        raise ValueError(f"{shorten(text)!r} is not a finite number")
    return value


class BatchFile:
    """A batch CSV opened for streaming: the file ``name`` or stdin (``-``), checked by a first pass.

    ``BatchFile(name).open(cap)`` runs the first pass: it raises :class:`InvalidInput` for an
    unreadable, non-UTF-8, empty or header-less file, a bad header or more than ``cap`` data
    rows. Then :meth:`rows` yields the blocks; :meth:`close` closes the file.
    """

    def __init__(self, name: str) -> None:
        self.source = "<stdin>" if name == "-" else name
        self.name = name
        self.width = None
        self.lines = 0
        self._handle = None

    # ------------------------------------------------------------------ bytes

    def _too_large(self) -> InvalidInput:
        return InvalidInput("batch file", self.source, f"is over the cap of {MAX_BATCH_BYTES:,} bytes; "
                            "split it into several files")

    def _open(self):
        """A seekable byte handle of the file: a regular file itself; stdin, a pipe or a FIFO copied first."""
        try:
            if self.name == "-":
                if sys.stdin is None:  # started with stdin closed (`<&-`)
                    raise OSError(errno.EBADF, "standard input is closed")
                buffer = getattr(sys.stdin, "buffer", None)
                if buffer is not None:
                    return self._spooled(buffer)
                # a text stdin without a byte buffer (captured in tests)
                return self._spooled_bytes(sys.stdin.read(MAX_BATCH_BYTES + 1).encode("utf-8", "surrogatepass"))
            info = os.stat(self.name)
            if stat.S_ISDIR(info.st_mode):
                raise InvalidInput("batch file", self.source, "is a directory")
            if not (stat.S_ISREG(info.st_mode) or stat.S_ISFIFO(info.st_mode)):
                # a device such as /dev/zero would never end: refused before anything is read
                raise InvalidInput("batch file", self.source, "is not a regular file, a pipe or a FIFO (a device?)")
            if info.st_size > MAX_BATCH_BYTES:
                raise self._too_large()
            handle = open(self.name, "rb")  # noqa: SIM115 - closed by close()
            if stat.S_ISREG(os.fstat(handle.fileno()).st_mode):
                return handle
            with handle:  # a pipe (`--batch <(cmd)`) or a FIFO: read once, so copied to be read twice
                return self._spooled(handle)
        except OSError as exc:
            raise InvalidInput("batch file", self.source, f"cannot be read ({exc.strerror})") from None

    def _spooled(self, source):
        """A temporary file holding what ``source`` (a byte stream) gives, at most MAX_BATCH_BYTES."""
        spool = tempfile.TemporaryFile()  # noqa: SIM115 - closed by close()
        try:
            total = 0
            while chunk := source.read(BLOCK):
                total += len(chunk)
                if total > MAX_BATCH_BYTES:
                    raise self._too_large()
                spool.write(chunk)
            spool.seek(0)
        except BaseException:
            spool.close()
            raise
        return spool

    def _spooled_bytes(self, data: bytes):
        if len(data) > MAX_BATCH_BYTES:
            raise self._too_large()
        spool = tempfile.TemporaryFile()  # noqa: SIM115 - closed by close()
        spool.write(data)
        spool.seek(0)
        return spool

    def _texts(self):
        """Yield (first line number, text) of quote-balanced blocks of whole lines, decoded (UTF-8, BOM dropped)."""
        handle = self._handle
        handle.seek(0)
        # carry: the bytes after the last line end, as a list of blocks (a row with no line end for
        # megabytes is gathered in linear time, never copied again per block)
        carry, carried, offset, line, pending, odd, first = [], 0, 0, 1, [], False, True
        while True:
            try:
                raw = handle.read(BLOCK)
            except OSError as exc:
                raise InvalidInput("batch file", self.source, f"cannot be read ({exc.strerror})") from None
            if offset + carried + len(raw) > MAX_BATCH_BYTES:  # a file that grew while it was read
                raise self._too_large()
            if raw:
                end = raw.rfind(b"\n") + 1
                if end == 0:
                    carry.append(raw)
                    carried += len(raw)
                    continue
                piece = b"".join([*carry, raw[:end]]) if carry else raw[:end]
                carry = [raw[end:]] if end < len(raw) else []
                carried = len(raw) - end
            else:
                piece, carry, carried = b"".join(carry), [], 0
            cut = len(piece)
            try:
                text = piece.decode("utf-8")
            except UnicodeDecodeError as exc:
                raise InvalidInput("batch file", self.source, f"is not UTF-8 text (byte 0x{piece[exc.start]:02x} at "
                                   f"offset {offset + exc.start})") from None
            offset += cut
            if first and text:
                first = False
                if text.startswith("\ufeff"):
                    text = text[1:]
            odd ^= text.count('"') % 2 == 1
            if raw and odd:  # a quoted field goes on: never cut a record
                pending.append(text)
                continue
            if pending:
                text = "".join([*pending, text])
                pending = []
            if text:
                yield line, text
                line += text.count("\n")
            if not raw:
                return

    def open(self, cap: int) -> BatchFile:
        """Open the file and run the first pass (UTF-8, the header, the row cap)."""
        self._handle = self._open()
        try:
            self._first_pass(cap)
        except BaseException:
            self.close()
            raise
        return self

    def _first_pass(self, cap: int) -> None:
        lines = 0
        last = "\n"
        for _, text in self._texts():  # decodes everything: a bad byte is reported before any output
            lines += text.count("\n")
            last = text[-1:]
        lines += last != "\n"
        self.lines = lines  # physical lines (the header, blank ones and quoted newlines too): the progress bar's total
        self._header_only()
        if lines - 1 > cap:  # possibly over the cap (blank lines and quoted newlines count here): count rows
            count = 0
            for lines_of_block, _, _ in self.rows():  # parsed, not solved
                count += len(lines_of_block)
                if count > cap:
                    raise InvalidInput("batch file", self.source, f"has more than {cap:,} data rows (the cap); "
                                       "split it into several files")

    def close(self) -> None:
        """Close the file (and remove stdin's copy)."""
        if self._handle is not None:
            self._handle.close()
            self._handle = None

    # ------------------------------------------------------------------ records

    def _header_only(self) -> None:
        for _ in self.rows():
            break
        if self.width is None:
            raise InvalidInput("batch file", self.source, "is empty (it needs a header x,y,z)")

    def _records(self, start: int, text: str):
        """Yield (line, record or None, problem or None) of a block's data rows (the header read first).

        A record is one physical line, or several when a quoted field holds a newline. A
        record still open at the end of the file is an unterminated quote (reported once,
        with its first line); a record longer than MAX_ROW characters is reported unparsed.
        """
        lines = text.split("\n")
        if lines[-1] == "":
            lines.pop()  # the final newline ends the last row; it does not start another
        i = 0
        while i < len(lines):
            number = start + i
            parts = [lines[i]]
            quotes = lines[i].count('"')
            i += 1
            while quotes % 2 and i < len(lines):
                parts.append(lines[i])
                quotes += lines[i].count('"')
                i += 1
            record, problem = None, None
            if quotes % 2:
                problem = f"unterminated quote starting at line {number} (it runs to the end of the file)"
            else:
                record = "\n".join(part[:-1] if part.endswith("\r") else part for part in parts)
                if len(record) > MAX_ROW:
                    record, problem = None, f"the row is longer than {MAX_ROW} characters ({len(record)})"
            if self.width is None:
                self._header(problem, record)
            else:
                yield number, record, problem

    def _header(self, problem, record) -> None:
        if problem is not None:
            raise InvalidInput("batch file", self.source, f"has an unreadable header: {problem}")
        if not record.strip():
            return
        if "\r" in record:
            raise InvalidInput("batch file", self.source, "has a carriage return inside its first line: lines must "
                               "end with LF or CR LF (CR-only line endings are not read; convert them, e.g. "
                               "tr '\\r' '\\n')")
        try:
            header = next(csv.reader([record]), [])
        except csv.Error as exc:
            raise InvalidInput("batch file", self.source, f"has an unreadable header ({exc})") from None
        names = [h.strip().lower() for h in header]
        if names[:3] != ["x", "y", "z"] or names[3:] not in ([], ["q1", "q2", "q3", "q4"]):
            raise InvalidInput("batch file", self.source,
                               f"must start with the header x,y,z[,q1,q2,q3,q4], got {shorten(header)}")
        self.width = len(names)

    def _row(self, line: int, record, problem):
        """(values or None, problem or None) of one record, with the messages of docs/ERRORS.md; None: blank."""
        if problem is not None:
            return None, f"line {line}: {problem}"
        try:
            row = next(csv.reader([record]), [])
        except csv.Error as exc:
            why = "a carriage return inside the row: CR-only line endings are not read" if "\r" in record else exc
            return None, f"line {line}: not a CSV row ({why})"
        if not row or (len(row) == 1 and not row[0].strip()):
            return None  # a blank line: skipped
        if all(not cell.strip() for cell in row):
            return None, f"line {line}: an empty row ({len(row)} empty cells, no values)"
        if len(row) != self.width:
            return None, f"line {line}: expected {self.width} values, got {len(row)}"
        try:
            return [_cell(cell.strip()) for cell in row], None
        except ValueError as exc:
            return None, f"line {line}: {exc}"

    def rows(self):
        """Yield ``(lines, values, problems)`` per block of rows.

        ``lines``: the line number where each data row starts; ``values``: an array
        (good rows, width) of the good rows' numbers, in order; ``problems``: None when
        every row is good, else per row None (good) or its message.
        """
        import numpy as np

        self.width = None
        for start, text in self._texts():
            if self.width is None and '"' not in text:
                start, text = self._plain_header(start, text)
                if not text:
                    continue
            if self.width is not None and '"' not in text:
                fast = self._fast(start, text)
                if fast is not None:
                    yield fast
                    continue
            lines, values, problems = [], [], []
            for line, record, problem in self._records(start, text):
                parsed = self._row(line, record, problem)
                if parsed is None:
                    continue
                lines.append(line)
                problems.append(parsed[1])
                if parsed[0] is not None:
                    values.append(parsed[0])
            if lines:
                array = np.array(values, dtype=float).reshape(len(values), self.width)
                yield lines, array, (None if all(p is None for p in problems) else problems)

    def _plain_header(self, start: int, text: str) -> tuple[int, str]:
        """Read the header from the first lines of a quote-free block; the block's line and text after it."""
        at = 0
        while at < len(text):
            end = text.find("\n", at)
            end = len(text) if end < 0 else end
            line = text[at:end]
            line = line[:-1] if line.endswith("\r") else line
            if len(line) > MAX_ROW:
                return start, text[at:]  # the row-by-row reader says why
            self._header(None, line)
            start, at = start + 1, end + 1
            if self.width is not None:
                break
        return start, text[at:]

    def _fast(self, start: int, text: str):
        """The block of plain numeric lines ``text`` parsed in one go, or None when it is not one.

        Plain: only digits, signs, points, exponents, commas, blanks and line ends (a carriage
        return only before a line end), ``width`` cells on every line, no line over MAX_ROW
        characters, every cell a finite number (numpy's conversion refuses the malformed
        ones that :func:`~rrrr_pin.cli.common.ascii_float` refuses). Anything else (a blank line,
        a bad cell, inf) is left to the row-by-row reader, which reports it.
        """
        import numpy as np

        if text.translate(_PLAIN):
            return None
        if "\r" in text:
            if text.count("\r") != text.count("\r\n") + text.endswith("\r"):
                return None
            text = text.replace("\r", "")
        lines = text.split("\n")
        if lines[-1] == "":
            lines.pop()
        commas = self.width - 1
        if any(line.count(",") != commas for line in lines) or max(map(len, lines)) > MAX_ROW:
            return None
        try:
            values = np.array(",".join(lines).split(","), dtype=float)
        except ValueError:
            return None
        if not np.isfinite(values).all():
            return None
        return range(start, start + len(lines)), values.reshape(len(lines), self.width), None
