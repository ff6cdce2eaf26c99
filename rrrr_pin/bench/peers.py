"""Other Python IK libraries, wrapped for the benchmark: roboticstoolbox-python and ikpy.

Both are optional (the ``bench`` extra; ikpy is also a test dependency). Each adapter
loads the same URDF and solves the same position-only problem, returning the answer
in radians; the benchmark judges success by the FK error itself, not by the peer's
own flag.

Two roboticstoolbox (rtb) adapters, because how rtb is called matters as much as rtb:
:func:`rtb_ik_lm` calls ``robot.ik_LM(..., end=...)``, which rebuilds the chain's ETS
(tens of microseconds) on every call; :func:`rtb_ik_lm_ets` builds ``robot.ets(end=...)``
once and calls its C++ ``ik_LM`` per solve, as rtb's documentation shows. The second
is rtb at its best and the fair comparison.
"""

from __future__ import annotations

import importlib.util
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["Peer", "available_peers", "has_rtb", "rtb_ik_lm", "rtb_ik_lm_ets", "ikpy_solver"]

_POSITION_MASK = (1.0, 1.0, 1.0, 0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Peer:
    """A peer solver: ``solve(target (3,) m, seed (n,) rad) -> q (n,) rad``.

    For the RRRR arm n = 4; an rtb adapter on another arm takes and returns the
    coordinates of the joints of its chain (the first ones of Pinocchio's q).
    """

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


def _kinematics_only(text: str) -> str:
    """The URDF without its ``<visual>`` and ``<collision>`` elements (their meshes' ``package://`` are not needed)."""
    from lxml import etree

    root = etree.fromstring(text.encode("utf-8"))
    for element in root.xpath("//visual | //collision"):
        element.getparent().remove(element)
    return etree.tostring(root, encoding="unicode")


def _rtb_robot(urdf: Path):
    """rtb's Robot of the URDF's kinematic tree (geometry stripped, so any URDF's meshes may be missing)."""
    import roboticstoolbox as rtb
    from roboticstoolbox.models.URDF.URDFRobot import URDF_read

    elinks, robot_name, _ = URDF_read(Path(urdf), patch=_kinematics_only)
    return rtb.Robot(elinks, name=robot_name)


def rtb_ik_lm(urdf: Path, *, tol: float = 1e-13, ilimit: int = 100, slimit: int = 10,
              name: str = "rtb-ik_LM") -> Peer:
    """roboticstoolbox-python's C++ ``ik_LM`` on the URDF, position only (mask xyz), as ``robot.ik_LM(..., end=)``.

    That call rebuilds the chain's ETS on every solve (see :func:`rtb_ik_lm_ets` for the
    ETS built once). Its ``tol`` bounds 0.5 |e|^2 (weighted), so 1e-13 is about a
    4.5e-7 m error; ``slimit`` random restarts of ``ilimit`` iterations each.
    """
    import spatialmath as sm

    robot = _rtb_robot(urdf)
    mask = np.array(_POSITION_MASK)

    def solve(target: np.ndarray, seed: np.ndarray) -> np.ndarray:
        pose = sm.SE3(float(target[0]), float(target[1]), float(target[2]))
        sol = robot.ik_LM(pose, end="endpoint", q0=seed, mask=mask, tol=tol, ilimit=ilimit, slimit=slimit,
                          joint_limits=False)
        return np.asarray(sol.q, dtype=float)

    return Peer(name, _version("roboticstoolbox-python"), solve,
                f"C++ ik_LM via robot.ik_LM(end=) (ETS rebuilt per call), tol={tol:g} on 0.5|e|^2")


def rtb_ik_lm_ets(urdf: Path, end: str, *, tol: float = 5e-21, ilimit: int = 100, slimit: int = 10,
                  name: str = "rtb-ik_LM-ets@1e-10") -> Peer:
    """rtb's C++ ``ik_LM`` on ``ets = robot.ets(end=end)`` built once, position only (mask xyz).

    Per solve: ``ets.ik_LM(Tep, q0=seed, mask=xyz, tol=tol, ilimit=ilimit, slimit=slimit,
    joint_limits=False)`` with ``Tep`` a 4x4 array (identity rotation, the target as
    translation; rtb accepts an array or an SE3, the array skips SE3's constructor).
    ``tol`` bounds 0.5 |e|^2, so the default 5e-21 is |e| <= 1e-10 m; ``slimit`` searches
    of ``ilimit`` iterations, restarts from random configurations. ``joint_limits=False``:
    answers may leave the URDF's limits. The seed's first ``ets.n`` coordinates are used
    and the answer has ``ets.n`` coordinates.
    """
    robot = _rtb_robot(urdf)
    ets = robot.ets(end=end)
    ik_lm = ets.ik_LM
    dof = ets.n
    mask = np.array(_POSITION_MASK)
    pose = np.eye(4)

    def solve(target: np.ndarray, seed: np.ndarray) -> np.ndarray:
        pose[:3, 3] = target  # read by the C++ solver during the call only: one buffer will do
        sol = ik_lm(pose, q0=seed[:dof], mask=mask, tol=tol, ilimit=ilimit, slimit=slimit, joint_limits=False)
        return np.asarray(sol.q, dtype=float)

    return Peer(name, _version("roboticstoolbox-python"), solve,
                f"C++ ik_LM on robot.ets(end={end!r}) built once, tol={tol:g} on 0.5|e|^2, "
                f"{slimit}x{ilimit} iterations, joint_limits=False")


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


def has_rtb() -> bool:
    """roboticstoolbox-python is installed."""
    return importlib.util.find_spec("roboticstoolbox") is not None


def available_peers(urdf: Path, end: str = "endpoint") -> list[Peer]:
    """The peers whose packages are installed, loaded on ``urdf`` (the RRRR arm's, tool frame ``end``)."""
    import warnings

    peers = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if has_rtb():
            peers.append(rtb_ik_lm(urdf))
            # The same at our accuracy: 0.5 |e|^2 <= 5e-21 is |e| <= 1e-10 m.
            peers.append(rtb_ik_lm(urdf, tol=5e-21, name="rtb-ik_LM@1e-10"))
            peers.append(rtb_ik_lm_ets(urdf, end))
        if importlib.util.find_spec("ikpy") is not None:
            peers.append(ikpy_solver(urdf))
    return peers
