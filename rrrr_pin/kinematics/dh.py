"""The paper's arm as data: link lengths, the DH table (Table 1), FK (eq. 1) and Jacobian (eq. 2).

Everything here is closed form and in radians and metres. It is the independent
reference that the Pinocchio path (``rrrr_pin.robot.model``) is tested against, and the
batched kernel used by the vectorised solvers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..checks import as_vector
from ..errors import InvalidInput, InvalidLinkLengths

__all__ = [
    "LinkLengths",
    "DHRow",
    "PAPER_LINKS",
    "dh_table",
    "dh_transform",
    "fk_position",
    "fk_points",
    "jacobian",
]


MIN_LINK, MAX_LINK = 1e-6, 1e6
"""m: the link lengths accepted (a micrometre to a thousand kilometres; beyond, squares over- or underflow)."""


@dataclass(frozen=True)
class LinkLengths:
    """Link lengths of the RRRR arm [m].

    ``a1`` is the base column height (DH ``d1``); ``a2``, ``a3``, ``a4`` are the
    lengths of the upper arm, the forearm and the last link (DH ``a2..a4``).
    Each must be a finite number within [MIN_LINK, MAX_LINK] = [1e-6, 1e6] m.
    """

    a1: float
    a2: float
    a3: float
    a4: float

    def __post_init__(self) -> None:
        for name in ("a1", "a2", "a3", "a4"):
            value = getattr(self, name)
            if isinstance(value, (bool, str, bytes)):
                raise InvalidLinkLengths(f"link length {name}", value, "is not a number")
            try:
                number = float(value)
            except (TypeError, ValueError):
                raise InvalidLinkLengths(f"link length {name}", value, "is not a number") from None
            if not math.isfinite(number):
                raise InvalidLinkLengths(f"link length {name}", value, "is not finite")
            if number <= 0.0:
                raise InvalidLinkLengths(f"link length {name}", value, "must be > 0 m")
            if not MIN_LINK <= number <= MAX_LINK:
                raise InvalidLinkLengths(f"link length {name}", value, f"must be within [{MIN_LINK:g}, {MAX_LINK:g}] m")
            object.__setattr__(self, name, number)

    @classmethod
    def from_sequence(cls, values) -> LinkLengths:
        """Build from four numbers [m]; a wrong count raises :class:`InvalidLinkLengths`."""
        if isinstance(values, (str, bytes)):
            raise InvalidLinkLengths("link lengths", values, "must be 4 numbers, not a string")
        try:
            values = list(values)
        except TypeError:
            raise InvalidLinkLengths("link lengths", values, "must be a sequence of 4 numbers") from None
        if len(values) != 4:
            raise InvalidLinkLengths("link lengths", values, f"must be 4 numbers, got {len(values)}")
        return cls(*values)

    def as_tuple(self) -> tuple[float, float, float, float]:
        """The four lengths (a1, a2, a3, a4) [m]."""
        return (self.a1, self.a2, self.a3, self.a4)

    @property
    def reach(self) -> float:
        """Outer workspace radius about the shoulder, a2 + a3 + a4 [m]."""
        return self.a2 + self.a3 + self.a4

    @property
    def inner_radius(self) -> float:
        """Inner workspace radius about the shoulder, max(0, 2 max(a2,a3,a4) - reach) [m]."""
        return max(0.0, 2.0 * max(self.a2, self.a3, self.a4) - self.reach)


PAPER_LINKS = LinkLengths(2.0, 1.0, 1.0, 0.5)
"""The paper's link lengths (a1=2, a2=a3=1, a4=0.5), read as metres."""


@dataclass(frozen=True)
class DHRow:
    """One row of a standard DH table: A = Rz(theta) Tz(d) Tx(a) Rx(alpha).

    ``a`` and ``d`` in metres, ``alpha`` in radians; theta is the joint variable.
    """

    a: float
    alpha: float
    d: float


def dh_table(links: LinkLengths) -> tuple[DHRow, DHRow, DHRow, DHRow]:
    """The paper's Table 1 for the given link lengths."""
    return (
        DHRow(a=0.0, alpha=math.pi / 2, d=links.a1),
        DHRow(a=links.a2, alpha=0.0, d=0.0),
        DHRow(a=links.a3, alpha=0.0, d=0.0),
        DHRow(a=links.a4, alpha=0.0, d=0.0),
    )


def dh_transform(row: DHRow, theta: float) -> np.ndarray:
    """The 4x4 homogeneous matrix A_i of one DH row at joint angle ``theta`` [rad]."""
    ct, st = math.cos(theta), math.sin(theta)
    ca, sa = math.cos(row.alpha), math.sin(row.alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, row.a * ct],
            [st, ct * ca, -ct * sa, row.a * st],
            [0.0, sa, ca, row.d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def _angles(q) -> np.ndarray:
    """``q`` [rad] as a float array of shape (..., 4); a wrong last axis raises InvalidInput.

    Cheap on purpose (no NaN scan): this guards the vectorised kernels.
    """
    try:
        array = np.asarray(q, dtype=float)
    except (TypeError, ValueError):
        raise InvalidInput("q", q, "is not numeric") from None
    if array.ndim == 0 or array.shape[-1] != 4:
        raise InvalidInput("q", q, f"must have 4 joint angles on its last axis, got shape {array.shape}")
    return array


def _planar(q: np.ndarray, links: LinkLengths):
    q2, q3, q4 = q[..., 1], q[..., 2], q[..., 3]
    s23, s234 = q2 + q3, q2 + q3 + q4
    c2, c23, c234 = np.cos(q2), np.cos(s23), np.cos(s234)
    s2, s23_, s234_ = np.sin(q2), np.sin(s23), np.sin(s234)
    r = links.a2 * c2 + links.a3 * c23 + links.a4 * c234
    z = links.a2 * s2 + links.a3 * s23_ + links.a4 * s234_
    return r, z, (c2, c23, c234), (s2, s23_, s234_)


def fk_position(q, links: LinkLengths) -> np.ndarray:
    """Endpoint position (eq. 1) [m] at joint angles ``q`` [rad], shape (..., 4) -> (..., 3)."""
    q = _angles(q)
    r, z, _, _ = _planar(q, links)
    return np.stack([np.cos(q[..., 0]) * r, np.sin(q[..., 0]) * r, links.a1 + z], axis=-1)


def fk_points(q, links: LinkLengths) -> np.ndarray:
    """Positions [m] of base, shoulder, elbow, wrist and endpoint at ``q`` [rad], shape (5, 3)."""
    q = as_vector(q, size=4, what="q")
    if q.ndim != 1:
        raise InvalidInput("q", q.tolist(), f"must be one configuration of 4 angles, got shape {q.shape}")
    c1, s1 = math.cos(q[0]), math.sin(q[0])
    lengths = (links.a2, links.a3, links.a4)
    points = [np.zeros(3), np.array([0.0, 0.0, links.a1])]
    r, z, angle = 0.0, links.a1, 0.0
    for length, qi in zip(lengths, q[1:], strict=True):
        angle += qi
        r += length * math.cos(angle)
        z += length * math.sin(angle)
        points.append(np.array([c1 * r, s1 * r, z]))
    return np.array(points)


def jacobian(q, links: LinkLengths) -> np.ndarray:
    """Translational Jacobian d(eq. 1)/dq (eq. 2) [m/rad] at ``q`` [rad], shape (..., 4) -> (..., 3, 4).

    Eq. 2 as printed has a sign slip in row 2, column 1 (it prints -c1*r); the
    derivative of y = s1*r is +c1*r, which is what this returns.
    """
    q = _angles(q)
    r, _, (c2, c23, c234), (s2, s23, s234) = _planar(q, links)
    c1, s1 = np.cos(q[..., 0]), np.sin(q[..., 0])
    a2, a3, a4 = links.a2, links.a3, links.a4
    dr = (-(a2 * s2 + a3 * s23 + a4 * s234), -(a3 * s23 + a4 * s234), -a4 * s234)
    dz = (a2 * c2 + a3 * c23 + a4 * c234, a3 * c23 + a4 * c234, a4 * c234)
    jac = np.zeros(q.shape[:-1] + (3, 4))
    jac[..., 0, 0] = -s1 * r
    jac[..., 1, 0] = c1 * r
    for k in range(3):
        jac[..., 0, k + 1] = c1 * dr[k]
        jac[..., 1, k + 1] = s1 * dr[k]
        jac[..., 2, k + 1] = dz[k]
    return jac
