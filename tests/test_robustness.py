"""The bad-input catalogue: every bad input gets a typed error naming it, nothing half-written.

Each row of :data:`BAD` is one bad input, checked twice: through the Python API (a
typed :class:`~rrrr_pin.errors.RrrrPinError` whose message names the bad value) and
through the CLI in-process (exactly one ``error: ...`` line on stderr, a non-zero exit,
no traceback). :data:`MUST_SOLVE` lists the hard-but-valid inputs (boundary, base axis,
singular seeds) that must be solved; :data:`STATUS` the honest non-solutions. A few real
subprocesses of the console script close the loop. Truth is the closed-form FK of eq. 1.
"""

from __future__ import annotations

import math
import os
import socket
import subprocess
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from rrrr_pin import io
from rrrr_pin.cli import COMMANDS, build_parser, main
from rrrr_pin.errors import (
    InvalidInput,
    InvalidLinkLengths,
    InvalidURDF,
    NoSolution,
    OutsideArmClass,
    RrrrPinError,
    Unreachable,
    ViewerError,
)
from rrrr_pin.ik import family
from rrrr_pin.ik.batch import newton_batch
from rrrr_pin.ik.newton import newton
from rrrr_pin.kinematics import workspace
from rrrr_pin.kinematics.dh import PAPER_LINKS, LinkLengths, fk_position
from rrrr_pin.methods import METHODS, solve
from rrrr_pin.paper import paper_newton
from rrrr_pin.robot.model import load
from rrrr_pin.robot.urdf import urdf_string

NAN, INF = float("nan"), float("inf")
P = [1.5, -1.0, 2.5]  # the paper's first target [m]
PS = [str(v) for v in P]
HOLE = LinkLengths(0.3, 0.7, 0.45, 0.2)  # a2 != a3: inner radius 0.05 m about (0, 0, 0.3)
HOLE_ARGS = ["--links", "0.3", "0.7", "0.45", "0.2"]
EXE = Path(sys.executable).with_name("rrrr-pin")


@pytest.fixture(scope="module")
def robot():
    return load()


@pytest.fixture(scope="module")
def hole_robot():
    return load(links=HOLE)


def _replace_joint(xml: str, name: str, new: str) -> str:
    start = xml.index(f'<joint name="{name}"')
    end = xml.index("</joint>", start) + len("</joint>")
    return xml[:start] + new + xml[end:]


def _limited_urdf() -> str:
    """The paper's arm with every joint limited to [-0.1, 0.1] rad."""
    xml = urdf_string(PAPER_LINKS)
    return xml.replace(f'lower="{-math.pi!r}" upper="{math.pi!r}"', 'lower="-0.1" upper="0.1"')


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """Bad input files, by name, in a module-wide folder."""
    root = tmp_path_factory.mktemp("bad")
    good = urdf_string(PAPER_LINKS)
    j2 = good[good.index('<joint name="j2"') : good.index("</joint>", good.index('<joint name="j2"')) + 8]
    contents = {
        "not_xml.urdf": "this is not XML\n",
        "empty.urdf": "",
        "not_robot.urdf": "<?xml version='1.0'?>\n<model name='x'/>\n",
        "prismatic.urdf": _replace_joint(good, "j2", j2.replace('type="revolute"', 'type="prismatic"')),
        "missing_joint.urdf": _replace_joint(good, "j4", ""),
        "no_endpoint.urdf": good.replace("endpoint", "tip"),
        "limited.urdf": _limited_urdf(),
        "bad_row.csv": "x,y,z\n1.5,-1,2.5\n1,oops,2\n1,2\n-1.8,0.5,1.5\n",
        "empty.csv": "",
        "no_header.csv": "1.5,-1,2.5\n",
        "header_only.csv": "x,y,z\n",
        "wrong_header.csv": "x,y\n1,2\n",
        "a_file": "I am a file, not a folder\n",
    }
    for name, text in contents.items():
        (root / name).write_text(text, encoding="utf-8")
    (root / "a_dir").mkdir()
    (root / "a_dir" / "keep.txt").write_text("keep\n")
    for name in ("prismatic.urdf", "missing_joint.urdf", "no_endpoint.urdf", "limited.urdf"):
        assert contents[name] != good, name  # the edit did change something
    return root


@pytest.fixture
def busy_port():
    """A port on 127.0.0.1 that something is listening on."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        sock.listen()
        yield sock.getsockname()[1]


def run_cli(capsys, argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def assert_one_error_line(err: str, *needles: str) -> str:
    lines = err.strip("\n").splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("error: "), err
    assert "Traceback" not in err
    for needle in needles:
        assert needle.lower() in lines[0].lower(), (needle, lines[0])
    return lines[0]


# ---------------------------------------------------------------------------------- the catalogue


@dataclass(frozen=True)
class Bad:
    """One bad input: the API call that must raise, and the CLI line that must fail.

    ``api(ctx)`` and ``argv`` may use ``ctx.files`` (a folder of bad files) and
    ``ctx.port`` (a busy port); ``{files}`` and ``{port}`` in ``argv`` are replaced.
    """

    id: str
    api: Callable | None
    error: type
    needle: str
    argv: tuple[str, ...] | None
    cli_needle: str | None = None
    code: int = 2


@dataclass
class Ctx:
    files: Path
    port: int
    robot: object
    hole: object


def _newton(ctx, target=P, q0=(0.0, 0.0, 0.0, 0.0), **kw):
    r = ctx.robot
    return newton(r.model, r.data, r.frame_id, target, q0, **kw)


def _serve(ctx):
    from rrrr_pin import viz

    scene = viz.Scene(viz.Arm(np.zeros(4), "zero"), target=np.array(P))
    server, vis = viz.serve(ctx.robot, scene, port=ctx.port)  # must raise; clean up if not
    server.close()


BAD = [
    # targets
    Bad("target-nan", lambda c: solve(c.robot, [NAN, 0, 1]), InvalidInput, "nan", ("solve", "nan", "0", "1")),
    Bad("target-inf", lambda c: solve(c.robot, [INF, 0, 1]), InvalidInput, "inf", ("solve", "inf", "0", "1")),
    Bad(
        "target-huge",
        lambda c: solve(c.robot, [1e400, 0, 1]),
        InvalidInput,
        "inf",
        ("solve", "1e400", "0", "1"),
        "'1e400' is not a finite",
    ),
    Bad(
        "target-minus-inf",
        lambda c: solve(c.robot, [0, -INF, 1]),
        InvalidInput,
        "-inf",
        ("solve", "0", "-inf", "1"),
        "'-inf' is not a finite",
    ),
    Bad("target-text", lambda c: solve(c.robot, ["a", 0, 1]), InvalidInput, "'a'", ("solve", "a", "0", "1")),
    Bad("target-none", lambda c: solve(c.robot, [None, 0, 1]), InvalidInput, "None", None),
    Bad(
        "target-2-values",
        lambda c: solve(c.robot, [1, 2]),
        InvalidInput,
        "[1, 2]",
        ("solve", "1", "2"),
        "got 2",
    ),
    Bad(
        "target-4-values",
        lambda c: solve(c.robot, [1, 2, 3, 4]),
        InvalidInput,
        "[1, 2, 3, 4]",
        ("solve", "1", "2", "3", "4"),
        "got 4",
    ),
    Bad("target-matrix", lambda c: solve(c.robot, [P, P]), InvalidInput, "shape (2, 3)", None),
    Bad(
        "target-with-batch",
        None,
        InvalidInput,
        "",
        ("solve", *PS, "--batch", "{files}/bad_row.csv"),
        "--batch",
    ),
    Bad("newton-target-nan", lambda c: _newton(c, target=[0, NAN, 1]), InvalidInput, "nan", None),
    Bad(
        "batch-targets-nan",
        lambda c: newton_batch([P, [0, 0, NAN]], np.zeros(4), PAPER_LINKS),
        InvalidInput,
        "nan",
        None,
    ),
    Bad(
        "family-target-nan",
        lambda c: family.closest([NAN, 0, 1], np.zeros(4), PAPER_LINKS),
        InvalidInput,
        "nan",
        None,
    ),
    # guesses
    Bad(
        "guess-nan",
        lambda c: solve(c.robot, P, guess=[NAN, 0, 0, 0]),
        InvalidInput,
        "nan",
        ("solve", *PS, "--guess", "nan", "0", "0", "0"),
    ),
    Bad(
        "guess-inf",
        lambda c: solve(c.robot, P, guess_deg=[0, INF, 0, 0]),
        InvalidInput,
        "inf",
        ("solve", *PS, "--guess", "0", "inf", "0", "0"),
    ),
    Bad(
        "guess-text",
        lambda c: solve(c.robot, P, guess=["x", 0, 0, 0]),
        InvalidInput,
        "'x'",
        ("solve", *PS, "--guess", "x", "0", "0", "0"),
    ),
    Bad(
        "guess-3-values",
        lambda c: solve(c.robot, P, guess=[0, 0, 0]),
        InvalidInput,
        "shape (3,)",
        ("solve", *PS, "--guess", "0", "0", "0"),
        "--guess",
    ),
    Bad(
        "guess-5-values",
        lambda c: solve(c.robot, P, guess=[0] * 5),
        InvalidInput,
        "shape (5,)",
        ("solve", *PS, "--guess", "0", "0", "0", "0", "0"),
        "unrecognized arguments: 0",
    ),
    Bad(
        "guess-both-units",
        lambda c: solve(c.robot, P, guess=[0] * 4, guess_deg=[0] * 4),
        InvalidInput,
        "guess",
        None,
    ),
    Bad("newton-seed-3-values", lambda c: _newton(c, q0=[0, 0, 0]), InvalidInput, "seed", None),
    Bad(
        "family-seed-nan", lambda c: family.closest(P, [0, NAN, 0, 0], PAPER_LINKS), InvalidInput, "nan", None
    ),
    # link lengths
    Bad(
        "links-nan",
        lambda c: LinkLengths(2, 1, NAN, 0.5),
        InvalidLinkLengths,
        "a3 nan",
        ("solve", *PS, "--links", "2", "1", "nan", "0.5"),
        "'nan'",
    ),
    Bad(
        "links-inf",
        lambda c: load(links=[INF, 1, 1, 0.5]),
        InvalidLinkLengths,
        "a1 inf",
        ("urdf", "--links", "inf", "1", "1", "0.5"),
        "'inf'",
    ),
    Bad(
        "links-text",
        lambda c: LinkLengths(2, "one", 1, 0.5),
        InvalidLinkLengths,
        "a2 'one'",
        ("solve", *PS, "--links", "2", "one", "1", "0.5"),
        "'one'",
    ),
    Bad(
        "links-zero",
        lambda c: LinkLengths(2, 1, 1, 0),
        InvalidLinkLengths,
        "a4 0",
        ("solve", *PS, "--links", "2", "1", "1", "0"),
        "a4 0",
    ),
    Bad(
        "links-negative",
        lambda c: load(links=[2, -1, 1, 0.5]),
        InvalidLinkLengths,
        "a2 -1",
        ("urdf", "--links", "2", "-1", "1", "0.5"),
        "a2 -1",
    ),
    Bad(
        "links-3-values",
        lambda c: LinkLengths.from_sequence([2, 1, 1]),
        InvalidLinkLengths,
        "[2, 1, 1]",
        ("solve", *PS, "--links", "2", "1", "1"),
        "--links",
    ),
    Bad(
        "links-and-urdf",
        lambda c: load(c.files / "limited.urdf", links=PAPER_LINKS),
        InvalidInput,
        "limited.urdf",
        ("solve", *PS, "--links", "2", "1", "1", "0.5", "--urdf", "{files}/limited.urdf"),
        "not allowed with",
    ),
    # the workspace
    Bad(
        "target-outside",
        lambda c: solve(c.robot, [3, 0, 2]),
        Unreachable,
        "[3.0, 0.0, 2.0]",
        ("solve", "3", "0", "2"),
        "beyond the outer radius",
    ),
    Bad(
        "target-above-reach",
        lambda c: solve(c.robot, [0, 0, 4.6]),
        Unreachable,
        "4.6",
        ("solve", "0", "0", "4.6"),
        "4.6",
    ),
    Bad(
        "target-in-inner-hole",
        lambda c: solve(c.hole, [0.01, 0, 0.3]),
        Unreachable,
        "inside the inner hole",
        ("solve", "0.01", "0", "0.3", *HOLE_ARGS),
        "inside the inner hole",
    ),
    Bad(
        "target-on-axis-in-hole",
        lambda c: solve(c.hole, [0, 0, 0.33]),
        Unreachable,
        "0.33",
        ("view", "0", "0", "0.33", *HOLE_ARGS, "--html", "{files}/hole.html"),
        "inside the inner hole",
    ),
    Bad(
        "family-outside",
        lambda c: family.pitch_windows([0, 0, 5], PAPER_LINKS, shoulder="front"),
        Unreachable,
        "[0.0, 0.0, 5.0]",
        None,
    ),
    Bad(
        "geometric-no-branch",
        lambda c: solve(c.robot, [0, 0, 4.45], method="geometric"),
        NoSolution,
        "[0.0, 0.0, 4.45]",
        ("solve", "0", "0", "4.45", "--method", "geometric"),
        "geometric",
        code=1,
    ),
    # options
    Bad(
        "tol-zero",
        lambda c: solve(c.robot, P, tol=0.0),
        InvalidInput,
        "tolerance 0.0",
        ("solve", *PS, "--tol", "0"),
        "'0' must be > 0",
    ),
    Bad(
        "tol-negative",
        lambda c: solve(c.robot, P, tol=-1e-9),
        InvalidInput,
        "-1e-09",
        ("solve", *PS, "--tol", "-1e-9"),
        "'-1e-9'",
    ),
    Bad(
        "tol-nan",
        lambda c: solve(c.robot, P, tol=NAN),
        InvalidInput,
        "nan",
        ("solve", *PS, "--tol", "nan"),
        "'nan'",
    ),
    Bad(
        "tol-paper-zero",
        lambda c: solve(c.robot, P, method="paper", tol=0.0),
        InvalidInput,
        "tolerance 0.0",
        ("solve", *PS, "--method", "paper", "--tol", "0"),
        "'0'",
    ),
    Bad(
        "batch-tol-zero",
        lambda c: newton_batch([P], np.zeros(4), PAPER_LINKS, tol=0.0),
        InvalidInput,
        "tolerance 0.0",
        None,
    ),
    Bad(
        "max-iter-zero",
        lambda c: solve(c.robot, P, max_iter=0),
        InvalidInput,
        "iteration cap 0",
        ("solve", *PS, "--max-iter", "0"),
        "'0' must be >= 1",
    ),
    Bad(
        "max-iter-negative",
        lambda c: solve(c.robot, P, method="paper", max_iter=-3),
        InvalidInput,
        "iteration cap -3",
        ("solve", *PS, "--method", "paper", "--max-iter", "-3"),
        "'-3'",
    ),
    Bad(
        "max-iter-fraction",
        lambda c: solve(c.robot, P, max_iter=2.5),
        InvalidInput,
        "2.5",
        ("solve", *PS, "--max-iter", "2.5"),
        "'2.5'",
    ),
    Bad(
        "batch-max-iter-zero",
        lambda c: newton_batch([P], np.zeros(4), PAPER_LINKS, max_iter=0),
        InvalidInput,
        "iteration cap 0",
        None,
    ),
    Bad(
        "method-unknown",
        lambda c: solve(c.robot, P, method="magic"),
        InvalidInput,
        "'magic'",
        ("solve", *PS, "--method", "magic"),
        "'magic'",
    ),
    Bad(
        "sample-count-negative",
        lambda c: workspace.sample_reachable(-1, PAPER_LINKS, rng=np.random.default_rng(0)),
        InvalidInput,
        "-1",
        None,
    ),
    # URDF files
    Bad(
        "urdf-not-xml",
        lambda c: load(c.files / "not_xml.urdf"),
        InvalidURDF,
        "not_xml.urdf",
        ("solve", *PS, "--urdf", "{files}/not_xml.urdf"),
        "not well-formed XML",
    ),
    Bad(
        "urdf-empty",
        lambda c: load(c.files / "empty.urdf"),
        InvalidURDF,
        "empty.urdf",
        ("solve", *PS, "--urdf", "{files}/empty.urdf"),
        "empty.urdf",
    ),
    Bad(
        "urdf-not-robot",
        lambda c: load(c.files / "not_robot.urdf"),
        InvalidURDF,
        "<model>",
        ("view", *PS, "--urdf", "{files}/not_robot.urdf", "--html", "{files}/x.html"),
        "<model>",
    ),
    Bad(  # it loads (newton solves any chain); the closed forms say which structural test failed
        "urdf-prismatic",
        lambda c: solve(load(c.files / "prismatic.urdf"), (1.5, -1.0, 2.5), method="min-norm"),
        OutsideArmClass,
        "four revolute joints",
        ("solve", *PS, "--urdf", "{files}/prismatic.urdf", "--method", "min-norm"),
        "j2 (PZ)",
    ),
    Bad(
        "urdf-missing-joint",
        lambda c: load(c.files / "missing_joint.urdf"),
        InvalidURDF,
        "missing_joint.urdf",
        ("solve", *PS, "--urdf", "{files}/missing_joint.urdf"),
        "missing_joint.urdf",
    ),
    Bad(
        "urdf-no-endpoint",
        lambda c: load(c.files / "no_endpoint.urdf"),
        InvalidURDF,
        "'endpoint'",
        ("solve", *PS, "--urdf", "{files}/no_endpoint.urdf"),
        "'endpoint'",
    ),
    Bad(
        "urdf-does-not-exist",
        lambda c: load(c.files / "nope.urdf"),
        InvalidURDF,
        "nope.urdf: does not exist",
        ("solve", *PS, "--urdf", "{files}/nope.urdf"),
        "nope.urdf: does not exist",
    ),
    Bad(
        "urdf-is-a-directory",
        lambda c: load(c.files / "a_dir"),
        InvalidURDF,
        "a_dir: is a directory",
        ("view", *PS, "--urdf", "{files}/a_dir", "--html", "{files}/x.html"),
        "is a directory",
    ),
    # batch files (a bad row fails that row only: exit 1; a bad file: exit 2)
    Bad(
        "batch-bad-row",
        None,
        InvalidInput,
        "",
        ("solve", "--batch", "{files}/bad_row.csv"),
        "line 3: 'oops'",
        code=1,
    ),
    Bad("batch-empty", None, InvalidInput, "", ("solve", "--batch", "{files}/empty.csv"), "is empty"),
    Bad("batch-no-header", None, InvalidInput, "", ("solve", "--batch", "{files}/no_header.csv"), "header"),
    Bad(
        "batch-wrong-header",
        None,
        InvalidInput,
        "",
        ("solve", "--batch", "{files}/wrong_header.csv"),
        "['x', 'y']",
    ),
    Bad(
        "batch-header-only",
        None,
        InvalidInput,
        "",
        ("solve", "--batch", "{files}/header_only.csv"),
        "no rows",
    ),
    Bad("batch-missing", None, InvalidInput, "", ("solve", "--batch", "{files}/nope.csv"), "nope.csv"),
    Bad("batch-is-a-directory", None, InvalidInput, "", ("solve", "--batch", "{files}/a_dir"), "a_dir"),
    # output paths
    Bad(
        "output-is-a-directory",
        lambda c: io.write_atomic(c.files / "a_dir", "x"),
        InvalidInput,
        "is a directory",
        ("urdf", "-o", "{files}/a_dir"),
        "a_dir' is a directory",
    ),
    Bad(
        "output-in-missing-dir",
        lambda c: io.write_atomic(c.files / "no" / "x.urdf", "x"),
        InvalidInput,
        "missing directory",
        ("urdf", "-o", "{files}/no/x.urdf"),
        "missing directory",
    ),
    Bad(
        "output-under-a-file",
        lambda c: io.write_atomic(c.files / "a_file" / "x", "x"),
        InvalidInput,
        "a_file",
        ("urdf", "--output", "{files}/a_file/x.urdf"),
        "a_file",
    ),
    Bad(
        "view-html-directory",
        None,
        InvalidInput,
        "",
        ("view", *PS, "--html", "{files}/a_dir"),
        "is a directory",
    ),
    Bad(
        "view-html-missing-dir",
        None,
        InvalidInput,
        "",
        ("view", *PS, "--html", "{files}/no/s.html"),
        "missing directory",
    ),
    Bad(
        "reproduce-out-is-a-file",
        None,
        InvalidInput,
        "",
        ("reproduce", "--out", "{files}/a_file"),
        "is a file",
    ),
    Bad(
        "reproduce-json-directory",
        None,
        InvalidInput,
        "",
        ("reproduce", "--out", "{files}/a_dir", "--json", "{files}/a_dir"),
        "is a directory",
    ),
    Bad(
        "reproduce-markdown-directory",
        None,
        InvalidInput,
        "",
        ("reproduce", "--out", "{files}/a_dir", "--markdown", "{files}/a_dir"),
        "is a directory",
    ),
    Bad(
        "bench-json-directory",
        None,
        InvalidInput,
        "",
        ("bench", "--json", "{files}/a_dir"),
        "a_dir' is a directory",
    ),
    Bad(
        "path-csv-directory",
        None,
        InvalidInput,
        "",
        ("path", "line", *PS, "1.5", "-0.5", "2.5", "--csv", "{files}/a_dir"),
        "a_dir' is a directory",
    ),
    Bad(
        "path-html-directory",
        None,
        InvalidInput,
        "",
        ("path", "line", *PS, "1.5", "-0.5", "2.5", "--html", "{files}/a_dir"),
        "a_dir' is a directory",
    ),
    Bad(
        "path-plot-directory",
        None,
        InvalidInput,
        "",
        ("path", "line", *PS, "1.5", "-0.5", "2.5", "--plot", "{files}/a_dir"),
        "a_dir' is a directory",
    ),
    # the viewer
    Bad("busy-port", _serve, ViewerError, "{port}", ("view", *PS, "--port", "{port}"), "port {port}"),
    Bad("port-out-of-range", None, InvalidInput, "", ("view", *PS, "--port", "70000"), "'70000'"),
    # the command line itself
    Bad("no-command", None, InvalidInput, "", (), "COMMAND"),
    Bad("unknown-command", None, InvalidInput, "", ("fly",), "'fly'"),
]
assert len({row.id for row in BAD}) == len(BAD)


@pytest.fixture
def ctx(files, busy_port, robot, hole_robot):
    return Ctx(files, busy_port, robot, hole_robot)


def _needs(row: Bad):
    """Skip a CLI row whose sub-command is not built yet (bench, path)."""
    if row.argv and row.argv[0] in COMMANDS:
        choices = build_parser()._subparsers._group_actions[0].choices
        if row.argv[0] not in choices:
            pytest.skip(f"`rrrr-pin {row.argv[0]}` is not built yet")


@pytest.mark.parametrize("row", [r for r in BAD if r.api is not None], ids=lambda r: r.id)
def test_api_raises_a_typed_error_naming_the_value(row, ctx):
    with pytest.raises(row.error) as info:
        row.api(ctx)
    assert isinstance(info.value, RrrrPinError)
    message = str(info.value)
    assert "\n" not in message
    assert row.needle.format(port=ctx.port) in message


@pytest.mark.parametrize("row", [r for r in BAD if r.argv is not None], ids=lambda r: r.id)
def test_cli_prints_one_error_line_and_exits_non_zero(row, ctx, capsys):
    _needs(row)
    argv = [a.format(files=ctx.files, port=ctx.port) for a in row.argv]
    before = sorted(p.name for p in ctx.files.rglob("*"))
    code, out, err = run_cli(capsys, argv)
    assert code == row.code, err
    if row.id == "batch-bad-row":  # one line per bad row; the good rows are solved
        assert err.count("error: ") == 2 and "line 4: expected 3 values" in err and "Traceback" not in err
        assert "line 3: 'oops' is not a number" in err and out.count("(ok,") == 2
        return
    assert_one_error_line(err, (row.cli_needle or row.needle).format(port=ctx.port))
    assert sorted(p.name for p in ctx.files.rglob("*")) == before  # nothing written, nothing created


def test_unreachable_carries_its_numbers(robot, hole_robot):
    with pytest.raises(Unreachable) as info:
        solve(robot, [3.0, 0.0, 2.0])
    assert (info.value.distance, info.value.r_min, info.value.r_max) == (3.0, 0.0, 2.5)
    with pytest.raises(Unreachable) as info:
        solve(hole_robot, [0.0, 0.04, 0.3])
    assert info.value.distance == pytest.approx(0.04) and info.value.r_min == pytest.approx(0.05)
    assert info.value.r_max == pytest.approx(1.35)


# ---------------------------------------------------------------------------------- must solve

SHOULDER = np.array([0.0, 0.0, 2.0])
# Boundary and base-axis targets (name, links, target [m]). On the boundary the family is one
# point and a 1e-10 m residual moves the joints by ~sqrt(1e-10) ~ 1e-5 rad; validate() allows it.
MUST_SOLVE = [
    ("outer-boundary-x", PAPER_LINKS, (2.5, 0.0, 2.0)),
    ("outer-boundary-diagonal", PAPER_LINKS, tuple(SHOULDER + 2.5 * np.array([0.6, -0.8, 0.0]))),
    ("outer-boundary-top", PAPER_LINKS, (0.0, 0.0, 4.5)),
    ("outer-boundary-bottom", PAPER_LINKS, (0.0, 0.0, -0.5)),
    ("inner-boundary", HOLE, (0.05, 0.0, 0.3)),
    ("inner-boundary-on-axis", HOLE, (0.0, 0.0, 0.35)),
    ("hole-outer-boundary", HOLE, (1.35, 0.0, 0.3)),
    ("base-axis-above", PAPER_LINKS, (0.0, 0.0, 3.0)),
    ("base-axis-shoulder-level", PAPER_LINKS, (0.0, 0.0, 2.0)),
    ("base-axis-below", PAPER_LINKS, (0.0, 0.0, 0.0)),
    ("base-axis-hole-links", HOLE, (0.0, 0.0, 1.0)),
]
SOLVERS = [m for m in METHODS if m != "geometric"]  # geometric: one branch, may not exist (NoSolution)


def _robot_for(links, robot, hole_robot):
    return robot if links == PAPER_LINKS else hole_robot


@pytest.mark.parametrize("method", [*SOLVERS, "geometric"])
@pytest.mark.parametrize("name, links, target", MUST_SOLVE, ids=[c[0] for c in MUST_SOLVE])
def test_hard_but_valid_targets_are_solved(name, links, target, method, robot, hole_robot):
    arm = _robot_for(links, robot, hole_robot)
    try:
        result = solve(arm, target, method=method)
    except NoSolution:
        assert method == "geometric"
        return
    bound = 5e-6 if method == "paper" else 1e-9
    assert result.converged, result.status
    assert np.linalg.norm(fk_position(result.q, links) - target) < bound
    assert result.position_error == pytest.approx(
        np.linalg.norm(fk_position(result.q, links) - target), abs=1e-12
    )


@pytest.mark.parametrize("method", SOLVERS)
@pytest.mark.parametrize("name, links, target", [c[:3] for c in MUST_SOLVE], ids=[c[0] for c in MUST_SOLVE])
def test_boundary_and_axis_answers_are_validated(name, links, target, method, robot, hole_robot):
    result = solve(_robot_for(links, robot, hole_robot), target, method=method)
    assert result.converged and result.validated, result.validation


@pytest.mark.parametrize("name, links, target", [c[:3] for c in MUST_SOLVE], ids=[c[0] for c in MUST_SOLVE])
def test_cli_solves_boundary_and_axis_targets(name, links, target, capsys):
    args = [repr(float(v)) for v in target] + ([] if links == PAPER_LINKS else HOLE_ARGS)
    code, out, err = run_cli(capsys, ["solve", *args, "--json"])
    assert code == 0, err
    assert err == "" and '"validated": true' in out


SINGULAR_SEEDS_DEG = {
    "zero": (0, 0, 0, 0),
    "stretched-up": (0, 90, 0, 0),
    "stretched-back": (180, 0, 0, 0),
    "folded-elbow": (0, 0, 180, 0),
    "folded-wrist": (0, 0, 0, 180),
    "folded-both": (0, 0, 180, 180),
}


@pytest.mark.parametrize("method", ["newton", "paper", "closest"])
@pytest.mark.parametrize("seed", SINGULAR_SEEDS_DEG.values(), ids=SINGULAR_SEEDS_DEG.keys())
def test_singular_seeds_are_solved(seed, method, robot):
    result = solve(robot, P, method=method, guess_deg=seed)
    assert result.converged and result.validated, (result.status, result.validation)
    assert np.linalg.norm(fk_position(result.q, PAPER_LINKS) - P) < (5e-6 if method == "paper" else 1e-10)


@pytest.mark.parametrize("seed", SINGULAR_SEEDS_DEG.values(), ids=SINGULAR_SEEDS_DEG.keys())
def test_cli_singular_seed_exits_zero(seed, capsys):
    code, _, err = run_cli(capsys, ["solve", *PS, "--guess", *map(str, seed)])
    assert code == 0 and err == ""


# ---------------------------------------------------------------------------------- honest status


def _true_error(q, target, links=PAPER_LINKS):
    return float(np.linalg.norm(fk_position(np.asarray(q, dtype=float), links) - np.asarray(target)))


def test_iteration_cap_is_reported(robot, capsys):
    result = solve(robot, P, max_iter=1)
    assert not result.converged and result.status == "max_iter"
    assert (
        result.position_error == pytest.approx(_true_error(result.q, P), abs=1e-12)
        and result.position_error > 1e-3
    )
    code, out, err = run_cli(capsys, ["solve", *PS, "--max-iter", "1"])
    assert code == 1 and "max_iter" in out
    assert_one_error_line(err, "did not solve", "max_iter")


def test_paper_iteration_cap_is_reported(robot, capsys):
    result = solve(robot, P, method="paper", max_iter=5)
    assert not result.converged and result.status == "max_iter" and result.iterations == 5
    assert result.position_error == pytest.approx(_true_error(result.q, P), abs=1e-12)
    code, out, _ = run_cli(capsys, ["solve", *PS, "--method", "paper", "--max-iter", "5", "--json"])
    assert code == 1 and '"converged": false' in out and '"status": "max_iter"' in out


def test_singularity_it_cannot_leave_is_stalled(robot):
    # From the stretched arm along +x the Jacobian has no x column: a target behind is a dead end.
    target = [-2.0, 0.0, 2.0]
    result = newton(robot.model, robot.data, robot.frame_id, target, np.zeros(4), restarts=0)
    assert not result.converged and result.status == "stalled"
    assert result.position_error == pytest.approx(_true_error(result.q, target), abs=1e-12)
    assert result.position_error > 1.0
    rescued = newton(robot.model, robot.data, robot.frame_id, target, np.zeros(4))  # with restarts
    assert rescued.converged and _true_error(rescued.q, target) < 1e-10


def test_joint_limit_is_reported(files, capsys):
    limited = load(files / "limited.urdf")
    assert np.allclose(limited.model.upperPositionLimit, 0.1)
    target = [0.0, 2.0, 2.5]  # needs q1 = +-90 deg, far outside [-0.1, 0.1] rad
    result = newton(limited.model, limited.data, limited.frame_id, target, np.zeros(4), respect_limits=True)
    assert not result.converged and result.status == "joint_limit"
    assert np.all(np.abs(result.q) <= 0.1 + 1e-12)
    assert result.position_error == pytest.approx(_true_error(result.q, target), abs=1e-12)
    via_solve = solve(limited, target, respect_limits=True)
    assert via_solve.status == "joint_limit" and not via_solve.converged
    code, out, err = run_cli(
        capsys, ["solve", *map(str, target), "--urdf", files / "limited.urdf", "--respect-limits"]
    )
    assert code == 1 and "joint_limit" in out
    assert_one_error_line(err, "joint_limit")


def test_paper_step_stop_is_not_hidden(robot, capsys):
    # A step tolerance of 1000 deg stops the paper's iteration at once: "converged" in its sense,
    # but the position error (the true FK error) shows it is not a solution, and the CLI says so.
    result = solve(robot, P, method="paper", tol=1000.0)
    assert result.converged and result.iterations == 1
    assert result.position_error == pytest.approx(_true_error(result.q, P), abs=1e-12)
    assert result.position_error > 0.1 and result.validated is False
    raw = paper_newton(robot.model, robot.data, robot.frame_id, P, [-30, 0, -30, 60], tol=1000.0)
    assert raw.converged and raw.position_error == pytest.approx(result.position_error, abs=1e-12)
    code, out, err = run_cli(capsys, ["solve", *PS, "--method", "paper", "--tol", "1000"])
    assert code == 1
    line = assert_one_error_line(err, "did not solve", "position error")
    assert f"{result.position_error:.3e}" in line


# ---------------------------------------------------------------------------------- nothing half-written


def _tree(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def test_failed_urdf_leaves_no_file_and_keeps_an_old_one(tmp_path, capsys):
    out = tmp_path / "arm.urdf"
    code, _, err = run_cli(capsys, ["urdf", "--links", "2", "1", "1", "0", "-o", out])
    assert code == 2 and not out.exists() and list(tmp_path.iterdir()) == []
    out.write_text("old\n")
    code, _, err = run_cli(capsys, ["urdf", "--links", "2", "nan", "1", "1", "-o", out])
    assert code == 2 and out.read_text() == "old\n" and [p.name for p in tmp_path.iterdir()] == ["arm.urdf"]


def test_write_failing_midway_keeps_the_old_file(tmp_path, capsys, monkeypatch):
    out = tmp_path / "arm.urdf"
    out.write_text("old\n")

    def full_disk(*_args, **_kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(io.os, "replace", full_disk)
    code, _, err = run_cli(capsys, ["urdf", "-o", out])
    assert code == 2
    assert_one_error_line(err, "arm.urdf", "No space left on device")
    assert _tree(tmp_path) == {"arm.urdf": b"old\n"}  # no temporary file left either


def test_interrupted_write_leaves_nothing(tmp_path, capsys, monkeypatch):
    out = tmp_path / "arm.urdf"

    def interrupt(_fd):
        raise KeyboardInterrupt

    monkeypatch.setattr(io.os, "fsync", interrupt)
    code, _, err = run_cli(capsys, ["urdf", "-o", out])
    assert code == 130
    assert_one_error_line(err, "interrupted")
    assert list(tmp_path.iterdir()) == []


def test_failed_view_leaves_no_html(tmp_path, capsys):
    out = tmp_path / "scene.html"
    code, _, err = run_cli(capsys, ["view", "9", "9", "9", "--html", out])
    assert code == 2 and not out.exists()
    out.write_text("old scene\n")
    code, _, err = run_cli(capsys, ["view", *PS, "--urdf", tmp_path / "nope.urdf", "--html", out])
    assert code == 2 and _tree(tmp_path) == {"scene.html": b"old scene\n"}


def test_directory_output_is_untouched(files, capsys):
    before = _tree(files / "a_dir")
    for argv in (["urdf", "-o", files / "a_dir"], ["view", *PS, "--html", files / "a_dir"]):
        code, _, err = run_cli(capsys, argv)
        assert code == 2 and "is a directory" in err
    assert _tree(files / "a_dir") == before


def test_failed_reproduce_creates_no_folder(tmp_path, capsys):
    figures = tmp_path / "figs"
    code, _, err = run_cli(capsys, ["reproduce", "--out", figures, "--json", tmp_path / "missing" / "r.json"])
    assert code == 2 and "missing directory" in err
    assert not figures.exists()


# ---------------------------------------------------------------------------------- the CLI's error handling


def test_internal_error_is_one_line_exit_3(monkeypatch, capsys):
    from rrrr_pin.cli import urdf_cmd

    def boom(_links):
        raise ZeroDivisionError("float division by zero")

    monkeypatch.setattr(urdf_cmd, "urdf_string", boom)
    monkeypatch.delenv("RRRR_PIN_DEBUG", raising=False)
    code, _, err = run_cli(capsys, ["urdf"])
    assert code == 3
    assert_one_error_line(err, "internal error: ZeroDivisionError", "RRRR_PIN_DEBUG=1")
    monkeypatch.setenv("RRRR_PIN_DEBUG", "1")
    with pytest.raises(ZeroDivisionError):
        main(["urdf"])


def test_interrupt_exits_130(monkeypatch, capsys):
    from rrrr_pin.cli import urdf_cmd

    def interrupt(_links):
        raise KeyboardInterrupt

    monkeypatch.setattr(urdf_cmd, "urdf_string", interrupt)
    code, _, err = run_cli(capsys, ["urdf"])
    assert code == 130
    assert_one_error_line(err, "interrupted")


def test_multi_line_messages_become_one_line(monkeypatch, capsys):
    from rrrr_pin.cli import urdf_cmd

    def bad(_links):
        raise InvalidURDF("x.urdf", "first line\nsecond line\n\tthird")

    monkeypatch.setattr(urdf_cmd, "urdf_string", bad)
    code, _, err = run_cli(capsys, ["urdf"])
    assert code == 2
    assert_one_error_line(err, "first line second line third")


def test_help_returns_zero_in_process(capsys):
    assert main(["--help"]) == 0 and "COMMAND" in capsys.readouterr().out
    assert main(["solve", "--help"]) == 0 and "--max-iter" in capsys.readouterr().out


@pytest.mark.parametrize("x", ["-1.8", "-1.8e0", "-18E-1", "-1.80"])
def test_negative_numbers_are_values_not_options(x, capsys):
    code, out, err = run_cli(
        capsys, ["solve", x, "0.5", "1.5", "--guess", "-90", "-6e1", "-30", "0", "--json"]
    )
    assert code == 0, err
    assert '"target": [-1.8, 0.5, 1.5]' in out


# ---------------------------------------------------------------------------------- real processes


def _run(*args):
    return subprocess.run(
        [str(EXE), *map(str, args)],
        capture_output=True,
        text=True,
        timeout=60,
        env={**os.environ, "RRRR_PIN_DEBUG": ""},
    )


def test_console_script_errors_have_no_traceback(files, busy_port):
    cases = [
        (["solve", "nan", "0", "1"], 2, "'nan'"),
        (["solve", *PS, "--urdf", files / "prismatic.urdf", "--method", "closest"], 2, "four revolute joints"),
        (["solve", "0.01", "0", "0.3", *HOLE_ARGS], 2, "inner hole"),
        (["urdf", "-o", files / "a_dir"], 2, "is a directory"),
        (["view", *PS, "--port", busy_port], 2, f"port {busy_port}"),
        (["solve", *PS, "--max-iter", "1"], 1, "max_iter"),
    ]
    procs = [
        subprocess.Popen(
            [str(EXE), *map(str, argv)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
        )
        for argv, _, _ in cases
    ]
    for proc, (argv, code, needle) in zip(procs, cases, strict=True):
        out, err = proc.communicate(timeout=60)
        assert proc.returncode == code, (argv, err)
        assert_one_error_line(err, needle)


# ---------------------------------------------------------------------------------- found by the properties


@pytest.mark.parametrize("target", [(0.0, 0.0, 3.0), (0.0, 0.0, 2.5)])
def test_on_axis_target_is_solved(target, robot):
    result = solve(robot, target)
    assert result.converged and result.validated and _true_error(result.q, target) < 1e-10


def test_near_axis_target_converges(robot):
    result = solve(robot, (6e-10, 0.0, 2.5))
    assert result.converged, (result.status, result.position_error)


@pytest.mark.parametrize("target", [(1e-8, 0.0, 3.0), (1e-9, 0.0, 3.0), (0.0, 1e-10, 3.0)])
def test_near_axis_answer_is_validated(target, robot):
    result = solve(robot, target)
    assert result.converged and _true_error(result.q, target) < 1e-10  # a correct answer ...
    assert result.validated, result.validation  # ... that validate() should accept


@pytest.mark.parametrize("method", ["newton", "closest"])
def test_straight_elbow_answer_is_validated(method):
    links = LinkLengths(1.0, 1.0, 1.0, 1.0)
    q = np.array([0.0, 1.0, 0.0, 1.0])
    target = fk_position(q, links)
    result = solve(load(links=links), target, method=method, guess=q)
    assert result.converged and _true_error(result.q, target, links) < 1e-12
    assert result.validated, result.validation


@pytest.mark.parametrize("links", [LinkLengths(1.0, 1.0, 1.0, 1.0), PAPER_LINKS], ids=["links-1111", "paper"])
def test_closest_at_a_folded_elbow_is_exact(links):
    q = np.array([0.0, 1.0, math.pi, 0.0])  # the seed is itself a solution: the answer is q
    target = fk_position(q, links)
    near = family.closest(target, q, links)
    assert _true_error(near.q, target, links) < 1e-12


def test_closest_with_nearly_equal_links_is_accurate():
    links = LinkLengths(1.0, 2.0 - 2.0**-52, 2.0, 2.0)
    target = np.array([2.0, 0.0, 1.0])
    near = family.closest(target, np.array([0.0, 0.0, 3.0, 1.0]), links)
    assert _true_error(near.q, target, links) < 1e-9 * links.reach
