"""The study as printed: its tables, its Newton iteration, its geometric solver, the reproduction.

Degrees where the paper is quoted; radians and metres otherwise.
"""

from __future__ import annotations

from .geometric import coverage, paper_geometric, paper_solvable, unsolvable_example
from .newton import PAPER_TOL, PaperResult, paper_newton, predicted_iterations
from .report import (
    MARKERS,
    Section,
    jsonable,
    render_markdown,
    render_text,
    reproduction_object,
    sections,
    splice_markdown,
)
from .reproduce import (
    EARLY_ITERATION,
    LATE_ITERATION,
    Check,
    Coverage,
    GeometricCase,
    LeastNorm,
    NewtonCase,
    Reproduction,
    format_cell,
    reproduce,
)
from .tables import (
    PAPER_GUESS,
    PAPER_GUESS_DEG,
    PAPER_GUESSES_DEG,
    PAPER_TARGETS,
    TABLE2,
    TABLE2_MEAN_ITERATIONS,
    TABLE2_MEAN_RUNTIME_MS,
    TABLE3,
    TABLE3_MEAN_RUNTIME_MS,
    Table2Row,
    Table3Row,
)

__all__ = [
    "PAPER_TARGETS",
    "PAPER_GUESSES_DEG",
    "PAPER_GUESS_DEG",
    "PAPER_GUESS",
    "Table2Row",
    "Table3Row",
    "TABLE2",
    "TABLE3",
    "TABLE2_MEAN_ITERATIONS",
    "TABLE2_MEAN_RUNTIME_MS",
    "TABLE3_MEAN_RUNTIME_MS",
    "PaperResult",
    "paper_newton",
    "PAPER_TOL",
    "predicted_iterations",
    "paper_geometric",
    "paper_solvable",
    "coverage",
    "unsolvable_example",
    "Check",
    "NewtonCase",
    "GeometricCase",
    "LeastNorm",
    "Coverage",
    "Reproduction",
    "reproduce",
    "format_cell",
    "EARLY_ITERATION",
    "LATE_ITERATION",
    "MARKERS",
    "Section",
    "sections",
    "render_text",
    "render_markdown",
    "splice_markdown",
    "jsonable",
    "reproduction_object",
]
