"""make bench: one line per target with the measured value, the baseline, the ratio and whether
the target holds; every baseline is measured in the same run. Exits 0; results also go to
out/bench/results.md. ``--quick`` shortens the realtime run (20 steps instead of 100)."""

from __future__ import annotations

import argparse
import platform
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import analysis
import batch
import core_loop
import idle
import recorder
import ros_loop
from common import ROOT

ROWS: list[tuple] = []


def report(target, measured, baseline, ratio, holds, note="") -> None:
    ROWS.append((target, measured, baseline, ratio, holds, note))
    print(
        f"{target:48s} {measured:>22s}  vs {baseline:<46s} ratio {ratio:8.3f}  "
        f"{'HOLDS' if holds else 'MISSED'}  {note}",
        flush=True,
    )


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--quick", action="store_true")
    p.add_argument("--only", nargs="*", help="core batch ros realtime recorder analysis idle")
    args = p.parse_args()
    which = set(args.only or ["core", "batch", "ros", "realtime", "recorder", "analysis", "idle"])
    import os

    machine = f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"
    print(f"make bench on {machine} ({time.strftime('%Y-%m-%d %H:%M')})", flush=True)
    steps = {
        "core": lambda: core_loop.run(report),
        "batch": lambda: batch.run(report),
        "ros": lambda: ros_loop.lockstep(report),
        "realtime": lambda: ros_loop.realtime(report, 20 if args.quick else 100),
        "recorder": lambda: recorder.run(report),
        "analysis": lambda: analysis.run(report),
        "idle": lambda: idle.run(report),
    }
    for name, fn in steps.items():
        if name in which:
            try:
                fn()
            except Exception as exc:  # a benchmark that cannot run is reported, not hidden
                report(name, "ERROR", str(exc)[:60], 0.0, False, type(exc).__name__)
    out = ROOT / "out" / "bench"
    out.mkdir(parents=True, exist_ok=True)
    lines = [
        f"# make bench on {machine}",
        "",
        "| target | measured | baseline | ratio | holds | notes |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    lines += [
        f"| {t} | {m} | {b} | {r:.3f} | {'yes' if h else 'no'} | {n} |" for t, m, b, r, h, n in ROWS
    ]
    (out / "results.md").write_text("\n".join(lines) + "\n")
    print(f"wrote {out / 'results.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
