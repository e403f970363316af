"""The read-only ``ros2`` verbs a ROS user types first, for this PyPI set-up (no ros2cli): the
``ros2`` shim (scripts/ros2, installed as .venv/bin/ros2) hands every verb but ``run`` to
``main`` here, unless a real ``ros2`` is further on PATH (then that one does everything).

    ros2 run PKG EXECUTABLE [ARGS...]        (the shim itself)
    ros2 pkg list | prefix PKG | executables [PKG]
    ros2 node list [-a] [-c]
    ros2 topic list [-t] [-c]
    ros2 topic info TOPIC [-v]
    ros2 topic echo TOPIC [TYPE] [--once]
    ros2 topic hz TOPIC [-w WINDOW]
    ros2 param list|get|set|dump NODE ...     (walker_param)

Output is shaped like ros2cli's: names one a line, sorted; ``echo`` prints each message's
fields as YAML followed by ``---``; ``hz`` prints, once a second, the average rate and the min,
max and standard deviation of the intervals over the last WINDOW messages. There is no daemon:
the graph is what this process discovers within ``--spin-time`` seconds. Every verb works in
the environment's ROS domain (``ROS_DOMAIN_ID``), or joins a launcher run with ``--run BAG``
or ``--domain N`` (as walker_push does). Things this shim adds: ``hz --reports N`` (stop after
N reports) and ``echo --timeout S`` (give up when nothing came).
"""

from __future__ import annotations

import argparse
import itertools
import math
import os
import sys
import time
from typing import Any

from walker_ros import exit_codes
from walker_ros.cli import run_domain
from walker_ros.cli.common import ArgumentParser, float_in, int_in

#: verbs that this shim does not have -> the walker tool that does the job here
INSTEAD = {
    ("bag", "info"): "walker_bag info BAG",
    ("bag", "play"): "walker_replay BAG",
    ("bag", "record"): "ros2 run walker_ros recorder_node --ros-args -p bag_path:=DIR",
    ("bag", "reindex"): "walker_bag repair BAG",
    ("bag",): "walker_bag (info, repair) and walker_replay BAG",
    ("topic", "pub"): "walker_push --impulse J [--at-step K] (the only input a user sends)",
    ("launch",): "walker_stack --scenario FILE --bag DIR",
}
VERBS = ("run", "pkg", "node", "topic", "param")
SPIN_S = 2.0  # default discovery time (Fast DDS matched in ~2.6 s at worst here)
HZ_WINDOW = 10_000  # ros2cli's default


# -- the graph ------------------------------------------------------------------------------------
class _Graph:
    """A hidden node of its own context (so that it can run inside a process that already uses
    rclpy, such as a test)."""

    def __init__(self) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor

        self.rclpy = rclpy
        self.context = rclpy.Context()
        rclpy.init(args=[], context=self.context)
        self.node = rclpy.create_node(
            f"_ros2_walker_{os.getpid()}",
            context=self.context,
            start_parameter_services=False,
        )
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def spin(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=min(0.05, max(0.0, end - time.monotonic())))

    def topic_types(self, topic: str) -> list[str]:
        return next((t for n, t in self.node.get_topic_names_and_types() if n == topic), [])

    def wait_for_topic(self, topic: str, seconds: float) -> list[str]:
        end = time.monotonic() + seconds
        while True:
            types = self.topic_types(topic)
            if types or time.monotonic() >= end:
                return types
            self.executor.spin_once(timeout_sec=0.05)

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        self.rclpy.shutdown(context=self.context)


def _hidden(name: str) -> bool:
    return any(part.startswith("_") for part in name.split("/") if part)


# -- pkg ------------------------------------------------------------------------------------------
def _ament_packages() -> dict[str, str]:
    """package -> prefix, the first prefix of AMENT_PREFIX_PATH that has it (as ament_index)."""
    out: dict[str, str] = {}
    for prefix in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep):
        index = os.path.join(prefix, "share", "ament_index", "resource_index", "packages")
        if prefix and os.path.isdir(index):
            for pkg in os.listdir(index):
                out.setdefault(pkg, prefix)
    return out


def _executables(prefix: str, pkg: str) -> list[str]:
    libdir = os.path.join(prefix, "lib", pkg)
    if not os.path.isdir(libdir):
        return []
    return sorted(
        f
        for f in os.listdir(libdir)
        if os.path.isfile(os.path.join(libdir, f)) and os.access(os.path.join(libdir, f), os.X_OK)
    )


def pkg(args: argparse.Namespace) -> int:
    packages = _ament_packages()
    if args.pkg_verb == "list":
        print("\n".join(sorted(packages)))
        return 0
    if args.package is not None and args.package not in packages:
        print("Package not found", file=sys.stderr)
        return 1
    if args.pkg_verb == "prefix":
        print(packages[args.package])
        return 0
    names = [args.package] if args.package else sorted(packages)
    for name in names:
        for exe in _executables(packages[name], name):
            print(f"{name} {exe}")
    return 0


# -- node and topic lists -------------------------------------------------------------------------
def node_list(args: argparse.Namespace) -> int:
    g = _Graph()
    try:
        g.spin(args.spin_time)
        own = g.node.get_fully_qualified_name()
        names = sorted(
            {n for n in g.node.get_fully_qualified_node_names() if n != own}
            if args.all
            else {n for n in g.node.get_fully_qualified_node_names() if not _hidden(n)}
        )
    finally:
        g.close()
    print(len(names) if args.count_nodes else "\n".join(names))
    return 0


def topic_list(args: argparse.Namespace) -> int:
    g = _Graph()
    try:
        g.spin(args.spin_time)
        topics = sorted(g.node.get_topic_names_and_types())
    finally:
        g.close()
    if args.count_topics:
        print(len(topics))
        return 0
    for name, types in topics:
        print(f"{name} [{', '.join(types)}]" if args.show_types else name)
    return 0


def _duration(d: Any) -> str:
    ns = d.nanoseconds if hasattr(d, "nanoseconds") else 0
    # rmw's "unspecified"/infinite durations are 0 or the maximum
    return "Infinite" if ns == 0 or ns >= 0x7FFFFFFFFFFFFFFF else f"{ns} nanoseconds"


def _endpoint(e: Any) -> list[str]:
    q = e.qos_profile
    history = q.history.name if hasattr(q.history, "name") else str(q.history)
    return [
        f"Node name: {e.node_name}",
        f"Node namespace: {e.node_namespace}",
        f"Topic type: {e.topic_type}",
        f"Topic type hash: {e.topic_type_hash}",
        f"Endpoint type: {e.endpoint_type.name}",
        f"GID: {'.'.join(f'{b:02x}' for b in e.endpoint_gid)}",
        "QoS profile:",
        f"  Reliability: {q.reliability.name}",
        f"  History (Depth): {history} ({q.depth})",
        f"  Durability: {q.durability.name}",
        f"  Lifespan: {_duration(q.lifespan)}",
        f"  Deadline: {_duration(q.deadline)}",
        f"  Liveliness: {q.liveliness.name}",
        f"  Liveliness lease duration: {_duration(q.liveliness_lease_duration)}",
        "",
    ]


def topic_info(args: argparse.Namespace) -> int:
    g = _Graph()
    try:
        types = g.wait_for_topic(args.topic, args.spin_time)
        if not types:
            print(f"Unknown topic '{args.topic}'", file=sys.stderr)
            return 1
        g.spin(0.3)  # the other endpoints of a topic just found
        pubs = g.node.get_publishers_info_by_topic(args.topic)
        subs = g.node.get_subscriptions_info_by_topic(args.topic)
    finally:
        g.close()
    lines = [f"Type: {', '.join(types)}"]
    if args.verbose:
        lines += ["", f"Publisher count: {len(pubs)}", ""]
        for e in pubs:
            lines += _endpoint(e)
        lines += [f"Subscription count: {len(subs)}", ""]
        for e in subs:
            lines += _endpoint(e)
    else:
        lines += [f"Publisher count: {len(pubs)}", f"Subscription count: {len(subs)}"]
    print("\n".join(lines))
    return 0


# -- echo -----------------------------------------------------------------------------------------
def message_fields(msg: Any) -> Any:
    """A message as plain data (dicts of its fields in their order, lists, numbers, text), as
    ros2cli's echo shows it."""
    if hasattr(msg, "get_fields_and_field_types"):
        return {
            name: message_fields(getattr(msg, name)) for name in msg.get_fields_and_field_types()
        }
    if isinstance(msg, bytes | bytearray):
        return list(msg)
    if isinstance(msg, list | tuple) or type(msg).__name__ in ("ndarray", "array"):
        return [message_fields(x) for x in msg]
    if hasattr(msg, "item"):  # a numpy scalar
        return msg.item()
    return msg


def message_yaml(msg: Any) -> str:
    import yaml

    return yaml.safe_dump(
        message_fields(msg), default_flow_style=False, sort_keys=False, allow_unicode=True
    )


def _reader_qos(g: _Graph, topic: str):
    """ros2cli's choice: reliable / transient-local when every publisher offers it."""
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

    offered = [e.qos_profile for e in g.node.get_publishers_info_by_topic(topic)]
    reliable = bool(offered) and all(q.reliability == ReliabilityPolicy.RELIABLE for q in offered)
    latched = bool(offered) and all(
        q.durability == DurabilityPolicy.TRANSIENT_LOCAL for q in offered
    )
    return QoSProfile(
        depth=10,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
    )


def _type_of(g: _Graph, topic: str, given: str | None, wait_s: float) -> str | None:
    if given:
        return given if given.count("/") == 2 else given.replace("/", "/msg/", 1)
    types = g.wait_for_topic(topic, wait_s)
    return types[0] if types else None


def topic_echo(args: argparse.Namespace) -> int:
    from walker_ros.ros.qos import msg_class

    g = _Graph()
    try:
        type_name = _type_of(g, args.topic, args.message_type, args.spin_time)
        if type_name is None:
            print(
                f"ros2 topic echo: could not determine the type of {args.topic} (not published "
                f"within {args.spin_time:g} s); give it: ros2 topic echo {args.topic} TYPE",
                file=sys.stderr,
            )
            return 1
        try:
            cls = msg_class(type_name)
        except (ImportError, AttributeError, ValueError):
            print(
                f"ros2 topic echo: the message type {type_name} is not installed", file=sys.stderr
            )
            return 1
        got: list[Any] = []

        def on_msg(msg: Any) -> None:
            got.append(msg)

        g.node.create_subscription(cls, args.topic, on_msg, _reader_qos(g, args.topic))
        deadline = time.monotonic() + args.timeout if args.timeout else math.inf
        while time.monotonic() < deadline:
            g.executor.spin_once(timeout_sec=0.05)
            while got:
                print(message_yaml(got.pop(0)) + "---", flush=True)
                if args.once:
                    return 0
        print(
            f"ros2 topic echo: nothing on {args.topic} within {args.timeout:g} s", file=sys.stderr
        )
        return 1
    except KeyboardInterrupt:
        return 0
    finally:
        g.close()


# -- hz -------------------------------------------------------------------------------------------
def rate_report(stamps: list[float]) -> str | None:
    """ros2cli's two lines for the receive times ``stamps`` (s), or None with fewer than two."""
    if len(stamps) < 2:
        return None
    gaps = [b - a for a, b in itertools.pairwise(stamps)]
    mean = sum(gaps) / len(gaps)
    std = math.sqrt(sum((x - mean) ** 2 for x in gaps) / len(gaps))
    rate = 1.0 / mean if mean > 0 else math.inf
    return (
        f"average rate: {rate:.3f}\n"
        f"\tmin: {min(gaps):.3f}s max: {max(gaps):.3f}s std dev: {std:.5f}s window: {len(stamps)}"
    )


def topic_hz(args: argparse.Namespace) -> int:
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    from walker_ros.ros.qos import msg_class

    g = _Graph()
    try:
        type_name = _type_of(g, args.topic, None, args.spin_time)
        if type_name is None:
            print(
                f"ros2 topic hz: {args.topic} is not published (none found within "
                f"{args.spin_time:g} s)",
                file=sys.stderr,
            )
            return 1
        stamps: list[float] = []

        def on_bytes(_data: bytes) -> None:
            stamps.append(time.monotonic())
            if len(stamps) > args.window:
                del stamps[0]

        best_effort = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
        g.node.create_subscription(
            msg_class(type_name), args.topic, on_bytes, best_effort, raw=True
        )
        reports, last = 0, time.monotonic()
        while args.reports is None or reports < args.reports:
            g.executor.spin_once(timeout_sec=0.05)
            if time.monotonic() - last >= 1.0:
                last = time.monotonic()
                text = rate_report(stamps)
                if text is not None:
                    print(text, flush=True)
                    reports += 1
        return 0
    except KeyboardInterrupt:
        return 0
    finally:
        g.close()


# -- the parser -----------------------------------------------------------------------------------
def build_parser() -> ArgumentParser:
    p = ArgumentParser(
        prog="ros2", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    verbs = p.add_subparsers(dest="verb", required=True, metavar="{pkg,node,topic,param}")

    def graph_options(q: argparse.ArgumentParser) -> None:
        q.add_argument(
            "--spin-time",
            type=float_in(0.0, 600.0),
            default=SPIN_S,
            help="seconds to wait for discovery (there is no daemon)",
        )
        run_domain.add_arguments(q)

    pk = verbs.add_parser("pkg", help="packages of the ament index").add_subparsers(
        dest="pkg_verb", required=True
    )
    pk.add_parser("list")
    pk.add_parser("prefix").add_argument("package")
    pk.add_parser("executables").add_argument("package", nargs="?")

    nd = verbs.add_parser("node", help="the nodes of the graph").add_subparsers(
        dest="node_verb", required=True
    )
    nl = nd.add_parser("list")
    nl.add_argument("-a", "--all", action="store_true", help="hidden nodes too")
    nl.add_argument("-c", "--count-nodes", action="store_true")
    graph_options(nl)
    nl.set_defaults(func=node_list)

    tp = verbs.add_parser("topic", help="the topics of the graph").add_subparsers(
        dest="topic_verb", required=True
    )
    tl = tp.add_parser("list")
    tl.add_argument("-t", "--show-types", action="store_true")
    tl.add_argument("-c", "--count-topics", action="store_true")
    graph_options(tl)
    tl.set_defaults(func=topic_list)
    ti = tp.add_parser("info")
    ti.add_argument("topic")
    ti.add_argument("-v", "--verbose", action="store_true")
    graph_options(ti)
    ti.set_defaults(func=topic_info)
    te = tp.add_parser("echo")
    te.add_argument("topic")
    te.add_argument("message_type", nargs="?", help="e.g. walker_msgs/msg/MidStance")
    te.add_argument("--once", action="store_true", help="print one message and exit")
    te.add_argument(
        "--timeout",
        type=float_in(0.0, 1e6),
        default=0.0,
        help="exit 1 when nothing came within this many seconds (0: wait for ever)",
    )
    graph_options(te)
    te.set_defaults(func=topic_echo)
    th = tp.add_parser("hz")
    th.add_argument("topic")
    th.add_argument("-w", "--window", type=int_in(2, 1_000_000), default=HZ_WINDOW)
    th.add_argument(
        "--reports", type=int_in(1, 1_000_000), help="stop after this many reports (one a second)"
    )
    graph_options(th)
    th.set_defaults(func=topic_hz)
    verbs.add_parser("param", help="walker_param list|get|set|dump NODE ...", add_help=False)
    return p


#: sub-verbs of each verb (for the line that names them)
SUB_VERBS = {
    "pkg": ("list", "prefix", "executables"),
    "node": ("list",),
    "topic": ("list", "info", "echo", "hz"),
}


def unknown(argv: list[str]) -> str | None:
    """The one line for a verb (or sub-verb) this shim does not have, or None."""
    words = [a for a in argv[:2] if not a.startswith("-")]
    if not words or words[0] in ("-h", "--help"):
        return None
    verb = words[0]
    tool = INSTEAD.get(tuple(words[:2])) or INSTEAD.get((verb,))
    hint = f"; for 'ros2 {' '.join(words[:2])}' use: {tool}" if tool else ""
    if verb not in VERBS:
        return f"ros2: no verb '{verb}' in this PyPI set-up; the verbs: {', '.join(VERBS)}{hint}"
    subs = SUB_VERBS.get(verb)
    if subs and len(words) > 1 and words[1] not in subs:
        return f"ros2 {verb}: no sub-verb '{words[1]}' here; the sub-verbs: {', '.join(subs)}{hint}"
    return None


def main(argv: list[str] | None = None) -> int:
    try:
        return _main(list(sys.argv[1:] if argv is None else argv))
    except BrokenPipeError:  # `ros2 topic echo X | head`: the reader has gone, quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


def _main(argv: list[str]) -> int:
    if argv and argv[0] == "param":  # ros2 param VERB NODE ... is walker_param's own syntax
        from walker_ros.cli import param

        return param.main(argv[1:])
    line = unknown(argv)
    if line is not None:
        print(line, file=sys.stderr)
        return exit_codes.BAD_INPUT
    p = build_parser()
    args = p.parse_args(argv)
    if args.verb == "pkg":
        return pkg(args)
    run_domain.apply(p, args)
    return int(args.func(args))


if __name__ == "__main__":
    sys.exit(main())
