"""The ``rrrr-pin`` command line: one sub-command per module in this package.

Every failure the user can cause ends as one line ``error: ...`` on stderr and a
non-zero exit, never a traceback. Exit codes (``docs/ERRORS.md``): 0 ok, 1 not solved
(iteration cap, stall, joint limit, no solution on the asked branch), 2 bad input,
3 internal error, 130 interrupted. Set ``RRRR_PIN_DEBUG=1`` to see the traceback of an
internal error.
"""

from __future__ import annotations

import os
import sys
import warnings

import numpy as np

from ..errors import NoSolution, NotConverged, RrrrPinError
from . import _common
from ._common import EXIT_BAD_INPUT, EXIT_INTERNAL, EXIT_INTERRUPTED, EXIT_NOT_SOLVED

__all__ = ["main", "COMMANDS", "exit_code"]

COMMANDS = ("urdf", "solve", "view", "reproduce", "bench", "path")


def build_parser() -> _common.Parser:
    """The argument parser with every available sub-command registered."""
    import importlib

    parser = _common.Parser(prog="rrrr-pin", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_common.Parser)
    sub.required = True
    for name in COMMANDS:
        try:
            module = importlib.import_module(f"{__name__}.{name}_cmd")
        except ModuleNotFoundError as exc:
            if exc.name == f"{__name__}.{name}_cmd":
                continue  # that command is not built yet
            raise
        module.register(sub)
    return parser


def exit_code(exc: RrrrPinError) -> int:
    """The exit code of an rrrr-pin error: 1 when a valid input was not solved, else 2."""
    return EXIT_NOT_SOLVED if isinstance(exc, (NoSolution, NotConverged)) else EXIT_BAD_INPUT


def _os_message(exc: OSError) -> str:
    where = f" ({exc.filename})" if getattr(exc, "filename", None) else ""
    return f"{exc.strerror or type(exc).__name__}{where}"


JSON_FLAG_COMMANDS = ("solve", "path")
"""Sub-commands whose ``--json`` is a flag: every failure also prints ``{"error": ...}`` on stdout."""


def main(argv: list[str] | None = None) -> int:
    """Run the CLI with ``argv`` (default: ``sys.argv[1:]``) and return the exit code."""
    argv = sys.argv[1:] if argv is None else list(argv)
    wants_json = bool(argv) and argv[0] in JSON_FLAG_COMMANDS and "--json" in argv
    # Every answer is checked by FK and validated: numpy's overflow/invalid warnings for
    # absurd inputs (1e308) would only add lines to the one-line error contract.
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return _main(argv, wants_json)


def _json_error(wants_json: bool, kind: str, message: str) -> None:
    if wants_json:
        _common.print_json({"error": {"type": kind, "message": " ".join(str(message).split())}})


def _main(argv: list[str], wants_json: bool) -> int:
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        return int(args.func(args) or 0)
    except _common.UsageError as exc:
        _json_error(wants_json, "UsageError", str(exc))
        return _common.fail(str(exc), code=EXIT_BAD_INPUT)
    except RrrrPinError as exc:
        _json_error(wants_json, type(exc).__name__, str(exc))
        return _common.fail(str(exc), code=exit_code(exc))
    except KeyboardInterrupt:
        return _common.fail("interrupted", code=EXIT_INTERRUPTED)
    except BrokenPipeError:  # the reader went away (`rrrr-pin urdf | head`): not an error
        _silence_stdout()
        return 0
    except SystemExit as exc:  # --help (argparse's only exit left): keep its code in-process
        return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else EXIT_BAD_INPUT)
    except OSError as exc:  # the file system refused something the user asked for
        if os.environ.get("RRRR_PIN_DEBUG"):
            raise
        _json_error(wants_json, "OSError", _os_message(exc))
        return _common.fail(_os_message(exc), code=EXIT_BAD_INPUT)
    except Exception as exc:  # an internal error: still one line unless debugging
        if os.environ.get("RRRR_PIN_DEBUG"):
            raise
        _json_error(wants_json, "InternalError", f"{type(exc).__name__}: {exc}")
        return _common.fail(
            f"internal error: {type(exc).__name__}: {exc} (set RRRR_PIN_DEBUG=1 for the traceback)",
            code=EXIT_INTERNAL,
        )


def _silence_stdout() -> None:
    """Point stdout at /dev/null so that the interpreter's final flush does not complain."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError, AttributeError):  # no real stdout (captured in-process)
        pass


if __name__ == "__main__":
    sys.exit(main())
