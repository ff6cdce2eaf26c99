"""Timed paths (toppra): times increase, finite-difference velocities and accelerations keep the limits (a
kinked joint path by a stretched law), a single-joint move takes the closed-form time-optimal (trapezoid /
bang-bang) duration whatever the scale of the limits, bad limits."""

import math

import numpy as np
import pytest

from rrrr_pin import path
from rrrr_pin.errors import InvalidInput
from rrrr_pin.kinematics.dh import PAPER_LINKS
from rrrr_pin.robot.model import load

L = PAPER_LINKS
SLACK = 1.02


def finite_differences(q, t):
    """Mean velocity over each interval and the acceleration between neighbouring intervals (central)."""
    dt = np.diff(t)
    v = np.diff(q, axis=0) / dt[:, None]
    mid = 0.5 * (t[1:] + t[:-1])
    a = np.diff(v, axis=0) / np.diff(mid)[:, None]
    return v, a


@pytest.mark.parametrize("vmax_deg, amax_deg", [(90.0, 180.0), (40.0, 400.0), ([60, 30, 90, 120], [100, 50, 200, 80])])
def test_the_limits_hold_between_points(vmax_deg, amax_deg):
    vmax = np.radians(np.broadcast_to(vmax_deg, 4).astype(float))
    amax = np.radians(np.broadcast_to(amax_deg, 4).astype(float))
    for pts in (path.line_path([1.5, -1.0, 2.5], [-1.8, 0.5, 1.5], steps=400),
                path.circle_path([0.9, -0.8, 2.6], 0.4, normal=[0.3, 1.0, 0.5], steps=300)):
        sol = path.solve_path(pts, L)
        timed = path.time_path(sol, vmax=vmax, amax=amax)
        assert timed.t[0] == 0.0 and np.all(np.diff(timed.t) > 0.0)
        assert timed.duration == pytest.approx(timed.t[-1])
        v, a = finite_differences(np.unwrap(sol.q, axis=0), timed.t)
        assert np.all(np.abs(v) <= SLACK * vmax)
        assert np.all(np.abs(a) <= SLACK * amax)
        assert np.all(np.abs(timed.qd) <= SLACK * vmax)
        np.testing.assert_allclose(timed.qd[[0, -1]], 0.0, atol=1e-9)  # from rest to rest
        assert not np.signbit(timed.qd[[0, -1]]).any()  # 0.0, never -0.0
        assert timed.stretch == 1.0  # smooth points: toppra's own law, not stretched
        # time-optimal: some joint is at a limit somewhere (velocity or acceleration)
        assert max((np.abs(v) / vmax).max(), (np.abs(a) / amax).max()) > 0.95


def _arc(theta_end, steps=400, radius=1.5, height=2.5):
    """A horizontal arc about the base axis: only q1 moves (through theta_end [rad])."""
    angle = np.linspace(0.0, theta_end, steps)
    return np.c_[radius * np.cos(angle), radius * np.sin(angle), np.full(steps, height)]


@pytest.mark.parametrize("theta_deg, vmax_deg, amax_deg", [(120, 90, 180), (120, 90, 45), (60, 30, 300), (10, 90, 90),
                                                      (120, 1e-6, 1e-12), (120, 1e6, 1e12), (10, 1e12, 1e-300),
                                                      (60, 1e-9, 1e3)])
def test_a_single_joint_move_takes_the_closed_form_optimal_time(theta_deg, vmax_deg, amax_deg):
    sol = path.solve_path(_arc(math.radians(theta_deg)), L)
    assert np.ptp(np.unwrap(sol.q[:, 1:], axis=0), axis=0).max() < 1e-9  # q2..q4 stay put
    theta, vmax, amax = math.radians(theta_deg), math.radians(vmax_deg), math.radians(amax_deg)
    timed = path.time_path(sol, vmax=vmax, amax=amax)
    if theta >= vmax * vmax / amax:  # trapezoid: accelerate, cruise at vmax, brake
        optimal = theta / vmax + vmax / amax
    else:  # bang-bang: vmax is never reached
        optimal = 2.0 * math.sqrt(theta / amax)
    assert timed.duration == pytest.approx(optimal, rel=0.05)


@pytest.mark.parametrize("policy, steps", [("constant", 50), ("constant", 300), ("min-motion", 50),
                                           ("min-motion", 300)])
def test_a_kinked_joint_path_is_stretched_until_its_points_keep_the_limits(policy, steps):
    """toppra bounds its spline; motion through the points at their times must keep the limits too."""
    sol = path.solve_path(path.line_path([1.5, -1.0, 2.5], [-1.8, 0.5, 1.5], steps=steps), L, pitch_policy=policy)
    vmax, amax = np.full(4, math.radians(360.0)), np.full(4, math.radians(720.0))
    timed = path.time_path(sol, vmax=vmax, amax=amax)
    v, a = finite_differences(np.unwrap(sol.q, axis=0), timed.t)
    worst = max((np.abs(v) / vmax).max(), (np.abs(a) / amax).max())
    assert worst <= 1.0 + path.STRETCH_TOLERANCE + 1e-9
    assert np.all(np.abs(timed.qd) <= SLACK * vmax)
    if timed.stretch > 1.0:  # stretched by the least factor: some joint is at its limit
        assert worst == pytest.approx(1.0, abs=1e-6)
    assert timed.duration == pytest.approx(timed.t[-1])


def test_the_constant_pitch_line_is_stretched_and_says_by_how_much():
    sol = path.solve_path(path.line_path([1.5, -1.0, 2.5], [-1.8, 0.5, 1.5], steps=50), L, pitch_policy="constant")
    vmax, amax = np.full(4, math.radians(360.0)), np.full(4, math.radians(720.0))
    timed = path.time_path(sol, vmax=vmax, amax=amax)
    assert timed.stretch > 1.05  # toppra's law through these points accelerates ~1.4 amax at the kinks
    _, a = path.point_rates(np.unwrap(sol.q, axis=0), timed.t / timed.stretch)  # the law before stretching
    assert (np.abs(a) / amax).max() == pytest.approx(timed.stretch ** 2, rel=1e-9)


def test_default_limits_come_from_the_urdf():
    robot = load()
    vmax, amax = path.default_limits(robot.model)
    np.testing.assert_allclose(vmax, robot.model.velocityLimit)
    np.testing.assert_allclose(amax, vmax / path.DEFAULT_ACCEL_TIME)
    vmax, amax = path.default_limits(robot.model, vmax=1.0, amax=[1, 2, 3, 4])
    np.testing.assert_allclose(vmax, 1.0)
    np.testing.assert_allclose(amax, [1, 2, 3, 4])

    class NoLimits:
        nv = 4
        velocityLimit = np.array([0.0, np.inf, 2.0, 0.0])

    vmax, _ = path.default_limits(NoLimits())
    np.testing.assert_allclose(vmax, [path.DEFAULT_VMAX, path.DEFAULT_VMAX, 2.0, path.DEFAULT_VMAX])


def test_unsolved_points_have_no_time_and_a_still_path_takes_none():
    pts = path.line_path([1.0, 0.2, 2.3], [3.0, 0.6, 2.8], steps=60)  # leaves the workspace
    sol = path.solve_path(pts, L)
    timed = path.time_path(sol, vmax=1.0, amax=2.0)
    assert np.isnan(timed.t[~sol.reachable]).all() and np.all(np.diff(timed.t[sol.reachable]) > 0)
    still = path.solve_path(np.repeat([[1.0, 0.5, 2.2]], 5, axis=0), L)
    timed = path.time_path(still, vmax=1.0, amax=2.0)
    assert timed.duration == 0.0 and np.all(timed.t == 0.0)


@pytest.mark.parametrize("vmax, amax", [(0.0, 1.0), (1.0, -2.0), ([1.0, 2.0], 1.0), (math.nan, 1.0)])
def test_bad_limits_are_typed_errors(vmax, amax):
    sol = path.solve_path(path.line_path([1.5, -1.0, 2.5], [1.0, 0.5, 2.0], steps=10), L)
    with pytest.raises(InvalidInput):
        path.time_path(sol, vmax=vmax, amax=amax)
