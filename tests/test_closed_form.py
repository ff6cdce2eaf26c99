"""The closed form of an arm (ArmFamily): the in-limit pitch set against a dense scan, the search against brute force.

Truth here is independent of the engine's cuts and refinement: a dense grid of pitches per
branch through the planar kernel (``solve_both_array``), each member tested against the
limits by its own arithmetic (some turn of each joint inside [lo, hi]), and FK of the
answers by the geometry's closed form. The scalar (numpy stage) engine, the compiled
kernel and the vectorised engine are tested equal.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rrrr_pin.jit import available
from rrrr_pin.kinematics.closed_form import ArmFamily
from rrrr_pin.kinematics.planar import BRANCHES, ArmGeometry, base_solve, solve_both_array
from rrrr_pin.kinematics.plane import elbow_at

DENSE = 20_001
TAU = 2.0 * math.pi


def _arm(draw_floats, limits):
    a2, a3, a4, r0, h0, lateral, o2, o3, o4 = draw_floats
    signs = tuple(1.0 if v > 0 else -1.0 for v in (o2, o3, o4, a2 - a3))
    g = ArmGeometry(a2, a3, a4, r0, h0, lateral, signs=(signs[3], *signs[:3]), offsets=(0.3 * o4, o2, o3, o4))
    lower = np.array([lo for lo, _ in limits])
    upper = np.array([hi for _, hi in limits])
    return ArmFamily(g, lower=lower, upper=upper)


@st.composite
def arms(draw):
    lengths = [draw(st.floats(0.05, 0.5)) for _ in range(3)]
    offsets = [draw(st.floats(-0.1, 0.1)), draw(st.floats(0.0, 0.2)), draw(st.floats(-0.05, 0.05))]
    zeros = [draw(st.floats(-math.pi, math.pi)) for _ in range(3)]
    limits = []
    for _ in range(4):
        lo = draw(st.floats(-math.pi, 0.5))
        limits.append((lo, draw(st.floats(lo + 0.3, min(lo + 6.0, math.pi + 1.0)))))
    return _arm([*lengths, *offsets, *zeros], limits)


def _in_limits(q, lo, hi):
    """Some turn of q (...) inside [lo, hi] (1e-9 slack): its own arithmetic, not the engine's."""
    return np.mod(q - lo + 1e-9, TAU) <= hi - lo + 2e-9


def _dense(fam: ArmFamily, point, seed):
    """(phi (D,), q (4, D, 4) with the in-limit turn, member (4, D)) per branch on a dense pitch grid."""
    g = fam.geometry
    phi = np.linspace(-math.pi, math.pi, DENSE)
    q = np.full((4, DENSE, 4), np.nan)
    member = np.zeros((4, DENSE), dtype=bool)
    t1_axis = g.signs[0] * seed[0] + g.offsets[0]
    for shoulder in (0, 1):
        plane = base_solve(g, *point, shoulder == 1, t1_axis)
        if plane is None:
            continue
        t1, X, Z = plane
        t2, t3, t4, _, _ = solve_both_array(g, X, Z, phi)
        wx, wz = X - g.a4 * np.cos(phi), Z - g.a4 * np.sin(phi)
        inside = (wx * wx + wz * wz <= (g.a2 + g.a3) ** 2) & (wx * wx + wz * wz >= (g.a2 - g.a3) ** 2)
        for e in (0, 1):
            b = next(i for i, br in enumerate(BRANCHES) if (br.shoulder == "front") == (shoulder == 0)
                     and br.sign == (-1.0 if e == 0 else 1.0))
            raw = np.stack([np.full(DENSE, g.signs[0] * (t1 - g.offsets[0])), g.signs[1] * (t2[e] - g.offsets[1]),
                            g.signs[2] * (t3[e] - g.offsets[2]), g.signs[3] * (t4[e] - g.offsets[3])], axis=-1)
            ok = inside.copy()
            for j in range(4):
                lo, hi = fam.lower[j], fam.upper[j]
                ok &= _in_limits(raw[:, j], lo, hi) if hi - lo < TAU else True
                raw[:, j] = lo + np.mod(raw[:, j] - lo, TAU) if hi - lo < TAU else np.mod(raw[:, j] + math.pi, TAU) \
                    - math.pi
            q[b], member[b] = raw, ok
    return phi, q, member


def _inside(spans, phi, margin):
    out = np.zeros(phi.shape, dtype=bool)
    for lo, hi in spans:
        d = np.mod(phi - lo, TAU)
        out |= (d > margin) & (d < hi - lo - margin)
    return out


def _near_end(spans, phi, margin):
    out = np.zeros(phi.shape, dtype=bool)
    for lo, hi in spans:
        for end in (lo, hi):
            out |= np.abs(np.mod(phi - end + math.pi, TAU) - math.pi) <= margin
    return out


def _target(fam, rng):
    q = rng.uniform(np.maximum(fam.lower, -math.pi), np.minimum(fam.upper, math.pi))
    return fam.geometry.fk(q), q


@settings(max_examples=300)
@given(arms(), st.integers(0, 2**31 - 1))
def test_the_in_limit_set_is_the_dense_scans(fam, seed):
    """Every dense in-limit pitch is inside a computed interval and no out-of-limit one is (away from the ends)."""
    rng = np.random.default_rng(seed)
    point, _ = _target(fam, rng)
    spans = fam.intervals(point)
    phi, _, member = _dense(fam, point, np.zeros(4))
    margin = 1e-7
    for b, branch in enumerate(BRANCHES):
        mine = spans.get(branch, [])
        ends = _near_end(mine, phi, margin)
        inside = _inside(mine, phi, margin)
        assert not np.any(member[b] & ~inside & ~ends), (branch, mine, phi[member[b] & ~inside & ~ends][:5])
        assert not np.any(inside & ~member[b]), (branch, mine, phi[inside & ~member[b]][:5])


@settings(max_examples=300)
@given(arms(), st.integers(0, 2**31 - 1), st.booleans())
def test_the_best_member_is_no_worse_than_the_dense_scan(fam, seed, least):
    """The answer is an exact in-limit member, and no dense member is nearer the seed (least: nearer 0)."""
    rng = np.random.default_rng(seed)
    point, _ = _target(fam, rng)
    seed4 = np.zeros(4) if least else rng.uniform(fam.lower, fam.upper)
    found = fam.best(point, seed4, compiled=False)
    phi, q, member = _dense(fam, point, seed4)
    gaps = q - seed4
    wide = fam.upper - fam.lower >= TAU
    gaps[..., wide] = np.mod(gaps[..., wide] + math.pi, TAU) - math.pi  # a joint of a turn or more: the short way
    dense = np.where(member, np.linalg.norm(gaps, axis=-1), np.inf)
    assert (found is None) == (not np.isfinite(dense).any())
    if found is None:
        return
    q4, branch, pitch, distance = found
    assert np.linalg.norm(fam.geometry.fk(q4) - point) <= 1e-12 * (1.0 + fam.geometry.reach)
    assert np.all(q4 >= fam.lower - 1e-9) and np.all(q4 <= fam.upper + 1e-9)
    mine = q4 - seed4
    mine[wide] = np.mod(mine[wide] + math.pi, TAU) - math.pi
    assert abs(distance - np.linalg.norm(mine)) <= 1e-12
    assert distance <= float(np.min(dense)) + 1e-9


@settings(max_examples=25)
@given(arms(), st.integers(0, 2**31 - 1))
def test_a_seed_that_is_an_answer_comes_back(fam, seed):
    rng = np.random.default_rng(seed)
    point, q = _target(fam, rng)
    if not (np.all(q >= fam.lower) and np.all(q <= fam.upper)):
        return
    q4, _, _, distance = fam.best(point, q, compiled=False)
    assert distance <= 1e-9 and np.max(np.abs(q4 - q)) <= 1e-9


def test_a_seed_on_a_straight_elbow_comes_back():
    """The reviewers' case: an exact in-limit answer near (and at) a straight elbow is returned as it is."""
    g = ArmGeometry(0.116, 0.135, 0.061, 0.03, 0.05, 0.0, signs=(1.0, 1.0, 1.0, 1.0), offsets=(0.0, 1.2, -1.3, 0.1))
    fam = ArmFamily(g, lower=np.radians([-110, -100, -97, -95]), upper=np.radians([110, 100, 97, 95]))
    for q3 in (1.3, 1.3 + 1e-9, 1.3 - 1e-9, 1.3 - 1e-6, 1.3 + 1e-4):
        q = np.array([0.4, -0.3, q3, 0.2])
        q4, _, _, distance = fam.best(g.fk(q), q, compiled=False)
        assert np.max(np.abs(q4 - q)) <= 1e-12 and distance == 0.0, (q3, q4 - q)


def _cases(n=200, seed=3):
    rng = np.random.default_rng(seed)
    fam = ArmFamily(ArmGeometry(0.128, 0.124, 0.126, 0.012, 0.077, 0.0, signs=(1.0, 1.0, 1.0, 1.0),
                                offsets=(0.0, 1.39, -1.39, 0.0)),
                    lower=np.array([-2.8, -1.8, -1.5, -1.7]), upper=np.array([2.8, 1.6, 1.4, 1.9]))
    points, seeds = [], []
    for _ in range(n):
        point, _ = _target(fam, rng)
        points.append(point)
        seeds.append(rng.uniform(fam.lower, fam.upper))
    return fam, np.array(points), np.array(seeds)


def test_the_vectorised_engine_equals_the_scalar_one():
    fam, points, seeds = _cases()
    many = fam.best_many(points, seeds, compiled=False)
    for i, (p, s) in enumerate(zip(points, seeds, strict=True)):
        one = fam.best(p, s, compiled=False)
        assert abs(many.distance[i] - one[3]) <= 1e-12
        assert np.max(np.abs(many.q[i] - one[0])) <= 1e-9 and BRANCHES[many.branch[i]] == one[1]


@pytest.mark.skipif(not available(), reason="numba is not installed")
def test_the_compiled_kernel_equals_its_numpy_twin():
    fam, points, seeds = _cases()
    many = fam.best_many(points, seeds, compiled=True)
    for i, (p, s) in enumerate(zip(points, seeds, strict=True)):
        one = fam.best(p, s, compiled=False)
        fast = fam.best(p, s, compiled=True)
        assert abs(fast[3] - one[3]) <= 1e-12 and np.max(np.abs(fast[0] - one[0])) <= 1e-9 and fast[1] == one[1]
        assert np.max(np.abs(many.q[i] - fast[0])) == 0.0  # the same kernel, row by row


def test_the_scalar_elbow_is_the_array_kernels_twin():
    g = ArmGeometry(1.0, 0.8, 0.5, 0.1, 0.2, 0.0)
    a2, a3, a4, hi2, lo2, i4, i2, _, _ = g.constants
    rng = np.random.default_rng(0)
    for _ in range(500):
        X, Z, phi = rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-4, 4)
        ref = solve_both_array(g, X, Z, phi)
        for e, sg in enumerate((-1.0, 1.0)):
            mine = elbow_at(a2, a3, a4, hi2, lo2, i4, i2, X, Z, phi, sg)
            for k in range(5):
                want = float(ref[k][e])
                if math.isfinite(want):
                    assert abs(mine[k + 1] - want) <= 1e-12


def test_members_at_a_pitch_are_in_limit_answers_there():
    fam, points, seeds = _cases(40)
    for p in points:
        for phi in np.linspace(-3.0, 3.0, 7):
            for branch, q4 in fam.members(p, float(phi)).items():
                assert np.linalg.norm(fam.geometry.fk(q4) - p) <= 1e-12
                assert fam.within_limits(q4)
                t = fam.geometry.planar_angles(q4)
                assert abs(math.remainder(t[1] + t[2] + t[3] - phi, TAU)) <= 1e-12, branch


def test_no_limits_means_the_whole_family():
    fam, points, _ = _cases(20)
    free = fam.without_limits()
    assert not free.has_limits and fam.has_limits
    for p in points:
        spans = free.intervals(p)
        assert spans  # every branch of a reachable shoulder
        one = free.best(p, np.zeros(4), compiled=False)
        limited = fam.best(p, np.zeros(4), compiled=False)
        assert one[3] <= limited[3] + 1e-12
