"""The paper's printed inputs and results: its targets, guesses, Table 2 and Table 3.

Degrees as printed; runtimes are the paper's machine's [ms].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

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
]

PAPER_GUESS_DEG = (-30.0, 0.0, -30.0, 60.0)
PAPER_GUESS = tuple(math.radians(v) for v in PAPER_GUESS_DEG)
"""The paper driver's initial guess [-30, 0, -30, 60] deg, in radians."""

PAPER_TARGETS = ((1.5, -1.0, 2.5), (-1.8, 0.5, 1.5))
"""P of Test 1/3 and of Test 2/4 [m]."""
PAPER_GUESSES_DEG = ((-90.0, -60.0, -30.0, 0.0), (0.0, 0.0, 0.0, 0.0), (-30.0, 0.0, -30.0, 60.0))
"""The three initial guesses of Simulations 1-3 [deg]."""


@dataclass(frozen=True)
class Table2Row:
    """One printed row of Table 2 (with the Output block's more precise abs_err)."""

    test: int
    simulation: int
    target: tuple[float, float, float]
    guess_deg: tuple[float, float, float, float]
    q_deg: tuple[float, float, float, float]  # printed to 4 decimals
    norm: float  # printed to 2 decimals
    runtime_ms: float
    iterations: int
    abs_err: float  # the Output block: 4 significant decimals of the mantissa


@dataclass(frozen=True)
class Table3Row:
    """One printed row of Table 3 (q4 of Test 4 corrected from the Output block)."""

    test: int
    target: tuple[float, float, float]
    q_deg: tuple[float, float, float, float]
    norm: float
    runtime_ms: float


TABLE2 = (
    Table2Row(
        1,
        1,
        PAPER_TARGETS[0],
        PAPER_GUESSES_DEG[0],
        (-33.6901, 64.9475, -69.7874, -35.1833),
        107.06,
        27.545,
        842,
        9.9711e-07,
    ),
    Table2Row(
        1,
        2,
        PAPER_TARGETS[0],
        PAPER_GUESSES_DEG[1],
        (-33.6900, -31.7057, 64.2213, 44.9195),
        91.01,
        20.684,
        774,
        9.9132e-07,
    ),
    Table2Row(
        1,
        3,
        PAPER_TARGETS[0],
        PAPER_GUESSES_DEG[2],
        (-33.6901, 16.7392, -32.6567, 119.3921),
        129.37,
        25.916,
        765,
        9.8534e-07,
    ),
    Table2Row(
        2,
        1,
        PAPER_TARGETS[1],
        PAPER_GUESSES_DEG[0],
        (164.4759, 32.8290, -69.3625, -26.8058),
        183.47,
        25.977,
        820,
        9.8647e-07,
    ),
    Table2Row(
        2,
        2,
        PAPER_TARGETS[1],
        PAPER_GUESSES_DEG[1],
        (164.4759, 31.1339, -64.4487, -36.0110),
        182.95,
        26.555,
        888,
        9.9122e-07,
    ),
    Table2Row(
        2,
        3,
        PAPER_TARGETS[1],
        PAPER_GUESSES_DEG[2],
        (164.4759, -10.5806, -38.7526, 111.4938),
        202.72,
        33.244,
        906,
        9.8339e-07,
    ),
)
"""Table 2 as printed (runtimes are the paper's machine's, in ms)."""

TABLE3 = (
    Table3Row(3, PAPER_TARGETS[0], (-33.6901, 66.7526, -91.5121, 24.7594), 120.74, 3.005),
    # Table 3 prints q4 = -63.3287; the Test 4 Output block (and the geometry) say +63.3287.
    Table3Row(4, PAPER_TARGETS[1], (164.4759, 23.1785, -86.5072, 63.3287), 197.70, 0.406),
)
"""Table 3 as printed, Test 4's q4 sign corrected (runtimes in ms)."""

TABLE2_MEAN_ITERATIONS = 833
TABLE2_MEAN_RUNTIME_MS = 26.654
TABLE3_MEAN_RUNTIME_MS = 1.706
