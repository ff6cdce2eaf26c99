"""``tool_offset`` / ``--tool-offset``: the point at an offset from the tool frame is what reaches the target.

Truth is Pinocchio on the unmodified file: the target is ``oMf[tool] . act(offset)`` at a random q
inside the file's limits, and every answer is judged by that same expression at the answer's q.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from arms import OPEN_MANIPULATOR_X

import rrrr_pin
from rrrr_pin.cli import main
from rrrr_pin.errors import InvalidInput, OutsideArmClass
from rrrr_pin.methods import solve

SO100 = Path(__file__).resolve().parent / "data" / "so100_old_calibration.urdf"
METHODS = ("newton", "closest", "min-norm")


def _full(path):
    model = pin.buildModelFromUrdf(str(path))
    return model, model.createData()


def _tool_frame(full: pin.Model, name: str) -> int:
    return int(full.getFrameId(name, pin.FrameType.BODY) if full.existFrame(name, pin.FrameType.BODY)
               else full.getFrameId(name))


def _q_full(full: pin.Model, robot, q) -> np.ndarray:
    q_full = pin.neutral(full)
    for name, value in [*robot.locked.items(), *zip(robot.joint_names, q, strict=True)]:
        q_full[full.joints[full.getJointId(name)].idx_q] = value
    return q_full


def _offset_point(full, data, robot, q, frame: str, offset) -> np.ndarray:
    """Pinocchio on the unmodified file: the tool frame's placement applied to ``offset`` [m]."""
    pin.framesForwardKinematics(full, data, _q_full(full, robot, q))
    return data.oMf[_tool_frame(full, frame)].act(np.asarray(offset, dtype=float))


def _in_file_limits(full, robot, q) -> bool:
    q_full = _q_full(full, robot, q)
    return bool(np.all(q_full >= full.lowerPositionLimit - 1e-12) and np.all(q_full <= full.upperPositionLimit + 1e-12))


def _roll_axis_in_tool_frame(full, data, frame: str) -> np.ndarray:
    """The SO-100's wrist-roll axis, in the gripper frame (from Pinocchio's joint Jacobian at neutral)."""
    q = pin.neutral(full)
    pin.computeJointJacobians(full, data, q)
    pin.framesForwardKinematics(full, data, q)
    j = full.getJointId("wrist_roll")
    local = pin.getJointJacobian(full, data, j, pin.ReferenceFrame.LOCAL)[3:, full.joints[j].idx_v]
    axis = data.oMi[j].rotation @ local
    return data.oMf[_tool_frame(full, frame)].rotation.T @ axis


def _cases():
    full, data = _full(SO100)
    axis = _roll_axis_in_tool_frame(full, data, "gripper")
    yield "so100_along_roll", SO100, "gripper", tuple((0.04 * axis).tolist())
    yield "so100_along_roll_back", SO100, "gripper", tuple((-0.02 * axis).tolist())
    yield "omx_xyz", OPEN_MANIPULATOR_X, "end_effector_link", (0.03, 0.01, -0.02)
    yield "omx_lateral", OPEN_MANIPULATOR_X, "end_effector_link", (0.0, 0.025, 0.0)


CASES = list(_cases())


@pytest.mark.parametrize(("name", "path", "frame", "offset"), CASES, ids=[c[0] for c in CASES])
def test_every_method_brings_the_offset_point_to_the_target(name, path, frame, offset):
    full, data = _full(path)
    robot = rrrr_pin.load(path, frame=frame, tool_offset=offset)
    assert robot.family is not None, robot.arm_error  # an offset along the roll axis keeps the arm in the class
    assert robot.tool_offset == pytest.approx(offset, abs=0) and robot.frame_name == frame + "+offset"
    rng = np.random.default_rng(11)
    lo, hi = robot.model.lowerPositionLimit, robot.model.upperPositionLimit
    for _ in range(12):
        q_true = rng.uniform(np.maximum(lo, -math.pi), np.minimum(hi, math.pi))
        q_true[[k for k, n in enumerate(robot.joint_names) if n in robot.held]] = 0.0
        target = _offset_point(full, data, robot, q_true, frame, offset)
        for method in METHODS:
            result = solve(robot, target, method=method)
            assert result.converged and result.validated, (method, target, result.status)
            assert np.linalg.norm(_offset_point(full, data, robot, result.q, frame, offset) - target) < 1e-9, method
            assert _in_file_limits(full, robot, result.q), method


@pytest.mark.parametrize(("name", "path", "frame", "offset"), CASES, ids=[c[0] for c in CASES])
def test_fk_with_a_tool_offset_is_pinocchios_placement_applied_to_it(name, path, frame, offset, capsys):
    full, data = _full(path)
    robot = rrrr_pin.load(path, frame=frame)
    q_deg = np.degrees(np.random.default_rng(5).uniform(-0.8, 0.8, robot.model.nq))
    code = main(["fk", *map(str, q_deg), "--urdf", str(path), "--frame", frame, "--tool-offset", *map(repr, offset),
                 "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0 and out["tool_offset_m"] == list(offset)
    truth = _offset_point(full, data, robot, np.radians(q_deg), frame, offset)
    assert np.linalg.norm(np.array(out["position"]) - truth) < 1e-12


def test_solve_json_reports_the_offset_and_the_point_reaches_the_target(capsys):
    full, data = _full(OPEN_MANIPULATOR_X)
    offset = (0.03, 0.01, -0.02)
    robot = rrrr_pin.load(OPEN_MANIPULATOR_X, frame="end_effector_link")
    target = _offset_point(full, data, robot, np.array([0.3, -0.2, 0.4, 0.1]), "end_effector_link", offset)
    argv = ["solve", *map(repr, target.tolist()), "--urdf", str(OPEN_MANIPULATOR_X), "--frame", "end_effector_link"]
    assert main([*argv, "--tool-offset", *map(repr, offset), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["tool_offset_m"] == list(offset) and out["converged"] and out["validated"]
    assert np.linalg.norm(_offset_point(full, data, robot, out["q_rad"], "end_effector_link", offset) - target) < 1e-9
    assert main([*argv, "--json"]) == 0  # without an offset: the same field, zeros; the frame itself solved
    out = json.loads(capsys.readouterr().out)
    assert out["tool_offset_m"] == [0.0, 0.0, 0.0]
    reached = _offset_point(full, data, robot, out["q_rad"], "end_effector_link", (0, 0, 0))
    assert np.linalg.norm(reached - target) < 1e-9


def test_an_offset_off_the_roll_axis_makes_the_roll_move_the_point():
    full, data = _full(SO100)
    axis = _roll_axis_in_tool_frame(full, data, "gripper")
    side = np.cross(axis, [1.0, 0.0, 0.0] if abs(axis[0]) < 0.9 else [0.0, 1.0, 0.0])
    offset = tuple((0.03 * axis + 0.02 * side / np.linalg.norm(side)).tolist())
    robot = rrrr_pin.load(SO100, frame="gripper", tool_offset=offset)
    assert robot.family is None and isinstance(robot.arm_error, OutsideArmClass)
    assert robot.arm_error.test == "four joints that move the tool" and "wrist_roll" in str(robot.arm_error)
    with pytest.raises(OutsideArmClass):
        solve(robot, robot.model.frames[robot.frame_id].placement.translation, method="closest")
    q_true = np.array([0.3, -0.4, 0.5, 0.2, 0.7])
    target = _offset_point(full, data, robot, q_true, "gripper", offset)
    found = solve(robot, target)  # newton on the five joints still reaches it
    assert found.converged and np.linalg.norm(_offset_point(full, data, robot, found.q, "gripper", offset)
                                              - target) < 1e-9
    locked = rrrr_pin.load(SO100, frame="gripper", tool_offset=offset, lock={"wrist_roll": 0.7})
    assert locked.family is not None  # locking the roll, as the verdict says, brings the class back
    target = _offset_point(full, data, locked, q_true[:4], "gripper", offset)
    for method in METHODS:
        result = solve(locked, target, method=method)
        assert result.converged and result.validated, method
        assert np.linalg.norm(_offset_point(full, data, locked, result.q, "gripper", offset) - target) < 1e-9


def test_the_paper_arm_with_an_offset_is_solved_as_a_urdf_arm():
    offset = (0.2, 0.0, 0.1)
    robot = rrrr_pin.load(tool_offset=offset)
    plain = rrrr_pin.load()
    assert robot.links is None and robot.family is not None
    q = np.array([0.3, 0.4, -0.5, 0.6])
    data = plain.model.createData()
    pin.framesForwardKinematics(plain.model, data, q)
    target = data.oMf[plain.frame_id].act(np.array(offset))
    for method in METHODS:
        result = solve(robot, target, method=method)
        pin.framesForwardKinematics(plain.model, data, result.q)
        assert result.converged and np.linalg.norm(data.oMf[plain.frame_id].act(np.array(offset)) - target) < 1e-9


def test_a_zero_offset_is_the_frame_itself():
    robot = rrrr_pin.load(OPEN_MANIPULATOR_X, frame="end_effector_link", tool_offset=(0, 0.0, 0))
    assert robot.frame_name == "end_effector_link" and robot.tool_offset == (0.0, 0.0, 0.0)


@pytest.mark.parametrize("bad", [(0.0, math.nan, 0.0), (math.inf, 0, 0), (0.1, 0.2), (1, 2, 3, 4), "0 0 1",
                                 (0, "1", 0), (True, 0, 0), (0, 11.0, 0), None])
def test_a_bad_offset_is_refused_naming_it(bad):
    if bad is None:  # None is the default (no offset): not bad
        assert rrrr_pin.load(OPEN_MANIPULATOR_X, frame="end_effector_link", tool_offset=None).tool_offset == (0, 0, 0)
        return
    with pytest.raises(InvalidInput) as info:
        rrrr_pin.load(OPEN_MANIPULATOR_X, frame="end_effector_link", tool_offset=bad)
    assert info.value.what == "tool offset" and repr(bad)[:8] in str(info.value)


@pytest.mark.parametrize("values", [("0", "nan", "0"), ("0", "11", "0"), ("0", "1"), ("0", "x", "0")])
def test_a_bad_offset_at_the_cli_exits_2(values, capsys):
    code = main(["solve", "0.2", "0.1", "0.25", "--urdf", str(OPEN_MANIPULATOR_X), "--frame", "end_effector_link",
                 "--tool-offset", *values])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("error: ") and "tool" in err and "offset" in err


def test_path_and_view_take_the_shared_option(tmp_path, capsys):
    full, data = _full(OPEN_MANIPULATOR_X)
    offset = (0.03, 0.0, 0.01)
    robot = rrrr_pin.load(OPEN_MANIPULATOR_X, frame="end_effector_link")
    arm = ["--urdf", str(OPEN_MANIPULATOR_X), "--frame", "end_effector_link", "--tool-offset", *map(repr, offset)]
    assert main(["path", "line", "0.2", "-0.05", "0.2", "0.2", "0.05", "0.2", *arm, "--steps", "10", "--json"]) == 0
    points = json.loads(capsys.readouterr().out)["points"]
    assert len(points) == 10
    for point in points:
        reached = _offset_point(full, data, robot, np.radians(point["q_deg"]), "end_effector_link", offset)
        assert np.linalg.norm(reached - point["target"]) < 1e-9
    page = tmp_path / "view.html"
    assert main(["view", "0.2", "0.1", "0.25", *arm, "--method", "min-norm", "--html", str(page)]) == 0
    assert page.stat().st_size > 0
