"""Issue 24, "Reliability and first impressions": odd inputs that ended in exit 3 (an internal error) and
statuses that said more than was true. Each test failed before its fix.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from rrrr_pin.cli import main

ROOT = Path(__file__).resolve().parent.parent
OMX = ROOT / "robots/open_manipulator_x_description/urdf/open_manipulator_x.urdf"
LATERAL = ROOT / "robots/lateral_arm_description/urdf/lateral_arm.urdf"
PAPER = ROOT / "robots/rrrr_description/urdf/rrrr.urdf"
LIMITS_OUTSIDE = ["1000", "1001"] * 4
"""Revolute limits [deg] wholly outside [-180, 180] (1000..1001 deg, i.e. 17.45..17.47 rad)."""


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def _one_error_line(err: str) -> str:
    lines = err.splitlines()
    errors = [line for line in lines if line.startswith("error:")]
    assert len(errors) == 1, err
    assert "Traceback" not in err and "internal error" not in err, err
    return errors[0]


# --- 1. odd inputs: exit 1 or 2 with one error line, never 3 ---------------------------------------


@pytest.mark.parametrize("json_flag", [[], ["--json"]])
def test_a_urdf_arm_path_wholly_out_of_reach_is_not_solved(capsys, json_flag):
    code, out, err = run(capsys, "path", "line", 5, 5, 5, 6, 6, 6, "--steps", 5, "--urdf", OMX,
                         "--frame", "end_effector_link", *json_flag)
    assert code == 1, err
    assert "out of reach" in _one_error_line(err)
    if json_flag:
        assert json.loads(out)["all_reachable"] is False
    else:
        assert "5 (0 solved)" in out


@pytest.fixture(scope="module")
def outside_urdf(tmp_path_factory):
    """The file `rrrr-pin urdf --limits 1000 1001 ...` writes: every joint limited to 1000..1001 deg."""
    path = tmp_path_factory.mktemp("limits") / "f.urdf"
    assert main(["urdf", "--limits", *LIMITS_OUTSIDE, "-o", str(path)]) == 0
    return path


@pytest.mark.parametrize("argv", [
    ["solve", "1.5", "-1", "2.5"],
    ["solve", "1.5", "-1", "2.5", "--json"],
    ["solve", "1.5", "-1", "2.5", "--method", "closest"],
    ["solve", "1.5", "-1", "2.5", "--pitch", "30"],
    ["fk", "1000", "1000", "1000", "1000"],
    ["path", "line", "1.5", "-1", "2.5", "1.5", "-0.5", "2.5", "--steps", "3"],
], ids=lambda a: " ".join(a[:3] + a[4:5]))
def test_limits_wholly_outside_one_turn_are_not_an_internal_error(capsys, outside_urdf, argv):
    code, _out, err = run(capsys, *argv, "--urdf", outside_urdf)
    assert code in (0, 1, 2), err
    if code:
        _one_error_line(err)
    if argv[0] == "solve":  # 1.5 -1 2.5 is reached only outside these limits: not solved, or refused as such
        assert code in (1, 2)


def test_random_configuration_inside_limits_outside_one_turn(outside_urdf):
    import numpy as np

    from rrrr_pin.ik.newton import random_configuration
    from rrrr_pin.robot.model import load

    model = load(outside_urdf).model
    q = random_configuration(model, np.random.default_rng(0))
    assert np.all(q >= model.lowerPositionLimit) and np.all(q <= model.upperPositionLimit)


@pytest.mark.parametrize("limits, option, needle", [
    (["--vmax", "1e-320"], "--vmax", "must be >= 1e-300 deg/s (got 9.99989e-321 deg/s)"),  # the duration was inf
    (["--vmax", "1e-300", "1e300", "1", "1"], "--vmax", "spans 600 decades (1e-300 to 1e+300 deg/s)"),  # toppra
    (["--amax", "1e-300", "1", "1", "1e-250"], "--amax", "spans 300 decades (1e-300 to 1 deg/s^2)"),
    (["--vmax", "1", "--amax", "1e-320"], "--amax", "must be >= 1e-300 deg/s^2"),
])
@pytest.mark.parametrize("json_flag", [[], ["--json"]])
def test_joint_rates_spanning_hundreds_of_decades_are_refused_in_deg_per_s(capsys, limits, option, needle, json_flag):
    code, out, err = run(capsys, "path", "line", 1.5, -1, 2.5, 1.5, -0.5, 2.5, "--steps", 5, "--time", *limits,
                         *json_flag)
    assert code == 2, err
    line = _one_error_line(err)
    assert line.startswith(f"error: {option} [") and needle in line, line
    if json_flag:
        assert json.loads(out)["error"]["type"] == "InvalidInput"


def test_the_extreme_rates_that_are_taken_give_a_finite_duration(capsys):
    for limits in (["--vmax", "1e-300"], ["--vmax", "1e300", "--amax", "1e-300"],
                   ["--vmax", "1e-250", "1e-200", "1e-220", "1e-230"], ["--vmax", "1e-300", "--amax", "1e300"]):
        code, out, err = run(capsys, "path", "line", 1.5, -1, 2.5, 1.5, -0.5, 2.5, "--steps", 5, "--time", *limits,
                             "--json")
        assert code == 0, (limits, err)
        assert 0 < json.loads(out)["duration_s"] < float("inf")


def _huge_origin(tmp_path: Path) -> Path:
    text = PAPER.read_text().replace('<origin xyz="1.0 0.0 0.0" rpy="0.0 0.0 0.0"/>',
                                     '<origin xyz="1e300 0.0 0.0" rpy="0.0 0.0 0.0"/>')
    assert "1e300" in text
    path = tmp_path / "huge.urdf"
    path.write_text(text)
    return path


@pytest.mark.parametrize("argv", [["solve", 1.5, -1, 2.5], ["solve", 1.5, -1, 2.5, "--json"], ["fk", 0, 0, 0, 0],
                                  ["urdf"]])
def test_joint_origins_of_1e300_m_are_a_bad_urdf(capsys, tmp_path, argv):
    code, _out, err = run(capsys, *argv, "--urdf", _huge_origin(tmp_path))
    assert code == 2, err
    line = _one_error_line(err)
    assert "over the cap of 1e+150 m" in line and "'j3'" in line


def test_load_refuses_a_huge_origin_with_invalid_urdf(tmp_path):
    from rrrr_pin.errors import InvalidURDF
    from rrrr_pin.robot.model import load

    with pytest.raises(InvalidURDF, match="1e\\+300"):
        load(_huge_origin(tmp_path))


@pytest.mark.parametrize("text", ["x,y,z\r1.5,-1,2.5\r1,1,1\r", "x,y,z\r1.5,-1,2.5"])
@pytest.mark.parametrize("json_flag", [[], ["--json"]])
def test_cr_only_line_endings_in_a_batch_are_refused_in_one_line(capsys, tmp_path, text, json_flag):
    batch = tmp_path / "cr.csv"
    batch.write_bytes(text.encode())
    code, out, err = run(capsys, "solve", "--batch", batch, *json_flag)
    assert code == 2, err
    assert "CR-only line endings" in _one_error_line(err)
    if json_flag:
        assert json.loads(out)["error"]["type"] == "InvalidInput"


def test_a_lone_carriage_return_in_a_data_row_is_that_row_s_error(capsys, tmp_path):
    batch = tmp_path / "cr.csv"
    batch.write_bytes(b"x,y,z\n1.5,-1,2.5\r1,1,1\n")
    code, _out, err = run(capsys, "solve", "--batch", batch)
    assert code == 1
    assert "line 2: not a CSV row (a carriage return inside the row" in _one_error_line(err)


def _closed(redirect: str, *argv: str) -> subprocess.CompletedProcess:
    """rrrr-pin started by a shell with ``redirect`` (``>&-``, ``<&-``): a standard stream closed."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    env.pop("RRRR_PIN_DEBUG", None)
    script = 'exec "$0" -m rrrr_pin "$@" ' + redirect
    return subprocess.run(["sh", "-c", script, sys.executable, *argv], capture_output=True, text=True, timeout=120,
                          env=env, cwd=ROOT)


@pytest.mark.parametrize("redirect, argv, needle", [
    (">&-", ["solve", "1.5", "-1", "2.5"], "cannot write the output (standard output is closed)"),
    (">&-", ["solve", "1.5", "-1", "2.5", "--json"], "cannot write the output (standard output is closed)"),
    (">&-", ["fk", "0", "0", "0", "0"], "standard output is closed"),
    ("<&-", ["solve", "--batch", "-"], "batch file '<stdin>' cannot be read (standard input is closed)"),
    ("<&-", ["solve", "--batch", "-", "--json"], "standard input is closed"),
    ("<&-", ["path", "csv", "-"], "points file 'stdin' cannot be read (standard input is closed)"),
    ("<&- >&-", ["solve", "--batch", "-", "--json"], "standard output is closed"),
])
def test_a_closed_standard_stream_is_bad_input_not_a_traceback(redirect, argv, needle):
    done = _closed(redirect, *argv)
    assert done.returncode == 2, done.stderr
    assert needle in _one_error_line(done.stderr)
    if "--json" in argv and ">&-" not in redirect:
        assert json.loads(done.stdout)["error"]["type"] == "InvalidInput"


def test_a_closed_stderr_keeps_the_exit_code_and_stdout_clean():
    done = _closed("2>&-", "solve", "1.5", "-1", "2.5", "--max-iter", "1", "--json")
    assert done.returncode == 1
    assert [json.loads(line)["converged"] for line in done.stdout.splitlines()] == [False]


def test_the_guarded_stdout_of_a_closed_stream_refuses_writes_and_is_no_tty():
    from rrrr_pin.cli.common import GuardedStdout, StdoutUnwritable

    guard = GuardedStdout(None)
    assert guard.isatty() is False
    guard.flush()
    with pytest.raises(StdoutUnwritable, match="standard output is closed"):
        guard.write("x")


# --- 2. honest statuses: every closed-form answer corrected, and converged only within the tolerance ---------


@pytest.fixture(scope="module")
def lateral():
    from rrrr_pin.robot.model import load

    return load(LATERAL, frame="tool")


LATERAL_TARGET = [0.2, 0.1, 0.25]


@pytest.mark.parametrize("method", ["newton", "closest", "min-norm"])
@pytest.mark.parametrize("pitch_deg", [30.0, -10.0])
def test_a_pitch_on_the_lateral_arm_is_corrected_within_the_tolerance_at_that_pitch(lateral, method, pitch_deg):
    import math

    from rrrr_pin.ik.tolerance import arm_tolerances
    from rrrr_pin.methods import solve

    tol = arm_tolerances(lateral.model, lateral.frame_id)[1]
    assert lateral.arm.fk_error > 1e-7  # the detected geometry alone misses by more than the tolerance
    result = solve(lateral, LATERAL_TARGET, method=method, pitch=math.radians(pitch_deg))
    assert result.converged and result.validated
    assert result.position_error <= tol, result.position_error
    assert math.degrees(result.pitch) == pytest.approx(pitch_deg, abs=1e-9)
    assert result.details["correction_error_before_m"] > 100 * tol


@pytest.mark.parametrize("method", ["closest", "min-norm"])
def test_a_branch_inside_the_limits_is_corrected_too(lateral, method):
    from rrrr_pin.ik.tolerance import arm_tolerances
    from rrrr_pin.methods import solve

    result = solve(lateral, LATERAL_TARGET, method=method, branch="front,up")
    assert result.converged and result.position_error <= arm_tolerances(lateral.model, lateral.frame_id)[1]


def test_an_answer_still_off_after_the_correction_is_inexact_and_exit_1(capsys, monkeypatch):
    from rrrr_pin.ik.family import arms

    monkeypatch.setattr(arms, "correct_at_pitch", lambda robot, target, q, pitch, bound: (q, None))  # as before
    code, out, err = run(capsys, "solve", *LATERAL_TARGET, "--urdf", LATERAL, "--frame", "tool", "--pitch", 30,
                         "--json")
    assert code == 1
    answer = json.loads(out)
    assert answer["status"] == "inexact" and answer["converged"] is False and answer["position_error"] > 1e-7
    assert "did not solve the target (inexact" in _one_error_line(err)


def test_a_closed_form_on_the_paper_arm_stays_converged():
    import rrrr_pin
    from rrrr_pin.methods import solve

    robot = rrrr_pin.load()
    for method in ("geometric", "closest", "min-norm"):
        result = solve(robot, [1.5, -1.0, 2.5], method=method)
        assert result.converged and result.status == "converged" and result.position_error < 1e-12


# --- 5. progress on stderr: on a terminal only, never with --json, never imported at start-up -------------


def _with_stderr_on_a_pty(argv, *, tty: bool) -> tuple[int, str]:
    """Run rrrr-pin with stderr on a pseudo-terminal (``tty``) or a pipe; (exit code, what stderr got)."""
    import pty
    import select

    env = {**os.environ, "PYTHONPATH": str(ROOT), "COLUMNS": "100", "TERM": "xterm"}
    env.pop("RRRR_PIN_DEBUG", None)
    if not tty:
        done = subprocess.run([sys.executable, "-m", "rrrr_pin", *argv], stdout=subprocess.DEVNULL,
                              stderr=subprocess.PIPE, text=True, env=env, cwd=ROOT, timeout=300)
        return done.returncode, done.stderr
    master, slave = pty.openpty()
    process = subprocess.Popen([sys.executable, "-m", "rrrr_pin", *argv], stdout=subprocess.DEVNULL, stderr=slave,
                               stdin=subprocess.DEVNULL, env=env, cwd=ROOT)
    os.close(slave)
    chunks = []
    try:
        while True:
            ready, _, _ = select.select([master], [], [], 0.2)
            if ready:
                try:
                    data = os.read(master, 65536)
                except OSError:  # the child closed its end
                    break
                if not data:
                    break
                chunks.append(data)
            elif process.poll() is not None:
                break
    finally:
        os.close(master)
    return process.wait(timeout=300), b"".join(chunks).decode("utf-8", "replace")


@pytest.fixture(scope="module")
def big_batch(tmp_path_factory):
    from rrrr_pin.cli.batch_stream import BAR_ROWS

    path = tmp_path_factory.mktemp("batch") / "big.csv"
    path.write_text("x,y,z\n" + "1.5,-1,2.5\n1,1,1\n" * (BAR_ROWS // 2 + 5_000))
    return path


def test_a_big_batch_shows_progress_on_a_terminal(big_batch):
    code, err = _with_stderr_on_a_pty(["solve", "--batch", str(big_batch)], tty=True)
    assert code == 0, err
    assert "solving" in err


@pytest.mark.parametrize("tty, extra", [(False, []), (True, ["--json"])])
def test_no_progress_when_piped_or_with_json(big_batch, tty, extra):
    code, err = _with_stderr_on_a_pty(["solve", "--batch", str(big_batch), *extra], tty=tty)
    assert code == 0, err
    assert "solving" not in err and err.strip() == ""


def test_progress_is_silent_and_rich_free_when_disabled():
    from rrrr_pin.cli.progress import Progress, wanted

    code = ("import sys, rrrr_pin.cli, rrrr_pin.cli.progress as p; "
            "bar = p.Progress('x', 10, enabled=False).__enter__(); bar.advance(3); bar.describe('y'); "
            "bar.__exit__(None, None, None); print('rich' in sys.modules)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60,
                          env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert done.stdout.strip() == "False", done.stderr
    assert wanted() is False  # pytest captures stderr: not a terminal
    with Progress("x", enabled=False) as bar:
        assert bar.enabled is False
