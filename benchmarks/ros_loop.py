"""ROS targets: lockstep control ticks per second of the running stack - separate processes and
composed - against rclpy ping-pongs (benchmarks/pingpong.py) measured in the same run, the price
of each owner check, where one tick's microseconds go (a profiled run), and realtime mode at
factor 1.0: late control ticks over 100 steps at 200 Hz and 1 kHz, on the idle machine and beside
two CPU-bound processes."""

from __future__ import annotations

import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from common import PYTHON, ROOT, run_stack, scenario

from walker_ros.core.sim.lockstep import LATE_AFTER_EVENT_TICKS

WALK = "name: bench\nsteps: {steps}\nslope: 0.009\nreference: fixed\ncontrol: dclf\n"


def pingpong(kind: str = "bare", seconds: float = 4.0) -> float:
    pong = subprocess.Popen([PYTHON, str(ROOT / "benchmarks" / "pingpong.py"), "pong", kind])
    try:
        out = subprocess.run(
            [PYTHON, str(ROOT / "benchmarks" / "pingpong.py"), "ping", kind, str(seconds)],
            capture_output=True,
            text=True,
            timeout=120,
        )
        return float(out.stdout.strip().splitlines()[-1])
    finally:
        pong.terminate()
        pong.wait(10)


def _ticks_s(r: dict) -> float:
    return int(r["ticks"]) / float(r["wall"])


def lockstep(report, steps: int = 40, rounds: int = 3) -> None:
    """40 steps (~10,000 ticks, a few seconds each run): long enough that the first second after
    the graph connects (the recorder fetching every node's parameters) does not dominate.

    This machine's speed drifts by tens of per cent from one minute to the next (the composed
    ratio read 0.47 and 0.55 an hour apart, the owner checks' price 0.87 and 1.15), so each
    configuration and its baseline run ``rounds`` times, interleaved (one of each per round),
    and every ratio is the median of the rounds' ratios, each taken within its round; the
    spread is in the notes."""
    scn = scenario(WALK.format(steps=steps))
    runs: dict[str, list[float]] = {k: [] for k in ("bare", "tuned", "shipped", "composed", "off")}
    rtf: list[float] = []
    with tempfile.TemporaryDirectory() as d:
        for i in range(rounds):
            runs["bare"].append(pingpong("bare"))
            runs["tuned"].append(pingpong("tuned"))
            shipped = run_stack(scn, Path(d) / f"bag{i}")
            runs["shipped"].append(_ticks_s(shipped))
            rtf.append(float(shipped["rtf"]))
            runs["composed"].append(
                _ticks_s(run_stack(scn, Path(d) / f"bag_composed{i}", composed=True))
            )
            runs["off"].append(
                _ticks_s(
                    run_stack(
                        scn, Path(d) / f"bag_off{i}", env_extra={"WALKER_ROS_OWNER_CHECKS": "off"}
                    )
                )
            )
        per_msg = run_stack(
            scn, Path(d) / "bag_msg", env_extra={"WALKER_ROS_OWNER_CHECKS": "message"}
        )
        prof = run_stack(scn, Path(d) / "bag_prof", env_extra={"WALKER_ROS_PROFILE": "1"})
        profile_rows = tick_profile(Path(prof["logs"]), int(prof["ticks"]), float(prof["wall"]))

    def ratio(num: str, den: str) -> tuple[float, str]:
        rs = sorted(a / b for a, b in zip(runs[num], runs[den], strict=True))
        return statistics.median(rs), f"median of {rounds} rounds, {rs[0]:.3f} .. {rs[-1]:.3f}"

    def med(k: str) -> float:
        return statistics.median(runs[k])

    r_base, spread_base = ratio("shipped", "bare")
    r_comp, spread_comp = ratio("composed", "tuned")
    r_off, spread_off = ratio("shipped", "off")
    report(
        "ROS lockstep: control ticks/s of the stack",
        f"{med('shipped'):,.0f}",
        f"{med('bare'):,.0f} (bare rclpy ping-pong, 2 processes)",
        r_base,
        r_base >= 0.7,
        f"{spread_base}; separate processes, graph owner checks, EventsExecutor; real-time "
        f"factor {statistics.median(rtf):.2f} at 200 Hz, l = 1 m, "
        f"g = 9.81",
    )
    report(
        "ROS lockstep, composed (walker_stack --composed)",
        f"{med('composed'):,.0f}",
        f"{med('tuned'):,.0f} (ping-pong tuned like the nodes: EventsExecutor, raw CDR)",
        r_comp,
        r_comp >= 0.5,
        f"{spread_comp}; the loop's 5 nodes in one process, the recorder in its own; separate: "
        f"{ratio('shipped', 'tuned')[0]:.2f} of the tuned ping-pong",
    )
    report(
        "ROS lockstep: the price of the graph owner checks",
        f"{med('shipped'):,.0f} ticks/s (checks on)",
        f"{med('off'):,.0f} ticks/s (WALKER_ROS_OWNER_CHECKS=off)",
        r_off,
        r_off >= 0.9,
        f"target: >= 0.9; {spread_off}; per message, SingleThreadedExecutor "
        f"(WALKER_ROS_OWNER_CHECKS=message, one run): {_ticks_s(per_msg):,.0f} ticks/s "
        f"({_ticks_s(per_msg) / med('shipped'):.2f} of the graph checks)",
    )
    for name, row in profile_rows:
        report(f"  per tick: {name}", row, "", 0.0, True, "")


def tick_profile(logs: Path, ticks: int, wall: float) -> list[tuple[str, str]]:
    """Microseconds per control tick, per node: take (whole handling, of which check: the owner
    check, and publish: the middleware's write), from a WALKER_ROS_PROFILE=1 run's logs."""
    sys.path.insert(0, str(ROOT))
    from walker_ros.ros.profile import parse

    per: dict[str, dict[str, float]] = {}
    for log in sorted(logs.glob("*.log")):
        for node, kind, _topic, _n, secs, _longest in parse(log.read_text(errors="replace")):
            d = per.setdefault(node.rsplit("/", 1)[-1], {"take": 0.0, "check": 0.0, "publish": 0.0})
            d[kind] = d.get(kind, 0.0) + secs
    us = 1e6 / ticks
    rows = []
    serial = 0.0  # the lockstep loop's own nodes: one waits for the other, their times add up
    for node, d in sorted(per.items(), key=lambda kv: -kv[1]["take"]):
        parallel = node in PARALLEL_NODES
        if not parallel:
            serial += d["take"]
        rows.append(
            (
                node + (" (beside the loop)" if parallel else ""),
                f"{d['take'] * us:6.1f} us take: {d['check'] * us:5.1f} check, "
                f"{d['publish'] * us:6.1f} publish, "
                f"{(d['take'] - d['check'] - d['publish']) * us:6.1f} handler",
            )
        )
    rows.append(
        (
            "the rest of the loop",
            f"{(wall - serial) * us:6.1f} us of {wall * us:.0f} (executors' wake-ups, DDS "
            "delivery between the processes)",
        )
    )
    return rows


#: nodes that take the loop's messages without the loop waiting for them (the recorder, in its
#: own process on the other core): their time is not part of a tick's wall time
PARALLEL_NODES = ("recorder",)


def _spinners(n: int) -> list[subprocess.Popen]:
    return [subprocess.Popen([PYTHON, "-c", "while True: pass"]) for _ in range(n)]


#: (control rate, CPU hogs beside, SCHED_FIFO priority of the loop, target late fraction or None)
REALTIME_RUNS = (
    (200.0, 0, 0, 0.0),
    (1000.0, 0, 0, 0.0),
    (200.0, 2, 50, 0.001),
    (1000.0, 2, 50, 0.001),
    (200.0, 2, 0, None),  # the same load on the normal scheduler: reported, no target
)


def realtime(report, steps: int = 100) -> None:
    for rate, hogs, prio, target in REALTIME_RUNS:
        extra = scenario(
            f"/**:\n  ros__parameters:\n    control_rate_hz: {rate}\n"
            f"/**/sim:\n  ros__parameters:\n    realtime_priority: {prio}\n"
        )
        spin = _spinners(hogs)
        try:
            with tempfile.TemporaryDirectory() as d:
                t0 = time.monotonic()
                r = run_stack(
                    scenario(WALK.format(steps=steps)),
                    Path(d) / "bag",
                    mode="realtime",
                    extra=extra,
                    composed=True,
                )
                wall = time.monotonic() - t0
        finally:
            for p in spin:
                p.kill()
                p.wait()
        late = int(r["late"] or 0)
        frac = late / int(r["ticks"])
        how = f", {hogs} CPU hogs beside" if hogs else ", idle"
        how += f", SCHED_FIFO {prio}" if prio else ""
        report(
            f"realtime x1.0, {rate:g} Hz{how}: late ticks",
            f"{late} of {r['ticks']} ({frac:.3%})",
            "no target (reported)" if target is None else f"{target:.1%} (target)",
            frac / 0.001 if frac else 0.0,
            True if target is None else (frac <= target if target == 0 else frac < target),
            f"{steps} steps, composed, real-time factor {float(r['rtf']):.3f}, {wall:.0f} s"
            + (
                f"; {r['late_event']} of the late ticks within {LATE_AFTER_EVENT_TICKS} ticks "
                "after a mid-stance or strike (the step's handlers on the loop's executor)"
                if late
                else ""
            ),
        )
