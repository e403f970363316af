"""Publish one filled message of every walker_msgs type, repeatedly, until SIGINT."""

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.qos import QoSDurabilityPolicy, QoSProfile, QoSReliabilityPolicy

from helpers.msg_fill import CUSTOM_TYPES, fill, msg_class


def main() -> None:
    rclpy.init()
    node = rclpy.create_node("walker_test_publisher")
    qos = QoSProfile(
        depth=10,
        reliability=QoSReliabilityPolicy.RELIABLE,
        durability=QoSDurabilityPolicy.TRANSIENT_LOCAL,
    )
    pubs = {n: node.create_publisher(msg_class(n), f"/walker_test/{n}", qos) for n in CUSTOM_TYPES}

    def tick() -> None:
        for name, pub in pubs.items():
            pub.publish(fill(name))

    node.create_timer(0.2, tick)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
