"""walker_push: send one push (impulse > 0) or pull (< 0) to the running walker, and report what
the simulator did with it.

The impulse is horizontal, at the hip, in units of M sqrt(g l). With --at-step K it is applied at
the mid-stance of step K, before that event is published (reproducible); without, on arrival.
walker_push waits until the simulator subscribes to the disturbance topic, and the recorder too if
one runs (one this process has discovered, or the one the simulator waits for: its
`recorder_node` parameter, asked over its parameter service, so that a recorder this process has
not discovered yet is waited for rather than missed), and every other subscriber it knows of is
matched; it sends the request with an id of its own and
waits for the simulator's answer on /walker/disturbance_outcome: exit 0 when it was applied or
scheduled, 3 when the simulator refused it (the reason is printed), 1 when no simulator answered
in time. A launcher run walks in a ROS domain of its own: join it with --run BAG (the run's --bag)
or --domain N (the launcher prints it).
"""

from __future__ import annotations

import os
import random
import sys
import time

from walker_ros.cli import run_domain
from walker_ros.cli.common import INT32_MAX, ArgumentParser, float_in, int_in

EXIT_REFUSED = 3


def build_parser() -> ArgumentParser:
    """The command line of walker_push (also read by walker_docs)."""
    p = ArgumentParser(prog="walker_push", description=__doc__)
    p.add_argument(
        "--impulse",
        type=float_in(-1e6, 1e6),
        required=True,
        help="push > 0, pull < 0 (M sqrt(g l)); the simulator refuses one beyond its max_impulse",
    )
    p.add_argument(
        "--at-step", type=int_in(0, INT32_MAX), help="apply at the mid-stance of this step"
    )
    p.add_argument("--topic", default="/walker/disturbance", help="disturbance topic")
    p.add_argument(
        "--outcome-topic", default="/walker/disturbance_outcome", help="the simulator's answers"
    )
    p.add_argument("--node", default="sim", help="name of the simulator node")
    p.add_argument(
        "--recorder",
        default="recorder",
        help="if a node of this name runs, wait until it subscribes too, so the push is recorded",
    )
    p.add_argument(
        "--timeout",
        type=float_in(0.0, 1e6, lo_open=True),
        default=30.0,
        help="seconds to wait for the simulator",
    )
    run_domain.add_arguments(p)
    return p


def main(argv: list[str] | None = None) -> int:
    p = build_parser()
    args, ros_args = p.parse_known_args(argv)
    run_domain.apply(p, args)

    import rclpy
    from rclpy.duration import Duration
    from rclpy.parameter import Parameter
    from walker_msgs.msg import Disturbance, DisturbanceOutcome

    from walker_ros.ros import qos, shm_ports

    # sim time like every node of the stack: the request is stamped on the sim's clock
    from walker_ros.ros.rclpy_compat import SimTimeNode

    # It finds the simulator by its node name: its participant must not take a killed one's port
    # that a live writer still maps, or the node names never reach it (shm_ports)
    with shm_ports.claim_stale_ports():
        rclpy.init(args=[sys.argv[0], *ros_args])
        node = SimTimeNode(
            "walker_push", parameter_overrides=[Parameter("use_sim_time", value=True)]
        )
    request_id = random.SystemRandom().getrandbits(63) | 1  # never 0 (0: "no id")
    answers: list = []
    try:
        pub = node.create_publisher(Disturbance, args.topic, qos.DISTURBANCE)
        answer_sub = node.create_subscription(
            DisturbanceOutcome,
            args.outcome_topic,
            lambda m: answers.append(m) if m.request_id == request_id else None,
            qos.EVENTS,
        )
        deadline = time.monotonic() + args.timeout
        sim_graph = _SimGraph(node, args.node)
        missing: list[str] = []  # recorders the simulator has that are not matched yet

        def sim_matched() -> bool:
            # The simulator must be among the subscribers, and every known subscriber matched
            # (the recorder subscribes too; a push matched only to it would be lost to the sim);
            # and its answers must reach us.
            subs = node.get_subscriptions_info_by_topic(args.topic)
            readers = {i.node_name for i in subs}
            if args.node not in readers:
                return False
            graph = sim_graph.nodes()
            if graph is None:
                return False  # the simulator's answer is awaited
            recorders = graph | ({args.recorder} & set(node.get_node_names()))
            if not recorders <= readers:
                missing[:] = sorted(recorders - readers)
                return False  # a recorder's subscription is not discovered yet
            if pub.get_subscription_count() < len(subs):
                return False
            answering = node.get_publishers_info_by_topic(args.outcome_topic)
            return any(i.node_name == args.node for i in answering) and (
                answer_sub.get_publisher_count() >= len(answering)
            )

        while not sim_matched():
            if time.monotonic() > deadline and missing:
                print(
                    f"walker_push: the simulator's recorder {', '.join(missing)} did not "
                    f"subscribe to {args.topic} within {args.timeout:g} s; nothing was sent "
                    "(a push it did not record would be missing from the bag)",
                    file=sys.stderr,
                )
                return 1
            if time.monotonic() > deadline:
                print(
                    f"walker_push: no simulator node '{args.node}' matched on {args.topic} "
                    f"within {args.timeout:g} s; is sim_node running in ROS domain "
                    f"{os.environ.get('ROS_DOMAIN_ID', '0')}? (a launcher run: --run BAG)",
                    file=sys.stderr,
                )
                return 1
            rclpy.spin_once(node, timeout_sec=0.05)
        msg = Disturbance(
            impulse=args.impulse, at_step=args.at_step is not None, request_id=request_id
        )
        msg.step = args.at_step or 0
        msg.header.stamp = node.get_clock().now().to_msg()
        pub.publish(msg)
        if not pub.wait_for_all_acked(Duration(seconds=args.timeout)):
            print("walker_push: the simulator did not acknowledge the push", file=sys.stderr)
            return 1
        while not answers:
            if time.monotonic() > deadline + args.timeout:
                print(
                    f"walker_push: the simulator received the push but sent no answer on "
                    f"{args.outcome_topic} within {args.timeout:g} s",
                    file=sys.stderr,
                )
                return 1
            rclpy.spin_once(node, timeout_sec=0.05)
        ans = answers[0]
        when = f"at step {args.at_step}" if args.at_step is not None else "now"
        if ans.status == DisturbanceOutcome.REFUSED:
            print(
                f"walker_push: impulse {args.impulse:+g} ({when}) REFUSED by the simulator: "
                f"{ans.reason}",
                file=sys.stderr,
            )
            return EXIT_REFUSED
        if ans.status == DisturbanceOutcome.APPLIED:
            print(
                f"walker_push: impulse {args.impulse:+g} applied ({when}) during step {ans.step}, "
                f"sim time {ans.time_dimensionless:.6f} (dimensionless)"
            )
        else:
            print(f"walker_push: impulse {args.impulse:+g} {ans.status} at step {ans.step}")
        return 0
    finally:
        node.destroy_node()
        rclpy.shutdown()


class _SimGraph:
    """The recorder of the simulator's graph (its ``recorder_node`` parameter, which it waits for
    before walking), fetched once over its parameter service once the simulator is discovered:
    this process may discover the simulator well before the recorder (measured under a 1 kHz run:
    only the simulator known when the push was sent, and the push missing from the bag). Empty if
    the service does not answer within a few seconds (a simulator of another make: then only a
    recorder discovered here is waited for)."""

    def __init__(self, node, sim_name: str) -> None:
        self.node = node
        self.sim_name = sim_name
        self.names: set[str] | None = None
        self.client = None
        self.future = None
        self.asked_at = 0.0

    def nodes(self) -> set[str] | None:
        """The simulator's recorder (a set of zero or one name), None while its answer is
        awaited."""
        if self.names is None:
            self._poll()
        return self.names

    def _poll(self) -> None:
        from rcl_interfaces.srv import GetParameters

        if self.client is None:
            ns = next(
                (n for s, n in self.node.get_node_names_and_namespaces() if s == self.sim_name),
                None,
            )
            if ns is None:
                return
            fqn = f"{ns.rstrip('/')}/{self.sim_name}"
            self.client = self.node.create_client(GetParameters, f"{fqn}/get_parameters")
            self.asked_at = time.monotonic()
        if self.future is None:
            if self.client.service_is_ready():
                self.future = self.client.call_async(GetParameters.Request(names=["recorder_node"]))
            elif time.monotonic() - self.asked_at > 2.0:
                self.names = set()
        elif self.future.done():
            res = self.future.result()
            value = res.values[0].string_value if res and res.values else ""
            self.names = {value.rstrip("/").rsplit("/", 1)[-1]} if value.strip("/") else set()
        elif time.monotonic() - self.asked_at > 4.0:
            self.names = set()


if __name__ == "__main__":
    sys.exit(main())
