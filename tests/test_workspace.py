"""rrrr_pin.workspace: the shell about the shoulder, checked against FK of random configurations."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rrrr_pin.errors import InvalidInput, Unreachable
from rrrr_pin.kinematics.dh import PAPER_LINKS, LinkLengths, fk_position
from rrrr_pin.kinematics.workspace import check_reachable, reachable_mask, sample_reachable, shoulder_distance

LINK_SETS = [PAPER_LINKS, LinkLengths(0.3, 0.7, 0.45, 0.2), LinkLengths(1.0, 2.0, 0.5, 0.4)]


def test_shoulder_distance_is_euclidean():
    assert shoulder_distance([3.0, 4.0, 2.0], PAPER_LINKS) == pytest.approx(5.0)
    assert shoulder_distance([0.0, 0.0, 2.0], PAPER_LINKS) == 0.0


@pytest.mark.parametrize("links", LINK_SETS)
def test_fk_of_any_configuration_is_reachable(links):
    q = np.random.default_rng(1).uniform(-math.pi, math.pi, (5000, 4))
    assert reachable_mask(fk_position(q, links), links).all()


def test_inner_radius_of_dominant_upper_arm():
    links = LinkLengths(1.0, 2.0, 0.5, 0.4)  # r_in = 2*2 - 2.9 = 1.1
    # forearm folded back (q3 = pi), last link in line with it: 2 - 0.5 - 0.4 from the shoulder
    on_rim = fk_position([0.3, 0.2, math.pi, 0.0], links)
    assert shoulder_distance(on_rim, links) == pytest.approx(1.1)
    np.testing.assert_allclose(check_reachable(on_rim, links), on_rim)
    with pytest.raises(Unreachable) as info:
        check_reachable([0.0, 0.5, 1.0], links)
    assert info.value.r_min == pytest.approx(1.1) and "inner hole" in str(info.value)
    assert not reachable_mask(np.array([[0.0, 0.5, 1.0], [0.0, 0.0, 1.0]]), links).any()


def test_boundaries_count_as_reachable_and_just_outside_does_not():
    links = PAPER_LINKS
    for direction in ([1.0, 0.0, 0.0], [0.0, 0.6, 0.8], [0.0, 0.0, -1.0]):
        d = np.array(direction)
        on = np.array([0.0, 0.0, 2.0]) + links.reach * d
        np.testing.assert_allclose(check_reachable(on, links), on)
        with pytest.raises(Unreachable) as info:
            check_reachable(np.array([0.0, 0.0, 2.0]) + links.reach * (1 + 1e-9) * d, links)
        assert info.value.r_max == 2.5 and "outer radius" in str(info.value)


def test_bad_targets_raise_invalid_input():
    for bad in ([1.0, 2.0], [1.0, np.nan, 2.0], "abc", [[1.0, 2.0, 3.0]]):
        with pytest.raises(InvalidInput):
            check_reachable(bad, PAPER_LINKS)


@pytest.mark.parametrize("links", LINK_SETS)
def test_samples_fill_the_shell_uniformly(links):
    rng = np.random.default_rng(7)
    points = sample_reachable(40_000, links, rng=rng)
    assert points.shape == (40_000, 3) and reachable_mask(points, links).all()
    d = np.linalg.norm(points - [0.0, 0.0, links.a1], axis=1)
    r_in, reach = links.inner_radius, links.reach
    # the share of volume inside the mid radius, against the shell's volume formula
    mid = 0.5 * (r_in + reach)
    expected = (mid**3 - r_in**3) / (reach**3 - r_in**3)
    assert np.mean(d < mid) == pytest.approx(expected, abs=0.015)
    # directions: each coordinate's mean about the shoulder is ~0
    np.testing.assert_allclose((points - [0.0, 0.0, links.a1]).mean(axis=0) / reach, 0.0, atol=0.01)


def test_sample_count_is_validated():
    with pytest.raises(InvalidInput):
        sample_reachable(-1, PAPER_LINKS, rng=np.random.default_rng(0))
