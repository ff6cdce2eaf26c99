"""A tool offset: the point at a fixed offset from the tool frame, as a Pinocchio frame of its own.

:func:`add_tool_point` adds an operational frame (``pin.Frame``, ``OP_FRAME``) to the full model,
on the tool frame's joint, at the tool frame's placement times ``SE3(identity, offset)``, named
``<frame>+offset``. Loading then uses it as the tool frame before the chain is reduced and the
structure detected, so detection, the closed forms, Newton and validation all see the offset point:
an offset along a wrist roll's axis keeps a five-joint arm in the class (the roll does not move the
point), one off it makes the roll move the point (and the class verdict says to lock it).
Metres, in the tool frame.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from ..errors import InvalidInput

__all__ = ["MAX_TOOL_OFFSET", "OFFSET_SUFFIX", "check_tool_offset", "add_tool_point"]

MAX_TOOL_OFFSET = 10.0
"""m: the longest tool offset taken (a tool 10 m past a hand-sized arm's flange is a typing error)."""
OFFSET_SUFFIX = "+offset"
"""What is appended to the tool frame's name to name the offset point's frame."""


def check_tool_offset(value) -> tuple[float, float, float]:
    """``value`` as three finite floats [m] of norm at most :data:`MAX_TOOL_OFFSET`; InvalidInput naming it else."""
    if isinstance(value, (str, bytes)) or not hasattr(value, "__len__") or len(value) != 3:
        raise InvalidInput("tool offset", value, "must be three numbers DX DY DZ [m] in the tool frame")
    out = []
    for v in value:
        if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
            raise InvalidInput("tool offset", value, "must be three numbers DX DY DZ [m] in the tool frame")
        try:
            f = float(v)
        except OverflowError:
            f = math.inf
        if not math.isfinite(f):
            raise InvalidInput("tool offset", value, "has NaN or infinite entries")
        out.append(f)
    norm = math.hypot(*out)
    if norm > MAX_TOOL_OFFSET:
        raise InvalidInput("tool offset", value, f"is {norm:.6g} m long; at most {MAX_TOOL_OFFSET:g} m is taken")
    return out[0], out[1], out[2]


def add_tool_point(model: pin.Model, frame: int, offset) -> str:
    """Add the frame of the point ``offset`` [m] (in frame ``frame``) to ``model``, in place; returns its name."""
    tool = model.frames[frame]
    name = base = tool.name + OFFSET_SUFFIX
    count = 2
    while model.existFrame(name):
        name, count = f"{base}{count}", count + 1
    placement = tool.placement * pin.SE3(np.eye(3), np.asarray(offset, dtype=float))
    model.addFrame(pin.Frame(name, tool.parentJoint, frame, placement, pin.FrameType.OP_FRAME))
    return name
