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


#: Least relative slope d(phi - 2 theta)/d theta at which a swing leg is held to pass the stance
#: leg at a valley (``valley_pass_dip``; the clearance walker passes at least this steeply there).
VALLEY_PASS_SLOPE = 2.0


def least_valley_dip(vertex_rad: float) -> float:
    """Geometric infimum of the swing-foot dip (leg lengths) at the stance foot's terrain corner:
    0 unless the corner is a valley (``vertex_rad`` = this stance's slope minus the last one's
    < 0), then 1 - cos(Delta / 2) ~ Delta^2 / 8 with Delta = -``vertex_rad``.

    With theta the stance angle from this stance's slope normal and phi the leg angle, the
    foot is above the ground behind (phi > 0, the last stance's line) iff phi >= 2 (theta +
    Delta) and ahead (phi < 0) iff phi <= 2 theta (``foot_height_over_ground``); the legs pass at
    phi = 0, so at a valley a band of width 2 Delta in phi - 2 theta is below ground. Along any
    swing path (theta decreasing) that passes at theta_p, the foot crosses phi = theta + Delta
    behind at some theta >= theta_p, where it is 1 - cos(theta + Delta) deep (the deepest point of
    the arc at that theta), and phi = theta ahead at some theta <= theta_p, 1 - cos(theta) deep.
    The larger of the two is least, 1 - cos(Delta / 2), with both crossings at theta_p = -Delta/2
    (the bisector of the corner): a pass at that angle at infinite relative leg speed. A finite
    speed costs more (``valley_pass_dip``)."""
    delta = -vertex_rad
    return 1.0 - math.cos(0.5 * delta) if delta > 0.0 else 0.0


def valley_pass_dip(vertex_rad: float, pass_slope: float = VALLEY_PASS_SLOPE) -> float:
    """Deepest swing-foot dip (leg lengths) of a straight pass phi = (2 + c) (theta - theta_p)
    through the valley's band, c = ``pass_slope`` > 0, at the best pass angle theta_p =
    ``vertex_rad`` / 2 (the bisector: the two sides are mirror images there, and moving theta_p
    deepens one of them). Exact (trigonometric); ~ (2 + c) Delta^2 / (8 c) for small Delta, which
    tends to ``least_valley_dip`` as c grows. 0 unless the corner is a valley.

    Ahead of the stance foot at xi = theta - theta_p in (-Delta / c, 0) the foot is
    cos(theta - phi) - cos(theta) deep; its maximum is where (k - 1) sin(theta - phi) +
    sin(theta) = 0 (k = 2 + c), found by bisection (the left side changes sign on the interval).
    """
    delta = -vertex_rad
    if not delta > 0.0:
        return 0.0
    if not pass_slope > 0.0:
        raise ValueError("pass_slope must be > 0")
    k = 2.0 + pass_slope

    def depth_and_slope(xi: float) -> tuple[float, float]:
        theta = xi - 0.5 * delta
        rel = theta - k * xi  # theta - phi
        return math.cos(rel) - math.cos(theta), (k - 1.0) * math.sin(rel) + math.sin(theta)

    lo, hi = -delta / pass_slope, 0.0  # slope > 0 at lo, < 0 at hi
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if depth_and_slope(mid)[1] > 0.0:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-15:
            break
    return max(depth_and_slope(0.5 * (lo + hi))[0], 0.0)


def allowed_dip(vertex_rad: float) -> float:
    """The dip a step may have without counting as a trip (``DIP_TOLERANCE`` added by the
    caller): the straight pass at ``VALLEY_PASS_SLOPE`` at the bisector of a valley
    (``valley_pass_dip``), 0 on a flat corner or a ridge (where the legs can pass at mid-stance
    with the foot on or above the ground). ``least_valley_dip`` is the geometric floor below it
    (not reachable at a finite leg speed)."""
    return valley_pass_dip(vertex_rad, VALLEY_PASS_SLOPE)


def is_trip(min_foot_height: float, vertex_rad: float) -> bool:
    """A step whose swing foot went deeper than ``allowed_dip`` + ``DIP_TOLERANCE``."""
    return -min_foot_height > allowed_dip(vertex_rad) + DIP_TOLERANCE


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
