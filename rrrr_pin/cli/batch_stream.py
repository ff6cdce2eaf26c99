"""``rrrr-pin solve --batch FILE``, streamed: read, solve and write a batch CSV in blocks of rows.

Memory stays flat however long the file is: :class:`~rrrr_pin.cli.batch_read.BatchFile`
reads it in blocks (after a first pass that checks, before any output, that it is UTF-8
text with a good header and at most ``MAX_BATCH_ROWS`` data rows); each block is solved and
its output written before the next one is read. Positions [m], angles [deg] in the file and
on the output.

Solving: every block goes through :func:`rrrr_pin.methods.solve_all`, except that ``closest``
and ``min-norm`` inside the joint limits of a four-joint arm of the class take the arm's
compiled closed form and the vectorised certificate (:func:`_fast_family`), and for
``newton`` on the paper's arm without limits the vectorised kernel
(:func:`rrrr_pin.ik.batch.newton_batch`, the one ``solve_all`` uses) and the vectorised
family check (:func:`rrrr_pin.ik.family.arms.certify_batch_on`) answer the regular rows
directly, written straight from the arrays; the rest of the block (rows not converged, not
certified, outside the workspace) goes to ``solve_all`` (restarts and the full validation).
The output lines are those of the whole-file path: ``result_json`` plus ``line``.
"""

from __future__ import annotations

import json
import sys

from ..errors import InvalidInput, RrrrPinError
from .batch_read import BatchFile
from .common import no_negative_zero, num

__all__ = ["result_json", "run_stream", "PIECE"]

PIECE = 2048
"""Output lines written at a time (small pieces: no block-sized strings, so memory stays flat)."""


def result_json(result, robot) -> dict:
    """The JSON object of one answer: :func:`~rrrr_pin.ik.result.to_json` and the robot's joints.

    Adds ``joint_names`` (the order of ``q_deg``/``q_rad``), ``locked`` (joint -> value [rad or m]) and
    ``tool_offset_m`` (the solved point's offset from the tool frame [m, in that frame]; zeros without one).
    """
    from ..ik.result import to_json

    obj = to_json(result)
    obj["joint_names"] = list(robot.joint_names)
    obj["locked"] = dict(robot.locked)
    obj["tool_offset_m"] = [float(v) for v in robot.tool_offset]
    return obj


# ---------------------------------------------------------------------- solving and writing


class _Writer:
    """The output lines of one robot and one ``--json`` choice: from arrays (fast rows) or results."""

    def __init__(self, robot, as_json: bool) -> None:
        self.robot = robot
        self.as_json = as_json
        tail = (f', "joint_names": {json.dumps(list(robot.joint_names))}, '
                f'"locked": {json.dumps(dict(robot.locked), allow_nan=False)}, '
                f'"tool_offset_m": {json.dumps([float(v) for v in robot.tool_offset])}').replace("%", "%%")
        self.template = (
            '{"method": %s, "target": [%r, %r, %r], "q_deg": [%r, %r, %r, %r], "q_rad": [%r, %r, %r, %r], '
            '"iterations": %s, "abs_err": null, "position_error": %r, "converged": true, "status": "converged", '
            '"branch": {"shoulder": "%s", "elbow": "%s"}, "pitch_deg": %r, "validated": true' + tail + ', "line": %d}'
        )

    def solved(self, method: str, lines, targets, q, iterations, residual, branch, pitch):
        """The output lines of converged, validated answers (``%`` templates: far cheaper than ``json.dumps``).

        targets (n, 3) [m], q (n, 4) [rad], iterations (n,) (None: a closed form's, null), branch: indices
        into BRANCHES, pitch (n,) [rad].
        An iterator: each line is made when it is written.
        """
        import numpy as np

        from ..kinematics.planar import BRANCHES

        q_deg = np.degrees(q)
        if not self.as_json:
            return map(no_negative_zero, map("%d: %g %g %g -> %.6f %.6f %.6f %.6f deg (ok, err %.1e m)".__mod__,
                       zip(lines, *targets.T.tolist(), *q_deg.T.tolist(), residual.tolist())))
        name = json.dumps(method)
        shoulder = [BRANCHES[b].shoulder for b in range(4)]
        elbow = [BRANCHES[b].elbow for b in range(4)]
        b = branch.tolist()
        fmt = self.template
        counts = ["null"] * len(b) if iterations is None else [str(int(i)) for i in iterations.tolist()]
        return map(fmt.__mod__, zip(
            [name] * len(b), *targets.T.tolist(), *q_deg.T.tolist(), *q.T.tolist(), counts,
            residual.tolist(), [shoulder[k] for k in b], [elbow[k] for k in b], np.degrees(pitch).tolist(), lines))

    def result(self, result, line: int, out: list, err: list) -> bool:
        """Add the line of one :class:`~rrrr_pin.ik.result.IKResult` (and its error line); whether it is solved."""
        ok = result.converged and result.validated is not False
        if self.as_json:
            obj = result_json(result, self.robot)
            obj["line"] = line
            out.append(json.dumps(obj, allow_nan=False))
        else:
            q = " ".join(num(v, ".6f") for v in result.q_deg)
            out.append(f"{line}: {' '.join(num(v, 'g') for v in result.target)} -> {q} deg "
                       f"({'ok' if ok else result.status.value}, err {result.position_error:.1e} m)")
        if not ok:
            err.append(f"error: line {line}: {result.method} did not solve the target ({result.status.value})")
        return ok

    def failed(self, problem: str, kind: str, line: int, out: list, err: list) -> None:
        """Add the lines of a row that could not be solved (a bad row, an unreachable target)."""
        if self.as_json:
            out.append(json.dumps({"error": {"type": kind, "message": problem}, "line": line}))
        err.append(f"error: {problem}")


def _fast_newton(robot, spec, opts, targets, guesses_rad):
    """Rows that the vectorised kernel and check answer: (done mask, q, iterations, residual, branch, pitch)."""
    import numpy as np

    from ..ik.batch import newton_batch
    from ..ik.family.arms import certify_batch_on
    from ..ik.result import Status
    from ..kinematics.workspace import reachable_mask

    idx = np.flatnonzero(reachable_mask(targets, robot.links))
    done = np.zeros(len(targets), dtype=bool)
    if len(idx) == 0:  # every row unreachable: solve_all says why, row by row
        empty = np.zeros(0)
        return done, np.zeros((0, 4)), np.zeros(0, dtype=int), empty, np.zeros(0, dtype=int), empty
    batch = newton_batch(targets[idx], guesses_rad[idx], robot.links, tol=opts.tol_m, max_iter=opts.max_iter,
                         damping=opts.damping)
    converged = np.asarray(batch.status == Status.CONVERGED, dtype=bool).reshape(len(idx))
    ok, branch, pitch = certify_batch_on(robot, batch.q, targets[idx], tol=spec.validate_tol)
    ok &= converged
    done[idx[ok]] = True
    return done, batch.q[ok], batch.iterations[ok], batch.residual[ok], branch[ok], pitch[ok]


def _fast_family(robot, spec, targets, guesses_rad, least: bool):
    """Rows that the arm's closed form answers inside its limits, vectorised: (done, q, None, residual, branch, pitch).

    The compiled engine (:meth:`~rrrr_pin.kinematics.closed_form.ArmFamily.best_many`), Pinocchio's FK
    residual row by row, and the vectorised certificate on the arm's planar angles; a row with no
    in-limit member or no certificate goes to ``solve_all`` (which says why).
    """
    import numpy as np
    import pinocchio as pin

    from ..ik.family.validate import certify_batch
    from ..ik.tolerance import arm_tolerances
    from ..kinematics.planar import ArmGeometry

    family = robot.family
    g = family.geometry
    base = family.to_base(targets)
    seeds = np.zeros((len(targets), 4)) if least else family.arm_q(guesses_rad)
    found = family.best_many(base, seeds)
    idx = np.flatnonzero(found.branch >= 0)
    q = np.tile(family.neutral, (len(idx), 1))
    q[:, list(family.q_index)] = found.q[idx]
    model, data, frame = robot.model, robot.thread_data(), robot.frame_id
    residual = np.empty(len(idx))
    for k, (row, target) in enumerate(zip(q, targets[idx], strict=True)):
        pin.forwardKinematics(model, data, row)
        residual[k] = np.linalg.norm(pin.updateFramePlacement(model, data, frame).translation - target)
    planar = found.q[idx] * np.asarray(g.signs) + np.asarray(g.offsets)
    plain = ArmGeometry(g.a2, g.a3, g.a4, g.r0, g.h0, g.lateral)
    ok, branch, pitch = certify_batch(planar, base[idx], plain, tol=spec.validate_tol)
    ok &= residual <= arm_tolerances(model, frame)[1]  # as solve_all: converged only within the arm's tolerance
    done = np.zeros(len(targets), dtype=bool)
    done[idx[ok]] = True
    return done, q[ok], None, residual[ok], branch[ok], pitch[ok]


def _family_fast(robot, opts, method: str) -> bool:
    """Whether ``method``'s rows take :func:`_fast_family`: closest/min-norm inside the limits of a 4-joint arm."""
    from ..ik.family.arms import exact_closed_form

    return (method in ("closest", "min-norm") and bool(getattr(opts, "respect_limits", False))
            and robot.family is not None and robot.model.nq == 4 and exact_closed_form(robot))


BAR_ROWS = 20_000
"""Rows above which a batch shows a progress bar on a terminal (about a block: a second or more of work)."""


def run_stream(args, robot, *, cap: int, limits) -> int:
    """Solve the batch file ``args.batch`` block by block and write the answers; the exit code (0 or 1).

    ``cap``: the most data rows taken; ``limits``: the CLI's ``--respect-limits`` choice
    (True, False or None for the robot's default). Bad rows and unsolved targets are
    reported (stdout with ``--json``, stderr always) and make the exit code 1.
    """
    from .progress import Progress, wanted

    batch = BatchFile(args.batch).open(cap)
    try:
        solver = _Solver(args, robot, limits, batch.width)
        rows = failures = 0
        with Progress("solving", max(batch.lines - 1, 1), enabled=wanted(args) and batch.lines > BAR_ROWS) as bar:
            for lines, values, problems in batch.rows():
                rows += len(lines)
                failures += solver.block(lines, values, problems)
                bar.advance(len(lines))
    finally:
        batch.close()
    if rows == 0:
        raise InvalidInput("batch file", batch.source, "has a header but no rows")
    return 0 if failures == 0 else 1


class _Solver:
    """Solves and writes blocks of rows of one batch (see the module docstring)."""

    def __init__(self, args, robot, limits, width: int) -> None:
        import numpy as np

        from ..methods import REGISTRY, default_guess
        from ..paper.tables import PAPER_GUESS_DEG

        self.args, self.robot, self.limits, self.width = args, robot, limits, width
        self.spec = REGISTRY[args.method]
        opts = self.spec.make_options(None, tol=args.tol, max_iter=args.max_iter, respect_limits=limits,
                                      limits_default=robot.respect_limits)
        self.opts = opts
        self.fast = args.method == "newton" and robot.links is not None and not opts.respect_limits
        self.fast_family = _family_fast(robot, opts, args.method)
        # the seeds [deg] of rows without their own (as the whole-file path): --guess, else solve_all's default
        self.guess = None if args.guess is None else np.array(args.guess, dtype=float)
        default = np.array(PAPER_GUESS_DEG) if robot.links is not None else np.degrees(default_guess(robot))
        self.default = default if self.guess is None else self.guess
        self.writer = _Writer(robot, args.json)

    def block(self, lines, values, problems) -> int:
        """Solve and write one block; the number of its rows not solved."""
        import numpy as np

        from ..methods import solve_all

        n = len(values)
        targets = np.ascontiguousarray(values[:, :3])
        own = values[:, 3:] if self.width == 7 else None
        seeds = own if own is not None else (None if self.guess is None else np.broadcast_to(self.guess, (n, 4)))
        good = list(lines) if problems is None else [line for line, p in zip(lines, problems) if p is None]
        done = np.zeros(n, dtype=bool)
        fast_lines = iter(())
        if self.fast and n:
            seeds_rad = np.radians(np.broadcast_to(self.default, (n, 4)) if seeds is None else seeds)
            done, q, iterations, residual, branch, pitch = _fast_newton(self.robot, self.spec, self.opts, targets,
                                                                        seeds_rad)
            fast_lines = iter(self.writer.solved(self.spec.name, np.asarray(good)[done].tolist(), targets[done], q,
                                                 iterations, residual, branch, pitch))
        elif self.fast_family and n:
            seeds_rad = np.radians(np.broadcast_to(self.default, (n, 4)) if seeds is None else seeds)
            done, q, iterations, residual, branch, pitch = _fast_family(self.robot, self.spec, targets, seeds_rad,
                                                                        self.spec.name == "min-norm")
            fast_lines = iter(self.writer.solved(self.spec.name, np.asarray(good)[done].tolist(), targets[done], q,
                                                 iterations, residual, branch, pitch))
        rest = np.flatnonzero(~done)
        results = iter(solve_all(self.robot, targets[rest], method=self.spec.name,
                                 guesses_deg=None if seeds is None else seeds[rest], tol=self.args.tol,
                                 max_iter=self.args.max_iter, respect_limits=self.limits) if len(rest) else ())
        if problems is None and done.all():  # the common block: straight from the arrays to the output
            _write(sys.stdout, fast_lines)
            return 0
        out: list[str] = []
        err: list[str] = []
        failures, k = 0, 0
        for position, line in enumerate(lines):
            problem = None if problems is None else problems[position]
            if problem is not None:
                failures += 1
                self.writer.failed(problem, "InvalidInput", line, out, err)
                continue
            if done[k]:
                out.append(next(fast_lines))
            else:
                result = next(results)
                if isinstance(result, RrrrPinError):
                    failures += 1
                    self.writer.failed(f"line {line}: {result}", type(result).__name__, line, out, err)
                elif not self.writer.result(result, line, out, err):
                    failures += 1
            k += 1
            if len(out) >= PIECE:
                _write(sys.stdout, out)
                out.clear()
        _write(sys.stdout, out)
        _write(sys.stderr, err)
        return failures


def _write(stream, lines) -> None:
    """Write ``lines`` (an iterable of str), each ended by a newline, PIECE lines at a time."""
    from itertools import islice

    it = iter(lines)
    while piece := list(islice(it, PIECE)):
        stream.write("\n".join(piece) + "\n")
