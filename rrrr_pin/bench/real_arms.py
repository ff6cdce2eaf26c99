"""Benchmark rows on real arms of the class, inside their joint limits: closest, min-norm, newton, rtb, batches.

Two arms as their URDFs give them (``robots/``): the OpenMANIPULATOR-X and a SO-101-like arm
(its wrist roll locked at 0: its fingertip frame is off the roll axis). For each, on the
same targets (FK of random in-limit configurations) and seeds (random, in limits):

* ``solve-{newton,closest,min-norm}-ARM``: ``rrrr_pin.solve`` as a user calls it (checks,
  the method, FK residual, validation), limits on (a URDF arm's default);
* ``family-{closest,min-norm}-ARM`` and ``...-nolimits``: the arm's closed form alone
  (``robot.family.best``) with its limits and without them, the compiled kernel loaded;
* ``batch-min-norm-ARM@N``: ``rrrr_pin.solve_all`` per target;
* ``cli-batch-ARM@N`` (and the paper arm's ``cli-batch-newton@N``): ``rrrr-pin solve --batch``
  in-process, rows from a CSV to a discarded output, per row;
* ``rtb-ik_LM-ets-ARM@1e-10``: roboticstoolbox's ``ik_LM`` on an ETS built once from the same URDF.

Nothing prints; the rows join :func:`rrrr_pin.bench.suite.run`'s report. Times in microseconds.
"""

from __future__ import annotations

import contextlib
import io
import os
import tempfile
import time
import zlib
from pathlib import Path

import numpy as np

from ..kinematics.closed_form import use_compiled
from ..methods import solve, solve_all
from ..robot.model import load
from . import peers
from .timing import time_each

__all__ = ["REAL_ARMS", "real_arm_rows", "cli_batch_rows"]

_ROBOTS = Path(__file__).resolve().parents[2] / "robots"
REAL_ARMS = {
    "omx": (_ROBOTS / "open_manipulator_x_description" / "urdf" / "open_manipulator_x.urdf", "end_effector_link", {}),
    "so101": (_ROBOTS / "so101_like_description" / "urdf" / "so101_like.urdf", "gripper_frame_link",
              {"wrist_roll": 0.0}),
}
"""Arm name -> (URDF, tool frame, locks) of the real-arm rows."""


def _robot(name: str):
    path, frame, lock = REAL_ARMS[name]
    return load(urdf=path, frame=frame, lock=lock or None), path, frame


def _cases(robot, count: int, seed: int, name: str):
    import pinocchio as pin

    rng = np.random.default_rng([seed, 3, zlib.crc32(name.encode())])
    lower, upper = robot.model.lowerPositionLimit, robot.model.upperPositionLimit
    data = robot.model.createData()
    targets, seeds = [], []
    for _ in range(count):
        pin.framesForwardKinematics(robot.model, data, rng.uniform(lower, upper))
        targets.append(data.oMf[robot.frame_id].translation.copy())
        seeds.append(rng.uniform(lower, upper))
    return np.array(targets), np.array(seeds)


def _judge(robot, answers, targets):
    import pinocchio as pin

    data = robot.model.createData()
    lower, upper = robot.model.lowerPositionLimit - 1e-9, robot.model.upperPositionLimit + 1e-9
    errors = []
    for q, t in zip(answers, targets, strict=True):
        if q is None or not np.all((q >= lower) & (q <= upper)):
            errors.append(np.inf)
            continue
        pin.framesForwardKinematics(robot.model, data, np.asarray(q, dtype=float))
        errors.append(float(np.linalg.norm(data.oMf[robot.frame_id].translation - t)))
    return np.array(errors)


def real_arm_rows(row, count: int, seed: int, with_peers: bool, say, names=tuple(REAL_ARMS)) -> list:
    """The rows of each real arm (``row(name, times, errors, accuracy, note, n=)`` builds one)."""
    use_compiled(True)  # loaded before timing: a servo loop's steady state
    rows = []
    for name in names:
        robot, path, frame = _robot(name)
        targets, seeds = _cases(robot, count, seed, name)
        cases = list(zip(targets, seeds, strict=True))
        say(f"{name}: solve with newton, closest, min-norm on {count} in-limit targets")

        def run(method, robot=robot):
            def one(p, s):
                try:
                    return solve(robot, p, method=method, guess=s).q
                except Exception:  # noqa: BLE001 - a refused target counts as a failure of the row
                    return None
            return one

        for method in ("newton", "closest", "min-norm"):
            answers, times = time_each(run(method), cases, warmup=20)
            rows.append(row(f"solve-{method}-{name}", times, _judge(robot, answers, targets), 1e-9,
                            f"rrrr_pin.solve(method={method!r}) inside the limits, {Path(path).name}; "
                            f"targets FK of random in-limit q, seeds random in limits"))
        family = robot.family
        for limits in (True, False):
            fam = family if limits else family.without_limits()
            suffix = "" if limits else "-nolimits"
            for method in ("closest", "min-norm"):
                def best(p, s, fam=fam, least=method == "min-norm"):
                    found = fam.best(fam.to_base(p), np.zeros(4) if least else fam.arm_q(s))
                    return None if found is None else fam.robot_q(found[0])
                answers, times = time_each(best, cases, warmup=20)
                errors = _judge(robot, answers, targets) if limits else np.zeros(len(targets))
                rows.append(row(f"family-{method}-{name}{suffix}", times, errors, 1e-9,
                                "robot.family.best (compiled kernel), " + ("with the URDF's limits" if limits else
                                                                           "limits off (no FK check)")))
        n = min(10_000, 10 * count)
        big, _ = _cases(robot, n, seed + 1, name)
        start = time.perf_counter()
        out = solve_all(robot, big, method="min-norm")
        per = (time.perf_counter() - start) / n * 1e6
        answers = [None if isinstance(r, Exception) else r.q for r in out]
        rows.append(row(f"batch-min-norm-{name}@{n}", np.array([per]), _judge(robot, answers, big), 1e-9,
                        "rrrr_pin.solve_all(method='min-norm') inside the limits, per target, timed once", n=n))
        if with_peers and peers.has_rtb():
            import warnings

            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                peer = peers.rtb_ik_lm_ets(Path(path), frame, name=f"rtb-ik_LM-ets-{name}@1e-10")
            say(f"{peer.name} {peer.version} on {count} solves")

            def padded(p, s, peer=peer):
                q = s.copy()
                answer = peer.solve(p, s)
                q[: len(answer)] = answer
                return q

            answers, times = time_each(padded, cases, warmup=5)
            rows.append(row(peer.name, times, _judge(robot, answers, targets), 1e-9,
                            f"{peer.note}; same targets and seeds (its chain has the roll free); v{peer.version}"))
    return rows


def cli_batch_rows(row, rows_n: int, seed: int, say) -> list:
    """``rrrr-pin solve --batch`` per row [us], in-process: the paper arm (newton, min-norm) and each real arm."""
    from ..cli import main

    out = []
    jobs = [("cli-batch-newton", None, "newton"), ("cli-batch-min-norm", None, "min-norm")]
    jobs += [(f"cli-batch-{name}", name, "min-norm") for name in REAL_ARMS]
    for label, name, method in jobs:
        if name is None:
            from ..kinematics.workspace import sample_reachable
            robot = load()
            targets = sample_reachable(rows_n, robot.links, rng=np.random.default_rng(seed))
            extra = []
        else:
            robot, path, frame = _robot(name)
            targets, _ = _cases(robot, rows_n, seed + 2, name)
            extra = ["--urdf", str(path), "--frame", frame]
            extra += [a for k, v in REAL_ARMS[name][2].items() for a in ("--lock", f"{k}={v}")]
        say(f"{label}: rrrr-pin solve --batch of {rows_n:,} rows")
        with tempfile.TemporaryDirectory() as tmp:
            source = os.path.join(tmp, "targets.csv")
            np.savetxt(source, targets, delimiter=",", fmt="%.17g", header="x,y,z", comments="")
            sink = io.StringIO()
            start = time.perf_counter()
            with contextlib.redirect_stdout(sink), contextlib.redirect_stderr(io.StringIO()):
                code = main(["solve", "--batch", source, "--method", method, *extra])
            per = (time.perf_counter() - start) / rows_n * 1e6
        ok = code == 0 and sink.getvalue().count("\n") >= rows_n
        out.append(row(f"{label}@{rows_n}", np.array([per]), np.zeros(rows_n) if ok else np.full(rows_n, np.inf),
                       1e-9, f"rrrr-pin solve --batch --method {method} in-process, per row (exit {code}), timed once",
                       n=rows_n))
    return out
