"""The hybrid simulator: timed impulses, and the foot clearance against an independent DOP853
integration."""

from __future__ import annotations

import math

import pytest

SLOPE = 0.009


def test_timed_impulse_applies_at_that_time():
    from walker_ros.core.dynamics.terrain import SlopeProfile
    from walker_ros.core.gait.poincare import passive_gait
    from walker_ros.core.sim.hybrid_sim import WalkerSimulator

    g = passive_gait(SLOPE)
    terrain = SlopeProfile.constant(SLOPE)
    plain = WalkerSimulator.at_mid_stance(g.theta_dot_mid, g.phi_mid, g.phi_dot_mid, terrain)
    pushed = WalkerSimulator.at_mid_stance(g.theta_dot_mid, g.phi_mid, g.phi_dot_mid, terrain)
    pushed.schedule_impulse_at_time(0.3, 0.02)
    plain.start()
    pushed.start()
    plain.advance_to(0.3, 0.0)
    pushed.advance_to(0.3, 0.0)
    th = plain.state.theta
    # the impulse lands exactly at t = 0.3: theta' jumps by -J cos(theta - slope)
    assert pushed.state.theta == plain.state.theta
    expected = plain.state.theta_dot - 0.02 * math.cos(th - SLOPE)
    assert abs(pushed.state.theta_dot - expected) < 1e-15


def test_min_foot_clearance_matches_dop853_at_the_simulators_samples():
    """FootStrikeEvent.min_foot_clearance is defined on the simulator's sub-step samples (the least
    swing-foot height over the middle 90 % of the time the foot is ahead and above the ground).
    Evaluated on an independent DOP853 solution at the same sample times, it is the same number."""
    import numpy as np
    from scipy.integrate import solve_ivp

    from walker_ros.core.dynamics.integrator import DEFAULT_MAX_SUBSTEP
    from walker_ros.core.dynamics.terrain import SlopeProfile
    from walker_ros.core.gait.initial_state import mid_stance_swing_state
    from walker_ros.core.sim.hybrid_sim import FootStrikeEvent, WalkerSimulator

    slope, dt = 0.009, 0.0157
    td, ph, phd = mid_stance_swing_state(slope, None, 0.0005)
    sim = WalkerSimulator.at_mid_stance(td, ph, phd, SlopeProfile.constant(slope))
    sim.start()
    ticks, strike = 0, None
    while strike is None:
        ticks += 1
        strike = next(
            (e for e in sim.advance_to(ticks * dt, 0.0) if isinstance(e, FootStrikeEvent)), None
        )

    def rhs(_t, y):
        th, p, thd, _pd = y
        s = math.sin(th - slope)
        return [thd, y[3], s, math.sin(p) * (thd * thd - math.cos(th - slope)) + s]

    def lands(_t, y):
        return y[1] - 2 * y[0] if y[0] < -0.05 else -1.0

    lands.terminal, lands.direction = True, 1
    sol = solve_ivp(
        rhs,
        [0, 20],
        [0.0, ph, td, phd],
        "DOP853",
        rtol=1e-12,
        atol=1e-14,
        events=lands,
        dense_output=True,
    )
    t_strike = sol.t_events[0][0]
    assert strike.time == pytest.approx(t_strike, abs=1e-10)
    n = math.ceil(dt / DEFAULT_MAX_SUBSTEP - 1e-9)  # the simulator's equal sub-steps per tick
    t = np.array([i * dt + j * dt / n for i in range(ticks) for j in range(1, n + 1)])
    t = t[t < t_strike]
    th, p = sol.sol(t)[:2]
    ahead = (p < 0.0) & (p - 2.0 * th < 0.0)
    t, height = t[ahead], (np.cos(th) - np.cos(th - p))[ahead]
    span = t_strike - t[0]
    inner = (t >= t[0] + 0.05 * span) & (t <= t_strike - 0.05 * span)
    assert strike.min_foot_clearance == pytest.approx(height[inner].min(), abs=1e-10)
    assert strike.min_foot_clearance > 1e-3  # the passive swing foot clears the ground


def test_trace_buffer_holds_what_the_per_tick_arrays_held_in_order_as_it_grows():
    """The swing's samples, appended tick by tick past the buffer's first capacity, read back as
    the concatenation of the per-tick arrays (column 0 made the sample's time) - the same
    floats, so the strike's minima are unchanged; clear() starts the next swing empty."""
    import numpy as np

    from walker_ros.core.sim.hybrid_sim import TraceBuffer

    rng = np.random.default_rng(3)
    buf, raw = TraceBuffer(capacity=8), TraceBuffer(capacity=8)
    ticks = [(0.01 * i, rng.normal(size=(int(rng.integers(1, 7)), 5))) for i in range(40)]
    for t0, tr in ticks:
        buf.append(tr, t0)
        raw.append(tr)
    want = np.concatenate([tr for _, tr in ticks])
    want_t = np.concatenate([t0 + tr[:, 0] for t0, tr in ticks])
    assert len(buf) == len(want) > 8
    assert np.array_equal(buf.rows()[:, 1:], want[:, 1:])
    assert np.array_equal(buf.rows()[:, 0], want_t)
    assert np.array_equal(raw.rows(), want)
    buf.clear()
    assert len(buf) == 0 and buf.rows().shape == (0, 5)
    buf.append(ticks[0][1], 1.5)
    assert np.array_equal(buf.rows()[:, 0], 1.5 + ticks[0][1][:, 0])
