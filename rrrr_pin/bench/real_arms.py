"""Benchmark rows on real arms of the class, inside their joint limits: closest, min-norm, newton, rtb, batches.

Two arms as their URDFs give them (``robots/``): the OpenMANIPULATOR-X and a SO-101-like arm
(its wrist roll locked at 0: its fingertip frame is off the roll axis). For each, on the
same targets (FK of random in-limit configurations) and seeds (random, in limits):

* ``solve-{newton,closest,min-norm}-ARM``: ``rrrr_pin.solve`` as a user calls it (checks,
  the method, FK residual, validation), limits on (a URDF arm's default);
* ``family-{closest,min-norm}-ARM`` and ``...-nolimits``: the arm's closed form alone
  (``robot.family.best``) with its limits and without them, the compiled kernel loaded;
* ``batch-min-norm-ARM@N``: ``rrrr_pin.solve_all`` per target;
* ``rtb-ik_LM-ets-ARM@1e-10``: roboticstoolbox's ``ik_LM`` on an ETS built once from the same URDF (not for
  an arm with a locked joint: ``ik_LM`` cannot hold one).

Nothing prints; the rows join :func:`rrrr_pin.bench.suite.run`'s report (``rrrr-pin bench`` adds
the ``solve --batch`` rows, :mod:`rrrr_pin.cli.bench_batch`). Times in microseconds.
"""

from __future__ import annotations

import time
import zlib
from pathlib import Path

import numpy as np

from ..kinematics.closed_form import use_compiled
from ..methods import solve, solve_all
from ..robot.model import load
from . import peers
from .timing import time_each

__all__ = ["REAL_ARMS", "real_arm_rows", "real_arm", "arm_cases"]

_ROBOTS = Path(__file__).resolve().parents[2] / "robots"
REAL_ARMS = {
    "omx": (_ROBOTS / "open_manipulator_x_description" / "urdf" / "open_manipulator_x.urdf", "end_effector_link", {}),
    "so101": (_ROBOTS / "so101_like_description" / "urdf" / "so101_like.urdf", "gripper_frame_link",
              {"wrist_roll": 0.0}),
}
"""Arm name -> (URDF, tool frame, locks) of the real-arm rows."""


def real_arm(name: str):
    """(robot, URDF path, tool frame) of the real arm ``name`` of :data:`REAL_ARMS`."""
    path, frame, lock = REAL_ARMS[name]
    return load(urdf=path, frame=frame, lock=lock or None), path, frame


def arm_cases(robot, count: int, seed: int, name: str):
    """(targets (N, 3) [m], seeds (N, nq) [rad]): FK of random in-limit configurations, random in-limit seeds."""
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
        robot, path, frame = real_arm(name)
        targets, seeds = arm_cases(robot, count, seed, name)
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
        big, _ = arm_cases(robot, n, seed + 1, name)
        start = time.perf_counter()
        out = solve_all(robot, big, method="min-norm")
        per = (time.perf_counter() - start) / n * 1e6
        answers = [None if isinstance(r, Exception) else r.q for r in out]
        rows.append(row(f"batch-min-norm-{name}@{n}", np.array([per]), _judge(robot, answers, big), 1e-9,
                        "rrrr_pin.solve_all(method='min-norm') inside the limits, per target, timed once", n=n))
        if with_peers and peers.has_rtb() and not REAL_ARMS[name][2]:  # rtb's ik_LM cannot hold a locked joint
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
