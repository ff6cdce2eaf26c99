"""The vectorised sin/cos against the platform libm (np.sin / np.cos), in ulp."""

import math

import numpy as np
import pytest

from rrrr_pin.kinematics.fastmath import MAX_ACCURATE, sincos, sincos_into


def _ulps(value, truth):
    """|value - truth| in units of the last place of truth (0 when both are zero)."""
    return np.abs(value - truth) / np.spacing(np.abs(truth))


@pytest.mark.parametrize("limit", [1.0, 10.0, 1e3, 1e5, MAX_ACCURATE])
def test_random_angles_within_two_ulp(limit):
    x = np.random.default_rng(int(limit)).uniform(-limit, limit, 200_000)
    s, c = sincos(x)
    assert _ulps(s, np.sin(x)).max() <= 2.0
    assert _ulps(c, np.cos(x)).max() <= 2.0


def test_edge_values_within_two_ulp():
    quarter = math.pi / 4
    k = np.arange(-640_000, 640_001, 997).astype(float)
    x = np.concatenate([
        [0.0, -0.0, 5e-324, -5e-324, 1e-300, 1e-8, -1e-8, MAX_ACCURATE, -MAX_ACCURATE],
        [quarter, -quarter, np.nextafter(quarter, 0), np.nextafter(quarter, 1), 3 * quarter, -3 * quarter],
        k * (math.pi / 2),  # the zeros of sin and cos, where ulps are tiny
        np.nextafter(k * (math.pi / 2), np.inf),
        k * (math.pi / 2) + quarter,  # quadrant boundaries
        [math.pi, -math.pi, 2 * math.pi, 1.5 * math.pi],
    ])
    s, c = sincos(x)
    assert _ulps(s, np.sin(x)).max() <= 2.0
    assert _ulps(c, np.cos(x)).max() <= 2.0
    # The quadrants come out right (signs and the sin/cos swap), e.g. at 3 pi / 4 and -pi.
    assert np.array_equal(np.sign(s), np.sign(np.sin(x)))
    assert np.array_equal(np.sign(c), np.sign(np.cos(x)))


def test_shapes_scalars_and_non_finite():
    x = np.linspace(-7.0, 7.0, 24).reshape(2, 3, 4)
    s, c = sincos(x)
    assert s.shape == c.shape == (2, 3, 4)
    assert np.allclose(s, np.sin(x), rtol=0, atol=2e-16) and np.allclose(c, np.cos(x), rtol=0, atol=2e-16)
    s0, c0 = sincos(1.0)
    assert s0.shape == c0.shape == ()
    assert abs(float(s0) - math.sin(1.0)) <= 2e-16 and abs(float(c0) - math.cos(1.0)) <= 2e-16
    s, c = sincos([math.nan, math.inf, -math.inf])
    assert np.isnan(s).all() and np.isnan(c).all()


def test_into_buffers_and_the_two_part_reduction():
    x = np.random.default_rng(3).uniform(-5e5, 5e5, 50_000)
    s, c, scratch = np.empty_like(x), np.empty_like(x), np.empty((4, x.size))
    sincos_into(x, s, c, scratch)
    assert _ulps(s, np.sin(x)).max() <= 2.0 and _ulps(c, np.cos(x)).max() <= 2.0
    sincos_into(x, s, c, scratch, precise=False)  # absolute error ~2e-21 |x| more
    bound = 3e-21 * np.abs(x) + 2.5e-16
    assert np.all(np.abs(s - np.sin(x)) <= bound) and np.all(np.abs(c - np.cos(x)) <= bound)
