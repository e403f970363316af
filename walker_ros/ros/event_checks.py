"""Why an event message cannot be used, or None if it can: the checks the nodes' callbacks make
before a message goes into a step join (``WalkerNode.take_step``), one function a check."""

from __future__ import annotations

import math


def mid_stance_problem(msg) -> str | None:
    """A ``walker_msgs/MidStance`` whose mid-stance velocity is not a number."""
    if not math.isfinite(msg.theta_dot):
        return f"theta_dot {msg.theta_dot}"
    return None


def forward_mid_stance_problem(msg) -> str | None:
    """A ``walker_msgs/MidStance`` whose velocity is not forward (theta' < 0, the walker's sign
    convention): the DCLF law (eq. 11-18) is defined for walking gaits only."""
    if not (math.isfinite(msg.theta_dot) and msg.theta_dot < 0.0):
        return f"theta_dot {msg.theta_dot} is not a forward velocity"
    return None


def slope_estimate_problem(msg) -> str | None:
    """A ``walker_msgs/SlopeEstimate`` whose slope is not a number."""
    if not math.isfinite(msg.slope):
        return f"slope {msg.slope}"
    return None


def contact_problem(msg) -> str | None:
    """A ``walker_msgs/Contact`` whose measurements are not numbers, or whose hip angle before
    the strike is not that of a strike (-pi < phi- < 0)."""
    vals = (msg.theta_dot_before, msg.phi_before, msg.stance_angle_to_gravity)
    if not all(math.isfinite(v) for v in vals) or not -math.pi < msg.phi_before < 0.0:
        return f"unusable contact measurements {vals}"
    return None
