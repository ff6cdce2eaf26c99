"""closest_batch / min_norm_batch (the closed form's search, vectorised) against brute force.

Truth: a dense scan of the pitch over every branch plus every window end (the family is
one-dimensional, so that scan is an exhaustive search of it), and the closed-form FK.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rrrr_pin.ik.family import BRANCHES, closest_batch, min_norm_batch, pitch_windows, solve_at_pitch_batch
from rrrr_pin.kinematics.dh import PAPER_LINKS, LinkLengths
from rrrr_pin.kinematics.planar import ArmGeometry, geometry_of
from rrrr_pin.kinematics.workspace import sample_reachable

ARMS = [
    geometry_of(PAPER_LINKS),
    geometry_of(LinkLengths(0.3, 0.7, 0.45, 0.2)),
    geometry_of(LinkLengths(1.0, 2.0, 0.5, 0.4)),
    geometry_of(LinkLengths(0.5, 1.0, 1.0, 1.5)),
    ArmGeometry(0.7, 0.9, 0.4, r0=0.1, h0=0.3, lateral=0.05, signs=(1.0, -1.0, 1.0, 1.0),
                offsets=(0.1, 0.2, 0.0, -0.3)),
]
IDS = ["paper", "short-a4", "long-a2", "long-a4", "lateral-flipped"]


def wrapped(a):
    return np.angle(np.exp(1j * np.asarray(a)))


def exhaustive(target, seed, arm, branches=range(4), n=20_001):
    """Least ||wrap(q - seed)|| [rad] over a pitch grid plus every window end, on the given branches.

    ``arm`` must be an ArmGeometry (its FK filters the members).
    """
    phis = [np.linspace(-math.pi, math.pi, n)]
    for shoulder in ("front", "back"):
        phis.append(np.ravel(pitch_windows(target, arm, shoulder=shoulder)))
    phis = np.concatenate(phis)
    q, valid = solve_at_pitch_batch(np.tile(target, (len(phis), 1)), phis, arm, seeds=seed)
    distance = np.linalg.norm(wrapped(q - np.asarray(seed)), axis=2)
    # members just outside a window (the kernel's rounding slack, FK off by ~1e-12 m) are not the family's
    miss = np.linalg.norm(arm.fk(np.where(valid[..., None], q, 0.0)) - target, axis=2)
    distance[~valid | (miss > 1e-13 * max(1.0, arm.reach))] = np.inf
    return distance[:, list(branches)].min()


def degenerate(arm, rng, n):
    """Targets where the family is awkward: window ends nearly touching (w2 nearly at a 2R bound at
    phi = psi or psi + pi), the workspace boundaries, and the base axis (q1 free)."""
    lo, hi, a4 = abs(arm.a2 - arm.a3), arm.a2 + arm.a3, arm.a4
    radii = [arm.reach, arm.inner_radius, a4 + lo, hi - a4, abs(a4 - lo)]
    out = []
    for i in range(n):
        d = radii[i % len(radii)] + rng.choice([-1.0, 1.0]) * 10.0 ** rng.uniform(-8, -3)
        d = min(max(d, arm.inner_radius), arm.reach)
        angle = rng.uniform(-math.pi, math.pi)
        X, Z = d * math.cos(angle), d * math.sin(angle)
        yaw = 0.0 if i % 4 == 0 else rng.uniform(-math.pi, math.pi)
        r = X + arm.r0
        out.append([math.cos(yaw) * r - math.sin(yaw) * arm.lateral, math.sin(yaw) * r + math.cos(yaw) * arm.lateral,
                    Z + arm.h0])
    return np.array(out)


def _fk_error(arm, q, targets):
    return np.linalg.norm(arm.fk(q) - targets, axis=1)


@pytest.mark.parametrize("arm", ARMS, ids=IDS)
def test_min_norm_batch_is_the_least_norm_of_a_pitch_scan(arm):
    rng = np.random.default_rng(1)
    targets = np.vstack([sample_reachable(12, arm, rng=rng), degenerate(arm, rng, 8)])
    found = min_norm_batch(targets, arm)
    assert found.ok.all()
    assert _fk_error(arm, found.q, targets).max() <= 1e-10 * max(1.0, arm.reach)
    np.testing.assert_allclose(found.distance, np.linalg.norm(found.q, axis=1), atol=1e-13)
    for i, target in enumerate(targets):
        best = exhaustive(target, np.zeros(4), arm)
        # at a window end q ~ sqrt(pitch - end): the pitch's rounding moves q by ~1e-8 rad on degenerate targets
        assert found.distance[i] <= best + (1e-12 if i < 12 else 1e-7)
        if i < 12:  # near a kink of q3 the pitch grid can miss the narrow optimum (found < best there)
            assert found.distance[i] == pytest.approx(best, abs=1e-5)


@pytest.mark.parametrize("arm", ARMS, ids=IDS)
def test_closest_batch_is_the_exhaustive_nearest_member(arm):
    rng = np.random.default_rng(2)
    targets = np.vstack([sample_reachable(12, arm, rng=rng), degenerate(arm, rng, 8)])
    seeds = rng.uniform(-4.0, 4.0, (len(targets), 4))
    seeds[::5] = rng.choice([-math.pi, 0.0, math.pi], (len(seeds[::5]), 4))
    found = closest_batch(targets, seeds, arm)
    assert found.ok.all()
    assert _fk_error(arm, found.q, targets).max() <= 1e-10 * max(1.0, arm.reach)
    np.testing.assert_allclose(found.distance, np.linalg.norm(wrapped(found.q - seeds), axis=1), atol=1e-12)
    for i, target in enumerate(targets):
        best = exhaustive(target, seeds[i], arm)
        # at a window end q ~ sqrt(pitch - end): the pitch's rounding moves q by ~1e-8 rad on degenerate targets
        assert found.distance[i] <= best + (1e-12 if i < 12 else 1e-7)
        if i < 12:  # near a kink of q3 the pitch grid can miss the narrow optimum (found < best there)
            assert found.distance[i] == pytest.approx(best, abs=1e-5)
    only = closest_batch(targets, seeds, arm, branch=BRANCHES[3])
    for i, target in enumerate(targets[:6]):
        if only.ok[i]:
            assert only.branch[i] == 3
            best = exhaustive(target, seeds[i], arm, branches=[3])
            # an optimum at a window end: members a rounding past the end (the kernel's slack) are the scan's too
            assert only.distance[i] <= best + 1e-7 and only.distance[i] == pytest.approx(best, abs=1e-5)


def test_a_member_is_its_own_closest_and_a_seed_past_a_window_end_lands_on_it():
    arm = ARMS[0]
    rng = np.random.default_rng(3)
    q = rng.uniform(-3.0, 3.0, (200, 4))
    found = closest_batch(arm.fk(q), q, arm)
    assert found.distance.max() < 1e-9
    np.testing.assert_allclose(wrapped(found.q - q), 0.0, atol=1e-9)
    # the seed is the outer window end's configuration pushed further: the optimum is that end
    target = np.array([1.2, 0.4, 2.7])
    hi = pitch_windows(target, arm, shoulder="front")[0][1]
    end, _ = solve_at_pitch_batch(target[None, :], hi, arm)
    seed = end[0, 0] + [0.0, 0.6, 0.0, 0.0]
    found = closest_batch(target[None, :], seed, arm, branch=BRANCHES[0])
    best = exhaustive(target, seed, arm, branches=[0], n=100_001)
    assert found.distance[0] <= best + 1e-12 and found.distance[0] == pytest.approx(best, abs=1e-7)




def test_full_coverage_and_unreachable_rows():
    arm = ARMS[1]
    rng = np.random.default_rng(5)
    targets = np.vstack([sample_reachable(3000, arm, rng=rng), [[9.0, 0.0, 0.0]]])
    found = min_norm_batch(targets, arm)
    assert found.ok[:-1].all() and not found.ok[-1]
    assert np.isnan(found.q[-1]).all() and found.branch[-1] == -1
    assert _fk_error(arm, found.q[:-1], targets[:-1]).max() <= 1e-10
    assert np.all(np.abs(found.q[:-1]) <= math.pi)
