"""Swing-phase dynamics of the simplest walker with hip torque (paper eq. 4).

State ``(theta, theta_dot, phi, phi_dot)``:

- ``theta``: stance-leg angle from the slope normal; walking makes it decrease;
- ``phi``: angle between the legs (swing-leg angle from the normal is ``theta - phi``);
- ``slope_rad``: slope angle, positive downhill; ``tau``: hip torque (dimensionless).

Hip mass M >> foot mass m: the stance leg is an inverted pendulum that the swing leg does not
disturb, and the swing leg follows the hip torque.
"""

from __future__ import annotations

import math
from typing import NamedTuple


class WalkerState(NamedTuple):
    """Continuous state of the walker in the slope frame (dimensionless units)."""

    theta: float
    theta_dot: float
    phi: float
    phi_dot: float


def swing_accelerations(
    theta: float, theta_dot: float, phi: float, slope_rad: float, tau: float
) -> tuple[float, float]:
    """Return ``(theta_ddot, phi_ddot)`` of the swing phase (eq. 4)."""
    s = math.sin(theta - slope_rad)
    theta_ddot = s
    phi_ddot = math.sin(phi) * (theta_dot * theta_dot - math.cos(theta - slope_rad)) + s - tau
    return theta_ddot, phi_ddot


def phi_ddot_passive_terms(theta: float, theta_dot: float, phi: float, slope_rad: float) -> float:
    """The model terms of the phi equation (eq. 4) without torque: phi'' = terms - tau."""
    return math.sin(phi) * (theta_dot * theta_dot - math.cos(theta - slope_rad)) + math.sin(
        theta - slope_rad
    )


def stance_energy(theta: float, theta_dot: float, slope_rad: float) -> float:
    """Stance pendulum energy per M g l: theta'^2/2 + cos(theta - slope), conserved in swing."""
    return 0.5 * theta_dot * theta_dot + math.cos(theta - slope_rad)


def swing_foot_height(theta: float, phi: float) -> float:
    """Height of the swing foot above the slope line, in leg lengths: cos(theta) - cos(theta - phi).

    Zero at phi = 0 (mid-stance scuffing, ignored by the model) and at phi = 2 theta (heel strike).
    """
    return math.cos(theta) - math.cos(theta - phi)


def admissibility_margin(theta: float, theta_dot: float, slope_rad: float) -> tuple[float, float]:
    """Margins of the admissible stance region (eq. 9): -sqrt(cos(theta - slope)) < theta' < 0.

    Returns ``(backward_margin, flight_margin)``; both are positive inside the region.
    ``backward_margin = -theta_dot`` (the walker falls back when it reaches zero) and
    ``flight_margin = cos(theta - slope) - theta_dot^2`` (below zero the stance foot lifts off).
    """
    return -theta_dot, math.cos(theta - slope_rad) - theta_dot * theta_dot
