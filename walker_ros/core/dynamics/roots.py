"""The one root finder of the package: Illinois regula falsi on a bracketing interval.

Regula falsi takes the secant's zero of the bracket as the next trial; when the same end of the
bracket is kept twice in a row, the Illinois modification halves the function value at that end,
so the bracket shrinks from both sides and convergence is superlinear instead of one-sided.

The method is two compiled steps, ``trial`` (the next point) and ``narrow`` (the bracket after
the value there, and whether to stop), so that a compiled caller runs its own three-line loop
around its own function (the kernel's event location, ``kernel.locate``: numba cannot cache a
function that takes another compiled function calling others as an argument), and ``illinois``
is that loop for a Python callable (the continuation's test-function zeros).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from walker_ros.core.dynamics.jit import njit

#: (lo, hi, f_lo, f_hi, side): the bracket, the function's values at its ends, and which end the
#: last trial replaced (-1 lo, 1 hi, 0 none yet)
Bracket = tuple[float, float, float, float, int]


@njit(cache=True, nogil=True)
def trial(b):  # pragma: no cover - compiled
    """The next trial point in the bracket ``b``: the secant's zero, or the midpoint when that
    is not inside."""
    lo, hi, f_lo, f_hi, _ = b
    x = (lo * f_hi - hi * f_lo) / (f_hi - f_lo) if f_hi != f_lo else 0.5 * (lo + hi)
    if not lo < x < hi:
        x = 0.5 * (lo + hi)
    return x


@njit(cache=True, nogil=True)
def narrow(b, x, fx, x_tol, f_tol):  # pragma: no cover - compiled
    """The bracket after the value ``fx`` at the trial ``x``, and whether to stop there: at an
    exact zero, when the bracket was at most ``x_tol`` wide, or when ``|fx| < f_tol``."""
    lo, hi, f_lo, f_hi, side = b
    if fx == 0.0 or hi - lo <= x_tol:
        return b, True
    if (fx < 0.0) == (f_lo < 0.0):
        lo, f_lo = x, fx
        if side == -1:
            f_hi *= 0.5
        side = -1
    else:
        hi, f_hi = x, fx
        if side == 1:
            f_lo *= 0.5
        side = 1
    return (lo, hi, f_lo, f_hi, side), abs(fx) < f_tol


def illinois(
    f: Callable[[float], tuple[float, Any]],
    lo: float,
    hi: float,
    f_lo: float,
    f_hi: float,
    out_hi: Any,
    max_iter: int,
    x_tol: float,
    f_tol: float,
) -> tuple[float, Any]:
    """The zero of ``f(x)[0]`` in [lo, hi] (``f_lo``, ``f_hi``: its values at the ends, of
    opposite signs); ``f`` returns ``(value, payload)``, e.g. what the value was computed from.
    Returns ``(x, payload)`` of the last trial (``(hi, out_hi)`` if ``max_iter`` is 0)."""
    b: Bracket = (lo, hi, f_lo, f_hi, 0)
    x, out = hi, out_hi
    for _ in range(max_iter):
        x = trial(b)
        fx, out = f(x)
        b, done = narrow(b, x, fx, x_tol, f_tol)
        if done:
            break
    return x, out
