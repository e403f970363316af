"""An independent high-accuracy computation of the simplest walker's passive gait, for tests.

Written directly from the equations (Garcia et al. 1998) with scipy's DOP853 at tight tolerances
and its own event handling; it shares no code with walker_ros.core.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp


def _rhs(slope: float):
    def f(t, y):
        th, ph, thd, phd = y
        s = math.sin(th - slope)
        return [thd, phd, s, math.sin(ph) * (thd * thd - math.cos(th - slope)) + s]

    return f


def stride(x, slope: float, rtol: float = 1e-13):
    """Strike-to-strike map on (theta, theta_dot); returns (next, step_time, theta_dot_mid)."""
    th, thd = float(x[0]), float(x[1])
    y0 = [th, 2 * th, thd, (1 - math.cos(2 * th)) * thd]

    def strike(t, y):
        return y[1] - 2 * y[0] if y[0] < -0.05 else -1.0

    strike.terminal = True
    strike.direction = 1

    def mid(t, y):
        return y[0]

    mid.direction = -1
    sol = solve_ivp(
        _rhs(slope), [0, 20], y0, method="DOP853", rtol=rtol, atol=1e-15, events=(strike, mid)
    )
    ye = sol.y_events[0][0]
    thm, phm, thdm, _ = ye
    return (
        np.array([thm - phm, thdm * math.cos(phm)]),
        float(sol.t_events[0][0]),
        float(sol.y_events[1][0][2]),
    )


def fixed_point(slope: float, guess):
    x = np.array(guess, dtype=float)
    jac = np.eye(2)
    for _ in range(8):
        fx = stride(x, slope)[0]
        eps = 1e-6
        for j in range(2):
            d = np.zeros(2)
            d[j] = eps
            jac[:, j] = (stride(x + d, slope)[0] - stride(x - d, slope)[0]) / (2 * eps)
        x = x + np.linalg.solve(jac - np.eye(2), -(fx - x))
    _, t, td_mid = stride(x, slope)
    return x, t, np.linalg.eigvals(jac), td_mid


def one_step_state(state, slope: float, duration: float):
    """Integrate eq. 4 (no torque) for ``duration`` from (theta, theta_dot, phi, phi_dot)."""
    th, thd, ph, phd = state
    sol = solve_ivp(
        _rhs(slope), [0, duration], [th, ph, thd, phd], method="DOP853", rtol=1e-13, atol=1e-15
    )
    th, ph, thd, phd = sol.y[:, -1]
    return th, thd, ph, phd
