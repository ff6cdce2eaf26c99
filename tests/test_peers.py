"""peers: the benchmark's adapters solve the same problem (judged by our own FK)."""

import importlib.util

import numpy as np
import pytest

from rrrr_pin.bench.peers import available_peers, ikpy_solver, rtb_ik_lm
from rrrr_pin.kinematics.dh import PAPER_LINKS, fk_position
from rrrr_pin.robot.urdf import DEFAULT_URDF


def test_ikpy_adapter_reaches_targets():
    peer = ikpy_solver(DEFAULT_URDF)
    rng = np.random.default_rng(1)
    hits = 0
    for q_true in rng.uniform(-2.0, 2.0, (10, 4)):
        target = fk_position(q_true, PAPER_LINKS)
        q = peer.solve(target, q_true + 0.05)  # a near seed: ikpy is a local solver
        assert q.shape == (4,)
        hits += np.linalg.norm(fk_position(q, PAPER_LINKS) - target) < 1e-6
    assert hits >= 9


@pytest.mark.skipif(importlib.util.find_spec("roboticstoolbox") is None,
                    reason="roboticstoolbox-python is the optional 'bench' extra")
def test_rtb_adapter_reaches_targets():
    peer = rtb_ik_lm(DEFAULT_URDF, tol=5e-21, name="tight")
    target = np.array([1.5, -1.0, 2.5])
    q = peer.solve(target, np.zeros(4))
    assert peer.name == "tight" and np.linalg.norm(fk_position(q, PAPER_LINKS) - target) < 1e-9


def test_available_peers_names():
    names = [p.name for p in available_peers(DEFAULT_URDF)]
    assert "ikpy" in names
    if importlib.util.find_spec("roboticstoolbox") is not None:
        assert {"rtb-ik_LM", "rtb-ik_LM@1e-10"} <= set(names)
