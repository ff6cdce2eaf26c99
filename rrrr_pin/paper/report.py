"""The reproduction's report: :func:`sections` of a :class:`~rrrr_pin.paper.Reproduction`, as text or Markdown.

Pure functions of what :func:`~rrrr_pin.paper.reproduce` computed: nothing here prints,
reads or writes a file. :func:`render_text` is what ``rrrr-pin reproduce`` prints,
:func:`render_markdown` what it writes with ``--markdown``, :func:`splice_markdown` puts
that between the :data:`MARKERS` lines of an existing report, and
:func:`reproduction_object` is the ``--json`` object. Angles in degrees (as the paper
prints them), positions in metres, runtimes in ms on this machine.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping

import numpy as np

from ..errors import InvalidInput
from .newton import predicted_iterations
from .reproduce import EARLY_ITERATION, LATE_ITERATION, Reproduction
from .tables import TABLE2_MEAN_ITERATIONS, TABLE2_MEAN_RUNTIME_MS, TABLE3_MEAN_RUNTIME_MS

__all__ = [
    "MARKERS",
    "Section",
    "sections",
    "render_text",
    "render_markdown",
    "splice_markdown",
    "jsonable",
    "reproduction_object",
]

MARKERS = ("<!-- reproduce:begin -->", "<!-- reproduce:end -->")
"""The begin and end lines of the generated region of a Markdown report (see :func:`splice_markdown`)."""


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
    title = "The corrected Newton (rrrr_pin.ik.newton: radians, LM step) from the same guesses"
    return (title, notes, header, rows)


def _closest(rep) -> Section:
    rows = [[c.name, _vec(c.row.guess_deg, 0), f"{c.row.norm:.2f}", _vec(np.degrees(c.closest.q), 3),
             f"{_norm_deg(c.closest.q):.2f}", str(c.closest.branch), f"{math.degrees(c.closest.pitch):.2f}",
             f"{math.degrees(c.closest.distance):.2f}"] for c in rep.newton]
    notes = ["the family member nearest the guess; distance = ||wrap(q - guess)|| [deg]"]
    header = ["case", "guess [deg]", "paper norm [deg]", "closest q [deg]", "norm [deg]", "branch",
              "pitch [deg]", "distance [deg]"]
    return ("The solution closest to each guess (rrrr_pin.ik.family.closest)", notes, header, rows)


def _least_norm(rep) -> Section:
    rows = [[f"P{i} = {_vec(m.target, 1)}", f"{m.paper_claim_deg:.2f}",
             ", ".join(f"{v:.2f}" for v in m.paper_norms_deg), f"{m.geometric_norm_deg:.2f}",
             f"{m.true_norm_deg:.2f}", _vec(np.degrees(m.true.q), 3), str(m.true.branch)]
            for i, m in enumerate(rep.least_norm, 1)]
    notes = ["true least = min ||q|| over the whole solution family (rrrr_pin.ik.family.min_norm),"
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


def sections(rep: Reproduction) -> list[Section]:
    """The report's sections, shared by the text and the Markdown output.

    Angles in degrees, positions in metres, runtimes in ms (this machine's medians), as printed.
    """
    matched, total = sum(c.matches for c in rep.checks), len(rep.checks)
    verdict = (f"Verdict: {matched} of {total} printed cells reproduced to the printed precision", [], [], [])
    parts = (_table3, _corrected, _closest, _least_norm, _slow, _normalizer, _coverage)
    return [_table2(rep), verdict, *(part(rep) for part in parts)]


def render_text(secs: list[Section]) -> str:
    """The sections as plain text: a title, its underline, the notes and an aligned table each."""
    lines = []
    for title, notes, header, rows in secs:
        lines += ["", title, "=" * len(title), *notes]
        if header:
            widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]
            for row in [header, ["-" * w for w in widths], *rows]:
                lines.append("  ".join(cell.ljust(w) for cell, w in zip(row, widths, strict=True)).rstrip())
    return "\n".join(lines[1:]) + "\n"


def render_markdown(secs: list[Section], figures: dict[str, str]) -> str:
    """The sections as Markdown (a ``###`` heading and a pipe table each), then the figures.

    ``figures`` maps a figure's name to the link written for it (a relative path).
    """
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


def jsonable(value):
    """Dataclasses, arrays, branches and floats as JSON values (NaN/inf as null)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        fields = [f.name for f in dataclasses.fields(value) if f.name not in _SKIP]
        out = {name: jsonable(getattr(value, name)) for name in fields}
        if hasattr(value, "row"):
            out["paper_row"] = jsonable(dataclasses.asdict(value.row))
        return out
    if isinstance(value, Mapping):  # e.g. a result's details: its iterates are left out too
        return {str(k): jsonable(v) for k, v in value.items() if k not in _SKIP}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [jsonable(v) for v in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, str) or value is None:
        return value
    return str(value)  # Branch -> "front/up"


def reproduction_object(rep: Reproduction) -> dict:
    """Convert the results to a JSON-ready dict (field names and units as in :mod:`rrrr_pin.paper.reproduce`).

    Iterates and per-iteration errors are left out (the figures show them).
    """
    out = jsonable(rep)
    out["cells_matched"] = sum(c.matches for c in rep.checks)
    out["cells"] = len(rep.checks)
    return out


def _marker_lines(lines: list[str], marker: str) -> list[int]:
    return [i for i, line in enumerate(lines) if line.strip() == marker]


def splice_markdown(old: str, generated: str, *, source: str = "<text>") -> str:
    """``old`` with the text between its :data:`MARKERS` lines replaced by ``generated``.

    Everything outside the markers (the marker lines included) is kept byte for byte.
    Both markers must occur exactly once each, as whole lines, the begin line before the
    end line; otherwise nothing can be replaced safely and :class:`InvalidInput` is raised,
    naming ``source`` (the file the text came from) and what is wrong.
    """
    begin, end = MARKERS
    lines = old.splitlines(keepends=True)
    starts, stops = _marker_lines(lines, begin), _marker_lines(lines, end)
    problems = []
    for marker, found in ((begin, starts), (end, stops)):
        if len(found) != 1:
            problems.append(f"{'no' if not found else len(found)} line{'s' if len(found) > 1 else ''} {marker}")
    if problems:
        raise InvalidInput("markdown file", source,
                           f"must hold each of the lines {begin} and {end} exactly once (it has "
                           f"{' and '.join(problems)}); refusing to overwrite it")
    if stops[0] < starts[0]:
        raise InvalidInput("markdown file", source,
                           f"has its line {end} before its line {begin}; refusing to overwrite it")
    head = "".join(lines[: starts[0] + 1])
    if not head.endswith(("\n", "\r")):
        head += "\n"
    if generated and not generated.endswith("\n"):
        generated += "\n"
    return head + generated + "".join(lines[stops[0]:])
