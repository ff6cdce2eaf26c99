"""Compiled twins of the numeric kernels, from one source: plain Python functions, compiled by numba on demand.

A function marked :func:`kernel` stays an ordinary Python function (its own pure twin: no
compiler is imported when the package is). :func:`compiled` compiles every marked function
once per process with numba (``njit``, cached on disk), each calling the others' compiled
forms, and returns them as attributes of one namespace; None where numba is not installed.
So there is one source of each kernel, and start-up pays nothing until a compiled kernel is
asked for. A kernel may use only what numba compiles: floats, ints, bools, tuples, numpy
arrays, ``math`` and other kernels (called by their plain names).
"""

from __future__ import annotations

import importlib.util
import threading
import types

__all__ = ["kernel", "compiled", "available"]

_REGISTRY: dict[str, types.FunctionType] = {}
_LOCK = threading.Lock()
_STATE: dict[str, object] = {}


def kernel(fn: types.FunctionType) -> types.FunctionType:
    """Mark ``fn`` as a kernel (returned unchanged); kernel names are unique across the package."""
    if _REGISTRY.setdefault(fn.__name__, fn) is not fn:
        raise RuntimeError(f"two kernels are named {fn.__name__!r}")
    return fn


def available() -> bool:
    """Whether numba can be imported (without importing it)."""
    return importlib.util.find_spec("numba") is not None


def compiled() -> types.SimpleNamespace | None:
    """The compiled kernels (numba dispatchers by name), made once per process; None without numba."""
    done = _STATE.get("kernels")
    if done is not None or "kernels" in _STATE:
        return done
    with _LOCK:
        if "kernels" in _STATE:
            return _STATE["kernels"]
        if not available():
            _STATE["kernels"] = None
            return None
        import numba

        spaces: dict[str, dict] = {}
        jitted = {}
        for name, fn in _REGISTRY.items():
            space = spaces.setdefault(fn.__module__, dict(fn.__globals__))
            clone = types.FunctionType(fn.__code__, space, name, fn.__defaults__, fn.__closure__)
            clone.__qualname__, clone.__module__ = fn.__qualname__, fn.__module__
            jitted[name] = numba.njit(cache=True, nogil=True)(clone)
        for space in spaces.values():  # each clone calls the others' compiled forms
            for name, dispatcher in jitted.items():
                if name in space:
                    space[name] = dispatcher
        _STATE["kernels"] = types.SimpleNamespace(**jitted)
    return _STATE["kernels"]
