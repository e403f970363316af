"""walker_param: list, get and set the parameters of a running node (``ros2 param`` for this
PyPI set-up, which has no ros2cli).

walker_param list NODE                 names of NODE's parameters (e.g. /walker/dclf_controller)
walker_param get NODE NAME             its value
walker_param set NODE NAME VALUE       set it (VALUE as YAML: 0.3, true, abc); exit 1 if refused
walker_param dump NODE                 every parameter as a parameters file

A launcher run walks in a ROS domain of its own: join it with --run BAG or --domain N.
"""

from __future__ import annotations

import argparse
import sys

import yaml

from walker_ros.cli import run_domain
from walker_ros.cli.common import ArgumentParser, float_in


def build_parser() -> ArgumentParser:
    """The command line of walker_param (also read by walker_docs)."""
    p = ArgumentParser(
        prog="walker_param",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("verb", choices=("list", "get", "set", "dump"))
    p.add_argument("node", help="fully qualified node name, e.g. /walker/dclf_controller")
    p.add_argument("name", nargs="?")
    p.add_argument("value", nargs="?")
    p.add_argument(
        "--timeout",
        type=float_in(0.0, 1e6, lo_open=True),
        default=10.0,
        help="seconds to wait for the node",
    )
    run_domain.add_arguments(p)
    return p


def main(argv: list[str] | None = None) -> int:
    p = build_parser()
    args, ros_args = p.parse_known_args(argv)
    run_domain.apply(p, args)
    if args.verb in ("get", "set") and args.name is None:
        p.error(f"{args.verb} needs a parameter NAME")
    if args.verb == "set" and args.value is None:
        p.error("set needs a VALUE")

    import rclpy
    from rcl_interfaces.srv import GetParameters, ListParameters, SetParameters
    from rclpy.parameter import Parameter, parameter_value_to_python

    from walker_ros.core.sim.scenario import ScenarioError, user_yaml

    prm = None
    if args.verb == "set":  # the value checked before anything is started
        try:
            value = user_yaml(args.value, f"VALUE {args.value[:40]!r}")
            prm = Parameter(args.name, value=value).to_parameter_msg()
        except ScenarioError as exc:
            p.error(str(exc))
        except (TypeError, ValueError) as exc:
            p.error(f"VALUE {args.value[:40]!r} is not a parameter value: {exc}")

    rclpy.init(args=[sys.argv[0], *ros_args])
    from walker_ros.ros.qos import NAMESPACE
    from walker_ros.ros.rclpy_compat import SimTimeNode

    # on sim time like the stack: its own parameter events, which a recorder records, are too
    node = SimTimeNode("walker_param", parameter_overrides=[Parameter("use_sim_time", value=True)])
    # a bare name is a node of the stack (/walker/sim), as `ros2 param` resolves it in the
    # namespace the nodes run in; a name with a slash is taken as it is
    fqn = args.node if args.node.startswith("/") else f"{NAMESPACE}/{args.node}"

    def call(srv_type, name, request):
        cli = node.create_client(srv_type, f"{fqn}/{name}")
        if not cli.wait_for_service(timeout_sec=args.timeout):
            raise TimeoutError(f"node {fqn} does not answer (no {fqn}/{name} service)")
        fut = cli.call_async(request)
        rclpy.spin_until_future_complete(node, fut, timeout_sec=args.timeout)
        if fut.result() is None:
            raise TimeoutError(f"{fqn}/{name} did not answer within {args.timeout:g} s")
        return fut.result()

    try:
        if args.verb in ("list", "dump"):
            names = sorted(
                call(ListParameters, "list_parameters", ListParameters.Request()).result.names
            )
            if args.verb == "list":
                print("\n".join(names))
                return 0
            res = call(GetParameters, "get_parameters", GetParameters.Request(names=names))
            values = {
                n: parameter_value_to_python(v) for n, v in zip(names, res.values, strict=True)
            }
            print(yaml.safe_dump({fqn: {"ros__parameters": values}}, sort_keys=False), end="")
            return 0
        if args.verb == "get":
            res = call(GetParameters, "get_parameters", GetParameters.Request(names=[args.name]))
            print(parameter_value_to_python(res.values[0]))
            return 0
        res = call(SetParameters, "set_parameters", SetParameters.Request(parameters=[prm]))
        r = res.results[0]
        if not r.successful:
            print(f"walker_param: setting {args.name} refused: {r.reason}", file=sys.stderr)
            return 1
        print(f"walker_param: {fqn} {args.name} = {value!r}")
        return 0
    except TimeoutError as exc:
        print(f"walker_param: {exc}", file=sys.stderr)
        return 1
    finally:
        node.destroy_node()
        rclpy.shutdown()


if __name__ == "__main__":
    sys.exit(main())
