"""Shared pieces of the CLI: a parser whose errors are one line, value types, output."""

from __future__ import annotations

import argparse
import json
import math
import re
import sys

from ..errors import RrrrPinError
from ..kinematics.dh import LinkLengths

__all__ = ["Parser", "UsageError", "fail", "finite_float", "positive_float", "positive_int",
           "add_robot_options", "robot_from_args", "print_json", "EXIT_OK", "EXIT_NOT_SOLVED",
           "EXIT_BAD_INPUT", "EXIT_INTERNAL", "EXIT_INTERRUPTED"]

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


class UsageError(Exception):
    """A command line that argparse cannot take."""


_NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)(e[-+]?\d+)?$|^-(inf|infinity|nan)$", re.IGNORECASE)
"""What argparse must read as a negative value, not an option: -2, -.5, -1e-9, -inf."""


class Parser(argparse.ArgumentParser):
    """An ArgumentParser that raises :class:`UsageError` instead of printing usage and exiting.

    Negative numbers in any float spelling (``-1e-9``, ``-inf``) are values, so that
    ``--tol -1e-9`` is refused for its value, and ``solve 1 -1e-3 2`` is a target.
    """

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def error(self, message: str):  # noqa: D102
        raise UsageError(f"{self.prog}: {message}")


def fail(message: str, *, code: int) -> int:
    """Print ``error: message`` (one line) on stderr and return ``code``."""
    line = " ".join(str(message).split())
    print(f"error: {line}", file=sys.stderr)
    return code


def finite_float(text: str) -> float:
    """An argparse type: a finite number (NaN and inf are refused, naming the text)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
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


def whole_number(minimum: int, *, meaning: str = ""):
    """An argparse type factory: a whole number >= ``minimum`` (``meaning`` explains the bound)."""
    extra = f" ({meaning})" if meaning else ""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"{text!r} must be >= {minimum}{extra}")
        return value

    parse.__name__ = f"whole number >= {minimum}"
    return parse


seed_int = whole_number(0)
"""An argparse type: a random seed, a whole number >= 0."""
positive_int = whole_number(1)
"""An argparse type: a whole number > 0 (>= 1)."""


def add_robot_options(parser: argparse.ArgumentParser) -> None:
    """``--links A1 A2 A3 A4`` [m] or ``--urdf FILE``: which arm (default: the paper's)."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--links", nargs=4, type=finite_float, metavar=("A1", "A2", "A3", "A4"),
                       help="link lengths in metres (default: the paper's 2 1 1 0.5)")
    group.add_argument("--urdf", metavar="FILE", help="a URDF of an RRRR arm with an 'endpoint' frame")


def links_from_args(args) -> LinkLengths | None:
    """The ``--links`` option as :class:`LinkLengths`, or None when not given."""
    return None if getattr(args, "links", None) is None else LinkLengths.from_sequence(args.links)


def robot_from_args(args):
    """Load the arm that ``--links`` / ``--urdf`` name (default: the committed URDF)."""
    from ..robot.model import load

    links = links_from_args(args)
    if links is not None:
        return load(links=links)
    return load(getattr(args, "urdf", None))


def print_json(obj) -> None:
    """Print one JSON object on one line on stdout."""
    print(json.dumps(obj, allow_nan=False))


def error_object(exc: RrrrPinError) -> dict:
    """The ``{"error": {"type": ..., "message": ...}}`` object of the JSON contract."""
    return {"error": {"type": type(exc).__name__, "message": str(exc)}}
