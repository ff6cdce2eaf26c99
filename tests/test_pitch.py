"""Task-space options of `solve`: `pitch=` / `--pitch DEG` and `branch=` / `--branch`, in Python and on the CLI.

Truth: a configuration q drawn at random gives a target (FK: the paper's closed form, or
Pinocchio for a URDF arm), a pitch (the angle sum of its planar angles) and a branch; the
member of that branch at that pitch is q itself. Pitches outside every window are found by
the same construction (they are never the pitch of a sampled configuration).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pinocchio as pin
import pytest
from arms import OPEN_MANIPULATOR_X

import rrrr_pin
from rrrr_pin.cli import main
from rrrr_pin.errors import InvalidInput, NoSolution
from rrrr_pin.ik.family import Branch, as_branch, identify
from rrrr_pin.kinematics.dh import fk_position

METHODS = ("newton", "closest", "min-norm")


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def wrapped(a: float) -> float:
    return abs(math.remainder(a, 2.0 * math.pi))


@pytest.fixture(scope="module")
def paper():
    return rrrr_pin.load()


@pytest.fixture(scope="module")
def omx():
    return rrrr_pin.load(urdf=str(OPEN_MANIPULATOR_X), frame="end_effector_link")


def _paper_cases(n: int, seed: int):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        q = rng.uniform(-math.pi, math.pi, 4)
        if abs(math.sin(q[2])) < 0.05:  # keep away from the straight/folded elbow (both branches meet)
            continue
        target = fk_position(q, rrrr_pin.load().links)
        if math.hypot(target[0], target[1]) < 0.05:  # away from the base axis (q1 free there)
            continue
        out.append((q, target))
    return out


@pytest.mark.parametrize("method", METHODS)
def test_paper_arm_answers_have_the_asked_pitch_and_reach_the_target(paper, method):
    for q, target in _paper_cases(25, seed=1):
        phi = float(np.sum(q[1:]))
        result = rrrr_pin.solve(paper, target, method=method, pitch=phi)
        assert result.method == method and result.converged and result.validated
        assert wrapped(float(np.sum(result.q[1:])) - phi) <= 1e-12
        assert np.linalg.norm(fk_position(result.q, paper.links) - target) <= 1e-10
        assert wrapped(identify(result.q, paper.links)[1] - phi) <= 1e-12


@pytest.mark.parametrize("method", METHODS)
def test_pitch_and_branch_give_back_the_configuration(paper, method):
    for q, target in _paper_cases(25, seed=2):
        branch, phi = identify(q, paper.links)
        result = rrrr_pin.solve(paper, target, method=method, pitch=phi, branch=str(branch))
        assert identify(result.q, paper.links)[0] == branch == result.branch
        assert np.max(np.abs(np.remainder(result.q - q + math.pi, 2 * math.pi) - math.pi)) <= 1e-9


def test_without_a_branch_the_method_chooses_among_the_members_at_that_pitch(paper):
    guess = np.radians([-30.0, 0.0, -30.0, 60.0])
    for q, target in _paper_cases(15, seed=3):
        phi = float(np.sum(q[1:]))
        members = []
        for shoulder in ("front", "back"):
            for elbow in ("up", "down"):
                try:
                    members.append(rrrr_pin.solve(paper, target, method="closest", pitch=phi,
                                                  branch=(shoulder, elbow)).q)
                except InvalidInput:
                    pass
        assert members

        def near(x, ref):
            return np.linalg.norm(np.remainder(x - ref + math.pi, 2 * math.pi) - math.pi)

        for method, ref in (("newton", guess), ("closest", guess), ("min-norm", np.zeros(4))):
            chosen = rrrr_pin.solve(paper, target, method=method, pitch=phi, guess=guess).q
            assert near(chosen, ref) <= min(near(m, ref) for m in members) + 1e-12


def test_an_infeasible_pitch_names_the_pitch_and_the_windows(paper):
    target = np.array([2.35, 0.0, 2.0])  # near the outer shell along +x: only pitches near 0 reach it
    with pytest.raises(InvalidInput) as info:
        rrrr_pin.solve(paper, target, pitch=math.radians(120.0))
    text = str(info.value)
    assert "pitch '120 deg'" in text and "feasible pitch windows" in text and "\n" not in text
    spans = [tuple(float(v) for v in w.split(", ")) for w in
             text.split("front shoulder ")[1].split(";")[0].replace(" deg", "").strip("[]").split("], [")]
    for lo, hi in spans:  # the windows are feasible inside and end where the pitch stops existing
        middle = rrrr_pin.solve(paper, target, method="closest", pitch=math.radians((lo + hi) / 2))
        assert wrapped(identify(middle.q, paper.links)[1] - math.radians((lo + hi) / 2)) <= 1e-12
        for outside in (lo - 0.5, hi + 0.5):
            with pytest.raises(InvalidInput):
                rrrr_pin.solve(paper, target, method="closest", pitch=math.radians(outside), branch="front,up")


def test_branch_only_restricts_the_search(paper):
    for q, target in _paper_cases(15, seed=4):
        branch = identify(q, paper.links)[0]
        for method in METHODS:
            result = rrrr_pin.solve(paper, target, method=method, branch=branch)
            assert result.converged and result.validated
            assert np.linalg.norm(fk_position(result.q, paper.links) - target) <= 1e-10
            # on the branch, or at the end of its window where both elbows meet (a straight or folded
            # elbow, which identify labels "up"): the branch's member nearest the guess can sit there
            assert result.branch == branch or abs(math.sin(result.q[2])) <= 1e-6
        for method in ("newton", "closest"):  # seeded on the branch: its own member is the nearest
            result = rrrr_pin.solve(paper, target, method=method, branch=branch, guess=q)
            assert result.branch == branch == identify(result.q, paper.links)[0]
            assert np.max(np.abs(np.remainder(result.q - q + math.pi, 2 * math.pi) - math.pi)) <= 1e-9


def test_branch_spellings():
    assert as_branch("front,up") == as_branch("front/up") == as_branch(" Front , UP ") == Branch("front", "up")
    assert as_branch(("back", "down")) == Branch("back", "down") and as_branch(None) is None
    for bad in ("up", "front,up,down", "left/up", 3, ""):
        with pytest.raises(InvalidInput, match="front|back"):
            as_branch(bad)


def test_pitch_and_branch_refused_for_the_papers_methods(paper):
    for method in ("paper", "geometric"):
        with pytest.raises(InvalidInput, match="newton, closest, min-norm"):
            rrrr_pin.solve(paper, [1.5, -1.0, 2.5], method=method, pitch=0.2)
    with pytest.raises(InvalidInput, match="pitch"):
        rrrr_pin.solve(paper, [1.5, -1.0, 2.5], pitch=float("nan"))


# ------------------------------------------------------------------ a real arm (offsets, flipped axes, limits)


def _omx_cases(robot, n, seed):
    rng = np.random.default_rng(seed)
    lo, hi = robot.model.lowerPositionLimit, robot.model.upperPositionLimit
    data = robot.model.createData()
    out = []
    while len(out) < n:
        q = rng.uniform(lo + 0.05, hi - 0.05)
        pin.forwardKinematics(robot.model, data, q)
        target = pin.updateFramePlacement(robot.model, data, robot.frame_id).translation.copy()
        branch, phi = identify(q, robot.arm.geometry)
        if abs(math.sin(robot.arm.geometry.planar_angles(q.tolist())[2])) < 0.05 or math.hypot(*target[:2]) < 0.02:
            continue
        out.append((q, target, branch, phi))
    return out


def _fk(robot, q):
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, q)
    return pin.updateFramePlacement(robot.model, data, robot.frame_id).translation


@pytest.mark.parametrize("method", METHODS)
def test_open_manipulator_x_at_a_pitch_inside_its_limits(omx, method):
    lo, hi = omx.model.lowerPositionLimit, omx.model.upperPositionLimit
    for q, target, branch, phi in _omx_cases(omx, 12, seed=5):
        result = rrrr_pin.solve(omx, target, method=method, pitch=phi)
        assert result.converged and result.validated
        assert wrapped(identify(result.q, omx.arm.geometry)[1] - phi) <= 1e-12
        assert np.linalg.norm(_fk(omx, result.q) - target) <= 1e-10
        assert np.all(result.q >= lo - 1e-9) and np.all(result.q <= hi + 1e-9)
        exact = rrrr_pin.solve(omx, target, method=method, pitch=phi, branch=branch)
        assert identify(exact.q, omx.arm.geometry)[0] == branch
        assert np.max(np.abs(exact.q - q)) <= 1e-9


def _branches_near(robot, target, radius, n=400_000, seed=0):
    """Brute force: the branches of random in-limit configurations whose tool is within ``radius`` [m] of target."""
    rng = np.random.default_rng(seed)
    g = robot.arm.geometry
    q = rng.uniform(robot.arm.lower, robot.arm.upper, (n, 4))
    near = np.linalg.norm(g.fk(q) - robot.arm.to_base(target), axis=1) <= radius
    t = q[near] * np.asarray(g.signs) + np.asarray(g.offsets)
    radial = g.r0 + g.a2 * np.cos(t[:, 1]) + g.a3 * np.cos(t[:, 1] + t[:, 2]) + g.a4 * np.cos(t.sum(axis=1) - t[:, 0])
    s3 = np.sin(t[:, 2])
    return {("back" if r < 0 else "front", "up" if (s <= 0) == (r >= 0) else "down") for r, s in zip(radial, s3)}


def test_open_manipulator_x_infeasible_pitch_and_branch(omx):
    q, target, branch, phi = _omx_cases(omx, 1, seed=7)[0]
    with pytest.raises(InvalidInput, match="inside the joint limits.*feasible pitch windows"):
        rrrr_pin.solve(omx, target, pitch=phi + math.pi)
    near = _branches_near(omx, target, 0.01)
    assert (branch.shoulder, branch.elbow) in near
    for shoulder in ("front", "back"):
        for elbow in ("up", "down"):
            try:
                result = rrrr_pin.solve(omx, target, method="closest", branch=(shoulder, elbow))
            except NoSolution as exc:
                assert (shoulder, elbow) not in near, exc  # no in-limit configuration of it comes near
                assert "inside the joint limits" in str(exc)
                continue
            assert result.validated and np.linalg.norm(_fk(omx, result.q) - target) <= 1e-10
            assert identify(result.q, omx.arm.geometry)[0] == Branch(shoulder, elbow)


# ------------------------------------------------------------------ the CLI


def test_cli_pitch_json(capsys):
    code, out, err = run(capsys, "solve", "1.5", "-1", "2.5", "--pitch", "30", "--json")
    assert code == 0, err
    obj = json.loads(out)
    assert abs(math.radians(obj["pitch_deg"]) - math.radians(30)) <= 1e-12
    assert abs(math.radians(sum(obj["q_deg"][1:])) - math.radians(30)) <= 1e-12
    assert obj["method"] == "newton" and obj["validated"] is True


def test_cli_branch_spellings_agree(capsys):
    a = run(capsys, "solve", "1.5", "-1", "2.5", "--branch", "back,up", "--method", "closest", "--json")
    b = run(capsys, "solve", "1.5", "-1", "2.5", "--branch", "back/up", "--method", "closest", "--json")
    assert a[0] == b[0] == 0 and a[1] == b[1]
    assert json.loads(a[1])["branch"] == {"shoulder": "back", "elbow": "up"}


@pytest.mark.parametrize("argv, needle", [
    (("--pitch", "170", "--branch", "front,up"), "feasible pitch windows: front shoulder ["),
    (("--branch", "up"), "branch 'up' must be"),
    (("--pitch", "10", "--method", "paper"), "applies to the methods newton, closest, min-norm"),
    (("--pitch", "nan"), "not a finite number"),
])
def test_cli_bad_task_space_options_are_exit_2(capsys, argv, needle):
    code, out, err = run(capsys, "solve", "1.5", "-1", "2.5", *argv, "--json")
    assert code == 2 and needle in err and err.count("\n") == 1, err
    assert "error" in json.loads(out)


def test_cli_pitch_with_batch_is_refused(capsys, tmp_path):
    path = tmp_path / "b.csv"
    path.write_text("x,y,z\n1.5,-1,2.5\n")
    code, _, err = run(capsys, "solve", "--batch", str(path), "--pitch", "10")
    assert code == 2 and "--pitch" in err


def test_cli_branch_without_a_member_is_exit_1(capsys, omx):
    q, target, branch, phi = _omx_cases(omx, 1, seed=7)[0]
    assert ("back", "up") not in _branches_near(omx, target, 0.01)
    code, _, err = run(capsys, "solve", *target.tolist(), "--urdf", str(OPEN_MANIPULATOR_X), "--frame",
                       "end_effector_link", "--branch", "back,up", "--method", "closest")
    assert code == 1 and "no solution on branch back/up" in err and err.count("error:") == 1, err


@pytest.mark.parametrize("value", ["1e6", "1e20", "1e308", "-1e308", "-1e20"])
def test_cli_a_huge_pitch_is_reduced_by_whole_turns_in_degrees(capsys, value):
    exact = int(float(value)) % 360  # the asked pitch modulo a turn, in exact integer arithmetic
    exact = exact - 360 if exact > 180 else exact
    code, out, err = run(capsys, "solve", "1.5", "-1", "2.5", "--pitch", value, "--method", "closest", "--json")
    assert code == 0, err
    obj = json.loads(out)
    assert wrapped(math.radians(obj["pitch_deg"] - exact)) <= 1e-12
    assert wrapped(math.radians(sum(obj["q_deg"][1:]) - exact)) <= 1e-12


def test_cli_pitch_for_a_method_without_it_names_the_unit(capsys):
    code, out, err = run(capsys, "solve", "1.5", "-1", "2.5", "--pitch", "30", "--method", "paper")
    assert code == 2 and err.count("\n") == 1, err
    assert "pitch '30 deg' (" in err and " rad) applies to the methods newton, closest, min-norm" in err, err


# ------------------------------------------------------------------ where branches meet, the asked one is reported
# (needs the methods.py `_finish(..., asked=)` patch of helper H's report)


def _straight_elbow_cases(paper, n, seed):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        q = rng.uniform(-math.pi, math.pi, 4)
        q[2] = 0.0  # the elbow straight: the member of both elbows
        target = fk_position(q, paper.links)
        if math.hypot(target[0], target[1]) < 0.05:
            continue
        out.append((q, target))
    return out


@pytest.mark.parametrize("method", METHODS)
def test_a_straight_elbow_answer_reports_the_asked_elbow(paper, method):
    for q, target in _straight_elbow_cases(paper, 10, seed=21):
        shoulder, phi = identify(q, paper.links)[0].shoulder, float(np.sum(q[1:]))
        for elbow in ("up", "down"):
            result = rrrr_pin.solve(paper, target, method=method, pitch=phi, branch=(shoulder, elbow))
            assert result.validated and np.linalg.norm(fk_position(result.q, paper.links) - target) <= 1e-10
            assert wrapped(float(np.sum(result.q[1:])) - phi) <= 1e-12
            # q itself, to what a straight elbow (a singularity, the window's end) resolves: ~sqrt(rounding)
            assert np.max(np.abs(np.remainder(result.q - q + math.pi, 2 * math.pi) - math.pi)) <= 1e-6
            assert result.branch == Branch(shoulder, elbow)


def test_cli_the_reviewers_branch_cases_report_the_asked_branch(capsys):
    code, out, err = run(capsys, "solve", "1.201088", "-0.651277", "4.031632", "--branch", "front,down", "--json")
    assert code == 0, err
    obj = json.loads(out)
    q = np.radians(obj["q_deg"])
    # on front/down: labelled so by the family, or at the window end where both elbows meet (elbow straight/folded)
    assert identify(q, rrrr_pin.load().links)[0] == Branch("front", "down") or abs(math.sin(q[2])) <= 1e-9
    assert obj["branch"] == {"shoulder": "front", "elbow": "down"}
    for shoulder in ("front", "back"):  # on the base axis either shoulder reaches the target (q1 is free)
        for elbow in ("up", "down"):
            code, out, err = run(capsys, "solve", "0", "0", "3", "--pitch", "30", "--branch", f"{shoulder},{elbow}",
                                 "--json")
            if code == 2:  # no member of that branch at that pitch
                assert "has no solution on branch" in err, err
                continue
            obj = json.loads(out)
            assert code == 0 and obj["validated"] is True, err
            assert np.linalg.norm(np.array(fk_position(np.radians(obj["q_deg"]), rrrr_pin.load().links))
                                  - [0.0, 0.0, 3.0]) <= 1e-10
            assert obj["branch"] == {"shoulder": shoulder, "elbow": elbow}
