"""Path IK: FK(q) = target along lines and circles, joint steps bounded by the Jacobian, no needless
branch flips, breaks reported where they happen, the Newton cross-check, bad input."""

import math

import numpy as np
import pytest

from rrrr_pin import path
from rrrr_pin.errors import InvalidInput
from rrrr_pin.ik.family import BRANCHES, solve_at_pitch_batch
from rrrr_pin.kinematics.dh import PAPER_LINKS, LinkLengths, fk_position, jacobian
from rrrr_pin.kinematics.workspace import reachable_mask
from rrrr_pin.robot.model import load

L = PAPER_LINKS
SHOULDER = np.array([0.0, 0.0, L.a1])


def wrapped(d):
    return np.arctan2(np.sin(d), np.cos(d))


def inside_circles(rng, count, links=L):
    """Random circles well inside the workspace and away from the base axis."""
    out = []
    while len(out) < count:
        centre = rng.uniform([-1.8, -1.8, 1.0], [1.8, 1.8, 3.5])
        normal, radius = rng.standard_normal(3), rng.uniform(0.1, 0.6)
        pts = path.circle_path(centre, radius, normal=normal, steps=60)
        dist = np.linalg.norm(pts - SHOULDER, axis=1)
        if dist.max() < 0.9 * links.reach and np.hypot(pts[:, 0], pts[:, 1]).min() > 0.3:
            out.append((centre, radius, normal))
    return out


@pytest.fixture(scope="module")
def robot():
    return load()


@pytest.mark.parametrize("seed", range(4))
def test_fk_matches_every_target_on_random_lines_and_circles(seed):
    rng = np.random.default_rng(seed)
    centre, radius, normal = inside_circles(rng, 1)[0]
    circle = path.circle_path(centre, radius, normal=normal, steps=150)
    a, b = circle[0], circle[75]  # a chord of the circle: inside the workspace too
    for pts in (circle, path.line_path(a, b, steps=80)):
        for policy in path.PITCH_POLICIES:
            sol = path.solve_path(pts, L, pitch_policy=policy)
            assert sol.reachable.all()
            assert np.abs(fk_position(sol.q, L) - pts).max() < 1e-10
            assert np.all(np.abs(sol.q) <= math.pi)


def _sigma_min(q):
    return np.linalg.svd(jacobian(q, L), compute_uv=False)[:, -1]


@pytest.mark.parametrize("seed", range(3))
def test_joint_step_is_bounded_by_the_jacobian_and_halves_with_the_step(seed):
    """Min-motion's step is, to first order, dq = J^+ dx, so |dq|_inf <= |dq|_2 <= |dx| / sigma_min(J):
    K = max over the path of 1 / sigma_min (from eq. 2, not the solver), with 30% slack for the
    second-order term. Halving the Cartesian step must roughly halve the largest joint step."""
    rng = np.random.default_rng(100 + seed)
    centre, radius, normal = inside_circles(rng, 1)[0]
    largest = []
    for steps in (201, 401, 801):
        pts = path.circle_path(centre, radius, normal=normal, steps=steps)
        sol = path.solve_path(pts, L, pitch_policy="min-motion")
        h = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        bound = h / _sigma_min(sol.q[1:])
        assert np.all(sol.joint_step[1:] <= 1.3 * bound + 1e-12)
        largest.append(sol.max_joint_step)
    for coarse, fine in zip(largest, largest[1:], strict=False):
        assert 0.4 < fine / coarse < 0.6


@pytest.mark.parametrize("seed", range(3))
def test_no_branch_flip_on_paths_that_do_not_need_one(seed):
    rng = np.random.default_rng(200 + seed)
    for centre, radius, normal in inside_circles(rng, 2):
        pts = path.circle_path(centre, radius, normal=normal, steps=400)
        sol = path.solve_path(pts, L)
        assert len(set(sol.branch)) == 1
        assert [b for b in sol.breaks if b.kind in ("branch", "jump")] == []


def test_min_motion_is_the_nearest_member_by_brute_force():
    pts = path.circle_path([1.2, 0.3, 2.4], 0.5, steps=20)
    sol = path.solve_path(pts, L, pitch_policy="min-motion")
    grid = np.linspace(-math.pi, math.pi, 60_001)
    for i in range(1, len(pts)):
        q, valid = solve_at_pitch_batch(np.repeat(pts[i][None], len(grid), 0), grid, L)
        k = BRANCHES.index(sol.branch[i])
        ok = valid[:, k]
        dist = np.linalg.norm(wrapped(q[ok, k] - sol.q[i - 1]), axis=1)
        mine = np.linalg.norm(wrapped(sol.q[i] - sol.q[i - 1]))
        assert mine <= dist.min() + 1e-9
        assert mine >= dist.min() - 1e-4  # the grid comes within 1e-4 rad of the optimum


def test_crossing_the_base_axis_switches_shoulder_without_a_jump():
    """Through x = y = 0 the front shoulder's q1 must turn by pi; the back shoulder continues."""
    pts = path.line_path([-1.0, 0.0, 2.5], [1.0, 0.0, 2.5], steps=41)  # point 20 is on the axis
    sol = path.solve_path(pts, L, pitch_policy="min-motion")
    assert np.abs(fk_position(sol.q, L) - pts).max() < 1e-10
    kinds = [(b.index, b.kind) for b in sol.breaks]
    assert kinds == [(21, "branch")]
    assert sol.branch[20].shoulder != sol.branch[21].shoulder
    assert sol.max_joint_step < math.radians(5)


def test_leaving_the_workspace_is_reported_at_the_first_unreachable_point():
    pts = path.line_path([1.0, 0.2, 2.3], [3.0, 0.6, 2.8], steps=97)
    mask = reachable_mask(pts, L)
    first = int(np.argmin(mask))
    assert not mask[first] and mask[:first].all()
    sol = path.solve_path(pts, L)
    unreachable = [b for b in sol.breaks if b.kind == "unreachable"]
    assert len(unreachable) == 1 and unreachable[0].index == first
    assert unreachable[0].last_index == len(pts) - 1
    np.testing.assert_array_equal(sol.reachable, mask)


def test_a_gap_out_of_reach_is_one_break_and_the_path_goes_on():
    pts = path.line_path([0.5, 0.5, 2.0], [0.5, 0.5, 6.0], steps=41)[::-1]  # comes down into reach
    mask = reachable_mask(pts, L)
    sol = path.solve_path(np.vstack([pts[mask][:5], pts[~mask][:3], pts[mask][5:10]]), L)
    gaps = [(b.index, b.last_index) for b in sol.breaks if b.kind == "unreachable"]
    assert gaps == [(5, 7)]
    assert sol.reachable.sum() == 10


def test_constant_pitch_is_held_where_it_can_be():
    pts = path.circle_path([1.2, 0.3, 2.4], 0.3, steps=80)
    sol = path.solve_path(pts, L, pitch_policy="constant", pitch=math.radians(20.0))
    np.testing.assert_allclose(sol.pitch, math.radians(20.0), atol=1e-12)
    q = sol.q
    np.testing.assert_allclose(wrapped(q[:, 1] + q[:, 2] + q[:, 3]), math.radians(20.0), atol=1e-12)
    assert sol.breaks == ()


def test_constant_pitch_that_cannot_be_held_is_a_pitch_break():
    # at the edge of the reach only pitches pointing outwards exist; straight down cannot be held
    pts = path.line_path([1.0, 0.0, 2.0], [2.45, 0.0, 2.0], steps=30)
    sol = path.solve_path(pts, L, pitch_policy="constant", pitch=-math.pi / 2)
    pitch_breaks = [b for b in sol.breaks if b.kind == "pitch"]
    assert len(pitch_breaks) >= 1
    first = pitch_breaks[0].index
    np.testing.assert_allclose(sol.pitch[:first], -math.pi / 2, atol=1e-12)
    assert abs(sol.pitch[first] + math.pi / 2) > 1e-6
    assert np.abs(fk_position(sol.q, L) - pts).max() < 1e-10


def test_other_link_lengths():
    links = LinkLengths(1.0, 0.8, 0.5, 0.3)
    pts = path.circle_path([0.6, 0.4, 1.2], 0.25, normal=[1, 0, 1], steps=100)
    sol = path.solve_path(pts, links)
    assert np.abs(fk_position(sol.q, links) - pts).max() < 1e-10


def test_circle_geometry():
    centre, normal = np.array([0.5, -0.2, 2.0]), np.array([1.0, 2.0, 2.0])
    pts = path.circle_path(centre, 0.7, normal=normal, steps=37)
    np.testing.assert_allclose(np.linalg.norm(pts - centre, axis=1), 0.7, atol=1e-12)
    np.testing.assert_allclose((pts - centre) @ normal, 0.0, atol=1e-12)
    np.testing.assert_array_equal(pts[0], pts[-1])


def test_line_and_polyline_geometry():
    pts = path.line_path([0, 0, 1], [1, 2, 3], steps=5)
    np.testing.assert_allclose(pts[2], [0.5, 1.0, 2.0])
    verts = np.array([[0.0, 0, 1], [1, 0, 1], [1, 1, 1.5]])
    poly = path.polyline_path(verts, spacing=0.3)
    for v in verts:
        assert np.min(np.linalg.norm(poly - v, axis=1)) < 1e-12
    assert np.linalg.norm(np.diff(poly, axis=0), axis=1).max() <= 0.3 + 1e-12


@pytest.mark.parametrize("call", [
    lambda: path.circle_path([0, 0, math.nan], 0.5, steps=10),
    lambda: path.circle_path([1, 0, 2], 0.0, steps=10),
    lambda: path.circle_path([1, 0, 2], -1.0, steps=10),
    lambda: path.circle_path([1, 0, 2], 0.5, normal=[0, 0, 0], steps=10),
    lambda: path.circle_path([1, 0, 2], 0.5, steps=1),
    lambda: path.line_path([1, 0, 2], [1, 1, 2], steps=1),
    lambda: path.line_path([1, 0, 2], [1, 1, 2], steps=2.5),
    lambda: path.line_path([1, 0, 2], [1, 0, 2], steps=10),
    lambda: path.line_path([1, 0, math.inf], [1, 1, 2], steps=10),
    lambda: path.polyline_path([[0, 0, 0]], spacing=0.1),
    lambda: path.polyline_path([[0, 0, 0], [1, 0, 0]], spacing=0.0),
    lambda: path.solve_path([[1, 0, math.nan]], L),
    lambda: path.solve_path(np.zeros((0, 3)), L),
    lambda: path.solve_path([[1, 0, 2]], L, pitch_policy="fastest"),
    lambda: path.solve_path([[1, 0, 2]], L, max_joint_step=0.0),
    lambda: path.solve_path([[1, 0, 2]], L, seed=[0, 0, 0]),
])
def test_bad_input_is_a_typed_error(call):
    with pytest.raises(InvalidInput):
        call()
