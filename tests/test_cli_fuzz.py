"""Fuzzing the CLI's arguments: random command lines built from the real command words, options and odd values.

Whatever the command line, ``rrrr_pin.cli.main`` returns an exit code that is not 3 (an internal
error), and no exception escapes it; run as a program, it is never killed by a signal. Steps and
sizes stay small (a few points), ``view`` always writes ``--html`` to a temporary folder and nothing
starts the live viewer, so each example takes milliseconds and a guard stops one that hangs.
"""

from __future__ import annotations

import atexit
import contextlib
import io
import os
import shutil
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rrrr_pin.cli import main

ROOT = Path(__file__).resolve().parent.parent
TMP = Path(tempfile.mkdtemp(prefix="rrrr-pin-fuzz-"))
atexit.register(shutil.rmtree, TMP, True)
PAPER = str(ROOT / "robots/rrrr_description/urdf/rrrr.urdf")
OMX = str(ROOT / "robots/open_manipulator_x_description/urdf/open_manipulator_x.urdf")
GUARD_S = 20.0
"""The most one command line may take in-process [s] before the test calls it a hang."""

ODD_NUMBERS = ["nan", "NaN", "inf", "-inf", "1e308", "-1e308", "1e-320", "-0", "0", "-0.0", "1.5", "-1", "2.5",
               "0.5", "2", "1", "3", "99999999999999999999999999999", "-99999999999999999999", "1_000", "0x10",
               "", " ", "é", "١٢", "−1", "１", "abc", "1e", ".", "--", "-"]
PATHS = ["/dev/null", "/dev/zero", str(TMP), str(TMP / "missing.urdf"), "", PAPER, OMX, "/", "-"]
OUTPUTS = [str(TMP / "out.txt"), str(TMP), str(TMP / "no/such/dir/f"), "/dev/null", "", "-"]
WORDS = ["front,up", "back/down", "up", "endpoint", "end_effector_link", "tool", "j1=10", "joint1=nan", "=",
         "universe=0", "smooth", "min-motion", "constant", "newton", "paper", "geometric", "closest", "min-norm"]

number = st.sampled_from(ODD_NUMBERS)
small_count = st.sampled_from(["2", "3", "0", "1", "-1", "", "x", "10000001", "1e3", "4"])
anything = st.one_of(number, st.sampled_from(WORDS + PATHS), st.text(max_size=6))


def _option(name: str, values: st.SearchStrategy, count: int) -> st.SearchStrategy:
    """``[name, v1 .. vk]`` with k = count, or fewer (a missing value), or more."""
    return st.integers(max(0, count - 2), count + 1).flatmap(
        lambda k: st.lists(values, min_size=k, max_size=k).map(lambda vs: [name, *vs]))


COMMON = [
    _option("--links", number, 4),
    _option("--urdf", st.sampled_from(PATHS), 1),
    _option("--frame", st.sampled_from(WORDS), 1),
    _option("--lock", st.sampled_from(WORDS), 1),
    _option("--package-dir", st.sampled_from(PATHS), 1),
    st.just(["--ignore-limits"]),
    st.just(["--json"]),
]
SOLVE = COMMON + [
    _option("--method", st.sampled_from(WORDS + ["", "Newton"]), 1),
    _option("--guess", number, 4),
    _option("--pitch", number, 1),
    _option("--branch", st.sampled_from(WORDS), 1),
    _option("--tol", number, 1),
    _option("--max-iter", small_count, 1),
    _option("--batch", st.sampled_from(PATHS + ["batch"]), 1),
    st.just(["--respect-limits"]),
]
PATH = COMMON + [
    _option("--guess", number, 4),
    _option("--pitch-policy", st.sampled_from(WORDS), 1),
    _option("--branch", st.sampled_from(WORDS), 1),
    _option("--pitch", number, 1),
    _option("--max-joint-step", number, 1),
    _option("--steps", small_count, 1),
    _option("--vmax", number, 4),
    _option("--amax", number, 1),
    _option("--csv", st.sampled_from(OUTPUTS), 1),
    st.just(["--time"]),
    st.just(["--no-check"]),
]
URDF = COMMON + [
    _option("-o", st.sampled_from(OUTPUTS), 1),
    _option("--limits", number, 8),
    _option("--velocity", number, 4),
]
VIEW = COMMON[:-1] + [
    _option("--method", st.sampled_from(WORDS), 1),
    _option("--guess", number, 4),
    st.just(["--all-branches"]),
    st.just(["--animate"]),
]


def _command(words: list[str], positional: int, options: list) -> st.SearchStrategy:
    return st.tuples(st.lists(number, min_size=max(0, positional - 1), max_size=positional + 1),
                     st.lists(st.one_of(*options), max_size=4), st.lists(anything, max_size=1)).map(
        lambda parts: [*words, *parts[0], *[w for option in parts[1] for w in option], *parts[2]])


def _html(argv: list[str]) -> list[str]:
    return [*argv, "--html", str(TMP / "view.html")]  # last: the live viewer never starts


ARGV = st.one_of(
    _command(["solve"], 3, SOLVE),
    _command(["fk"], 4, COMMON),
    _command(["path", "line"], 6, PATH),
    _command(["path", "circle"], 4, PATH + [_option("--normal", number, 3)]),
    _command(["path", "csv"], 0, PATH).map(lambda a: [*a[:2], "/dev/null", *a[2:]]),
    _command(["urdf"], 0, URDF),
    _command(["view"], 3, VIEW).map(_html),
    st.sampled_from([["reproduce", "--help"], ["bench", "--help"], ["reproduce", "--help", "--samples", "nan"]]),
    st.lists(st.sampled_from(["solve", "fk", "path", "urdf", "--help", "--version", "--json", "-h", "line", "csv"]),
             max_size=3),  # (not bench or reproduce themselves: they run for minutes)
)


class Hang(BaseException):  # noqa: N818 - not an Exception: main() must not catch it
    """A command line ran past :data:`GUARD_S`."""


def _alarm(_signum, _frame):
    raise Hang


def _run(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    stdin, sys.stdin = sys.stdin, io.StringIO("x,y,z\n1.5,-1,2.5\n")
    previous = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, GUARD_S)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = main(argv)
    except Hang:
        pytest.fail(f"rrrr-pin {argv} ran for more than {GUARD_S} s")
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
        sys.stdin = stdin
    return code, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module", autouse=True)
def _batch_file():
    (TMP / "batch").write_text("x,y,z\n1.5,-1,2.5\nnan,1,2\n1,1\n")
    os.environ.pop("RRRR_PIN_DEBUG", None)


@settings(max_examples=150, deadline=None, suppress_health_check=(HealthCheck.too_slow,))
@given(argv=ARGV)
def test_no_command_line_is_an_internal_error(argv):
    code, _out, err = _run(argv)
    assert isinstance(code, int) and code != 3, (argv, err)
    assert "Traceback" not in err, (argv, err)
    if code not in (0, 1):  # every failure says why in one error line
        assert sum(line.startswith("error: ") for line in err.splitlines()) >= 1, (argv, err)


@pytest.mark.parametrize("argv", [
    ["solve", "nan", "1e308", "-0", "--json"],
    ["fk", "1e308", "1e308", "1e308", "1e308", "--links", "1e308", "1", "1", "1"],
    ["path", "line", "0", "0", "0", "1e308", "0", "0", "--steps", "3", "--time", "--vmax", "1e-320"],
    ["urdf", "--limits", *["1000", "1001"] * 4, "-o", str(TMP / "f.urdf")],
    ["solve", "--batch", str(TMP), "--urdf", "/dev/null"],
    ["view", "1.5", "-1", "2.5", "--urdf", str(TMP), "--html", str(TMP / "v.html")],
])
def test_the_program_is_never_killed_by_a_signal(argv):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    env.pop("RRRR_PIN_DEBUG", None)
    done = subprocess.run([sys.executable, "-m", "rrrr_pin", *argv], capture_output=True, text=True, timeout=120,
                          env=env, cwd=TMP, stdin=subprocess.DEVNULL)
    assert done.returncode >= 0, f"killed by signal {-done.returncode}"
    assert done.returncode != 3 and "Traceback" not in done.stderr, done.stderr


def test_the_guard_can_fail(monkeypatch):
    import rrrr_pin.cli as cli

    def broken(argv, wants_json):
        raise RuntimeError("boom")

    monkeypatch.setattr(cli, "_handled", broken)
    with pytest.raises(RuntimeError):
        _run(["solve", "1", "2", "3"])
