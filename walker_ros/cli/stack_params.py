"""walker_stack_params: the one table of the node stack, and the overlay that makes it run one
scenario.

``STACK_NODES`` lists every node of the stack in start order: its name, executable and parameters
file (in ``share/walker_ros/config``), and whether only a controlled (DCLF) run needs it. Both
``walker_stack`` (``walker_ros/cli/stack.py``) and ``launch/walker_stack.launch.py`` start the
nodes from it, each with ``config/walker.yaml``, its own file and the overlay, in that order.

The overlay (``--out``) resolves the scenario once and hands each node the values it takes from
it (``node_params.scenario_values``: the DCLF node lambda - ``--lambda`` if given - and
``regime_from_reference``, the supervisor its reference mode, the estimator its prior; the swing
controller the swing planner), so those nodes do not read the file; a node started by hand with
only ``-p scenario:=FILE`` resolves them itself with the same functions. Every node also gets the
file (``/**: scenario``): the simulator walks it (terrain, disturbances, start, push-off timing)
and the recorder stores it in the bag. The simulator gets the step count and mode, the recorder
the bag path. It prints the scenario's control mode (dclf | passive) on stdout for the launcher;
a bad scenario exits 2 naming the key.

Every string is written quoted: rcl's parameter parser types an unquoted ``1e3`` or ``true`` as a
number or a boolean, so a bag called ``1e3`` used to reach the recorder as the float 1000.0.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path

import yaml

from walker_ros.cli.common import ArgumentParser, int_in, lambda_in_range, write_error
from walker_ros.core.sim.scenario import MAX_STEPS, ScenarioError, load_scenario


@dataclass(frozen=True)
class StackNode:
    name: str  # node name (namespace /walker)
    executable: str  # in lib/walker_ros
    params_file: str  # in share/walker_ros/config
    controlled_only: bool = False  # started only when the scenario is controlled (dclf)


#: The stack, in start order: the recorder first (it must see every topic from the start), the
#: simulator last (it waits for the others, walks and exits).
STACK_NODES: tuple[StackNode, ...] = (
    StackNode("recorder", "recorder_node", "recorder.yaml"),
    StackNode("slope_estimator", "slope_estimator_node", "slope_estimator.yaml"),
    StackNode("gait_supervisor", "gait_supervisor_node", "gait_supervisor.yaml"),
    StackNode("dclf_controller", "dclf_controller_node", "dclf_controller.yaml", True),
    StackNode("swing_controller", "swing_controller_node", "swing_controller.yaml", True),
    StackNode("sim", "sim_node", "sim_node.yaml"),
)
SHARED_PARAMS_FILE = "walker.yaml"  # loaded first by every node


def nodes_for(control: str) -> list[StackNode]:
    """The nodes a run with this control mode (dclf | passive) starts."""
    return [n for n in STACK_NODES if control == "dclf" or not n.controlled_only]


#: ``walker_stack --composed``: the processes of a composed run, each a ``walker_container`` of
#: these nodes (a group is named after its first node). The control loop in one process - every
#: tick's joint state and torque, every step's events, between nodes on one executor - and the
#: recorder in its own: it writes three messages a tick, and on a second core it keeps up with
#: the loop instead of taking its time slices (``make bench`` measures both layouts).
COMPOSED_GROUPS: tuple[tuple[str, ...], ...] = (
    ("recorder",),
    ("sim", "slope_estimator", "gait_supervisor", "dclf_controller", "swing_controller"),
)
CONTAINER = "walker_container"


def processes_for(control: str, composed: bool) -> list[tuple[str, str, list[StackNode]]]:
    """(process name, executable, its nodes) in start order: one process a node, or the
    ``COMPOSED_GROUPS`` as containers (a group of one node stays that node's own executable)."""
    nodes = nodes_for(control)
    if not composed:
        return [(n.name, n.executable, [n]) for n in nodes]
    by_name = {n.name: n for n in nodes}
    out = []
    for group in COMPOSED_GROUPS:
        members = [by_name[g] for g in group if g in by_name]
        if len(members) == 1:
            out.append((members[0].name, members[0].executable, members))
        elif members:
            out.append((members[0].name, CONTAINER, members))
    return out


def overlay(
    scenario_file: Path,
    bag: str,
    steps: int | None,
    mode: str | None,
    lambda_: float | None = None,
) -> tuple[dict, str]:
    scn = load_scenario(scenario_file)
    if steps is not None:
        scn = scn.with_overrides(steps=steps)
    if lambda_ is not None:
        scn = scn.with_overrides(lambda_=lambda_)  # checked like the scenario's own
    from walker_ros.ros.node_params import scenario_values

    sim: dict = {"steps": scn.steps}
    if mode is not None:
        sim["mode"] = mode
    data: dict = {
        "/**": {"ros__parameters": {"scenario": str(scenario_file.resolve())}},
        "/**/sim": {"ros__parameters": sim},
        "/**/recorder": {"ros__parameters": {"bag_path": bag}},
        "/**/swing_controller": {"ros__parameters": {"swing_planner": scn.swing_planner}},
    }
    # the scenario resolved here, once: each node gets the values it would take from it
    for node, values in scenario_values(scn).items():
        data.setdefault(f"/**/{node}", {"ros__parameters": {}})["ros__parameters"].update(values)
    return data, scn.control


class _QuotingDumper(yaml.SafeDumper):
    """Strings always in quotes, so that no parser reads one as another type."""


_QuotingDumper.add_representer(
    str, lambda d, s: d.represent_scalar("tag:yaml.org,2002:str", s, style="'")
)


def dump_params(data: dict) -> str:
    return yaml.dump(data, Dumper=_QuotingDumper, sort_keys=False)


def build_parser() -> ArgumentParser:
    """The command line of walker_stack_params (also read by walker_docs)."""
    p = ArgumentParser(
        prog="walker_stack_params",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument(
        "--nodes",
        metavar="CONTROL",
        choices=("dclf", "passive"),
        help="print the nodes to start (name executable params-file), one a line",
    )
    p.add_argument(
        "--composed",
        action="store_true",
        help="with --nodes: the processes of a composed run (name executable params-files "
        "[node ...], the files comma-separated)",
    )
    p.add_argument("--scenario")
    p.add_argument("--bag")
    p.add_argument("--out", help="overlay YAML to write")
    p.add_argument("--steps", type=int_in(1, MAX_STEPS))
    p.add_argument("--mode", choices=("lockstep", "realtime"))
    p.add_argument(
        "--lambda",
        dest="lambda_",
        type=lambda_in_range(),
        help="the DCLF rate (default: the scenario's)",
    )
    return p


def main(argv: list[str] | None = None) -> int:
    p = build_parser()
    args = p.parse_args(argv)
    if args.nodes:
        for name, exe, members in processes_for(args.nodes, args.composed):
            files = ",".join(m.params_file for m in members)
            names = " ".join(m.name for m in members) if exe == CONTAINER else ""
            print(name, exe, files, names)
        return 0
    if not (args.scenario and args.bag and args.out):
        p.error("--scenario, --bag and --out are required (or --nodes)")
    try:
        data, control = overlay(Path(args.scenario), args.bag, args.steps, args.mode, args.lambda_)
    except (ScenarioError, OSError) as exc:
        print(f"walker_stack_params: {exc}", file=sys.stderr)
        return 2
    try:
        Path(args.out).write_text(dump_params(data))
    except OSError as exc:
        return write_error("walker_stack_params", args.out, exc)
    print(control)
    return 0


if __name__ == "__main__":
    sys.exit(main())
