"""Shared pieces of the CLI: a parser whose errors are one line, value types, output, signals.

Cheap to import (the standard library and :mod:`rrrr_pin.errors` only): numpy, Pinocchio
and the rest are imported inside the functions that need them.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import json
import math
import os
import re
import signal
import sys
import threading
from typing import TYPE_CHECKING

from ..errors import RrrrPinError

if TYPE_CHECKING:
    from ..kinematics.dh import LinkLengths

__all__ = ["Parser", "UsageError", "fail", "finite_float", "positive_float", "positive_int",
           "add_robot_options", "robot_from_args", "print_json", "wait_for_stop", "exit_at_once_on_sigint",
           "guarded_import", "EXIT_OK", "EXIT_NOT_SOLVED", "EXIT_BAD_INPUT", "EXIT_INTERNAL",
           "EXIT_INTERRUPTED"]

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
    from ..errors import shorten

    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{shorten(repr(text))} is not a number") from None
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
    """Which arm: ``--links A1 A2 A3 A4`` [m] or ``--urdf FILE`` (with ``--frame``, ``--lock``, ...)."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--links", nargs=4, type=finite_float, metavar=("A1", "A2", "A3", "A4"),
                       help="the paper's arm with these link lengths in metres (default: 2 1 1 0.5)")
    group.add_argument("--urdf", metavar="FILE",
                       help="any arm's URDF; the chain from its root to --frame is solved")
    parser.add_argument("--frame", metavar="NAME",
                        help="with --urdf: the tool frame (default: 'endpoint')")
    parser.add_argument("--lock", action="append", default=[], type=lock_item, metavar="JOINT=VALUE",
                        help="with --urdf: hold a joint (degrees for revolute, metres for prismatic); repeatable")
    parser.add_argument("--package-dir", action="append", default=[], metavar="DIR", dest="package_dirs",
                        help="with --urdf: a folder where package:// mesh paths are looked up; repeatable")
    parser.add_argument("--ignore-limits", action="store_true",
                        help="solve without the URDF's joint limits (respected by default)")


def lock_item(text: str) -> tuple[str, float]:
    """An argparse type: ``JOINT=VALUE`` (a joint name and a finite number)."""
    name, sep, value = text.partition("=")
    if not sep or not name.strip():
        raise argparse.ArgumentTypeError(f"{text[:60]!r} is not JOINT=VALUE")
    return name.strip(), finite_float(value.strip())


def links_from_args(args) -> LinkLengths | None:
    """The ``--links`` option [m] as :class:`~rrrr_pin.kinematics.dh.LinkLengths`, or None when not given."""
    if getattr(args, "links", None) is None:
        return None
    from ..kinematics.dh import LinkLengths

    return LinkLengths.from_sequence(args.links)


def limits_from_args(args) -> bool | None:
    """``--respect-limits`` -> True, ``--ignore-limits`` -> False, neither -> None (the robot's default)."""
    if getattr(args, "ignore_limits", False):
        if getattr(args, "respect_limits", False):
            raise UsageError("--respect-limits and --ignore-limits cannot be given together")
        return False
    return True if getattr(args, "respect_limits", False) else None


def _lock_si(urdf: str, locks) -> dict[str, float]:
    """``--lock`` values in SI: degrees -> radians for revolute joints, metres as they are for prismatic ones."""
    from ..robot.parse import build_model, read_urdf

    if not locks:
        return {}
    from pathlib import Path

    model = build_model(read_urdf(Path(urdf)), urdf)
    out = {}
    for name, value in locks:
        prismatic = model.existJointName(name) and model.joints[model.getJointId(name)].shortname().startswith(
            ("JointModelP", "JointModelPrismatic"))
        out[name] = value if prismatic else math.radians(value)
    return out


def robot_from_args(args):
    """Load the arm that ``--links`` / ``--urdf`` (``--frame``, ``--lock``, ``--package-dir``) name."""
    from ..errors import InvalidInput
    from ..robot.model import load
    from ..robot.urdf import DEFAULT_URDF

    links = links_from_args(args)
    urdf = getattr(args, "urdf", None)
    if urdf is None:
        for option, given in (("--frame", getattr(args, "frame", None)), ("--lock", getattr(args, "lock", None)),
                              ("--package-dir", getattr(args, "package_dirs", None))):
            if given and not (option == "--frame" and given == "endpoint"):
                raise InvalidInput(option, given, "applies to an arm given with --urdf")
    if links is not None or (urdf is None and not DEFAULT_URDF.is_file()):
        guarded_import("yourdfpy")  # the URDF is generated with yourdfpy
    if links is not None:
        return load(links=links)
    if urdf is None:
        return load()
    return load(urdf, frame=getattr(args, "frame", None), lock=_lock_si(urdf, getattr(args, "lock", [])),
                package_dirs=getattr(args, "package_dirs", []))


def robot_notes(robot) -> list[str]:
    """The lines the CLI says about a loaded arm: locked and held joints, drawn geometry (stderr)."""
    notes = []
    if robot.locked:
        notes.append("locked: " + ", ".join(f"{name}={value:g}" for name, value in robot.locked.items()))
    if robot.held:
        notes.append("held at neutral for the closed forms: " + ", ".join(robot.held))
    if robot.geometry_note:
        notes.append(robot.geometry_note)
    return notes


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


def _exit_now(_signum, _frame) -> None:
    try:
        sys.stderr.write("error: interrupted\n")
        sys.stderr.flush()
    finally:
        os._exit(EXIT_INTERRUPTED)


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
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, signal.default_int_handler if previous is None else previous)


def guarded_import(name: str):
    """Import module ``name`` under :func:`exit_at_once_on_sigint` (e.g. yourdfpy, which imports trimesh)."""
    if name in sys.modules:
        return sys.modules[name]
    with exit_at_once_on_sigint():
        return importlib.import_module(name)
