"""walker_view: the running stack, live, in the Foxglove app (this PyPI set-up has no
foxglove_bridge).

Serves every topic the recorder records from its start (``qos.WALKER_TOPICS``, the one list both
use: joint states, markers, the step-by-step events, diagnostics, ...) on a Foxglove WebSocket
(the ``foxglove-sdk`` server, subprotocol ``foxglove.sdk.v1``, bound to ``host``, 127.0.0.1 by
default): each topic is a channel with its ``ros2msg`` schema (the same text the bags embed) and
the CDR bytes exactly as received, so the app decodes them as it decodes a bag.
Open the Foxglove app, "Open connection", ``ws://127.0.0.1:8765``, and load the layout
``share/walker_ros/config/foxglove/walker_layout.json``. Message times are the node's clock: sim
time, like every stamp of the stack.
"""

from __future__ import annotations

import sys

from rclpy.qos import HistoryPolicy, QoSProfile

from walker_ros.bag.schema import message_definition
from walker_ros.ros import qos
from walker_ros.ros.node_base import WalkerNode
from walker_ros.ros.params import ConfigError, ParamSpec
from walker_ros.ros.process import run_node

PARAMS = (
    ParamSpec(
        "host",
        "127.0.0.1",
        "address to serve on (loopback by default: opening it to a network is your choice)",
    ),
    ParamSpec("port", 8765, "WebSocket port (0: any free one, logged at start)", (0, 65535)),
    ParamSpec("queue_depth", 100, "subscription queue per topic", (1, 100_000)),
)


class ViewNode(WalkerNode):
    """Foxglove WebSocket view of the walker topics (see the module docstring)."""

    PARAMS = PARAMS

    USE_SIM_TIME = True  # a viewer: rclpy's /clock time source (it is not in the loop)

    def __init__(self, cli_args: list[str] | None = None) -> None:
        super().__init__("view", cli_args=cli_args)
        import foxglove

        p = self.p
        try:
            self.server = foxglove.start_server(name="walker_ros", host=p["host"], port=p["port"])
        except Exception as exc:  # the port is taken, the address is not ours, ...
            raise ConfigError(
                f"parameters 'host' = {p['host']!r}, 'port' = {p['port']}: cannot serve: {exc}"
            ) from None
        self.channels: dict[str, object] = {}
        for topic, (type_name, profile) in qos.WALKER_TOPICS.items():
            schema = foxglove.Schema(
                name=type_name,
                encoding="ros2msg",
                data=message_definition(type_name).encode(),
            )
            channel = foxglove.Channel(topic, message_encoding="cdr", schema=schema)
            self.channels[topic] = channel
            reader = QoSProfile(
                history=HistoryPolicy.KEEP_LAST,
                depth=p["queue_depth"],
                reliability=profile.reliability,
                durability=profile.durability,
            )

            def on_bytes(data: bytes, channel=channel) -> None:
                channel.log(data, log_time=self.get_clock().now().nanoseconds)

            self.create_subscription(qos.msg_class(type_name), topic, on_bytes, reader, raw=True)

    def ready_details(self) -> str:
        return (
            f"serving {len(self.channels)} walker topics on "
            f"ws://{self.p['host']}:{self.server.port} (Foxglove WebSocket)"
        )

    def on_shutdown(self) -> None:
        self.server.stop()


def main(argv: list[str] | None = None) -> int:
    return run_node(ViewNode, "walker_view", argv)


if __name__ == "__main__":
    sys.exit(main())
