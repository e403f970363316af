"""The walker node stack for a full ROS 2 install: ``ros2 launch walker_ros walker_stack.launch.py
scenario:=paper_1_push bag:=bag1 [mode:=lockstep|realtime] [lambda:=0.3] [steps:=N]``.

The same stack as ``walker_stack``, built from the same one table
(``walker_ros.cli.stack_params.STACK_NODES``: names, executables, parameter files) and the same
overlay (``stack_params.overlay``, written next to the bag as ``<bag>.logs/scenario_params.yaml``):
every node gets ``config/walker.yaml``, its own file and the overlay, in that order. The run ends
when ``sim_node`` exits (the recorder, stopped last by launch's SIGINT, writes the bag's summary).
Launch arguments: ``scenario`` (a file or a shipped name), ``bag`` (a new directory), ``mode``
(default: config/sim_node.yaml's), ``lambda`` (default: the scenario's), ``steps`` (default: the
scenario's).
"""

from pathlib import Path

import yaml
from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, OpaqueFunction, RegisterEventHandler
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from walker_ros.cli.stack_params import SHARED_PARAMS_FILE, nodes_for, overlay
from walker_ros.ros.paths import scenario_path

ARGUMENTS = {
    "scenario": ("paper_2_changing_slope", "scenario file or shipped name"),
    "bag": ("walker_bag", "bag directory to create"),
    "mode": ("", "lockstep | realtime (empty: config/sim_node.yaml's)"),
    "lambda": ("", "DCLF rate (empty: the scenario's)"),
    "steps": ("", "mid-stances to walk (empty: the scenario's)"),
}


def _stack(context):
    arg = {k: LaunchConfiguration(k).perform(context) for k in ARGUMENTS}
    bag = str(Path(arg["bag"]).resolve())
    data, control = overlay(
        scenario_path(arg["scenario"]),
        bag,
        int(arg["steps"]) if arg["steps"] else None,
        arg["mode"] or None,
        float(arg["lambda"]) if arg["lambda"] else None,
    )
    logs = Path(bag + ".logs")
    logs.mkdir(parents=True, exist_ok=True)
    overlay_file = logs / "scenario_params.yaml"
    overlay_file.write_text(yaml.safe_dump(data, sort_keys=False))
    config = Path(get_package_share_directory("walker_ros")) / "config"
    actions = []
    for n in nodes_for(control):
        node = Node(
            package="walker_ros",
            executable=n.executable,
            name=n.name,
            namespace="walker",
            parameters=[
                str(config / SHARED_PARAMS_FILE),
                str(config / n.params_file),
                str(overlay_file),
            ],
            output="screen",
            # launch escalates SIGINT to SIGTERM after this; a second signal ends a walker node
            # at once (run_node), and the recorder may need longer to close a long bag
            sigterm_timeout="30" if n.name == "recorder" else "5",
        )
        actions.append(node)
        if n.name == "sim":  # the simulator walks and exits: the run is over
            actions.append(
                RegisterEventHandler(
                    OnProcessExit(
                        target_action=node,
                        on_exit=[EmitEvent(event=Shutdown(reason="sim_node finished"))],
                    )
                )
            )
    return actions


def generate_launch_description():
    return LaunchDescription(
        [
            DeclareLaunchArgument(k, default_value=d, description=t)
            for k, (d, t) in ARGUMENTS.items()
        ]
        + [OpaqueFunction(function=_stack)]
    )
