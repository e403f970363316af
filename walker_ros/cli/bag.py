"""walker_bag: look at and repair walker bags (rosbag2 directories with one MCAP file).

walker_bag info DIR      topics, types, counts, whether the file is complete
walker_bag repair DIR    after a kill -9 of the recorder: rebuild the MCAP summary/index and
                         metadata.yaml from every message on disk (nothing is dropped)
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter
from pathlib import Path

from walker_ros.bag.reader import ScanResult, scan
from walker_ros.bag.repair import repair


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="walker_bag", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    sub = p.add_subparsers(dest="cmd", required=True)
    sub.add_parser("info", help="topics, counts, completeness").add_argument("bag")
    sub.add_parser("repair", help="rebuild index and metadata.yaml").add_argument("bag")
    args = p.parse_args(argv)
    bag = Path(args.bag)
    try:
        if args.cmd == "info":
            res = ScanResult()
            counts: Counter[str] = Counter(ch.topic for ch, _ in scan(bag, res))
            types = {c.topic: res.schemas[c.schema_id].name for c in res.channels.values()}
            print(
                f"{bag}: {res.message_count} messages, {len(types)} topics, "
                f"{'complete' if res.complete else 'INCOMPLETE: ' + res.problem}"
            )
            for topic in sorted(types):
                print(f"  {topic:32s} {types[topic]:40s} {counts[topic]:>9d}")
            if not res.complete:
                print(f"run: walker_bag repair {bag}")
            return 0
        rep = repair(bag)
    except (OSError, ValueError, RuntimeError) as exc:
        print(f"walker_bag: {exc}", file=sys.stderr)
        return 1
    state = "was complete" if rep.was_complete else f"was incomplete ({rep.problem})"
    print(
        f"walker_bag: {bag}: {rep.messages} messages on {rep.topics} topics kept; the file "
        f"{state}; rewrote {rep.mcap.name} and metadata.yaml"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
