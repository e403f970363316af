"""Where the walker is in the world: stance foot, hip and swing foot, in leg lengths.

The slope frame has x along the slope (downhill, the walking direction) and y along its normal;
the hip is at foot + (-sin theta, cos theta) and the swing foot at hip + (sin(theta - phi),
-cos(theta - phi)). The world frame (x forward, z up) is the slope frame turned by -slope. At each
heel strike the swing foot becomes the stance foot, so a walk is the chain of foot positions.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from walker_ros.core.model import WalkerState


class Point(NamedTuple):
    x: float
    z: float


class Pose(NamedTuple):
    stance_foot: Point
    hip: Point
    swing_foot: Point


def _to_world(origin: Point, dx: float, dy: float, slope_rad: float) -> Point:
    c, s = math.cos(slope_rad), math.sin(slope_rad)
    return Point(origin.x + c * dx + s * dy, origin.z - s * dx + c * dy)


def pose(stance_foot: Point, s: WalkerState, slope_rad: float) -> Pose:
    hx, hy = -math.sin(s.theta), math.cos(s.theta)
    fx = hx + math.sin(s.theta - s.phi)
    fy = hy - math.cos(s.theta - s.phi)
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
