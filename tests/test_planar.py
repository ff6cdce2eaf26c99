"""The one planar kernel against independent truth, for general arm geometry.

Truth here is written independently of the kernel: the FK of a base-yaw + three-pitch arm
as a product of homogeneous transforms (rotation about z, then about the lateral axis),
finite differences, and brute force over the pitch.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rrrr_pin.ik import family
from rrrr_pin.kinematics.dh import PAPER_LINKS, fk_position, jacobian
from rrrr_pin.kinematics.planar import (
    ArmGeometry,
    base_solve,
    base_solve_array,
    fk_point,
    solve_array,
    solve_both_array,
    solve_pair,
    windows,
    windows_array,
)
from rrrr_pin.kinematics.workspace import Workspace


def _rot(axis: str, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    m = np.eye(4)
    if axis == "z":
        m[:2, :2] = [[c, -s], [s, c]]
    else:  # about -y: a positive angle lifts +x towards +z (the arm plane's pitch)
        m[0, 0], m[0, 2], m[2, 0], m[2, 2] = c, -s, s, c
    return m


def _move(x=0.0, y=0.0, z=0.0) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def independent_fk(arm: ArmGeometry, q) -> np.ndarray:
    """Tool position [m]: Rz(t1) T(r0, lateral, h0) P(t2) T(a2) P(t3) T(a3) P(t4) T(a4), P a pitch rotation."""
    t = [s * v + o for s, v, o in zip(arm.signs, q, arm.offsets, strict=True)]
    m = _rot("z", t[0]) @ _move(arm.r0, arm.lateral, arm.h0)
    for angle, length in zip(t[1:], (arm.a2, arm.a3, arm.a4), strict=True):
        m = m @ _rot("pitch", angle) @ _move(length)
    return m[:3, 3]


length = st.floats(0.05, 2.0)
arms = st.builds(
    ArmGeometry, length, length, length,
    st.floats(-0.5, 0.5), st.floats(-1.0, 1.0), st.floats(-0.3, 0.3),
    st.tuples(*[st.sampled_from((1.0, -1.0))] * 4),
    st.tuples(*[st.floats(-math.pi, math.pi)] * 4),
)
joint_vectors = st.lists(st.floats(-math.pi, math.pi), min_size=4, max_size=4)


@settings(max_examples=300, deadline=None)
@given(arm=arms, q=joint_vectors)
def test_closed_form_fk_and_jacobian_are_the_transform_chain(arm, q):
    np.testing.assert_allclose(arm.fk(q), independent_fk(arm, q), atol=1e-12)
    h = 1e-6
    numeric = np.column_stack([(arm.fk(np.add(q, h * e)) - arm.fk(np.subtract(q, h * e))) / (2 * h)
                               for e in np.eye(4)])
    np.testing.assert_allclose(arm.jacobian(q), numeric, atol=1e-7)


def test_paper_geometry_is_eq_1():
    arm = ArmGeometry.from_links(PAPER_LINKS)
    q = np.random.default_rng(0).uniform(-math.pi, math.pi, (200, 4))
    np.testing.assert_allclose(arm.fk(q), fk_position(q, PAPER_LINKS), atol=1e-12)
    np.testing.assert_allclose(arm.jacobian(q), jacobian(q, PAPER_LINKS), atol=1e-12)


@settings(max_examples=300, deadline=None)
@given(arm=arms, q=joint_vectors)
def test_every_member_at_the_true_pitch_reaches_the_target(arm, q):
    """FK(IK(x)) = x: the kernel at a configuration's own pitch gives back a configuration reaching its tool."""
    target = independent_fk(arm, q)
    t = arm.planar_angles(q)
    phi = t[1] + t[2] + t[3]
    hits = 0
    for back in (False, True):
        plane = base_solve(arm, *target, back, t[0])
        if plane is None:
            continue
        t1, X, Z = plane
        inside, minus, plus, _ = solve_pair(arm, X, Z, phi)
        if not inside:
            continue
        for t2, t3, t4, _, _ in (minus, plus):
            q_found = arm.joint_angles((t1, t2, t3, t4))
            error = np.linalg.norm(independent_fk(arm, q_found) - target)
            assert error < 1e-9 * max(1.0, arm.reach), (back, error)
            hits += 1
    assert hits >= 2  # the configuration's own shoulder gives both elbows


@settings(max_examples=200, deadline=None)
@given(arm=arms, X=st.floats(-3, 3), Z=st.floats(-3, 3), phi=st.floats(-4, 4))
def test_the_array_form_equals_the_scalar_twin(arm, X, Z, phi):
    inside, minus, plus, _ = solve_pair(arm, X, Z, phi)
    signs = np.array([-1.0, 1.0])
    t2, t3, t4, inside_a, d2, d3 = solve_array(arm, np.full(2, X), np.full(2, Z), np.full(2, phi), signs,
                                               derivative=True)
    assert bool(np.all(inside_a == inside))
    for k, scalar in enumerate((minus, plus)):
        np.testing.assert_allclose([t2[k], t3[k], t4[k]], scalar[:3], atol=1e-12)
        if math.isfinite(scalar[3]) and abs(scalar[3]) < 1e6:
            np.testing.assert_allclose([d2[k], d3[k]], scalar[3:], rtol=1e-9, atol=1e-9)
    psi, big, small = windows(arm, X, Z)
    np.testing.assert_allclose(np.array(windows_array(arm, np.array(X), np.array(Z))).ravel(), [psi, big, small],
                               atol=1e-15)
    x, y = X * math.cos(phi), X * math.sin(phi)
    for back in (False, True):
        one = base_solve(arm, x, y, Z, back, 0.3)
        t1, XX, ZZ, ok = base_solve_array(arm, np.array([x]), np.array([y]), np.array([Z]), back, np.array([0.3]))
        assert bool(ok[0]) == (one is not None)
        if one is not None:
            np.testing.assert_allclose([t1[0], XX[0], ZZ[0]], one, atol=1e-15)


@settings(max_examples=200, deadline=None)
@given(arm=arms, X=st.floats(-3, 3), Z=st.floats(-3, 3), phi=st.floats(-4, 4))
def test_the_cheap_both_elbow_form_equals_the_array_form_modulo_a_turn(arm, X, Z, phi):
    both = solve_both_array(arm, np.full(3, X), np.full(3, Z), np.full(3, phi))
    for k, sign in enumerate((-1.0, 1.0)):
        t2, t3, t4, inside, d2, d3 = solve_array(arm, np.full(3, X), np.full(3, Z), np.full(3, phi), sign,
                                                 derivative=True)
        one = solve_both_array(arm, np.full(3, X), np.full(3, Z), np.full(3, phi), np.full(3, sign))
        for got in (np.array(both)[:, k], np.array(one)):
            for a, b in ((got[0], t2), (got[1], t3), (got[2], t4)):
                np.testing.assert_allclose(np.remainder(a - b + math.pi, 2 * math.pi) - math.pi, 0.0, atol=1e-12)
            finite = np.isfinite(d2) & (np.abs(d2) < 1e6) & (np.abs(d3) < 1e6)
            np.testing.assert_allclose(got[3][finite], d2[finite], rtol=1e-9, atol=1e-9)
            np.testing.assert_allclose(got[4][finite], d3[finite], rtol=1e-9, atol=1e-9)


@settings(max_examples=200, deadline=None)
@given(arm=arms, q=joint_vectors)
def test_the_plain_math_fk_is_the_transform_chain(arm, q):
    np.testing.assert_allclose(fk_point(arm, q), independent_fk(arm, q), atol=1e-12)


@settings(max_examples=200, deadline=None)
@given(arm=arms, q=joint_vectors)
def test_the_derivative_in_the_pitch_is_the_finite_difference(arm, q):
    t = arm.planar_angles(q)
    target = independent_fk(arm, q)
    _, X, Z = base_solve(arm, *target, False, 0.0) or (0, 0, 0)
    phi = t[1] + t[2] + t[3]
    inside, minus, plus, _ = solve_pair(arm, X, Z, phi)
    h = 1e-6
    _, m_lo, p_lo, _ = solve_pair(arm, X, Z, phi - h)
    _, m_hi, p_hi, _ = solve_pair(arm, X, Z, phi + h)
    for mid, lo, hi in ((minus, m_lo, m_hi), (plus, p_lo, p_hi)):
        if not inside or not math.isfinite(mid[3]) or abs(mid[3]) > 20 or abs(mid[4]) > 20:
            continue
        numeric = [math.remainder(hi[i] - lo[i], 2 * math.pi) / (2 * h) for i in (0, 1)]
        np.testing.assert_allclose(mid[3:], numeric, rtol=1e-4, atol=1e-4)


@pytest.mark.parametrize("arm", [
    ArmGeometry.from_links(PAPER_LINKS),
    ArmGeometry(0.128, 0.124, 0.126, r0=0.012, h0=0.077, lateral=0.0),
    ArmGeometry(0.3, 0.25, 0.1, r0=0.03, h0=0.1, lateral=0.04, signs=(-1.0, 1.0, -1.0, 1.0),
                offsets=(0.2, -1.3, 0.4, 0.1)),
], ids=["paper", "offsets", "lateral-flipped"])
def test_workspace_contains_exactly_the_tool_positions(arm):
    rng = np.random.default_rng(3)
    workspace = Workspace(arm)
    q = rng.uniform(-math.pi, math.pi, (2000, 4))
    assert workspace.mask(arm.fk(q)).all()
    samples = workspace.sample(400, rng=rng)
    assert len(samples) == 400 and workspace.mask(samples).all()
    far = np.array([[0.0, 0.0, arm.h0 + 3.0 * arm.reach + abs(arm.r0) + 1.0]])
    assert not workspace.mask(far).any()


@settings(max_examples=150, deadline=None)
@given(arm=arms, q=joint_vectors)
def test_the_family_on_a_general_arm(arm, q):
    """min-norm and closest on a general arm reach the target, and closest is no farther than the configuration."""
    target = independent_fk(arm, q)
    seed = np.array(q) + 0.3
    best = family.closest(target, seed, arm)
    assert np.linalg.norm(independent_fk(arm, best.q) - target) < 1e-9 * max(1.0, arm.reach)
    mine = np.linalg.norm(np.angle(np.exp(1j * (np.array(q) - seed))))
    assert best.distance <= mine + 1e-7
    least = family.min_norm(target, arm)
    assert np.linalg.norm(independent_fk(arm, least.q) - target) < 1e-9 * max(1.0, arm.reach)
    assert np.linalg.norm(least.q) <= np.linalg.norm(np.angle(np.exp(1j * np.array(q)))) + 1e-7
