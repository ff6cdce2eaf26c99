"""The smooth pitch policy: the largest joint step shrinks with the Cartesian step (no kink), FK(q) = target,
a forced singular passage and a base-axis crossing are each one reported break, --branch keeps the branch."""

import functools
import math

import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st

from rrrr_pin import path
from rrrr_pin.errors import InvalidInput
from rrrr_pin.kinematics.dh import PAPER_LINKS, LinkLengths, fk_position
from rrrr_pin.kinematics.planar import BRANCHES, Branch

L = PAPER_LINKS
SHOULDER = np.array([0.0, 0.0, L.a1])
P1, P2 = [1.5, -1.0, 2.5], [-1.8, 0.5, 1.5]  # the paper's P1 and P2
REFINE = 2.8  # 4x the points must shrink the largest joint step at least this much (smooth: ~4)


def near_boundary_circle(steps):
    """A vertical circle whose farthest point is 0.04 m inside the reach (2.5 m): it passes the straight elbow."""
    return path.circle_path([1.6, 0.0, L.a1], 0.86, normal=[0.0, 1.0, 0.0], steps=steps)


def shrink(points_of, steps, policy="smooth"):
    """(coarse, fine) solutions of the same path at ``steps`` and 4 ``steps`` points."""
    return [path.solve_path(points_of(n), L, pitch_policy=policy) for n in (steps, 4 * steps)]


def assert_smooth(coarse, fine):
    for sol in (coarse, fine):
        assert sol.reachable.all() and sol.breaks == ()
        assert np.abs(fk_position(sol.q, L) - sol.targets).max() < 1e-10
    assert coarse.max_joint_step / fine.max_joint_step >= REFINE


def test_the_paper_line_refines_without_a_kink_and_min_motion_does_not():
    def line(n):
        return path.line_path(P1, P2, steps=n)

    assert_smooth(*shrink(line, 300))
    assert_smooth(*shrink(line, 600))
    coarse, fine = shrink(line, 300, "min-motion")  # the kink of issue #14: 9.8 deg -> 6.6 deg
    assert coarse.max_joint_step / fine.max_joint_step < REFINE


def test_a_circle_near_the_straight_elbow_boundary_refines():
    pts = near_boundary_circle(400)
    assert L.reach - np.linalg.norm(pts - SHOULDER, axis=1).max() < 0.05
    assert_smooth(*shrink(near_boundary_circle, 200))


def _in_workspace(a, b, margin=0.12, axis=0.3):
    pts = path.line_path(a, b, steps=50)
    d = np.linalg.norm(pts - SHOULDER, axis=1)
    return d.max() < L.reach - margin and np.hypot(pts[:, 0], pts[:, 1]).min() > axis


def _inside(radius, azimuth, elevation):
    """A point at ``radius`` [m] from the shoulder in the direction (azimuth, elevation) [rad]."""
    c = math.cos(elevation)
    return SHOULDER + radius * np.array([c * math.cos(azimuth), c * math.sin(azimuth), math.sin(elevation)])


_POINT = st.builds(_inside, st.floats(0.4, L.reach - 0.15), st.floats(-math.pi, math.pi), st.floats(-1.2, 1.2))


@settings(max_examples=15)
@given(_POINT, _POINT)
def test_lines_inside_the_workspace_refine_without_a_kink(a, b):
    assume(np.linalg.norm(b - a) > 0.3 and _in_workspace(a, b))
    assert_smooth(*shrink(lambda n: path.line_path(a, b, steps=n), 150))


@settings(max_examples=10)
@given(st.floats(1.2, 3.0), st.floats(0.0, 2 * math.pi), st.floats(-0.6, 0.6), st.floats(0.6, 1.1))
def test_a_line_through_the_base_axis_has_one_break_and_no_kink_elsewhere(height, heading, rise, half):
    """Through the axis the shoulder must switch (a 'branch' break); everywhere else the steps shrink as 1/N."""
    centre = np.array([0.0, 0.0, height])
    d = np.array([math.cos(heading), math.sin(heading), rise])
    d /= np.linalg.norm(d)
    a, b = centre - half * d, centre + half * d
    assume(np.linalg.norm(np.vstack([a, b]) - SHOULDER, axis=1).max() < L.reach - 0.12)
    largest = []
    for steps in (101, 401):  # odd: the middle point is on the axis
        sol = path.solve_path(path.line_path(a, b, steps=steps), L)
        assert sol.reachable.all() and np.abs(fk_position(sol.q, L) - sol.targets).max() < 1e-10
        breaks = [(br.index, br.kind) for br in sol.breaks]
        assert len(breaks) == 1 and breaks[0][1] in ("branch", "singular"), breaks
        assert abs(breaks[0][0] - steps // 2) <= 1
        assert sol.branch[0].shoulder != sol.branch[-1].shoulder
        largest.append(sol.max_joint_step)
    assert largest[0] / largest[1] >= REFINE


@settings(max_examples=12, deadline=None)
@given(st.floats(0.0, 2 * math.pi), st.sampled_from([0.0, 0.3, -0.5, 1.0, -2.0]) | st.floats(-3.0, 3.0),
       st.floats(0.6, 1.6))
@example(math.radians(135.0), 0.0, math.sqrt(2.0))  # (1, -1, a1) -> (-1, 1, a1): q1 jumped 180 deg here
@example(math.radians(40.0), 0.0, 1.5)
@example(math.radians(-70.0), 0.4, 1.2)
def test_a_line_through_the_shoulder_point_switches_the_shoulder_once_and_keeps_q1(heading, rise, half):
    """Through (0, 0, a1) itself (the pitch window's centre atan2(Z, X) flips by pi there) the shoulder
    switches once, q1 stays put (the target moves through the shoulder in one arm plane), Newton agrees and
    the steps shrink as 1/N (on a horizontal line longer than 256 DP stages of 0.01 m the DP's grid used to
    miss the switch)."""
    d = np.array([math.cos(heading), math.sin(heading), rise])
    d /= np.linalg.norm(d)
    a, b = SHOULDER - half * d, SHOULDER + half * d
    largest = []
    for steps in (101, 401):  # odd: the middle point is the shoulder point
        sol = path.solve_path(path.line_path(a, b, steps=steps), L)
        assert np.abs(sol.targets[steps // 2] - SHOULDER).max() < 1e-12
        assert sol.reachable.all() and np.abs(fk_position(sol.q, L) - sol.targets).max() < 1e-10
        breaks = [(br.index, br.kind) for br in path.all_breaks(sol, path.cross_check(sol, *_robot()))]
        assert len(breaks) == 1 and breaks[0][1] in ("branch", "singular"), breaks
        assert abs(breaks[0][0] - steps // 2) <= 1
        assert sol.branch[0].shoulder != sol.branch[-1].shoulder
        assert np.abs(np.diff(np.unwrap(sol.q[:, 0]))).max() < 1e-9
        largest.append(sol.max_joint_step)
    assert largest[0] / largest[1] >= REFINE


@pytest.mark.parametrize("ends", [(1.2, 2.8), (1.5, 2.5), (2.0, 3.3), (0.9, 2.0)])
def test_a_vertical_line_on_the_base_axis_keeps_q1_and_refines(ends):
    """On the axis the whole way (through the shoulder point or ending on it) q1 is free: it stays constant,
    the shoulder does not switch, nothing breaks."""
    def line(n):
        return path.line_path([0.0, 0.0, ends[0]], [0.0, 0.0, ends[1]], steps=n)

    coarse, fine = shrink(line, 101)
    for sol in (coarse, fine):
        assert np.ptp(sol.q[:, 0]) == 0.0 and len({br.shoulder for br in sol.branch}) == 1
        assert path.all_breaks(sol, path.cross_check(sol, *_robot())) == ()
    assert_smooth(coarse, fine)


@functools.cache
def _robot():
    from rrrr_pin.robot.model import load

    robot = load()
    return robot.model, robot.data, robot.frame_id


def test_touching_the_workspace_boundary_is_one_singular_break_with_its_joint_speed():
    theta = np.linspace(-0.6, 0.6, 241)  # the middle point is (2.5, 0, 2): the reach, only the straight arm
    pts = np.c_[1.6 + 0.9 * np.cos(theta), np.zeros_like(theta), L.a1 + 0.9 * np.sin(theta)]
    sol = path.solve_path(pts, L)
    assert sol.reachable.all() and np.abs(fk_position(sol.q, L) - pts).max() < 1e-10
    singular = [b for b in sol.breaks if b.kind == "singular"]
    assert len(singular) == 1 and abs(singular[0].index - 120) <= 1
    assert "deg/s per m/s" in singular[0].message
    i = singular[0].index
    assert abs(math.sin(sol.q[i, 2])) < path.SINGULAR_SIN
    away = np.r_[:i - 5, i + 6:len(pts)]
    assert np.abs(np.sin(sol.q[away, 2])).min() > path.SINGULAR_SIN  # kept off the straight elbow elsewhere


def test_the_profile_keeps_away_from_the_straight_elbow_where_min_motion_rides_it():
    pts = path.line_path(P1, P2, steps=1200)
    smooth = path.solve_path(pts, L)
    greedy = path.solve_path(pts, L, pitch_policy="min-motion")
    assert np.abs(np.sin(greedy.q[:, 2])).min() < 1e-6  # min-motion: q3 held at 0 for several points
    assert np.abs(np.sin(smooth.q[:, 2])).min() > 0.1


@pytest.mark.parametrize("branch", BRANCHES)
def test_branch_keeps_the_whole_path_on_it(branch):
    pts = path.line_path(P1, P2, steps=200)
    for policy in path.PITCH_POLICIES:
        sol = path.solve_path(pts, L, pitch_policy=policy, branch=branch)
        assert set(sol.branch) == {branch}
        assert np.abs(fk_position(sol.q, L) - pts).max() < 1e-10


def test_the_guess_picks_the_first_branch():
    pts = path.line_path(P1, P2, steps=50)
    for guess, branch in (([-30, 0, -30, 60], Branch("front", "up")), ([-30, 0, 30, 60], Branch("front", "down"))):
        sol = path.solve_path(pts, L, seed=np.radians(guess))
        assert sol.branch[0] == branch


def test_other_arms_and_unreachable_runs():
    links = LinkLengths(1.0, 0.8, 0.5, 0.3)
    pts = path.circle_path([0.6, 0.4, 1.2], 0.25, normal=[1, 0, 1], steps=100)
    sol = path.solve_path(pts, links)
    assert sol.reachable.all() and np.abs(fk_position(sol.q, links) - pts).max() < 1e-10
    gap = path.line_path([1.0, 0.2, 2.3], [3.0, 0.6, 2.8], steps=60)
    sol = path.solve_path(gap, L)
    unreachable = [b for b in sol.breaks if b.kind == "unreachable"]
    assert len(unreachable) == 1 and unreachable[0].last_index == len(gap) - 1
    assert np.isnan(sol.q[unreachable[0].index:]).all()


def test_a_long_path_runs_the_dp_on_a_subsample():
    pts = path.line_path(P1, P2, steps=path.MAX_STAGES * 2 + 7)
    sol = path.solve_path(pts, L)
    assert sol.breaks == () and np.abs(fk_position(sol.q, L) - pts).max() < 1e-10
    short = path.solve_path(path.line_path(P1, P2, steps=1200), L)
    assert sol.max_joint_step < short.max_joint_step / 5


def test_a_bad_branch_is_a_typed_error():
    with pytest.raises(InvalidInput):
        path.solve_path([[1.0, 0.0, 2.0]], L, branch="front/up")


def test_an_arm_with_offsets_signs_and_a_lateral_offset():
    from rrrr_pin.kinematics.planar import ArmGeometry

    arm = ArmGeometry(0.4, 0.35, 0.12, r0=0.05, h0=0.3, lateral=0.04, signs=(1.0, -1.0, 1.0, -1.0),
                      offsets=(0.1, 0.3, -0.2, 0.5))
    sols = [path.solve_path(path.circle_path([0.35, 0.2, 0.45], 0.15, normal=[0.3, 1, 0.2], steps=n), arm,
                            seed=np.zeros(4)) for n in (150, 600)]
    for sol in sols:
        assert sol.reachable.all() and sol.breaks == ()
        assert np.abs(arm.fk(sol.q) - sol.targets).max() < 1e-10
    assert sols[0].max_joint_step / sols[1].max_joint_step >= REFINE
