"""walker_sim: run a scenario file in process (no ROS) and write steps.csv and summary.json.

Exit status: 0 walked, 3 the walker fell, 2 bad arguments or scenario (nothing is written),
7 no room to write the output, 1 a crash (a bug)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from walker_ros import exit_codes
from walker_ros.cli.common import (
    ArgumentParser,
    crash,
    float_in,
    int_in,
    lambda_in_range,
    out_dir_problem,
    write_error,
)
from walker_ros.core.sim.scenario import MAX_STEPS


def build_parser() -> ArgumentParser:
    """The command line of walker_sim (also read by walker_docs)."""
    p = ArgumentParser(
        prog="walker_sim", description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    p.add_argument("--scenario", required=True, help="scenario YAML file (config/scenarios/)")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument(
        "--lambda",
        dest="lambda_",
        type=lambda_in_range(),
        help="override the DCLF rate lambda",
    )
    p.add_argument("--steps", type=int_in(1, MAX_STEPS), help="override the number of steps")
    p.add_argument("--passive", action="store_true", help="no control: the passive walker")
    p.add_argument(
        "--sensor-noise",
        type=float_in(0.0, 0.1),
        metavar="RAD",
        help="joint-angle noise std in rad (rate noise 10x), 0 .. 0.1; overrides the scenario's",
    )
    p.add_argument(
        "--seed", type=int_in(0, 2**31 - 1), metavar="N", help="seed of the sensor noise"
    )
    p.add_argument("--quiet", action="store_true", help="no progress output")
    return p


def main(argv: list[str] | None = None) -> int:
    p = build_parser()
    args = p.parse_args(argv)
    try:
        return _run(args)
    except Exception as exc:  # a bug: one line, not a traceback
        return crash("walker_sim", exc)


def _run(args: argparse.Namespace) -> int:
    import yaml

    from walker_ros.analysis.sim_output import write_run
    from walker_ros.core.sim.closed_loop import LoopConfig, run_scenario
    from walker_ros.core.sim.scenario import (
        ScenarioError,
        parse_scenario,
        read_scenario_bytes,
        scenario_data,
    )

    out = Path(args.out)
    problem = out_dir_problem(out)
    if problem is not None:
        print(f"walker_sim: {problem}", file=sys.stderr)
        return exit_codes.BAD_INPUT
    try:
        raw = read_scenario_bytes(args.scenario)
        data = scenario_data(raw, f"scenario file {args.scenario}")
        scn = parse_scenario(data, Path(args.scenario).stem).with_overrides(
            args.lambda_, args.steps, args.passive, args.sensor_noise, args.seed
        )
    except ScenarioError as exc:
        print(f"walker_sim: {exc}", file=sys.stderr)
        return exit_codes.BAD_INPUT

    def progress(step: int, total: int) -> None:
        if not args.quiet and sys.stderr.isatty():
            print(f"\rwalker_sim: step {step}/{total}", end="", file=sys.stderr, flush=True)

    ticks: list[tuple] = []
    result = run_scenario(
        scn, LoopConfig(), progress, lambda n, t, s, tau: ticks.append((n, t, s, tau))
    )
    if not args.quiet and sys.stderr.isatty():
        print(file=sys.stderr)
    text = raw.decode("utf-8")
    if args.steps is not None or args.lambda_ is not None or args.passive:
        data["steps"], data["lambda"], data["control"] = scn.steps, scn.lambda_, scn.control
        text = yaml.safe_dump(data, sort_keys=False)
    if args.sensor_noise is not None or args.seed is not None:
        if scn.sensor_noise_std_rad is not None:
            data["sensor_noise_std_rad"] = scn.sensor_noise_std_rad
        if scn.sensor_noise_seed is not None:
            data["sensor_noise_seed"] = scn.sensor_noise_seed
        text = yaml.safe_dump(data, sort_keys=False)
    try:
        write_run(result, out, ticks, text)
    except OSError as exc:
        return write_error("walker_sim", str(out), exc)
    s = result.summary
    print(
        f"walker_sim: {scn.name}: {s['steps_walked']} steps, "
        f"{'FELL (' + s['fall_reason'] + ')' if s['fell'] else 'no fall'}, "
        f"{s['convergence']}, CoT {s['cost_of_transport']:.5f}"
    )
    print(f"walker_sim: wrote {out / 'steps.csv'}, {out / 'summary.json'} and ticks.csv")
    return exit_codes.FELL if result.fell else exit_codes.OK


if __name__ == "__main__":
    sys.exit(main())
