"""Newton that honours the class: on a URDF arm of the class, a failed attempt restarts from the closed form.

Newton (:func:`rrrr_pin.ik.newton.newton_kernel`) from a guess can end on a joint limit or in a local
minimum although the target has answers inside the limits. On a URDF arm of the class (``robot.family``)
an attempt from the guess that does not converge is followed by one from the family's member nearest
the guess (inside the limits when they are respected: :meth:`~rrrr_pin.kinematics.closed_form.ArmFamily.best`),
so every target with an answer is solved; Newton from that member only polishes it. A target without
a member (inside the limits) has no answer there: the first attempt's honest failure is returned.

The status follows the tolerance: an answer within it (``tol_m`` or the arm's default) and inside the
limits is ``converged``, whatever status the loop stopped with. Arms outside the class keep the random
restarts; the paper's arm keeps them first and restarts from the closed form only where they all stall (an
inner shell of a very short link, where the restarts' random seeds miss). Joints held at
neutral (a wrist roll) stay exactly there: Newton runs on ``robot.solver``, the chain without them.
Radians and metres.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ...robot.model import Robot
from ..newton import NewtonOptions, newton_kernel, newton_tol
from ..result import IKResult, Status

__all__ = ["newton_on"]

_LIMIT_SLACK = 1e-12
"""rad or m: how far outside its limits a coordinate may be and still count as inside (rounding)."""


def _attempt(robot: Robot, target: np.ndarray, seed: np.ndarray, options: NewtonOptions, record: bool) -> IKResult:
    """Newton from ``seed`` (the robot's nq) [rad], on the chain without the held joints when there are any."""
    chain = robot.solver
    if chain is None:
        found = newton_kernel(robot.model, robot.thread_data(), robot.frame_id, target, seed, options, record=record)
        return _settled(robot.model, robot.frame_id, found, options)
    found = newton_kernel(chain.model, chain.thread_data(), chain.frame_id, target, chain.restrict(seed), options,
                          record=record)
    found = _settled(chain.model, chain.frame_id, found, options)
    iterates = None if found.iterates is None else chain.expand(found.iterates)
    return found.evolve(q=chain.expand(found.q), iterates=iterates)


def _settled(model, frame: int, found: IKResult, options: NewtonOptions) -> IKResult:
    """``found`` with the status the tolerance gives: ``converged`` when within it (and inside the limits)."""
    if found.status is Status.CONVERGED or not found.residual < newton_tol(model, frame, options):
        return found
    if options.respect_limits and not (np.all(found.q >= model.lowerPositionLimit - _LIMIT_SLACK)
                                       and np.all(found.q <= model.upperPositionLimit + _LIMIT_SLACK)):
        return found
    return found.evolve(status=Status.CONVERGED)


def newton_on(robot: Robot, target: np.ndarray, seed: np.ndarray, options: NewtonOptions, *,
              record: bool = False) -> IKResult:
    """Newton on ``robot`` for a checked ``target`` (3,) [m] from ``seed`` (nq,) [rad], honouring the class.

    On a URDF arm of the class with ``options.restarts`` > 0: one attempt from the seed, then (when it
    did not converge) Newton from the family's member nearest the seed (in the limits when
    ``options.respect_limits``), with the random restarts left for the case that this does not
    converge either. ``restarts`` of the result counts the member's attempt as one. Elsewhere (or
    with ``restarts=0``) :func:`~rrrr_pin.ik.newton.newton_kernel` as it is (its random restarts).
    """
    family = robot.family if options.restarts > 0 else None
    if family is None:
        return _attempt(robot, target, seed, options, record)
    if robot.links is not None:  # the paper's arm: its random restarts first; the closed form only after a stall
        first = _attempt(robot, target, seed, options, record)
        if first.status is not Status.STALLED:
            return first
    else:
        first = _attempt(robot, target, seed, dataclasses.replace(options, restarts=0), record)
        if first.status is Status.CONVERGED:
            return first
    search = family if options.respect_limits else family.without_limits()
    found = search.best(search.to_base(target), search.arm_q(seed))
    if found is None:  # no member (inside the limits): no answer to restart towards
        return first
    second = _attempt(robot, target, family.robot_q(found[0]), options, record)
    best = second if second.status is Status.CONVERGED or second.residual < first.residual else first
    return best.evolve(iterations=first.iterations + second.iterations, restarts=1 + second.restarts)
