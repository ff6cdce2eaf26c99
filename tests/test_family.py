"""rrrr_pin.family: the closed-form family, checked by FK (eq. 1 and Pinocchio) and by its own geometry."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rrrr_pin.angles import wrap
from rrrr_pin.errors import InvalidInput, NoSolution, Unreachable
from rrrr_pin.ik.family import (
    BRANCHES,
    Branch,
    identify,
    pitch_windows,
    solutions_at_pitch,
    solve_at_pitch,
    solve_at_pitch_batch,
)
from rrrr_pin.kinematics.dh import PAPER_LINKS, LinkLengths, fk_position
from rrrr_pin.kinematics.workspace import sample_reachable

LINK_SETS = [PAPER_LINKS, LinkLengths(0.3, 0.7, 0.45, 0.2), LinkLengths(1.0, 2.0, 0.5, 0.4),
             LinkLengths(0.5, 0.3, 0.4, 1.0)]
IDS = ["paper", "small", "big-upper-arm", "big-last-link"]


def angle_diff(a, b):
    return np.abs(np.angle(np.exp(1j * (np.asarray(a) - np.asarray(b)))))


def in_windows(phi, windows):
    return any(lo - 1e-15 <= phi <= hi + 1e-15 for lo, hi in windows)


def try_solve(target, phi, links, branch):
    try:
        return solve_at_pitch(target, phi, links, branch=branch)
    except NoSolution:
        return None


@pytest.mark.parametrize("links", LINK_SETS, ids=IDS)
def test_every_solution_reaches_the_target_with_its_pitch_and_branch(links):
    rng = np.random.default_rng(3)
    targets = sample_reachable(150, links, rng=rng)
    found = 0
    for target, phi in zip(targets, rng.uniform(-math.pi, math.pi, len(targets)), strict=True):
        for branch, q in solutions_at_pitch(target, phi, links).items():
            found += 1
            assert np.max(np.abs(fk_position(q, links) - target)) <= 1e-12 * links.reach
            assert np.all(np.abs(q) <= math.pi)
            assert angle_diff(q[1] + q[2] + q[3], phi) < 1e-12
            assert q[0] == pytest.approx(math.atan2(target[1], target[0]) + (0 if branch.shoulder == "front"
                                         else (-math.pi if target[1] >= 0 else math.pi)), abs=1e-12)
            assert (q[2] * branch.sign >= 0) or abs(math.sin(q[2])) < 1e-7
            found_branch, pitch = identify(q, links)
            if abs(math.sin(q[2])) > 1e-9:  # coinciding elbows carry either label
                assert found_branch == branch
            assert angle_diff(pitch, phi) < 1e-12
    assert found > 40


@pytest.mark.parametrize("links", LINK_SETS, ids=IDS)
def test_windows_are_tight(links):
    rng = np.random.default_rng(5)
    for target in sample_reachable(25, links, rng=rng):
        for shoulder in ("front", "back"):
            windows = pitch_windows(target, links, shoulder=shoulder)
            assert all(-math.pi <= lo <= hi <= math.pi for lo, hi in windows)
            for elbow in ("up", "down"):
                branch = Branch(shoulder, elbow)
                for phi in rng.uniform(-math.pi, math.pi, 40):
                    assert (try_solve(target, phi, links, branch) is not None) == in_windows(phi, windows)
                for lo, hi in windows:
                    for end, inward in ((lo, 1.0), (hi, -1.0)):
                        assert try_solve(target, end, links, branch) is not None
                        if hi - lo > 2e-6:
                            assert try_solve(target, end + inward * 1e-6, links, branch) is not None
                        outside = wrap(end - inward * 1e-5)
                        if not in_windows(outside, windows):
                            assert try_solve(target, outside, links, branch) is None


def test_elbows_coincide_at_window_ends():
    target = np.array([1.2, 0.4, 2.7])
    for shoulder in ("front", "back"):
        for lo, hi in pitch_windows(target, PAPER_LINKS, shoulder=shoulder):
            for end in (lo, hi):
                if abs(end) == math.pi:
                    continue
                up = solve_at_pitch(target, end, PAPER_LINKS, branch=Branch(shoulder, "up"))
                down = solve_at_pitch(target, end, PAPER_LINKS, branch=Branch(shoulder, "down"))
                assert np.max(angle_diff(up, down)) < 1e-6


def test_outer_boundary_has_a_single_pitch():
    direction = np.array([0.36, -0.48, 0.8])
    target = np.array([0.0, 0.0, 2.0]) + 2.5 * direction
    windows = pitch_windows(target, PAPER_LINKS, shoulder="front")
    assert len(windows) == 1 and windows[0][0] == pytest.approx(windows[0][1], abs=1e-7)
    expected = math.atan2(0.8, 0.6)  # the straight arm points at the target
    assert windows[0][0] == pytest.approx(expected, abs=1e-7)
    q = solve_at_pitch(target, windows[0][0], PAPER_LINKS, branch=BRANCHES[0])
    np.testing.assert_allclose(fk_position(q, PAPER_LINKS), target, atol=1e-11)
    np.testing.assert_allclose(q[1:], [expected, 0.0, 0.0], atol=1e-6)
    assert try_solve(target, expected + 1e-3, PAPER_LINKS, BRANCHES[0]) is None
    back = pitch_windows(target, PAPER_LINKS, shoulder="back")  # leaning over the axis: also one pitch
    assert len(back) == 1 and back[0][0] == pytest.approx(math.pi - expected, abs=1e-7)


def test_inner_boundary_when_a2_differs_from_a3():
    links = LinkLengths(1.0, 2.0, 0.5, 0.4)  # r_in = 1.1: the fully folded arm
    target = fk_position([0.7, 0.3, math.pi, 0.0], links)
    windows = pitch_windows(target, links, shoulder="front")
    assert len(windows) == 1 and windows[0][1] - windows[0][0] < 1e-6
    q = solve_at_pitch(target, windows[0][0], links, branch=BRANCHES[0])
    np.testing.assert_allclose(fk_position(q, links), target, atol=1e-11)
    assert angle_diff(q[2], math.pi) < 1e-6  # the elbow is folded: both elbows coincide
    with pytest.raises(Unreachable):
        solve_at_pitch(0.9 * (target - [0, 0, 1.0]) + [0, 0, 1.0], 0.0, links, branch=BRANCHES[0])


def test_hole_in_the_window_near_the_shoulder():
    links = LinkLengths(0.3, 0.7, 0.45, 0.2)  # r_in = 0 but |a2 - a3| = 0.25 > 0
    target = np.array([0.05, 0.0, 0.3])
    windows = pitch_windows(target, links, shoulder="front")
    # the wrist must stay >= 0.25 from the shoulder: pitches pointing the last link away are missing
    assert not in_windows(0.0, windows) and in_windows(math.pi, windows)
    q = solve_at_pitch(target, math.pi, links, branch=BRANCHES[1])
    np.testing.assert_allclose(fk_position(q, links), target, atol=1e-13)


def test_wrist_on_the_shoulder_with_equal_arms():
    # a2 = a3: at pitch psi the wrist lands on the shoulder, q2 is free, q3 = pi
    target = np.array([0.3, 0.4, 2.0])  # 0.5 = a4 from the shoulder, horizontal
    q = solve_at_pitch(target, math.atan2(0.0, 0.5), PAPER_LINKS, branch=BRANCHES[0])
    assert angle_diff(q[2], math.pi) < 1e-12
    np.testing.assert_allclose(fk_position(q, PAPER_LINKS), target, atol=1e-13)
    q_b, valid = solve_at_pitch_batch(target[None], 0.0, PAPER_LINKS)
    assert valid.all()
    np.testing.assert_allclose(fk_position(q_b[0], PAPER_LINKS), np.tile(target, (4, 1)), atol=1e-13)


def test_target_on_the_base_axis():
    target = [0.0, 0.0, 3.2]
    windows = pitch_windows(target, PAPER_LINKS, shoulder="front")
    assert windows == pitch_windows(target, PAPER_LINKS, shoulder="back")
    phi = 0.5 * (windows[0][0] + windows[0][1])
    no_seed = solutions_at_pitch(target, phi, PAPER_LINKS)
    assert len(no_seed) == 4 and all(q[0] == 0.0 for q in no_seed.values())
    seeded = solutions_at_pitch(target, phi, PAPER_LINKS, seed=[1.1, 0, 0, 0])
    for q in seeded.values():
        assert q[0] == pytest.approx(1.1)
        np.testing.assert_allclose(fk_position(q, PAPER_LINKS), target, atol=1e-13)
        again = solve_at_pitch(target, identify(q, PAPER_LINKS)[1], PAPER_LINKS,
                               branch=identify(q, PAPER_LINKS)[0], seed=q)
        np.testing.assert_allclose(angle_diff(again, q), 0.0, atol=1e-12)
    # front and back are the same set: back/up equals front/down
    np.testing.assert_allclose(seeded[Branch("back", "up")], seeded[Branch("front", "down")], atol=1e-15)


def test_identify_handles_unwrapped_angles_and_back_shoulder():
    q = np.array([0.4, 2.6, 0.8, -0.3])  # arm leaning back over the axis
    branch, pitch = identify(q + [2 * math.pi, -2 * math.pi, 0, 2 * math.pi], PAPER_LINKS)
    assert branch == Branch("back", "up") and pitch == pytest.approx(wrap(3.1))
    target = fk_position(q, PAPER_LINKS)
    np.testing.assert_allclose(angle_diff(solve_at_pitch(target, pitch, PAPER_LINKS, branch=branch), q), 0,
                               atol=1e-12)


def test_errors_name_the_values():
    with pytest.raises(NoSolution) as info:
        solve_at_pitch([1.5, -1.0, 2.5], -math.pi / 2, PAPER_LINKS, branch=BRANCHES[0])
    message = str(info.value)
    assert "-90 deg" in message and "-1.5707963" in message and "front/up" in message
    assert "[-82.1781, 113.181] deg" in message  # the window, from |w| <= a2 + a3 by hand
    assert info.value.pitch == pytest.approx(-math.pi / 2)
    with pytest.raises(Unreachable):
        solve_at_pitch([3.0, 0.0, 2.0], 0.0, PAPER_LINKS, branch=BRANCHES[0])
    with pytest.raises(InvalidInput):
        solve_at_pitch([1.0, 0.0, 2.0], math.nan, PAPER_LINKS, branch=BRANCHES[0])
    with pytest.raises(InvalidInput):
        solve_at_pitch([1.0, 0.0, 2.0], 0.0, PAPER_LINKS, branch="front")
    with pytest.raises(InvalidInput):
        Branch("left", "up")
    with pytest.raises(InvalidInput):
        pitch_windows([1.0, 0.0, 2.0], PAPER_LINKS, shoulder="side")


@pytest.mark.parametrize("links", LINK_SETS, ids=IDS)
def test_batch_equals_single(links):
    rng = np.random.default_rng(11)
    targets = np.vstack([sample_reachable(60, links, rng=rng), [[0.0, 0.0, links.a1 + 0.5 * links.reach]],
                         [[links.reach * 1.5, 0.0, 0.0]]])  # on the axis, and unreachable
    for pitch in (0.7, rng.uniform(-math.pi, math.pi, len(targets))):
        q, valid = solve_at_pitch_batch(targets, pitch, links)
        assert q.shape == (len(targets), 4, 4) and valid.shape == (len(targets), 4)
        assert not valid[-1].any() and np.isnan(q[-1]).all()
        for i, target in enumerate(targets[:-1]):
            phi = pitch if np.isscalar(pitch) else pitch[i]
            for b, branch in enumerate(BRANCHES):
                single = try_solve(target, phi, links, branch)
                assert valid[i, b] == (single is not None)
                if single is not None:
                    assert np.max(angle_diff(q[i, b], single)) < 1e-12
                    assert np.max(np.abs(fk_position(q[i, b], links) - target)) <= 1e-12 * links.reach
                else:
                    assert np.isnan(q[i, b]).all()


def test_batch_input_validation():
    with pytest.raises(InvalidInput):
        solve_at_pitch_batch(np.zeros((3, 2)), 0.0, PAPER_LINKS)
    with pytest.raises(InvalidInput):
        solve_at_pitch_batch(np.zeros((3, 3)), np.zeros(2), PAPER_LINKS)
    with pytest.raises(InvalidInput):
        solve_at_pitch_batch(np.zeros((3, 3)), np.nan, PAPER_LINKS)


def test_solutions_agree_with_pinocchio():
    from rrrr_pin.robot.model import endpoint_position, load

    links = LinkLengths(0.3, 0.7, 0.45, 0.2)
    robot = load(links=links)
    rng = np.random.default_rng(2)
    for target in sample_reachable(10, links, rng=rng):
        for q in solutions_at_pitch(target, rng.uniform(-1, 1), links).values():
            position = endpoint_position(robot.model, robot.data, q, robot.frame_id)
            np.testing.assert_allclose(position, target, atol=1e-12)


@settings(max_examples=60, deadline=None)
@given(
    lengths=st.lists(st.floats(0.05, 3.0), min_size=4, max_size=4),
    q=st.lists(st.floats(-math.pi, math.pi), min_size=4, max_size=4),
    phi=st.floats(-math.pi, math.pi),
)
def test_property_family_reaches_fk_targets(lengths, q, phi):
    links = LinkLengths(*lengths)
    target = fk_position(np.array(q), links)
    branch, pitch = identify(q, links)
    again = solve_at_pitch(target, pitch, links, branch=branch, seed=q)
    assert np.max(np.abs(fk_position(again, links) - target)) <= 2e-12 * links.reach
    for solution in solutions_at_pitch(target, phi, links).values():
        assert np.max(np.abs(fk_position(solution, links) - target)) <= 2e-12 * links.reach
