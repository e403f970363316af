"""Event functions of the hybrid dynamics; each rises through zero when its event happens.

Shared by the simulator, the passive-gait tools and the swing controller's predictions, so they
all agree on what a mid-stance, a strike or a fall is.
"""

from __future__ import annotations

import math

from walker_ros.core import rk4_kernel
from walker_ros.core.integrator import Event
from walker_ros.core.model import WalkerState

#: The hip is considered on the ground (no strike happened) beyond this stance angle.
THETA_FALL_RAD = 1.2


def mid_stance(s: WalkerState) -> float:
    """Rises through 0 as theta decreases through 0 (stance leg normal to the slope)."""
    return -s.theta


def swing_foot_contact(s: WalkerState) -> float:
    """phi - 2 theta: rises through zero when the swing foot in front reaches the ground.

    The mid-stance scuffing crossing falls through zero and is never watched (and the event is
    armed only after mid-stance, where theta < 0).
    """
    return s.phi - 2.0 * s.theta


def fell_backward(s: WalkerState) -> float:
    """theta' rising through zero: the walker stops and falls back (eq. 9)."""
    return s.theta_dot


def hip_down(s: WalkerState) -> float:
    """The stance leg passed THETA_FALL_RAD without a heel strike."""
    return -s.theta - THETA_FALL_RAD


def lifts_off(slope_rad: float):
    """theta'^2 - cos(theta - slope) rising through 0: the stance foot would leave the ground
    (the flight margin of eq. 9 reaching zero)."""

    def flight(s: WalkerState) -> float:
        return s.theta_dot * s.theta_dot - math.cos(s.theta - slope_rad)

    return flight


#: The compiled integrator's code of each event function above (rk4_kernel).
KERNEL_CODES = {
    mid_stance: rk4_kernel.MID_STANCE,
    swing_foot_contact: rk4_kernel.SWING_FOOT_CONTACT,
    fell_backward: rk4_kernel.FELL_BACKWARD,
    hip_down: rk4_kernel.HIP_DOWN,
}


def watch(name: str, func, direction: int = +1) -> Event:
    """An integrator event for one of the functions above (compiled when the kernel is there)."""
    return Event(name, func, direction, KERNEL_CODES.get(func))


def watch_flight(name: str, slope_rad: float) -> Event:
    """The lift-off event; integrate it with the same ``slope_rad``."""
    return Event(name, lifts_off(slope_rad), +1, rk4_kernel.FLIGHT)
