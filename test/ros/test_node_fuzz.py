"""No field value of any message can end a node (#17 part 2): every subscription of every node
of the stack, running as its real executable, is sent messages with each field at the extremes
of its type (integers at their limits, NaN and infinite floats, empty and 100 kB strings, empty
and long sequences), one field at a time. Each node must keep running, say on /diagnostics that
it rejected and counted such messages, and still answer its parameter service afterwards."""

from __future__ import annotations

import importlib
import math

import pytest
from stack_helpers import make_overlay, node_cmd, write_scenario

INT_LIMITS = {
    "int8": (-(2**7), 2**7 - 1),
    "int16": (-(2**15), 2**15 - 1),
    "int32": (-(2**31), 2**31 - 1),
    "int64": (-(2**63), 2**63 - 1),
    "uint8": (0, 2**8 - 1),
    "uint16": (0, 2**16 - 1),
    "uint32": (0, 2**32 - 1),
    "uint64": (0, 2**64 - 1),
    "octet": (0, 255),
    "byte": (0, 255),
}
FLOATS = (math.nan, math.inf, -math.inf, 1e308, -1e308, 5e-324)


def _extremes(ftype: str) -> list:
    if ftype in INT_LIMITS:
        lo, hi = INT_LIMITS[ftype]
        return sorted({lo, hi, 0, hi // 2 + 1, -1 if lo < 0 else 1})
    if ftype in ("double", "float"):
        return list(FLOATS) if ftype == "double" else [math.nan, math.inf, -math.inf, 3e38]
    if ftype == "boolean":
        return [True, False]
    if ftype == "string":
        return ["", "x" * 100_000, "\u00e9\u0000"[:1]]
    if ftype.startswith("sequence<"):
        inner = ftype[len("sequence<") : -1]
        if inner in ("double", "float"):
            return [[], [math.nan] * 3, [math.inf] * 2, [1.0] * 5000]
        if inner == "string":
            return [[], [""] * 3, ["x" * 1000] * 50]
        return [[]]
    return []


def fuzzed(msg_cls) -> list:
    """Messages of ``msg_cls``, each a default message with one (possibly nested) field at one
    extreme value."""
    out = []

    def walk(cls, path):
        for name, ftype in cls.get_fields_and_field_types().items():
            values = _extremes(ftype)
            if values:
                for v in values:
                    out.append(([*path, name], v))
            elif "/" in ftype and not ftype.startswith("sequence<"):
                pkg, typ = ftype.split("/")
                walk(getattr(importlib.import_module(f"{pkg}.msg"), typ), [*path, name])

    walk(msg_cls, [])
    msgs = []
    for path, v in out:
        m = msg_cls()
        obj = m
        for p in path[:-1]:
            obj = getattr(obj, p)
        setattr(obj, path[-1], v)
        msgs.append(m)
    return msgs


NODES = ["slope_estimator", "gait_supervisor", "dclf_controller", "swing_controller", "sim"]
# /parameter_events: rclpy's own, not the node's code; /walker/run_end: any RunEnd of the run's
# sim ends the node, by design (a stranger's is refused by the owner check: test_inproc_stack.py)
SKIP_TOPICS = {"/parameter_events", "/walker/run_end"}


@pytest.mark.parametrize("name", NODES)
def test_no_field_value_of_any_message_ends_the_node(name, tmp_path, launch, ros_graph):
    from diagnostic_msgs.msg import DiagnosticArray
    from rcl_interfaces.srv import GetParameters
    from rclpy.qos import QoSProfile

    from walker_ros.ros import qos

    scn = write_scenario(
        tmp_path / "walk.yaml",
        "name: w\nsteps: 10\nlambda: 0.5\nslope: 0.009\nreference: fixed\ncontrol: dclf\n",
    )
    overlay = make_overlay(tmp_path, scn, tmp_path / "bag")
    extra = ("wait_for_nodes:=['nobody']", "recorder_node:=''") if name == "sim" else ()
    # Without the owner checks (which would reject every message of this test's node before a
    # field is looked at): what is tried here is each handler's own checks.
    proc = launch(name, node_cmd(name, overlay, *extra), env={"WALKER_ROS_OWNER_CHECKS": "off"})
    node = ros_graph.node
    diags: list = []
    node.create_subscription(DiagnosticArray, "/diagnostics", diags.append, qos.DIAGNOSTICS)
    ros_graph.wait_for_node(name, 60)

    def subs():
        return [
            (t, types[0])
            for t, types in node.get_subscriber_names_and_types_by_node(name, "/walker")
            if t not in SKIP_TOPICS
        ]

    ros_graph.spin_until(lambda: len(subs()) >= 2, 30, f"{name}'s subscriptions")
    ros_graph.spin_until(lambda: diags, 30, "diagnostics")
    topics = subs()
    sent = 0
    for topic, type_name in topics:
        pkg, _, typ = type_name.split("/")
        cls = getattr(importlib.import_module(f"{pkg}.msg"), typ)
        info = next(
            i for i in node.get_subscriptions_info_by_topic(topic) if i.node_name == name
        )  # the QoS the node asks for (latched, best effort, ...), with room for every message
        profile = QoSProfile(
            depth=1000,
            reliability=info.qos_profile.reliability,
            durability=info.qos_profile.durability,
        )
        pub = node.create_publisher(cls, topic, profile)
        ros_graph.spin_until(lambda p=pub: p.get_subscription_count() >= 1, 30, f"{topic} matched")
        for m in fuzzed(cls):
            pub.publish(m)
            sent += 1
            ros_graph.executor.spin_once(timeout_sec=0.001)
            assert proc.proc.poll() is None, f"{name} ended on a {type_name} on {topic}"
    assert sent > 100
    fqn = f"/walker/{name}"

    def rejected() -> int:
        vals = [
            {kv.key: kv.value for kv in s.values} for d in diags for s in d.status if s.name == fqn
        ]
        if not vals:
            return 0
        return sum(int(v) for k, v in vals[-1].items() if k.startswith("rejected "))

    ros_graph.spin_until(lambda: rejected() > 0, 30, f"{name} counting rejections")
    # still alive and serving: its parameter service answers
    cli = node.create_client(GetParameters, f"{fqn}/get_parameters")
    assert cli.wait_for_service(timeout_sec=20)
    fut = cli.call_async(GetParameters.Request(names=["use_sim_time"]))
    ros_graph.spin_until(fut.done, 20, "the parameter service")
    assert proc.proc.poll() is None
    failed = [
        kv.value
        for d in diags
        for s in d.status
        if s.name == fqn
        for kv in s.values
        if kv.key == "messages a handler failed on"
    ]
    print(f"{name}: {sent} messages on {len(topics)} topics, {rejected()} rejected")
    # every such value is caught by the node's own checks, not by the last-resort guard in
    # WalkerNode.subscribe (which keeps the node running and counts it, but means a check is
    # missing)
    assert not failed or failed[-1] == "0", f"{name}: handlers failed on {failed[-1]} messages"
