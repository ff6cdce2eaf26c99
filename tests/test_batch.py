"""The vectorised Newton: every answer checked against Pinocchio's FK and the single solver."""

import math

import numpy as np
import pytest

from rrrr_pin.errors import InvalidInput
from rrrr_pin.ik.batch import CHUNK, newton_batch
from rrrr_pin.ik.newton import newton
from rrrr_pin.ik.result import IKBatchResult, Status
from rrrr_pin.kinematics.dh import PAPER_LINKS, LinkLengths, fk_position
from rrrr_pin.kinematics.workspace import sample_reachable
from rrrr_pin.robot import model as rmodel


def _pinocchio_errors(robot, q, targets):
    errors = []
    for qi, target in zip(q, targets, strict=True):
        position = rmodel.endpoint_position(robot.model, robot.data, qi, robot.frame_id)
        errors.append(np.linalg.norm(position - target))
    return np.array(errors)


@pytest.mark.parametrize("links", [PAPER_LINKS, LinkLengths(0.3, 0.7, 0.45, 0.2)], ids=["paper", "other"])
@pytest.mark.parametrize("seeds", ["zero", "random"])
def test_batch_answers_reach_their_targets_in_pinocchio(links, seeds):
    robot = rmodel.load(links=links)
    rng = np.random.default_rng(4)
    n = 2 * CHUNK + 123  # several chunks, the last one partial
    targets = sample_reachable(n, links, rng=rng)
    q0 = np.zeros(4) if seeds == "zero" else rng.uniform(-math.pi, math.pi, (n, 4))
    result = newton_batch(targets, q0, links)
    assert isinstance(result, IKBatchResult) and len(result) == n
    assert result.q.shape == (n, 4) and result.iterations.shape == (n,) and result.status.shape == (n,)
    assert all(type(s) is Status for s in result.status)
    assert set(result.status.tolist()) <= {Status.CONVERGED, Status.MAX_ITER}
    assert np.all(result.branch == -1) and np.all(np.isnan(result.pitch)) and result.errors == (None,) * n
    solved = result.success
    assert np.array_equal(solved, result.status == Status.CONVERGED)
    assert np.array_equal(result.converged, solved) and result.position_error is result.residual
    assert solved.mean() > 0.995  # no restarts in the batch: a few local minima may remain
    errors = _pinocchio_errors(robot, result.q, targets)
    assert np.all(errors[solved] < 1e-10)
    assert np.allclose(errors[solved], result.residual[solved], atol=1e-12)
    # Unconverged targets say so, with their true residual.
    assert np.all(result.residual[~solved] >= 1e-10)
    assert np.all(np.abs(result.q) <= math.pi)
    assert np.median(result.iterations[solved]) <= 10


def test_batch_equals_the_single_solver_step_for_step():
    robot = rmodel.load()
    rng = np.random.default_rng(8)
    targets = sample_reachable(200, robot.links, rng=rng)
    batch = newton_batch(targets, np.zeros(4), robot.links)
    for i, target in enumerate(targets):
        single = newton(robot.model, robot.data, robot.frame_id, target, np.zeros(4), restarts=0)
        if single.converged and batch.success[i]:
            # Same algorithm, same seed: the same iteration count and answer (up to rounding).
            assert abs(single.iterations - batch.iterations[i]) <= 1
            d = np.arctan2(np.sin(single.q - batch.q[i]), np.cos(single.q - batch.q[i]))
            assert np.max(np.abs(d)) < 1e-6


def test_iteration_cap_is_per_target_and_honest():
    targets = fk_position(np.random.default_rng(1).uniform(-3, 3, (50, 4)), PAPER_LINKS)
    result = newton_batch(targets, np.zeros(4), PAPER_LINKS, max_iter=2)
    assert not result.success.all()
    assert all(s is Status.MAX_ITER for s in result.status[~result.success])
    assert np.all(result.iterations <= 2)
    true = np.linalg.norm(fk_position(result.q, PAPER_LINKS) - targets, axis=1)
    assert np.allclose(true, result.residual, rtol=1e-9, atol=1e-15)


def test_unreachable_targets_do_not_converge():
    targets = np.array([[1.5, -1.0, 2.5], [9.0, 0.0, 2.0]])
    result = newton_batch(targets, np.zeros(4), PAPER_LINKS)
    assert result.success.tolist() == [True, False]
    assert result.status.tolist() == [Status.CONVERGED, Status.MAX_ITER]
    assert result.residual[1] > 6.0


@pytest.mark.parametrize(
    "targets, seeds, kwargs",
    [
        ([[1.0, math.nan, 2.0]], np.zeros(4), {}),
        ([[1.0, 2.0]], np.zeros(4), {}),
        ([[1.0, 0.0, 2.0]], np.zeros(3), {}),
        ([[1.0, 0.0, 2.0]], np.zeros((2, 4)), {}),
        ([[1.0, 0.0, 2.0]], np.zeros(4), {"tol": 0.0}),
        ([[1.0, 0.0, 2.0]], np.zeros(4), {"max_iter": 0}),
    ],
)
def test_bad_input_raises(targets, seeds, kwargs):
    with pytest.raises(InvalidInput):
        newton_batch(targets, seeds, PAPER_LINKS, **kwargs)


def test_streamed_slots_keep_every_target_its_own_answer():
    # More targets than slots, with unreachable ones that sit out the whole cap: each
    # answer must still belong to its own target and agree with the single solver.
    robot = rmodel.load()
    rng = np.random.default_rng(11)
    n = CHUNK + 700
    targets = sample_reachable(n, robot.links, rng=rng)
    far = rng.choice(n, 40, replace=False)
    shoulder = np.array([0.0, 0.0, robot.links.a1])
    away = targets[far] - shoulder
    away *= (rng.uniform(5.0, 6.0, 40) / np.linalg.norm(away, axis=1))[:, None]
    targets[far] = shoulder + away  # beyond the reach (4.5 m about the shoulder)
    seeds = rng.uniform(-math.pi, math.pi, (n, 4))
    result = newton_batch(targets, seeds, robot.links, max_iter=60)
    true = np.linalg.norm(fk_position(result.q, PAPER_LINKS) - targets, axis=1)
    assert np.allclose(true, result.residual, rtol=1e-9, atol=1e-12)
    assert not result.success[far].any() and np.all(result.iterations[far] == 60)
    for i in np.concatenate([far[:5], rng.choice(n, 40, replace=False)]):
        single = newton(robot.model, robot.data, robot.frame_id, targets[i], seeds[i],
                        max_iter=60, restarts=0)
        if single.converged and result.success[i]:
            assert abs(single.iterations - result.iterations[i]) <= 1
            d = np.arctan2(np.sin(single.q - result.q[i]), np.cos(single.q - result.q[i]))
            assert np.max(np.abs(d)) < 1e-6


def test_undamped_and_huge_seeds_and_empty():
    rng = np.random.default_rng(5)
    targets = sample_reachable(300, PAPER_LINKS, rng=rng)
    seeds = rng.uniform(-3, 3, (300, 4))
    plain = newton_batch(targets, seeds, PAPER_LINKS, damping=0.0)  # Gauss-Newton, clipped
    assert np.isfinite(plain.q).all() and plain.success.mean() > 0.9
    solved = plain.success
    assert np.all(np.linalg.norm(fk_position(plain.q[solved], PAPER_LINKS) - targets[solved], axis=1) < 1e-10)
    # Seeds 2 pi k apart are the same seeds: huge ones are wrapped, not fed to sin/cos.
    turns = 2 * math.pi * rng.integers(-10**8, 10**8, (300, 4))
    base = newton_batch(targets, seeds, PAPER_LINKS)
    shifted = newton_batch(targets, seeds + turns, PAPER_LINKS)
    assert np.array_equal(base.success, shifted.success)
    both = base.success
    assert np.all(np.abs(base.iterations[both] - shifted.iterations[both]) <= 1)
    empty = newton_batch(np.zeros((0, 3)), np.zeros(4), PAPER_LINKS)
    assert empty.q.shape == (0, 4) and empty.success.shape == empty.iterations.shape == (0,)
    assert len(empty) == 0 and empty.success.dtype == bool and empty.errors == ()
