"""Reproducing the paper: Tables 2 and 3 on Pinocchio, the corrected solvers beside them.

:func:`reproduce` runs the paper's six Newton cases (:func:`rrrr_pin.paper.paper_newton`)
and its two geometric cases (:func:`rrrr_pin.paper.geometric.paper_geometric`), compares each
printed cell with ours at the printed precision (:class:`Check`), and computes what the
paper got wrong: the corrected Newton's iteration counts (:func:`rrrr_pin.ik.newton.newton`),
the true least-norm solution and the solution closest to each guess
(:mod:`rrrr_pin.ik.family`), what the ``/360`` normalizer does, and the geometric branch's
share of the workspace. Degrees where the paper is quoted (``*_deg``), radians and
metres otherwise. Runtimes are this machine's medians [ms] (``time.perf_counter``).
Nothing is printed; ``progress`` (a callable taking one line of text) reports the slow parts.
"""

from __future__ import annotations

import math
import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput, NoSolution
from ..ik.family import FamilySolution, closest, min_norm
from ..ik.newton import newton
from ..ik.result import IKResult
from ..kinematics.dh import LinkLengths, fk_position
from ..kinematics.workspace import sample_reachable, shoulder_distance
from ..robot.model import Robot
from .geometric import paper_geometric, paper_solvable, unsolvable_example
from .newton import paper_newton, predicted_iterations
from .tables import TABLE2, TABLE3, Table2Row, Table3Row

__all__ = [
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
]

EARLY_ITERATION = 10
"""Iteration of the early prediction: after the normalizer (which fires at iteration 2)."""
LATE_ITERATION = 200
"""Iteration after which the paper's iteration is in its linear regime (for the late prediction)."""


@dataclass(frozen=True)
class Check:
    """One printed cell against ours, both written at the paper's printed precision.

    Attributes:
        quantity: ``"q_f"`` (4 decimals, deg), ``"norm"`` (2 decimals, deg),
            ``"iterations"`` (exact) or ``"abs_err"`` (4 decimals of the mantissa, deg).
        paper: the printed text; ours: our value written the same way.
        matches: ``paper == ours``.

    """

    quantity: str
    paper: str
    ours: str
    matches: bool


def format_cell(quantity: str, value) -> str:
    """``value`` written at the paper's precision for ``quantity`` (see :class:`Check`)."""
    if quantity == "q_f":
        return "[" + ", ".join(f"{float(v):.4f}" for v in value) + "]"
    if quantity == "norm":
        return f"{float(value):.2f}"
    if quantity == "iterations":
        return str(int(value))
    if quantity == "abs_err":
        return f"{float(value):.4e}"
    raise InvalidInput("quantity", quantity, "must be one of q_f, norm, iterations, abs_err")


def _check(quantity: str, printed, ours) -> Check:
    paper, mine = format_cell(quantity, printed), format_cell(quantity, ours)
    return Check(quantity, paper, mine, paper == mine)


@dataclass(frozen=True)
class NewtonCase:
    """One Table 2 row: the paper's iteration, the corrected one and the family's answer.

    Attributes:
        row: the printed row.
        paper: :func:`paper_newton` from the row's guess (iterates recorded; its degree
            vectors in ``details``).
        runtime_ms: median wall time of ``paper`` on this machine [ms].
        checks: q_f, norm, iterations, abs_err against the printed row.
        paper_errors: |FK(q_k) - P| [m] of every paper iterate, seed first.
        predicted_early: iterations predicted by :func:`predicted_iterations` from the
            step at :data:`EARLY_ITERATION` (NaN if the run was shorter).
        predicted_late: the same from the step at :data:`LATE_ITERATION`.
        without_normalizer: :func:`paper_newton` with ``normalizer=False``.
        corrected: :func:`newton` from the guess in radians (iterates recorded).
        corrected_runtime_ms: its median wall time [ms].
        corrected_errors: |FK(q_k) - P| [m] of its iterates.
        closest: the family member nearest the guess (radians).

    """

    row: Table2Row
    paper: IKResult
    runtime_ms: float
    checks: tuple[Check, ...]
    paper_errors: np.ndarray
    predicted_early: float
    predicted_late: float
    without_normalizer: IKResult
    corrected: IKResult
    corrected_runtime_ms: float
    corrected_errors: np.ndarray
    closest: FamilySolution

    @property
    def name(self) -> str:
        """``"Test t / Sim s"``."""
        return f"Test {self.row.test} / Sim {self.row.simulation}"


@dataclass(frozen=True)
class GeometricCase:
    """One Table 3 row: ``InvKin_Geometric.m`` on the row's target.

    Attributes:
        row: the printed row (Test 4's q4 sign corrected, see :data:`rrrr_pin.paper.TABLE3`).
        q_deg: our answer (4,) [deg], theta2 unwrapped as the MATLAB code leaves it.
        runtime_ms: median wall time on this machine [ms].
        checks: q_f and norm against the printed row.
        position_error: |FK(q) - P| [m].

    """

    row: Table3Row
    q_deg: np.ndarray
    runtime_ms: float
    checks: tuple[Check, ...]
    position_error: float

    @property
    def norm_deg(self) -> float:
        """||q_deg|| [deg]."""
        return float(np.linalg.norm(self.q_deg))


@dataclass(frozen=True)
class LeastNorm:
    """The paper's "least norm" claim for one target against the true minimum.

    Attributes:
        target: P [m].
        paper_claim_deg: the norm the paper calls least (its Simulation 2 row) [deg].
        paper_norms_deg: the three Table 2 norms for this target [deg].
        geometric_norm_deg: the Table 3 norm for this target [deg].
        true: :func:`rrrr_pin.ik.family.min_norm` (radians).

    """

    target: tuple[float, float, float]
    paper_claim_deg: float
    paper_norms_deg: tuple[float, ...]
    geometric_norm_deg: float
    true: FamilySolution

    @property
    def true_norm_deg(self) -> float:
        """||q|| of the true least-norm solution [deg]."""
        return math.degrees(float(np.linalg.norm(self.true.q)))


@dataclass(frozen=True)
class Coverage:
    """The paper's geometric branch over the workspace.

    Attributes:
        samples: uniformly sampled reachable targets; seed: the generator's seed.
        share: fraction (0..1) of them :func:`paper_geometric` solves.
        example: a reachable target [m] it cannot solve; example_distance: its distance
            from the shoulder [m]; example_reason: the :class:`NoSolution` message.

    """

    samples: int
    seed: int
    share: float
    example: np.ndarray
    example_distance: float
    example_reason: str


@dataclass(frozen=True)
class Reproduction:
    """Everything :func:`reproduce` computed (see the dataclasses above)."""

    newton: tuple[NewtonCase, ...]
    geometric: tuple[GeometricCase, ...]
    least_norm: tuple[LeastNorm, ...]
    coverage: Coverage
    repeats: int
    links: LinkLengths

    @property
    def checks(self) -> tuple[Check, ...]:
        """Every printed cell compared (Table 2, then Table 3)."""
        return tuple(c for case in (*self.newton, *self.geometric) for c in case.checks)


def _median_ms(call: Callable[[], object], repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return 1e3 * statistics.median(times)


def _errors(q_rad: np.ndarray, target, links: LinkLengths) -> np.ndarray:
    return np.linalg.norm(fk_position(q_rad, links) - np.asarray(target, dtype=float), axis=-1)


def _predictions(result: IKResult) -> tuple[float, float]:
    iterates = result.details["iterates_deg"]
    out = []
    for k in (EARLY_ITERATION, LATE_ITERATION):
        if k + 1 >= len(iterates):
            out.append(math.nan)
            continue
        step = float(np.linalg.norm(iterates[k + 1] - iterates[k]))
        out.append(k + 1 + predicted_iterations(step))
    return out[0], out[1]


def _newton_case(robot: Robot, row: Table2Row, repeats: int) -> NewtonCase:
    model, data, frame, links = robot.model, robot.data, robot.frame_id, robot.links
    result = paper_newton(model, data, frame, row.target, row.guess_deg, record=True)
    runtime = _median_ms(lambda: paper_newton(model, data, frame, row.target, row.guess_deg), repeats)
    q_deg = result.details["q_deg"]  # the paper's own degree vector, bit-exact
    checks = (
        _check("q_f", row.q_deg, q_deg),
        _check("norm", row.norm, np.linalg.norm(q_deg)),
        _check("iterations", row.iterations, result.iterations),
        _check("abs_err", row.abs_err, result.abs_err),
    )
    first, late = _predictions(result)
    guess = np.radians(row.guess_deg)
    corrected = newton(model, data, frame, row.target, guess, record=True)
    corrected_runtime = _median_ms(lambda: newton(model, data, frame, row.target, guess), max(repeats, 20))
    return NewtonCase(
        row=row,
        paper=result,
        runtime_ms=runtime,
        checks=checks,
        paper_errors=_errors(np.radians(result.details["iterates_deg"]), row.target, links),
        predicted_early=first,
        predicted_late=late,
        without_normalizer=paper_newton(model, data, frame, row.target, row.guess_deg, normalizer=False),
        corrected=corrected,
        corrected_runtime_ms=corrected_runtime,
        corrected_errors=_errors(corrected.iterates, row.target, links),
        closest=closest(row.target, guess, links),
    )


def _geometric_case(robot: Robot, row: Table3Row, repeats: int) -> GeometricCase:
    q = paper_geometric(row.target, robot.links)
    runtime = _median_ms(lambda: paper_geometric(row.target, robot.links), max(repeats, 50))
    q_deg = np.degrees(q)
    checks = (_check("q_f", row.q_deg, q_deg), _check("norm", row.norm, np.linalg.norm(q_deg)))
    error = float(_errors(q, row.target, robot.links))
    return GeometricCase(row=row, q_deg=q_deg, runtime_ms=runtime, checks=checks, position_error=error)


def _least_norm(target, links: LinkLengths) -> LeastNorm:
    rows = [row for row in TABLE2 if row.target == target]
    claim = next(row.norm for row in rows if row.simulation == 2)
    geometric = next(row.norm for row in TABLE3 if row.target == target)
    return LeastNorm(
        target=target,
        paper_claim_deg=claim,
        paper_norms_deg=tuple(row.norm for row in rows),
        geometric_norm_deg=geometric,
        true=min_norm(target, links),
    )


def _coverage(links: LinkLengths, samples: int, seed: int) -> Coverage:
    points = sample_reachable(samples, links, rng=np.random.default_rng(seed))
    share = float(np.mean(paper_solvable(points, links)))
    example = unsolvable_example(links)
    try:
        paper_geometric(example, links)
        reason = "(solved: the example is not a counter-example for these links)"
    except NoSolution as exc:
        reason = str(exc)
    return Coverage(samples, seed, share, example, shoulder_distance(example, links), reason)


def reproduce(
    robot: Robot,
    *,
    repeats: int = 5,
    samples: int = 200_000,
    seed: int = 0,
    progress: Callable[[str], None] | None = None,
) -> Reproduction:
    """Run the paper's eight cases and the corrections on ``robot`` (the paper's arm).

    Args:
        robot: what :func:`rrrr_pin.robot.model.load` gives (the paper's links for Table 2 to match).
        repeats: timing repeats per case (the median is kept); >= 1.
        samples: uniformly sampled reachable targets for the coverage estimate; >= 1.
        seed: seed of that sample's generator.
        progress: called with a short line of text before each slow step.

    """
    for what, value in (("timing repeats", repeats), ("sample count", samples)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
            raise InvalidInput(what, value, "must be a whole number >= 1")
    say = progress or (lambda _text: None)
    cases = []
    for i, row in enumerate(TABLE2, 1):
        say(
            f"Table 2 case {i}/{len(TABLE2)} (test {row.test}, simulation {row.simulation}):"
            f" paper's Newton x{repeats + 2}"
        )
        cases.append(_newton_case(robot, row, repeats))
    say("Table 3: the geometric solution")
    geometric = tuple(_geometric_case(robot, row, repeats) for row in TABLE3)
    say("least-norm solutions of the two targets")
    least = tuple(_least_norm(target, robot.links) for target in dict.fromkeys(row.target for row in TABLE2))
    say(f"geometric branch coverage over {samples} sampled targets")
    coverage = _coverage(robot.links, samples, seed)
    return Reproduction(tuple(cases), geometric, least, coverage, repeats, robot.links)
