"""Vectorised float64 sine and cosine in plain numpy, for the batch solver's hot loop.

Why this exists: numpy 2.4's float64 ``np.sin`` / ``np.cos`` are not SIMD-vectorised on
our CPUs (x86-64 with AVX-512): they call the scalar libm once per element, about
12 ns each, while a numpy multiply costs well under 0.3 ns per element. In
:mod:`rrrr_pin.ik.batch` the four sin/cos pairs per target and iteration were two thirds
of the run time. :func:`sincos` computes both functions of the same angles with ~50
whole-array numpy operations (all SIMD), sharing one range reduction:

* range reduction ``x = k pi/2 + r``, ``|r| <= pi/4``: ``k`` is rounded with the
  1.5 * 2^52 trick (whose low mantissa bits then hold ``k mod 4``), ``r`` by a three-part
  Cody-Waite subtraction (the first two parts of pi/2 have 33 significant bits, so
  ``k * C1`` and ``k * C2`` are exact for ``|k| < 2^20``);
* sin and cos of ``r`` by the fdlibm minimax polynomials (degree 13 and 14);
* the quadrant ``k mod 4`` (swap sin/cos, flip signs) by integer bit operations on the
  float64 bit patterns, without boolean indexing or ``np.where``.

Accuracy: within 2 ulp of ``np.sin`` / ``np.cos`` for ``|x| <= 1e6`` rad (the tests check
this on random and edge values), except within ~1e-12 rad of a multiple of pi/2 at large
``|x|``, where the result (there close to 0) keeps an absolute error below 1e-28.
Beyond ``|x| = 1e6`` the error grows; NaN and +-inf give NaN; the sign of a zero result
is not kept (``sincos(-0.0)`` gives sin = +0.0).
"""

from __future__ import annotations

import numpy as np

__all__ = ["MAX_ACCURATE", "sincos", "sincos_into"]

MAX_ACCURATE = 1e6
"""rad: |x| up to which :func:`sincos` is accurate to a couple of ulp."""

_TWO_OVER_PI = 0.63661977236758134308
_MAGIC = 6755399441055744.0  # 1.5 * 2^52: x + MAGIC rounds x to an integer in the low bits
# pi/2 = _C1 + _C2 + _C3 (33 + 33 + 53 significant bits).
_C1 = 1.57079632673412561417e00
_C2 = 6.07710050630396597660e-11
_C3 = 2.02226624879595063154e-21
# fdlibm __kernel_sin / __kernel_cos minimax coefficients on [-pi/4, pi/4].
_S1 = -1.66666666666666324348e-01
_S2 = 8.33333333332248946124e-03
_S3 = -1.98412698298579493134e-04
_S4 = 2.75573137070700676789e-06
_S5 = -2.50507602534068634195e-08
_S6 = 1.58969099521155010221e-10
_K1 = 4.16666666666666019037e-02
_K2 = -1.38888888888741095749e-03
_K3 = 2.48015872894767294178e-05
_K4 = -2.75573143513906633035e-07
_K5 = 2.08757232129817482790e-09
_K6 = -1.13596475577881948265e-11


def sincos_into(
    x: np.ndarray, sin_out: np.ndarray, cos_out: np.ndarray, scratch: np.ndarray, *, precise: bool = True
) -> None:
    """Sin and cos of the angles ``x`` [rad] into ``sin_out`` and ``cos_out``, allocating nothing.

    ``precise=False`` drops the third part of pi/2 in the range reduction (two fewer
    array operations): the absolute error then grows to ~2e-21 |x| (1e-15 at |x| = 5e5),
    and the ulp bound no longer holds near the zeros; fine where absolute accuracy is
    what counts (the batch solver's FK).

    All arguments are C-contiguous float64 arrays: ``x``, ``sin_out`` and ``cos_out`` of
    the same shape (distinct from one another), ``scratch`` of shape (4, x.size). For the
    hot loop of :mod:`rrrr_pin.ik.batch`; :func:`sincos` is the checked, allocating form.
    """
    x = x.reshape(-1)
    s = sin_out.reshape(-1)
    c = cos_out.reshape(-1)
    t, k, r, w = scratch
    np.multiply(x, _TWO_OVER_PI, out=t)
    t += _MAGIC  # now t == MAGIC + k exactly, k = rint(x 2/pi); its low bits are k mod 4
    np.subtract(t, _MAGIC, out=k)
    np.multiply(k, _C1, out=w)
    np.subtract(x, w, out=r)
    np.multiply(k, _C2, out=w)
    r -= w
    if precise:
        np.multiply(k, _C3, out=w)
        r -= w
    z = k  # k is no longer needed
    np.multiply(r, r, out=z)
    # sin r = r + r z (S1 + z (S2 + ... + z S6))
    np.multiply(z, _S6, out=s)
    for coeff in (_S5, _S4, _S3, _S2, _S1):
        s += coeff
        s *= z
    s *= r
    s += r
    # cos r = 1 + z (-1/2 + z (K1 + ... + z K6))
    np.multiply(z, _K6, out=c)
    for coeff in (_K5, _K4, _K3, _K2, _K1, -0.5):
        c += coeff
        c *= z
    c += 1.0
    # Quadrant q = k mod 4: (sin, cos) of x = (s, c), (c, -s), (-s, -c), (-c, s).
    bits = t.view(np.int64)
    b0 = r.view(np.int64)
    np.left_shift(bits, 63, out=b0)  # sign bit <- bit 0 of q
    swap = w.view(np.int64)
    np.right_shift(b0, 63, out=swap)  # all ones where q is odd
    diff = z.view(np.int64)
    s_bits = s.view(np.int64)
    c_bits = c.view(np.int64)
    np.bitwise_xor(s_bits, c_bits, out=diff)
    diff &= swap  # s ^ diff, c ^ diff swap the two where q is odd
    np.right_shift(bits, 1, out=bits)
    np.left_shift(bits, 63, out=bits)  # sign bit <- bit 1 of q: the sign of sin
    b0 ^= bits  # sign bit <- bit 0 xor bit 1 of q: the sign of cos
    bits ^= diff
    b0 ^= diff
    s_bits ^= bits
    c_bits ^= b0


def sincos(x) -> tuple[np.ndarray, np.ndarray]:
    """(sin x, cos x) of angles ``x`` [rad] (any shape; float64 results of that shape).

    Accurate to ~2 ulp for ``|x| <= MAX_ACCURATE`` (see the module docstring).
    """
    x = np.asarray(x, dtype=np.float64)
    x = np.ascontiguousarray(x).reshape(x.shape)  # ascontiguousarray alone makes 0-d into 1-d
    s = np.empty_like(x)
    c = np.empty_like(x)
    with np.errstate(invalid="ignore", over="ignore"):  # NaN / inf propagate as NaN
        sincos_into(x, s, c, np.empty((4, x.size)))
    return s, c
