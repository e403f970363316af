"""Swing phase, events and impact map against independent computations."""

import itertools
import math

import pytest
from reference_dop853 import one_step_state

from walker_ros.core.impact import heel_strike, hip_impulse
from walker_ros.core.integrator import Event, integrate
from walker_ros.core.model import WalkerState, stance_energy
from walker_ros.core.poincare import passive_step, post_strike_state

SLOPE = 0.009
START = post_strike_state(0.20031090049483, -0.19983247291764)


def test_rk4_swing_matches_dop853_over_a_step():
    res = integrate(START, 3.5, SLOPE, 0.0)
    ref = one_step_state(START, SLOPE, 3.5)
    for a, b in zip(res.state, ref, strict=True):
        assert abs(a - b) < 1e-10


def test_energy_conserved_during_passive_swing():
    e0 = stance_energy(START.theta, START.theta_dot, SLOPE)
    energies = []

    def observe(_t, s):
        energies.append(stance_energy(s.theta, s.theta_dot, SLOPE))

    integrate(START, 3.8, SLOPE, 0.0, observer=observe)
    assert len(energies) > 900
    assert max(abs(e - e0) for e in energies) < 1e-11


def test_events_are_located_to_integration_precision():
    step = passive_step(START, SLOPE)
    assert abs(step.mid_stance.theta) < 1e-14
    b = step.before_strike
    assert abs(b.phi - 2 * b.theta) < 1e-14
    assert b.theta < 0 and b.phi < 0


def test_scuffing_crossing_near_mid_stance_is_not_a_strike():
    crossings = []

    def strike(s):
        return s.phi - 2 * s.theta

    def observe(t, s):
        crossings.append((t, strike(s), s.theta))

    integrate(START, 3.8, SLOPE, 0.0, observer=observe)
    signs = [(t, th) for (t, g0, th), (_, g1, _) in itertools.pairwise(crossings) if g0 > 0 >= g1]
    assert signs, "the passive gait has a downward (scuffing) crossing"
    assert all(abs(th) < 0.1 for _, th in signs)  # it happens near mid-stance
    step = passive_step(START, SLOPE)
    assert step.before_strike.theta < -0.19  # the real strike is at the end of the step


def test_impact_conserves_angular_momentum_about_new_stance_foot():
    before = WalkerState(-0.21, -0.25, -0.42, 0.1)
    for push in (0.0, 0.15):
        after = heel_strike(before, push)
        th, thd, ph, _ = before
        hip_v = (-thd * math.cos(th), -thd * math.sin(th))  # d/dt (-sin th, cos th)
        # Push-off: impulse P along the old stance leg (foot -> hip), applied to the hip mass.
        leg = (-math.sin(th), math.cos(th))
        hip_v = (hip_v[0] + push * leg[0], hip_v[1] + push * leg[1])
        alpha = th - ph  # swing leg angle from the normal
        r = (-math.sin(alpha), math.cos(alpha))  # new stance foot -> hip
        l_before = r[0] * hip_v[1] - r[1] * hip_v[0]
        l_after = after.theta_dot  # unit leg, hip velocity perpendicular to it
        assert abs(l_before - l_after) < 1e-14
    assert abs(after.theta - (-before.theta)) < 1e-15  # on the strike surface phi = 2 theta
    assert after.phi == -before.phi


def test_hip_impulse_changes_hip_velocity_by_tangential_component():
    s = WalkerState(0.0, -0.06, -0.05, -0.34)
    pushed = hip_impulse(s, 0.03, SLOPE)
    assert pushed.theta_dot == pytest.approx(-0.06 - 0.03 * math.cos(SLOPE), abs=1e-15)
    pulled = hip_impulse(s, -0.03, SLOPE)
    assert pulled.theta_dot > s.theta_dot


def test_event_refinement_picks_the_earliest_of_two_events():
    s = WalkerState(0.01, -0.1, 0.0, 0.0)
    events = (Event("late", lambda x: -x.theta - 0.005, +1), Event("early", lambda x: -x.theta, +1))
    res = integrate(s, 1.0, 0.0, 0.0, events, max_substep=0.5)
    assert res.event == "early"
    assert abs(res.state.theta) < 1e-14


def test_timed_impulse_applies_at_that_time():
    from walker_ros.core.hybrid_sim import WalkerSimulator
    from walker_ros.core.poincare import passive_gait
    from walker_ros.core.terrain import SlopeProfile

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

    from walker_ros.core.hybrid_sim import FootStrikeEvent, WalkerSimulator
    from walker_ros.core.initial_state import mid_stance_swing_state
    from walker_ros.core.integrator import DEFAULT_MAX_SUBSTEP
    from walker_ros.core.terrain import SlopeProfile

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
