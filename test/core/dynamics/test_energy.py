"""Actuator work split by sign and the cost of transport, against independent computations: a
phi path with closed-form work, and a constant-torque swing integrated with DOP853 (its own eq. 4
and an extra state for each part of the work integral of -tau phi')."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from walker_ros.core.dynamics.energy import hip_work_parts, hip_work_parts_of_trace
from walker_ros.core.dynamics.terrain import SlopeProfile
from walker_ros.core.gait.initial_state import mid_stance_swing_state
from walker_ros.core.sim.closed_loop import run_scenario
from walker_ros.core.sim.hybrid_sim import Phase, WalkerSimulator
from walker_ros.core.sim.scenario import parse_scenario

SLOPE = 0.009


def test_a_path_up_and_down_splits_into_equal_parts():
    # phi = sin(t) over a period rises by 2 and falls by 2: with tau = -0.3 (power -tau phi')
    # the rise does +0.6 and the fall -0.6, net 0; the old |net| per tick would say 0
    t = np.linspace(0.0, 2.0 * math.pi, 200001)
    w_pos, w_neg = hip_work_parts(-0.3, 0.0, np.sin(t[1:]))
    assert w_pos == pytest.approx(0.6, abs=1e-9) and w_neg == pytest.approx(-0.6, abs=1e-9)


def _reference_swing(tau: float):
    """DOP853 from the passive gait's mid-stance to the strike under a constant torque: the
    strike state and W+ = int max(-tau phi', 0) dt, W- = int min(-tau phi', 0) dt."""
    td, phi, phid = mid_stance_swing_state(SLOPE, None, 0.0005)

    def rhs(t, y):
        th, thd, ph, phd = y[:4]
        s = math.sin(th - SLOPE)
        p = -tau * phd
        return [thd, s, phd, math.sin(ph) * (thd * thd - math.cos(th - SLOPE)) + s - tau,
                max(p, 0.0), min(p, 0.0)]  # fmt: skip

    def strike(t, y):
        return y[2] - 2.0 * y[0] if y[0] < -0.01 else -1.0

    strike.terminal, strike.direction = True, 1.0
    sol = solve_ivp(rhs, (0.0, 20.0), [0.0, td, phi, phid, 0.0, 0.0], method="DOP853",
                    rtol=1e-12, atol=1e-14, events=strike)  # fmt: skip
    y = sol.y_events[0][0]
    return (td, phi, phid), y


@pytest.mark.parametrize("tau", [0.02, -0.015])
def test_constant_torque_swing_work_matches_dop853(tau):
    (td, phi, phid), y = _reference_swing(tau)
    sim = WalkerSimulator.at_mid_stance(td, phi, phid, SlopeProfile.constant(SLOPE))
    sim.start()
    tick, t, torque = 0.01, 0.0, tau
    while True:
        t += tick
        events = sim.advance_to(t, torque)
        if sim.phase is Phase.TO_MID_STANCE:
            torque = 0.0  # the torque program ends at the strike
        if any(type(e).__name__ == "MidStanceEvent" for e in events):
            break
        assert t < 30.0 and sim.fallen is None
    w_pos, w_neg = sim.last_step_hip_work_positive, sim.last_step_hip_work_negative
    # the sub-step in which phi' changes sign is split by its end points: an error of order
    # |tau phi''| h^2 (h = 1/256) there, 1e-9 here; everywhere else the split is exact
    assert w_pos == pytest.approx(y[4], abs=3e-9)
    assert w_neg == pytest.approx(y[5], abs=3e-9)
    # the net work is -tau (phi_strike - phi_mid) in closed form (the torque is constant)
    assert w_pos + w_neg == pytest.approx(-tau * (y[2] - phi), abs=1e-10)
    # braking (tau < 0 against phi' < 0) does negative work, driving positive
    assert (w_neg < -1e-3) if tau < 0 else (w_pos > 1e-3)
    assert sim.last_step_hip_work == pytest.approx(w_pos - w_neg, abs=1e-15)


def test_cost_of_transport_uses_positive_work_and_reports_the_absolute_beside_it():
    res = run_scenario(
        parse_scenario(
            {"steps": 12, "lambda": 0.5, "reference": "robust",
             "slope_profile": [{"from_step": 0, "slope": -0.02}, {"from_step": 6, "slope": 0.01}],
             "disturbances": [{"step": 2, "impulse": 0.03}]}
        )
    )  # fmt: skip
    s = res.summary
    done = [r for r in res.rows if math.isfinite(r.step_length)]
    d = sum(r.step_length for r in done)
    pos = sum(r.hip_work_positive for r in done)
    neg = sum(r.hip_work_negative for r in done)
    push = sum(0.5 * r.push_off**2 for r in done)
    assert pos > 0.0 and neg < 0.0  # the swing controller accelerates and brakes the leg
    for r in done:
        assert (
            r.hip_work_abs
            == r.hip_work
            == pytest.approx(r.hip_work_positive - r.hip_work_negative, rel=1e-12, abs=1e-15)
        )
    assert s["hip_work_positive"] == pytest.approx(pos) and s["hip_work_negative"] == neg
    assert s["cot_positive"] == s["cost_of_transport"] == pytest.approx((push + 0.01 * pos) / d)
    assert s["cot_abs"] == pytest.approx((push + 0.01 * (pos - neg)) / d)
    assert s["cot_abs"] > s["cot_positive"]
    assert s["push_off_work_positive"] == s["push_off_work_abs"] == pytest.approx(push)


@pytest.mark.parametrize("samples", [0, 1, 4, 6, 7, 8, 9, 16, 17, 100, 127, 128, 129, 1000])
def test_the_compiled_split_of_a_trace_is_numpys_bit_for_bit(samples):
    """The simulator's per-tick split (compiled; numpy's summation order kept up to 128 numbers,
    numpy itself beyond) against ``hip_work_parts`` over random traces of every length class:
    sequential sums below 8, eight partial sums up to 128, recursive halves beyond."""
    rng = np.random.default_rng(samples)
    for _ in range(300):
        trace = rng.standard_normal((samples, 5)) * 10.0 ** float(rng.integers(-6, 1))
        if rng.random() < 0.2:  # phi standing still over some sub-steps: zero work
            trace[::2, 3] = trace[0, 3] if samples else 0.0
        tau, phi0, phi_end = (float(v) for v in rng.standard_normal(3))
        want = hip_work_parts(tau, phi0, np.append(trace[:, 3], phi_end))
        assert hip_work_parts_of_trace(tau, phi0, trace, phi_end) == want
    assert hip_work_parts_of_trace(0.0, 0.1, np.zeros((3, 5)), 0.2) == (0.0, 0.0)
