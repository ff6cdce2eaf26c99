"""Threads sharing one Robot get right answers: each thread solves on its own Pinocchio Data."""

from __future__ import annotations

import threading

import numpy as np

from rrrr_pin.kinematics.dh import PAPER_LINKS, fk_position
from rrrr_pin.kinematics.workspace import sample_reachable
from rrrr_pin.methods import solve
from rrrr_pin.robot.model import load

THREADS, SOLVES = 8, 1000


def test_eight_threads_solving_on_one_robot_all_get_right_answers():
    robot = load()
    targets = sample_reachable(SOLVES, PAPER_LINKS, rng=np.random.default_rng(0))
    methods = ("newton", "newton", "closest", "min-norm")
    results: dict[int, list] = {}
    failures: list[BaseException] = []
    barrier = threading.Barrier(THREADS)

    def work(k: int) -> None:
        try:
            barrier.wait()
            method = methods[k % len(methods)]
            results[k] = [solve(robot, t, method=method) for t in targets]
        except BaseException as exc:  # reported below
            failures.append(exc)

    threads = [threading.Thread(target=work, args=(k,)) for k in range(THREADS)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(120)
    assert not failures and len(results) == THREADS
    for k, answers in results.items():
        q = np.array([a.q for a in answers])
        true_error = np.linalg.norm(fk_position(q, PAPER_LINKS) - targets, axis=1)  # independent of Pinocchio
        reported = np.array([a.residual for a in answers])
        assert np.all(true_error < 1e-10), k
        assert np.all(np.abs(reported - true_error) < 1e-12), k  # the reported residual is this answer's own
        assert all(a.converged and a.validated for a in answers), k


def test_paper_method_from_threads_gives_the_single_thread_iterations():
    robot = load()
    target, guess = (1.5, -1.0, 2.5), (-30.0, 0.0, -30.0, 60.0)
    alone = solve(robot, target, method="paper", guess_deg=guess).iterations
    got: list[int] = []

    def work() -> None:
        got.append(solve(robot, target, method="paper", guess_deg=guess).iterations)

    threads = [threading.Thread(target=work) for _ in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(120)
    assert got == [alone] * 8 and alone == 765
