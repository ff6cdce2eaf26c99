"""The ``rrrr-pin`` command line: one sub-command per module in this package.

Every failure the user can cause ends as one line ``error: ...`` on stderr and a
non-zero exit (2 for bad input, 1 for a solve that did not succeed), never a traceback.
Set ``RRRR_PIN_DEBUG=1`` to see the traceback of an internal error.
"""

from __future__ import annotations

import os
import sys

from ..errors import RrrrPinError
from . import _common

__all__ = ["main", "COMMANDS"]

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


def main(argv: list[str] | None = None) -> int:
    """Run the CLI with ``argv`` (default: ``sys.argv[1:]``) and return the exit code."""
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        return int(args.func(args) or 0)
    except _common.UsageError as exc:
        return _common.fail(str(exc), code=2)
    except RrrrPinError as exc:
        return _common.fail(str(exc), code=2)
    except KeyboardInterrupt:
        return _common.fail("interrupted", code=130)
    except BrokenPipeError:
        return 0
    except Exception as exc:  # an internal error: still one line unless debugging
        if os.environ.get("RRRR_PIN_DEBUG"):
            raise
        return _common.fail(f"internal error: {type(exc).__name__}: {exc} (set RRRR_PIN_DEBUG=1 for the traceback)", code=3)


if __name__ == "__main__":
    sys.exit(main())
