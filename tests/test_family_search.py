"""rrrr_pin.family_search: closest / least-norm members against a brute-force search over the pitch."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rrrr_pin.errors import InvalidInput, Unreachable
from rrrr_pin.ik.family import (
    BRANCHES,
    Branch,
    closest,
    closest_batch,
    identify,
    min_norm,
    min_norm_batch,
    pitch_windows,
    solve_at_pitch,
    solve_at_pitch_batch,
)
from rrrr_pin.kinematics.dh import PAPER_LINKS, LinkLengths, fk_position
from rrrr_pin.kinematics.workspace import sample_reachable

P1, P2 = [1.5, -1.0, 2.5], [-1.8, 0.5, 1.5]


def wrapped(a):
    return np.angle(np.exp(1j * np.asarray(a)))


def brute_force(target, seed, links, branches=BRANCHES, n=100_001):
    """Least ||wrap(q - seed)|| over a fine pitch grid plus every window end, all four branches."""
    phis = [np.linspace(-math.pi, math.pi, n)]
    for shoulder in ("front", "back"):
        phis.append(np.ravel(pitch_windows(target, links, shoulder=shoulder)))
    phis = np.concatenate(phis)
    q, valid = solve_at_pitch_batch(np.tile(target, (len(phis), 1)), phis, links, seeds=seed)
    distance = np.linalg.norm(wrapped(q - np.asarray(seed)), axis=2)
    distance[~valid] = np.inf
    columns = [BRANCHES.index(b) for b in branches]
    sub = distance[:, columns]
    i, j = np.unravel_index(np.argmin(sub), sub.shape)
    return sub[i, j], phis[i], BRANCHES[columns[j]]


@pytest.mark.parametrize("target, degrees, paper_pinv", [(P1, 90.99, 91.01), (P2, 139.42, 182.95)])
def test_least_norm_of_the_paper_points(target, degrees, paper_pinv):
    found = min_norm(target, PAPER_LINKS)
    best, phi, branch = brute_force(target, np.zeros(4), PAPER_LINKS)
    assert found.distance <= best + 1e-12
    assert found.distance == pytest.approx(best, abs=1e-7)
    assert found.branch == branch and abs(wrapped(found.pitch - phi)) < 1e-3
    assert np.linalg.norm(np.degrees(found.q)) == pytest.approx(degrees, abs=0.005)
    np.testing.assert_allclose(fk_position(found.q, PAPER_LINKS), target, atol=1e-12)
    assert found.distance == pytest.approx(np.linalg.norm(found.q), abs=1e-15)
    assert identify(found.q, PAPER_LINKS)[0] == found.branch
    # the paper's Table 2 "least norm" pinv answers are not the least norm: 91.01 and 182.95 deg
    assert np.linalg.norm(np.degrees(found.q)) < paper_pinv - 0.01


LINK_SETS = [PAPER_LINKS, LinkLengths(0.3, 0.7, 0.45, 0.2), LinkLengths(1.0, 2.0, 0.5, 0.4)]


@pytest.mark.parametrize("links", LINK_SETS)
def test_closest_matches_brute_force(links):
    rng = np.random.default_rng(4)
    for target, seed in zip(sample_reachable(6, links, rng=rng), rng.uniform(-4, 4, (6, 4)), strict=True):
        found = closest(target, seed, links)
        best, _, _ = brute_force(target, seed, links, n=40_001)
        assert found.distance <= best + 1e-12
        assert found.distance == pytest.approx(best, abs=1e-5)
        assert found.distance == pytest.approx(np.linalg.norm(wrapped(found.q - seed)), abs=1e-12)
        np.testing.assert_allclose(fk_position(found.q, links), target, atol=1e-12 * links.reach)
        branch = BRANCHES[2]
        only = closest(target, seed, links, branch=branch)
        assert only.branch == branch and only.distance >= found.distance - 1e-15
        best_b, _, _ = brute_force(target, seed, links, branches=[branch], n=40_001)
        assert only.distance <= best_b + 1e-12 and only.distance == pytest.approx(best_b, abs=1e-5)


def test_a_family_member_is_its_own_closest():
    rng = np.random.default_rng(8)
    for q in rng.uniform(-3, 3, (20, 4)):
        target = fk_position(q, PAPER_LINKS)
        found = closest(target, q, PAPER_LINKS)
        assert found.distance < 1e-9
        np.testing.assert_allclose(wrapped(found.q - q), 0.0, atol=1e-9)
        branch, pitch = identify(q, PAPER_LINKS)
        assert found.branch == branch and abs(wrapped(found.pitch - pitch)) < 1e-9


def test_optimum_at_a_window_end():
    # on the outer boundary the family is a single configuration
    target = np.array([0.0, 0.0, 2.0]) + 2.5 * np.array([0.6, 0.0, 0.8])
    found = closest(target, [1.0, 1.0, 1.0, 1.0], PAPER_LINKS)
    np.testing.assert_allclose(found.q, [0.0, math.atan2(0.8, 0.6), 0.0, 0.0], atol=1e-6)
    # a seed beyond a window end: the optimum sits at the end (elbows coincide)
    target = np.array([1.2, 0.4, 2.7])
    lo, hi = pitch_windows(target, PAPER_LINKS, shoulder="front")[0]
    end = solve_at_pitch(target, hi, PAPER_LINKS, branch=BRANCHES[0])
    seed = end + [0.0, 0.6, 0.0, 0.0]
    found = closest(target, seed, PAPER_LINKS, branch=BRANCHES[0])
    best, _, _ = brute_force(target, seed, PAPER_LINKS, branches=[BRANCHES[0]])
    assert found.distance <= best + 1e-12 and found.distance == pytest.approx(best, abs=1e-7)


def test_on_axis_uses_the_seed_q1():
    found = closest([0.0, 0.0, 3.0], [0.8, 0.1, 0.2, 0.3], PAPER_LINKS)
    assert found.q[0] == pytest.approx(0.8)
    np.testing.assert_allclose(fk_position(found.q, PAPER_LINKS), [0.0, 0.0, 3.0], atol=1e-13)
    assert min_norm([0.0, 0.0, 3.0], PAPER_LINKS).q[0] == 0.0


def test_batch_equals_single():
    links = LinkLengths(0.3, 0.7, 0.45, 0.2)
    rng = np.random.default_rng(9)
    targets = np.vstack([sample_reachable(40, links, rng=rng), [[5.0, 0.0, 0.0]]])
    seeds = rng.uniform(-3, 3, (len(targets), 4))
    batch = closest_batch(targets, seeds, links)
    norms = min_norm_batch(targets, links)
    assert not batch.ok[-1] and np.isnan(batch.q[-1]).all() and batch.branch[-1] == -1
    for i, target in enumerate(targets[:-1]):
        single = closest(target, seeds[i], links)
        assert batch.ok[i] and BRANCHES[batch.branch[i]] == single.branch
        np.testing.assert_allclose(wrapped(batch.q[i] - single.q), 0.0, atol=1e-12)
        assert batch.distance[i] == pytest.approx(single.distance, abs=1e-13)
        least = min_norm(target, links)
        assert norms.distance[i] == pytest.approx(least.distance, abs=1e-13)
        np.testing.assert_allclose(fk_position(norms.q[i], links), target, atol=1e-12)


def test_bad_input():
    with pytest.raises(Unreachable):
        min_norm([3.0, 0.0, 2.0], PAPER_LINKS)
    with pytest.raises(InvalidInput):
        closest(P1, [0.0, 0.0, 0.0], PAPER_LINKS)
    with pytest.raises(InvalidInput):
        closest(P1, np.zeros(4), PAPER_LINKS, branch="front")
    with pytest.raises(InvalidInput):
        closest_batch(np.zeros((2, 3)), np.zeros((3, 4)), PAPER_LINKS)
    assert closest(P1, np.zeros(4), PAPER_LINKS, branch=Branch("front", "up")).branch == Branch("front", "up")


AGREEMENT_LINKS = LINK_SETS + [LinkLengths(0.5, 1.0, 1.0, 1.5), LinkLengths(1.0, 0.4, 0.4, 0.1)]


@pytest.mark.parametrize("links", AGREEMENT_LINKS)
def test_single_target_path_agrees_with_the_vectorised_search(links):
    # the scalar path (coarse smooth grid + refinement) against the dense vectorised grid
    rng = np.random.default_rng(21)
    targets = sample_reachable(450, links, rng=rng)
    seeds = rng.uniform(-4, 4, (len(targets), 4))
    seeds[::9] = rng.choice([-math.pi, 0.0, math.pi], (len(seeds[::9]), 4))
    batch = closest_batch(targets, seeds, links)
    norms = min_norm_batch(targets, links)
    for i, (target, seed) in enumerate(zip(targets, seeds, strict=True)):
        single = closest(target, seed, links)
        assert abs(single.distance - batch.distance[i]) <= 1e-12
        assert single.distance == pytest.approx(np.linalg.norm(wrapped(single.q - seed)), abs=1e-13)
        np.testing.assert_allclose(fk_position(single.q, links), target, atol=1e-12 * links.reach)
        if BRANCHES[batch.branch[i]] == single.branch:  # else a tie between branches
            np.testing.assert_allclose(wrapped(batch.q[i] - single.q), 0.0, atol=1e-6)
        if i % 5 == 0:
            least = min_norm(target, links)
            assert abs(least.distance - norms.distance[i]) <= 1e-12


def degenerate_targets(links, rng, n):
    """Targets on the base axis, near the outer boundary, near the inner bound and where w2 nearly
    reaches a window bound at phi = psi or psi + pi (coinciding elbows, near-kinks of q3)."""
    lo, hi, a4 = abs(links.a2 - links.a3), links.a2 + links.a3, links.a4
    radii = [links.reach, links.inner_radius, a4 + lo, hi - a4, abs(a4 - lo)]
    out = []
    for i in range(n):
        d = radii[i % len(radii)] + rng.choice([-1.0, 1.0]) * 10.0 ** rng.uniform(-9, -3)
        d = min(max(d, links.inner_radius), links.reach)
        u = rng.standard_normal(3)
        if i % 4 == 0:
            u[:2] = 0.0
        out.append(np.array([0.0, 0.0, links.a1]) + d * u / np.linalg.norm(u))
    return out


@pytest.mark.parametrize("links", AGREEMENT_LINKS)
def test_degenerate_targets_are_not_missed(links):
    rng = np.random.default_rng(5)
    for target in degenerate_targets(links, rng, 10):
        seed = rng.uniform(-4, 4, 4)
        found = closest(target, seed, links)
        best, _, _ = brute_force(target, seed, links, n=20_001)
        batch = closest_batch(target[None, :], seed, links)
        # q ~ sqrt(pitch - window end) and, at w ~ 0, q2 turns in a tiny pitch range: rounding
        # of the pitch (1e-16 rad) moves q by ~1e-8 rad on such targets
        assert found.distance <= best + 1e-7
        assert found.distance <= batch.distance[0] + 1e-7
        np.testing.assert_allclose(fk_position(found.q, links), target, atol=1e-9 * links.reach)
