"""Property-based tests (hypothesis) over link lengths and reachable targets.

Independent truth throughout: the closed-form FK of eq. 1 (``rrrr_pin.kinematics.dh.fk_position``,
not the Pinocchio model the solvers iterate on), and plain planar geometry for the
pitch windows (the wrist must lie in the 2R annulus |a2 - a3| <= |w| <= a2 + a3).

Targets come two ways: FK of random joint angles (a non-uniform distribution that
crowds near the outer shell and the singular stretched/folded arms), and drawn
directly in the spherical shell about the shoulder by radius and direction. Profiles
live in ``conftest.py`` (``HYPOTHESIS_PROFILE=ci``: 2000 examples per property).
"""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import assume, given, note, settings
from hypothesis import strategies as st

from rrrr_pin.angles import wrap
from rrrr_pin.errors import NoSolution
from rrrr_pin.ik import family
from rrrr_pin.ik.batch import newton_batch
from rrrr_pin.ik.family import validate
from rrrr_pin.ik.newton import newton
from rrrr_pin.kinematics.dh import LinkLengths, fk_position
from rrrr_pin.methods import METHODS, solve
from rrrr_pin.paper import paper_newton
from rrrr_pin.robot.model import load

# Solvers that reach the target to 1e-10 m; the closed forms to rounding.
NEWTON_TOL = 1e-10
# Margin [fraction of the shell's thickness] kept from the workspace boundary for targets drawn in
# the shell; targets exactly on both shells are the subject of tests/test_shells.py.
BOUNDARY_MARGIN = 1e-6

# At a pitch-window end (straight or folded elbow, and the boundary) the closed forms take the
# square root of a rounded quantity (sqrt(u v) in the family, acos(+-1) in the paper's geometric
# method): joints good to sqrt(eps) ~ 1.5e-8 rad, positions to ~1e-8 of the reach. Elsewhere
# they are exact to rounding. (test_robustness.py::test_closest_at_a_folded_elbow_is_exact)
SQRT_EPS_TOL = 3e-8

length = st.floats(0.1, 2.0, allow_nan=False, allow_infinity=False)
links_st = st.builds(LinkLengths, length, length, length, length)
angle = st.floats(-math.pi, math.pi, allow_nan=False, allow_infinity=False)
angles = st.tuples(angle, angle, angle, angle).map(np.array)
unit = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)

_ROBOTS: dict[LinkLengths, object] = {}


def robot_for(links: LinkLengths):
    """A Pinocchio model of ``links`` (cached: building one takes milliseconds)."""
    if links not in _ROBOTS:
        if len(_ROBOTS) > 256:
            _ROBOTS.clear()
        _ROBOTS[links] = load(links=links)
    return _ROBOTS[links]


@st.composite
def shell_target(draw, links: LinkLengths, *, margin: float = BOUNDARY_MARGIN):
    """A target drawn directly in the workspace shell, by radius and direction [m]."""
    r_in, reach = links.inner_radius, links.reach
    u = draw(st.floats(margin, 1.0 - margin))
    radius = r_in + u * (reach - r_in)
    v = np.array([draw(unit), draw(unit), draw(unit)])
    norm = np.linalg.norm(v)
    assume(norm > 1e-3)
    point = radius * v / norm
    point[2] += links.a1
    return point


@st.composite
def case(draw):
    """(links, target) with the target either FK of random angles or drawn in the shell."""
    links = draw(links_st)
    if draw(st.booleans()):
        target = fk_position(draw(angles), links)
    else:
        target = draw(shell_target(links))
    note(f"links={links.as_tuple()} target={target.tolist()}")
    return links, target


def on_boundary(target, links, *, rel: float = BOUNDARY_MARGIN) -> bool:
    """Whether the target is within ``rel`` * reach of the workspace's inner or outer shell."""
    d = math.dist(target, (0.0, 0.0, links.a1))
    return min(abs(d - links.reach), abs(d - links.inner_radius)) < rel * links.reach


def near_singular(q, target, links, *, rel: float = 1e-6) -> bool:
    """Whether validate() is ill-conditioned here: a straight or folded elbow (a pitch-window end,
    where the closed form is sqrt-sensitive), the base axis, or the workspace boundary."""
    q3 = math.atan2(math.sin(q[2]), math.cos(q[2]))
    elbow_end = min(abs(q3), math.pi - abs(q3)) < 1e-4
    axis = math.hypot(target[0], target[1]) < rel * links.reach
    return elbow_end or axis or on_boundary(target, links, rel=rel)


def fk_error(q, target, links) -> float:
    return float(np.linalg.norm(fk_position(np.asarray(q, dtype=float), links) - target))


def close_tol(links, q=None, target=None) -> float:
    """Position tolerance for closed-form answers [m]: rounding, scaled by the arm, or
    sqrt(eps) of the reach when ``q`` is at a window end (see SQRT_EPS_TOL)."""
    if q is not None and near_singular(q, target, links):
        return SQRT_EPS_TOL * max(1.0, links.reach + links.a1)
    return 1e-9 * max(1.0, links.reach + links.a1)


# ------------------------------------------------------------------ FK(IK(P)) = P


@pytest.mark.parametrize("method", [m for m in METHODS if m != "paper"])
@given(data=case(), seed=angles)
def test_solve_claims_are_true(method, data, seed):
    links, target = data
    robot = robot_for(links)
    try:
        result = solve(robot, target, method=method, guess=seed)
    except NoSolution:
        assert method == "geometric"  # only the paper's single branch may not exist
        return
    if result.converged:
        bound = 2 * NEWTON_TOL if method == "newton" else close_tol(links, result.q, target)
        assert fk_error(result.q, target, links) < bound
        assert result.position_error == pytest.approx(fk_error(result.q, target, links), abs=1e-12)
    else:
        assert method == "newton" and result.status in {"max_iter", "stalled"}
        assert result.position_error >= NEWTON_TOL * 0.99


@given(data=case(), seed=angles)
def test_newton_answers_lie_on_the_family(data, seed):
    links, target = data
    robot = robot_for(links)
    result = newton(robot.model, robot.data, robot.frame_id, target, seed)
    if not result.converged:
        assert result.position_error >= NEWTON_TOL * 0.99 and result.status in {"max_iter", "stalled"}
        return
    assert fk_error(result.q, target, links) < 2 * NEWTON_TOL
    verdict = validate(result.q, target, links)
    # Regular or singular (boundary, straight or folded elbow, base axis), validate() holds the
    # answer to what its residual allows there (see rrrr_pin.ik.family.validate).
    assert verdict.ok, verdict


@given(data=case())
def test_newton_converges_from_the_paper_guess(data):
    # Not a claim check: with its restarts, the corrected Newton solves every reachable target.
    links, target = data
    robot = robot_for(links)
    result = solve(robot, target, method="newton")
    assert result.converged, (result.status, result.position_error)
    assert result.validated, result.validation


@given(data=case(), seed=angles)
def test_family_closest_and_min_norm(data, seed):
    links, target = data
    near = family.closest(target, seed, links)
    least = family.min_norm(target, links)
    for sol in (near, least):
        # Window ends included: closest() polishes the closed form's sqrt(eps) there.
        assert fk_error(sol.q, target, links) < close_tol(links)
        assert np.all(np.abs(sol.q) <= math.pi)
        branch, pitch = family.identify(sol.q, links)
        assert abs(wrap(pitch - sol.pitch)) < (1e-6 if near_singular(sol.q, target, links) else 1e-9)
    # least norm really is least: no worse than the member nearest the seed, nor the seed's answer
    # (on a shell the family is one point, resolved to sqrt(eps) only: members 1e-8 apart both reach it)
    slack = 1e-7 if near_singular(near.q, target, links) or near_singular(least.q, target, links) else 1e-9
    assert np.linalg.norm(least.q) <= np.linalg.norm(near.q) + slack
    assert near.distance <= least_distance(least.q, seed) + slack


def least_distance(q, seed) -> float:
    d = np.asarray(q) - np.asarray(seed)
    return float(np.linalg.norm(np.arctan2(np.sin(d), np.cos(d))))


@given(q=angles, links=links_st, pitch_shift=st.floats(-1.0, 1.0))
def test_solve_at_pitch_reaches_target_on_every_branch(q, links, pitch_shift):
    target = fk_position(q, links)
    branch, pitch = family.identify(q, links)
    again = family.solve_at_pitch(target, pitch, links, branch=branch, seed=q)
    assert fk_error(again, target, links) < close_tol(links, again, target)
    # any other pitch: each branch either solves it exactly or says NoSolution
    other = wrap(pitch + pitch_shift)
    for b in family.BRANCHES:
        try:
            sol = family.solve_at_pitch(target, other, links, branch=b, seed=q)
        except NoSolution:
            continue
        assert fk_error(sol, target, links) < close_tol(links, sol, target)
        assert abs(wrap(sol[1] + sol[2] + sol[3] - other)) < 1e-9


@given(links=links_st, qs=st.lists(angles, min_size=1, max_size=16), seed=angles)
def test_newton_batch_claims_are_true(links, qs, seed):
    targets = fk_position(np.array(qs), links)
    result = newton_batch(targets, seed, links)
    errors = np.linalg.norm(fk_position(result.q, links) - targets, axis=1)
    assert np.all(errors[result.converged] < 2 * NEWTON_TOL)
    assert np.allclose(result.position_error, errors, atol=1e-12, rtol=1e-6)
    assert np.all(result.position_error[~result.converged] >= NEWTON_TOL)


# ------------------------------------------------------------------ pitch windows are tight


def _wrist_distance(target, links, shoulder, phi) -> float:
    rho = math.hypot(target[0], target[1]) * (1.0 if shoulder == "front" else -1.0)
    zz = target[2] - links.a1
    return math.hypot(rho - links.a4 * math.cos(phi), zz - links.a4 * math.sin(phi))


def _exists(target, links, shoulder, phi) -> bool:
    try:
        family.solve_at_pitch(target, phi, links, branch=family.Branch(shoulder, "up"))
    except NoSolution:
        return False
    return True


@given(data=case(), shoulder=st.sampled_from(family.SHOULDERS))
def test_pitch_windows_are_tight(data, shoulder):
    links, target = data
    windows = family.pitch_windows(target, links, shoulder=shoulder)
    lo_r, hi_r = abs(links.a2 - links.a3), links.a2 + links.a3
    eps = 1e-6
    for a, b in windows:
        assert -math.pi <= a <= b <= math.pi
        mid = 0.5 * (a + b)
        assert _exists(target, links, shoulder, mid)
        for end, inward in ((a, 1.0), (b, -1.0)):
            if abs(end) == math.pi:
                continue  # the circle's seam, not a window end
            w = _wrist_distance(target, links, shoulder, end)
            # a true end puts the wrist on the 2R annulus' rim
            assert min(abs(w - lo_r), abs(w - hi_r)) < 1e-7 * links.reach, (end, w)
            inside = end + inward * min(eps, 0.5 * (b - a))
            assert _exists(target, links, shoulder, inside), (end, inside)
            outside = end - inward * eps
            if any(c - 2 * eps <= outside <= d + 2 * eps for c, d in windows if (c, d) != (a, b)):
                continue  # two windows (nearly) touch: there is no outside here
            w_out = _wrist_distance(target, links, shoulder, outside)
            margin = min(w_out - lo_r, hi_r - w_out)
            if margin < -1e-9 * links.reach:  # clearly off the annulus: the branch cannot exist
                assert not _exists(target, links, shoulder, outside), (end, outside, margin)
            assert margin < 1e-9 * links.reach, (end, outside, margin)  # and never clearly on it


# ------------------------------------------------------------------ the paper method is honest

PAPER_ROBOT = None


@settings(max_examples=20)  # ~800 iterations each: a few examples even in the ci profile
@given(q=angles, guess=st.tuples(*[st.floats(-180, 180)] * 4))
def test_paper_method_reports_its_true_residual(q, guess):
    robot = robot_for(LinkLengths(2.0, 1.0, 1.0, 0.5))
    target = fk_position(q, robot.links)
    result = paper_newton(robot.model, robot.data, robot.frame_id, target, guess, max_iter=3000)
    true_error = fk_error(np.radians(result.q_deg), target, robot.links)
    assert result.position_error == pytest.approx(true_error, abs=1e-12)
    via_solve = solve(robot, target, method="paper", guess_deg=guess, max_iter=3000)
    assert via_solve.position_error == pytest.approx(true_error, abs=1e-12)
    assert via_solve.converged == result.converged
    if via_solve.converged and via_solve.validated:
        assert true_error < 1e-5


# ------------------------------------------------------------------ determinism


@given(data=case(), seed=angles)
def test_results_are_deterministic(data, seed):
    links, target = data
    robot = robot_for(links)
    fresh = dataclasses.replace(robot, data=robot.model.createData())  # same model, untouched data
    for method in ("newton", "closest"):
        first = solve(robot, target, method=method, guess=seed)
        second = solve(fresh, target, method=method, guess=seed)
        assert np.array_equal(first.q, second.q), method
        assert first.status == second.status and first.iterations == second.iterations
    one = newton_batch(target[None, :], seed, links)
    two = newton_batch(target[None, :], seed, links)
    assert np.array_equal(one.q, two.q)
