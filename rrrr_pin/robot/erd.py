"""Other arms to run the generic solver on: example-robot-data's URDFs.

example-robot-data 6.x ships URDFs only (no Python loader), installed under
``site-packages/cmeel.prefix/share/example-robot-data/robots/``; this module finds
them through the distribution's file list and loads the arms we use.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from importlib import metadata
from pathlib import Path

import pinocchio as pin

from ..errors import InvalidInput, InvalidURDF

__all__ = ["ARMS", "robots_dir", "load_arm", "Arm"]

ARMS = {
    "ur5": ("ur_description/urdf/ur5_robot.urdf", "tool0"),
    "panda": ("panda_description/urdf/panda.urdf", "panda_hand"),
}
"""Arm name -> (URDF path under robots/, tool frame)."""


@lru_cache(maxsize=1)
def robots_dir() -> Path:
    """The folder that holds example-robot-data's ``*_description`` folders."""
    try:
        files = metadata.files("example-robot-data") or []
    except metadata.PackageNotFoundError:
        raise InvalidURDF("example-robot-data", "is not installed (pip install example-robot-data)") from None
    for entry in files:
        parts = entry.parts
        if "robots" in parts and parts[-1].endswith(".urdf"):
            index = parts.index("robots")
            return Path(entry.locate()).parents[len(parts) - index - 2].resolve()
    raise InvalidURDF("example-robot-data", "ships no URDF files in this installation")


@dataclass(frozen=True)
class Arm:
    """A loaded example-robot-data arm: model, data and the tool frame index."""

    name: str
    model: pin.Model
    data: pin.Data
    frame_id: int
    path: Path


def load_arm(name: str) -> Arm:
    """Load the arm ``name`` (one of :data:`ARMS`) into Pinocchio."""
    if name not in ARMS:
        raise InvalidInput("arm", name, f"is not one of {', '.join(ARMS)}")
    relative, frame = ARMS[name]
    path = robots_dir() / relative
    if not path.is_file():
        raise InvalidURDF(str(path), "does not exist in this example-robot-data")
    model = pin.buildModelFromUrdf(str(path))
    return Arm(name=name, model=model, data=model.createData(), frame_id=int(model.getFrameId(frame)), path=path)
