"""`rrrr-pin solve --batch` streamed in blocks: the same answers and lines as the library, row by row.

The truth is :func:`rrrr_pin.methods.solve_all` (one result per target, validated by the
single family check) and the documented CSV rules; the block size is shrunk so that a small
file crosses many block boundaries (plain blocks, blocks with bad rows, quoted fields).
"""

from __future__ import annotations

import io
import json
import math
import sys

import numpy as np
import pytest

import rrrr_pin
from rrrr_pin.cli import batch_read, main
from rrrr_pin.ik.batch import newton_batch
from rrrr_pin.ik.family.arms import certify_batch_on, validate_on
from rrrr_pin.kinematics.planar import BRANCHES
from rrrr_pin.kinematics.workspace import sample_reachable
from rrrr_pin.methods import solve_all
from rrrr_pin.paper.tables import PAPER_GUESS


@pytest.fixture(scope="module")
def robot():
    return rrrr_pin.load()


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def _expected_json(robot, targets, lines, guesses_deg=None):
    from rrrr_pin.cli.batch_stream import result_json

    out = []
    for result, line in zip(solve_all(robot, targets, guesses_deg=guesses_deg), lines):
        obj = result_json(result, robot)
        obj["line"] = line
        out.append(json.dumps(obj, allow_nan=False))
    return out


def test_streamed_json_lines_are_the_librarys_byte_for_byte(robot, tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(batch_read, "BLOCK", 997)  # many blocks, cut anywhere
    targets = sample_reachable(400, robot.links, rng=np.random.default_rng(3))
    path = tmp_path / "b.csv"
    path.write_text("x,y,z\n" + "".join(f"{x!r},{y!r},{z!r}\n" for x, y, z in targets.tolist()))
    code, out, err = run(capsys, "solve", "--batch", str(path), "--json")
    assert code == 0, err
    assert out.splitlines() == _expected_json(robot, targets, range(2, 402))


def test_streamed_blocks_with_bad_rows_quotes_and_unreachable_targets(robot, tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(batch_read, "BLOCK", 256)
    rng = np.random.default_rng(4)
    good = sample_reachable(60, robot.links, rng=rng)
    rows, expect, line = [], [], 1
    for k, (x, y, z) in enumerate(good.tolist()):
        line += 1
        if k % 9 == 3:
            rows.append(f'"{x!r}\n",{y!r},{z!r}')  # a quoted field spanning two lines: the row starts here
            expect.append(("ok", line, (x, y, z)))
            line += 1
        elif k % 9 == 5:
            rows.append(f"{x!r},nan,{z!r}")
            expect.append(("bad", line, "is not a finite number"))
        elif k % 9 == 7:
            rows.append("9,9,9")
            expect.append(("bad", line, "Unreachable"))
        elif k % 9 == 8:
            rows.append("")  # a blank line: skipped, but counted
            expect.append(("skip", line, None))
        else:
            rows.append(f"{x!r},{y!r},{z!r}")
            expect.append(("ok", line, (x, y, z)))
    path = tmp_path / "b.csv"
    path.write_text("x,y,z\n" + "\n".join(rows) + "\n")
    code, out, err = run(capsys, "solve", "--batch", str(path), "--json")
    assert code == 1
    objects = [json.loads(text) for text in out.splitlines()]
    wanted = [e for e in expect if e[0] != "skip"]
    assert [o["line"] for o in objects] == [e[1] for e in wanted]
    solved = [e for e in wanted if e[0] == "ok"]
    assert [o for o in objects if "error" not in o] == [
        json.loads(t) for t in _expected_json(robot, np.array([e[2] for e in solved]), [e[1] for e in solved])]
    bad = [e for e in wanted if e[0] == "bad"]
    errors = [o for o in objects if "error" in o]
    assert len(errors) == len(bad) == err.count("\n")
    for o, e in zip(errors, bad):
        assert e[2] in o["error"]["message"] + o["error"]["type"]
        assert o["error"]["message"].startswith(f"line {e[1]}:")


def test_the_text_lines_of_solved_rows(robot, tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(batch_read, "BLOCK", 512)
    targets = sample_reachable(50, robot.links, rng=np.random.default_rng(5))
    path = tmp_path / "b.csv"
    path.write_text("x,y,z\r\n" + "".join(f" {x!r},\t{y!r} ,{z!r}\r\n" for x, y, z in targets.tolist()))
    code, out, err = run(capsys, "solve", "--batch", str(path))
    assert code == 0, err
    expected = [
        f"{line}: {' '.join(f'{v:g}' for v in r.target)} -> {' '.join(f'{v:.6f}' for v in np.degrees(r.q))} deg "
        f"(ok, err {r.residual:.1e} m)"
        for line, r in zip(range(2, 52), solve_all(robot, targets))]
    assert out.splitlines() == expected


def test_guess_columns_and_guess_option_seed_the_rows(robot, tmp_path, capsys):
    targets = sample_reachable(20, robot.links, rng=np.random.default_rng(6))
    guesses = np.random.default_rng(7).uniform(-150, 150, (20, 4))
    path = tmp_path / "b.csv"
    path.write_text("x,y,z,q1,q2,q3,q4\n" + "".join(
        ",".join(repr(v) for v in [*t, *g]) + "\n" for t, g in zip(targets.tolist(), guesses.tolist())))
    code, out, _ = run(capsys, "solve", "--batch", str(path), "--json")
    assert code == 0
    assert out.splitlines() == _expected_json(robot, targets, range(2, 22), guesses)
    path.write_text("x,y,z\n" + "".join(",".join(map(repr, t)) + "\n" for t in targets.tolist()))
    code, out, _ = run(capsys, "solve", "--batch", str(path), "--json", "--guess", "10", "20", "-30", "40")
    assert code == 0
    assert out.splitlines() == _expected_json(robot, targets, range(2, 22), [10, 20, -30, 40])


def test_a_bad_byte_late_in_the_file_prints_nothing_but_the_error(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(batch_read, "BLOCK", 64)
    body = b"x,y,z\n" + b"1.5,-1,2.5\n" * 50
    path = tmp_path / "b.csv"
    path.write_bytes(body + b"1.5,-1,\xfe\n")
    code, out, err = run(capsys, "solve", "--batch", str(path), "--json")
    assert code == 2 and json.loads(out)["error"]["type"] == "InvalidInput"
    assert f"byte 0xfe at offset {len(body) + 7}" in err and err.count("\n") == 1


def test_stdin_is_streamed_like_a_file(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(batch_read, "BLOCK", 100)
    text = b"\xef\xbb\xbfx,y,z\n" + b"1.5,-1,2.5\n" * 30 + b"1,1\n"
    path = tmp_path / "b.csv"
    path.write_bytes(text)
    from_file = run(capsys, "solve", "--batch", str(path), "--json")
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(text), encoding="utf-8"))
    from_stdin = run(capsys, "solve", "--batch", "-", "--json")
    assert from_file[0] == from_stdin[0] == 1
    assert from_file[1] == from_stdin[1] and len(from_file[1].splitlines()) == 31
    assert "line 32: expected 3 values, got 2" in from_stdin[2]


def test_the_row_cap_counts_rows_not_blank_lines(tmp_path, capsys, monkeypatch):
    from rrrr_pin.cli import solve_cmd

    monkeypatch.setattr(solve_cmd, "MAX_BATCH_ROWS", 3)
    path = tmp_path / "b.csv"
    path.write_text("x,y,z\n\n1.5,-1,2.5\n\n1.5,-1,2.5\n\n1.5,-1,2.5\n\n")  # 8 lines, 3 rows
    code, out, err = run(capsys, "solve", "--batch", str(path))
    assert code == 0 and len(out.splitlines()) == 3, err


def test_vectorised_certificate_agrees_with_the_single_check(robot):
    rng = np.random.default_rng(8)
    targets = sample_reachable(3000, robot.links, rng=rng)
    q = newton_batch(targets, np.array(PAPER_GUESS), robot.links).q.copy()
    q[::10] += rng.normal(0, 1e-4, (len(q[::10]), 4))  # missed answers: not certified
    q[5::50, 2] = 0.0  # straight elbows (singular): left to the single check
    ok, branch, pitch = certify_batch_on(robot, q, targets, tol=1e-9)
    assert 0 < ok.sum() < len(ok)
    assert not ok[::10].any()
    for i in range(0, len(q), 3):
        verdict = validate_on(robot, q[i], targets[i], tol=1e-9)
        if ok[i]:
            assert verdict.ok and verdict.branch == BRANCHES[branch[i]]
            assert verdict.pitch == pitch[i]  # to the bit: the JSON lines are the library's
        else:
            assert branch[i] == -1 and math.isnan(pitch[i])
    other = rrrr_pin.load(links=[1, 1, 1, 1])
    assert certify_batch_on(other, q[:0], targets[:0], tol=1e-9)[0].shape == (0,)


@pytest.mark.parametrize("cell, message", [
    ("1.2.3", "'1.2.3' is not a number"), ("1e", "'1e' is not a number"), ("", "'' is not a number"),
    ("1e999", "is not a finite number"), ("- 1", "'- 1' is not a number"), ("1\r2", None),
])
def test_plain_looking_cells_that_are_not_numbers_are_bad_rows(tmp_path, capsys, monkeypatch, cell, message):
    monkeypatch.setattr(batch_read, "BLOCK", 1 << 16)
    path = tmp_path / "b.csv"
    path.write_bytes(("x,y,z\n" + "+1.5,-1.e0,\t2.5 \n" * 5 + f"1.5,{cell},2.5\n" + "1.5,-1,2.5\n").encode())
    code, out, err = run(capsys, "solve", "--batch", str(path))
    assert code == 1 and err.count("error:") == 1 and "line 7:" in err, err
    if message is not None:
        assert message in err
    assert [text.split(":")[0] for text in out.splitlines()] == ["2", "3", "4", "5", "6", "8"]
    assert out.splitlines()[0].startswith("2: 1.5 -1 2.5 -> ")


def test_an_unterminated_quote_across_many_blocks(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(batch_read, "BLOCK", 32)
    path = tmp_path / "b.csv"
    path.write_bytes(b"x,y,z\n1.5,-1,2.5\n\"1.5,-1,2.5\n" + b"1.5,-1,2.5\n" * 40)
    code, out, err = run(capsys, "solve", "--batch", str(path))
    assert code == 1 and out.splitlines()[0].startswith("2:") and len(out.splitlines()) == 1
    assert err.count("\n") == 1 and "unterminated quote starting at line 3" in err


def test_a_bad_header_closes_the_file(tmp_path):
    from rrrr_pin.errors import InvalidInput

    path = tmp_path / "b.csv"
    path.write_text("a,b,c\n1,2,3\n")
    batch = batch_read.BatchFile(str(path))
    with pytest.raises(InvalidInput, match="header"):
        batch.open(10)
    assert batch._handle is None


def test_a_block_of_unreachable_targets_only(tmp_path, capsys):
    path = tmp_path / "b.csv"
    path.write_text("x,y,z\n9,9,9\n8,8,8\n")
    code, out, err = run(capsys, "solve", "--batch", str(path), "--json")
    assert code == 1 and err.count("\n") == 2
    assert [(o["line"], o["error"]["type"]) for o in map(json.loads, out.splitlines())] == [
        (2, "Unreachable"), (3, "Unreachable")]
