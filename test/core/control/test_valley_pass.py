"""The valley geometry (kinematics.least_valley_dip, valley_pass_dip) checked by brute force in
world coordinates, and the clearance walker's pass at a valley: the corner read from the state
after the strike, the dip no deeper than the straight pass allows, the strike at the command."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from walker_ros.core.control.swing_constraint import strike_vertex
from walker_ros.core.dynamics.kinematics import (
    VALLEY_PASS_SLOPE,
    allowed_dip,
    is_trip,
    least_valley_dip,
    valley_pass_dip,
)
from walker_ros.core.sim.closed_loop import run_scenario
from walker_ros.core.sim.scenario import parse_scenario


def _world_depth(gamma_behind, gamma_ahead, theta_abs, phi):
    """Depth below the V (perpendicular to the arm on the foot's side) of the swing foot, with
    the stance foot at the V's vertex, the stance leg at ``theta_abs`` from the vertical
    (positive: the hip behind the foot) and leg angle ``phi``; world frame x forward, z up, the
    ground falling at gamma (> 0 downhill) on each side."""
    hip = np.array([-math.sin(theta_abs), math.cos(theta_abs)])
    swing_abs = theta_abs - phi
    foot = hip + np.array([math.sin(swing_abs), -math.cos(swing_abs)])
    g = gamma_behind if phi > 0 else gamma_ahead
    normal = np.array([math.sin(g), math.cos(g)])  # up-normal of a line falling at g forward
    return max(-float(foot @ normal), 0.0)


def _arc_depth(g1, g2, theta_abs):
    """Deepest point of the swing-foot arc (phi over the pass) at a fixed stance angle."""
    phis = np.linspace(-0.3, 0.3, 6001)
    return max(_world_depth(g1, g2, theta_abs, p) for p in phis if p != 0.0)


@pytest.mark.parametrize(("g1", "g2"), [(0.03, 0.0), (0.02, -0.03), (0.05, 0.01), (0.0, -0.06)])
def test_least_dip_over_pass_angles_is_one_minus_cos_half_delta(g1, g2):
    delta = g1 - g2  # a valley: the ground behind rises more steeply than the one ahead falls
    res = minimize_scalar(
        lambda th: _arc_depth(g1, g2, th), bounds=(-0.2, 0.2), method="bounded",
        options={"xatol": 1e-10},
    )  # fmt: skip
    # theta from the new slope's normal = theta_abs + g2: the bisector is theta = -delta / 2
    assert res.x + g2 == pytest.approx(-0.5 * delta, abs=2e-4)
    assert res.fun == pytest.approx(1.0 - math.cos(0.5 * delta), rel=2e-3)
    assert res.fun == pytest.approx(delta * delta / 8.0, rel=delta * delta)
    assert least_valley_dip(g2 - g1) == pytest.approx(res.fun, rel=2e-3)
    # a ridge (the same corner the other way) needs no dip
    assert least_valley_dip(g1 - g2) == 0.0
    assert min(_arc_depth(g2, g1, th) for th in np.linspace(-0.05, 0.05, 41)) == 0.0


@pytest.mark.parametrize("c", [0.5, 2.0, 6.0])
@pytest.mark.parametrize("delta", [0.005, 0.03, 0.06])
def test_straight_pass_depth_and_its_best_pass_angle(delta, c):
    g2 = 0.01
    g1 = g2 + delta
    k = 2.0 + c

    def worst(theta_p):  # the straight path phi = k (theta - theta_p), theta from g2's normal
        ths = np.linspace(theta_p - 2.0 * delta / c, theta_p + 2.0 * delta / c, 4001)
        return max(_world_depth(g1, g2, th - g2, k * (th - theta_p)) for th in ths)

    res = minimize_scalar(worst, bounds=(-delta, 0.0), method="bounded", options={"xatol": 1e-9})
    assert res.x == pytest.approx(-0.5 * delta, abs=2e-3 * delta)
    assert res.fun == pytest.approx(valley_pass_dip(-delta, c), rel=2e-3)
    assert valley_pass_dip(-delta, c) == pytest.approx(k * delta**2 / (8.0 * c), rel=delta)
    # passing at mid-stance instead is (2 + c) Delta^2 / (2 c): four times deeper
    assert worst(0.0) == pytest.approx(k * delta**2 / (2.0 * c), rel=3 * delta + 2e-3)


def test_trip_rule():
    assert allowed_dip(0.02) == 0.0 and allowed_dip(0.0) == 0.0
    assert allowed_dip(-0.02) == valley_pass_dip(-0.02, VALLEY_PASS_SLOPE)
    assert not is_trip(-9e-7, 0.0) and is_trip(-2e-6, 0.0) and is_trip(-2e-6, 0.01)
    a = allowed_dip(-0.04)
    assert not is_trip(-a - 9e-7, -0.04) and is_trip(-a - 2e-6, -0.04)
    assert not is_trip(math.nan, -0.04)


@pytest.mark.parametrize("vertex", [-0.04, -0.01, 0.0, 0.02])
def test_the_corner_is_read_back_from_the_state_after_the_strike(vertex):
    """A strike state (eq. 6-8) on a corner, run passively forward by an integration written
    here (scipy DOP853), read back by strike_vertex with and without the strike time."""
    from scipy.integrate import solve_ivp

    slope_new = 0.01
    theta_minus, thd_minus = -0.3, -0.4  # in the old stance's frame
    phi_minus = 2.0 * theta_minus
    theta_plus = -theta_minus + vertex  # carried into the new slope's frame
    phi_plus = -phi_minus
    thd_plus = thd_minus * math.cos(phi_minus)
    phd_plus = (1.0 - math.cos(phi_minus)) * thd_plus

    def f(t, y):
        th, thd, ph, phd = y
        s = math.sin(th - slope_new)
        return [thd, s, phd, math.sin(ph) * (thd * thd - math.cos(th - slope_new)) + s]

    elapsed = 0.011
    sol = solve_ivp(f, (0, elapsed), [theta_plus, thd_plus, phi_plus, phd_plus],
                    method="DOP853", rtol=1e-13, atol=1e-14)  # fmt: skip
    y = sol.y[:, -1]
    v, slope = strike_vertex(*y, slope_rad=slope_new - 0.03, max_back=0.02, elapsed=elapsed)
    assert v == pytest.approx(vertex, abs=1e-9)
    assert slope == pytest.approx(slope_new, abs=1e-6)
    v2, _ = strike_vertex(*y, slope_rad=slope_new, max_back=0.02)
    assert v2 == pytest.approx(vertex, abs=1e-7)


@pytest.mark.parametrize(("before", "after"), [(0.03, -0.01), (0.02, 0.0), (0.009, -0.03)])
def test_the_walker_passes_a_valley_no_deeper_than_the_straight_pass(before, after):
    """One valley, no pushes: the dip of that step is within the allowance (and above the
    geometric floor), every other step has none, the strike is at the command."""
    n = 8
    prof = [{"from_step": 0, "slope": before}, {"from_step": 4, "slope": after}]
    res = run_scenario(parse_scenario({"steps": n, "slope_profile": prof}))
    assert not res.fell
    done = [r for r in res.rows if not math.isnan(r.min_foot_height)]
    corner = [r for r in done if r.vertex_rad < 0.0]
    assert len(corner) == 1 and corner[0].vertex_rad == pytest.approx(after - before)
    for r in done:
        assert not r.trip, (r.step, r.min_foot_height, r.allowed_dip)
        if r.vertex_rad >= 0.0:
            assert r.min_foot_height >= -1e-6
        else:
            assert -r.min_foot_height >= least_valley_dip(r.vertex_rad)
        if r.step >= 5:  # the slope estimate right again
            assert r.phi_strike == pytest.approx(r.phi_command, abs=1e-9)


def _valley_with_push(base: float, delta: float, push: float):
    prof = [{"from_step": 0, "slope": base}, {"from_step": 5, "slope": round(base - delta, 6)}]
    dist = [{"step": 5, "impulse": push}]
    return run_scenario(parse_scenario({"steps": 9, "slope_profile": prof, "disturbances": dist}))


@pytest.mark.parametrize("delta", [0.012, 0.02, 0.03, 0.04])
@pytest.mark.parametrize("base", [0.0, 0.015, 0.03])
def test_a_push_at_mid_stance_just_before_a_valley_pass_is_corrected_before_the_band_ends(
    base, delta
):
    """A forward push at the mid-stance of the valley step changes theta' and not phi', just
    before the foot crosses the corner (at c = 3 the band starts delta / 6 past mid-stance).
    With the full correction horizon the error was still there in the band: at these corners 17
    of these 36 runs tripped (by up to 2.7e-5 l past the allowance). The horizon now ends with
    the band (``swing_control.smooth_torque``), and none trips."""
    for push in (0.02, 0.04, 0.06):
        res = _valley_with_push(base, delta, push)
        assert not res.fell
        for r in res.rows:
            assert not r.trip, (push, r.step, -r.min_foot_height - r.allowed_dip)


@pytest.mark.parametrize("base", [0.0, 0.015, 0.03])
def test_shallow_valleys_whose_band_is_shorter_than_a_tick_dip_past_the_allowance_by_microns(base):
    """What is left (docs/concepts.md, "Valleys"): at a corner of 0.003-0.006 rad the band lasts
    less than one control tick, so a push at mid-stance is crossed with the torque held from
    before it. The dip then passes the allowance (which is tiny there: it scales with delta^2)
    by a few 1e-6 l; this bounds it, so that a change that makes it worse is seen."""
    for delta in (0.003, 0.006):
        for push in (0.02, 0.04, 0.06):
            res = _valley_with_push(base, delta, push)
            assert not res.fell
            for r in res.rows[:-1]:  # (the last mid-stance ends the run: no strike after it)
                assert -r.min_foot_height - r.allowed_dip < 5e-6, (delta, push, r.step)
