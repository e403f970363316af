"""walker_push: send one push (impulse > 0) or pull (< 0) to the running walker.

The impulse is horizontal, at the hip, in units of M sqrt(g l). With --at-step K it is applied at
the mid-stance of step K, before that event is published (reproducible); without, on arrival.
"""

from __future__ import annotations

import argparse
import math
import sys
import time


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="walker_push", description=__doc__)
    p.add_argument("--impulse", type=float, required=True, help="push > 0, pull < 0 (M sqrt(g l))")
    p.add_argument("--at-step", type=int, help="apply at the mid-stance of this step")
    p.add_argument("--topic", default="/walker/disturbance", help="disturbance topic")
    p.add_argument("--node", default="sim", help="name of the simulator node")
    p.add_argument("--timeout", type=float, default=30.0, help="seconds to wait for the simulator")
    args, ros_args = p.parse_known_args(argv)
    if not math.isfinite(args.impulse):
        p.error("--impulse must be a finite number")
    if args.at_step is not None and args.at_step < 0:
        p.error("--at-step must be >= 0")

    import rclpy
    from rclpy.duration import Duration
    from walker_msgs.msg import Disturbance

    from walker_ros.ros import qos

    rclpy.init(args=[sys.argv[0], *ros_args])
    node = rclpy.create_node("walker_push")
    try:
        pub = node.create_publisher(Disturbance, args.topic, qos.DISTURBANCE)
        deadline = time.monotonic() + args.timeout

        def sim_matched() -> bool:
            # The simulator must be among the subscribers, and every known subscriber matched
            # (the recorder subscribes too; a push matched only to it would be lost to the sim).
            subs = node.get_subscriptions_info_by_topic(args.topic)
            if not any(i.node_name == args.node for i in subs):
                return False
            return pub.get_subscription_count() >= len(subs)

        while not sim_matched():
            if time.monotonic() > deadline:
                print(
                    f"walker_push: nobody subscribes to {args.topic} after {args.timeout} s; is "
                    "sim_node running with the same ROS_DOMAIN_ID?",
                    file=sys.stderr,
                )
                return 1
            rclpy.spin_once(node, timeout_sec=0.05)
        msg = Disturbance(impulse=args.impulse, at_step=args.at_step is not None)
        msg.step = args.at_step or 0
        msg.header.stamp = node.get_clock().now().to_msg()
        pub.publish(msg)
        if not pub.wait_for_all_acked(Duration(seconds=args.timeout)):
            print("walker_push: the simulator did not acknowledge the push", file=sys.stderr)
            return 1
        when = f"at step {args.at_step}" if args.at_step is not None else "now"
        print(f"walker_push: impulse {args.impulse:+g} sent ({when})")
        return 0
    finally:
        node.destroy_node()
        rclpy.shutdown()


if __name__ == "__main__":
    sys.exit(main())
