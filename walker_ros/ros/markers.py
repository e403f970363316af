"""The walker as ``visualization_msgs/MarkerArray`` for RViz and Foxglove: ground, legs, hip."""

from __future__ import annotations

import math
import struct

from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point as PointMsg
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from walker_ros.core.kinematics import Point, Pose

FRAME = "world"  # x forward, z up, origin at the first stance foot; metres


def _p(pt: Point, scale: float) -> PointMsg:
    return PointMsg(x=pt.x * scale, y=0.0, z=pt.z * scale)


def walker_markers(stamp: Time, pose: Pose, slope_rad: float, leg_length_m: float) -> MarkerArray:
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


class MarkerBytes:
    """``serialize_message(walker_markers(...))`` without building the messages (the sim sends
    markers every few ticks, and building and converting a MarkerArray costs ~130 us).

    The array always has the same shape, so its bytes are a template: it is serialized once with
    sentinel values in the changing fields (the three stamps, the leg and ground points, the hip
    position), their offsets are found, and each call writes the new values there.
    """

    _SEC, _NSEC, _X = 0x3A5A0000, 0x0B5A0000, 7.0e6

    def __init__(self, leg_length_m: float) -> None:
        from rclpy.serialization import serialize_message

        self.leg_length_m = leg_length_m
        k = iter(range(1, 1000))
        sentinel_pose = Pose(*(Point(self._X + next(k), self._X + next(k)) for _ in range(3)))
        stamp = Time(sec=self._SEC, nanosec=self._NSEC)
        # the ground's points depend on the slope: give them their own sentinels below
        arr = walker_markers(stamp, sentinel_pose, 0.0, leg_length_m)
        ground = arr.markers[2]
        for i, p in enumerate(ground.points):
            p.x, p.z = self._X + 100 + 2 * i, self._X + 101 + 2 * i
        blob = serialize_message(arr)

        def find(fmt: str, value) -> list[int]:
            pat = struct.pack("<" + fmt, value)
            out, i = [], blob.find(pat)
            while i >= 0:
                out.append(i)
                i = blob.find(pat, i + 1)
            return out

        self.sec_at = find("i", self._SEC)
        self.nsec_at = find("I", self._NSEC)
        if len(self.sec_at) != 3 or len(self.nsec_at) != 3:
            raise RuntimeError("unexpected MarkerArray layout")
        s = leg_length_m

        def at(v: float) -> int:
            (i,) = find("d", v)
            return i

        sf, hip, sw = sentinel_pose
        # legs: stance foot, hip, hip, swing foot; hip marker: position; ground: 3 points
        self.legs_at = [
            find("d", sf.x * s),
            find("d", sf.z * s),
            find("d", hip.x * s),
            find("d", hip.z * s),
            find("d", sw.x * s),
            find("d", sw.z * s),
        ]
        self.ground_at = [(at(self._X + 100 + 2 * i), at(self._X + 101 + 2 * i)) for i in range(3)]
        if [len(v) for v in self.legs_at] != [1, 1, 3, 3, 1, 1]:
            raise RuntimeError("unexpected MarkerArray layout")
        self.template = blob

    def encode(self, stamp_ns: int, pose: Pose, slope_rad: float) -> bytes:
        s = self.leg_length_m
        buf = bytearray(self.template)
        sec, nsec = divmod(stamp_ns, 1_000_000_000)
        for i in self.sec_at:
            struct.pack_into("<i", buf, i, sec)
        for i in self.nsec_at:
            struct.pack_into("<I", buf, i, nsec)
        sf, hip, sw = pose
        for offsets, v in zip(self.legs_at, (sf.x, sf.z, hip.x, hip.z, sw.x, sw.z), strict=True):
            for i in offsets:
                struct.pack_into("<d", buf, i, v * s)
        c, sn = math.cos(slope_rad), math.sin(slope_rad)
        for (ix, iz), d in zip(self.ground_at, (-2.0, 0.0, 2.0), strict=True):
            struct.pack_into("<d", buf, ix, (sf.x + d * c) * s)
            struct.pack_into("<d", buf, iz, (sf.z - d * sn) * s)
        return bytes(buf)
