"""walker_container: several nodes of one run in one process, on one executor (composition).

``walker_container sim swing_controller [...] --ros-args --params-file FILE ...`` builds each
named node (``COMPONENTS``) with the same ``--ros-args`` - parameter files are read per node, by
the node's own section, exactly as when each runs alone - adds them all to one executor
(``process.make_executor``) and spins until every one has ended (on ``/walker/run_end``, when
the simulator ends its run) or SIGINT/SIGTERM. The numbers are those of the separate processes:
the nodes are the same classes, and every message still goes through the middleware.

rclpy has no ``rclcpp_components``-style loading at run time; composition in rclpy means nodes
added to one executor, and that is what this is. ``ros2 run walker_ros <node>`` stays one node per
process; ``walker_stack --composed`` starts the stack with the default grouping
(``walker_ros.cli.stack_params.COMPOSED_GROUPS``).
"""

from __future__ import annotations

import importlib
import sys

#: node name -> (module, class) of every node that can be composed
COMPONENTS: dict[str, tuple[str, str]] = {
    "sim": ("walker_ros.ros.nodes.sim_node", "SimNode"),
    "slope_estimator": ("walker_ros.ros.nodes.slope_estimator_node", "SlopeEstimatorNode"),
    "gait_supervisor": ("walker_ros.ros.nodes.gait_supervisor_node", "GaitSupervisorNode"),
    "dclf_controller": ("walker_ros.ros.nodes.dclf_controller_node", "DclfControllerNode"),
    "swing_controller": ("walker_ros.ros.nodes.swing_controller_node", "SwingControllerNode"),
    "recorder": ("walker_ros.ros.nodes.recorder_node", "RecorderNode"),
}
USAGE = (
    "usage: walker_container NODE [NODE ...] [--ros-args --params-file FILE -p NAME:=VALUE ...]\n"
    f"  NODE: {', '.join(COMPONENTS)} (each at most once; the simulator, if named, first)"
)


def component(name: str):
    """The node class of ``name``."""
    module, cls = COMPONENTS[name]
    return getattr(importlib.import_module(module), cls)


def main(argv: list[str] | None = None) -> int:
    from walker_ros import exit_codes
    from walker_ros.ros.process import run_nodes

    args = list(sys.argv if argv is None else argv)
    cut = args.index("--ros-args") if "--ros-args" in args else len(args)
    names, ros_args = args[1:cut], args[cut:]
    if not names or any(n in ("-h", "--help") for n in names):
        print(USAGE, file=sys.stdout if names else sys.stderr)
        return exit_codes.OK if names else exit_codes.BAD_INPUT
    unknown = [n for n in names if n not in COMPONENTS]
    if unknown or len(set(names)) != len(names):
        what = f"unknown node(s) {', '.join(unknown)}" if unknown else "a node named twice"
        print(f"walker_container: {what}\n{USAGE}", file=sys.stderr)
        return exit_codes.BAD_INPUT
    if "sim" in names:  # its status is the container's (run_nodes: the first node's)
        names.remove("sim")
        names.insert(0, "sim")
    classes = [(component(n), f"{n}_node" if n != "recorder" else "recorder_node") for n in names]
    return run_nodes(classes, "walker_container", [args[0], *ros_args], cli_args=ros_args or None)


if __name__ == "__main__":
    sys.exit(main())
