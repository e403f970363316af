"""Where a node's time goes, per topic (``WALKER_ROS_PROFILE=1``; off by default and then free):
``take`` - a message's whole handling, from the executor handing over its bytes (the owner check,
decoding, the core call and what it publishes); ``check`` - the owner check alone; ``publish`` -
inside ``publish`` (serialisation and the middleware's write). Each node prints its table when it
ends (``profile <node> <kind> <topic> <count> <total s> <longest s>``: the longest single call
is what makes a realtime tick late); ``make bench`` turns the tables of a
lockstep run into microseconds per control tick (benchmarks/ros_loop.py)."""

from __future__ import annotations

import os
import time
from collections import defaultdict

ENV = "WALKER_ROS_PROFILE"


def enabled() -> bool:
    return os.environ.get(ENV) == "1"


class Profile:
    """Count, total seconds and the longest call's seconds by (kind, topic)."""

    def __init__(self) -> None:
        self.table: dict[tuple[str, str], list] = defaultdict(lambda: [0, 0.0, 0.0])

    def timed(self, kind: str, topic: str, fn):
        """``fn`` with its calls counted and timed under (kind, topic)."""
        row = self.table[(kind, topic)]
        clock = time.perf_counter

        def wrapper(*args):
            t0 = clock()
            try:
                return fn(*args)
            finally:
                dt = clock() - t0
                row[0] += 1
                row[1] += dt
                if dt > row[2]:
                    row[2] = dt

        return wrapper

    def lines(self, node: str) -> list[str]:
        return [
            f"profile {node} {kind} {topic} {n} {s:.6f} {longest:.6f}"
            for (kind, topic), (n, s, longest) in sorted(self.table.items())
            if n
        ]


def parse(text: str) -> list[tuple[str, str, str, int, float, float]]:
    """The ``profile`` lines of a log: (node, kind, topic, count, seconds, longest call's
    seconds)."""
    out = []
    for line in text.splitlines():
        parts = line.split()
        if len(parts) == 7 and parts[0] == "profile":
            node, kind, topic = parts[1:4]
            out.append((node, kind, topic, int(parts[4]), float(parts[5]), float(parts[6])))
    return out
