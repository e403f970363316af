"""The default walker's swing constraint (swing_planner: clearance) in the loop: the swing foot
above the ground from strike to strike, no fall, the strike at the commanded angle; checked with
the simulator's own measurement and, independently, by a DOP853 integration of eq. 4."""

from __future__ import annotations

import math

import numpy as np
import pytest
from reference_dop853 import _mid, _strike  # the reference's own events (mid-stance, strike)
from scipy.integrate import solve_ivp

from walker_ros.analysis.robustness import walked
from walker_ros.core.control.swing_constraint import plan_approach, plan_to_strike
from walker_ros.core.dynamics import guards
from walker_ros.core.dynamics.guards import watch
from walker_ros.core.dynamics.integrator import integrate
from walker_ros.core.dynamics.kinematics import DIP_TOLERANCE
from walker_ros.core.dynamics.state import WalkerState
from walker_ros.core.sim.closed_loop import run_scenario
from walker_ros.core.sim.random_terrain import TerrainSpec, random_terrain
from walker_ros.core.sim.scenario import parse_scenario


def _eq4_under_constraint(plan, slope):
    """Eq. 4 with the continuous computed torque of ``plan`` (tau = model terms - phi_des'',
    written here from the equations) plus a stiff PD on the constraint error."""

    def f(t, y):
        th, ph, thd, phd = y
        s = math.sin(th - slope)
        phi_d, phid_d, phidd_d = plan.reference(t, th, thd)
        acc = phidd_d - 400.0 * (ph - phi_d) - 40.0 * (phd - phid_d)
        return [thd, phd, s, acc]

    return f


@pytest.mark.parametrize(
    ("slope", "phi_prev", "theta_dot_plus", "phi_strike"),
    [(0.009, -0.4, -0.2, -0.45), (0.0, -0.75, -0.45, -0.7), (-0.03, -0.6, -0.45, -0.5),
     (0.04, -0.3, -0.15, -0.35)],
)  # fmt: skip
def test_dop853_strike_to_strike_under_the_constraint(slope, phi_prev, theta_dot_plus, phi_strike):
    """From a heel strike (eq. 6-8) to the next, DOP853 at 1e-12: the foot never below the ground
    (dense samples), the guard phi - 2 theta falls through zero at mid-stance without a strike,
    and the strike comes at the commanded angle with phi' = 0."""
    th0 = -0.5 * phi_prev
    y0 = [th0, -phi_prev, theta_dot_plus, (1.0 - math.cos(phi_prev)) * theta_dot_plus]
    app = plan_approach(0, th0, y0[2], y0[1], y0[3], slope)
    assert app is not None
    opts = {"method": "DOP853", "rtol": 1e-12, "atol": 1e-14, "dense_output": True}
    a = solve_ivp(_eq4_under_constraint(app, slope), (0, 50), y0, events=_mid, **opts)
    assert a.status == 1  # mid-stance reached
    ym = a.y_events[0][0]
    plan = plan_to_strike(1, ym[1], ym[3], phi_strike, ym[2], slope)
    b = solve_ivp(_eq4_under_constraint(plan, slope), (0, 50), ym, events=_strike, **opts)
    assert b.status == 1
    ys = b.y_events[0][0]
    assert ys[0] < 0.0
    assert ys[1] == pytest.approx(phi_strike, abs=1e-8)
    assert ys[3] == pytest.approx(0.0, abs=1e-7)
    for sol, t_end in ((a, a.t_events[0][0]), (b, b.t_events[0][0])):
        y = sol.sol(np.linspace(0.0, t_end, 20001))
        h = np.cos(y[0]) - np.cos(y[0] - y[1])
        assert h.min() >= -1e-9
    # the guard passes zero at mid-stance, falling: the strike is the later rising crossing
    g = b.sol(np.linspace(0.0, 0.2, 201))
    assert np.all(np.diff(g[1] - 2 * g[0]) < 0.0)


def test_the_strike_guard_does_not_fire_at_the_mid_stance_crossing():
    """The simulator's guard (rising phi - 2 theta): from mid-stance on the constraint, a hair
    behind the plan (phi - 2 theta = +1e-9, falling through zero), no strike near mid-stance."""
    state = WalkerState(0.0, -0.2, 1e-9, 2.0 * -0.2 - 0.2)
    res = integrate(state, 0.3, 0.009, 0.0, (watch("strike", guards.SWING_FOOT_CONTACT),), 1 / 256)
    assert res.event is None


def _profile(slopes):
    out = []
    for k, s in enumerate(slopes):
        s = round(round(s / 0.0005) * 0.0005, 6)
        if not out or out[-1]["slope"] != s:
            out.append({"from_step": k, "slope": s})
    return out


def _pushes(n):
    return [{"step": k, "impulse": 0.045 if (k // 5) % 2 else -0.02} for k in range(3, n, 5)]


def _check_walk(data, planner="clearance"):
    res = run_scenario(parse_scenario(dict(data, swing_planner=planner)))
    assert not res.fell, res.fall_reason
    done = [r for r in res.rows if not math.isnan(r.step_length)]
    assert len(done) == data["steps"]
    for r in done:  # (on a step whose slope the estimate has not seen yet, the aim's model
        # is off: there to the model's error)
        known = abs(r.slope_est - r.slope_true) < 1e-9
        assert abs(r.phi_strike - r.phi_command) < (1e-9 if known else 1e-4), r.step
    return res, done


@pytest.mark.parametrize("slope", [0.009, 0.0, -0.02, 0.035])
def test_constant_slope_with_pushes_never_dips(slope):
    res, done = _check_walk({"steps": 25, "slope": slope, "disturbances": _pushes(25)})
    assert min(r.min_foot_height for r in done) >= -DIP_TOLERANCE
    assert res.summary["steps_below_ground"] == 0


def test_a_ramp_with_pushes_never_dips_and_the_cubic_does():
    """Slopes growing steeper downhill at every change (the stance foot on a ridge each time)."""
    n = 40
    data = {"steps": n, "slope_profile": _profile([-0.025 + 0.06 * k / n for k in range(n + 1)]),
            "disturbances": _pushes(n)}  # fmt: skip
    _, done = _check_walk(data)
    assert min(r.min_foot_height for r in done) >= -DIP_TOLERANCE
    _, cubic = _check_walk(dict(data, name="cubic"), "cubic")
    assert sum(1 for r in cubic if r.min_foot_height < -DIP_TOLERANCE) > n // 2


def _valley(rows):
    """Per row: the slope change at its stance foot is a valley (the ground behind the stance
    foot rises more steeply than the ground ahead falls): there the legs cannot pass without
    the point foot going below one of the two slope lines (a line through a V's bottom is below
    one of its arms, and the swing foot passes through the stance foot)."""
    prev = None
    out = []
    for r in rows:
        out.append(prev is not None and r.slope_true < prev)
        prev = r.slope_true
    return out


@pytest.mark.parametrize(
    "data",
    [
        random_terrain(7, TerrainSpec(steps=40)),
        random_terrain(8, TerrainSpec(steps=40, slope_min=-0.04, slope_max=0.05)),
        {"steps": 36, "disturbances": _pushes(36),
         "slope_profile": _profile([0.03 if (k // 3) % 2 else -0.01 for k in range(37)])},
        {"steps": 40, "disturbances": _pushes(40),
         "slope_profile": _profile([0.005 + 0.025 * math.sin(0.3 * k) for k in range(41)])},
    ],
    ids=["random_7", "random_wide_8", "alternating", "sinusoid"],
)  # fmt: skip
def test_rough_terrain_dips_only_where_the_geometry_forces_it(data):
    _, done = _check_walk(data)
    valley = _valley(done)
    for r, v in zip(done, valley, strict=True):
        if not v:
            assert r.min_foot_height >= -DIP_TOLERANCE, r.step
    assert any(valley)  # the terrain has valleys: the check above excluded something


def test_a_dip_is_a_trip_in_the_robustness_statistics():
    data = {"name": "cubic", "steps": 6, "slope": 0.0, "swing_planner": "cubic"}
    res = run_scenario(parse_scenario(data))
    assert not res.fell
    failed, at, reason, steps = walked(res)
    first = next(r.step for r in res.rows if r.min_foot_height < -DIP_TOLERANCE)
    assert (failed, at, reason, steps) == (True, first, "trip", first)
    ok = run_scenario(parse_scenario(dict(data, swing_planner="clearance")))
    assert walked(ok) == (False, -1, "", 6)
