"""peers: the benchmark's adapters solve the same problem (judged by our own FK)."""

import importlib.util
import warnings

import numpy as np
import pinocchio as pin
import pytest

from rrrr_pin.bench.peers import _kinematics_only, available_peers, ikpy_solver, rtb_ik_lm, rtb_ik_lm_ets
from rrrr_pin.ik.newton import random_configuration
from rrrr_pin.kinematics.dh import PAPER_LINKS, fk_position
from rrrr_pin.robot.erd import load_arm
from rrrr_pin.robot.urdf import DEFAULT_URDF

needs_rtb = pytest.mark.skipif(importlib.util.find_spec("roboticstoolbox") is None,
                               reason="roboticstoolbox-python is the optional 'bench' extra")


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


def test_kinematics_only_drops_geometry_and_keeps_the_chain():
    text = load_arm("ur5").path.read_text()
    assert "package://" in text and "<visual" in text
    stripped = _kinematics_only(text)
    assert "<visual" not in stripped and "<collision" not in stripped and "package://" not in stripped
    model = pin.buildModelFromXML(stripped)
    assert model.nq == 6 and model.existFrame("tool0")


@needs_rtb
def test_rtb_adapter_reaches_targets():
    peer = rtb_ik_lm(DEFAULT_URDF, tol=5e-21, name="tight")
    target = np.array([1.5, -1.0, 2.5])
    q = peer.solve(target, np.zeros(4))
    assert peer.name == "tight" and np.linalg.norm(fk_position(q, PAPER_LINKS) - target) < 1e-9


@needs_rtb
def test_rtb_ets_adapter_reaches_targets_within_1e_10():
    peer = rtb_ik_lm_ets(DEFAULT_URDF, "endpoint")
    assert peer.name == "rtb-ik_LM-ets@1e-10" and "built once" in peer.note
    rng = np.random.default_rng(2)
    for q_true in rng.uniform(-2.0, 2.0, (5, 4)):
        target = fk_position(q_true, PAPER_LINKS)
        q = peer.solve(target, np.zeros(4))
        assert q.shape == (4,) and np.linalg.norm(fk_position(q, PAPER_LINKS) - target) <= 1e-10


@needs_rtb
@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_rtb_ets_adapter_on_another_arm_is_judged_by_pinocchio(name):
    arm = load_arm(name)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        peer = rtb_ik_lm_ets(arm.path, arm.model.frames[arm.frame_id].name, name=f"rtb-{name}")
    rng = np.random.default_rng(3)
    hits = 0
    for _ in range(5):
        goal, seed = random_configuration(arm.model, rng), random_configuration(arm.model, rng)
        pin.framesForwardKinematics(arm.model, arm.data, goal)
        target = arm.data.oMf[arm.frame_id].translation.copy()
        q = seed.copy()
        answer = peer.solve(target, seed)
        q[: len(answer)] = answer  # rtb's chain: the first coordinates (Panda's fingers excluded)
        pin.framesForwardKinematics(arm.model, arm.data, q)
        hits += np.linalg.norm(arm.data.oMf[arm.frame_id].translation - target) <= 1e-10
    assert hits >= 4


def test_available_peers_names():
    names = [p.name for p in available_peers(DEFAULT_URDF)]
    assert "ikpy" in names
    if importlib.util.find_spec("roboticstoolbox") is not None:
        assert {"rtb-ik_LM", "rtb-ik_LM@1e-10", "rtb-ik_LM-ets@1e-10"} <= set(names)
