"""`pitch=` / `--pitch` and `branch=` / `--branch` inside the joint limits of the paper's arm from a limited URDF.

``rrrr-pin urdf --limits ...`` writes the paper's arm (its DH table, so it loads with
``robot.links``) with joint limits narrower than a turn, which solvers keep to by default.
Truth: random in-limit configurations q give the targets (the paper's closed-form FK), their
pitch (q2 + q3 + q4) and branch; every answer is checked against the limits themselves, the
asked pitch and the target. An infeasible pitch is checked against every member of the
unlimited family at that pitch, shifted by whole turns (the set of answers at a fixed pitch
is finite); a branch without an in-limit member against brute-force sampling of the limits.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from test_pitch import METHODS, run, wrapped  # the CLI runner and the pitch distance, shared

import rrrr_pin
from rrrr_pin.cli import main
from rrrr_pin.errors import InvalidInput, NoSolution
from rrrr_pin.ik.family import BRANCHES, identify, solutions_at_pitch
from rrrr_pin.kinematics.dh import fk_position

LIMITS_DEG = (-170, 170, -100, 100, -120, 120, -90, 90)
LOWER = np.radians(LIMITS_DEG[0::2])
UPPER = np.radians(LIMITS_DEG[1::2])


@pytest.fixture(scope="module")
def urdf(tmp_path_factory):
    path = tmp_path_factory.mktemp("limits") / "limited.urdf"
    assert main(["urdf", "--limits", *map(str, LIMITS_DEG), "-o", str(path)]) == 0
    return path


@pytest.fixture(scope="module")
def robot(urdf):
    robot = rrrr_pin.load(urdf=str(urdf))
    # the case at issue: the paper's closed form applies (links) and so do the limits
    assert robot.links is not None and robot.respect_limits
    assert np.allclose(robot.model.lowerPositionLimit, LOWER) and np.allclose(robot.model.upperPositionLimit, UPPER)
    return robot


def inside(q) -> bool:
    return bool(np.all(q >= LOWER - 1e-9) and np.all(q <= UPPER + 1e-9))


def _cases(robot, n: int, seed: int):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        q = rng.uniform(LOWER + 0.02, UPPER - 0.02)
        target = fk_position(q, robot.links)
        if abs(math.sin(q[2])) < 0.05 or math.hypot(target[0], target[1]) < 0.05:  # branches meet there
            continue
        branch, phi = identify(q, robot.links)
        out.append((q, target, branch, phi))
    return out


def _check(robot, result, target, phi=None):
    assert result.converged and result.validated, result
    assert inside(result.q), np.degrees(result.q)
    assert np.linalg.norm(fk_position(result.q, robot.links) - target) <= 1e-10
    if phi is not None:
        assert wrapped(float(np.sum(result.q[1:])) - phi) <= 1e-12
        assert wrapped(result.pitch - phi) <= 1e-12


@pytest.mark.parametrize("method", METHODS)
def test_pitch_answers_keep_to_the_limits(robot, method):
    for _, target, _, phi in _cases(robot, 40, seed=11):
        _check(robot, rrrr_pin.solve(robot, target, method=method, pitch=phi), target, phi)


@pytest.mark.parametrize("method", METHODS)
def test_pitch_and_branch_give_back_the_configuration(robot, method):
    for q, target, branch, phi in _cases(robot, 15, seed=12):
        result = rrrr_pin.solve(robot, target, method=method, pitch=phi, branch=branch)
        _check(robot, result, target, phi)
        assert result.branch == branch and np.max(np.abs(result.q - q)) <= 1e-9


@pytest.mark.parametrize("method", METHODS)
def test_branch_answers_keep_to_the_limits(robot, method):
    for _, target, branch, _ in _cases(robot, 12, seed=13):
        result = rrrr_pin.solve(robot, target, method=method, branch=branch)  # the configuration's own: it exists
        _check(robot, result, target)
        assert identify(result.q, robot.links)[0] == branch
        for other in BRANCHES:  # another branch: inside the limits, or refused saying so
            try:
                result = rrrr_pin.solve(robot, target, method=method, branch=other)
            except NoSolution as exc:
                assert "inside the joint limits" in str(exc)
                continue
            _check(robot, result, target)


def _in_limit_members(robot, target, phi):
    """Brute force over the unlimited family at pitch phi: its in-limit members, any turn of each joint."""
    out = []
    for q in solutions_at_pitch(target, phi, robot.links).values():
        for turns in np.array(np.meshgrid(*[[-1, 0, 1]] * 4)).T.reshape(-1, 4):
            if inside(q + 2.0 * math.pi * turns):
                out.append(q)
    return out


def test_an_infeasible_pitch_inside_the_limits_is_refused_with_the_windows(robot):
    target = [1.5, -1.0, 2.5]
    phi = math.radians(150.0)
    assert solutions_at_pitch(target, phi, robot.links)  # the arm reaches it there, but only outside the limits
    assert not _in_limit_members(robot, target, phi)
    for method in METHODS:
        with pytest.raises(InvalidInput) as info:
            rrrr_pin.solve(robot, target, method=method, pitch=phi)
        text = str(info.value)
        assert "pitch '150 deg'" in text and "inside the joint limits" in text and "\n" not in text
        assert "feasible pitch windows" in text and "inside them [" in text  # computed, no longer sampled
    # with the limits ignored the pitch is answered (outside them)
    loose = rrrr_pin.solve(robot, target, method="min-norm", pitch=phi, respect_limits=False)
    assert loose.validated and not inside(loose.q)


def _branches_near(robot, target, radius, n=400_000, seed=0):
    """Brute force: the branches of random in-limit configurations whose tool is within ``radius`` [m] of target."""
    q = np.random.default_rng(seed).uniform(LOWER, UPPER, (n, 4))
    near = np.linalg.norm(fk_position(q, robot.links) - np.asarray(target), axis=1) <= radius
    return {identify(row, robot.links)[0] for row in q[near]}


def test_cli_the_reviewers_cases_keep_to_the_limits(capsys, robot, urdf):
    target = ["1.5", "-1", "2.5"]
    near = _branches_near(robot, [1.5, -1.0, 2.5], 0.01)
    assert ("back", "down") not in {(b.shoulder, b.elbow) for b in near}
    code, out, err = run(capsys, "solve", *target, "--branch", "back,down", "--urdf", urdf, "--method", "closest")
    assert code == 1 and "no solution on branch back/down inside the joint limits" in err, (out, err)
    code, out, err = run(capsys, "solve", *target, "--pitch", "150", "--urdf", urdf, "--method", "min-norm",
                         "--respect-limits", "--json")
    assert code == 2 and "inside the joint limits" in err and err.count("\n") == 1, err
    for branch in near:  # the branches that have in-limit configurations there: answered inside the limits
        code, out, err = run(capsys, "solve", *target, "--branch", f"{branch.shoulder},{branch.elbow}", "--urdf",
                             urdf, "--method", "closest", "--json")
        assert code == 0, err
        obj = json.loads(out)
        assert inside(np.array(obj["q_rad"])) and obj["validated"] is True
