"""Every reachable target is solved, on both workspace shells too, for any valid links (ratios up to 1e4).

Hypothesis properties (the ``default`` profile of tests/conftest.py: 60 examples; CI: 2000).
A target is "solved" when the result converged, its Pinocchio residual is within the
tolerance rule (:func:`rrrr_pin.ik.newton.default_tol`, relative to the arm), and its joints
are the closed-form family member: ``validated``, or, on a shell where the residual no longer
resolves the joints (a fold), within the fold's floating-point bound
``10 sqrt(2 (|e| + 1e-15 R) / a_min)`` of it (the validator's own singular allowance uses R
for a_min and is too tight for short links: see the report).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import rrrr_pin
from rrrr_pin.ik.tolerance import default_tol
from rrrr_pin.kinematics.dh import LinkLengths, fk_position

METHODS = ("newton", "closest", "min-norm")


@lru_cache(maxsize=256)
def _arm(links: tuple[float, float, float, float]):
    return rrrr_pin.load(links=list(links))


def _length():
    # a link length within four decades of 1 (ratios up to 1e4 between links)
    return st.floats(min_value=-4.0, max_value=0.0).map(lambda e: float(f"{10.0 ** e:.6g}"))


links_st = st.tuples(st.floats(0.05, 2.0).map(lambda v: float(f"{v:.4g}")), _length(), _length(), _length())
direction_st = st.tuples(*[st.floats(-1.0, 1.0)] * 3).filter(lambda d: math.hypot(*d) > 1e-3)
where_st = st.sampled_from(["outer", "inner", "inside", "outer-1e-10", "inner+1e-10"])


def _target(links, direction, where, frac):
    a1, a2, a3, a4 = links
    reach = a2 + a3 + a4
    r_in = max(0.0, 2.0 * max(a2, a3, a4) - reach)
    radius = {
        "outer": reach,
        "inner": r_in,
        "inside": r_in + frac * (reach - r_in),
        "outer-1e-10": reach * (1.0 - 1e-10),
        "inner+1e-10": r_in + 1e-10 * reach,
    }[where]
    d = np.array(direction) / math.hypot(*direction)
    return np.array([0.0, 0.0, a1]) + radius * d


def _check_solved(result, links):
    a1, a2, a3, a4 = links
    reach = a2 + a3 + a4
    size = a1 + reach
    assert result.converged, (result.status, result.residual)
    assert result.residual <= 2.0 * default_tol(size) + 1e-14 * size, result.residual
    v = result.validation
    if not v.ok:
        bound = 1e-9 + 10.0 * math.sqrt(2.0 * (v.position_error + 1e-15 * reach) / min(a2, a3, a4))
        assert v.singular and v.joint_difference <= bound, v


@settings()
@given(links=links_st, direction=direction_st, where=where_st, frac=st.floats(0.0, 1.0),
       method=st.sampled_from(METHODS))
def test_every_reachable_target_is_solved(links, direction, where, frac, method):
    arm = _arm(links)
    target = _target(links, direction, where, frac)
    result = rrrr_pin.solve(arm, target, method=method)
    _check_solved(result, links)


@settings(max_examples=20)
@given(links=links_st, direction=direction_st, where=st.sampled_from(["outer", "inner"]))
def test_newton_on_the_shells_from_any_seed(links, direction, where):
    arm = _arm(links)
    target = _target(links, direction, where, 0.0)
    for seed in (np.zeros(4), np.array([3.0, -2.0, 2.5, -1.0])):
        _check_solved(rrrr_pin.solve(arm, target, guess=seed), links)


def test_the_reviewed_arms_on_their_shells():
    cases = [((1.0, 1.0, 1.0, 0.01), "outer"), ((1.0, 1.0, 1.0, 1e-4), "outer-1e-10"),
             ((0.001, 1.0, 0.001, 0.001), "outer-1e-10"), ((0.001, 1.0, 0.001, 0.001), "inner")]
    rng = np.random.default_rng(0)
    for links, where in cases:
        arm = _arm(links)
        for _ in range(10):
            target = _target(links, tuple(rng.standard_normal(3)), where, 0.0)
            result = rrrr_pin.solve(arm, target)
            _check_solved(result, links)


def test_a_restart_that_reaches_the_fold_is_polished_too():
    """Found by the property above: the inner shell of a folded wrist (a2 - a3 - a4), from q = 0.

    The first attempt stalls on the stretched arm (its polish cannot help there); two restarts end
    next to the fold (3.6e-8 and 4.5e-10 m, the Jacobian near-singular), where the polish reaches
    the floor: the answer must converge, judged by eq. 1.
    """
    links = (1.0, 1.0, 0.1, 0.001)
    arm = _arm(links)
    target = _target(links, (0.0, 1.0, 0.0), "inner", 0.0)
    result = rrrr_pin.solve(arm, target, guess=np.zeros(4))
    _check_solved(result, links)
    assert np.linalg.norm(fk_position(result.q, LinkLengths(*links)) - target) < 1e-10
