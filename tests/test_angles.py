"""One wrapping convention, (-pi, pi], in both the scalar and the array form."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from rrrr_pin.angles import TAU, difference, difference_array, distance, reduce_in_place, wrap, wrap_array

angles = st.floats(-1e4, 1e4)
principal = st.floats(-math.pi, math.pi).map(lambda a: math.pi if a == -math.pi else a)


@given(angles)
def test_wrap_is_in_the_half_open_range_and_keeps_the_angle(a):
    w = wrap(a)
    assert -math.pi < w <= math.pi
    assert math.isclose(math.cos(w), math.cos(a), abs_tol=1e-12) and math.isclose(math.sin(w), math.sin(a),
                                                                                   abs_tol=1e-12)
    assert math.isclose(wrap_array(np.array([a]))[0], w, abs_tol=4e-15)


def test_minus_pi_is_pi():
    assert wrap(-math.pi) == math.pi
    assert wrap_array(np.array([-math.pi, math.pi]))[0] == math.pi
    assert difference(-math.pi, 0.0) == math.pi


@given(principal, principal)
def test_difference_is_the_wrapped_difference(a, b):
    d = difference(a, b)
    assert -math.pi < d <= math.pi
    assert math.isclose(d, wrap(a - b), abs_tol=1e-12) or math.isclose(abs(d), math.pi, abs_tol=1e-12)
    assert difference_array(np.array([a]), np.array([b]))[0] == d


@given(st.lists(angles, min_size=1, max_size=50))
def test_reduce_in_place_is_the_wrap_up_to_the_end_at_pi(values):
    a = np.array(values, dtype=float)
    out = reduce_in_place(a.copy())
    assert np.all(np.abs(out) <= math.pi)
    turns = (a - out) / TAU  # a whole number of turns removed
    assert np.allclose(turns, np.round(turns), atol=1e-9)
    gap, tol = np.abs(out - wrap_array(a)), 1e-14 * (1.0 + np.abs(a))  # rounding of the removed turns
    assert np.all((gap <= tol) | (np.abs(gap - TAU) <= tol))  # only -pi vs pi may differ


@given(angles, angles)
def test_distance_is_the_absolute_wrapped_difference(a, b):
    d = distance(a, b)
    assert 0.0 <= d <= math.pi
    assert math.isclose(d, abs(wrap(a - b)), abs_tol=1e-12)
