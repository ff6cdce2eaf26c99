"""Paths inside the joint limits: every point of every policy inside the URDF's own limits, ``limit`` breaks
confirmed by brute force, the start posture kept, ``--time`` never across a limit break.

Truth is independent of the path code: the limits are the Pinocchio model's ``lowerPositionLimit`` /
``upperPositionLimit``, positions Pinocchio's FK, and a limit break is checked by a dense pitch scan of
``family.members`` (no in-limit member near the previous point there).
"""

from __future__ import annotations

import json
import math
import tempfile
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from arms import OPEN_MANIPULATOR_X, random_arm_urdf
from hypothesis import given, settings
from hypothesis import strategies as st

import rrrr_pin as rp
from rrrr_pin.cli import main
from rrrr_pin.path import DEFAULT_MAX_JOINT_STEP, line_path, solve_robot_path

OMX_LINE = ["line", "0.2", "-0.1", "0.2", "0.2", "0.1", "0.2", "--urdf", str(OPEN_MANIPULATOR_X),
            "--frame", "end_effector_link"]
SCAN = 7200  # pitches in a brute-force scan (0.05 deg apart)


def _fk(robot, q) -> np.ndarray:
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, np.asarray(q, dtype=float))
    return data.oMf[robot.frame_id].translation.copy()


def _assert_inside(robot, solution, tol_m=1e-9):
    lo, hi = robot.model.lowerPositionLimit, robot.model.upperPositionLimit
    for i in np.nonzero(solution.reachable)[0]:
        q = solution.q[i]
        assert np.all(q >= lo) and np.all(q <= hi), (i, np.degrees(q), np.degrees(lo), np.degrees(hi))
        assert np.linalg.norm(_fk(robot, q) - solution.targets[i]) < tol_m, i


def _wrapped(d):
    return np.arctan2(np.sin(d), np.cos(d))


def _scan(family, point, prev4):
    """The in-limit members at SCAN pitches: (count, the smallest ||wrap(q - prev4)|| [rad])."""
    count, nearest = 0, math.inf
    for phi in np.linspace(-math.pi, math.pi, SCAN, endpoint=False):
        for q in family.members(point, float(phi), seed4=prev4).values():
            count += 1
            nearest = min(nearest, float(np.linalg.norm(_wrapped(q - prev4))))
    return count, nearest


def _check_limit_breaks(robot, solution):
    """Each ``limit`` break against a dense pitch scan at its point (prev: the last solved point before it)."""
    family = robot.family
    for b in solution.breaks:
        if b.kind != "limit":
            continue
        assert b.joint in robot.joint_names
        point = family.to_base(solution.targets[b.index])
        before = np.nonzero(solution.reachable[:b.index])[0]
        prev4 = family.arm_q(solution.q[before[-1]]) if len(before) else family.arm_q(solution.seed)
        count, nearest = _scan(family, point, prev4)
        if not solution.reachable[b.index]:  # no in-limit member at all
            assert count == 0, (b.message, count)
        else:  # every in-limit member is farther than the threshold from the previous point
            assert nearest > DEFAULT_MAX_JOINT_STEP * (1 - 1e-9), (b.message, math.degrees(nearest))


def test_omx_table_top_line_keeps_the_limits_and_the_posture(capsys):
    code = main(["path", *OMX_LINE, "--time", "--json"])
    out, err = capsys.readouterr()
    assert code == 0, err
    obj = json.loads(out)
    robot = rp.load(OPEN_MANIPULATOR_X, frame="end_effector_link")
    lo, hi = robot.model.lowerPositionLimit, robot.model.upperPositionLimit
    q = np.radians([p["q_deg"] for p in obj["points"]])
    assert len(q) == 100 and obj["breaks"] == [] and obj["duration_s"] > 0
    assert np.all(q >= lo) and np.all(q <= hi)
    for row, p in zip(q, obj["points"], strict=True):
        assert np.linalg.norm(_fk(robot, row) - p["target"]) < 1e-9
    # the posture it starts in: the gripper (the tool frame's x axis) points forward and not up
    data = robot.model.createData()
    for row in q[[0, 50, 99]]:
        pin.framesForwardKinematics(robot.model, data, row)
        tool = data.oMf[robot.frame_id]
        axis = tool.rotation[:, 0]
        radial = tool.translation[:2] / np.linalg.norm(tool.translation[:2])
        assert axis[:2] @ radial > 0.9 and axis[2] <= 0.2, axis


@pytest.mark.parametrize("policy", ["smooth", "min-motion", "constant"])
def test_omx_line_every_policy_inside(policy):
    robot = rp.load(OPEN_MANIPULATOR_X, frame="end_effector_link")
    solution = solve_robot_path(robot, line_path([0.2, -0.1, 0.2], [0.2, 0.1, 0.2], steps=100), pitch_policy=policy)
    _assert_inside(robot, solution)
    assert not [b for b in solution.breaks if b.kind in ("limit", "jump")]
    free = solve_robot_path(robot, line_path([0.2, -0.1, 0.2], [0.2, 0.1, 0.2], steps=100), pitch_policy=policy,
                            respect_limits=False)
    assert free.reachable.all()


def test_limit_break_exits_one_and_is_not_timed(capsys):
    # from behind the base to the front, low: joint 3 cannot fold the elbow on that far inside its limits
    argv = ["line", "-0.052", "0.08", "0.09", "0.226", "0.092", "0.116", "--urdf", str(OPEN_MANIPULATOR_X),
            "--frame", "end_effector_link", "--steps", "60"]
    code = main(["path", *argv, "--time", "--json"])
    out, err = capsys.readouterr()
    obj = json.loads(out)
    limit = [b for b in obj["breaks"] if b["kind"] == "limit"]
    assert limit and code == 1 and "limit break" in err
    assert {"index", "kind", "message", "joint"} <= set(limit[0]) and limit[0]["joint"] in limit[0]["message"]
    assert "duration_s" not in obj and "not timed" in obj["time_refused"]
    assert all("t" not in p for p in obj["points"])
    code = main(["path", *argv, "--time"])
    out, _ = capsys.readouterr()
    assert code == 1 and "[limit]" in out and "not timed" in out
    robot = rp.load(OPEN_MANIPULATOR_X, frame="end_effector_link")
    solution = solve_robot_path(robot, line_path([-0.052, 0.08, 0.09], [0.226, 0.092, 0.116], steps=60))
    assert [b.joint for b in solution.breaks if b.kind == "limit"] == ["joint3"]
    _assert_inside(robot, solution)
    _check_limit_breaks(robot, solution)


def test_plot_draws_the_limits(tmp_path, capsys):
    plain, limited = tmp_path / "a.svg", tmp_path / "b.svg"
    assert main(["path", *OMX_LINE, "--no-check", "--ignore-limits", "--plot", str(plain)]) == 0
    assert main(["path", *OMX_LINE, "--no-check", "--plot", str(limited)]) == 0
    capsys.readouterr()
    assert "q4 limits" in limited.read_text() and "q4 limits" not in plain.read_text()


def _random_robot(seed: int):
    xml, frame = random_arm_urdf(np.random.default_rng(seed))
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "arm.urdf"
        path.write_text(xml)
        return rp.load(path, frame=frame)


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 10_000), ends=st.integers(0, 2**32 - 1),
       policy=st.sampled_from(["smooth", "min-motion", "constant"]))
def test_random_arms_random_in_limit_lines(seed, ends, policy):
    robot = _random_robot(seed)
    family = robot.family
    rng = np.random.default_rng(ends)
    lo, hi = robot.model.lowerPositionLimit, robot.model.upperPositionLimit
    qa, qb = (rng.uniform(lo, hi) for _ in range(2))
    solution = solve_robot_path(robot, line_path(_fk(robot, qa), _fk(robot, qb), steps=40), pitch_policy=policy)
    assert family.has_limits
    _assert_inside(robot, solution)
    _check_limit_breaks(robot, solution)
    unsolved = ~solution.reachable
    assert all(any(b.kind in ("limit", "unreachable") and b.index <= i <= (b.last_index or b.index)
                   for b in solution.breaks) for i in np.nonzero(unsolved)[0])


def test_constant_pitch_outside_the_limits_rides_the_nearest_in_limit_pitch():
    robot = rp.load(OPEN_MANIPULATOR_X, frame="end_effector_link")
    family = robot.family
    targets = line_path([0.2, -0.1, 0.2], [0.2, 0.1, 0.2], steps=30)
    solution = solve_robot_path(robot, targets, pitch_policy="constant", pitch=math.radians(120.0))
    _assert_inside(robot, solution)
    assert [b.kind for b in solution.breaks] == ["pitch"]  # said once, no branch flips
    scan = np.radians(np.arange(-180.0, 180.0, 0.05))
    for i in (0, 15, 29):
        point = family.to_base(targets[i])
        inside = [phi for phi in scan if solution.branch[i] in family.members(point, float(phi))]
        nearest = min(inside, key=lambda phi: abs(_wrapped(phi - math.radians(120.0))))
        assert abs(_wrapped(solution.pitch[i] - nearest)) < math.radians(0.06), (i, math.degrees(nearest))
