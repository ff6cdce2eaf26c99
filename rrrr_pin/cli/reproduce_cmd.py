"""``rrrr-pin reproduce [--out DIR]``: the paper's Tables 2 and 3 beside ours, its errors, figures.

Prints the tables (the paper's printed value, ours at the same precision, and a verdict per
cell), the corrected Newton, the true least-norm solutions, the iteration-count prediction,
the normalizer's effect and the geometric branch's coverage; writes the figures (PNG) into
``--out`` (default ``reproduction/``), optionally the results as JSON (``--json FILE``) and
the tables as Markdown (``--markdown FILE``; into an existing file only between its
:data:`MARKERS` lines, so a hand-written report keeps its prose), each atomically.
Angles in degrees, positions in metres, runtimes in ms on this machine. Progress goes to stderr.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

from ..errors import InvalidInput
from ..io import check_output_path, write_atomic
from ..paper.newton import predicted_iterations
from ..paper.reproduce import EARLY_ITERATION, LATE_ITERATION, reproduce
from ..paper.tables import TABLE2_MEAN_ITERATIONS, TABLE2_MEAN_RUNTIME_MS, TABLE3_MEAN_RUNTIME_MS
from ._common import output_file, positive_int, seed_int

__all__ = ["register", "run", "sections", "reproduction_object", "DEFAULT_OUT"]

DEFAULT_OUT = "reproduction"
MARKERS = ("<!-- reproduce:begin -->", "<!-- reproduce:end -->")
"""A ``--markdown`` file holding these lines gets only the text between them replaced."""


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
                        help="also write the printed tables as Markdown here (only between the lines "
                             f"{MARKERS[0]} and {MARKERS[1]} if the file has them)")
    parser.add_argument(
        "--repeats",
        type=positive_int,
        default=5,
        help="timing repeats per case; the median is reported (default 5)",
    )
    parser.add_argument(
        "--samples",
        type=positive_int,
        default=200_000,
        help="uniform workspace samples for the geometric coverage (default 200000)",
    )
    parser.add_argument("--seed", type=seed_int, default=0, help="seed of the coverage sample (default 0)")
    parser.set_defaults(func=run)


def _vec(values, digits: int = 4) -> str:
    return "[" + ", ".join(f"{float(v):.{digits}f}" for v in values) + "]"


def _norm_deg(q_rad) -> float:
    return math.degrees(float(np.linalg.norm(q_rad)))


Section = tuple[str, list[str], list[str], list[list[str]]]
"""(title, note lines, header, rows) of one part of the report."""


def _checked_rows(label: str, case, digits: int) -> list[list[str]]:
    rows = []
    for check in case.checks:
        unit = "" if check.quantity == "iterations" else " [deg]"
        rows.append([label, check.quantity + unit, check.paper, check.ours, "yes" if check.matches else "NO"])
        label = ""
    rows.append(["", "runtime [ms]", f"{case.row.runtime_ms:.3f} (paper's PC)",
                 f"{case.runtime_ms:.{digits}f} (this machine)", "-"])
    return rows


def _table2(rep) -> Section:
    rows = [r for c in rep.newton for r in _checked_rows(f"{c.row.test} / {c.row.simulation}", c, 3)]
    mean_it = np.mean([c.paper.iterations for c in rep.newton])
    same = "yes" if math.floor(mean_it + 0.5) == TABLE2_MEAN_ITERATIONS else "NO"
    rows.append(["mean", "iterations", str(TABLE2_MEAN_ITERATIONS), f"{mean_it:.1f}", same])
    mean_ms = np.mean([c.runtime_ms for c in rep.newton])
    rows.append(["", "runtime [ms]", f"{TABLE2_MEAN_RUNTIME_MS:.3f}", f"{mean_ms:.3f}", "-"])
    notes = ["'paper' = printed value, 'ours' = ours at the printed precision; abs_err = the last step"
             " norm [deg], printed to 4 decimals in the Output blocks"]
    return ("Table 2: the paper's Newton (InvKin_Newton.m) on Pinocchio", notes,
            ["test / sim", "quantity", "paper", "ours", "match"], rows)


def _table3(rep) -> Section:
    rows = [r for c in rep.geometric for r in _checked_rows(str(c.row.test), c, 4)]
    mean_ms = np.mean([c.runtime_ms for c in rep.geometric])
    rows.append(["mean", "runtime [ms]", f"{TABLE3_MEAN_RUNTIME_MS:.3f}", f"{mean_ms:.4f}", "-"])
    notes = ["Test 4's q4 is printed -63.3287 in Table 3; its Output block and the geometry say +63.3287"]
    return ("Table 3: the paper's geometric solution (InvKin_Geometric.m)", notes,
            ["test", "quantity", "paper", "ours", "match"], rows)


def _corrected(rep) -> Section:
    rows = []
    for c in rep.newton:
        fixed = c.corrected
        rows.append([c.name, str(c.paper.iterations), str(fixed.iterations),
                     f"{c.paper.iterations / max(fixed.iterations, 1):.0f}x", f"{c.runtime_ms:.3f}",
                     f"{c.corrected_runtime_ms:.3f}", f"{c.paper.position_error:.1e}",
                     f"{fixed.position_error:.1e}", _vec(np.degrees(fixed.q), 3), f"{_norm_deg(fixed.q):.2f}",
                     fixed.status + (f" after {fixed.restarts} restart(s)" if fixed.restarts else "")])
    paper_mean = np.mean([c.paper.iterations for c in rep.newton])
    fixed_mean = np.mean([c.corrected.iterations for c in rep.newton])
    notes = [f"iterations: paper mean {paper_mean:.1f} (printed {TABLE2_MEAN_ITERATIONS}), corrected mean"
             f" {fixed_mean:.1f}; |e| = |FK(q) - P| [m]; runtimes are this machine's medians"]
    header = ["case", "paper it.", "ours it.", "ratio", "paper [ms]", "ours [ms]", "paper |e| [m]",
              "ours |e| [m]", "ours q [deg]", "ours norm [deg]", "status"]
    title = "The corrected Newton (rrrr_pin.newton: radians, LM step) from the same guesses"
    return (title, notes, header, rows)


def _closest(rep) -> Section:
    rows = [[c.name, _vec(c.row.guess_deg, 0), f"{c.row.norm:.2f}", _vec(np.degrees(c.closest.q), 3),
             f"{_norm_deg(c.closest.q):.2f}", str(c.closest.branch), f"{math.degrees(c.closest.pitch):.2f}",
             f"{math.degrees(c.closest.distance):.2f}"] for c in rep.newton]
    notes = ["the family member nearest the guess; distance = ||wrap(q - guess)|| [deg]"]
    header = ["case", "guess [deg]", "paper norm [deg]", "closest q [deg]", "norm [deg]", "branch",
              "pitch [deg]", "distance [deg]"]
    return ("The solution closest to each guess (rrrr_pin.family.closest)", notes, header, rows)


def _least_norm(rep) -> Section:
    rows = [[f"P{i} = {_vec(m.target, 1)}", f"{m.paper_claim_deg:.2f}",
             ", ".join(f"{v:.2f}" for v in m.paper_norms_deg), f"{m.geometric_norm_deg:.2f}",
             f"{m.true_norm_deg:.2f}", _vec(np.degrees(m.true.q), 3), str(m.true.branch)]
            for i, m in enumerate(rep.least_norm, 1)]
    notes = ["true least = min ||q|| over the whole solution family (rrrr_pin.family.min_norm),"
             " angles wrapped to (-180, 180] deg"]
    header = ["target [m]", "paper's least [deg]", "Table 2 norms [deg]", "geometric [deg]",
              "true least [deg]", "true least q [deg]", "branch"]
    title = "'Least norm': the paper's claim (its Simulation 2 rows) vs the true minimum"
    return (title, notes, header, rows)


def _slow(rep) -> Section:
    rows = [[c.name, str(c.paper.iterations), f"{c.predicted_early:.0f}", f"{c.predicted_late:.0f}",
             f"{np.linalg.norm(c.paper.iterates_deg[1] - c.paper.iterates_deg[0]):.4g}"] for c in rep.newton]
    notes = ["each iteration shrinks the step by about (1 - pi/180); predicted = k + 1 + ln(1e-6 / step_k)"
             f" / ln(1 - pi/180) from the step step_k [deg] at k = {EARLY_ITERATION} or {LATE_ITERATION};"
             f" a 1 deg step needs {predicted_iterations(1.0):.0f} iterations"]
    header = ["case", "observed it.", f"predicted (k = {EARLY_ITERATION})",
              f"predicted (k = {LATE_ITERATION})", "first step [deg]"]
    return ("Why the paper's iteration is slow: a Newton step damped by pi/180", notes, header, rows)


def _normalizer(rep) -> Section:
    rows = []
    for c in rep.newton:
        bare = c.without_normalizer
        if not c.paper.normalizer_iterations and tuple(c.row.guess_deg) != (0.0, 0.0, 0.0, 0.0):
            continue
        rows.append([c.name, ", ".join(map(str, c.paper.normalizer_iterations)) or "never",
                     f"{c.paper.iterations} -> {_vec(c.paper.q_deg)}",
                     f"{bare.iterations} -> {_vec(bare.q_deg)}",
                     f"{np.linalg.norm(bare.q_deg):.2f}", f"{bare.position_error:.1e}"])
    others = [c.name for c in rep.newton if not c.paper.normalizer_iterations]
    notes = [f"with it (as printed) vs without it (normalizer=False); it never fires in {', '.join(others)}"]
    header = ["case", "fires at iteration", "with: it. -> q [deg]", "without: it. -> q [deg]",
              "without: norm [deg]", "without: |e| [m]"]
    return ("The /360 normalizer on the [0,0,0,0] rows", notes, header, rows)


def _coverage(rep) -> Section:
    cov = rep.coverage
    notes = [f"{cov.samples} uniform reachable targets (seed {cov.seed}); a reachable target it cannot solve:"
             f" {_vec(cov.example)} m, {cov.example_distance:.4f} m from the shoulder (reach"
             f" {rep.links.reach:g} m): {cov.example_reason}"]
    return (f"Geometric branch coverage: {100 * cov.share:.2f}% of the workspace volume", notes, [], [])


def sections(rep) -> list[Section]:
    """Build the report's sections, shared by the text and the Markdown output."""
    matched, total = sum(c.matches for c in rep.checks), len(rep.checks)
    verdict = (f"Verdict: {matched} of {total} printed cells reproduced to the printed precision", [], [], [])
    parts = (_table3, _corrected, _closest, _least_norm, _slow, _normalizer, _coverage)
    return [_table2(rep), verdict, *(part(rep) for part in parts)]


def _render_text(secs) -> str:
    lines = []
    for title, notes, header, rows in secs:
        lines += ["", title, "=" * len(title), *notes]
        if header:
            widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]
            for row in [header, ["-" * w for w in widths], *rows]:
                lines.append("  ".join(cell.ljust(w) for cell, w in zip(row, widths, strict=True)).rstrip())
    return "\n".join(lines[1:]) + "\n"


def _render_markdown(secs, figures: dict[str, str]) -> str:
    lines = ["<!-- generated by `rrrr-pin reproduce --markdown`; do not edit by hand -->", ""]
    for title, notes, header, rows in secs:
        lines += [f"### {title}", ""] + [f"{n}" for n in notes] + ([""] if notes else [])
        if header:
            for row in [header, ["---"] * len(header), *rows]:
                lines.append("| " + " | ".join(cell.replace("|", "\\|") for cell in row) + " |")
            lines.append("")
    if figures:
        lines += ["### Figures", ""] + [f"![{name}]({path})" for name, path in figures.items()] + [""]
    return "\n".join(lines)


_SKIP = frozenset({"iterates_deg", "iterates", "paper_errors", "corrected_errors", "row"})


def _jsonable(value):
    """Dataclasses, arrays, branches and floats as JSON values (NaN/inf as null)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        fields = [f.name for f in dataclasses.fields(value) if f.name not in _SKIP]
        out = {name: _jsonable(getattr(value, name)) for name in fields}
        if hasattr(value, "row"):
            out["paper_row"] = _jsonable(dataclasses.asdict(value.row))
        return out
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [_jsonable(v) for v in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, str) or value is None:
        return value
    return str(value)  # Branch -> "front/up"


def reproduction_object(rep) -> dict:
    """Convert the results to a JSON-ready dict (field names and units as in :mod:`rrrr_pin.reproduce`).

    Iterates and per-iteration errors are left out (the figures show them).
    """
    out = _jsonable(rep)
    out["cells_matched"] = sum(c.matches for c in rep.checks)
    out["cells"] = len(rep.checks)
    return out


def _splice(path: str, generated: str) -> str:
    """Put ``generated`` between the :data:`MARKERS` of the existing file ``path`` (else return it alone)."""
    try:
        old = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return generated
    begin, end = MARKERS
    start, stop = old.find(begin), old.find(end)
    if start < 0 or stop < start:
        return generated
    return old[: start + len(begin)] + "\n" + generated + old[stop:]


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
    from ..paper.figures import write_figures
    from ..robot.model import load

    folder = Path(args.out).resolve()
    for option in ("json", "markdown"):  # checked before the folder is made: a failure leaves nothing
        target = getattr(args, option)
        if target and not Path(target).resolve().parent.is_relative_to(folder):
            check_output_path(target)
    out = _out_dir(args.out)
    for option in ("json", "markdown"):  # those inside the new folder, now that it exists
        if getattr(args, option):
            check_output_path(getattr(args, option))
    start = time.perf_counter()

    def progress(text: str) -> None:
        print(f"[{time.perf_counter() - start:5.1f} s] {text}", file=sys.stderr, flush=True)

    rep = reproduce(load(), repeats=args.repeats, samples=args.samples, seed=args.seed, progress=progress)
    progress("drawing the figures")
    written = write_figures(rep, out)
    secs = sections(rep)
    print(_render_text(secs), end="")
    print("\nFigures:\n" + "\n".join(f"  {path}" for path in written.values()))
    if args.json:
        write_atomic(args.json, json.dumps(reproduction_object(rep), indent=1, allow_nan=False) + "\n")
    if args.markdown:
        base = Path(args.markdown).resolve().parent
        links = {
            name: Path(os.path.relpath(path.resolve(), base)).as_posix() for name, path in written.items()
        }
        write_atomic(args.markdown, _splice(args.markdown, _render_markdown(secs, links)))
    progress("done")
    return 0
