"""walker_sweep: robustness maps with the ROS-free core, in parallel (local cores or Dask).

  walker_sweep --out DIR                         both maps with the defaults below
  walker_sweep --out DIR --scheduler tcp://HOST:8786     the same on a Dask cluster
  walker_sweep --out DIR --sweeps survival,terrain       robustness to unmeasured ground

Writes converge.csv / converge.png (steps to converge over lambda x impulse, Fig. 5 and 11),
basin.csv / basin.png (passive versus DCLF walker: which pushes and pulls each survives, over
slope) and sweep.md (the basin widths and their ratio). ``--sweeps survival`` writes
survival.csv and survival_lambda_*.png/pdf (single slope changes (before, after) for the passive,
the paper's eq. 21 and the default walker, with the change at several steps); ``--sweeps
terrain`` writes terrain.csv, terrain.png/pdf (steps to fall on random terrain with pushes and
pulls, sensor noise off and on) and energy.png/pdf (cost of transport, default vs eq. 21);
``--sweeps noise`` writes noise.csv and noise_summary.json (the default walker on random terrain at
each --noise-levels sensor noise: falls and trips over --noise-seeds x --noise-steps).
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

from walker_ros.analysis import robustness
from walker_ros.analysis.sweep import (
    BasinChunk,
    ConvergeChunk,
    basin_chunk,
    basin_interval,
    chunk_progress,
    converge_chunk,
    grid,
    run_chunks,
)
from walker_ros.analysis.sweep_plots import plot_basin, plot_converge
from walker_ros.cli.common import (
    ArgumentParser,
    _shown,
    float_in,
    grid_in,
    int_in,
    lambda_grid,
    lambda_in_range,
)
from walker_ros.core.control.dclf import LAMBDA
from walker_ros.core.sim.scenario import MAX_SLOPE_RAD, MAX_STEPS

SLOPE = float_in(-MAX_SLOPE_RAD, MAX_SLOPE_RAD)
STEPS = int_in(1, MAX_STEPS)


def converge_table(args, say) -> list[tuple]:
    lambdas, impulses = grid(args.lambdas), grid(args.impulses)
    chunks = [ConvergeChunk(args.slope, (lam,), impulses, args.steps, args.tol) for lam in lambdas]
    say(f"steps to converge: {len(lambdas)} x {len(impulses)} walkers in {len(chunks)} chunks")
    parts = run_chunks(
        converge_chunk,
        chunks,
        args.workers,
        args.scheduler,
        chunk_progress(say, "  chunk {done}/{total}"),
    )
    return [row for part in parts for row in part]


def basin_table(args, say) -> list[tuple]:
    slopes, impulses = grid(args.basin_slopes), grid(args.basin_impulses)
    chunks = [
        BasinChunk(s, impulses[i : i + 4], args.basin_steps, args.basin_lambda)
        for s in slopes
        for i in range(0, len(impulses), 4)
    ]
    say(f"basin: {len(slopes)} slopes x {len(impulses)} impulses in {len(chunks)} chunks")
    parts = run_chunks(
        basin_chunk,
        chunks,
        args.workers,
        args.scheduler,
        chunk_progress(say, "  chunk {done}/{total}"),
    )
    return [row for part in parts for row in part]


def survival_table(args, say) -> list[tuple]:
    slopes = tuple(round(x, 6) for x in grid(args.survival_slopes))
    chunks = robustness.survival_chunks(
        slopes,
        grid(args.survival_lambdas),
        tuple(int(x) for x in grid(args.survival_steps)),
        steps_after=args.survival_after,
        theta_dot_mid_0=args.survival_start,
    )
    say(f"survival map: {len(chunks) * len(slopes)} runs in {len(chunks)} chunks")
    parts = run_chunks(
        robustness.survival_chunk,
        chunks,
        args.workers,
        args.scheduler,
        chunk_progress(say, "  chunk {done}/{total}", every=20),
    )
    return [row for part in parts for row in part]


def terrain_table(args, say) -> list[tuple]:
    chunks = [
        robustness.TerrainChunk(seed, args.terrain_steps, noise)
        for noise in grid(args.terrain_noise)
        for seed in range(args.terrain_seeds)
    ]
    say(f"random terrain: {len(chunks)} terrains of {args.terrain_steps} steps, 3 walkers each")
    return run_chunks(
        robustness.terrain_chunk,
        chunks,
        args.workers,
        args.scheduler,
        chunk_progress(say, "  terrain {done}/{total}"),
    )


def noise_table(args, say) -> list[tuple]:
    chunks = [
        robustness.NoiseChunk(seed, args.noise_steps, noise)
        for noise in grid(args.noise_levels)
        for seed in range(args.noise_seeds)
    ]
    say(f"sensor noise: {len(chunks)} runs of {args.noise_steps} steps, the default walker")
    return run_chunks(
        robustness.noise_chunk,
        chunks,
        args.workers,
        args.scheduler,
        chunk_progress(say, "  noise run {done}/{total}"),
    )


def _start(text: str) -> float | None:
    """--survival-start: 'gait' or a mid-stance velocity in the admissible range (-1, 0)."""
    if text.strip().lower() == "gait":
        return None
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected 'gait' or a number, got {_shown(text)}"
        ) from None
    if not -1.0 < v < 0.0:
        raise argparse.ArgumentTypeError(f"expected a velocity in (-1, 0), got {_shown(text)}")
    return v


_start.bounds = (-1.0, 0.0)  # type: ignore[attr-defined]
_start.sample = "-0.1"  # type: ignore[attr-defined]


def build_parser() -> ArgumentParser:
    """The command line of walker_sweep (also read by walker_docs)."""
    p = ArgumentParser(
        prog="walker_sweep",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--out", required=True)
    p.add_argument("--slope", type=SLOPE, default=0.009, help="slope of the convergence map")
    p.add_argument(
        "--lambdas",
        type=lambda_grid(),
        default="0.1:0.9:17",
        help="a:b:n or list (write --impulses=-0.06:0.12:37 for a negative start)",
    )
    p.add_argument(
        "--impulses",
        type=grid_in(-1.0, 1.0),
        default="-0.06:0.12:37",
        help="a:b:n or list (write --impulses=-0.06:0.12:37 for a negative start)",
    )
    p.add_argument("--steps", type=STEPS, default=60)
    p.add_argument(
        "--tol",
        type=float_in(0.0, 1.0, lo_open=True),
        default=0.005,
        help="|theta' - ref| counted as converged",
    )
    p.add_argument(
        "--basin-slopes",
        type=grid_in(-MAX_SLOPE_RAD, MAX_SLOPE_RAD),
        default="0.004,0.009,0.013",
        help="slopes of the basin map",
    )
    p.add_argument("--basin-impulses", type=grid_in(-1.0, 1.0), default="-0.1:0.5:121")
    p.add_argument("--basin-steps", type=STEPS, default=15)
    p.add_argument("--basin-lambda", type=lambda_in_range(), default=LAMBDA.default)
    p.add_argument("--no-basin", action="store_true", help="only the convergence map")
    p.add_argument(
        "--sweeps",
        default="converge,basin",
        help="which: converge, basin, survival, terrain, noise (comma-separated)",
    )
    p.add_argument(
        "--survival-slopes",
        type=grid_in(-MAX_SLOPE_RAD, MAX_SLOPE_RAD),
        default="-0.03:0.04:15",
        help="slopes before and after",
    )
    p.add_argument(
        "--survival-lambdas",
        type=lambda_grid(),
        default="0.2,0.5,0.7",
    )
    p.add_argument(
        "--survival-steps",
        type=grid_in(0, MAX_STEPS, integer=True),
        default="1,3,12",
        help="steps at which the slope changes",
    )
    p.add_argument("--survival-after", type=STEPS, default=8, help="steps walked past the change")
    p.add_argument(
        "--survival-start",
        type=_start,
        default=robustness.SURVIVAL_START,
        help="theta' at mid-stance 0 of every run, or 'gait' (the gait of the first slope); "
        f"default {robustness.SURVIVAL_START}, away from the gait",
    )
    p.add_argument(
        "--terrain-seeds",
        type=int_in(1, 100_000),
        default=20,
        help="random terrains per noise level",
    )
    p.add_argument(
        "--terrain-steps", type=int_in(1, 1_000_000), default=10000, help="steps of each (the cap)"
    )
    p.add_argument(
        "--terrain-noise",
        type=grid_in(0.0, 1.0),
        default="0,0.0001",
        help="sensor noise std levels (rad)",
    )
    p.add_argument(
        "--noise-seeds", type=int_in(1, 100_000), default=10, help="random terrains per noise level"
    )
    p.add_argument(
        "--noise-steps", type=int_in(1, 1_000_000), default=10000, help="steps of each (the cap)"
    )
    p.add_argument(
        "--noise-levels",
        type=grid_in(0.0, 0.1),
        default="0,0.0001,0.0005,0.001,0.002",
        help="sensor noise std levels (rad) of --sweeps noise",
    )
    p.add_argument("--workers", type=int_in(1, 1024), help="local processes (default: every core)")
    p.add_argument("--scheduler", help="Dask scheduler address, e.g. tcp://127.0.0.1:8786")
    p.add_argument("--quiet", action="store_true")
    return p


def main(argv: list[str] | None = None) -> int:
    p = build_parser()
    args = p.parse_args(argv)
    t0 = time.monotonic()

    def say(msg: str) -> None:
        if not args.quiet:
            print(f"walker_sweep [{time.monotonic() - t0:6.1f} s] {msg}", file=sys.stderr)

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    sweeps = {x.strip() for x in args.sweeps.split(",") if x.strip()}
    unknown = sweeps - {"converge", "basin", "survival", "terrain", "noise"}
    if unknown:
        p.error(
            f"--sweeps: unknown {sorted(unknown)}; choose from converge, basin, survival, "
            "terrain, noise"
        )
    written: list[str] = []
    lines = ["# Robustness sweep", ""]
    if "converge" in sweeps:
        conv = converge_table(args, say)
        robustness.write_csv(
            out / "converge.csv", ["lambda", "impulse", "steps_to_converge", "fell_at"], conv
        )
        plot_converge(conv, out / "converge.png", args.slope, args.steps)
        written += ["converge.csv", "converge.png"]
        lines += [
            f"Convergence map: slope {args.slope}, lambda {args.lambdas}, impulse "
            f"{args.impulses}, {args.steps} steps, tolerance {args.tol}: "
            f"{sum(1 for r in conv if r[3] >= 0)} of {len(conv)} walkers fell.",
            "",
        ]
    if "basin" in sweeps and not args.no_basin:
        basin = basin_table(args, say)
        robustness.write_csv(
            out / "basin.csv", ["slope", "impulse", "passive_survives", "dclf_survives"], basin
        )
        plot_basin(basin, out / "basin.png")
        lines += [
            "| slope | passive basin | DCLF basin | width ratio |",
            "| --- | --- | --- | --- |",
        ]
        for s in sorted({r[0] for r in basin}):
            sub = [r for r in basin if r[0] == s]
            (plo, phi), (dlo, dhi) = basin_interval(sub, 2), basin_interval(sub, 3)
            ratio = (dhi - dlo) / (phi - plo) if phi > plo else math.inf
            lines.append(
                f"| {s:.4f} | [{plo:+.4f}, {phi:+.4f}] | [{dlo:+.4f}, {dhi:+.4f}] | {ratio:.1f} |"
            )
        lines += [
            "",
            "Intervals are the contiguous admissible impulses around 0 on the grid "
            f"{args.basin_impulses}; a DCLF edge at the grid's end means the basin is wider.",
            "",
        ]
        written += ["basin.csv", "basin.png"]
    survival = terrain = paper = None
    if "survival" in sweeps:
        survival = survival_table(args, say)
        robustness.write_csv(out / "survival.csv", robustness.SURVIVAL_COLUMNS, survival)
        for lam in sorted({r[1] for r in survival if r[0] != "passive"}):
            robustness.plot_survival(survival, out / f"survival_lambda_{lam:g}", lam)
            written.append(f"survival_lambda_{lam:g}.png/pdf")
        written.append("survival.csv")
    if "terrain" in sweeps:
        terrain = terrain_table(args, say)
        robustness.write_csv(out / "terrain.csv", robustness.TERRAIN_COLUMNS, terrain)
        robustness.plot_terrain(terrain, out / "terrain")
        from walker_ros.ros.paths import share_dir

        paths = sorted((share_dir() / "config" / "scenarios").glob("paper_*.yaml"))
        paper = robustness.paper_cost_of_transport(paths)
        robustness.plot_energy(paper, terrain, out / "energy")
        written += ["terrain.csv", "terrain.png/pdf", "energy.png/pdf"]
    if "noise" in sweeps:
        import json

        noise = noise_table(args, say)
        robustness.write_csv(out / "noise.csv", robustness.NOISE_COLUMNS, noise)
        summary = robustness.noise_summary(noise)
        (out / "noise_summary.json").write_text(json.dumps(summary, indent=1) + "\n")
        written += ["noise.csv", "noise_summary.json"]
        lines += [
            "| sensor noise (rad) | seeds x steps | failed | fell | runs with trips |",
            "| --- | --- | --- | --- | --- |",
        ]
        lines += [
            f"| {r['noise_std_rad']:g} | {r['seeds']} x {r['steps_per_seed'][0]} | "
            f"{r['failed']} | {r['fell']} | {r['runs_with_trips']} |"
            for r in summary
        ]
        lines.append("")
    lines += robustness.report_lines(survival, terrain, paper)
    (out / "sweep.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    print(
        f"walker_sweep: wrote {', '.join(f'{out}/{w}' for w in written)}, sweep.md in "
        f"{time.monotonic() - t0:.1f} s"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
