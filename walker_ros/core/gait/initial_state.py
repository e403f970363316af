"""Where a run starts: mid-stance of step 0 with the swing leg as a periodic gait would have it."""

from __future__ import annotations

import math

from walker_ros.core.dynamics.guards import MID_STANCE, watch
from walker_ros.core.dynamics.integrator import integrate
from walker_ros.core.dynamics.state import WalkerState
from walker_ros.core.gait.nominal_gait import nominal_gait
from walker_ros.core.gait.poincare import NoGait, passive_gait
from walker_ros.core.gait.step_map import theta_dot_after_strike


def swing_state_at_mid_stance(
    theta_dot_mid: float, phi_strike: float, push_off: float, slope_rad: float
) -> tuple[float, float]:
    """(phi, phi') at mid-stance of the periodic gait with that mid-stance velocity, step angle and
    push-off: start just after its strike and let the swing leg move passively to mid-stance."""
    tdp = theta_dot_after_strike(theta_dot_mid, phi_strike, push_off, slope_rad)
    start = WalkerState(-0.5 * phi_strike, tdp, -phi_strike, (1.0 - math.cos(phi_strike)) * tdp)
    res = integrate(start, 50.0, slope_rad, 0.0, (watch("mid", MID_STANCE),))
    if res.event != "mid":
        raise ValueError("that gait does not reach mid-stance")
    return res.state.phi, res.state.phi_dot


def mid_stance_swing_state(
    slope_rad: float, theta_dot_mid: float | None, flat_slope_threshold_rad: float
) -> tuple[float, float, float]:
    """(theta'_0, phi_0, phi'_0) for a run that starts at mid-stance on ``slope_rad``.

    Downhill: the passive long-period gait's mid-stance state; flat and uphill (or no passive gait):
    the nominal gait's. ``theta_dot_mid`` overrides the stance velocity (a pushed or pulled start);
    the swing leg's rate is then scaled by the same factor, so that it keeps ahead of the faster or
    slower stance leg as in the gait it comes from (time scaling of the swing motion).
    """
    if slope_rad > flat_slope_threshold_rad:
        try:
            g = passive_gait(round(slope_rad, 12))
            if theta_dot_mid is None:  # the gait's own state (x * a / a is not always x)
                return g.theta_dot_mid, g.phi_mid, g.phi_dot_mid
            return theta_dot_mid, g.phi_mid, g.phi_dot_mid * theta_dot_mid / g.theta_dot_mid
        except NoGait:
            pass
    nom = nominal_gait(round(slope_rad, 12))
    phi, phi_dot = swing_state_at_mid_stance(
        nom.theta_dot_ideal, nom.phi_ideal, nom.push_off, slope_rad
    )
    if theta_dot_mid is None:
        return nom.theta_dot_ideal, phi, phi_dot
    return theta_dot_mid, phi, phi_dot * theta_dot_mid / nom.theta_dot_ideal
