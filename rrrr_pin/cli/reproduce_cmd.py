"""``rrrr-pin reproduce [--out DIR]``: the paper's Tables 2 and 3 beside ours, its errors, figures.

Prints the tables (the paper's printed value, ours at the same precision, and a verdict per
cell), the corrected Newton, the true least-norm solutions, the iteration-count prediction,
the normalizer's effect and the geometric branch's coverage; writes the figures (PNG) into
``--out`` (default ``reproduction/``), optionally the results as JSON (``--json FILE``) and
the tables as Markdown (``--markdown FILE``; into an existing file only between its
:data:`rrrr_pin.paper.report.MARKERS` lines, so a hand-written report keeps its prose; an
existing file without exactly one of each is refused, untouched), all atomically and together:
a failure writing one of them (a full disk) leaves none of the new ones.
Angles in degrees, positions in metres, runtimes in ms on this machine. Progress goes to stderr.
"""

from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path

from ..errors import InvalidInput
from ..io import check_output_path, resolve_output, write_all_atomic
from .common import MAX_SAMPLES, output_file, positive_int, same_file, seed_int, whole_number

__all__ = ["register", "run", "DEFAULT_OUT"]

DEFAULT_OUT = "reproduction"
MAX_MARKDOWN_BYTES = 16 << 20
"""Bytes of an existing ``--markdown`` file above which it is refused, before it is read (16 MiB)."""
MARKERS = ("<!-- reproduce:begin -->", "<!-- reproduce:end -->")
""":data:`rrrr_pin.paper.report.MARKERS`, spelled here so that the parser needs no numpy (a test holds them equal)."""


def register(sub) -> None:
    """Add the ``reproduce`` sub-command."""
    parser = sub.add_parser(
        "reproduce", help="reproduce the paper's Tables 2-3, show what it got wrong, draw figures"
    )
    parser.add_argument(
        "--out",
        type=output_file,
        default=DEFAULT_OUT,
        metavar="DIR",
        help=f"folder for the PNG figures, created if missing (default: {DEFAULT_OUT}/)",
    )
    parser.add_argument("--json", metavar="FILE", type=output_file, help="also write the computed results as JSON here")
    parser.add_argument("--markdown", metavar="FILE", type=output_file,
                        help="also write the printed tables as Markdown here (into an existing file only between "
                             f"its lines {MARKERS[0]} and {MARKERS[1]}, which it must hold once each)")
    parser.add_argument(
        "--repeats",
        type=positive_int,
        default=5,
        help="timing repeats per case; the median is reported (default 5)",
    )
    parser.add_argument(
        "--samples",
        type=whole_number(1, meaning="workspace samples", maximum=MAX_SAMPLES),
        default=200_000,
        help=f"uniform workspace samples for the geometric coverage (1..{MAX_SAMPLES:,}, default 200000)",
    )
    parser.add_argument("--seed", type=seed_int, default=0, help="seed of the coverage sample (default 0)")
    parser.set_defaults(func=run)


def _existing_markdown(name: str) -> str | None:
    """The text of the ``--markdown`` file if it exists (checked: its markers can be spliced), else None.

    A file that is absent (or not a regular file, e.g. ``/dev/stdout``) is written whole.
    Raises :class:`InvalidInput` naming the file for one that cannot be read, is not
    UTF-8, or whose marker lines do not say where the generated region is.
    """
    from ..paper.report import splice_markdown

    path = Path(name)
    if not path.is_file():
        return None
    try:
        if path.stat().st_size > MAX_MARKDOWN_BYTES:  # before anything is read
            raise InvalidInput("markdown file", name, f"is over the cap of {MAX_MARKDOWN_BYTES:,} bytes; "
                               "refusing to read and overwrite it")
        with open(path, "rb") as handle:
            data = handle.read(MAX_MARKDOWN_BYTES + 1)
        if len(data) > MAX_MARKDOWN_BYTES:  # it grew meanwhile
            raise InvalidInput("markdown file", name, f"is over the cap of {MAX_MARKDOWN_BYTES:,} bytes; "
                               "refusing to read and overwrite it")
        text = data.decode("utf-8")
    except OSError as exc:
        why = f"cannot be read ({exc.strerror}); refusing to overwrite it"
        raise InvalidInput("markdown file", name, why) from None
    except UnicodeDecodeError:
        raise InvalidInput("markdown file", name, "is not UTF-8 text; refusing to overwrite it") from None
    splice_markdown(text, "", source=name)  # raises unless both markers are there once, in order
    return text


def _out_dir(text: str) -> Path:
    path = Path(text)
    if path.exists() and not path.is_dir():
        raise InvalidInput("output folder", text, "is a file, not a folder")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InvalidInput("output folder", text, f"cannot be created ({exc.strerror})") from None
    return path


def run(args) -> int:
    """Compute, print, and write the figures (and the JSON / Markdown when asked)."""
    from ..paper.figures import FIGURES, configurations_png, convergence_png, workspace_png
    from ..paper.report import render_markdown, render_text, reproduction_object, sections, splice_markdown
    from ..paper.reproduce import reproduce
    from ..robot.model import load
    from .progress import Progress, wanted

    if args.json and args.markdown and same_file(args.json, args.markdown):
        raise InvalidInput("--markdown", args.markdown, f"is the same file as --json ({args.json}); "
                           "give two different files")
    folder = Path(args.out).resolve()
    for option in ("json", "markdown"):  # checked before the folder is made: a failure leaves nothing
        target = getattr(args, option)
        if target and not Path(target).resolve().parent.is_relative_to(folder):
            check_output_path(target)
    if args.markdown:
        _existing_markdown(args.markdown)
    out = _out_dir(args.out)
    for option in ("json", "markdown"):  # those inside the new folder, now that it exists
        if getattr(args, option):
            check_output_path(getattr(args, option))
    start = time.perf_counter()
    bar = Progress("reproducing", enabled=wanted()).__enter__()  # a terminal: a spinner; else the stage lines

    def progress(text: str) -> None:
        if bar.enabled:
            bar.describe(text)
        else:
            print(f"[{time.perf_counter() - start:5.1f} s] {text}", file=sys.stderr, flush=True)

    try:
        rep = reproduce(load(), repeats=args.repeats, samples=args.samples, seed=args.seed, progress=progress)
        progress("drawing the figures")
        makers = (convergence_png, configurations_png, workspace_png)
        figures = {name: (resolve_output(out / name), make(rep)) for name, make in zip(FIGURES, makers, strict=True)}
    finally:
        bar.__exit__(None, None, None)
    written = {name: path for name, (path, _) in figures.items()}
    secs = sections(rep)
    outputs = [(path, data) for path, data in figures.values()]
    if args.json:
        outputs.append((args.json, json.dumps(reproduction_object(rep), indent=1, allow_nan=False) + "\n"))
    if args.markdown:
        base = Path(args.markdown).resolve().parent
        links = {
            name: Path(os.path.relpath(path.resolve(), base)).as_posix() for name, path in written.items()
        }
        generated = render_markdown(secs, links)
        old = _existing_markdown(args.markdown)  # read again: it may have been edited meanwhile
        outputs.append((args.markdown, generated if old is None else splice_markdown(old, generated,
                                                                                     source=args.markdown)))
    write_all_atomic(outputs)  # the figures, the JSON and the Markdown: all of them or none
    print(render_text(secs), end="")
    print("\nFigures:\n" + "\n".join(f"  {path}" for path in written.values()))
    progress("done")
    return 0
