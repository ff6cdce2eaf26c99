"""The CLI starts cheaply and Ctrl-C at any moment ends it with 130 and one line.

Each check runs in a fresh interpreter (a subprocess), so that what this test session
already imported does not hide what the CLI imports.
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

RRRR_PIN = Path(sys.executable).parent / "rrrr-pin"
HEAVY = ("yourdfpy", "trimesh", "meshcat", "matplotlib", "tornado")
SOLVE = ["solve", "1.5", "-1", "2.5"]


def _modules_after(code: str) -> dict:
    """Run ``code`` in a fresh interpreter; it must print one JSON object last."""
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.splitlines()[-1])


def test_importing_the_cli_and_building_its_parser_loads_nothing_heavy():
    seen = _modules_after(
        "import json, sys\n"
        "import rrrr_pin.cli\n"
        "after_import = sorted(m for m in sys.modules if m.split('.')[0] in ('numpy', 'pinocchio'))\n"
        "rrrr_pin.cli.build_parser()\n"
        f"heavy = sorted({{m.split('.')[0] for m in sys.modules}} & set({HEAVY!r}))\n"
        "print(json.dumps({'after_import': after_import, 'heavy': heavy}))\n")
    assert seen == {"after_import": [], "heavy": []}


def test_solve_loads_neither_yourdfpy_nor_meshcat_nor_matplotlib():
    seen = _modules_after(
        "import json, sys\n"
        "from rrrr_pin.cli import main\n"
        f"code = main({SOLVE!r} + ['--json'])\n"
        "roots = {m.split('.')[0] for m in sys.modules}\n"
        "heavy = sorted(roots & {'yourdfpy', 'trimesh', 'meshcat', 'matplotlib'})\n"
        "print(json.dumps({'code': code, 'heavy': heavy}))\n")
    assert seen == {"code": 0, "heavy": []}


@pytest.fixture(scope="module")
def boot() -> float:
    """Seconds until a fresh interpreter of this environment runs its first line (the slowest of 3).

    Before that no code of rrrr-pin runs, so no program can turn a Ctrl-C there into its own
    message; the delays below count from then.
    """
    code = "import time; print(time.time())"
    times = []
    for _ in range(3):
        start = time.time()
        done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
        times.append(float(done.stdout) - start)
    return max(times)


def _interrupt(argv: list[str], delay: float) -> tuple[int | None, str, str]:
    """Start ``rrrr-pin argv``, send SIGINT after ``delay`` s; (exit code, stdout, stderr).

    The exit code is None when the command had finished before the signal could act: it
    had exited, or it exits 0 with nothing on stderr (the signal came while the finished
    interpreter tore down, where the CLI ignores it).
    """
    proc = subprocess.Popen([str(RRRR_PIN), *argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(delay)
    early = proc.poll() is not None
    if not early:
        proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    finished = early or (proc.returncode == 0 and err == "")
    return (None if finished else proc.returncode), out, err


def _before_any_rrrr_pin_code(err: str) -> bool:
    """Python's own traceback of a SIGINT that came while the interpreter started (site, .pth files).

    No frame of the package's source is in it: no program can catch a Ctrl-C there.
    """
    return "Traceback" in err and "/rrrr_pin/" not in err


def _assert_interrupted(code, err, what) -> None:
    assert code == 130, f"{what}: exit {code}, stderr {err!r}"
    assert err == "error: interrupted\n", f"{what}: stderr {err!r}"
    assert "Traceback" not in err


def _check_ctrl_c(argv: list[str], boot: float, delay: float) -> None:
    """SIGINT ``delay`` s after the interpreter is up gives 130 and one line.

    A command that finished first is tried again sooner; a signal that still hit the
    interpreter's own start (a loaded machine) is tried again later.
    """
    when = boot + delay
    for _ in range(4):
        code, out, err = _interrupt(argv, when)
        if code is None:
            when = boot + (when - boot) / 2
        elif _before_any_rrrr_pin_code(err):
            when += 0.05
        else:
            _assert_interrupted(code, err, f"rrrr-pin {' '.join(argv)}, SIGINT after {when:.3f} s")
            return
    pytest.skip(f"rrrr-pin {' '.join(argv)}: no SIGINT landed inside it in 4 tries (last at {when:.3f} s)")


@pytest.mark.parametrize("delay", [0.05, 0.15, 0.3])
def test_ctrl_c_while_solve_starts_is_exit_130_and_one_line(boot, delay):
    _check_ctrl_c(SOLVE, boot, delay)


def test_ctrl_c_while_solve_reads_its_batch_is_exit_130():
    # stdin stays open: the command waits for its batch; the signal arrives while it reads
    proc = subprocess.Popen([str(RRRR_PIN), "solve", "--batch", "-"], stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(1.0)
    assert proc.poll() is None
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    _assert_interrupted(proc.returncode, err, "SIGINT while reading stdin")


@pytest.mark.parametrize("delay", [0.1, 0.35, 0.5, 0.7])
def test_ctrl_c_while_urdf_imports_yourdfpy_is_exit_130(boot, delay):
    """trimesh (under yourdfpy) swallows KeyboardInterrupt in its imports: the CLI exits at once instead."""
    _check_ctrl_c(["urdf"], boot, delay)
