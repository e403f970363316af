"""Where the walker is in the world: stance foot, hip and swing foot, in leg lengths.

The slope frame has x along the slope (downhill, the walking direction) and y along its normal;
the hip is at foot + (-sin theta, cos theta) and the swing foot at hip + (sin(theta - phi),
-cos(theta - phi)). The world frame (x forward, z up) is the slope frame turned by -slope. At each
heel strike the swing foot becomes the stance foot, so a walk is the chain of foot positions.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from walker_ros.core.dynamics.state import WalkerState

#: Share of the foot-ahead interval left out at each end by ``min_clearance_ahead`` (both ends are
#: zeros of the height: the end of the mid-stance scuffing and the strike).
CLEARANCE_TRIM = 0.05


#: A swing foot this far (leg lengths) below the ground line is a dip, a trip in the robustness
#: statistics; below it is the integration's rounding at the two zeros of a swing (strike, start).
DIP_TOLERANCE = 1e-6


class Point(NamedTuple):
    x: float
    z: float


class Pose(NamedTuple):
    stance_foot: Point
    hip: Point
    swing_foot: Point


def swing_foot_height(theta, phi):
    """Height of the swing foot above the slope line, in leg lengths: cos(theta) - cos(theta - phi)
    (floats or arrays). Zero at phi = 0 (mid-stance scuffing, ignored by the model) and at
    phi = 2 theta (heel strike)."""
    return np.cos(theta) - np.cos(theta - phi)


def foot_height_over_ground(theta, phi, vertex_rad=0.0):
    """Height of the swing foot above the ground it is over, in leg lengths (floats or arrays):
    ahead of the stance foot (phi < 0) the stance's slope line, behind it (phi > 0) the line of the
    previous stance, whose slope is ``vertex_rad`` less (the slope change at the stance foot,
    new minus old; theta there is theta - vertex_rad). Both lines go through the stance foot."""
    behind = np.cos(theta - vertex_rad) - np.cos(theta - vertex_rad - phi)
    return np.where(np.asarray(phi) > 0.0, behind, swing_foot_height(theta, phi))


def min_clearance_ahead(
    t: np.ndarray, theta: np.ndarray, phi: np.ndarray, strike_time: float
) -> float:
    """Least swing-foot height over the middle 90 % of the part of a swing, sampled at times ``t``
    up to ``strike_time``, during which the foot is ahead of the stance foot and above the ground
    (phi < 0 and phi < 2 theta); nan if there is no such sample."""
    ahead = (phi < 0.0) & (phi - 2.0 * theta < 0.0)
    if not ahead.any():
        return math.nan
    t, theta, phi = t[ahead], theta[ahead], phi[ahead]
    t0 = t[0]
    span = strike_time - t0
    inner = (t >= t0 + CLEARANCE_TRIM * span) & (t <= strike_time - CLEARANCE_TRIM * span)
    if not inner.any():
        return math.nan
    return float(np.min(swing_foot_height(theta[inner], phi[inner])))


def max_dip_ahead(theta: np.ndarray, phi: np.ndarray) -> float:
    """Greatest depth (leg lengths, >= 0) of the swing foot below the ground line while it is ahead
    of the stance foot (phi < 0 and phi > 2 theta), over the samples of a swing up to its strike;
    0 if it never is. This is the interval ``min_clearance_ahead`` leaves out: the swing foot has
    passed the stance foot but not yet come out above the ground line. The model does not collide
    the foot with the ground there (the strike guard is armed only for the crossing of the ground
    line from above, which ends the swing): like the mid-stance scuffing of the passive walker
    it is ignored, and a real walker would need foot clearance (e.g. knees) to do this step."""
    below = (phi < 0.0) & (phi - 2.0 * theta > 0.0)
    if not below.any():
        return 0.0
    return max(0.0, -float(np.min(swing_foot_height(theta[below], phi[below]))))


def _to_world(origin: Point, dx: float, dy: float, slope_rad: float) -> Point:
    c, s = math.cos(slope_rad), math.sin(slope_rad)
    return Point(origin.x + c * dx + s * dy, origin.z - s * dx + c * dy)


def pose(stance_foot: Point, s: WalkerState, slope_rad: float) -> Pose:
    hx, hy = -math.sin(s.theta), math.cos(s.theta)
    fx = hx + math.sin(s.theta - s.phi)
    fy = float(swing_foot_height(s.theta, s.phi))
    return Pose(
        stance_foot,
        _to_world(stance_foot, hx, hy, slope_rad),
        _to_world(stance_foot, fx, fy, slope_rad),
    )


class FootTrack:
    """The stance foot's world position, moved to the swing foot at every heel strike."""

    def __init__(self) -> None:
        self.stance_foot = Point(0.0, 0.0)

    def on_strike(self, before: WalkerState, slope_rad: float) -> None:
        self.stance_foot = pose(self.stance_foot, before, slope_rad).swing_foot
