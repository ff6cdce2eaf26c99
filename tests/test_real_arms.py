"""Real arms as users get them (issue 21): URDFs written after upstream patterns, checked against Pinocchio on the file.

* tests/data/so100_old_calibration.urdf: the SO-100 "old calibration" pattern, a link and a joint both named
  ``gripper``, rpy values rounded, meshes missing;
* tests/data/wx250_like.urdf: an Interbotix WidowX-250 pattern, five joints (a wrist roll after the four arm
  joints), a continuous gripper joint and a mimic finger off the chain;
* tests/data/koch_v1_like.urdf: a Koch v1.0 pattern, every arm joint continuous (Pinocchio: cos, sin).

The truth is Pinocchio's FK on the file itself (the link frame of the tool's name), never rrrr-pin's own model.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from rrrr_pin import solve, solve_all
from rrrr_pin.cli import main
from rrrr_pin.errors import InvalidURDF
from rrrr_pin.robot.model import load

DATA = Path(__file__).resolve().parent / "data"
SO100 = DATA / "so100_old_calibration.urdf"
WX250 = DATA / "wx250_like.urdf"
WX250_TOOL = "wx250/ee_gripper_link"
SO100_JOINTS = ("shoulder_pan", "shoulder_lift", "elbow_flex", "wrist_flex", "wrist_roll")
WX250_JOINTS = ("waist", "shoulder", "elbow", "wrist_angle", "wrist_rotate")
KOCH = DATA / "koch_v1_like.urdf"
KOCH_JOINTS = ("shoulder_pan", "shoulder_lift", "elbow_flex", "wrist_flex", "wrist_roll")


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def file_fk(path, values: dict[str, float], frame: str) -> np.ndarray:
    """Pinocchio on the file: the position [m] of link ``frame`` (else its joint frame) at joint values [rad]."""
    model = pin.buildModelFromUrdf(str(path))
    q = pin.neutral(model)
    for name, value in values.items():
        joint = model.joints[model.getJointId(name)]
        if joint.nq == 2:  # a continuous joint: (cos, sin)
            q[joint.idx_q : joint.idx_q + 2] = math.cos(value), math.sin(value)
        else:
            q[joint.idx_q] = value
    kind = pin.FrameType.BODY if model.existFrame(frame, pin.FrameType.BODY) else pin.FrameType.JOINT
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    return data.oMf[model.getFrameId(frame, kind)].translation.copy()


def in_limit_q(robot, rng) -> np.ndarray:
    return rng.uniform(robot.model.lowerPositionLimit, robot.model.upperPositionLimit)


def within_limits(robot, q) -> bool:
    return bool(np.all(q >= robot.model.lowerPositionLimit - 1e-12) and np.all(q <= robot.model.upperPositionLimit
                                                                                 + 1e-12))


# --- 1. a link and a joint of one name (SO-100 old calibration) -------------------------------------------------

def test_so100_loads_and_its_tool_frame_is_the_link():
    robot = load(SO100, frame="gripper")
    assert robot.joint_names == SO100_JOINTS and robot.held == ("wrist_roll",)
    assert robot.arm is not None and robot.arm.names == SO100_JOINTS[:4]
    assert robot.model.frames[robot.frame_id].type == pin.FrameType.BODY
    assert robot.geometry_note is not None and "Base.stl" in robot.geometry_note  # meshes missing: drawn links
    rng = np.random.default_rng(3)
    data = robot.model.createData()
    for _ in range(20):
        q = in_limit_q(robot, rng)
        pin.framesForwardKinematics(robot.model, data, q)
        truth = file_fk(SO100, dict(zip(SO100_JOINTS, q, strict=True)), "gripper")
        assert np.linalg.norm(data.oMf[robot.frame_id].translation - truth) < 1e-12
    # the joint "gripper" (the jaw) is a frame of its own, not the tool
    jaw = load(SO100, frame="jaw")
    assert jaw.joint_names == SO100_JOINTS + ("gripper",)


@pytest.mark.parametrize("method", ["newton", "closest", "min-norm"])
def test_so100_every_method_on_the_command_line(capsys, method):
    robot = load(SO100, frame="gripper")
    rng = np.random.default_rng(11)
    for _ in range(3):
        q_true = in_limit_q(robot, rng)
        target = file_fk(SO100, dict(zip(SO100_JOINTS, q_true, strict=True)), "gripper")
        code, out, err = run(capsys, "solve", *target, "--urdf", SO100, "--frame", "gripper", "--method", method,
                             "--json")
        assert code == 0, err
        assert "note: --frame gripper is the link 'gripper'" in err
        obj = json.loads(out)
        assert tuple(obj["joint_names"]) == SO100_JOINTS
        q = np.array(obj["q_rad"])
        assert within_limits(robot, q) and q[4] == 0.0
        reached = file_fk(SO100, dict(zip(SO100_JOINTS, q, strict=True)), "gripper")
        assert np.linalg.norm(reached - target) < 1e-9


@pytest.mark.parametrize("command", [("urdf",), ("fk", "0.1", "0.2", "0.3", "0.4", "0.5")])
def test_so100_other_commands_exit_zero(capsys, command):
    code, out, err = run(capsys, *command, "--urdf", SO100, "--frame", "gripper")
    assert code == 0, err
    assert "internal error" not in err


def _renamed_roll(tmp_path) -> Path:
    """The SO-100 with its wrist roll joint named "wrist", like the link it moves from (a name shared on the chain)."""
    path = tmp_path / "so100_wrist.urdf"
    path.write_text(SO100.read_text().replace('joint name="wrist_roll"', 'joint name="wrist"'))
    return path


def test_a_chain_joint_named_like_a_link_is_solved_held_and_locked(tmp_path):
    path = _renamed_roll(tmp_path)
    robot = load(path, frame="gripper")
    assert robot.joint_names == SO100_JOINTS[:4] + ("wrist",) and robot.held == ("wrist",)
    names = SO100_JOINTS[:4] + ("wrist",)
    q_true = np.array([0.3, 0.4, -0.5, 0.6, 1.0])
    target = file_fk(path, dict(zip(names, q_true, strict=True)), "gripper")
    for method in ("newton", "closest"):
        found = solve(robot, target, method=method)
        assert found.q[4] == 0.0
        assert np.linalg.norm(file_fk(path, dict(zip(names, found.q, strict=True)), "gripper") - target) < 1e-9
    locked = load(path, frame="gripper", lock={"wrist": 0.7})
    assert locked.joint_names == SO100_JOINTS[:4] and locked.locked == {"wrist": 0.7}
    found = solve(locked, target, method="min-norm")
    values = dict(zip(SO100_JOINTS[:4], found.q, strict=True)) | {"wrist": 0.7}
    assert np.linalg.norm(file_fk(path, values, "gripper") - target) < 1e-9


@pytest.mark.parametrize("error", [RuntimeError, ValueError, IndexError])
def test_pinocchio_errors_at_load_are_invalid_urdf(monkeypatch, capsys, error):
    def refuse(*args, **kwargs):
        raise error("Several frames match the filter (a stand-in for any Pinocchio refusal)")

    monkeypatch.setattr(pin, "buildReducedModel", refuse)
    with pytest.raises(InvalidURDF) as caught:
        load(SO100, frame="gripper")
    assert caught.value.source == str(SO100) and "Several frames match the filter" in str(caught.value)
    code, out, err = run(capsys, "solve", "0.1", "0", "0.1", "--urdf", SO100, "--frame", "gripper")
    assert code == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: URDF") and str(SO100) in lines[0]


# --- 2. held joints stay at neutral in every answer ------------------------------------------------------------

def _wx250_targets(robot, n, seed):
    rng = np.random.default_rng(seed)
    qs = [in_limit_q(robot, rng) for _ in range(n)]
    return qs, [file_fk(WX250, dict(zip(WX250_JOINTS, q, strict=True)), WX250_TOOL) for q in qs]


def test_newton_keeps_the_held_wrist_roll_exactly_at_neutral():
    robot = load(WX250, frame=WX250_TOOL)
    assert robot.joint_names == WX250_JOINTS and robot.held == ("wrist_rotate",)
    _, targets = _wx250_targets(robot, 300, 5)
    reached = 0
    for target in targets:
        found = solve(robot, target, method="newton")
        assert found.q[4] == 0.0 and within_limits(robot, found.q)
        error = np.linalg.norm(file_fk(WX250, dict(zip(WX250_JOINTS, found.q, strict=True)), WX250_TOOL) - target)
        assert abs(error - found.residual) < 1e-12
        if found.converged:
            assert error < 1e-9
            reached += 1
    assert reached >= 0.95 * len(targets)  # 288 of 300: the misses are targets behind the base (restart luck)


def test_every_method_and_every_entry_point_keeps_the_held_roll():
    robot = load(WX250, frame=WX250_TOOL)
    _, targets = _wx250_targets(robot, 20, 6)
    guess = np.array([0.1, 0.2, 0.3, 0.4, 1.5])  # a guess that turns the roll: the answer still holds it
    for method in ("newton", "closest", "min-norm"):
        for target in targets:
            found = solve(robot, target, method=method, guess=guess if method != "min-norm" else None)
            assert found.q[4] == 0.0, method
            assert found.residual < 1e-9, method
    recorded = solve(robot, targets[0], method="newton", guess=guess, record=True)
    assert recorded.iterates is not None and np.all(recorded.iterates[:, 4] == 0.0)
    for found in solve_all(robot, np.array(targets), method="newton"):
        assert found.q[4] == 0.0
    for method in ("newton", "closest", "min-norm"):  # the redundancy fixed: a pitch, a branch
        for fixed in ({"pitch": 0.3}, {"branch": "front,up"}):
            found = solve(robot, [0.3, 0.1, 0.2], method=method, **fixed)
            assert found.q[4] == 0.0 and found.residual < 1e-9, (method, fixed)


def test_the_cli_says_the_roll_is_held_and_holds_it(capsys):
    robot = load(WX250, frame=WX250_TOOL)
    _, targets = _wx250_targets(robot, 3, 7)
    for target in targets:
        code, out, err = run(capsys, "solve", *target, "--urdf", WX250, "--frame", WX250_TOOL, "--json")
        assert code == 0, err
        assert "note: held at neutral by every method: wrist_rotate" in err
        assert json.loads(out)["q_rad"][4] == 0.0


# --- 3. notes for the tool's chain only; --package-dir naming the package -------------------------------------

def test_no_mimic_note_for_a_gripper_off_the_chain(capsys):
    code, _, err = run(capsys, "solve", "0.3", "0.1", "0.2", "--urdf", WX250, "--frame", WX250_TOOL)
    assert code == 0, err
    assert "mimic" not in err


def test_a_mimic_joint_on_the_chain_gets_the_note(tmp_path, capsys):
    path = tmp_path / "wx250_mimic.urdf"
    text = WX250.read_text()
    wrist = text.index('<joint name="wrist_angle"')
    end = text.index("</joint>", wrist)
    path.write_text(text[:end] + '<mimic joint="elbow" multiplier="-1"/>' + text[end:])
    code, _, err = run(capsys, "solve", "0.3", "0.1", "0.2", "--urdf", path, "--frame", WX250_TOOL)
    assert code == 0, err
    assert "note: mimic joints are treated as independent joints: wrist_angle" in err.splitlines()
    assert "right_finger" not in err


_STL = """solid tiny
facet normal 0 0 1
  outer loop
    vertex 0 0 0
    vertex 0.01 0 0
    vertex 0 0.01 0
  endloop
endfacet
facet normal 0 0 -1
  outer loop
    vertex 0 0 0
    vertex 0 0.01 0
    vertex 0 0 0.01
  endloop
endfacet
endsolid tiny
"""

_MESH_ARM = """<?xml version="1.0"?>
<robot name="mesh_arm">
  <link name="base"><visual><geometry><mesh filename="package://tiny_pkg/meshes/part.stl"/></geometry></visual></link>
  <joint name="yaw" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.05"/>
    <axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <link name="l1"><visual><geometry><mesh filename="package://tiny_pkg/meshes/part.stl"/></geometry></visual></link>
  <joint name="pitch" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0.1 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <link name="l2"><visual><geometry><mesh filename="package://tiny_pkg/meshes/part.stl"/></geometry></visual></link>
  <joint name="tool_joint" type="fixed"><parent link="l2"/><child link="tool"/><origin xyz="0.1 0 0"/></joint>
  <link name="tool"/>
</robot>
"""


def _mesh_package(tmp_path, urdf_folder: str) -> tuple[Path, Path]:
    """(package folder, URDF path): tmp/tiny_pkg/meshes/part.stl and the URDF in tmp/``urdf_folder``."""
    package = tmp_path / "tiny_pkg"
    (package / "meshes").mkdir(parents=True)
    (package / "meshes" / "part.stl").write_text(_STL)
    urdf = tmp_path / urdf_folder / "arm.urdf"
    urdf.parent.mkdir(parents=True, exist_ok=True)
    urdf.write_text(_MESH_ARM)
    return package, urdf


def _meshes(robot) -> list[str]:
    return [Path(geom.meshPath).name for geom in robot.visual_model.geometryObjects]


@pytest.mark.parametrize("which", ["package", "parent"])
def test_package_dir_may_name_the_package_or_its_parent(tmp_path, capsys, which):
    package, urdf = _mesh_package(tmp_path, "elsewhere")
    folder = package if which == "package" else package.parent
    robot = load(urdf, frame="tool", package_dirs=[folder])
    assert robot.geometry_note is None and _meshes(robot) == ["part.stl"] * 3
    code, _, err = run(capsys, "fk", "10", "20", "--urdf", urdf, "--frame", "tool",
                       "--package-dir", folder)
    assert code == 0, err
    assert "drawn" not in err
    missing = load(urdf, frame="tool", package_dirs=[tmp_path / "elsewhere"])
    assert missing.geometry_note is not None  # no folder named tiny_pkg there: the links are drawn


def test_a_urdf_inside_its_package_finds_the_meshes(tmp_path):
    _, urdf = _mesh_package(tmp_path, "tiny_pkg/urdf")
    robot = load(urdf, frame="tool")
    assert robot.geometry_note is None and _meshes(robot) == ["part.stl"] * 3


def test_the_tool_link_of_a_held_arm_reaches_what_pinocchio_says():
    """The SO-100's roll is held: FK through the file with any roll reaches the same point (it does not move it)."""
    robot = load(SO100, frame="gripper")
    base = [0.2, -0.3, 0.4, 0.5]
    points = [file_fk(SO100, dict(zip(SO100_JOINTS, [*base, roll], strict=True)), "gripper")
              for roll in (-1.5, 0.0, math.pi / 3)]
    assert np.ptp(np.array(points), axis=0).max() < 1e-12
    found = solve(robot, points[0], method="closest")
    assert found.q[4] == 0.0 and found.residual < 1e-9


def test_the_closed_forms_polish_without_moving_the_held_roll():
    """robots/lateral_arm: axes parallel to 1e-5 rad, the closed-form answers polished by Newton; the roll stays."""
    from arms import LATERAL_ARM

    robot = load(LATERAL_ARM, frame="tool")
    assert robot.held == ("wrist_roll",)
    roll = robot.joint_names.index("wrist_roll")
    rng = np.random.default_rng(8)
    data = robot.model.createData()
    polished = 0
    for _ in range(40):
        pin.framesForwardKinematics(robot.model, data, in_limit_q(robot, rng))
        target = data.oMf[robot.frame_id].translation.copy()
        for method in ("closest", "min-norm"):
            found = solve(robot, target, method=method)
            assert found.q[roll] == 0.0 and found.residual < 1e-9
            polished += found.details is not None and found.details["polish_moved_rad"] > 0.0
    assert polished > 0  # the polish ran (and moved the other joints)


# --- 4. continuous joints: one angle each ----------------------------------------------------------------------

def test_continuous_joints_are_one_angle_and_the_arm_is_of_the_class():
    robot = load(KOCH, frame="ee_link")
    assert robot.model.nq == 5 and robot.joint_names == KOCH_JOINTS and robot.held == ("wrist_roll",)
    assert robot.arm is not None and robot.arm_error is None
    assert np.all(robot.model.lowerPositionLimit == -math.pi) and np.all(robot.model.upperPositionLimit == math.pi)
    rng = np.random.default_rng(4)
    data = robot.model.createData()
    for _ in range(20):
        q = rng.uniform(-math.pi, math.pi, 5)
        pin.framesForwardKinematics(robot.model, data, q)
        truth = file_fk(KOCH, dict(zip(KOCH_JOINTS, q, strict=True)), "ee_link")
        assert np.linalg.norm(data.oMf[robot.frame_id].translation - truth) < 1e-12


@pytest.mark.parametrize("method", ["newton", "closest", "min-norm"])
def test_continuous_arm_every_method_on_the_command_line(capsys, method):
    q_true = [2.5, 0.4, -1.9, 0.8, 0.0]  # a base yaw past 90 deg, the elbow folded
    target = file_fk(KOCH, dict(zip(KOCH_JOINTS, q_true, strict=True)), "ee_link")
    code, out, err = run(capsys, "solve", *target, "--urdf", KOCH, "--frame", "ee_link", "--method", method, "--json")
    assert code == 0, err
    assert "note: continuous joints are one angle each, in [-180, 180] deg: shoulder_pan, shoulder_lift, " \
           "elbow_flex, wrist_flex" in err
    q = np.array(json.loads(out)["q_rad"])
    assert q.shape == (5,) and np.all(np.abs(q) <= math.pi) and q[4] == 0.0
    assert np.linalg.norm(file_fk(KOCH, dict(zip(KOCH_JOINTS, q, strict=True)), "ee_link") - target) < 1e-9


def test_continuous_arm_fk_takes_one_angle_per_joint(capsys):
    angles = [120.0, 30.0, -70.0, 45.0, 200.0 - 360.0]
    code, out, err = run(capsys, "fk", *angles, "--urdf", KOCH, "--frame", "ee_link", "--json")
    assert code == 0, err
    truth = file_fk(KOCH, dict(zip(KOCH_JOINTS, np.radians(angles), strict=True)), "ee_link")
    obj = json.loads(out)
    assert obj["joint_names"] == list(KOCH_JOINTS)
    assert np.linalg.norm(np.array(obj["position"]) - truth) < 1e-12
    code, _, err = run(capsys, "fk", *angles, "0", "0", "0", "--urdf", KOCH, "--frame", "ee_link")
    assert code == 2 and "internal error" not in err  # 8 values (cos/sin pairs) are not asked for


def test_a_continuous_joint_locks_at_an_angle(capsys):
    q_true = [-0.7, 0.5, -1.2, 0.3]
    roll = 30.0
    target = file_fk(KOCH, dict(zip(KOCH_JOINTS, [*q_true, math.radians(roll)], strict=True)), "ee_link")
    code, out, err = run(capsys, "solve", *target, "--urdf", KOCH, "--frame", "ee_link", "--lock", f"wrist_roll={roll}",
                         "--method", "min-norm", "--json")
    assert code == 0, err
    obj = json.loads(out)
    assert obj["locked"] == {"wrist_roll": pytest.approx(math.radians(roll))} and len(obj["q_rad"]) == 4
    values = dict(zip(KOCH_JOINTS[:4], obj["q_rad"], strict=True)) | {"wrist_roll": math.radians(roll)}
    assert np.linalg.norm(file_fk(KOCH, values, "ee_link") - target) < 1e-9
    robot = load(KOCH, frame="ee_link", lock={"shoulder_pan": 2.0})  # an arm joint locked: newton solves the rest
    assert robot.arm is None and robot.locked == {"shoulder_pan": 2.0}


def test_the_class_verdict_names_a_two_coordinate_joint():
    from rrrr_pin.errors import OutsideArmClass
    from rrrr_pin.robot.detect import detect_arm

    model = pin.buildModelFromUrdf(str(KOCH))  # Pinocchio's own reading: continuous joints with (cos, sin)
    chain = pin.buildReducedModel(model, [model.getJointId("wrist_roll"), model.getJointId("gripper")],
                                  pin.neutral(model))
    with pytest.raises(OutsideArmClass) as caught:
        detect_arm(chain, chain.getFrameId("ee_link"))
    assert caught.value.test == "four revolute joints"
    assert "shoulder_pan is continuous, as cos and sin (2 coordinates)" in caught.value.why
    assert "has four joints, not all revolute" in caught.value.why


# --- frames that nothing or one joint moves: errors or answers, never an internal error -------------------------

def test_a_frame_that_no_joint_moves_is_a_bad_input(capsys, tmp_path):
    from rrrr_pin.errors import InvalidInput

    with pytest.raises(InvalidInput, match="nothing moves it"):
        load(SO100, frame="base")
    _, urdf = _mesh_package(tmp_path, "elsewhere")
    with pytest.raises(InvalidInput, match="nothing moves it"):
        load(urdf, frame="tool", lock={"yaw": 0.0, "pitch": 0.0})
    code, out, err = run(capsys, "solve", "0.1", "0", "0.1", "--urdf", SO100, "--frame", "base")
    assert code == 2 and out == "" and err.strip().splitlines()[-1].startswith("error: frame 'base'")


def test_newton_solves_a_one_joint_chain(capsys, tmp_path):
    _, urdf = _mesh_package(tmp_path, "elsewhere")
    target = file_fk(urdf, {"yaw": 0.5}, "tool")
    code, out, err = run(capsys, "solve", *target, "--urdf", urdf, "--frame", "tool", "--lock", "pitch=0", "--json")
    assert code == 0, err
    q = json.loads(out)["q_rad"]
    assert len(q) == 1 and np.linalg.norm(file_fk(urdf, {"yaw": q[0]}, "tool") - target) < 1e-9
    code, out, err = run(capsys, "solve", "0.5", "0.5", "0.5", "--urdf", urdf, "--frame", "tool", "--lock", "pitch=0")
    assert code == 1 and "internal error" not in err  # off its circle: no solution, said so


def test_a_root_link_named_universe_loads(tmp_path):
    """Pinocchio's own root frame is "universe": a URDF root link of that name shares it, and still loads."""
    path = tmp_path / "so100_universe.urdf"
    path.write_text(SO100.read_text().replace('link name="base"', 'link name="universe"')
                    .replace('parent link="base"', 'parent link="universe"'))
    robot = load(path, frame="gripper")
    assert robot.joint_names == SO100_JOINTS
    target = file_fk(path, dict(zip(SO100_JOINTS, [0.3, 0.5, -0.4, 0.6, 0.0], strict=True)), "gripper")
    found = solve(robot, target, method="closest")
    assert np.linalg.norm(file_fk(path, dict(zip(SO100_JOINTS, found.q, strict=True)), "gripper") - target) < 1e-9


def test_reduced_model_keeps_the_link_name_and_the_joint_names():
    from rrrr_pin.robot.detect import reduced_model

    model = pin.buildModelFromUrdf(str(SO100))
    for locked in ([], [model.getJointId("gripper")], [model.getJointId("wrist_roll"), model.getJointId("gripper")]):
        reduced = reduced_model(model, locked, pin.neutral(model))
        names = [frame.name for frame in reduced.frames]
        assert len(set(names)) == len(names)  # unique, so Pinocchio can reduce it again
        assert reduced.frames[reduced.getFrameId("gripper")].type == pin.FrameType.BODY
        assert list(reduced.names) == [n for j, n in enumerate(model.names) if j not in locked]
        data, full = reduced.createData(), model.createData()
        pin.framesForwardKinematics(reduced, data, pin.neutral(reduced))
        pin.framesForwardKinematics(model, full, pin.neutral(model))
        for name in ("gripper", "jaw"):
            one = data.oMf[reduced.getFrameId(name, pin.FrameType.BODY)]
            assert np.allclose(one.homogeneous, full.oMf[model.getFrameId(name, pin.FrameType.BODY)].homogeneous)
    assert reduced_model(reduced, [], pin.neutral(reduced)).nq == reduced.nq  # and again
