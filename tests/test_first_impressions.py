"""First impressions and the contract (issue 24): cheap --help/--version, a bare command, plain help texts,
no negative zeros, picklable errors and robots, read-only results, typed load() errors, batch streams.
"""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
from pathlib import Path

import pytest

from rrrr_pin.cli import main

HEAVY = ("numpy", "pinocchio")
RRRR_PIN = Path(sys.executable).parent / "rrrr-pin"


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def _imported_after(argv: list[str]) -> dict:
    """Run ``main(argv)`` in a fresh interpreter: its exit code and which of numpy/pinocchio it imported."""
    code = (
        "import contextlib, io, json, sys\n"
        "from rrrr_pin.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):\n"
        f"    code = main({argv!r})\n"
        f"print(json.dumps({{'code': code, 'heavy': sorted(m for m in {HEAVY!r} if m in sys.modules)}}))\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.splitlines()[-1])


# ------------------------------------------------------------------------------------------- A1 start-up


@pytest.mark.parametrize("argv, code", [
    (["--version"], 0), (["--help"], 0), ([], 2), (["solve", "--help"], 0), (["path", "line", "--help"], 0),
    (["view", "--help"], 0), (["reproduce", "--help"], 0), (["fly"], 2), (["solve", "1", "2", "3", "--tol", "-1"], 2),
])
def test_help_version_and_usage_errors_import_neither_numpy_nor_pinocchio(argv, code):
    assert _imported_after(argv) == {"code": code, "heavy": []}


def test_the_program_itself_starts_without_numpy():
    done = subprocess.run([sys.executable, "-X", "importtime", "-m", "rrrr_pin", "--version"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and done.stdout.startswith("rrrr-pin ")
    imported = {line.split("|")[-1].strip().split(".")[0] for line in done.stderr.splitlines() if "|" in line}
    assert "rrrr_pin" in imported  # the import log is the one of this program
    assert not imported & set(HEAVY)


def test_a_command_still_imports_what_it_needs():
    assert _imported_after(["solve", "1.5", "-1", "2.5"]) == {"code": 0, "heavy": list(HEAVY)}


def test_the_cli_spellings_of_library_constants_are_the_library_s():
    from rrrr_pin.cli import common, path_cmd, reproduce_cmd
    from rrrr_pin.methods import METHODS, REGISTRY
    from rrrr_pin.paper.report import MARKERS
    from rrrr_pin.path import result, timing

    assert common.METHOD_NAMES == METHODS
    assert common.ITERATIVE_METHODS == tuple(name for name, m in REGISTRY.items() if m.iterative)
    assert reproduce_cmd.MARKERS == MARKERS
    assert path_cmd.PITCH_POLICIES == result.PITCH_POLICIES
    assert path_cmd.DEFAULT_PITCH_POLICY == result.DEFAULT_PITCH_POLICY
    assert math.radians(path_cmd.DEFAULT_MAX_JOINT_STEP_DEG) == result.DEFAULT_MAX_JOINT_STEP
    assert math.radians(path_cmd.DEFAULT_VMAX_DEG) == timing.DEFAULT_VMAX
    assert path_cmd.DEFAULT_ACCEL_TIME == timing.DEFAULT_ACCEL_TIME


# ------------------------------------------------------------------------------------------- A2 bare command


def test_a_bare_command_lists_every_command_with_its_line(capsys):
    from rrrr_pin.cli import COMMANDS

    code, out, err = run(capsys)
    assert code == 2
    assert out.startswith("usage: rrrr-pin")
    listed = {m.group(1): m.group(2) for m in re.finditer(r"^  (\S+) +(\S.*)$", out, re.MULTILINE)}
    assert set(listed) == set(COMMANDS)
    assert "forward kinematics" in listed["fk"] and "Cartesian path" in listed["path"]
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "COMMAND" in lines[0]


# ------------------------------------------------------------------------------------------- A3 help texts


def _every_help(capsys) -> dict[str, str]:
    texts = {}
    for argv in ([], ["solve"], ["fk"], ["urdf"], ["view"], ["reproduce"], ["bench"], ["path"],
                 ["path", "line"], ["path", "circle"], ["path", "csv"]):
        code, out, err = run(capsys, *argv, "--help")
        assert code == 0, err
        texts[" ".join(argv) or "rrrr-pin"] = out
    return texts


def test_help_has_no_rest_markup(capsys):
    for name, text in _every_help(capsys).items():
        assert "``" not in text, name
        assert not re.search(r":(func|class|data|mod|meth|attr):", text), name


def test_help_states_the_urdf_arm_s_default_guess(capsys):
    for name, text in _every_help(capsys).items():
        flat = " ".join(text.split())
        if "the paper's -30 0 -30 60" in flat:
            assert "a URDF arm: its neutral configuration inside the limits" in flat, name


def test_the_default_guess_of_a_urdf_arm_is_its_neutral_configuration_inside_the_limits(capsys):
    """What the help says of the default --guess is what the CLI does on a URDF arm."""
    import numpy as np
    import pinocchio as pin
    from arms import OPEN_MANIPULATOR_X

    from rrrr_pin.robot.model import load

    urdf, frame = str(OPEN_MANIPULATOR_X), "end_effector_link"
    robot = load(urdf=urdf, frame=frame)
    assert robot.links is None and robot.model.nq == 4  # a URDF arm, not the paper's
    model = robot.model
    neutral = np.clip(pin.neutral(model), model.lowerPositionLimit, model.upperPositionLimit)
    q = neutral + 0.3 * (model.upperPositionLimit - neutral)
    pin.framesForwardKinematics(model, robot.data, q)
    target = [f"{v:.12g}" for v in robot.data.oMf[robot.frame_id].translation]
    code, default, err = run(capsys, "solve", "--urdf", urdf, "--frame", frame, *target, "--json")
    assert code == 0, err
    code, given, err = run(capsys, "solve", "--urdf", urdf, "--frame", frame, *target, "--json",
                           "--guess", *(repr(v) for v in np.degrees(neutral).tolist()))
    assert code == 0, err
    assert json.loads(default)["q_rad"] == json.loads(given)["q_rad"]


# ------------------------------------------------------------------------------------------- A4 no -0


NEGATIVE_ZERO = re.compile(r"(?<![\w.])-0(\.0+)?(?![\d.])")


@pytest.mark.parametrize("argv", [
    ("solve", "1.5", "-0", "2.5"),
    ("solve", "1.5", "-1e-12", "2.5", "--method", "closest"),
    ("fk", "--", "-1e-9", "0", "0", "0"),
])
def test_no_negative_zero_is_printed(capsys, argv):
    code, out, err = run(capsys, *argv)
    assert code == 0, err
    assert not NEGATIVE_ZERO.search(out), out


def test_no_negative_zero_in_a_batch(capsys, tmp_path):
    batch = tmp_path / "b.csv"
    batch.write_text("x,y,z\n1.5,-1e-12,2.5\n1.5,-0,2.5\n")
    for method in ("newton", "closest"):
        code, out, err = run(capsys, "solve", "--batch", str(batch), "--method", method)
        assert code == 0, err
        assert out.count("(ok,") == 2 and not NEGATIVE_ZERO.search(out), out


def test_num_drops_only_the_sign_of_a_printed_zero():
    from rrrr_pin.cli.common import no_negative_zero, num

    assert num(-0.0, "10.4f") == "    0.0000" and num(-1e-9, ".6f") == "0.000000" and num(-0.0, "g") == "0"
    assert num(-1e-5, ".1e") == "-1.0e-05" and num(-0.5, ".4f") == "-0.5000" and num(-1e-5, "g") == "-1e-05"
    assert num(float("-inf"), "g") == "-inf" and num(-10.0, ".0f") == "-10"
    assert no_negative_zero("[-0.000, 1e-05, -0.001, -0.0e+00, run-0]") == "[0.000, 1e-05, -0.001, 0.0e+00, run-0]"


# ------------------------------------------------------------------------------------------- B1 errors pickle


def _every_error():
    import numpy as np

    from rrrr_pin import errors

    return [
        errors.RrrrPinError("plain message"),
        errors.InvalidInput("target", [float("nan"), 0.0, 1.0], "has NaN or infinite entries"),
        errors.InvalidLinkLengths("link length a4", 0.0, "must be > 0 m"),
        errors.InvalidURDF("/tmp/arm.urdf", "is not well-formed XML"),
        errors.OutsideArmClass("parallel pitch axes", "joint 3's axis (j3) is 0.31 rad from joint 2's"),
        errors.UnknownFrame("tool", ["universe", "root", "endpoint"]),
        errors.Unreachable([3.0, -0.0, 2.0], 3.0, 0.0, 2.5),
        errors.NoSolution("branch back/down has no member", target=np.array([1.0, 2.0, 3.0]), pitch=0.25),
        errors.NotConverged("did not converge", result={"residual": 1e-3}),
        errors.ViewerError("port 7000 is busy"),
    ]


def test_the_catalogue_holds_every_error_class():
    from rrrr_pin import errors

    assert {type(e).__name__ for e in _every_error()} == set(errors.__all__)


@pytest.mark.parametrize("exc", _every_error(), ids=lambda e: type(e).__name__)
def test_every_error_survives_pickling_with_its_message_and_data(exc):
    import copy
    import pickle

    for copied in (pickle.loads(pickle.dumps(exc)), copy.deepcopy(exc), copy.copy(exc)):
        assert type(copied) is type(exc)
        assert str(copied) == str(exc) and copied.args == exc.args
        assert copied.__dict__.keys() == exc.__dict__.keys()
        for name, value in exc.__dict__.items():
            assert repr(getattr(copied, name)) == repr(value), name


def test_a_pickled_error_crosses_a_process_pool():
    from concurrent.futures import ProcessPoolExecutor

    from rrrr_pin.errors import InvalidInput

    with ProcessPoolExecutor(max_workers=1) as pool:
        future = pool.submit(_raise_invalid, "target")
        with pytest.raises(InvalidInput) as info:
            future.result(timeout=60)
    assert info.value.what == "target" and info.value.value == [1, 2] and "target [1, 2]" in str(info.value)


def _raise_invalid(what):
    from rrrr_pin.errors import InvalidInput

    raise InvalidInput(what, [1, 2], "must be 3 numbers")


# ------------------------------------------------------------------------------------------- B2 read-only q


def test_a_result_s_answer_cannot_be_changed():
    import numpy as np

    from rrrr_pin.methods import solve
    from rrrr_pin.robot.model import load

    robot = load()
    for method in ("newton", "paper", "geometric", "closest", "min-norm"):
        result = solve(robot, [1.5, -1.0, 2.5], method=method)
        before = result.q.copy()
        with pytest.raises(ValueError):
            result.q[0] = 1.0
        assert np.array_equal(result.q, before), method
    recorded = solve(robot, [1.5, -1.0, 2.5], record=True)
    with pytest.raises(ValueError):
        recorded.iterates[0, 0] = 1.0
    paper = solve(robot, [1.5, -1.0, 2.5], method="paper", record=True)
    for degrees in (paper.q_deg, paper.details["iterates_deg"], paper.iterates):
        with pytest.raises(ValueError):
            degrees[0] = 1.0


def test_a_result_does_not_freeze_or_share_the_caller_s_array():
    import numpy as np

    from rrrr_pin.ik.result import IKBatchResult, IKResult, Status

    mine = np.array([0.1, 0.2, 0.3, 0.4])
    result = IKResult(q=mine, status=Status.CONVERGED, iterations=1, residual=0.0)
    mine[0] = 9.0  # still mine to change, and the result keeps its own answer
    assert result.q[0] == 0.1 and not result.q.flags.writeable
    evolved = result.evolve(q=mine)
    mine[1] = 9.0
    assert evolved.q.tolist() == [9.0, 0.2, 0.3, 0.4] and not evolved.q.flags.writeable
    rows = np.zeros((2, 4))
    batch = IKBatchResult(q=rows, status=np.array([Status.CONVERGED] * 2, dtype=object), iterations=np.ones(2, int),
                          residual=np.zeros(2), branch=np.zeros(2, int), pitch=np.zeros(2), errors=(None, None))
    rows[0, 0] = 5.0
    assert batch.q[0, 0] == 0.0
    for name in ("q", "status", "iterations", "residual", "branch", "pitch"):
        assert not getattr(batch, name).flags.writeable, name


def test_solve_all_rows_are_read_only_and_independent():
    from rrrr_pin.methods import solve_all
    from rrrr_pin.robot.model import load

    rows = solve_all(load(), [[1.5, -1.0, 2.5], [1.0, 1.0, 2.0]])
    assert all(not r.q.flags.writeable for r in rows)
    assert rows[0].q.base is None  # not a view of a batch array that could change under it


# ------------------------------------------------------------------------------------------- B3 load() checks


@pytest.mark.parametrize("options, needle", [
    ({"lock": {"universe": 0.0}}, "'universe'"),
    ({"lock": {"no_such_joint": 0.0}}, "'no_such_joint'"),
    ({"lock": "j2=0"}, "'j2=0'"),
    ({"lock": [("joint1", 0.0)]}, "[('joint1', 0.0)]"),
    ({"frame": 5}, "frame 5"),
    ({"package_dirs": 5}, "package_dirs 5"),
    ({"package_dirs": [5]}, "package dir 5"),
])
def test_load_refuses_bad_options_with_a_typed_error_naming_them(options, needle):
    from arms import OPEN_MANIPULATOR_X

    from rrrr_pin.errors import InvalidInput
    from rrrr_pin.robot.model import load

    options = {"frame": "end_effector_link", **options}
    with pytest.raises(InvalidInput) as info:
        load(urdf=OPEN_MANIPULATOR_X, **options)
    assert needle in str(info.value)


def test_load_takes_one_package_dir_or_several(tmp_path):
    from arms import OPEN_MANIPULATOR_X

    from rrrr_pin.robot.model import load

    for dirs in (tmp_path, str(tmp_path), [tmp_path, str(tmp_path)], ()):
        assert load(urdf=OPEN_MANIPULATOR_X, frame="end_effector_link", package_dirs=dirs).model.nq == 4


def test_the_cli_refuses_locking_the_universe(capsys):
    from arms import OPEN_MANIPULATOR_X

    code, out, err = run(capsys, "solve", "0.2", "0", "0.2", "--urdf", str(OPEN_MANIPULATOR_X),
                         "--frame", "end_effector_link", "--lock", "universe=0")
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("error: ") and "'universe'" in err


# ------------------------------------------------------------------------------------------- B4 Robot pickles


def test_a_robot_pickles_and_deep_copies_and_solves_alike():
    import copy
    import pickle

    import numpy as np
    from arms import OPEN_MANIPULATOR_X

    from rrrr_pin.methods import solve
    from rrrr_pin.robot.model import load

    for robot, target in ((load(), [1.5, -1.0, 2.5]),
                          (load(urdf=OPEN_MANIPULATOR_X, frame="end_effector_link"), [0.2, 0.05, 0.2])):
        robot.thread_data()  # a per-thread Data exists: it is not carried along
        want = solve(robot, target)
        for twin in (pickle.loads(pickle.dumps(robot)), copy.deepcopy(robot)):
            assert type(twin) is type(robot) and twin is not robot and twin.model is not robot.model
            assert repr(twin) == repr(robot) and twin.joint_names == robot.joint_names
            assert twin.thread_data() is not robot.thread_data()
            got = solve(twin, target)
            assert got.status == want.status and np.array_equal(got.q, want.q)
            assert np.array_equal(got.q, solve(robot, target).q)


# ------------------------------------------------------------------------------------------- B5 path --json


def test_path_json_failure_prints_its_error_line_too(capsys):
    code, out, err = run(capsys, "path", "line", "1.5", "-1", "2.5", "9", "9", "9", "--steps", "3", "--json")
    assert code == 1
    obj = json.loads(out)
    assert obj["all_reachable"] is False
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "out of reach" in lines[0]
    code, out, err = run(capsys, "path", "line", "1.5", "-1", "2.5", "9", "9", "9", "--steps", "3")
    assert code == 1 and lines == err.strip().splitlines()  # the same line as without --json


# ------------------------------------------------------------------------------------------- B6 batch rows, pipes


def test_an_empty_row_is_a_bad_row_and_a_blank_line_is_skipped(capsys, tmp_path):
    batch = tmp_path / "b.csv"
    batch.write_text("x,y,z\n1.5,-1,2.5\n,,\n\n  \n1,1,2\n , ,\n")
    code, out, err = run(capsys, "solve", "--batch", str(batch))
    assert code == 1
    assert [line.split(":")[0] for line in out.splitlines()] == ["2", "6"]
    assert err.splitlines() == ["error: line 3: an empty row (3 empty cells, no values)",
                                "error: line 7: an empty row (3 empty cells, no values)"]
    code, out, err = run(capsys, "solve", "--batch", str(batch), "--json")
    objects = [json.loads(line) for line in out.splitlines()]
    assert [o["line"] for o in objects] == [2, 3, 6, 7] and "error" in objects[1] and "error" in objects[3]


def _cli_process(*argv, **kwargs):
    return subprocess.run([str(RRRR_PIN), *argv], capture_output=True, text=True, timeout=120, **kwargs)


def test_batch_from_process_substitution_and_a_fifo(tmp_path):
    import os
    import threading

    rows = "x,y,z\n1.5,-1,2.5\n1,1,2\n"
    want = _cli_process("solve", "--batch", "-", input=rows)
    assert want.returncode == 0 and want.stdout.count("(ok,") == 2, want.stderr
    done = subprocess.run(["bash", "-c", f"{RRRR_PIN} solve --batch <(printf '{rows}')"], capture_output=True,
                          text=True, timeout=120)
    assert (done.returncode, done.stdout, done.stderr) == (0, want.stdout, "")
    fifo = tmp_path / "rows.fifo"
    os.mkfifo(fifo)

    def feed():
        with open(fifo, "w") as handle:
            handle.write(rows)

    writer = threading.Thread(target=feed)
    writer.start()
    try:
        done = _cli_process("solve", "--batch", str(fifo))
    finally:
        writer.join(timeout=60)
    assert (done.returncode, done.stdout, done.stderr) == (0, want.stdout, "")

