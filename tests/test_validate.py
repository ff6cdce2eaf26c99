"""validate(): an answer is checked against the closed-form family, as tightly as its conditioning allows."""

import math
import sys

import numpy as np
import pytest

from rrrr_pin.ik import family
from rrrr_pin.ik.family import angle_distance, validate
from rrrr_pin.ik.result import Validation
from rrrr_pin.kinematics.dh import PAPER_LINKS, LinkLengths, fk_position
from rrrr_pin.kinematics.planar import BRANCHES, ArmGeometry
from rrrr_pin.kinematics.workspace import sample_reachable


def test_exact_family_members_are_valid_on_every_branch():
    rng = np.random.default_rng(3)
    for target in sample_reachable(200, PAPER_LINKS, rng=rng):
        for branch, q in family.solutions_at_pitch(target, rng.uniform(-math.pi, math.pi), PAPER_LINKS).items():
            verdict = validate(q, target, PAPER_LINKS)
            assert verdict.ok and verdict.branch == branch, verdict
            assert verdict.joint_difference < 1e-9


def test_an_answer_for_another_target_is_rejected():
    q = np.array([0.3, 0.4, -0.9, 0.7])
    target = fk_position(q, PAPER_LINKS)
    for shift in (1e-6, 1e-3):
        verdict = validate(q + np.array([0.0, shift, 0.0, 0.0]), target, PAPER_LINKS)
        assert not verdict.ok
        assert verdict.position_error > 0.5 * shift  # the endpoint moved by about |J| shift


def test_a_residual_within_tolerance_is_corrected_to_first_order():
    q = np.array([-0.5, 0.8, -1.1, 0.4])
    target = fk_position(q, PAPER_LINKS)
    nudged = q + 2e-11 * np.array([1.0, -1.0, 1.0, 1.0])  # an answer missing by ~1e-10 m
    verdict = validate(nudged, target, PAPER_LINKS)
    assert verdict.ok and verdict.correction > 0 and not verdict.singular


@pytest.mark.parametrize(
    "q",
    [np.array([0.2, 0.7, 0.0, 0.3]), np.array([0.2, 0.7, math.pi, 0.3]), np.array([0.0, 0.9, 0.0, 0.0])],
    ids=["straight-elbow", "folded-elbow", "stretched-arm"],
)
def test_singular_configurations_are_valid_and_say_so(q):
    # a2 != a3: with a2 = a3 a folded elbow puts the wrist on the shoulder, where q2 is free
    # (a 2-D piece of the solution set that the pitch family does not parametrise).
    links = LinkLengths(1.0, 1.2, 0.8, 0.6)
    target = fk_position(q, links)
    verdict = validate(q, target, links)
    assert verdict.ok, verdict
    if verdict.singular:
        assert verdict.joint_tolerance > 1e-9  # the sqrt(residual) bound, not 1e-9


def test_near_the_base_axis_q1_is_held_only_to_what_the_residual_fixes():
    q = np.array([0.0, 1.2, -0.5, 0.2])
    # A target 1e-12 m off the axis reached with a 1e-11 m residual: q1 is not determined.
    base = fk_position(q, PAPER_LINKS)
    r = math.hypot(base[0], base[1])
    assert r > 0.1  # q is off-axis; build an on-axis case by choosing the pitch instead:
    on_axis = np.array([0.0, 0.0, 3.0])
    member = family.closest(on_axis, np.array([0.7, 0.0, 0.0, 0.0]), PAPER_LINKS)
    for q1 in (0.7, -2.0, 3.0):  # any q1 reaches an on-axis target
        turned = member.q.copy()
        turned[0] = q1
        assert validate(turned, on_axis, PAPER_LINKS).ok


def test_angle_distance_wraps():
    assert angle_distance([math.pi - 0.1], [-math.pi + 0.1])[0] == pytest.approx(-0.2)
    assert angle_distance([0.0], [2 * math.pi])[0] == pytest.approx(0.0, abs=1e-15)


def test_wrist_on_the_shoulder_leaves_q2_free():
    # a2 = a3 and the elbow folded: the wrist is on the shoulder, any q2 (with q4 = pitch - q2 - q3) reaches.
    pitch = 0.4
    for q2 in (-1.2, 0.3, 2.0):
        q = np.array([0.0, q2, -math.pi, pitch - q2 + math.pi])
        target = fk_position(q, PAPER_LINKS)
        assert np.allclose(target, [0.5 * math.cos(pitch), 0.0, 2.0 + 0.5 * math.sin(pitch)])
        verdict = validate(q, target, PAPER_LINKS)
        assert verdict.ok, verdict
    assert not validate(np.array([0.0, 0.3, -math.pi, 0.0]), target, PAPER_LINKS).ok  # wrong pitch


@pytest.mark.parametrize("q", [np.array([0.0, math.nan, 0.0, 0.0]), np.zeros((2, 4)), "abcd"])
def test_bad_q_is_invalid_input(q):
    from rrrr_pin.errors import InvalidInput

    with pytest.raises(InvalidInput):
        validate(q, (1.5, -1.0, 2.5), PAPER_LINKS)


@pytest.mark.parametrize("arm", [PAPER_LINKS, LinkLengths(0.3, 0.7, 0.45, 0.2),
                                 ArmGeometry(0.3, 0.25, 0.1, r0=0.03, h0=0.1, lateral=0.04,
                                             signs=(-1.0, 1.0, -1.0, 1.0), offsets=(0.2, -1.3, 0.4, 0.1))],
                         ids=["paper", "small", "general"])
def test_the_fast_certificate_gives_the_full_checks_verdict(arm, monkeypatch):
    """The plain-float path of validate() certifies exactly what the numpy path does (it falls back otherwise)."""
    module = sys.modules["rrrr_pin.ik.family.validate"]
    geometry = family.arm_of(arm)
    rng = np.random.default_rng(4)
    cases = []
    for _ in range(300):
        q = rng.uniform(-math.pi, math.pi, 4)
        target = geometry.fk(q) + rng.normal(0, 3e-11, 3)
        cases.append((q + rng.normal(0, 1e-11, 4), target))
    fast = [module.validate(q, t, arm) for q, t in cases]
    monkeypatch.setattr(module, "_certify", lambda *args: None)
    full = [module.validate(q, t, arm) for q, t in cases]
    assert sum(f.ok for f in fast) >= 250
    for f, g in zip(fast, full, strict=True):
        assert (f.ok, f.branch, f.singular) == (g.ok, g.branch, g.singular)
        assert abs(f.pitch - g.pitch) < 1e-12 and abs(f.correction - g.correction) < 1e-12
        np.testing.assert_allclose(f.q_closed_form, g.q_closed_form, atol=1e-9)


def test_an_answer_turned_by_pi_just_off_the_base_axis_is_validated():
    """Found by the CI profile: a target 5e-13 m off the axis, reached with q1 = -pi/2 (the back shoulder,
    though its radial coordinate is too small for identify() to tell); the family member is q itself."""
    links = LinkLengths(1.0, 2.0, 1.0, 2.0)
    target = np.array([0.0, 4.999999999999975e-13, 1.000005])
    q = np.array([-1.57079618, -1.38035578, 1.82348055, 1.82347151])
    for _ in range(3):  # Gauss-Newton on eq. 1 to full precision from the rounded q
        q = q + np.linalg.lstsq(family.arm_of(links).jacobian(q), target - fk_position(q, links), rcond=None)[0]
    assert np.linalg.norm(fk_position(q, links) - target) < 1e-15
    verdict = validate(q, target, links)
    assert verdict.ok and verdict.singular and verdict.branch.shoulder == "back", verdict


def test_validate_checked_gives_validates_verdict_on_checked_inputs():
    """The trusted entry point (what solve() calls after its own checks) is validate() without the checks."""
    geometry = family.arm_of(PAPER_LINKS)
    rng = np.random.default_rng(11)
    for _ in range(100):
        q = rng.uniform(-math.pi, math.pi, 4)
        target = fk_position(q, PAPER_LINKS) + rng.normal(0, 2e-11, 3)
        a = validate(q, target, PAPER_LINKS)
        b = family.validate_checked(q, target, geometry)
        assert (a.ok, a.branch, a.pitch, a.joint_difference) == (b.ok, b.branch, b.pitch, b.joint_difference)
        np.testing.assert_array_equal(a.q_closed_form, b.q_closed_form)
        # Independent truth: the family member it names reaches the target (eq. 1).
        assert np.linalg.norm(fk_position(b.q_closed_form, PAPER_LINKS) - target) < 1e-9


def test_the_trusted_constructor_takes_exactly_the_verdicts_fields():
    """Validation.trusted (the certificate's hot path) names every field of Validation, and builds an equal one."""
    code = Validation.trusted.__code__
    assert code.co_varnames[code.co_argcount:code.co_argcount + code.co_kwonlyargcount] == tuple(
        Validation.__dataclass_fields__)
    fields = dict(ok=True, branch=BRANCHES[2], pitch=0.5, q_closed_form=None, joint_difference=1e-12,
                  position_error=2e-12, correction=3e-12, singular=False, joint_tolerance=1e-9)
    assert Validation.trusted(**fields) == Validation(**fields)
    with pytest.raises(TypeError):
        Validation.trusted(**{k: v for k, v in fields.items() if k != "singular"})
