"""walker_analyze: tables, plots and a report of a recorded run (a stack bag or walker_sim output).

walker_analyze BAG_OR_RUN_DIR --out DIR        steps.csv, summary.json, *.png, walk.gif, report.md
walker_analyze --compare A B --out DIR         two runs side by side (compare.md, compare.png)
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from walker_ros.analysis.run_data import RunDataError, load_run


def _progress(quiet: bool):
    t0 = time.monotonic()

    def say(msg: str) -> None:
        if not quiet:
            print(f"walker_analyze [{time.monotonic() - t0:6.1f} s] {msg}", file=sys.stderr)

    return say


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="walker_analyze",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("run", nargs="?", help="bag directory / .mcap file, or walker_sim output dir")
    p.add_argument("--compare", nargs=2, metavar=("A", "B"), help="compare two runs")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--no-gif", action="store_true", help="skip the animation (faster)")
    p.add_argument("--quiet", action="store_true")
    args = p.parse_args(argv)
    say = _progress(args.quiet)
    out = Path(args.out)
    t0 = time.monotonic()
    try:
        if args.compare:
            from walker_ros.analysis.compare import compare

            a, b = (load_run(Path(x), say) for x in args.compare)
            files = compare(a, b, out)
        else:
            if not args.run:
                p.error("give a run to analyse, or --compare A B")
            say(f"reading {args.run}")
            run = load_run(Path(args.run), say)
            for w in run.warnings:
                print(f"walker_analyze: warning: {w}", file=sys.stderr)
            say(f"{len(run.rows)} mid-stances, {len(run.ticks) if run.ticks else 0} ticks")
            from walker_ros.analysis.report import analyze

            files = analyze(run, out, gif=not args.no_gif, progress=say)
    except (RunDataError, FileNotFoundError, ValueError) as exc:
        print(f"walker_analyze: {exc}", file=sys.stderr)
        return 2
    for key, path in files.items():
        print(f"walker_analyze: {key:10s} {path}")
    print(f"walker_analyze: done in {time.monotonic() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
