"""The one result type of every IK method (:class:`IKResult`), its batch twin, and the status enum.

Radians and metres everywhere; the paper's degree vectors ride along in
:attr:`IKResult.details`. :func:`to_json` writes the ``rrrr-pin solve --json`` object
(the CLI contract) of a result; it is the only place that object is derived.
"""

from __future__ import annotations

import dataclasses
import enum
import math
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..kinematics.planar import Branch

__all__ = ["Status", "Validation", "IKResult", "IKBatchResult", "to_json"]


class Status(str, enum.Enum):
    """Why a solver stopped. The values are the CLI's JSON ``status`` strings.

    A member equals (and hashes as) its value, so ``Status.CONVERGED == "converged"``;
    compare with the members all the same.
    """

    CONVERGED = "converged"
    """The answer reaches the target (iterative: the stop criterion was met)."""
    MAX_ITER = "max_iter"
    """The iteration cap was reached first."""
    STALLED = "stalled"
    """The step vanished before the residual did (a singularity or local minimum)."""
    JOINT_LIMIT = "joint_limit"
    """Limits were respected and the unconverged answer sits on one."""
    INEXACT = "inexact"
    """A closed-form answer still further from the target than the tolerance after its final correction."""

    def __str__(self) -> str:
        return self.value

    def __format__(self, spec: str) -> str:
        return format(self.value, spec)


@dataclass(frozen=True)
class Validation:
    """The verdict of :func:`rrrr_pin.ik.family.validate`.

    Attributes:
        ok: both checks passed.
        branch: the family branch of q.
        pitch: q2+q3+q4, wrapped [rad].
        q_closed_form: the family member q was compared with [rad], or None.
        joint_difference: max |wrap(q - q_closed_form)| [rad] (inf if none).
        position_error: |eq.1 FK(q) - target| [m].
        correction: |pinv(J) e|, the first-order joint change the residual implies [rad].
        singular: q is at (or next to) a singularity, where joints are only determined
            to about sqrt(residual / reach) (see :func:`validate`).
        joint_tolerance: the bound joint_difference was held to [rad].
    """

    ok: bool
    branch: Branch
    pitch: float
    q_closed_form: np.ndarray | None
    joint_difference: float
    position_error: float
    correction: float
    singular: bool = False
    joint_tolerance: float = 0.0

    @classmethod
    def trusted(cls, *, ok, branch, pitch, q_closed_form, joint_difference, position_error, correction, singular,
                joint_tolerance) -> Validation:
        """A Validation from all its fields, already of their documented types, without ``__init__`` (hot path)."""
        new = object.__new__(cls)
        new.__dict__.update({"ok": ok, "branch": branch, "pitch": pitch, "q_closed_form": q_closed_form,
                             "joint_difference": joint_difference, "position_error": position_error,
                             "correction": correction, "singular": singular, "joint_tolerance": joint_tolerance})
        return new


def _read_only(a):
    """``a`` as a read-only array of its own (a copy, unless it already is one that owns its data); None stays None.

    A result's arrays are frozen like the result: a caller cannot change an answer after it was checked,
    and the caller's own array (a guess, a row of a batch) is never frozen under its feet.
    """
    if a is None:
        return None
    if type(a) is np.ndarray and not a.flags.writeable and a.base is None:
        return a
    a = np.array(a)
    a.flags.writeable = False
    return a


def _freeze(a):
    """``a`` (an array the solver made for this result, or None) made read-only in place (the hot path).

    An array that does not own its data keeps its base writeable, so a view is copied first.
    """
    if a is None or (type(a) is np.ndarray and not a.flags.writeable and a.base is None):
        return a
    if type(a) is not np.ndarray or a.base is not None:
        a = np.array(a)
    a.flags.writeable = False
    return a


_ARRAYS = ("q", "iterates")
"""The array fields of :class:`IKResult`, read-only after construction (``target`` is the caller's, as given)."""


@dataclass(frozen=True, eq=False)
class IKResult:
    """What every IK method returns (one target). Compared by identity (it holds arrays).

    ``q`` and ``iterates`` are read-only: an answer cannot be changed after it was checked
    (``result.q.copy()`` gives one to change). The constructor and :meth:`evolve` copy a writeable
    array given to them; :meth:`trusted` (the solvers' own arrays) freezes it in place.

    Attributes:
        q: the answer, shape (nq,) [rad for revolute joints].
        status: why the method stopped (:class:`Status`).
        iterations: iterations taken, over all attempts (None for closed forms).
        residual: |FK(q) - target| [m].
        method: the method's name (``"newton"``, ``"paper"``, ...).
        target: the target (3,) [m], or None.
        branch: the family branch of q (:class:`~rrrr_pin.kinematics.planar.Branch`),
            None when not identified.
        pitch: q2 + q3 + q4 of that branch [rad], None when not identified.
        validation: the family's full verdict on q, None when not checked.
        restarts: further attempts used (0: the given seed sufficed): random restarts, and on a URDF arm of
            the class first one from the closed-form member nearest the seed.
        iterates: (k+1, nq) iterates of the last attempt, seed first [rad], when recorded.
        abs_err: the paper method's last step norm [deg] (None otherwise).
        distance: family searches: ||wrap(q - seed)|| [rad] (``min-norm``: ||q||).
        details: method-specific extras, read-only by convention (the paper's ``q_deg``
            [deg, bit-exact], ``normalizer_iterations``, ``iterates_deg`` [deg]).
    """

    q: np.ndarray
    status: Status
    iterations: int | None
    residual: float
    method: str = ""
    target: np.ndarray | None = None
    branch: Branch | None = None
    pitch: float | None = None
    validation: Validation | None = None
    restarts: int = 0
    iterates: np.ndarray | None = None
    abs_err: float | None = None
    distance: float | None = None
    details: Mapping | None = None

    def __post_init__(self) -> None:
        if type(self.status) is not Status:  # a bare string: the member of that value (ValueError if none)
            object.__setattr__(self, "status", Status(self.status))
        state = self.__dict__
        for name in _ARRAYS:
            state[name] = _read_only(state[name])

    @classmethod
    def trusted(cls, **fields) -> IKResult:
        """An IKResult from fields already of their documented types (``status`` a :class:`Status`).

        The solvers' hot path: like :meth:`evolve`, it does not run ``__init__`` (whose frozen
        field-by-field assignment costs microseconds per result); the fields not given take
        their defaults. ``q`` and ``iterates`` are made read-only in place (give arrays the result may own).
        ``q``, ``status``, ``iterations`` and ``residual`` are required.
        """
        missing = _REQUIRED.difference(fields)
        if missing:
            raise TypeError(f"IKResult.trusted() needs {sorted(missing)[0]!r}")
        new = object.__new__(cls)
        state = new.__dict__
        state.update(_DEFAULTS)
        state.update(fields)
        if len(state) != _N_FIELDS:
            unknown = set(fields).difference(cls.__dataclass_fields__)
            raise TypeError(f"IKResult has no field {sorted(unknown)[0]!r}")
        for name in _ARRAYS:
            state[name] = _freeze(state[name])
        return new

    def evolve(self, **changes) -> IKResult:
        """A copy with ``changes`` to fields of an already checked result (the solvers' hot path).

        Unlike :func:`dataclasses.replace` it does not run ``__init__`` again; the fields
        given must be of their documented types (a ``status`` is converted to :class:`Status`).
        """
        new = object.__new__(IKResult)
        state = new.__dict__
        state.update(self.__dict__)
        state.update(changes)
        if len(state) != _N_FIELDS:
            unknown = set(changes).difference(self.__dataclass_fields__)
            raise TypeError(f"IKResult has no field {sorted(unknown)[0]!r}")
        if "status" in changes and type(new.status) is not Status:
            new.__dict__["status"] = Status(new.status)
        for name in _ARRAYS:
            if name in changes:
                state[name] = _read_only(state[name])
        return new

    @property
    def success(self) -> bool:
        """The status is :attr:`Status.CONVERGED`."""
        return self.status is Status.CONVERGED

    @property
    def converged(self) -> bool:
        """Alias of :attr:`success`."""
        return self.status is Status.CONVERGED

    @property
    def validated(self) -> bool | None:
        """The family reproduces q at its branch and pitch (None: not checked)."""
        return None if self.validation is None else bool(self.validation.ok)

    @property
    def q_deg(self) -> np.ndarray:
        """The answer in degrees [deg].

        The method's own degree vector ``details["q_deg"]`` when it computed in degrees
        (the paper: bit-exact, as Table 2 prints it), else ``np.degrees(q)``.
        """
        details = self.details
        if details is not None and details.get("q_deg") is not None:
            return details["q_deg"]
        return np.degrees(self.q)

    @property
    def position_error(self) -> float:
        """Alias of :attr:`residual` [m]."""
        return self.residual

    def __getattr__(self, name: str):
        """Compatibility: a key of :attr:`details` reads as an attribute (``result.normalizer_iterations``).

        Prefer ``result.details[name]``; this path is for callers written against the
        paper's former result type.
        """
        details = self.__dict__.get("details")
        if details is not None and not name.startswith("_") and name in details:
            return details[name]
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")


_FIELDS = dataclasses.fields(IKResult)
_N_FIELDS = len(_FIELDS)
_REQUIRED = frozenset(f.name for f in _FIELDS if f.default is dataclasses.MISSING)
_DEFAULTS = {f.name: f.default for f in _FIELDS if f.default is not dataclasses.MISSING}


@dataclass(frozen=True, eq=False)
class IKBatchResult:
    """Per-target results of a batch solve (arrays of length N, read-only copies).

    Attributes:
        q: (N, nq) answers [rad].
        status: (N,) object array of :class:`Status` members.
        iterations: (N,) iterations each target took (int64).
        residual: (N,) |FK(q) - target| [m].
        branch: (N,) index into :data:`rrrr_pin.kinematics.planar.BRANCHES`, -1 when not identified.
        pitch: (N,) pitch q2 + q3 + q4 [rad], NaN when not identified.
        errors: one entry per row: None, or the :class:`~rrrr_pin.errors.RrrrPinError` that row raised.
    """

    q: np.ndarray
    status: np.ndarray
    iterations: np.ndarray
    residual: np.ndarray
    branch: np.ndarray
    pitch: np.ndarray
    errors: tuple

    def __post_init__(self) -> None:
        state = self.__dict__
        for name in _BATCH_ARRAYS:
            state[name] = _read_only(state[name])

    @cached_property
    def success(self) -> np.ndarray:
        """(N,) bool: the row's status is :attr:`Status.CONVERGED`."""
        return np.asarray(self.status == Status.CONVERGED, dtype=bool).reshape(len(self.status))

    @property
    def converged(self) -> np.ndarray:
        """Alias of :attr:`success`."""
        return self.success

    @property
    def position_error(self) -> np.ndarray:
        """Alias of :attr:`residual` [m]."""
        return self.residual

    def __len__(self) -> int:
        return len(self.status)


_BATCH_ARRAYS = ("q", "status", "iterations", "residual", "branch", "pitch")
"""The array fields of :class:`IKBatchResult`, read-only after construction."""


def to_json(result: IKResult) -> dict:
    """The JSON object of one solved target: the ``rrrr-pin solve --json`` contract.

    Fields: ``method``, ``target`` [m], ``q_deg`` [deg], ``q_rad`` [rad], ``iterations``,
    ``abs_err`` [deg], ``position_error`` [m], ``converged``, ``status``, ``branch``
    (``{"shoulder", "elbow"}`` or None), ``pitch_deg`` [deg], ``validated``.
    """
    branch = None if result.branch is None else {"shoulder": result.branch.shoulder, "elbow": result.branch.elbow}
    return {
        "method": result.method,
        "target": None if result.target is None else [float(v) for v in result.target],
        "q_deg": [float(v) for v in np.degrees(result.q)],  # from q itself, for every method alike
        "q_rad": [float(v) for v in result.q],
        "iterations": result.iterations,
        "abs_err": result.abs_err,
        "position_error": result.residual,
        "converged": result.converged,
        "status": result.status.value,
        "branch": branch,
        "pitch_deg": None if result.pitch is None else math.degrees(result.pitch),
        "validated": result.validated,
    }
