"""The human-like nominal gait for flat and uphill ground (paper sec. 3.4).

Speed v = 1.30 m/s for l = 1 m and g = 10 m/s^2 gives V = v / sqrt(g l) = 0.411; the step length
follows SL = 1.25 V^0.6 = 0.733 and the period T = SL / V = 1.783 (dimensionless). The step angle
is phi_ideal = -2 asin(SL / 2). On each slope theta'_ideal is the mid-stance velocity of the
periodic gait with that step angle whose step takes T; the push-off (eq. 18) makes it periodic.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

from walker_ros.core.gait.step_map import push_off_for, time_mid_to_strike, time_strike_to_mid

HUMAN_SPEED_M_S = 1.30
HUMAN_LEG_M = 1.0
HUMAN_GRAVITY_M_S2 = 10.0


@dataclass(frozen=True)
class NominalGait:
    slope_rad: float
    speed: float  # V, dimensionless
    step_length: float  # SL
    period: float  # T
    phi_ideal: float  # step angle (< 0)
    theta_dot_ideal: float  # mid-stance velocity (< 0)
    push_off: float  # P that keeps the gait periodic


def nominal_targets(speed_m_s: float = HUMAN_SPEED_M_S) -> tuple[float, float, float, float]:
    """(V, SL, T, phi_ideal) of the human-like gait."""
    v = speed_m_s / math.sqrt(HUMAN_GRAVITY_M_S2 * HUMAN_LEG_M)
    sl = 1.25 * v**0.6
    return v, sl, sl / v, -2.0 * math.asin(0.5 * sl)


@lru_cache(maxsize=512)
def nominal_gait(slope_rad: float, speed_m_s: float = HUMAN_SPEED_M_S) -> NominalGait:
    """Solve t_mid2strike + t_strike2mid = T for theta'_ideal on ``slope_rad`` (sec. 3.4)."""
    v, sl, period, phi = nominal_targets(speed_m_s)

    def period_error(theta_dot: float) -> float:
        return (
            time_mid_to_strike(theta_dot, phi, slope_rad)
            + time_strike_to_mid(theta_dot, phi, slope_rad)
            - period
        )

    # The step time decreases monotonically with speed; bracket between a crawl and a run.
    lo, hi = -1.5, -1e-3
    while math.isnan(period_error(hi)) and hi > lo:
        hi *= 2.0
    from scipy.optimize import brentq  # here: ~0.35 s to import, and few processes need it

    theta_dot = brentq(period_error, lo, hi, xtol=1e-15, rtol=1e-14)
    push = push_off_for(theta_dot, phi, theta_dot, slope_rad)
    return NominalGait(slope_rad, v, sl, period, phi, theta_dot, push)


def prepare() -> None:
    """Import the solver now, so that a node's first reference on a new slope does not pay for
    it (``nominal_gait`` imports it where it is used)."""
    from scipy.optimize import brentq  # noqa: F401
