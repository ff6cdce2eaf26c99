"""rrrr-pin fk: Pinocchio's FK against the paper's eq. 1 (typed in independently) and on a real arm."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from arms import LATERAL_ARM

from rrrr_pin.cli import main


def eq1(q_deg, a=(2.0, 1.0, 1.0, 0.5)):
    """The paper's eq. 1, typed in from the paper."""
    t1, t2, t3, t4 = (math.radians(v) for v in q_deg)
    r = a[1] * math.cos(t2) + a[2] * math.cos(t2 + t3) + a[3] * math.cos(t2 + t3 + t4)
    z = a[0] + a[1] * math.sin(t2) + a[2] * math.sin(t2 + t3) + a[3] * math.sin(t2 + t3 + t4)
    return np.array([math.cos(t1) * r, math.sin(t1) * r, z])


@pytest.mark.parametrize("q", [(0, 0, 0, 0), (10, 20, -30, 40), (-164.5, 31.1, -64.4, -36.0), (90, 90, 90, 90)])
def test_fk_is_eq_1(capsys, q):
    assert main(["fk", *map(str, q), "--json"]) == 0
    obj = json.loads(capsys.readouterr().out)
    np.testing.assert_allclose(obj["position"], eq1(q), atol=1e-12)
    np.testing.assert_allclose(obj["eq1_position"], eq1(q), atol=1e-12)
    assert obj["eq1_difference"] < 1e-12 and obj["joint_names"] == ["j1", "j2", "j3", "j4"]
    assert [j["name"] for j in obj["joints"]] == ["j1", "j2", "j3", "j4"]


def test_fk_of_a_real_arm_and_a_wrong_count(capsys):
    assert main(["fk", "10", "20", "-30", "40", "0", "--urdf", str(LATERAL_ARM), "--frame", "tool"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("tool [m]") and "wrist_roll" in out and "eq. 1" not in out
    assert main(["fk", "10", "20", "-30"]) == 2
    assert "must have 4 values" in capsys.readouterr().err
