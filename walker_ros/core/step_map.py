"""The analytic mid-stance-to-mid-stance map (paper eq. 16), the step timing (eq. 17) and the
push-off that reaches a chosen next mid-stance velocity (eq. 18).

With perfect swing tracking and a massless swing leg these are exact: during stance
theta'^2/2 + cos(theta - slope) is conserved, so the stance velocity at any stance angle follows
from the mid-stance velocity, and the heel strike is the impact map of eq. 6-8.
"""

from __future__ import annotations

import math

import numpy as np

# 24-point Gauss-Legendre rule on [-1, 1] for the step-time integrals (integrands are analytic).
_GL_X, _GL_W = np.polynomial.legendre.leggauss(24)
_GL_X_L = [float(x) for x in _GL_X]
_GL_W_L = [float(w) for w in _GL_W]


def speed_before_strike(theta_dot_mid: float, phi_strike: float, slope_rad: float) -> float:
    """a = |theta'| just before a strike at inter-leg angle ``phi_strike`` (< 0), eq. 16."""
    sq = theta_dot_mid * theta_dot_mid + 2.0 * (
        math.cos(slope_rad) - math.cos(0.5 * phi_strike - slope_rad)
    )
    return math.sqrt(sq) if sq > 0.0 else math.nan


def theta_dot_after_strike(
    theta_dot_mid: float, phi_strike: float, push_off: float, slope_rad: float
) -> float:
    """theta'+ = -a cos(phi) + P sin(phi) (eq. 16, with push-off as in eq. 7)."""
    a = speed_before_strike(theta_dot_mid, phi_strike, slope_rad)
    return -a * math.cos(phi_strike) + push_off * math.sin(phi_strike)


def next_theta_dot_mid(
    theta_dot_mid: float, phi_strike: float, push_off: float, slope_rad: float
) -> float:
    """theta'_{k+1} of eq. 16; ``nan`` when the walker does not reach the next mid-stance."""
    tdp = theta_dot_after_strike(theta_dot_mid, phi_strike, push_off, slope_rad)
    if not tdp < 0.0:
        return math.nan
    sq = tdp * tdp - 2.0 * (math.cos(slope_rad) - math.cos(0.5 * phi_strike + slope_rad))
    return -math.sqrt(sq) if sq > 0.0 else math.nan


def push_off_for(
    theta_dot_mid: float, phi_strike: float, theta_dot_next: float, slope_rad: float
) -> float:
    """Push-off that makes the next mid-stance velocity ``theta_dot_next`` (eq. 18).

    P = (cos(phi) a - b) / sin(phi), b = sqrt(theta'_{k+1}^2 + 2 (cos(slope) - cos(phi/2 + slope))).
    """
    a = speed_before_strike(theta_dot_mid, phi_strike, slope_rad)
    b_sq = theta_dot_next * theta_dot_next + 2.0 * (
        math.cos(slope_rad) - math.cos(0.5 * phi_strike + slope_rad)
    )
    b = math.sqrt(b_sq) if b_sq > 0.0 else math.nan
    return (math.cos(phi_strike) * a - b) / math.sin(phi_strike)


def stance_time(
    theta_dot_mid: float, theta_from: float, theta_to: float, slope_rad: float
) -> float:
    """Time for the stance leg to go between two angles on the stance of mid-stance speed
    ``theta_dot_mid``: integral of dtheta / |theta'(theta)|, with
    theta'(theta)^2 = theta'_mid^2 + 2 (cos(slope) - cos(theta - slope))."""
    lo, hi = min(theta_from, theta_to), max(theta_from, theta_to)
    half, mid = 0.5 * (hi - lo), 0.5 * (hi + lo)
    c0 = theta_dot_mid * theta_dot_mid + 2.0 * math.cos(slope_rad)
    total = 0.0
    for x, w in zip(_GL_X_L, _GL_W_L, strict=True):
        sq = c0 - 2.0 * math.cos(mid + half * x - slope_rad)
        if not sq > 0.0:
            return math.nan
        total += w / math.sqrt(sq)
    return half * total


def time_mid_to_strike(theta_dot_mid: float, phi_strike: float, slope_rad: float) -> float:
    """t_mid2strike (eq. 17): from theta = 0 to theta = phi_strike / 2 (the printed limits are
    swapped; the time is the integral of dtheta / |theta'| over the stance angle covered)."""
    return stance_time(theta_dot_mid, 0.5 * phi_strike, 0.0, slope_rad)


def time_strike_to_mid(theta_dot_next_mid: float, phi_strike: float, slope_rad: float) -> float:
    """From just after a strike at ``phi_strike`` (theta+ = -phi/2) to the next mid-stance, given
    the velocity there."""
    return stance_time(theta_dot_next_mid, 0.0, -0.5 * phi_strike, slope_rad)


def step_length(phi_strike: float) -> float:
    """Distance between the feet at a strike with inter-leg angle ``phi_strike`` (leg lengths)."""
    return 2.0 * math.sin(0.5 * abs(phi_strike))
