"""make paper: the paper's result figures (Fig. 5-15) under their numbers, the analyses the paper
left out (basins, Floquet multipliers, first passage under random pushes, cost of transport), each
as PNG and PDF in out/paper/, paper.md (paper figure or claim -> our file -> our number -> the
paper's number -> agrees or not, and why) and paper_results.json, the results file the docs are
generated from. In process (the ROS-free core); no ROS graph needed. The figures are in
walker_ros/analysis/paper/ (one module per group); this is the command.

--robustness (make robustness) runs the long Monte Carlo statistics beyond the paper instead
(random terrains of 10,000 steps with pushes, sensor noise off and on, the price in energy) into
robustness.md and robustness_results.json.

  python scripts/paper.py            # full grids (make paper)
  python scripts/paper.py --quick    # small grids (the tests), same figures and table
  python scripts/paper.py --only fig09,fig11   # a subset (prefixes of the figure functions)
  python scripts/paper.py --docs     # also copy the docs' figures and the results file into docs/
  python scripts/paper.py --robustness --docs   # make robustness
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
from pathlib import Path

from walker_ros import exit_codes
from walker_ros.cli.common import ArgumentParser, crash, out_dir_problem, write_error

ROOT = Path(__file__).resolve().parent.parent
PROG = "paper"


def build_parser() -> ArgumentParser:
    p = ArgumentParser(prog=PROG, description=__doc__,
                       formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    p.add_argument("--quick", action="store_true", help="small grids (the tests)")
    p.add_argument("--robustness", action="store_true",
                   help="the long robustness statistics instead of the paper")  # fmt: skip
    p.add_argument("--only", help="comma-separated prefixes of the figure functions to run")
    p.add_argument("--skip", help="comma-separated prefixes of figure functions to leave out (the "
                   "results file names them)")  # fmt: skip
    p.add_argument("--docs", action="store_true",
                   help="copy the docs figures and results into docs/ (full run)")  # fmt: skip
    p.add_argument("--out", default=os.environ.get("WALKER_PAPER_OUT", str(ROOT / "out" / "paper")),
                   help="output folder (default out/paper/)")  # fmt: skip
    return p


def main(argv: list[str] | None = None) -> int:
    p = build_parser()
    args = p.parse_args(argv)
    out = Path(args.out)
    if problem := out_dir_problem(out):
        p.error(problem)
    from walker_ros.analysis.paper import registry
    from walker_ros.analysis.paper.context import Ctx
    from walker_ros.analysis.paper.results import paper_md, robustness_md, write_results

    quick = args.quick or os.environ.get("WALKER_PAPER_QUICK") == "1"
    group = "robustness" if args.robustness else "paper"
    _, results_name, page, target, docs = registry.GROUPS[group]
    todo = registry.select(args.only.split(",") if args.only else None, group)
    skipped = (
        [f.__name__ for f in registry.select(args.skip.split(","), group)] if args.skip else []
    )
    todo = [f for f in todo if f.__name__ not in skipped]
    if not todo:
        p.error(f"--only {args.only!r} names no figure function")
    if args.docs and (quick or args.only):
        p.error("--docs needs the full run (no --quick, no --only): the docs show its numbers")
    ctx = Ctx(out, ROOT / "config" / "scenarios", quick)
    try:
        out.mkdir(parents=True, exist_ok=True)
        spent = registry.run(ctx, todo)
        if group == "paper":
            md = paper_md(ctx.rows, ctx.sections, quick)
        else:
            md = robustness_md(ctx.sections, quick)
        (out / page).write_text(md)
        results = write_results(out / results_name, ctx.rows, ctx.sections, quick, skipped)
        if args.docs:
            made = {d: s for d, s in docs.items() if (out / s).is_file()}
            for dst, src in made.items():  # (a skipped figure's docs copy stays as it was)
                shutil.copyfile(out / src, ROOT / "docs" / dst)
            (ROOT / "docs" / "results").mkdir(exist_ok=True)
            shutil.copyfile(results, ROOT / "docs" / "results" / results_name)
            ctx.say(f"copied {len(made)} figures and {results_name} into docs/ "
                    "(run `make docs` to regenerate the pages)")  # fmt: skip
    except OSError as exc:
        return write_error(PROG, str(out), exc)
    except Exception as exc:  # a bug: one line (the traceback with WALKER_TRACEBACK=1)
        return crash(PROG, exc)
    slowest = sorted(spent.items(), key=lambda kv: -kv[1][0])[:6]
    ctx.say("slowest (wall / CPU s): " + ", ".join(f"{k} {w:.0f}/{c:.0f}" for k, (w, c) in slowest))
    wall, cpu = sum(w for w, _ in spent.values()), sum(c for _, c in spent.values())
    ctx.say(f"figures took {wall:.0f} s wall, {cpu:.0f} s CPU")
    ctx.say(f"{target}: wrote {out}/{page}, {results_name} and "
            f"{len(list(out.rglob('*.png')))} PNG figures")  # fmt: skip
    return exit_codes.OK


if __name__ == "__main__":
    sys.exit(main())
