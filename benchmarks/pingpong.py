"""The baseline of the ROS target: a bare rclpy ping-pong between two processes, with the stack's
own message types and QoS: ping sends a sensor_msgs/JointState like sim_node's, pong answers with
a walker_msgs/HipTorque, one at a time. Run as ``python pingpong.py pong`` and
``python pingpong.py ping SECONDS``; ping prints round trips per second."""

from __future__ import annotations

import sys
import time

import rclpy
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import JointState
from walker_msgs.msg import HipTorque

from walker_ros.ros import qos


def main() -> int:
    role = sys.argv[1]
    rclpy.init()
    node = rclpy.create_node(f"bench_{role}")
    ex = SingleThreadedExecutor()  # bare rclpy, as rclpy.spin uses
    ex.add_node(node)
    if role == "pong":
        pub = node.create_publisher(HipTorque, "/bench/answer", qos.CONTROL)

        def on_js(m: JointState) -> None:
            pub.publish(
                HipTorque(
                    tick=m.header.stamp.nanosec, step=0, swing_active=True, effort=m.position[1]
                )
            )

        node.create_subscription(JointState, "/bench/ask", on_js, qos.CONTROL)
        try:
            ex.spin()
        except Exception:
            pass
        return 0
    seconds = float(sys.argv[2])
    pub = node.create_publisher(JointState, "/bench/ask", qos.CONTROL)
    got = {"n": 0}
    node.create_subscription(
        HipTorque, "/bench/answer", lambda m: got.__setitem__("n", got["n"] + 1), qos.CONTROL
    )
    while pub.get_subscription_count() == 0 or node.count_publishers("/bench/answer") == 0:
        ex.spin_once(timeout_sec=0.05)
    time.sleep(1.0)

    def ask(i: int) -> None:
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
