"""Event functions of the hybrid dynamics; each rises through zero when its event happens.

Shared by the simulator, the passive-gait tools and the swing controller's predictions, so they
all agree on what a mid-stance, a strike or a fall is.
"""

from __future__ import annotations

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
