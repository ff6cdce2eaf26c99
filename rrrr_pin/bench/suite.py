"""The benchmark: every solver of rrrr-pin and its peers, timed on the same targets in one run.

Figures are per solve (batch rows: per target) in microseconds: the median, the mean and
the 95th percentile of the timed calls; a row's success rate counts answers whose FK
error (eq. 1 for the RRRR arm, Pinocchio's FK for UR5 and Panda: independent of the
solver) is within the row's accuracy bound. Nothing here prints: :func:`run` returns a
:class:`BenchReport` and the CLI (``rrrr-pin bench``) formats it
(:mod:`rrrr_pin.bench.report`).
"""

from __future__ import annotations

import math
import os
import platform
import time
import zlib
from collections.abc import Callable
from dataclasses import asdict, dataclass, field

import numpy as np

from .. import paper
from ..errors import NoSolution
from ..ik import family
from ..ik.batch import newton_batch
from ..ik.newton import newton, random_configuration
from ..kinematics.dh import fk_position
from ..kinematics.workspace import sample_reachable
from ..methods import solve
from ..paper import geometric
from ..robot.model import load
from ..robot.urdf import DEFAULT_URDF
from . import peers
from .timing import ALTERNATE_CHUNK, SLOW_BATCH_S, repeat_batch, time_alternating, time_each

__all__ = ["BenchRow", "BenchReport", "machine_info", "run", "BATCH_SIZES", "ARMS"]

BATCH_SIZES = (1, 100, 10_000, 1_000_000)
ARMS = ("ur5", "panda")
"""The other arms timed (example-robot-data's URDFs): our generic newton against rtb's ik_LM."""
NEWTON_ACCURACY = 1e-10  # m: the corrected solvers' bound
PAPER_ACCURACY = 1e-5  # m: what the paper's 1e-6 deg step stop allows
PEER_ACCURACY = 1e-6  # m: the accuracy the peers are asked for
ARM_RESTARTS = 9  # 10 attempts of <= 100 iterations: rtb's slimit=10 x ilimit=100


@dataclass(frozen=True)
class BenchRow:
    """One benchmark row (times in microseconds per solve or per target).

    ``median_us``, ``mean_us`` and ``p95_us`` are over the timed calls: one per solve for
    the single-solve rows; for the batch rows, one per timed call of the whole batch,
    divided by its size (see the row's note for how many calls).
    """

    solver: str
    n: int
    median_us: float
    mean_us: float
    p95_us: float
    success_rate: float
    max_error_m: float
    accuracy_m: float
    note: str = ""

    def as_json(self) -> dict:
        """The row as the ``--json`` contract's object (non-finite numbers as null)."""
        return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in asdict(self).items()}


@dataclass(frozen=True)
class BenchReport:
    """A whole run: the machine, the rows, and how noisy the machine was."""

    machine: dict
    rows: tuple[BenchRow, ...]
    noise: dict = field(default_factory=dict)

    def row(self, solver: str) -> BenchRow | None:
        """The row named ``solver`` (or None)."""
        return next((r for r in self.rows if r.solver == solver), None)


def machine_info() -> dict:
    """What the figures were measured on."""
    import pinocchio

    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as handle:
            for line in handle:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "platform": platform.platform(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "pinocchio": pinocchio.__version__,
        "date": time.strftime("%Y-%m-%d %H:%M:%S %Z"),
    }


def _row(name, times, errors, accuracy, note="", *, n=None) -> BenchRow:
    """A row from the timed calls ``times`` [us] and the answers' FK ``errors`` [m] (inf: no answer)."""
    times = np.asarray(times, dtype=float)
    errors = np.asarray(errors, dtype=float)
    ok = errors <= accuracy
    return BenchRow(
        solver=name,
        n=int(len(errors) if n is None else n),
        median_us=float(np.median(times)),
        mean_us=float(np.mean(times)),
        p95_us=float(np.percentile(times, 95)),
        success_rate=float(ok.mean()) if len(ok) else 0.0,
        max_error_m=float(errors[ok].max()) if ok.any() else math.inf,
        accuracy_m=accuracy,
        note=note,
    )


def _errors(qs, targets, links) -> np.ndarray:
    qs = np.array([np.full(4, np.nan) if q is None else q for q in qs], dtype=float)
    err = np.linalg.norm(fk_position(qs, links) - np.asarray(targets), axis=1)
    return np.where(np.isfinite(err), err, np.inf)


def _calls(per: np.ndarray) -> str:
    return f"{len(per)} timed call{'s' if len(per) != 1 else ''}"


def _batch_rows(batch_sizes, links, seed, say) -> list[BenchRow]:
    """The batch solvers at every N: at pitch 0, Newton from q = 0, the min-norm and closest searches."""
    rows: list[BenchRow] = []
    rng = np.random.default_rng(seed + 1)
    big = sample_reachable(max(batch_sizes), links, rng=rng)
    big_seeds = rng.uniform(-math.pi, math.pi, (len(big), 4))
    for n in sorted(batch_sizes):
        part = big[:n]
        repeats = 3 if n >= 1_000_000 else (5 if n >= 10_000 else 50)
        say(f"batch solvers at N = {n:,}")

        (q, valid), per = repeat_batch(lambda k: family.solve_at_pitch_batch(big[:k], 0.0, links), n, repeats)
        err = np.linalg.norm(fk_position(q, links) - part[:, None, :], axis=2)
        # A target succeeds when some branch exists at pitch 0 and every branch found is within the bound.
        worst = np.where(valid, err, -np.inf).max(axis=1)
        rows.append(_row(f"batch-at-pitch@{n}", per, np.where(valid.any(axis=1), worst, np.inf), NEWTON_ACCURACY,
                         "all four branches at pitch 0; success = some branch exists at pitch 0 (not full "
                         f"coverage: targets with no pitch-0 member fail); per target, {_calls(per)}", n=n))

        out, per = repeat_batch(lambda k: newton_batch(big[:k], np.zeros(4), links), n, repeats)
        err = np.linalg.norm(fk_position(out.q, links) - part, axis=1)
        rows.append(_row(f"batch-newton@{n}", per, np.where(out.converged, err, np.inf), NEWTON_ACCURACY,
                         f"from q=0; per target, {_calls(per)}", n=n))

        for name, fn, note in (
            ("batch-min-norm", lambda k: family.min_norm_batch(big[:k], links), "least-norm family member"),
            ("batch-closest", lambda k: family.closest_batch(big[:k], big_seeds[:k], links),
             "family member nearest a random seed"),
        ):
            if n >= 100_000:
                say(f"{name} at N = {n:,} (timed once if a call takes over {SLOW_BATCH_S:g} s)")
            out, per = repeat_batch(fn, n, min(repeats, 3 if n >= 10_000 else 5))
            err = np.linalg.norm(fk_position(out.q, links) - part, axis=1)
            rows.append(_row(f"{name}@{n}", per, np.where(out.ok, err, np.inf), NEWTON_ACCURACY,
                             f"{note}; per target, {_calls(per)}", n=n))
    return rows


def _arm_rows(name: str, count: int, seed: int, with_peers: bool, say) -> tuple[list[BenchRow], dict]:
    """Our generic newton and rtb's ik_LM (ETS built once) on another arm, judged by Pinocchio's FK."""
    import pinocchio as pin

    from ..robot.erd import load_arm

    arm = load_arm(name)
    model, data, frame = arm.model, arm.data, arm.frame_id
    lower, upper = model.lowerPositionLimit, model.upperPositionLimit
    rng = np.random.default_rng([seed, 2, zlib.crc32(name.encode())])  # per arm, reproducible

    def position(q):
        pin.framesForwardKinematics(model, data, q)
        return data.oMf[frame].translation.copy()

    targets = [position(random_configuration(model, rng)) for _ in range(count)]
    seeds = [random_configuration(model, rng) for _ in range(count)]
    cases = list(zip(targets, seeds))

    def judge(answers):
        errors = np.array([np.linalg.norm(position(q) - t) for q, t in zip(answers, targets)])
        within = np.mean([bool(np.all((q >= lower - 1e-12) & (q <= upper + 1e-12))) for q in answers])
        return np.where(np.isfinite(errors), errors, np.inf), float(within)

    rows, noise = [], {}
    say(f"newton on {name} ({model.nq} coordinates), {count} solves")
    results, times = time_each(
        lambda p, s: newton(model, data, frame, p, s, respect_limits=True, restarts=ARM_RESTARTS), cases)
    errors, within = judge([r.q for r in results])
    rows.append(_row(f"newton-{name}", times, errors, NEWTON_ACCURACY,
                     f"generic newton, respect_limits=True, {ARM_RESTARTS} restarts; targets FK of random "
                     "configurations within limits, seeds random within limits"))
    noise[f"newton-{name}_within_limits"] = within

    if with_peers and peers.has_rtb():
        import warnings

        end = model.frames[frame].name
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            peer = peers.rtb_ik_lm_ets(arm.path, end, name=f"rtb-ik_LM-ets-{name}@1e-10")
        say(f"{peer.name} {peer.version} on {count} solves")

        def padded(p, s):  # rtb's chain: the first coordinates of Pinocchio's q (Panda's fingers stay at the seed)
            q = s.copy()
            answer = peer.solve(p, s)
            q[: len(answer)] = answer
            return q

        answers, times = time_each(padded, cases, warmup=5)
        errors, within = judge(answers)
        rows.append(_row(peer.name, times, errors, NEWTON_ACCURACY,
                         f"{peer.note}; same targets and seeds; v{peer.version}"))
        noise[f"{peer.name}_within_limits"] = within
    return rows, noise


def run(
    *,
    quick: bool = False,
    seed: int = 0,
    progress: Callable[[str], None] | None = None,
    targets: int | None = None,
    batch_sizes: tuple[int, ...] = BATCH_SIZES,
    with_peers: bool = True,
    arms: tuple[str, ...] = ARMS,
    arm_targets: int | None = None,
    real_arms: tuple[str, ...] | None = None,
    extra: Callable | None = None,
) -> BenchReport:
    """Run the benchmark and return its report.

    Args:
        quick: fewer targets for the single-solve and arm rows (every row is kept; the
            batch rows keep their sizes, N = 1e6 included).
        seed: seed of the random targets and seeds (fixed: reruns use the same ones).
        progress: called with a short message before each slow part.
        targets: override the number of random targets of the single-solve rows.
        batch_sizes: the N of the batch rows.
        with_peers: time the installed peers (roboticstoolbox, ikpy).
        arms: the other arms (of :data:`ARMS`) to time newton and rtb on.
        arm_targets: override the number of targets per arm (the real arms' too).
        real_arms: the real arms of :mod:`.real_arms` to time (default: all).
        extra: ``extra(row, say) -> rows`` measured by the caller (``rrrr-pin bench``: ``solve --batch``).
    """
    say = progress or (lambda message: None)
    robot = load()
    links, model, data, frame = robot.links, robot.model, robot.data, robot.frame_id
    rng = np.random.default_rng(seed)
    n_single = targets or (1_000 if quick else 10_000)
    targets = sample_reachable(n_single, links, rng=rng)
    seeds_random = rng.uniform(-math.pi, math.pi, (n_single, 4))
    cases_paper = [(np.array(r.target), np.radians(r.guess_deg)) for r in paper.TABLE2]
    newton_cases = cases_paper + [(t, np.zeros(4)) for t in targets] + list(zip(targets, seeds_random))
    rows: list[BenchRow] = []
    noise: dict = {}

    def calibrate(label):
        _, t = time_each(lambda p, s: newton(model, data, frame, p, s), newton_cases[:2000], warmup=20)
        noise[label] = float(np.median(t))

    say("calibrating (the corrected Newton on 2,000 targets)")
    calibrate("start")  # a first pass warms caches and the CPU clock; the second is the figure
    calibrate("start")

    n_paper = min(n_single, 20 if quick else 200)
    paper_cases = [(np.array(r.target), np.array(r.guess_deg)) for r in paper.TABLE2]
    paper_cases += [(t, np.array(paper_default)) for t, paper_default in
                    zip(targets[:n_paper], [(-30.0, 0.0, -30.0, 60.0)] * n_paper)]
    say(f"paper method as printed on {len(paper_cases)} targets (~800 iterations each)")
    res, times = time_each(lambda p, g: paper.paper_newton(model, data, frame, p, g), paper_cases, warmup=2)
    errors = [r.position_error if r.converged else math.inf for r in res]
    rows.append(_row("paper", times, errors, PAPER_ACCURACY, "InvKin_Newton.m on Pinocchio; 6 paper cases + random"))

    # newton, the validated solve and rtb's ik_LM on a prebuilt ETS: their ratios are goals, so they
    # are timed alternately on the same cases (see _time_alternating).
    available = peers.available_peers(DEFAULT_URDF) if with_peers else []
    ets = next((p for p in available if p.name == "rtb-ik_LM-ets@1e-10"), None)
    paired = {"newton": lambda p, s: newton(model, data, frame, p, s),
              "solve-newton": lambda p, s: solve(robot, p, method="newton", guess=s)}
    if ets is not None:
        paired[ets.name] = ets.solve
    say(f"corrected Newton, validated solve{' and ' + ets.name if ets else ''} on {len(newton_cases)} solves each, "
        f"alternately")
    timed = time_alternating(paired, newton_cases)
    targets_of = [c[0] for c in newton_cases]
    res, times = timed["newton"]
    errors = _errors([r.q if r.converged else None for r in res], targets_of, links)
    rows.append(_row("newton", times, errors, NEWTON_ACCURACY,
                     "bare newton(): paper cases + random targets from q=0 and random seeds; timed alternately "
                     f"with solve-newton{' and ' + ets.name if ets else ''} in chunks of {ALTERNATE_CHUNK}"))
    iterations = np.array([r.iterations for r in res])
    noise["newton_iterations_median"] = float(np.median(iterations))
    noise["newton_iterations_p95"] = float(np.percentile(iterations, 95))

    res, times = timed["solve-newton"]
    errors = _errors([r.q if r.converged else None for r in res], targets_of, links)
    rows.append(_row("solve-newton", times, errors, NEWTON_ACCURACY,
                     "rrrr_pin.solve(method='newton'): checks, newton, FK residual, family validation; "
                     "same cases as newton"))
    noise["solve-newton_validated"] = float(np.mean([r.validated is True for r in res]))

    say("closed-form solvers")
    single = [
        ("geometric", lambda p: _or_none(geometric.paper_geometric, p, links), "InvKin_Geometric.m (one branch)"),
        ("closest", lambda p, s: family.closest(p, s, links).q, "family member nearest a random seed"),
        ("min-norm", lambda p: family.min_norm(p, links).q, "least-norm family member"),
        ("family-at-pitch", lambda p: _or_none(family.solve_at_pitch, p, 0.0, links,
                                                branch=family.BRANCHES[0]), "one branch at pitch 0"),
    ]
    for name, fn, note in single:
        cases = list(zip(targets, seeds_random)) if name == "closest" else [(t,) for t in targets]
        answers, times = time_each(fn, cases)
        rows.append(_row(name, times, _errors(answers, targets, links), NEWTON_ACCURACY, note))

    for peer in available:
        count = len(newton_cases) if peer.name != "ikpy" else min(len(newton_cases), 50 if quick else 300)
        cases = newton_cases[:count]
        if peer is ets:
            answers, times = timed[peer.name]
        else:
            say(f"{peer.name} {peer.version} on {count} solves")
            answers, times = time_each(peer.solve, cases, warmup=5)
        errors = _errors(answers, [c[0] for c in cases], links)
        accuracy = NEWTON_ACCURACY if peer.name.endswith("@1e-10") else PEER_ACCURACY
        rows.append(_row(peer.name, times, errors, accuracy, f"{peer.note}; v{peer.version}"))
        within = float(np.mean(errors <= NEWTON_ACCURACY))
        noise[f"{peer.name}_within_1e-10"] = within

    rows.extend(_batch_rows(batch_sizes, links, seed, say))

    n_arm = arm_targets or (1_000 if quick else 5_000)
    for name in arms:
        arm_rows, arm_noise = _arm_rows(name, n_arm, seed, with_peers, say)
        rows.extend(arm_rows)
        noise.update(arm_noise)

    from .real_arms import REAL_ARMS, real_arm_rows

    names = tuple(REAL_ARMS) if real_arms is None else real_arms
    rows.extend(real_arm_rows(_row, n_arm, seed, with_peers, say, names))
    if extra is not None:  # rows the caller measures (the CLI: solve --batch itself)
        rows.extend(extra(_row, say))

    say("calibrating again")
    calibrate("end")
    noise["calibration_spread"] = abs(noise["end"] - noise["start"]) / min(noise["start"], noise["end"])
    return BenchReport(machine=machine_info(), rows=tuple(rows), noise=noise)


def _or_none(fn, *args, **kwargs):
    try:
        return fn(*args, **kwargs)
    except NoSolution:
        return None
