"""`rrrr-pin solve`: the JSON contract, exit codes, one-line errors, batch files."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rrrr_pin.cli import main
from rrrr_pin.ik.result import to_json
from rrrr_pin.kinematics.dh import PAPER_LINKS, fk_position
from rrrr_pin.methods import solve
from rrrr_pin.paper import TABLE2
from rrrr_pin.paper.tables import PAPER_GUESS_DEG
from rrrr_pin.robot.model import load

FIELDS = {"method", "target", "q_deg", "q_rad", "iterations", "abs_err", "position_error", "converged",
          "status", "branch", "pitch_deg", "validated", "joint_names", "locked", "tool_offset_m"}


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("method", ["newton", "paper", "geometric", "closest", "min-norm"])
def test_json_contract_for_every_method(capsys, method):
    code, out, err = run(capsys, "solve", "1.5", "-1", "2.5", "--method", method, "--json")
    assert code == 0, err
    obj = json.loads(out)
    assert set(obj) == FIELDS
    # The object is to_json of the library's result, nothing added or changed on the way.
    assert obj == {**to_json(solve(load(), [1.5, -1.0, 2.5], method=method, guess_deg=PAPER_GUESS_DEG)),
                   "joint_names": ["j1", "j2", "j3", "j4"], "locked": {}, "tool_offset_m": [0.0, 0.0, 0.0]}
    assert obj["status"] == "converged"
    assert obj["method"] == method and obj["target"] == [1.5, -1.0, 2.5]
    assert obj["q_rad"] == pytest.approx(np.radians(obj["q_deg"]).tolist())
    error = np.linalg.norm(fk_position(obj["q_rad"], PAPER_LINKS) - [1.5, -1, 2.5])
    assert error < (5e-6 if method == "paper" else 1e-10)
    assert obj["converged"] is True and obj["validated"] is True
    assert obj["branch"]["shoulder"] in {"front", "back"} and obj["branch"]["elbow"] in {"up", "down"}
    if method in {"newton", "paper"}:
        assert isinstance(obj["iterations"], int)
    else:
        assert obj["iterations"] is None
    assert (obj["abs_err"] is not None) == (method == "paper")


def test_paper_method_on_the_cli_gives_table2_row(capsys):
    row = TABLE2[0]
    args = ["solve", *map(str, row.target), "--method", "paper", "--guess", *map(str, row.guess_deg), "--json"]
    code, out, _ = run(capsys, *args)
    obj = json.loads(out)
    assert code == 0 and obj["iterations"] == row.iterations
    assert [f"{v:.4f}" for v in obj["q_deg"]] == [f"{v:.4f}" for v in row.q_deg]
    assert f"{obj['abs_err']:.4e}" == f"{row.abs_err:.4e}"


def test_human_output(capsys):
    code, out, _ = run(capsys, "solve", "1.5", "-1", "2.5")
    assert code == 0 and "q [deg]" in out and "validated" in out


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["solve", "1", "nan", "2"], "nan"),
        (["solve", "1", "2"], "3 numbers"),
        (["solve", "1", "x", "2"], "'x'"),
        (["solve", "3", "0", "2"], "unreachable"),
        (["solve", "0", "0", "4.45", "--method", "geometric"], "geometric"),
        (["solve", "1.5", "-1", "2.5", "--guess", "0", "0", "0"], "guess"),
        (["solve", "1.5", "-1", "2.5", "--tol", "0"], "tol"),
        (["solve", "1.5", "-1", "2.5", "--max-iter", "0"], "max-iter"),
        (["solve", "1.5", "-1", "2.5", "--links", "1", "-1", "1", "1"], "a2"),
        (["solve", "1.5", "-1", "2.5", "--urdf", "/nonexistent.urdf"], "does not exist"),
        (["solve", "1.5", "-1", "2.5", "--method", "magic"], "magic"),
    ],
)
def test_bad_input_is_one_line_error(capsys, argv, needle):
    code, out, err = run(capsys, *argv)
    assert code != 0
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    assert needle.lower() in lines[0].lower()
    assert "Traceback" not in err


def test_unreachable_with_json_prints_error_object(capsys):
    code, out, err = run(capsys, "solve", "3", "0", "2", "--json")
    assert code == 2
    obj = json.loads(out)
    assert obj["error"]["type"] == "Unreachable" and "2.5" in obj["error"]["message"]


def test_not_converged_exits_non_zero(capsys):
    code, out, _ = run(capsys, "solve", "1.5", "-1", "2.5", "--method", "paper", "--max-iter", "10", "--json")
    assert code == 1 and json.loads(out)["converged"] is False and json.loads(out)["status"] == "max_iter"


def test_batch_file_with_a_bad_row(tmp_path, capsys):
    rng = np.random.default_rng(2)
    q = rng.uniform(-math.pi, math.pi, (5, 4))
    targets = fk_position(q, PAPER_LINKS)
    lines = ["x,y,z"] + [",".join(f"{v:.17g}" for v in t) for t in targets[:2]]
    lines += ["1,oops,2", "9,9,9"] + [",".join(f"{v:.17g}" for v in t) for t in targets[2:]]
    path = tmp_path / "targets.csv"
    path.write_text("\n".join(lines) + "\n")
    code, out, err = run(capsys, "solve", "--batch", str(path), "--json")
    objs = [json.loads(line) for line in out.strip().splitlines()]
    assert code == 1 and len(objs) == 7
    assert [o.get("line") for o in objs] == [2, 3, 4, 5, 6, 7, 8]
    assert "error" in objs[2] and "line 4" in objs[2]["error"]["message"]
    assert objs[3]["error"]["type"] == "Unreachable"
    good = [o for o in objs if "error" not in o]
    assert len(good) == 5 and all(set(o) == FIELDS | {"line"} for o in good)
    for obj, target in zip(good, targets):
        assert obj["target"] == pytest.approx(target.tolist(), abs=0)
        assert np.linalg.norm(fk_position(obj["q_rad"], PAPER_LINKS) - target) < 1e-10
    assert "line 4" in err and "Traceback" not in err


def test_batch_with_guess_columns(tmp_path, capsys):
    row = TABLE2[3]
    path = tmp_path / "b.csv"
    path.write_text("x,y,z,q1,q2,q3,q4\n" + ",".join(map(str, row.target + row.guess_deg)) + "\n")
    code, out, _ = run(capsys, "solve", "--batch", str(path), "--method", "paper", "--json")
    assert code == 0 and json.loads(out)["iterations"] == row.iterations


@pytest.mark.parametrize(
    "content, needle", [("", "empty"), ("a,b,c\n1,2,3\n", "header"), ("x,y,z\n", "no rows")]
)
def test_batch_file_problems(tmp_path, capsys, content, needle):
    path = tmp_path / "bad.csv"
    path.write_text(content)
    code, _, err = run(capsys, "solve", "--batch", str(path))
    assert code == 2 and err.startswith("error: ") and needle in err and len(err.strip().splitlines()) == 1


def test_batch_missing_file(capsys):
    code, _, err = run(capsys, "solve", "--batch", "/nonexistent/targets.csv")
    assert code == 2 and "cannot be read" in err


def test_console_script_and_script_wrapper():
    exe = Path(sys.executable).with_name("rrrr-pin")
    proc = subprocess.run([str(exe), "solve", "1.5", "-1", "2.5", "--json"], capture_output=True, text=True)
    assert proc.returncode == 0 and json.loads(proc.stdout)["converged"] is True
    script = Path(__file__).resolve().parents[1] / "scripts" / "solve.py"
    proc = subprocess.run([sys.executable, str(script), "1", "nan", "2"], capture_output=True, text=True)
    assert proc.returncode == 2 and proc.stderr.startswith("error: ") and "Traceback" not in proc.stderr
