"""Fixed-step Runge-Kutta integration of the swing phase with event location.

Events are located to integration precision: when an event function changes sign over a sub-step,
the crossing is refined by re-integrating a single step of variable size from the sub-step start
(Illinois regula falsi on the step size), so the event lies on the discrete solution itself, not on
a sub-step boundary. Hip torque is constant over a call (zero-order hold of one control tick).

Events that carry a kernel ``code`` (the ones in ``events.py``) are integrated by the compiled
kernel of ``rk4_kernel.py``, the same algorithm operation for operation; any other event function
runs in the Python loop below.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import lru_cache
from typing import NamedTuple

import numpy as np

from walker_ros.core import rk4_kernel
from walker_ros.core.model import WalkerState

#: Largest sub-step in dimensionless time. With the classical RK4 this gives about 1e-12 global
#: error over one step of the walker (checked in test/test_integrator.py against DOP853 at 1e-13).
DEFAULT_MAX_SUBSTEP = 1.0 / 256.0

EventFunction = Callable[[WalkerState], float]


class Event(NamedTuple):
    """A zero crossing to watch: ``func`` rising through zero when ``direction`` > 0."""

    name: str
    func: EventFunction
    direction: int
    code: int | None = None  # rk4_kernel code of ``func``, if it is one of the coded events


class SegmentResult(NamedTuple):
    """Outcome of integrating up to a time or an event."""

    state: WalkerState
    elapsed: float
    event: str | None


def rk4_step(state: WalkerState, h: float, slope_rad: float, tau: float) -> WalkerState:
    """One classical fourth-order Runge-Kutta step of eq. 4 with constant hip torque."""
    th, thd, ph, phd = state
    sin, cos = math.sin, math.cos

    def acc(t: float, td: float, p: float) -> tuple[float, float]:
        s = sin(t - slope_rad)
        return s, sin(p) * (td * td - cos(t - slope_rad)) + s - tau

    a1, b1 = acc(th, thd, ph)
    h2 = 0.5 * h
    a2, b2 = acc(th + h2 * thd, thd + h2 * a1, ph + h2 * phd)
    thd2, phd2 = thd + h2 * a1, phd + h2 * b1
    a3, b3 = acc(th + h2 * thd2, thd + h2 * a2, ph + h2 * phd2)
    thd3, phd3 = thd + h2 * a2, phd + h2 * b2
    a4, b4 = acc(th + h * thd3, thd + h * a3, ph + h * phd3)
    thd4, phd4 = thd + h * a3, phd + h * b3
    h6 = h / 6.0
    return WalkerState(
        th + h6 * (thd + 2.0 * thd2 + 2.0 * thd3 + thd4),
        thd + h6 * (a1 + 2.0 * a2 + 2.0 * a3 + a4),
        ph + h6 * (phd + 2.0 * phd2 + 2.0 * phd3 + phd4),
        phd + h6 * (b1 + 2.0 * b2 + 2.0 * b3 + b4),
    )


def _crosses(g0: float, g1: float, direction: int) -> bool:
    if direction > 0:
        return g0 < 0.0 <= g1
    if direction < 0:
        return g0 > 0.0 >= g1
    return (g0 < 0.0 <= g1) or (g0 > 0.0 >= g1)


def _refine(
    start: WalkerState,
    h: float,
    g0: float,
    g1: float,
    func: EventFunction,
    slope_rad: float,
    tau: float,
) -> tuple[float, WalkerState]:
    """Find the step size s in (0, h] at which ``func`` of one RK4 step from ``start`` is zero."""
    lo, hi, glo, ghi = 0.0, h, g0, g1
    side = 0
    s, st = h, rk4_step(start, h, slope_rad, tau)
    for _ in range(80):
        s = (lo * ghi - hi * glo) / (ghi - glo) if ghi != glo else 0.5 * (lo + hi)
        if not lo < s < hi:
            s = 0.5 * (lo + hi)
        st = rk4_step(start, s, slope_rad, tau)
        gs = func(st)
        if gs == 0.0 or hi - lo <= 4e-16 * max(1.0, h):
            break
        if (gs < 0.0) == (glo < 0.0):
            lo, glo = s, gs
            if side == -1:
                ghi *= 0.5
            side = -1
        else:
            hi, ghi = s, gs
            if side == 1:
                glo *= 0.5
            side = 1
        if abs(gs) < 1e-15:
            break
    return s, st


def integrate(
    state: WalkerState,
    duration: float,
    slope_rad: float,
    tau: float,
    events: tuple[Event, ...] = (),
    max_substep: float = DEFAULT_MAX_SUBSTEP,
    observer: Callable[[float, WalkerState], None] | None = None,
) -> SegmentResult:
    """Integrate eq. 4 for ``duration`` or until the first event, whichever comes first.

    Sub-steps are equal, at most ``max_substep`` long, so a call over one control tick is
    reproducible bit for bit. Returns the state, the time elapsed and the event name (or None).
    ``observer(elapsed, state)``, when given, sees the state at every sub-step end.
    """
    if duration <= 0.0:
        return SegmentResult(state, 0.0, None)
    args = _kernel_args(events)
    if args is not None:
        res, trace = _compiled(
            state, duration, slope_rad, tau, events, max_substep, observer is not None, args
        )
        if observer is not None:
            for e, th, thd, ph, phd in trace.tolist():
                observer(e, WalkerState(th, thd, ph, phd))
        return res
    return integrate_python(state, duration, slope_rad, tau, events, max_substep, observer)


@lru_cache(maxsize=256)
def _kernel_args(events: tuple[Event, ...]) -> tuple[tuple[int, ...], tuple[int, ...]] | None:
    """The kernel's (codes, directions) for ``events``, or None if one of them has no code."""
    if not rk4_kernel.AVAILABLE or any(ev.code is None for ev in events):
        return None
    if not events:
        return (rk4_kernel.NONE,), (1,)
    return tuple(ev.code for ev in events), tuple(ev.direction for ev in events)  # type: ignore[misc]


def _compiled(state, duration, slope_rad, tau, events, max_substep, record, args):
    codes, dirs = args
    th, thd, ph, phd, elapsed, hit, trace = rk4_kernel.integrate(  # type: ignore[call-arg]
        *state, duration, slope_rad, tau, codes, dirs, max_substep, record
    )
    name = events[hit].name if hit >= 0 else None
    return SegmentResult(WalkerState(th, thd, ph, phd), elapsed, name), trace


def integrate_traced(
    state: WalkerState,
    duration: float,
    slope_rad: float,
    tau: float,
    events: tuple[Event, ...] = (),
    max_substep: float = DEFAULT_MAX_SUBSTEP,
) -> tuple[SegmentResult, np.ndarray]:
    """``integrate``, plus the rows (elapsed, theta, theta_dot, phi, phi_dot) after every completed
    sub-step (what ``observer`` would see) as one array."""
    args = _kernel_args(events)
    if duration > 0.0 and args is not None:
        return _compiled(state, duration, slope_rad, tau, events, max_substep, True, args)
    rows: list[tuple[float, ...]] = []
    res = integrate_python(
        state, duration, slope_rad, tau, events, max_substep, lambda e, s: rows.append((e, *s))
    )
    return res, np.array(rows, dtype=float).reshape(-1, 5)


def integrate_python(
    state: WalkerState,
    duration: float,
    slope_rad: float,
    tau: float,
    events: tuple[Event, ...] = (),
    max_substep: float = DEFAULT_MAX_SUBSTEP,
    observer: Callable[[float, WalkerState], None] | None = None,
) -> SegmentResult:
    """``integrate`` in plain Python, for any event functions (the reference of the kernel)."""
    if duration <= 0.0:
        return SegmentResult(state, 0.0, None)
    n = max(1, math.ceil(duration / max_substep - 1e-9))
    h = duration / n
    g_prev = [ev.func(state) for ev in events]
    elapsed = 0.0
    for i in range(n):
        nxt = rk4_step(state, h, slope_rad, tau)
        g_next = [ev.func(nxt) for ev in events]
        hit: tuple[float, WalkerState, str] | None = None
        for j, ev in enumerate(events):
            if _crosses(g_prev[j], g_next[j], ev.direction):
                s, st = _refine(state, h, g_prev[j], g_next[j], ev.func, slope_rad, tau)
                if hit is None or s < hit[0]:  # the earliest of several crossings wins
                    hit = (s, st, ev.name)
        if hit is not None:
            return SegmentResult(hit[1], elapsed + hit[0], hit[2])
        g_prev = g_next
        state = nxt
        elapsed = duration if i == n - 1 else elapsed + h
        if observer is not None:
            observer(elapsed, state)
    return SegmentResult(state, elapsed, None)
