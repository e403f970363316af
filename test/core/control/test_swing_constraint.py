"""The swing constraint phi = 2 theta + m(theta) (swing_constraint.py): the foot above the ground
by construction, its end conditions, and its derivatives against independent differences and an
independent integration of the stance (scipy DOP853)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from walker_ros.core.control.swing_constraint import (
    ClearancePlan,
    plan_approach,
    plan_approach_at_corner,
    plan_to_strike,
    start_swing_state,
)


def _height(theta, phi):
    return np.cos(theta) - np.cos(theta - phi)


def _random_plans(n: int, seed: int):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        slope = rng.uniform(-0.05, 0.05)
        phi_prev = rng.uniform(-0.9, -0.15)  # the strike that started the step
        th = -0.5 * phi_prev - rng.uniform(0.0, 0.01)  # one partial tick after it
        thd = rng.uniform(-0.6, -0.05)
        ph = 2.0 * th + rng.uniform(0.0, 0.02)
        phd = (1.0 - math.cos(phi_prev)) * thd + rng.uniform(-0.05, 0.05)
        sq = thd * thd + 2 * (math.cos(th - slope) - math.cos(slope))
        if sq <= 1e-4:  # this stance does not reach mid-stance (no approach to plan)
            assert plan_approach(0, th, thd, ph, phd, slope) is None or sq > 0
            continue
        app = plan_approach(0, th, thd, ph, phd, slope, rng.uniform(0.05, 0.5))
        td_mid = -math.sqrt(sq)
        phi_strike = rng.uniform(-0.9, -0.15)
        phi_0 = -rng.uniform(0.0, 0.1) if rng.uniform() < 0.5 else 0.0
        try:
            to_strike = plan_to_strike(1, phi_0, rng.uniform(-1.0, 0.0), phi_strike, td_mid, slope)
        except ValueError:  # a stance that does not reach that strike angle (uphill, slow)
            continue
        out.append((th, thd, ph, phd, app, to_strike))
    return out


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_foot_above_the_ground_along_the_constraint_for_any_plan(seed):
    for th_a, _, _, _, app, strike in _random_plans(200, seed):
        assert app is not None
        theta = np.linspace(0.0, th_a, 2001)
        phi = np.array([app.phi_des(x) for x in theta])
        assert _height(theta, phi).min() >= -1e-15
        theta = np.linspace(strike.root, 0.0, 2001)
        phi = np.array([strike.phi_des(x) for x in theta])
        assert _height(theta, phi).min() >= -1e-15
        assert np.all(phi <= 1e-15)  # ahead of (or beside) the stance leg after mid-stance


def test_end_conditions():
    for th, thd, ph, phd, app, strike in _random_plans(100, 4):
        # the approach starts where the leg is, at its rate (unless it was below: clamped)
        m, dm, _ = app.m(th)
        assert m == pytest.approx(max(ph - 2 * th, 0.0), abs=1e-12)
        assert dm == pytest.approx(min(phd / thd - 2.0, -1e-3), rel=1e-9, abs=1e-12)
        # the legs pass at mid-stance, at the rate pass_rate (c = pass_rate / |theta'_mid|)
        assert app.m(0.0)[0] == pytest.approx(0.0, abs=1e-15)
        assert app.m(0.0)[2] == pytest.approx(0.0, abs=1e-9)
        # the strike at the commanded angle with phi' = (2 + m') theta' = 0
        a = strike.root
        assert strike.phi_des(a) == pytest.approx(strike.phi_strike, abs=1e-14)
        assert strike.m(a)[1] == pytest.approx(-2.0, abs=1e-12)
        ref = strike.reference(0.0, a, -0.3)
        assert ref[1] == pytest.approx(0.0, abs=1e-12)


def test_derivatives_against_differences():
    h = 1e-5
    for _, _, _, _, app, strike in _random_plans(30, 5):
        for plan, lo, hi in ((app, 0.0, app.root), (strike, strike.root, 0.0)):
            for x in np.linspace(lo, hi, 7)[1:-1]:
                _, dm, ddm = plan.m(x)
                assert dm == pytest.approx(
                    (plan.m(x + h)[0] - plan.m(x - h)[0]) / (2 * h), rel=1e-6, abs=1e-7
                )
                assert ddm == pytest.approx(
                    (plan.m(x + h)[1] - plan.m(x - h)[1]) / (2 * h), rel=1e-5, abs=1e-6
                )


def test_reference_is_the_chain_rule_along_an_independent_stance():
    """phi_des' and phi_des'' against differences of phi_des(theta(t)) on a DOP853 stance."""
    slope, th0, thd0 = 0.02, 0.3, -0.35
    app = plan_approach(0, th0, thd0, 2 * th0 + 0.01, -0.1, slope, 0.2)
    sol = solve_ivp(
        lambda t, y: [y[1], math.sin(y[0] - slope)], (0, 1.0), [th0, thd0],
        method="DOP853", rtol=1e-13, atol=1e-15, dense_output=True,
    )  # fmt: skip
    h = 1e-4
    for t in (0.2, 0.5, 0.8):
        f = [app.phi_des(sol.sol(t + k * h)[0]) for k in (-1, 0, 1)]
        th, thd = sol.sol(t)
        phi, phid, phidd = app.reference(t, th, thd)
        assert phi == pytest.approx(f[1], abs=1e-14)
        assert phid == pytest.approx((f[2] - f[0]) / (2 * h), abs=1e-7)
        assert phidd == pytest.approx((f[2] - 2 * f[1] + f[0]) / (h * h), abs=1e-5)


def test_a_push_at_mid_stance_up_to_half_the_pass_rate_keeps_the_foot_up():
    """From the start state on the constraint, a push p changes theta' by -p and not phi'
    (impact.hip_impulse at phi = 0): phi' - 2 theta' = -pass_rate + 2 p."""
    td = -0.2
    phi, phid = start_swing_state(td, 0.2)
    assert phi == 0.0
    assert phid - 2 * td == pytest.approx(-0.2)
    for push, up in ((0.09, True), (0.11, False)):
        rate = phid - 2 * (td - push)
        assert (rate <= 0.0) == up


def test_an_approach_fitted_over_a_short_span_is_continued_by_its_tangent_not_overflowing():
    """A step that began almost at mid-stance (a slow walker at 1e-3 rad noise: theta 0.0011 at
    the first tick after the strike) gives an approach whose exp(cubic) is fitted over 0.0011 rad;
    the controller looks one horizon ahead, past mid-stance, where it overflowed. On the fit the
    shape is unchanged; past mid-stance it is the pass line m = c theta, above the start the
    tangent there."""
    plan = plan_approach_at_corner(
        350, 0.0011105481995424106, -0.07028840465487785, 0.03699479049671464,
        -0.005470540846166199, -0.005527896720530193, 0.0003036401957565906, 0.2,
    )  # fmt: skip
    assert isinstance(plan, ClearancePlan)
    fit = plan.fit_end
    assert fit == pytest.approx(0.0011105481995424)
    c = plan.m(0.0)[1]
    assert c == pytest.approx(0.2 / -plan.theta_dot_mid)
    m_a, dm_a, _ = plan._shape(fit)
    for theta in np.linspace(-0.5, 0.5, 2001):
        theta = float(theta)
        got = plan.m(theta)
        assert all(math.isfinite(v) for v in got)
        if 0.0 <= theta <= fit:
            assert got == plan._shape(theta)
        elif theta < 0.0:
            assert got == pytest.approx((c * theta, c, 0.0), abs=1e-15)
        else:
            assert got == pytest.approx((m_a + dm_a * (theta - fit), dm_a, 0.0))


def test_an_ordinary_approach_and_its_tangent_past_mid_stance_agree_to_third_order():
    """The continuation past mid-stance changes nothing an ordinary step sees: m''(0) = 0, so
    the fitted shape and the pass line differ by O(theta^3) over the horizon looked ahead."""
    for *_, plan, _ in _random_plans(200, 11):
        if plan is None:
            continue
        c = plan.m(0.0)[1]
        near, far = (abs(plan._shape(t)[0] - c * t) for t in (-1e-4, -1e-3))
        assert 700.0 < far / near < 1300.0  # ten times farther, a thousand times the gap
