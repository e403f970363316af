"""Compiled kernel of the swing-phase integrator (numba): RK4 of eq. 4 plus event location.

The same algorithm as the pure-Python loop in ``integrator.py``, operation for operation, for the
events the simulator and the controllers use, named by code (``events.KERNEL_CODES``). The
simulator and the swing controller integrate every control tick, several times per tick in the
controller's torque refinement; compiled, one tick costs about a microsecond instead of tens, which
is what lets the ROS lockstep loop run near the speed of bare message passing.

numba compiles on first use and caches the machine code next to this file (``__pycache__``);
``make setup`` fills the cache (``python -m walker_ros.core.rk4_kernel``). Without numba, or with
``WALKER_ROS_JIT=0``, ``integrator.py`` uses its Python loop (tested bit-identical).
"""

from __future__ import annotations

import math
import os

import numpy as np

# Event codes (see events.KERNEL_CODES): what the kernel evaluates for each.
MID_STANCE = 0  # -theta
SWING_FOOT_CONTACT = 1  # phi - 2 theta
FELL_BACKWARD = 2  # theta_dot
HIP_DOWN = 3  # -theta - THETA_FALL_RAD
FLIGHT = 4  # theta_dot^2 - cos(theta - slope)
NONE = -1  # padding: no event

THETA_FALL_RAD = 1.2  # events.THETA_FALL_RAD (checked equal in the tests)

try:
    if os.environ.get("WALKER_ROS_JIT", "1") == "0":
        raise ImportError("disabled by WALKER_ROS_JIT=0")
    from numba import njit

    AVAILABLE = True
except ImportError:  # the Python loop of integrator.py is used instead
    AVAILABLE = False

    def njit(*_args, **_kwargs):  # type: ignore[no-redef]
        return lambda f: f


@njit(cache=True, nogil=True)
def rk4(th, thd, ph, phd, h, slope, tau):  # pragma: no cover - compiled
    """One RK4 step of eq. 4 with constant hip torque (same operations as integrator.rk4_step)."""
    s = math.sin(th - slope)
    a1, b1 = s, math.sin(ph) * (thd * thd - math.cos(th - slope)) + s - tau
    h2 = 0.5 * h
    t2, td2, p2 = th + h2 * thd, thd + h2 * a1, ph + h2 * phd
    s = math.sin(t2 - slope)
    a2, b2 = s, math.sin(p2) * (td2 * td2 - math.cos(t2 - slope)) + s - tau
    thd2, phd2 = thd + h2 * a1, phd + h2 * b1
    t3, td3, p3 = th + h2 * thd2, thd + h2 * a2, ph + h2 * phd2
    s = math.sin(t3 - slope)
    a3, b3 = s, math.sin(p3) * (td3 * td3 - math.cos(t3 - slope)) + s - tau
    thd3, phd3 = thd + h2 * a2, phd + h2 * b2
    t4, td4, p4 = th + h * thd3, thd + h * a3, ph + h * phd3
    s = math.sin(t4 - slope)
    a4, b4 = s, math.sin(p4) * (td4 * td4 - math.cos(t4 - slope)) + s - tau
    thd4, phd4 = thd + h * a3, phd + h * b3
    h6 = h / 6.0
    return (
        th + h6 * (thd + 2.0 * thd2 + 2.0 * thd3 + thd4),
        thd + h6 * (a1 + 2.0 * a2 + 2.0 * a3 + a4),
        ph + h6 * (phd + 2.0 * phd2 + 2.0 * phd3 + phd4),
        phd + h6 * (b1 + 2.0 * b2 + 2.0 * b3 + b4),
    )


@njit(cache=True, nogil=True)
def event_value(code, th, thd, ph, phd, slope):  # pragma: no cover - compiled
    if code == MID_STANCE:
        return -th
    if code == SWING_FOOT_CONTACT:
        return ph - 2.0 * th
    if code == FELL_BACKWARD:
        return thd
    if code == HIP_DOWN:
        return -th - THETA_FALL_RAD
    if code == FLIGHT:
        return thd * thd - math.cos(th - slope)
    return -1.0  # NONE never crosses


@njit(cache=True, nogil=True)
def crosses(g0, g1, direction):  # pragma: no cover - compiled
    if direction > 0:
        return g0 < 0.0 <= g1
    if direction < 0:
        return g0 > 0.0 >= g1
    return (g0 < 0.0 <= g1) or (g0 > 0.0 >= g1)


@njit(cache=True, nogil=True)
def locate(th, thd, ph, phd, h, g0, g1, code, slope, tau):  # pragma: no cover - compiled
    """Step size in (0, h] at which the event of one RK4 step from the start is zero (Illinois
    regula falsi; integrator._refine)."""
    lo, hi, glo, ghi = 0.0, h, g0, g1
    side = 0
    s = h
    st = rk4(th, thd, ph, phd, h, slope, tau)
    for _ in range(80):
        s = (lo * ghi - hi * glo) / (ghi - glo) if ghi != glo else 0.5 * (lo + hi)
        if not lo < s < hi:
            s = 0.5 * (lo + hi)
        st = rk4(th, thd, ph, phd, s, slope, tau)
        gs = event_value(code, st[0], st[1], st[2], st[3], slope)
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


@njit(cache=True, nogil=True)
def integrate(th, thd, ph, phd, duration, slope, tau, codes, directions, max_substep, record):
    """integrator.integrate for coded events. Returns (theta, theta_dot, phi, phi_dot, elapsed,
    index of the event that ended the segment or -1, sub-step trace) - the trace rows are
    (elapsed, theta, theta_dot, phi, phi_dot) after each completed sub-step when ``record``."""
    n = max(1, math.ceil(duration / max_substep - 1e-9))
    h = duration / n
    m = len(codes)
    g_prev = np.empty(m)
    g_next = np.empty(m)
    for j in range(m):
        g_prev[j] = event_value(codes[j], th, thd, ph, phd, slope)
    trace = np.empty((n if record else 0, 5))
    elapsed = 0.0
    for i in range(n):
        nxt = rk4(th, thd, ph, phd, h, slope, tau)
        for j in range(m):
            g_next[j] = event_value(codes[j], nxt[0], nxt[1], nxt[2], nxt[3], slope)
        hit = -1
        hit_s = 0.0
        hit_st = nxt
        for j in range(m):
            if crosses(g_prev[j], g_next[j], directions[j]):
                s, st = locate(th, thd, ph, phd, h, g_prev[j], g_next[j], codes[j], slope, tau)
                if hit < 0 or s < hit_s:  # the earliest of several crossings wins
                    hit, hit_s, hit_st = j, s, st
        if hit >= 0:
            return (
                hit_st[0],
                hit_st[1],
                hit_st[2],
                hit_st[3],
                elapsed + hit_s,
                hit,
                trace[:i],
            )
        for j in range(m):
            g_prev[j] = g_next[j]
        th, thd, ph, phd = nxt
        elapsed = duration if i == n - 1 else elapsed + h
        if record:
            trace[i, 0] = elapsed
            trace[i, 1] = th
            trace[i, 2] = thd
            trace[i, 3] = ph
            trace[i, 4] = phd
    return th, thd, ph, phd, elapsed, -1, trace


def prepare() -> None:
    """Load every compiled kernel now (from the cache, compiling if there is none), so that the
    first control tick is not the one that pays for it (~0.2 s: 40 late ticks in realtime)."""
    if not AVAILABLE:
        return
    from walker_ros.core import swing_control

    for codes in (
        (NONE,),
        (SWING_FOOT_CONTACT,),
        (MID_STANCE,),
        (MID_STANCE, FELL_BACKWARD),
        (SWING_FOOT_CONTACT, FELL_BACKWARD, HIP_DOWN),
        (MID_STANCE, FELL_BACKWARD, FLIGHT),
        (SWING_FOOT_CONTACT, FELL_BACKWARD, FLIGHT, HIP_DOWN),
    ):
        for record in (False, True):
            integrate(
                0.1, -0.3, 0.2, -0.1, 0.01, 0.009, 0.0, codes, (1,) * len(codes), 0.004, record
            )
    swing_control.refine_torque(
        -0.05, -0.35, -0.1, -0.5, 0.0157, 0.009, 0.0, -0.11, -0.3, 500.0, 0.004
    )


if __name__ == "__main__":  # python -m walker_ros.core.rk4_kernel: warm the compile cache
    import time

    t0 = time.perf_counter()
    prepare()
    state = "compiled kernels ready" if AVAILABLE else "no numba: Python loop in use"
    print(f"walker_ros: {state} ({time.perf_counter() - t0:.1f} s)")
