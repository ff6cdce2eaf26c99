"""Other Python IK libraries, wrapped for the benchmark: roboticstoolbox-python and ikpy.

Both are optional (the ``bench`` extra; ikpy is also a test dependency). Each adapter
loads the same URDF and solves the same position-only problem, returning the answer
in radians; the benchmark judges success by the FK error itself, not by the peer's
own flag.
"""

from __future__ import annotations

import importlib.util
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["Peer", "available_peers", "rtb_ik_lm", "ikpy_solver"]


@dataclass(frozen=True)
class Peer:
    """A peer solver: ``solve(target (3,) m, seed (4,) rad) -> q (4,) rad``."""

    name: str
    version: str
    solve: Callable[[np.ndarray, np.ndarray], np.ndarray]
    note: str


def _version(module: str) -> str:
    from importlib import metadata

    try:
        return metadata.version(module)
    except metadata.PackageNotFoundError:
        return "?"


def rtb_ik_lm(urdf: Path, *, tol: float = 1e-13, ilimit: int = 100, slimit: int = 10,
              name: str = "rtb-ik_LM") -> Peer:
    """roboticstoolbox-python's C++ ``ik_LM`` on the URDF, position only (mask xyz).

    Its ``tol`` bounds 0.5 |e|^2 (weighted), so 1e-13 is about a 4.5e-7 m error;
    ``slimit`` random restarts of ``ilimit`` iterations each.
    """
    import roboticstoolbox as rtb
    import spatialmath as sm
    from roboticstoolbox.models.URDF.URDFRobot import URDF_read

    elinks, robot_name, _ = URDF_read(Path(urdf))
    robot = rtb.Robot(elinks, name=robot_name)
    mask = np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0])

    def solve(target: np.ndarray, seed: np.ndarray) -> np.ndarray:
        pose = sm.SE3(float(target[0]), float(target[1]), float(target[2]))
        sol = robot.ik_LM(pose, end="endpoint", q0=seed, mask=mask, tol=tol, ilimit=ilimit, slimit=slimit,
                          joint_limits=False)
        return np.asarray(sol.q, dtype=float)

    return Peer(name, _version("roboticstoolbox-python"), solve, f"C++ ik_LM, tol={tol:g} on 0.5|e|^2")


def ikpy_solver(urdf: Path) -> Peer:
    """ikpy's ``inverse_kinematics`` (scipy least squares), position only."""
    import ikpy.chain

    chain = ikpy.chain.Chain.from_urdf_file(
        str(urdf), base_elements=["base_link"], active_links_mask=[False, True, True, True, True, False]
    )

    def solve(target: np.ndarray, seed: np.ndarray) -> np.ndarray:
        full = np.zeros(len(chain.links))
        full[1:5] = seed
        return np.asarray(chain.inverse_kinematics(target_position=target, initial_position=full)[1:5])

    return Peer("ikpy", _version("ikpy"), solve, "scipy least squares")


def available_peers(urdf: Path) -> list[Peer]:
    """The peers whose packages are installed, loaded on ``urdf``."""
    import warnings

    peers = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if importlib.util.find_spec("roboticstoolbox") is not None:
            peers.append(rtb_ik_lm(urdf))
            # The same at our accuracy: 0.5 |e|^2 <= 5e-21 is |e| <= 1e-10 m.
            peers.append(rtb_ik_lm(urdf, tol=5e-21, name="rtb-ik_LM@1e-10"))
        if importlib.util.find_spec("ikpy") is not None:
            peers.append(ikpy_solver(urdf))
    return peers
