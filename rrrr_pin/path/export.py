"""A solved path as text to save (:func:`trajectory_csv`).

Re-exported by :mod:`rrrr_pin.path`. The solution is in radians and metres; the CSV in
degrees and metres.
"""

from __future__ import annotations

import csv
import io
import math

from .result import PathSolution

__all__ = ["trajectory_csv"]


def _deg(values) -> list[float]:
    return [math.degrees(float(v)) for v in values]


def trajectory_csv(solution: PathSolution, *, timed=None) -> str:
    """The trajectory as CSV text: target [m], q [deg], branch, pitch and joint step [deg].

    One row per point with the header ``index,x,y,z,q1_deg,...,q4_deg,shoulder,elbow,
    pitch_deg,joint_step_deg``, and with ``timed`` (a :class:`~rrrr_pin.path.timing.TimedPath`)
    the columns ``t,qd1_deg,...`` [s, deg/s] after them; an unreachable point keeps its index
    and target, its other cells empty. Floats are written with ``repr`` (they read back exactly).
    """
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    nq = solution.q.shape[1]
    joints = [f"q{k + 1}_deg" for k in range(nq)]
    extra = [] if timed is None else ["t", *(f"qd{k + 1}_deg" for k in range(nq))]
    writer.writerow(["index", "x", "y", "z", *joints, "shoulder", "elbow",
                     "pitch_deg", "joint_step_deg", *extra])
    for i, target in enumerate(solution.targets):
        row = [i, *(repr(float(v)) for v in target)]
        if solution.reachable[i]:
            b = solution.branch[i]
            row += [repr(v) for v in _deg(solution.q[i])] + [b.shoulder, b.elbow,
                                                              repr(math.degrees(solution.pitch[i])),
                                                              repr(math.degrees(solution.joint_step[i]))]
            if timed is not None:
                row += [repr(float(timed.t[i]))] + [repr(v) for v in _deg(timed.qd[i])]
        else:
            row += [""] * (len(joints) + 4 + len(extra))
        writer.writerow(row)
    return out.getvalue()
