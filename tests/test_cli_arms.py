"""Real arms on the command line: --urdf, --frame, --lock, the detected geometry, every method, the viewer, paths."""

from __future__ import annotations

import json
import math

import numpy as np
import pinocchio as pin
import pytest
from arms import LATERAL_ARM, OPEN_MANIPULATOR_X

from rrrr_pin.cli import main
from rrrr_pin.robot.erd import robots_dir
from rrrr_pin.robot.model import load

OMX = ["--urdf", str(OPEN_MANIPULATOR_X), "--frame", "end_effector_link"]
LATERAL = ["--urdf", str(LATERAL_ARM), "--frame", "tool"]
UR5 = str(robots_dir() / "ur_description" / "urdf" / "ur5_robot.urdf")


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def _target(urdf, frame, q, lock=None):
    robot = load(urdf, frame=frame, lock=lock)
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, np.asarray(q, dtype=float))
    return robot, data.oMf[robot.frame_id].translation.copy()


@pytest.mark.parametrize("method", ["newton", "closest", "min-norm"])
def test_open_manipulator_x_every_method_reaches_the_target_within_limits(capsys, method):
    robot, target = _target(OPEN_MANIPULATOR_X, "end_effector_link", [0.4, -0.3, 0.5, 0.2])
    code, out, err = run(capsys, "solve", *target, *OMX, "--method", method, "--json")
    assert code == 0, err
    obj = json.loads(out)
    assert obj["joint_names"] == ["joint1", "joint2", "joint3", "joint4"] and obj["locked"] == {}
    q = np.array(obj["q_rad"])
    assert np.all(q >= robot.model.lowerPositionLimit - 1e-9) and np.all(q <= robot.model.upperPositionLimit + 1e-9)
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    assert np.linalg.norm(data.oMf[robot.frame_id].translation - target) < 1e-10
    assert obj["validated"] is True
    assert np.allclose(obj["q_deg"], np.degrees(q))


def test_a_lock_is_in_degrees_and_the_output_says_so(capsys):
    robot, target = _target(LATERAL_ARM, "tool", [0.2, 0.3, -0.4, 0.1], lock={"wrist_roll": math.radians(30)})
    code, out, err = run(capsys, "solve", *target, *LATERAL, "--lock", "wrist_roll=30", "--method", "min-norm",
                         "--json")
    assert code == 0, err
    obj = json.loads(out)
    assert obj["locked"] == {"wrist_roll": pytest.approx(math.radians(30))}
    assert obj["joint_names"] == ["base_yaw", "shoulder", "elbow", "wrist_pitch"]


def test_an_unlocked_wrist_roll_is_held_and_the_output_says_so(capsys):
    _, target = _target(LATERAL_ARM, "tool", [0.2, 0.3, -0.4, 0.1, 0.0])
    code, out, err = run(capsys, "solve", *target, *LATERAL, "--method", "closest")
    assert code == 0, err
    assert "held at neutral by every method: wrist_roll" in err


def test_urdf_prints_the_detected_geometry(capsys):
    code, out, err = run(capsys, "urdf", *OMX)
    assert code == 0, err
    assert "joint2" in out and "0.130231" in out and "0.124" in out and "0.126" in out and "h0 = 0.0595 m" in out


def test_ur5_newton_works_and_the_closed_forms_say_why_not(capsys):
    robot, target = _target(UR5, "tool0", [0.3, -0.8, 1.1, -0.6, 0.4, 0.2])
    code, out, err = run(capsys, "solve", *target, "--urdf", UR5, "--frame", "tool0", "--json")
    assert code == 0, err
    assert len(json.loads(out)["joint_names"]) == 6
    code, out, err = run(capsys, "solve", *target, "--urdf", UR5, "--frame", "tool0", "--method", "min-norm")
    errors = [line for line in err.splitlines() if line.startswith("error:")]
    assert code == 2 and len(errors) == 1 and errors[0].startswith(
        "error: not a base-yaw + three-parallel-pitch arm (four joints that move")
    assert "--lock wrist_2_joint=VALUE" in err and "Traceback" not in err


@pytest.mark.parametrize(("argv", "needle"), [
    (["--frame", "nowhere"], "unknown frame 'nowhere'"),
    (["--lock", "nojoint=3"], "locked joint 'nojoint' is not a joint"),
    (["--lock", "joint2=500"], "lock value of joint2"),
    (["--lock", "joint2"], "is not JOINT=VALUE"),
])
def test_bad_real_arm_options_are_one_line_errors(capsys, argv, needle):
    code, out, err = run(capsys, "solve", "0.2", "0", "0.2", "--urdf", str(OPEN_MANIPULATOR_X), *(
        argv if argv[0] == "--frame" else ["--frame", "end_effector_link", *argv]))
    assert code == 2 and needle in err and err.count("\n") == 1, err


def test_view_and_path_of_a_real_arm(capsys, tmp_path):
    _, target = _target(LATERAL_ARM, "tool", [0.2, 0.3, -0.4, 0.1, 0.0])
    page = tmp_path / "arm.html"
    code, out, err = run(capsys, "view", *target, *LATERAL, "--all-branches", "--html", page)
    assert code == 0, err
    assert page.stat().st_size > 10_000
    code, out, err = run(capsys, "path", "line", 0.3, -0.1, 0.25, 0.3, 0.1, 0.25, "--steps", 40, *LATERAL, "--json")
    assert code == 0, err
    obj = json.loads(out)
    assert obj["all_reachable"] and obj["cross_check_agrees"] and len(obj["points"][0]["q_deg"]) == 5


def test_missing_meshes_view_with_drawn_links(capsys, tmp_path):
    page = tmp_path / "ur5.html"
    code, out, err = run(capsys, "view", "0.3", "0.2", "0.4", "--urdf", UR5, "--frame", "tool0", "--html", page)
    assert code == 0, err
    assert "links are drawn from the joint origins" in err and page.stat().st_size > 10_000
