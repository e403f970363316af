"""walker_replay: publish a recorded bag again on its topics, with its timing (and /clock).

  walker_replay BAG [--rate R] [--loop] [--topics T ...] [--start S] [--duration D]
                [--timing log|sim]

Each topic gets a publisher with the QoS recorded for it, and the recorded bytes are sent as they
are. --timing log (default) keeps the recorded receive times, as `ros2 bag play` does; --timing
sim paces by the recorded /clock instead (a lockstep run ran faster than real time; this shows it
at sim speed). --start and --duration are seconds from the bag's start. Publishing needs the
message packages of the bag's types (walker_msgs for the walker topics); the bag is read with its
own schemas, and a cut bag plays up to where it ends.

It publishes in a ROS domain of its own (a free one, printed; a stack running on this machine
never sees a replayed message) unless told otherwise: --domain N (e.g. the one RViz runs in) or
--run BAG (the domain of a launcher run, on purpose).
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
import time
from pathlib import Path

from walker_ros.bag.reader import ScanResult, scan
from walker_ros.cdr import clock_ns
from walker_ros.cli import run_domain
from walker_ros.cli.common import MAX_SECONDS, ArgumentParser, float_in


def _qos(channel_metadata: dict[str, str]):
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    from walker_ros.core.sim.scenario import ScenarioError, bounded_yaml

    try:  # the bag's text: bounded (aliases), and anything but a list of mappings is ignored
        offered = bounded_yaml(channel_metadata.get("offered_qos_profiles", "[]")) or []
    except ScenarioError:
        offered = []
    if not isinstance(offered, list):
        offered = []
    offered = [q for q in offered if isinstance(q, dict) and isinstance(q.get("depth", 10), int)]
    reliable = all(q.get("reliability", "reliable") == "reliable" for q in offered)
    latched = bool(offered) and all(q.get("durability") == "transient_local" for q in offered)
    depth = max([int(q.get("depth", 10)) for q in offered] or [10])
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=max(depth, 10),
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
    )


def load(
    bag: Path, topics: set[str] | None
) -> tuple[list[tuple[str, int, int, bytes]], ScanResult]:
    """(topic, log time ns, sim time ns of the latest /clock, bytes) in file order."""
    res = ScanResult()
    out = []
    sim_ns = 0
    for ch, msg in scan(bag, res):
        if ch.topic == "/clock":
            sim_ns = clock_ns(msg.data) or sim_ns
        if topics and ch.topic not in topics:
            continue
        out.append((ch.topic, msg.log_time, sim_ns, bytes(msg.data)))
    return out, res


def build_parser() -> ArgumentParser:
    """The command line of walker_replay (also read by walker_docs)."""
    p = ArgumentParser(
        prog="walker_replay",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("bag")
    p.add_argument(
        "--rate", type=float_in(0.0, 1e6, lo_open=True), default=1.0, help="playback speed factor"
    )
    p.add_argument("--loop", action="store_true")
    p.add_argument("--topics", nargs="+", help="only these topics")
    p.add_argument(
        "--start",
        type=float_in(0.0, MAX_SECONDS),
        default=0.0,
        help="seconds from the bag's start",
    )
    p.add_argument("--duration", type=float_in(0.0, MAX_SECONDS), help="seconds to play")
    p.add_argument("--timing", choices=("log", "sim"), default="log")
    p.add_argument(
        "--wait-subscribers",
        type=float_in(0.0, 1e6),
        default=0.0,
        help="wait up to this many seconds for a subscriber on every topic",
    )
    p.add_argument("--quiet", action="store_true")
    run_domain.add_arguments(p)
    return p


def main(argv: list[str] | None = None) -> int:
    p = build_parser()
    args, ros_args = p.parse_known_args(argv)
    domain = run_domain.apply(p, args)
    try:
        msgs, res = load(Path(args.bag), set(args.topics) if args.topics else None)
    except (OSError, ValueError) as exc:
        print(f"walker_replay: {exc}", file=sys.stderr)
        return 2
    if not res.is_mcap:
        print(f"walker_replay: {args.bag}: {res.problem}", file=sys.stderr)
        return 2
    if not res.complete:
        print(
            f"walker_replay: warning: {res.problem}; playing the {len(msgs)} messages whose "
            "chunks are whole and verified",
            file=sys.stderr,
        )
    if not msgs:
        print("walker_replay: nothing to play", file=sys.stderr)
        return 2
    stamp = (lambda m: m[1]) if args.timing == "log" else (lambda m: m[2])
    t0 = stamp(msgs[0])
    lo = t0 + int(args.start * 1e9)
    hi = lo + int(args.duration * 1e9) if args.duration is not None else None
    msgs = [m for m in msgs if stamp(m) >= lo and (hi is None or stamp(m) <= hi)]

    if domain is None:  # a closed world of its own, unless told otherwise
        try:
            domain = run_domain.claim_free_domain(probe=True)
        except RuntimeError as exc:
            print(f"walker_replay: {exc}; name one with --domain N", file=sys.stderr)
            return 2
        os.environ["ROS_DOMAIN_ID"] = str(domain)
        how = "its own; --domain N to publish elsewhere"
    else:
        how = "as told"
    print(
        f"walker_replay: publishing in ROS domain {domain} ({how}); view it with "
        f"ROS_DOMAIN_ID={domain}",
        file=sys.stderr,
        flush=True,
    )

    import rclpy

    rclpy.init(args=[sys.argv[0], *ros_args])
    node = rclpy.create_node("walker_replay")
    pubs = {}
    types = {c.topic: (res.schemas[c.schema_id].name, c.metadata) for c in res.channels.values()}
    try:
        for topic in sorted({m[0] for m in msgs}):
            type_name, meta = types[topic]
            pkg, kind, name = type_name.split("/")
            try:
                cls = getattr(importlib.import_module(f"{pkg}.{kind}"), name)
            except (ImportError, AttributeError):
                print(
                    f"walker_replay: skipping {topic}: type {type_name} is not installed",
                    file=sys.stderr,
                )
                continue
            pubs[topic] = node.create_publisher(cls, topic, _qos(meta))
        deadline = time.monotonic() + args.wait_subscribers
        while time.monotonic() < deadline and any(
            p.get_subscription_count() == 0 for p in pubs.values()
        ):
            rclpy.spin_once(node, timeout_sec=0.05)
        played = 0
        while True:
            wall0 = time.monotonic()
            base = stamp(msgs[0])
            last_report = wall0
            for m in msgs:
                pub = pubs.get(m[0])
                if pub is None:
                    continue
                due = wall0 + (stamp(m) - base) / 1e9 / args.rate
                delay = due - time.monotonic()
                if delay > 0:
                    time.sleep(delay)
                pub.publish(m[3])
                played += 1
                if not args.quiet and time.monotonic() - last_report > 1.0:
                    last_report = time.monotonic()
                    print(
                        f"walker_replay: {played} messages, "
                        f"{(stamp(m) - base) / 1e9:.1f} s into the bag",
                        file=sys.stderr,
                    )
            if not args.loop:
                break
        for pub in pubs.values():
            from rclpy.duration import Duration

            pub.wait_for_all_acked(Duration(seconds=2.0))
        print(f"walker_replay: played {played} messages on {len(pubs)} topics")
        return 0
    except KeyboardInterrupt:
        return 0
    finally:
        node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()


if __name__ == "__main__":
    sys.exit(main())
