"""The baselines of the ROS target: a ping-pong between two processes with the stack's own message
types and QoS: ping sends a sensor_msgs/JointState like sim_node's, pong answers with a
walker_msgs/HipTorque, one at a time.

- ``bare``: rclpy as its tutorials use it - message objects, ``SingleThreadedExecutor`` (what
  ``rclpy.spin`` runs). This is the issue's baseline.
- ``tuned``: the same exchange written the way the walker nodes are - ``EventsExecutor``, raw
  subscriptions and pre-serialized bytes (``walker_ros.cdr``) - so the stack can also be compared
  with the fastest transport this rclpy offers.

Run as ``python pingpong.py pong bare|tuned`` and ``python pingpong.py ping bare|tuned SECONDS``;
ping prints round trips per second."""

from __future__ import annotations

import sys
import time

import rclpy
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import JointState
from walker_msgs.msg import HipTorque

from walker_ros import cdr
from walker_ros.core.dynamics.state import WalkerState
from walker_ros.core.sim.sensors import DEFAULT_FOOT_MASS_KG, SiJoints
from walker_ros.ros import qos
from walker_ros.ros.convert import JOINT_STATE_CDR, joint_state_bytes

SI = SiJoints.of_robot(
    1.0, 9.81, DEFAULT_FOOT_MASS_KG
)  # the sim's conversion to SI (rad/s, N m), as in the stack


def _executor(kind: str):
    if kind == "tuned":
        from rclpy.experimental import EventsExecutor

        return EventsExecutor()
    return SingleThreadedExecutor()


def main() -> int:
    role, kind = sys.argv[1], sys.argv[2]
    tuned = kind == "tuned"
    rclpy.init()
    node = rclpy.create_node(f"bench_{role}_{kind}")
    ex = _executor(kind)
    ex.add_node(node)
    if role == "pong":
        pub = node.create_publisher(HipTorque, "/bench/answer", qos.CONTROL)

        def on_js(m: JointState) -> None:
            pub.publish(
                HipTorque(
                    tick=m.header.stamp.nanosec, step=0, swing_active=True, effort=m.position[1]
                )
            )

        def on_js_bytes(data: bytes) -> None:
            v = JOINT_STATE_CDR.unpack(data)
            if v is not None:
                pub.publish(cdr.HIP_TORQUE.pack(v[0], v[1], v[1], 0, True, v[3]))

        if tuned:
            node.create_subscription(JointState, "/bench/ask", on_js_bytes, qos.CONTROL, raw=True)
        else:
            node.create_subscription(JointState, "/bench/ask", on_js, qos.CONTROL)
        try:
            while rclpy.ok():
                ex.spin_once(timeout_sec=0.25)
        except Exception:
            pass
        return 0
    seconds = float(sys.argv[3])
    pub = node.create_publisher(JointState, "/bench/ask", qos.CONTROL)
    got = {"n": 0}

    def on_answer(_m) -> None:
        got["n"] += 1

    node.create_subscription(HipTorque, "/bench/answer", on_answer, qos.CONTROL, raw=tuned)
    while pub.get_subscription_count() == 0 or node.count_publishers("/bench/answer") == 0:
        ex.spin_once(timeout_sec=0.05)
    time.sleep(1.0)
    state = WalkerState(0.1, 0.3, 0.2, 0.4)

    def ask(i: int) -> None:
        if tuned:
            pub.publish(joint_state_bytes(i % 1_000_000_000, state, 0.0, SI))
            return
        m = JointState(
            name=["stance_leg", "hip"], position=[0.1, 0.2], velocity=[0.3, 0.4], effort=[0.0, 0.0]
        )
        m.header.stamp.nanosec = i % 1_000_000_000
        pub.publish(m)

    for i in range(50):  # warm-up
        target = got["n"] + 1
        ask(i)
        while got["n"] < target:
            ex.spin_once(timeout_sec=1.0)
    n0, t0 = got["n"], time.perf_counter()
    i = 0
    while time.perf_counter() - t0 < seconds:
        target = got["n"] + 1
        ask(i)
        i += 1
        while got["n"] < target:
            ex.spin_once(timeout_sec=1.0)
    rate = (got["n"] - n0) / (time.perf_counter() - t0)
    print(f"{rate:.1f}")
    node.destroy_node()
    rclpy.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
