"""walker_gait: passive gaits on their continued branches, the bifurcation summary, gait tables and
the nominal gait from the command line."""

from __future__ import annotations

import argparse
import json
import math
import sys

import numpy as np

from walker_ros.cli.common import ArgumentParser, float_in
from walker_ros.core.gait.nominal_gait import nominal_gait
from walker_ros.core.gait.poincare import (
    DOUBLED,
    GAITS,
    PERIOD_ONE,
    NoGait,
    branch_summary,
    gait_table,
    passive_gait,
    periodic_gait,
)

#: rad: any slope short of vertical (the solvers say where a gait stops existing)
MAX_TABLE_ROWS = 100_000
SLOPE = float_in(-math.pi / 2, math.pi / 2, lo_open=True, hi_open=True)


def _emit(as_json: bool, data: dict, title: str, table: dict) -> None:
    """Print ``data`` as JSON, or ``title`` and the numbers of ``table`` as an aligned list."""
    if as_json:
        print(json.dumps(data, indent=2))
        return
    print(title)
    for k, v in table.items():
        print(f"  {k:<16} {v: .12f}")


def _no_gait(exc: NoGait) -> int:
    """One line on stderr, status 2: the gait does not exist there (and where it does)."""
    print(f"walker_gait: {exc}", file=sys.stderr)
    return 2


def _eig_lines(eigenvalues) -> None:
    for e in eigenvalues:
        print(f"  eigenvalue       {e.real: .12f} {e.imag:+.12f}i  |{abs(e):.6f}|")


def _fixed_point(args: argparse.Namespace) -> int:
    if args.gait in DOUBLED:
        return _periodic(args)
    try:
        g = passive_gait(args.slope, args.gait)
    except NoGait as exc:
        return _no_gait(exc)
    data = {
        "slope": g.slope_rad,
        "gait": g.gait,
        "period": 1,
        "theta": g.theta,
        "theta_dot": g.theta_dot,
        "phi": g.phi,
        "phi_dot": g.phi_dot,
        "step_time": g.step_time,
        "eigenvalues": [[e.real, e.imag] for e in g.eigenvalues],
        "stable": g.stable,
        "theta_dot_mid": g.theta_dot_mid,
        "phi_mid": g.phi_mid,
        "phi_dot_mid": g.phi_dot_mid,
        "step_length": g.step_length,
    }
    scalars = ("theta", "theta_dot", "phi", "phi_dot", "step_time", "theta_dot_mid", "step_length")
    _emit(
        args.json,
        data,
        f"{g.gait}-period passive gait on slope {g.slope_rad} rad (just after heel strike; "
        "continued branch)",
        {k: data[k] for k in scalars},
    )
    if not args.json:
        _eig_lines(g.eigenvalues)
        print(f"  stable           {g.stable}")
    return 0


def _periodic(args: argparse.Namespace) -> int:
    try:
        g = periodic_gait(args.slope, args.gait)
    except NoGait as exc:
        return _no_gait(exc)
    data = {
        "slope": g.slope_rad,
        "gait": g.gait,
        "period": g.period,
        "theta": list(g.theta),
        "theta_dot": list(g.theta_dot),
        "step_time": list(g.step_time),
        "theta_dot_mid": list(g.theta_dot_mid),
        "eigenvalues": [[e.real, e.imag] for e in g.eigenvalues],
        "stable": g.stable,
    }
    if args.json:
        print(json.dumps(data, indent=2))
        return 0
    print(
        f"period-{g.period} passive gait on slope {g.slope_rad} rad, stride by stride (just after "
        "each heel strike; continued branch)"
    )
    print(f"  {'stride':<8}{'theta':>16}{'theta_dot':>16}{'step_time':>16}{'theta_dot_mid':>16}")
    for k in range(g.period):
        print(
            f"  {k:<8}{g.theta[k]:16.12f}{g.theta_dot[k]:16.12f}{g.step_time[k]:16.10f}"
            f"{g.theta_dot_mid[k]:16.12f}"
        )
    print(f"  eigenvalues of the {g.period}-stride map:")
    _eig_lines(g.eigenvalues)
    print(f"  stable           {g.stable}")
    return 0


def _nominal(args: argparse.Namespace) -> int:
    try:
        n = nominal_gait(args.slope)
    except ValueError as exc:  # no root in the solver's bracket: no such gait on this slope
        print(
            f"walker_gait: no nominal gait at slope {args.slope:g} ({exc}); it is solved for "
            "|slope| below about 0.2569 rad",
            file=sys.stderr,
        )
        return 2
    data = {
        "slope": n.slope_rad,
        "theta_dot_ideal": n.theta_dot_ideal,
        "phi_ideal": n.phi_ideal,
        "push_off": n.push_off,
        "period": n.period,
        "speed": n.speed,
        "step_length": n.step_length,
    }
    _emit(args.json, data, f"human-like nominal gait on slope {n.slope_rad} rad (sec. 3.4)", data)
    return 0


def _table(args: argparse.Namespace) -> int:
    count = (args.stop - args.start) / args.step + 1
    if not 1 <= count <= MAX_TABLE_ROWS:
        print(
            f"walker_gait table: --start {args.start:g} --stop {args.stop:g} --step {args.step:g} "
            f"gives {max(count, 0):.0f} slopes; give 1 to {MAX_TABLE_ROWS} (stop >= start)",
            file=sys.stderr,
        )
        return 2
    slopes = [float(s) for s in np.arange(args.start, args.stop + 1e-12, args.step)]
    rows = gait_table(slopes, args.gait, stop_when_unstable=not args.all)
    print("slope,gait,theta,theta_dot,step_time,theta_dot_mid,max_abs_eigenvalue,stable")
    for g in rows:
        print(
            f"{g.slope_rad:.6f},{g.gait},{g.theta:.10f},{g.theta_dot:.10f},{g.step_time:.8f},"
            f"{g.theta_dot_mid:.10f},{max(abs(e) for e in g.eigenvalues):.6f},{g.stable}"
        )
    if rows and rows[-1].slope_rad < slopes[-1] - 1e-12:
        last = rows[-1]
        if not last.stable and not args.all:
            why = f"is no longer stable at slope {last.slope_rad:.6f} (--all lists it further)"
        else:
            why = f"no longer exists beyond slope {last.slope_rad:.6f}"
        print(f"# stopped: the {args.gait}-period gait {why}", file=sys.stderr)
    return 0


def _bifurcation(args: argparse.Namespace) -> int:
    gaits = args.gaits or list(GAITS)
    summaries = [branch_summary(g) for g in gaits]
    if args.json:
        print(json.dumps(summaries, indent=2))
        return 0
    print("passive gaits over slope: branches continued in (theta*, theta'*, slope)")
    for s in summaries:
        stable = ", ".join(f"{a:.6f}-{b:.6f}" for a, b in s["stable_on"]) or "nowhere"
        print(
            f"{s['gait']:<8} period {s['period']}: slope {s['slope_from']:.6f} .. "
            f"{s['slope_to']:.6f}, stable on {stable} ({s['points']} points)"
        )
        for e in s["events"]:
            mags = ", ".join(f"{abs(complex(*z)):.4f}" for z in e["eigenvalues"])
            note = f"  {e['note']}" if e["note"] else ""
            print(
                f"    {e['kind']:<9} slope {e['slope']:.9f}  theta* {e['theta']:.6f}  "
                f"|eigenvalues| {mags}{note}"
            )
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = ArgumentParser(prog="walker_gait", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)
    fp = sub.add_parser(
        "fixed-point",
        help="the passive gait of one continued branch at a slope, with its stability",
    )
    fp.add_argument("--slope", type=SLOPE, required=True, help="slope in rad (> 0 downhill)")
    fp.add_argument(
        "--gait",
        choices=GAITS,
        default="long",
        help="branch: long/short period one, or the period-doubled period2/period4/period8",
    )
    fp.add_argument("--json", action="store_true")
    fp.set_defaults(func=_fixed_point)
    nm = sub.add_parser("nominal", help="human-like nominal gait with push-off (sec. 3.4)")
    nm.add_argument("--slope", type=SLOPE, required=True)
    nm.add_argument("--json", action="store_true")
    nm.set_defaults(func=_nominal)
    tb = sub.add_parser("table", help="period-one gaits of a branch over slope, as CSV")
    tb.add_argument("--start", type=SLOPE, default=0.001)
    tb.add_argument("--stop", type=SLOPE, default=0.03)
    tb.add_argument("--step", type=float_in(1e-6, 1.0), default=0.001)
    tb.add_argument("--gait", choices=PERIOD_ONE, default="long")
    tb.add_argument(
        "--all", action="store_true", help="go on past the loss of stability of the long gait"
    )
    tb.set_defaults(func=_table)
    bf = sub.add_parser(
        "bifurcation",
        help="every continued branch: range, stability, flips (period doubling) and why it ends",
    )
    bf.add_argument("--gaits", nargs="+", choices=GAITS, help="only these branches")
    bf.add_argument("--json", action="store_true")
    bf.set_defaults(func=_bifurcation)
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return int(args.func(args))


if __name__ == "__main__":
    sys.exit(main())
