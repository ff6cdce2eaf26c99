"""``rrrr-pin path --time``: the joint limits from ``--vmax``/``--amax`` or the robot, and the timed path.

Limits are taken and checked in the user's units (deg/s, deg/s^2), then handed to
:func:`rrrr_pin.path.time_path` in radians.
"""

from __future__ import annotations

import math

from ..errors import InvalidInput

__all__ = ["timed_path", "limits_deg", "SMALLEST_RATE", "MAX_SPREAD"]

SMALLEST_RATE = 1e-300
"""The smallest joint speed [deg/s] or acceleration [deg/s^2] ``--time`` takes: below it (``--vmax 1e-320``, a
subnormal number) the conversion to radians loses the digits and the duration is inf s."""
MAX_SPREAD = 1e100
"""The most the values of one of ``--vmax``/``--amax`` may differ (largest / smallest: a hundred decades): over
it, the time parametrisation's arithmetic breaks (``--vmax 1e-300 1e300 1 1``)."""


def timed_path(args, robot, solution):
    """The TimedPath of --time (None without it); limits from --vmax/--amax [deg/s, deg/s^2] or the URDF."""
    if not args.time:
        return None
    from ..path.timing import default_limits, time_path

    model = robot.model
    if model.nq != model.nv:
        raise InvalidInput("--time", robot.source, "needs joints of one coordinate each (revolute or prismatic)")
    vmax_deg, amax_deg = limits_deg(args, model)
    vmax, amax = default_limits(model, vmax=[math.radians(v) for v in vmax_deg],
                                amax=[math.radians(a) for a in amax_deg])
    return time_path(solution, vmax=vmax, amax=amax)


def limits_deg(args, model) -> tuple[list[float], list[float]]:
    """(vmax [deg/s], amax [deg/s^2]) per joint: --vmax/--amax or the defaults, checked in the user's units."""
    from ..path.timing import DEFAULT_ACCEL_TIME, default_limits

    nv = model.nv
    for name in ("vmax", "amax"):
        given = getattr(args, name)
        if given is not None and len(given) not in (1, nv):
            raise InvalidInput(f"--{name}", given, f"must be one number or {nv}, one per joint")
    if args.vmax is None:
        vmax, what = [math.degrees(v) for v in default_limits(model)[0]], "the URDF's velocity limit"
    else:
        vmax, what = [float(v) for v in args.vmax] * (nv if len(args.vmax) == 1 else 1), "--vmax"
    if args.amax is None:
        amax, how = [v / DEFAULT_ACCEL_TIME for v in vmax], f"--amax (default vmax / {DEFAULT_ACCEL_TIME:g} s)"
    else:
        amax, how = [float(a) for a in args.amax] * (nv if len(args.amax) == 1 else 1), "--amax"
    for label, values, unit in ((what, vmax, "deg/s"), (how, amax, "deg/s^2")):
        bad = [v for v in values if not (math.isfinite(v) and v > 0.0)]
        if bad:
            raise InvalidInput(label, [float(v) for v in values], f"must be finite and > 0 {unit} (got {bad[0]:g})")
        if min(values) < SMALLEST_RATE:
            raise InvalidInput(label, [float(v) for v in values], f"must be >= {SMALLEST_RATE:g} {unit} "
                               f"(got {min(values):g} {unit})")
        if math.log10(max(values)) - math.log10(min(values)) > math.log10(MAX_SPREAD):
            decades = math.log10(max(values)) - math.log10(min(values))
            raise InvalidInput(label, [float(v) for v in values], f"spans {decades:.0f} "
                               f"decades ({min(values):g} to {max(values):g} {unit}); at most "
                               f"{math.log10(MAX_SPREAD):.0f} are taken")
    return vmax, amax
