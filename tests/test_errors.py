"""errors: one base class, and messages that carry and name the bad values."""

import pytest

from rrrr_pin import errors


def test_every_error_derives_from_the_base():
    for name in errors.__all__:
        assert issubclass(getattr(errors, name), errors.RrrrPinError)


def test_unreachable_carries_and_names_its_numbers():
    exc = errors.Unreachable((3.0, 0.0, 2.0), 3.0, 0.0, 2.5)
    assert (exc.distance, exc.r_min, exc.r_max) == (3.0, 0.0, 2.5)
    assert "beyond the outer radius" in str(exc) and "[0, 2.5]" in str(exc)
    inner = errors.Unreachable((0.0, 0.0, 0.31), 0.01, 0.05, 1.35)
    assert "inside the inner hole" in str(inner)


def test_invalid_input_names_what_and_value():
    exc = errors.InvalidInput("target", [1, "x", 2], "is not numeric")
    assert str(exc) == "target [1, 'x', 2] is not numeric" and isinstance(exc, ValueError)


def test_unknown_frame_lists_some_frames_and_is_not_quoted_twice():
    exc = errors.UnknownFrame("tool", [f"f{i}" for i in range(20)])
    assert str(exc).startswith("unknown frame 'tool'") and "f11" in str(exc) and "f12" not in str(exc)


def test_invalid_urdf_names_the_source():
    assert str(errors.InvalidURDF("arm.urdf", "has no frame named 'endpoint'")).startswith("URDF arm.urdf:")


@pytest.mark.parametrize("cls", [errors.NoSolution, errors.NotConverged, errors.ViewerError])
def test_message_only_errors(cls):
    assert str(cls("something precise")) == "something precise" and isinstance(cls("x"), errors.RrrrPinError)


def test_errors_carry_their_data():
    exc = errors.NoSolution("no member", target=(1, 2, 3), pitch=0.5)
    assert exc.target == (1.0, 2.0, 3.0) and exc.pitch == 0.5
    result = object()
    assert errors.NotConverged("cap", result=result).result is result
    outside = errors.OutsideArmClass("parallel pitch axes", "joint 3's axis is 0.31 rad from joint 2's")
    assert outside.test == "parallel pitch axes" and "0.31 rad" in str(outside) and str(outside).startswith(
        "not a base-yaw + three-parallel-pitch arm (parallel pitch axes)")


def test_a_huge_value_is_shortened_in_the_message():
    import numpy as np

    exc = errors.InvalidInput("targets", np.full((100, 3), np.nan), "has NaN or infinite entries")
    assert len(str(exc)) < 200 and " ... " in str(exc) and str(exc).endswith("has NaN or infinite entries")
