"""The walker as ``visualization_msgs/MarkerArray`` for RViz and Foxglove: ground, legs, hip."""

from __future__ import annotations

from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point as PointMsg
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from walker_ros.core.kinematics import Point, Pose

FRAME = "world"  # x forward, z up, origin at the first stance foot; metres


def _p(pt: Point, scale: float) -> PointMsg:
    return PointMsg(x=pt.x * scale, y=0.0, z=pt.z * scale)


def walker_markers(stamp: Time, pose: Pose, slope_rad: float, leg_length_m: float) -> MarkerArray:
    import math

    def marker(mid: int, mtype: int, ns: str, color: ColorRGBA) -> Marker:
        m = Marker()
        m.header.stamp = stamp
        m.header.frame_id = FRAME
        m.ns, m.id, m.type, m.action = ns, mid, mtype, Marker.ADD
        m.pose.orientation.w = 1.0
        m.color = color
        return m

    legs = marker(0, Marker.LINE_LIST, "legs", ColorRGBA(r=0.1, g=0.3, b=0.9, a=1.0))
    legs.scale.x = 0.02 * leg_length_m
    legs.points = [
        _p(pose.stance_foot, leg_length_m),
        _p(pose.hip, leg_length_m),
        _p(pose.hip, leg_length_m),
        _p(pose.swing_foot, leg_length_m),
    ]
    hip = marker(1, Marker.SPHERE, "hip", ColorRGBA(r=0.9, g=0.2, b=0.1, a=1.0))
    hip.pose.position = _p(pose.hip, leg_length_m)
    hip.scale.x = hip.scale.y = hip.scale.z = 0.08 * leg_length_m
    ground = marker(2, Marker.LINE_STRIP, "ground", ColorRGBA(r=0.3, g=0.3, b=0.3, a=1.0))
    ground.scale.x = 0.01 * leg_length_m
    c, s = math.cos(slope_rad), math.sin(slope_rad)
    f = pose.stance_foot
    ground.points = [_p(Point(f.x + d * c, f.z - d * s), leg_length_m) for d in (-2.0, 0.0, 2.0)]
    return MarkerArray(markers=[legs, hip, ground])
