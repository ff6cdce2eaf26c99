"""rrrr_pin.geometric: InvKin_Geometric.m against the paper's Table 3 and the closed-form family."""

from __future__ import annotations

import numpy as np
import pytest

from rrrr_pin.errors import NoSolution, Unreachable
from rrrr_pin.ik.family import BRANCHES, solve_at_pitch
from rrrr_pin.kinematics.dh import PAPER_LINKS, LinkLengths, fk_position
from rrrr_pin.kinematics.workspace import reachable_mask, sample_reachable
from rrrr_pin.paper.geometric import coverage, paper_geometric, paper_solvable, unsolvable_example

# Table 3 (Test 4's q4 printed there as -63.3287 is a typo: its Output block says 63.3287)
TABLE_3 = [
    ([1.5, -1.0, 2.5], [-33.6901, 66.7526, -91.5121, 24.7594], 120.74),
    ([-1.8, 0.5, 1.5], [164.4759, 23.1785, -86.5072, 63.3287], 197.70),
]


@pytest.mark.parametrize("target, degrees, norm", TABLE_3)
def test_table_3(target, degrees, norm):
    q = paper_geometric(target, PAPER_LINKS)
    np.testing.assert_array_equal(np.round(np.degrees(q), 4), degrees)
    assert round(float(np.linalg.norm(np.degrees(q))), 2) == norm
    np.testing.assert_allclose(fk_position(q, PAPER_LINKS), target, atol=1e-12)
    assert q[1] + q[2] + q[3] == pytest.approx(0.0, abs=1e-15)  # last link horizontal


@pytest.mark.parametrize("links", [PAPER_LINKS, LinkLengths(0.3, 0.7, 0.45, 0.2)])
def test_equals_the_family_front_up_branch_at_pitch_zero(links):
    rng = np.random.default_rng(6)
    solved = 0
    for target in sample_reachable(300, links, rng=rng):
        try:
            q = paper_geometric(target, links)
        except NoSolution:
            with pytest.raises(NoSolution):
                solve_at_pitch(target, 0.0, links, branch=BRANCHES[0])
            continue
        solved += 1
        family = solve_at_pitch(target, 0.0, links, branch=BRANCHES[0])
        np.testing.assert_allclose(np.angle(np.exp(1j * (q - family))), 0.0, atol=1e-9)
        np.testing.assert_allclose(fk_position(q, links), target, atol=1e-12 * links.reach)
    assert solved > 100


def test_unsolvable_and_unreachable_targets_raise():
    for links in (PAPER_LINKS, LinkLengths(0.3, 0.7, 0.45, 0.2), LinkLengths(0.5, 0.3, 0.4, 1.0)):
        target = unsolvable_example(links)
        assert reachable_mask(target[None], links)[0] and not paper_solvable(target[None], links)[0]
        with pytest.raises(NoSolution) as info:
            paper_geometric(target, links)
        assert "paper's geometric branch" in str(info.value) and info.value.pitch == 0.0
    with pytest.raises(Unreachable):
        paper_geometric([2.6, 0.0, 2.0], PAPER_LINKS)
    # the MATLAB code only tests the outer sphere; a point in the inner hole is unreachable too
    with pytest.raises(Unreachable):
        paper_geometric([0.0, 0.5, 1.0], LinkLengths(1.0, 2.0, 0.5, 0.4))


def test_vectorised_solvability_matches_the_function():
    rng = np.random.default_rng(12)
    targets = sample_reachable(400, PAPER_LINKS, rng=rng)
    mask = paper_solvable(targets, PAPER_LINKS)
    for target, ok in zip(targets, mask, strict=True):
        try:
            paper_geometric(target, PAPER_LINKS)
            assert ok
        except NoSolution:
            assert not ok


def test_coverage_of_the_paper_arm():
    share = coverage(PAPER_LINKS, n=40_000, rng=np.random.default_rng(0))
    assert share == pytest.approx(0.86, abs=0.01)
    # an independent estimate: rejection sampling in the bounding box, paper branch by hand
    rng = np.random.default_rng(1)
    box = rng.uniform(-2.5, 2.5, (200_000, 3)) + [0.0, 0.0, 2.0]
    inside = box[np.linalg.norm(box - [0.0, 0.0, 2.0], axis=1) <= 2.5]
    h = np.hypot(np.hypot(inside[:, 0], inside[:, 1]) - 0.5, inside[:, 2] - 2.0)
    assert share == pytest.approx(np.mean(h <= 2.0), abs=0.01)
