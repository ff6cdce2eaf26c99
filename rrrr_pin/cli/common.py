"""Shared pieces of the CLI: a parser whose errors are one line, value types, output, signals.

Cheap to import (the standard library and :mod:`rrrr_pin.errors` only): numpy, Pinocchio
and the rest are imported inside the functions that need them.
"""

from __future__ import annotations

import argparse
import contextlib
import errno
import importlib
import json
import math
import os
import re
import signal
import sys
import threading

from ..errors import RrrrPinError

__all__ = ["Parser", "UsageError", "fail", "finite_float", "positive_float", "positive_int", "ascii_float",
           "tcp_port", "check_distinct_outputs", "same_file", "Terminated", "StdoutUnwritable", "print_json",
           "wait_for_stop", "exit_at_once_on_sigint", "raise_on_termination", "guarded_import", "EXIT_OK",
           "EXIT_NOT_SOLVED", "EXIT_BAD_INPUT", "EXIT_INTERNAL", "EXIT_INTERRUPTED", "MAX_PATH_STEPS", "MAX_SAMPLES",
           "MAX_BATCH_ROWS", "METHOD_NAMES", "ITERATIVE_METHODS", "num", "no_negative_zero"]

EXIT_OK = 0
"""Everything asked for was done (every target solved)."""
EXIT_NOT_SOLVED = 1
"""The input was fine but a target was not solved (iteration cap, stall, joint limit, no branch)."""
EXIT_BAD_INPUT = 2
"""Bad input: a malformed command line, value, file, output path, or a busy port."""
EXIT_INTERNAL = 3
"""An internal error (a bug): please report it, with ``RRRR_PIN_DEBUG=1`` for the traceback."""
EXIT_INTERRUPTED = 130
"""Interrupted by Ctrl-C (SIGINT)."""
EXIT_TERMINATED = {"SIGTERM": 143, "SIGHUP": 129}
"""Stopped by SIGTERM or SIGHUP: 128 + the signal's number, as a shell reports a process killed by it."""

MAX_PATH_STEPS = 10_000_000
"""The most points ``path line|circle --steps`` takes (:data:`rrrr_pin.checks.MAX_PATH_STEPS`)."""
MAX_SAMPLES = 10_000_000
"""The most workspace samples ``reproduce --samples`` takes."""
MAX_BATCH_ROWS = 10_000_000
"""The most data rows ``solve --batch FILE`` reads; a longer file is refused (exit 2)."""


METHOD_NAMES = ("newton", "paper", "geometric", "closest", "min-norm")
"""The ``--method`` choices: :data:`rrrr_pin.methods.METHODS`, spelled here so that the parser (and
``--help``) needs neither numpy nor Pinocchio (a test holds the two equal)."""
ITERATIVE_METHODS = ("newton", "paper")
"""The methods with iterates (``view --animate``): those of :data:`rrrr_pin.methods.REGISTRY` marked iterative."""

_NEGATIVE_ZERO = re.compile(r"(?<![\w.+-])-(?=0(?:\.0*)?(?:e[-+]?\d+)?(?![\w.]))", re.IGNORECASE)
"""The sign of a printed number whose digits are all 0 (``-0``, ``-0.0000``, ``-0.0e+00``): not an exponent's sign."""


def no_negative_zero(text: str) -> str:
    """``text`` with the minus sign dropped from every number that printed as zero (``-0.0000`` -> ``0.0000``).

    A value that rounds to zero at the printed precision is zero to the reader; ``-1e-05`` keeps its sign.
    """
    return _NEGATIVE_ZERO.sub("", text) if "-0" in text else text


def num(value, spec: str = "") -> str:
    """``format(value, spec)`` without the sign of a value that rounds to zero (the width is kept)."""
    text = format(value, spec)
    cleaned = no_negative_zero(text)
    if cleaned == text:
        return text
    width = _WIDTH.match(spec).group(1)
    return cleaned.rjust(int(width)) if width else cleaned


_WIDTH = re.compile(r"(?:.?[<>=^])?[-+ ]?z?#?0?(\d*)")
"""The width of a format spec (``10`` of ``10.4f``), or ''."""


class Terminated(BaseException):  # noqa: N818 - like KeyboardInterrupt, not an error
    """SIGTERM or SIGHUP arrived: raised in the main thread so that ``finally`` and cleanup run."""

    def __init__(self, signum: int) -> None:
        self.signum = int(signum)
        self.name = signal.Signals(signum).name
        super().__init__(self.name)

    @property
    def exit_code(self) -> int:
        """128 + the signal's number (143 for SIGTERM, 129 for SIGHUP)."""
        return 128 + self.signum


class StdoutUnwritable(Exception):  # noqa: N818
    """Standard output cannot be written (``> /dev/full``, a closed or failing stream)."""

    def __init__(self, error: OSError) -> None:
        self.error = error
        self.strerror = error.strerror or type(error).__name__
        super().__init__(f"cannot write the output ({self.strerror})")


class GuardedStdout:
    """A stand-in for ``sys.stdout`` that turns its write and flush errors into :class:`StdoutUnwritable`.

    A reader that went away (:class:`BrokenPipeError`) is left as it is (not an error).
    """

    def __init__(self, inner) -> None:
        self.inner = inner

    @staticmethod
    def _closed() -> StdoutUnwritable:
        """Started with stdout closed (``>&-``: ``sys.stdout`` is None): nothing can be written."""
        return StdoutUnwritable(OSError(errno.EBADF, "standard output is closed"))

    def write(self, text):  # noqa: D102
        if self.inner is None:
            raise self._closed()
        try:
            return self.inner.write(text)
        except BrokenPipeError:
            raise
        except OSError as exc:
            raise StdoutUnwritable(exc) from None

    def flush(self):  # noqa: D102
        if self.inner is None:
            return None  # nothing was written (a write would have failed)
        try:
            return self.inner.flush()
        except BrokenPipeError:
            raise
        except OSError as exc:
            raise StdoutUnwritable(exc) from None

    def isatty(self) -> bool:  # noqa: D102
        return self.inner is not None and self.inner.isatty()

    def __getattr__(self, name):
        if self.inner is None:
            raise AttributeError(f"{name} (standard output is closed)")
        return getattr(self.inner, name)


class UsageError(Exception):
    """A command line that argparse cannot take."""


_NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)(e[-+]?\d+)?$|^-(inf|infinity|nan)$", re.IGNORECASE)
"""What argparse must read as a negative value, not an option: -2, -.5, -1e-9, -inf."""


class Parser(argparse.ArgumentParser):
    """An ArgumentParser that raises :class:`UsageError` instead of printing usage and exiting.

    Negative numbers in any float spelling (``-1e-9``, ``-inf``) are values, so that
    ``--tol -1e-9`` is refused for its value, and ``solve 1 -1e-3 2`` is a target.
    Options are not abbreviated (``allow_abbrev=False``, also in every sub-parser made with it).
    """

    def __init__(self, *args, **kwargs) -> None:
        kwargs["allow_abbrev"] = False  # `--js` is not `--json`: main() and the user must agree on the words
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def error(self, message: str):  # noqa: D102
        raise UsageError(f"{self.prog}: {message}")


def fail(message: str, *, code: int) -> int:
    """Print ``error: message`` (one line) on stderr and return ``code``."""
    line = " ".join(str(message).split())
    if sys.stderr is not None:  # started with stderr closed (`2>&-`): only the exit code can tell
        print(f"error: {line}", file=sys.stderr)
    return code


_ASCII_FLOAT = re.compile(r"\s*[+-]?(?:(?:\d+\.?\d*|\.\d+)(?:e[+-]?\d+)?|inf|infinity|nan)\s*",
                          re.ASCII | re.IGNORECASE)
"""A number as the CLI takes it: ASCII digits, sign, point, exponent (``inf``/``nan`` in ASCII)."""
_ASCII_INT = re.compile(r"\s*[+-]?\d+\s*", re.ASCII)
ASCII_ONLY = "numbers are written with ASCII digits, sign, point and exponent"


def ascii_float(text: str) -> float:
    """``float(text)`` for a number written in ASCII only; ValueError otherwise.

    ``float`` itself also takes full-width or Arabic-Indic digits and underscores; the CLI
    and the batch files do not (one rule for every number a user writes).
    """
    if not isinstance(text, str) or not _ASCII_FLOAT.fullmatch(text):
        raise ValueError(f"{text!r} is not a number")
    return float(text)


def _not_a_number(text: str) -> str:
    from ..errors import shorten

    extra = "" if text.isascii() else f" ({ASCII_ONLY})"
    return f"{shorten(repr(text))} is not a number{extra}"


def finite_float(text: str) -> float:
    """An argparse type: a finite number in ASCII (NaN and inf are refused, naming the text)."""
    from ..errors import shorten

    try:
        value = ascii_float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(_not_a_number(text)) from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{shorten(repr(text))} is not a finite number")
    return value


def positive_float(text: str) -> float:
    """An argparse type: a finite number > 0."""
    value = finite_float(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"{text!r} must be > 0")
    return value


def output_file(text: str) -> str:
    """An argparse type: a file name to write (not empty, not ``-``)."""
    if text in ("", "-"):
        raise argparse.ArgumentTypeError(f"{text!r} is not a file name")
    return text


def whole_number(minimum: int, *, meaning: str = "", maximum: int | None = None):
    """An argparse type factory: an ASCII whole number >= ``minimum`` (and <= ``maximum``, the cap).

    ``meaning`` explains the bounds.
    """
    from ..errors import shorten

    extra = f" ({meaning})" if meaning else ""

    def parse(text: str) -> int:
        if not _ASCII_INT.fullmatch(text):
            extra_ascii = "" if text.isascii() else f" ({ASCII_ONLY})"
            raise argparse.ArgumentTypeError(f"{shorten(repr(text))} is not a whole number{extra_ascii}")
        value = int(text)
        if value < minimum:
            raise argparse.ArgumentTypeError(f"{text!r} must be >= {minimum}{extra}")
        if maximum is not None and value > maximum:
            raise argparse.ArgumentTypeError(f"{shorten(repr(text))} is over the cap of {maximum:,}{extra}")
        return value

    parse.__name__ = f"whole number >= {minimum}"
    return parse


seed_int = whole_number(0)
"""An argparse type: a random seed, a whole number >= 0."""
positive_int = whole_number(1)
"""An argparse type: a whole number > 0 (>= 1)."""


def tcp_port(text: str) -> int:
    """An argparse type: a TCP port of the live viewer, 1..65535 (``path --port`` and ``view --port``)."""
    if not _ASCII_INT.fullmatch(text):
        raise argparse.ArgumentTypeError(f"{text[:60]!r} is not a whole number")
    value = int(text)
    if not 1 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"{text!r} is not a TCP port (1..65535)")
    return value


def same_file(a: str, b: str) -> bool:
    """Whether two paths name one file (symlinks resolved, hard links too)."""
    try:
        if os.path.samefile(a, b):  # hard links too
            return True
    except OSError:  # one of them does not exist yet
        pass
    return os.path.realpath(a) == os.path.realpath(b)


def check_distinct_outputs(outputs: dict[str, str | None]) -> None:
    """Refuse two outputs of one command that name the same file (symlinks resolved), before any work.

    ``outputs`` maps an option (``--csv``) to its file name or None (not given).
    Raises :class:`~rrrr_pin.errors.InvalidInput` naming both options.
    """
    from ..errors import InvalidInput

    given = [(option, name) for option, name in outputs.items() if name]
    for i, (option, name) in enumerate(given):
        for other, earlier in given[:i]:
            if same_file(name, earlier):
                raise InvalidInput(option, name, f"is the same file as {other} ({earlier}); give two different files")


def print_json(obj) -> None:
    """Print one JSON object on one line on stdout."""
    print(json.dumps(obj, allow_nan=False))


def error_object(exc: RrrrPinError) -> dict:
    """The ``{"error": {"type": ..., "message": ...}}`` object of the JSON contract."""
    return {"error": {"type": type(exc).__name__, "message": str(exc)}}


def wait_for_stop() -> str:
    """Block until SIGINT or SIGTERM and return the signal's name (the previous handlers are restored)."""
    stop = threading.Event()
    got = []

    def handler(signum, _frame):
        got.append(signal.Signals(signum).name)
        stop.set()

    previous = {sig: signal.signal(sig, handler) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        while not stop.wait(0.5):
            pass
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)
    return got[0]


def _exit_now(signum, _frame) -> None:
    name = signal.Signals(signum).name
    try:
        sys.stderr.write("error: interrupted\n" if name == "SIGINT" else f"error: terminated ({name})\n")
        sys.stderr.flush()
    finally:
        os._exit(EXIT_TERMINATED.get(name, EXIT_INTERRUPTED))


def _terminating_signals() -> tuple:
    return tuple(getattr(signal, name) for name in EXIT_TERMINATED if hasattr(signal, name))


def _raise_terminated(signum, _frame) -> None:
    raise Terminated(signum)


@contextlib.contextmanager
def raise_on_termination():
    """While inside, SIGTERM and SIGHUP raise :class:`Terminated` in the main thread.

    So that ``finally`` blocks and :func:`rrrr_pin.io.write_atomic` remove what they were
    writing (the default action kills the process on the spot and leaves a temporary file).
    The previous handlers are restored on the way out. Outside the main thread it does nothing.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {}
    for sig in _terminating_signals():
        try:
            previous[sig] = signal.signal(sig, _raise_terminated)
        except (ValueError, OSError):
            pass
    try:
        yield
    finally:
        for sig, old in previous.items():
            signal.signal(sig, signal.SIG_DFL if old is None else old)


@contextlib.contextmanager
def exit_at_once_on_sigint():
    """While inside, Ctrl-C (SIGINT) prints ``error: interrupted`` and ends the process with 130.

    For code that swallows :class:`KeyboardInterrupt` (trimesh wraps its optional imports
    in ``except BaseException``): the process exits from the signal handler, without
    unwinding, so nothing may be left half-written inside. The previous handler is restored
    on the way out. Outside the main thread (where handlers cannot be set) it does nothing.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.getsignal(signal.SIGINT)
    signal.signal(signal.SIGINT, _exit_now)
    others = {}  # SIGTERM/SIGHUP, when they raise Terminated: that too could be swallowed here
    for sig in _terminating_signals():
        if signal.getsignal(sig) is _raise_terminated:
            others[sig] = signal.signal(sig, _exit_now)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, signal.default_int_handler if previous is None else previous)
        for sig, old in others.items():
            signal.signal(sig, old)


def guarded_import(name: str):
    """Import module ``name`` under :func:`exit_at_once_on_sigint` (e.g. yourdfpy, which imports trimesh)."""
    if name in sys.modules:
        return sys.modules[name]
    with exit_at_once_on_sigint():
        return importlib.import_module(name)
