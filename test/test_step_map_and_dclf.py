"""The analytic map (eq. 16), push-off (eq. 18), timing (eq. 17) and the DCLF law (eq. 11-13)."""

import math

from hypothesis import assume, given, settings
from hypothesis import strategies as st
from reference_dop853 import one_step_state

from walker_ros.core.dclf import (
    DclfParams,
    dclf_step_command,
    envelope_exact,
    envelope_paper,
    lyapunov,
    steps_to_converge,
)
from walker_ros.core.nominal_gait import nominal_gait
from walker_ros.core.step_map import (
    next_theta_dot_mid,
    push_off_for,
    speed_before_strike,
    time_mid_to_strike,
)

speeds = st.floats(-0.45, -0.03)
angles = st.floats(-0.9, -0.1)
slopes = st.floats(-0.04, 0.04)


def test_speed_before_strike_matches_integrated_stance():
    td, phi, slope = -0.07, -0.42, 0.009
    t = time_mid_to_strike(td, phi, slope)
    th, thd, _, _ = one_step_state((0.0, td, 0.0, 0.0), slope, t)
    assert abs(th - phi / 2) < 1e-10  # eq. 17 gives the time to reach the strike angle
    assert abs(-thd - speed_before_strike(td, phi, slope)) < 1e-10


@settings(max_examples=200, deadline=None)
@given(speeds, angles, st.floats(0.0, 0.3), slopes)
def test_push_off_inverts_the_map(td, phi, push, slope):
    nxt = next_theta_dot_mid(td, phi, push, slope)
    assume(not math.isnan(nxt))
    assert abs(push_off_for(td, phi, nxt, slope) - push) < 1e-9


@settings(max_examples=200, deadline=None)
@given(speeds, angles)
def test_flat_ground_without_push_off_loses_speed(td, phi):
    nxt = next_theta_dot_mid(td, phi, 0.0, 0.0)
    assert math.isnan(nxt) or abs(nxt) < abs(td)


@settings(max_examples=300, deadline=None)
@given(speeds, st.floats(-0.12, -0.03), st.floats(0.001, 0.03), st.floats(0.2, 0.7))
def test_dclf_law_contracts_v_by_one_minus_lambda(td, ref, slope, lam):
    p = DclfParams(lambda_=lam)
    cmd = dclf_step_command(0, td, ref, slope, -0.4, p)
    assume(not cmd.saturated and cmd.v_k > 1e-12)
    assert abs(cmd.v_next_predicted / cmd.v_k - (1 - lam)) < 1e-8
    # no overshoot: the error keeps its sign
    assert (cmd.theta_dot_predicted - ref) * (td - ref) >= 0
    assert p.phi_min_rad <= cmd.phi_strike <= p.phi_max_rad


@settings(max_examples=100, deadline=None)
@given(st.floats(-0.5, -0.2), st.floats(-0.04, 0.0), st.floats(0.2, 0.7))
def test_dclf_push_off_regime_on_flat_and_uphill(td, slope, lam):
    nom = nominal_gait(round(slope, 6))
    cmd = dclf_step_command(0, td, nom.theta_dot_ideal, slope, nom.phi_ideal, DclfParams(lam))
    assert cmd.regime == "push_off"
    assert cmd.phi_strike == nom.phi_ideal
    if not cmd.saturated and cmd.v_k > 1e-12:
        assert abs(cmd.v_next_predicted / cmd.v_k - (1 - lam)) < 1e-8
    else:
        assert cmd.reason.startswith("saturated")


def test_saturation_is_reported_not_silent():
    # A huge speed on a shallow slope cannot be cut in one step within the step-angle limits.
    p = DclfParams(lambda_=0.7, phi_min_rad=-0.5, phi_max_rad=-0.3)
    cmd = dclf_step_command(0, -0.6, -0.06, 0.009, -0.4, p)
    assert cmd.saturated and "saturated" in cmd.reason
    assert p.phi_min_rad <= cmd.phi_strike <= p.phi_max_rad


def test_branch_choice_is_nearest_the_reference_step_angle():
    # Fast walking on a slope: two step angles give the same next speed.
    td, ref, slope = -0.35, -0.384, 0.04
    a = dclf_step_command(0, td, ref, slope, -0.9, DclfParams(0.5))
    b = dclf_step_command(0, td, ref, slope, -0.06, DclfParams(0.5))
    assert "of 2" in a.reason and "of 2" in b.reason
    assert a.phi_strike < b.phi_strike
    assert abs(a.theta_dot_predicted - b.theta_dot_predicted) < 1e-10


def test_envelopes_agree_only_for_small_lambda():
    assert abs(envelope_exact(1.0, 0.01, 10) - envelope_paper(1.0, 0.01, 10)) < 1e-3
    assert envelope_exact(1.0, 0.7, 10) < 0.01 * envelope_paper(1.0, 0.7, 10)
    exact, paper = steps_to_converge(0.03, 0.005, 0.5)
    assert abs(exact - 2 * math.log(6) / math.log(2)) < 1e-12
    assert paper > exact


def test_nominal_gait_numbers():
    nom = nominal_gait(0.0)
    assert abs(nom.speed - 0.411) < 1e-3
    assert abs(nom.step_length - 0.733) < 1e-3
    assert abs(nom.period - 1.783) < 1e-3
    assert abs(nom.phi_ideal - (-0.7505)) < 5e-4
    assert abs(nom.theta_dot_ideal - (-0.370)) < 1e-3
    assert abs(nom.push_off - 0.207) < 1e-3
    # periodic: the push-off returns the same mid-stance velocity
    nxt = next_theta_dot_mid(nom.theta_dot_ideal, nom.phi_ideal, nom.push_off, 0.0)
    assert abs(nxt - nom.theta_dot_ideal) < 1e-12
    assert lyapunov(nxt, nom.theta_dot_ideal) < 1e-24
