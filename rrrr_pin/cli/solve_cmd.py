"""``rrrr-pin solve X Y Z`` and ``rrrr-pin solve --batch FILE``: IK on the command line.

Angles on the command line and in ``q_deg`` are degrees; positions are metres.
``--json`` prints one object per target with the fields ``method``, ``target``,
``q_deg``, ``q_rad``, ``iterations``, ``abs_err``, ``position_error``, ``converged``,
``status``, ``branch``, ``pitch_deg``, ``validated`` (and ``line`` in a batch), made by
:func:`rrrr_pin.ik.result.to_json` (a stable contract: fields are added, never renamed).
Exit 0 when every target is solved, 1 when one is not, 2 for bad input.
"""

from __future__ import annotations

import csv
import math
import sys

from ..errors import InvalidInput, RrrrPinError, shorten
from ..ik.result import IKResult, to_json
from ..methods import METHODS, solve, solve_all
from ..paper.tables import PAPER_GUESS_DEG
from .common import MAX_BATCH_ROWS, ascii_float, finite_float, positive_float, positive_int, print_json
from .robot_args import add_robot_options, limits_from_args, robot_from_args, robot_notes

__all__ = ["register", "run"]


def register(sub) -> None:
    """Add the ``solve`` sub-command."""
    parser = sub.add_parser("solve", help="solve the IK of a target position (x y z in metres)")
    parser.add_argument("xyz", nargs="*", type=finite_float, metavar="X Y Z", help="target position [m]")
    parser.add_argument("--batch", metavar="FILE",
                        help="CSV with header x,y,z (and optionally q1,q2,q3,q4 guesses in degrees); '-' = stdin")
    parser.add_argument("--method", choices=METHODS, default="newton", help="IK method (default: newton)")
    parser.add_argument("--guess", nargs=4, type=finite_float, metavar=("Q1", "Q2", "Q3", "Q4"),
                        help="initial guess in degrees (default: the paper's -30 0 -30 60; a URDF arm: "
                             "its neutral configuration inside the limits)")
    add_robot_options(parser)
    parser.add_argument("--tol", type=positive_float,
                        help="newton: position tolerance in metres (default 1e-10); "
                             "paper: step tolerance in degrees (default 1e-6)")
    parser.add_argument("--max-iter", type=positive_int,
                        help="iteration cap (paper: 100000; newton: 100 per attempt, with up to 4 restarts "
                             "from random seeds when an attempt stalls)")
    parser.add_argument("--respect-limits", action="store_true",
                        help="newton, closest, min-norm: keep to the URDF's joint limits (the default for a URDF "
                             "arm other than the paper's)")
    parser.add_argument("--json", action="store_true", help="print one JSON object per target")
    parser.set_defaults(func=run)


LIMITED = ("newton", "closest", "min-norm")
"""The methods that keep to joint limits (``--respect-limits`` / ``--ignore-limits``)."""


def _limits(args) -> bool | None:
    limits = limits_from_args(args)
    if limits is not None and args.method not in LIMITED:
        flag = "--respect-limits" if limits else "--ignore-limits"
        raise InvalidInput(flag, args.method, f"applies to --method {', '.join(LIMITED)} only")
    return limits


def _solve_one(robot, args, target, guess_deg) -> IKResult:
    return solve(robot, target, method=args.method, guess_deg=guess_deg, tol=args.tol, max_iter=args.max_iter,
                 respect_limits=_limits(args))


def result_json(result: IKResult, robot) -> dict:
    """The JSON object of one answer: :func:`~rrrr_pin.ik.result.to_json` and the robot's joints.

    Adds ``joint_names`` (the order of ``q_deg``/``q_rad``) and ``locked`` (joint -> value [rad or m]).
    """
    obj = to_json(result)
    obj["joint_names"] = list(robot.joint_names)
    obj["locked"] = dict(robot.locked)
    return obj


def _human(result: IKResult) -> str:
    q = " ".join(f"{v:10.4f}" for v in result.q_deg)
    lines = [
        f"method          {result.method}",
        f"target [m]      {' '.join(f'{v:g}' for v in result.target)}",
        f"q [deg]         {q}",
        f"|q| [deg]       {math.sqrt(sum(v * v for v in result.q_deg)):.2f}",
        f"converged       {result.converged} ({result.status.value})",
        f"position error  {result.position_error:.3e} m",
    ]
    if result.iterations is not None:
        lines.append(f"iterations      {result.iterations}")
    if result.abs_err is not None:
        lines.append(f"abs_err         {result.abs_err:.4e} deg (last step norm)")
    if result.branch is not None:
        lines.append(f"branch          shoulder {result.branch.shoulder}, elbow {result.branch.elbow}; "
                     f"pitch {math.degrees(result.pitch):.4f} deg")
        lines.append(f"validated       {result.validated} (closed-form family at that branch and pitch)")
    return "\n".join(lines)


def _report(result: IKResult, args, robot) -> int:
    if args.json:
        print_json(result_json(result, robot))
    else:
        print(_human(result))
    ok = result.converged and result.validated is not False
    if not ok:  # with --json too (as in a batch): the JSON object above says why, this line says that
        print(f"error: {result.method} did not solve the target ({result.status.value}, "
              f"position error {result.position_error:.3e} m)", file=sys.stderr)
    return 0 if ok else 1


def run(args) -> int:
    """Solve one target or a batch; the exit code is the contract above."""
    _limits(args)
    if args.batch is not None:
        if args.xyz:
            raise InvalidInput("targets", args.xyz, "cannot be given together with --batch")
        return _run_batch(args)
    if len(args.xyz) != 3:
        raise InvalidInput("target", args.xyz, f"must be 3 numbers X Y Z in metres, got {len(args.xyz)}")
    robot = robot_from_args(args)
    for note in robot_notes(robot):
        print(f"note: {note}", file=sys.stderr)
    result = _solve_one(robot, args, args.xyz, args.guess)  # errors: main() prints them (and the JSON object)
    return _report(result, args, robot)


MAX_ROW = 131_072
"""Characters in one CSV row above which the row is refused (the csv module's own field limit)."""


def _cell(text: str) -> float:
    """One CSV cell as a finite ASCII number; ValueError with the cell shortened to ~40 characters."""
    try:
        value = ascii_float(text)
    except ValueError:
        raise ValueError(f"{shorten(text)!r} is not a number") from None
    if not math.isfinite(value):
        raise ValueError(f"{shorten(text)!r} is not a finite number")
    return value


def _records(text: str):
    """Yield (line where the record starts, record text or None, problem or None) of CSV ``text``.

    A record is one physical line, or several when a quoted field holds a newline (an odd
    number of quote characters so far). A record that is still open at the end of the text
    is an unterminated quote: it is reported once, with the line where it starts, instead
    of silently swallowing every following row. A record longer than MAX_ROW characters is
    reported without being parsed.
    """
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()  # the final newline ends the last row; it does not start another
    i = 0
    while i < len(lines):
        start = i + 1
        parts = [lines[i]]
        quotes = lines[i].count('"')
        i += 1
        while quotes % 2 and i < len(lines):
            parts.append(lines[i])
            quotes += lines[i].count('"')
            i += 1
        if quotes % 2:
            yield start, None, f"unterminated quote starting at line {start} (it runs to the end of the file)"
            return
        record = "\n".join(part[:-1] if part.endswith("\r") else part for part in parts)
        if len(record) > MAX_ROW:
            yield start, None, f"the row is longer than {MAX_ROW} characters ({len(record)})"
            continue
        yield start, record, None


def read_batch(handle, source: str):
    """Yield (line number, target, guess_deg or None, error) for each data row of a batch CSV.

    ``handle`` is a text stream (or a str). The line number is where the row starts. A
    byte-order mark is dropped (files and stdin alike). A last row without a final newline
    is read like any other: with the wrong number of fields it is refused; a number cut
    short that is still a number (``2.`` of ``2.5``) cannot be told from a complete one.
    """
    text = handle if isinstance(handle, str) else handle.read()
    if text.startswith("\ufeff"):
        text = text[1:]
    header = None
    for line, record, problem in _records(text):
        if header is None:
            if problem is not None:
                raise InvalidInput("batch file", source, f"has an unreadable header: {problem}")
            if not record.strip():
                continue
            header = next(csv.reader([record]), [])
            names = [h.strip().lower() for h in header]
            if names[:3] != ["x", "y", "z"] or names[3:] not in ([], ["q1", "q2", "q3", "q4"]):
                raise InvalidInput("batch file", source,
                                   f"must start with the header x,y,z[,q1,q2,q3,q4], got {shorten(header)}")
            width = len(names)
            continue
        if problem is not None:
            yield line, None, None, f"line {line}: {problem}"
            continue
        try:
            row = next(csv.reader([record]), [])
        except csv.Error as exc:
            yield line, None, None, f"line {line}: not a CSV row ({exc})"
            continue
        if not row or all(not cell.strip() for cell in row):
            continue
        if len(row) != width:
            yield line, None, None, f"line {line}: expected {width} values, got {len(row)}"
            continue
        try:
            values = [_cell(cell.strip()) for cell in row]
        except ValueError as exc:
            yield line, None, None, f"line {line}: {exc}"
            continue
        yield line, values[:3], (values[3:] or None), None
    if header is None:
        raise InvalidInput("batch file", source, "is empty (it needs a header x,y,z)")


def _batch_text(name: str) -> str:
    """The batch CSV's text: the file ``name`` or stdin (``-``), decoded the same way (UTF-8, BOM or not)."""
    source = "<stdin>" if name == "-" else name
    try:
        if name == "-":
            raw = sys.stdin.buffer.read() if hasattr(sys.stdin, "buffer") else sys.stdin.read()
        else:
            with open(name, "rb") as handle:
                raw = handle.read()
    except OSError as exc:
        raise InvalidInput("batch file", source, f"cannot be read ({exc.strerror})") from None
    if isinstance(raw, str):  # a text stdin without a byte buffer (captured in tests)
        return raw
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InvalidInput("batch file", source, f"is not UTF-8 text (byte 0x{raw[exc.start]:02x} at offset "
                           f"{exc.start})") from None


def _run_batch(args) -> int:
    robot = robot_from_args(args)
    for note in robot_notes(robot):
        print(f"note: {note}", file=sys.stderr)
    default_guess = None if args.guess is None else args.guess
    source = "<stdin>" if args.batch == "-" else args.batch
    rows = []
    for row in read_batch(_batch_text(args.batch), source):  # counted while read: refused past the cap
        if len(rows) == MAX_BATCH_ROWS:
            raise InvalidInput("batch file", source, f"has more than {MAX_BATCH_ROWS:,} data rows (the cap); "
                               "split it into several files")
        rows.append(row)
    if not rows:
        raise InvalidInput("batch file", source, "has a header but no rows")
    good = [row for row in rows if row[3] is None]
    solved = iter(solve_all(
        robot, [row[1] for row in good], method=args.method,
        guesses_deg=None if default_guess is None and all(row[2] is None for row in good) else [
            row[2] or default_guess or list(PAPER_GUESS_DEG) for row in good],
        tol=args.tol, max_iter=args.max_iter, respect_limits=_limits(args),
    ) if good else [])
    failures = 0
    for line, _, _, problem in rows:
        if problem is None:
            result = next(solved)
            if not isinstance(result, RrrrPinError):
                failures += not _emit(result, args, line, robot)
                continue
            problem, kind = f"line {line}: {result}", type(result).__name__
        else:
            kind = "InvalidInput"
        failures += 1
        if args.json:
            print_json({"error": {"type": kind, "message": problem}, "line": line})
        print(f"error: {problem}", file=sys.stderr)
    return 0 if failures == 0 else 1


def _emit(result: IKResult, args, line: int, robot) -> bool:
    ok = result.converged and result.validated is not False
    if args.json:
        obj = result_json(result, robot)
        obj["line"] = line
        print_json(obj)
    else:
        q = " ".join(f"{v:.6f}" for v in result.q_deg)
        print(f"{line}: {' '.join(f'{v:g}' for v in result.target)} -> {q} deg "
              f"({'ok' if ok else result.status.value}, err {result.position_error:.1e} m)")
    if not ok:
        print(f"error: line {line}: {result.method} did not solve the target ({result.status.value})",
              file=sys.stderr)
    return ok
