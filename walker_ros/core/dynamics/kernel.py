"""The swing-phase integrator kernel: classical RK4 of eq. 4 with event location (numba).

Events are located to integration precision: when a guard changes sign over a sub-step, the
crossing is refined by re-integrating one step of variable size from the sub-step start (Illinois
regula falsi on the step size), so the event lies on the discrete solution itself, not on a
sub-step boundary. The hip torque is constant over a call (zero-order hold of one control tick).

The simulator and the swing controller integrate every control tick, several times per tick in
the controller's torque refinement; compiled, a tick costs about a microsecond instead of tens,
which is what lets the ROS lockstep loop run near the speed of bare message passing. Without
numba the same functions run interpreted (``jit.py``). ``test/reference_rk4.py`` is an
independent plain-Python transcription of the same algorithm; the tests hold the two bit-identical.
"""

from __future__ import annotations

import math

import numpy as np

from walker_ros.core.dynamics import roots
from walker_ros.core.dynamics.guards import crosses, event_value
from walker_ros.core.dynamics.jit import AVAILABLE, njit
from walker_ros.core.dynamics.swing_dynamics import swing_accelerations


@njit(cache=True, nogil=True)
def rk4(th, thd, ph, phd, h, slope, tau):  # pragma: no cover - compiled
    """One classical fourth-order Runge-Kutta step of eq. 4 with constant hip torque."""
    a1, b1 = swing_accelerations(th, thd, ph, slope, tau)
    h2 = 0.5 * h
    a2, b2 = swing_accelerations(th + h2 * thd, thd + h2 * a1, ph + h2 * phd, slope, tau)
    thd2, phd2 = thd + h2 * a1, phd + h2 * b1
    a3, b3 = swing_accelerations(th + h2 * thd2, thd + h2 * a2, ph + h2 * phd2, slope, tau)
    thd3, phd3 = thd + h2 * a2, phd + h2 * b2
    a4, b4 = swing_accelerations(th + h * thd3, thd + h * a3, ph + h * phd3, slope, tau)
    thd4, phd4 = thd + h * a3, phd + h * b3
    h6 = h / 6.0
    return (
        th + h6 * (thd + 2.0 * thd2 + 2.0 * thd3 + thd4),
        thd + h6 * (a1 + 2.0 * a2 + 2.0 * a3 + a4),
        ph + h6 * (phd + 2.0 * phd2 + 2.0 * phd3 + phd4),
        phd + h6 * (b1 + 2.0 * b2 + 2.0 * b3 + b4),
    )


@njit(cache=True, nogil=True)
def locate(th, thd, ph, phd, h, g0, g1, code, slope, tau, st_h):  # pragma: no cover - compiled
    """Step size in (0, h] at which the guard ``code`` of one RK4 step from the start is zero
    (Illinois regula falsi: ``roots.trial``, ``roots.narrow``), and the state there; ``st_h``
    is the state after the whole step ``h``."""
    b = (0.0, h, g0, g1, 0)
    s, st = h, st_h
    for _ in range(80):
        s = roots.trial(b)
        st = rk4(th, thd, ph, phd, s, slope, tau)
        gs = event_value(code, st[0], st[1], st[2], st[3], slope)
        b, done = roots.narrow(b, s, gs, 4e-16 * max(1.0, h), 1e-15)
        if done:
            break
    return s, st


@njit(cache=True, nogil=True)
def integrate(th, thd, ph, phd, duration, slope, tau, codes, directions, max_substep, record):
    """Integrate eq. 4 for ``duration`` or until the first of the guards ``codes`` crosses.

    Sub-steps are equal, at most ``max_substep`` long, so a call over one control tick is
    reproducible bit for bit. Returns (theta, theta_dot, phi, phi_dot, elapsed, index of the event
    that ended the segment or -1, sub-step trace); the trace rows are (elapsed, theta, theta_dot,
    phi, phi_dot) after each completed sub-step when ``record``."""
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
                s, st = locate(th, thd, ph, phd, h, g_prev[j], g_next[j], codes[j], slope, tau, nxt)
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
    """Load this module's compiled functions now (from the cache, compiling if there is none), for
    every event set the package integrates, so that the first control tick does not pay for it
    (~0.2 s: 40 late ticks in realtime)."""
    if not AVAILABLE:
        return
    from walker_ros.core.dynamics import guards as g

    for codes in (
        (g.NONE,),
        (g.SWING_FOOT_CONTACT,),
        (g.MID_STANCE,),
        (g.MID_STANCE, g.FELL_BACKWARD),
        (g.SWING_FOOT_CONTACT, g.FELL_BACKWARD, g.HIP_DOWN),
        (g.MID_STANCE, g.FELL_BACKWARD, g.FLIGHT),
        (g.SWING_FOOT_CONTACT, g.FELL_BACKWARD, g.FLIGHT, g.HIP_DOWN),
    ):
        for record in (False, True):
            integrate(
                0.1, -0.3, 0.2, -0.1, 0.01, 0.009, 0.0, codes, (1,) * len(codes), 0.004, record
            )
    swing_accelerations(0.0, -0.3, 0.1, 0.009, 0.0)
    from walker_ros.core.dynamics.energy import hip_work_parts_of_trace  # the sim's every tick

    hip_work_parts_of_trace(1.0, 0.0, np.zeros((2, 5)), 0.1)


if __name__ == "__main__":  # python -m walker_ros.core.dynamics.kernel: warm the compile cache
    import time

    t0 = time.perf_counter()
    prepare()
    state = "compiled kernels ready" if AVAILABLE else "no numba: interpreted kernels in use"
    print(f"walker_ros: {state} ({time.perf_counter() - t0:.1f} s)")
