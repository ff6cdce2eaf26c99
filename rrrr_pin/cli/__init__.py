"""The ``rrrr-pin`` command line: one sub-command per module in this package.

Every failure the user can cause ends as one line ``error: ...`` on stderr and a
non-zero exit, never a traceback. Exit codes (``docs/ERRORS.md``): 0 ok, 1 not solved
(iteration cap, stall, joint limit, no solution on the asked branch), 2 bad input (also a
standard output that cannot be written), 3 internal error, 130 interrupted, 143 / 129
stopped by SIGTERM / SIGHUP (what was being written is removed). Set ``RRRR_PIN_DEBUG=1`` to see the traceback of an
internal error.

Importing this package and :func:`build_parser` are cheap: the standard library here and in
the sub-command modules, whose heavy imports (numpy, Pinocchio, meshcat, matplotlib,
yourdfpy) happen inside their ``run``. So ``--version``, ``--help`` (of every command) and a
command line the parser refuses import neither numpy nor Pinocchio; a command that runs imports
them (:data:`HEAVY_IMPORTS`) after its command line was parsed. :func:`main` catches Ctrl-C from
its first line on.
"""

from __future__ import annotations

import sys

__all__ = ["main", "build_parser", "COMMANDS", "exit_code"]

COMMANDS = ("urdf", "solve", "fk", "view", "reproduce", "bench", "path")
DESCRIPTION = ("Position inverse kinematics of 4-DOF RRRR arms on Pinocchio: the paper's arm or any URDF arm. "
               "Angles on the command line are degrees, lengths metres.")
"""What ``rrrr-pin --help`` says first (plain text: argparse prints it as it is)."""
EXIT_INTERRUPTED = 130
"""Exit code of Ctrl-C (SIGINT), as :data:`rrrr_pin.cli.common.EXIT_INTERRUPTED` (here without importing it)."""


def build_parser():
    """The argument parser (an ``argparse.ArgumentParser``) with every available sub-command registered."""
    import importlib

    from .. import __version__
    from . import common

    parser = common.Parser(prog="rrrr-pin", description=DESCRIPTION)
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}",
                        help="print the version (rrrr-pin X.Y.Z) and exit")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=common.Parser)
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


def exit_code(exc) -> int:
    """The exit code of an rrrr-pin error: 1 when a valid input was not solved, else 2.

    ``exc`` is a :class:`~rrrr_pin.errors.RrrrPinError`.
    """
    from ..errors import NoSolution, NotConverged
    from .common import EXIT_BAD_INPUT, EXIT_NOT_SOLVED

    return EXIT_NOT_SOLVED if isinstance(exc, (NoSolution, NotConverged)) else EXIT_BAD_INPUT


def _os_message(exc: OSError) -> str:
    where = f" ({exc.filename})" if getattr(exc, "filename", None) else ""
    return f"{exc.strerror or type(exc).__name__}{where}"


JSON_FLAG_COMMANDS = ("solve", "path")
"""Sub-commands whose ``--json`` is a flag: every failure also prints ``{"error": ...}`` on stdout."""


def main(argv: list[str] | None = None) -> int:
    """Run the CLI with ``argv`` (default: ``sys.argv[1:]``) and return the exit code.

    Ctrl-C at any moment (also during the imports) gives exit 130 and the one line
    ``error: interrupted``.
    """
    from .common import Terminated, raise_on_termination

    if sys.stderr is None:  # started with stderr closed (`2>&-`): its lines go nowhere, not to stdout
        import os

        sys.stderr = open(os.devnull, "w")  # noqa: SIM115 - for the life of the process
    try:
        with raise_on_termination():
            if argv is None:  # the program itself (not a call from Python): see _quiet_exit
                import atexit

                atexit.register(_quiet_exit)
            argv = sys.argv[1:] if argv is None else list(argv)
            wants_json = bool(argv) and argv[0] in JSON_FLAG_COMMANDS and "--json" in argv
            return _main(argv, wants_json)
    except KeyboardInterrupt:  # one that arrived outside _main's own handlers (e.g. in its imports)
        print("error: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except Terminated as exc:
        print(f"error: terminated ({exc.name})", file=sys.stderr)
        return exc.exit_code


def _quiet_exit() -> None:
    """Ignore Ctrl-C while the interpreter tears down (after the work is done and printed).

    That takes 0.05-0.2 s (Pinocchio, numpy), and CPython restores the default SIGINT
    action there, so a Ctrl-C would kill the finished process by signal, without a word.
    """
    import signal

    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    except (ValueError, OSError):  # not the main thread, or no signals here
        pass


def _json_error(wants_json: bool, kind: str, message: str) -> None:
    from . import common

    if wants_json:
        common.print_json({"error": {"type": kind, "message": " ".join(str(message).split())}})
        sys.stdout.flush()


def _overview(parser) -> str:
    """The usage line, the commands with their one-line help, and where to read more (for a bare ``rrrr-pin``)."""
    import argparse

    commands = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    rows = [(choice.dest, choice.help or "") for choice in commands._choices_actions]
    width = max(len(name) for name, _ in rows)
    lines = [parser.format_usage().rstrip(), "", "commands:"]
    lines += [f"  {name:<{width}}  {text}" for name, text in rows]
    lines += ["", "Run 'rrrr-pin COMMAND --help' for a command's options, 'rrrr-pin --help' for this list."]
    return "\n".join(lines)


HEAVY_IMPORTS = {
    None: ("pinocchio", "rrrr_pin.methods"),
    "path": ("pinocchio", "rrrr_pin.methods", "rrrr_pin.path"),
    "reproduce": ("pinocchio", "rrrr_pin.methods", "rrrr_pin.paper.report"),
}
"""Modules a command imports before it runs (under :func:`~rrrr_pin.cli.common.exit_at_once_on_sigint`).

A Ctrl-C inside them may be swallowed or turned into another error (numpy's C extension reports
it as an ImportError), so they are imported where it ends the process at once with 130.
"""


def _run(argv: list[str]) -> int:
    import importlib
    import warnings

    from . import common
    from .common import exit_at_once_on_sigint

    # The parser is standard library only: --version, --help and usage errors never import numpy.
    parser = build_parser()
    if not argv:  # a bare `rrrr-pin`: the usage and one line per command on stdout, then the one error line
        print(_overview(parser))
        raise common.UsageError("rrrr-pin: a COMMAND is required (the commands are listed above)")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        args = parser.parse_args(argv)
    # A Ctrl-C inside the heavy imports may be swallowed or turned into another error: exit at once
    # there instead (HEAVY_IMPORTS). Nothing has been written yet, so nothing is left half-done.
    with exit_at_once_on_sigint():
        import numpy as np

        for module in HEAVY_IMPORTS.get(args.command, HEAVY_IMPORTS[None]):
            importlib.import_module(module)
    # Every answer is checked by FK and validated: numpy's overflow/invalid warnings for
    # absurd inputs (1e308) would only add lines to the one-line error contract.
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        code = int(args.func(args) or 0)
    sys.stdout.flush()  # a stdout that cannot be written fails here, inside the error handling
    return code


def _main(argv: list[str], wants_json: bool) -> int:
    from . import common
    from .common import EXIT_BAD_INPUT

    guard = common.GuardedStdout(sys.stdout)
    sys.stdout = guard
    try:
        return _handled(argv, wants_json)
    except common.StdoutUnwritable as exc:  # also while printing the JSON error object: no second try
        _silence_stdout()
        return common.fail(str(exc) + getattr(exc, "after", ""), code=EXIT_BAD_INPUT)
    finally:
        if sys.stdout is guard:
            sys.stdout = guard.inner


def _failed(wants_json: bool, kind: str, message: str, code: int) -> int:
    """The JSON error object (with --json) and the ``error:`` line of a failure; returns ``code``."""
    from . import common

    try:
        _json_error(wants_json, kind, message)
    except common.StdoutUnwritable as exc:
        exc.after = f"; the error was: {message}"
        raise
    return common.fail(message, code=code)


def _handled(argv: list[str], wants_json: bool) -> int:
    import os

    from ..errors import RrrrPinError
    from . import common
    from .common import EXIT_BAD_INPUT, EXIT_INTERNAL

    try:
        return _run(argv)
    except common.StdoutUnwritable:
        raise
    except common.UsageError as exc:
        return _failed(wants_json, "UsageError", str(exc), EXIT_BAD_INPUT)
    except RrrrPinError as exc:
        return _failed(wants_json, type(exc).__name__, str(exc), exit_code(exc))
    except KeyboardInterrupt:
        return common.fail("interrupted", code=EXIT_INTERRUPTED)
    except common.Terminated as exc:
        return common.fail(f"terminated ({exc.name})", code=exc.exit_code)
    except BrokenPipeError:  # the reader went away (`rrrr-pin urdf | head`): not an error
        _silence_stdout()
        return 0
    except SystemExit as exc:  # --help (argparse's only exit left): keep its code in-process
        return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else EXIT_BAD_INPUT)
    except OSError as exc:  # the file system refused something the user asked for
        if os.environ.get("RRRR_PIN_DEBUG"):
            raise
        return _failed(wants_json, "OSError", _os_message(exc), EXIT_BAD_INPUT)
    except Exception as exc:  # an internal error: still one line unless debugging
        if os.environ.get("RRRR_PIN_DEBUG"):
            raise
        if wants_json:
            try:
                _json_error(wants_json, "InternalError", f"{type(exc).__name__}: {exc}")
            except common.StdoutUnwritable as unwritable:
                unwritable.after = f"; the error was: internal error: {type(exc).__name__}: {exc}"
                raise
        return common.fail(
            f"internal error: {type(exc).__name__}: {exc} (set RRRR_PIN_DEBUG=1 for the traceback)",
            code=EXIT_INTERNAL,
        )


def _silence_stdout() -> None:
    """Point stdout at /dev/null so that the interpreter's final flush does not complain."""
    import os

    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError, AttributeError):  # no real stdout (captured in-process)
        pass


if __name__ == "__main__":
    sys.exit(main())
