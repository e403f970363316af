"""walker_analyze: tables, plots and a report of a recorded run (a stack bag or walker_sim output).

walker_analyze BAG_OR_RUN_DIR --out DIR        steps.csv, summary.json, *.png, walk.gif, report.md
walker_analyze --compare A B --out DIR         two runs side by side (compare.md, compare.png)

Exit status: 0 done; 5 done, but the bag is damaged (what was skipped is in the warnings and the
report); 2 not a run (an empty or foreign file, no mid-stance), or a bad --out; 7 no room to
write; 1 a crash.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from walker_ros import exit_codes
from walker_ros.cli.common import ArgumentParser, crash, out_dir_problem, write_error


def _progress(quiet: bool):
    t0 = time.monotonic()

    def say(msg: str) -> None:
        if not quiet:
            print(f"walker_analyze [{time.monotonic() - t0:6.1f} s] {msg}", file=sys.stderr)

    return say


def build_parser() -> ArgumentParser:
    """The command line of walker_analyze (also read by walker_docs)."""
    p = ArgumentParser(
        prog="walker_analyze",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("run", nargs="?", help="bag directory / .mcap file, or walker_sim output dir")
    p.add_argument("--compare", nargs=2, metavar=("A", "B"), help="compare two runs")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--no-gif", action="store_true", help="skip the animation (faster)")
    p.add_argument("--quiet", action="store_true")
    return p


def main(argv: list[str] | None = None) -> int:
    p = build_parser()
    args = p.parse_args(argv)
    if not args.compare and not args.run:
        p.error("give a run to analyse, or --compare A B")
    out = Path(args.out)
    problem = out_dir_problem(out) or _writes_into_input(out, args.compare or [args.run])
    if problem is not None:
        print(f"walker_analyze: {problem}", file=sys.stderr)
        return exit_codes.BAD_INPUT
    try:
        return _run(args, out)
    except Exception as exc:
        return crash("walker_analyze", exc)


def _writes_into_input(out: Path, inputs: list[str]) -> str | None:
    """Refuse an --out that is a run directory being read, or inside one (a walker_sim
    directory's steps.csv and summary.json would be overwritten)."""
    for src in map(Path, inputs):
        if not src.is_dir():
            continue
        try:
            out.resolve().relative_to(src.resolve())
        except ValueError:
            continue
        return f"--out {out} is inside {src}, which is being analysed; give another directory"
    return None


def _run(args: argparse.Namespace, out: Path) -> int:
    from walker_ros.analysis.run_data import RunDataError, load_run

    say = _progress(args.quiet)
    t0 = time.monotonic()
    damaged = False
    try:
        if args.compare:
            from walker_ros.analysis.compare import compare

            a, b = (load_run(Path(x), say) for x in args.compare)
            damaged = a.damaged or b.damaged
            files = compare(a, b, out)
        else:
            say(f"reading {args.run}")
            run = load_run(Path(args.run), say)
            damaged = run.damaged
            for w in run.warnings:
                print(f"walker_analyze: warning: {w}", file=sys.stderr)
            say(f"{len(run.rows)} mid-stances, {len(run.ticks) if run.ticks else 0} ticks")
            from walker_ros.analysis.report import analyze

            files = analyze(run, out, gif=not args.no_gif, progress=say)
    except (RunDataError, FileNotFoundError, ValueError) as exc:
        print(f"walker_analyze: {exc}", file=sys.stderr)
        return exit_codes.BAD_INPUT
    except OSError as exc:
        return write_error("walker_analyze", str(exc.filename or out), exc)
    for key, path in files.items():
        print(f"walker_analyze: {key:10s} {path}")
    print(f"walker_analyze: done in {time.monotonic() - t0:.1f} s")
    return exit_codes.DATA_DAMAGED if damaged else exit_codes.OK


if __name__ == "__main__":
    sys.exit(main())
